// Checkpoint write and read bandwidth: a state of N particles (default 1e6) and 3 N contacts
// written with io::write_state_file (MPI-IO, collective, temporary name + rename) and read back
// with io::read_state_file, on however many ranks run it (each rank writes its row block): once
// whole on every rank (io::StateRows::Whole, what a pore-network restart reads), once in blocks
// (io::StateRows::Blocks, a dry or pendular restart), with the bytes each rank read.
//   build/bench_checkpoint_io [N] [DIR]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include <mpi.h>

#include "wetcd/io/state_file.hpp"

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  const std::uint64_t total = argc > 1 ? std::stoull(argv[1]) : 1000000;
  const std::string dir = argc > 2 ? argv[2] : "/tmp";
  const std::uint64_t first = total * rank / ranks, last = total * (rank + 1) / ranks, n = last - first;
  wetcd::io::StateRecord s;
  s.step = 1;
  s.dt = 1e-3;
  s.ranks = ranks;
  s.scene_hash = "bench";
  std::mt19937_64 rng(rank + 1);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::uint64_t k = first; k < last; ++k) {
    s.id.push_back(k);
    s.radius.push_back(0.5 + 0.1 * u(rng));
    for (int a = 0; a < 3; ++a) {
      s.position.push_back(100 * u(rng));
      s.velocity.push_back(u(rng));
      s.angular_velocity.push_back(u(rng));
    }
    for (int c = 1; c <= 3; ++c) {
      s.contact_ids.insert(s.contact_ids.end(), {k, (k + c) % total});
      s.contact_impulse.insert(s.contact_impulse.end(), {u(rng), u(rng), u(rng)});
    }
  }
  const double bytes_local = double(n) * (8 + 8 + 9 * 8) + double(3 * n) * (16 + 24);
  double bytes = 0;
  MPI_Allreduce(&bytes_local, &bytes, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  const std::string path = dir + "/wetcd_bench_checkpoint.h5";
  MPI_Barrier(MPI_COMM_WORLD);
  auto t0 = std::chrono::steady_clock::now();
  wetcd::io::write_state_file(path, s, wetcd::parallel::Communicator(MPI_COMM_WORLD), true);
  MPI_Barrier(MPI_COMM_WORLD);
  const double write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const wetcd::parallel::Communicator comm(MPI_COMM_WORLD);
  for (const auto rows : {wetcd::io::StateRows::Whole, wetcd::io::StateRows::Blocks}) {
    MPI_Barrier(MPI_COMM_WORLD);
    t0 = std::chrono::steady_clock::now();
    const auto back = wetcd::io::read_state_file(path, comm, rows);
    MPI_Barrier(MPI_COMM_WORLD);
    const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto per_rank = comm.all_gather(std::vector<std::uint64_t>{back.bytes_read});
    const std::uint64_t rows_held = comm.sum(std::uint64_t(back.id.size()));
    if (rank == 0) {
      std::uint64_t most = 0;
      for (std::uint64_t b : per_rank) most = std::max(most, b);
      std::printf("read %s: %.3f s (%.0f MB/s of the file), rows held %llu; MB read per rank:",
                  rows == wetcd::io::StateRows::Whole ? "whole " : "blocks", read_s, bytes / 1e6 / read_s,
                  (unsigned long long)rows_held);
      for (std::uint64_t b : per_rank) std::printf(" %.1f", b / 1e6);
      std::printf(" (max %.1f)\n", most / 1e6);
    }
  }
  if (rank == 0) {
    std::printf("checkpoint of %llu particles, %llu contacts, %.1f MB on %d rank(s): write %.3f s (%.0f MB/s)\n",
                (unsigned long long)total, (unsigned long long)(3 * total), bytes / 1e6, ranks, write_s,
                bytes / 1e6 / write_s);
    std::printf("file size %.1f MB\n", std::filesystem::file_size(path) / 1e6);
    std::filesystem::remove(path);
  }
  MPI_Finalize();
  return 0;
}
