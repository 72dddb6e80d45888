// NLGS throughput benchmark: contact updates per second on one core, on dense gravity
// packings built as a jittered hexagonal-close-packed lattice (no growth generator).
//
//   bench_nlgs [--n 10000,100000] [--sweeps 30] [--repeats 3] [--warmup 3] [--seed 7]
//
// For each N: write the lattice to a particle file, build a Simulation (deposition-like
// scene: floor, periodic x and y, gravity), run a few warm-up steps, then time
// NlgsSolver::solve with tolerance 0 and a fixed number of sweeps on copies of the state's
// contact set, in several orders:
//   sfc/128     the code's order (particles along the space-filling curve, contacts by i),
//               block-random sweep with block size 128 (the default)
//   sfc/1       same data, block size 1 (every contact its own block: fully random order)
//   rand/128    particles relabelled by a random permutation, contact indices remapped,
//               contact order kept (both ends of each contact scattered in memory)
//   rand-i/128  random permutation, contacts re-sorted by (i, j) as the code's reindex does
//               (i walks forward, j is scattered)
//   sfc+check/K the code's order, criterion violation at tolerance 0 with a check every K sweeps
//               (the cost of the checks on top of the sweeps); then the check alone is timed
//               (NlgsSolver::violation: seconds per check and the violation it finds)
// updates/s = (contacts + wall contacts) * sweeps / seconds.
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "wetcd/app/simulation.hpp"
#include "wetcd/contact/contact_detection.hpp"
#include "wetcd/contact/nlgs_solver.hpp"
#include "wetcd/scene/scene.hpp"

using namespace wetcd;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::vector<std::size_t> n = {10000, 100000};
  std::uint64_t sweeps = 30;
  int repeats = 3;
  int warmup = 10;
  std::uint64_t seed = 7;
};

std::vector<std::size_t> parse_list(const std::string& s) {
  std::vector<std::size_t> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stoull(item));
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    auto next = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "missing value after %s\n", k.c_str());
        std::exit(1);
      }
      return argv[++a];
    };
    if (k == "--n") o.n = parse_list(next());
    else if (k == "--sweeps") o.sweeps = std::stoull(next());
    else if (k == "--repeats") o.repeats = std::stoi(next());
    else if (k == "--warmup") o.warmup = std::stoi(next());
    else if (k == "--seed") o.seed = std::stoull(next());
    else {
      std::fprintf(stderr,
                   "usage: bench_nlgs [--n N1,N2,...] [--sweeps S] [--repeats R] [--warmup W] [--seed X]\n");
      std::exit(k == "--help" || k == "-h" ? 0 : 1);
    }
  }
  return o;
}

// Jittered HCP lattice of spheres, radii uniform in [0.98, 1.0] (2 % polydispersity), lattice
// constant 2 * 1.0 + 0.002 in the horizontal planes (in-layer gaps 0.001 ... 0.042, inside the
// default search margin of 0.05 R). Layers are stacked ABAB, but each grain is lowered until it
// rests on its lower neighbours (surface gap 1e-4) instead of sitting at the ideal layer height,
// so that the packing carries its weight from the first step on without a long settling run.
struct Lattice {
  std::string scene_yaml;
  std::size_t n = 0;
};

Lattice make_lattice(std::size_t n, std::uint64_t seed) {
  const double rmax = 1.0, rmin = 0.98, a = 2 * rmax + 0.002, jitter = 0.0005, rest_gap = 1e-4;
  const double row = a * std::sqrt(3.0) / 2;
  // square-ish footprint, column about as high as wide; ny even for the periodic triangular net
  const std::size_t nx = std::max<std::size_t>(4, std::size_t(std::lround(std::cbrt(double(n)))));
  const std::size_t ny = nx + (nx % 2);
  const std::size_t per_layer = nx * ny;
  const std::size_t layers = (n + per_layer - 1) / per_layer;
  const double lx = nx * a, ly = ny * row;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ur(rmin, rmax), uj(-jitter, jitter);
  struct G {
    double x, y, z, r;
  };
  std::vector<G> below(per_layer), here(per_layer);
  const std::string file = "/tmp/wetcd_bench_nlgs_" + std::to_string(n) + ".txt";
  std::ofstream f(file);
  f.precision(17);
  std::size_t count = 0;
  double top = 0;
  for (std::size_t l = 0; l < layers && count < n; ++l) {
    const double ox = (l % 2) ? a / 2 : 0, oy = (l % 2) ? row / 3 : 0;
    for (std::size_t r = 0; r < ny; ++r)
      for (std::size_t c = 0; c < nx; ++c) {
        G g;
        g.x = ox + c * a + ((r % 2) ? a / 2 : 0) + uj(rng);
        g.y = oy + r * row + uj(rng);
        g.x -= lx * std::floor(g.x / lx);  // wrap into [0, L)
        g.y -= ly * std::floor(g.y / ly);
        if (g.x >= lx) g.x = 0;
        if (g.y >= ly) g.y = 0;
        g.r = ur(rng);
        g.z = g.r + rest_gap;  // on the floor
        if (l > 0) {
          for (int dr = -2; dr <= 2; ++dr)
            for (int dc = -2; dc <= 2; ++dc) {
              const G& b = below[((r + ny + dr) % ny) * nx + (c + nx + dc) % nx];
              double dx = g.x - b.x, dy = g.y - b.y;
              dx -= lx * std::round(dx / lx);
              dy -= ly * std::round(dy / ly);
              const double d2 = dx * dx + dy * dy, s = g.r + b.r + rest_gap;
              if (d2 < s * s) g.z = std::max(g.z, b.z + std::sqrt(s * s - d2));
            }
        }
        here[r * nx + c] = g;
      }
    for (std::size_t k = 0; k < per_layer && count < n; ++k, ++count) {
      const G& g = here[k];
      f << g.x << ' ' << g.y << ' ' << g.z << ' ' << g.r << '\n';
      top = std::max(top, g.z + g.r);
    }
    std::swap(below, here);
  }
  f.close();
  const double height = top + 20;
  std::ostringstream s;
  s.precision(17);
  s << "name: bench_nlgs\n"
    << "domain: {min: [0, 0, 0], max: [" << lx << ", " << ly << ", " << height << "], periodic: [x, y]}\n"
    << "gravity: [0, 0, -1]\n"
    << "particles: {density: 1, file: " << file << "}\n"
    << "walls:\n  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}\n"
    << "contact: {friction: 0.3}\n"
    << "solver: {tolerance: 1e-4, max_iterations: 100}\n"
    << "time: {dt: 0.02, steps: 100}\n"
    << "output: {every: 1000}\n";
  return {s.str(), count};
}

// The state holds end-of-step velocities and the impulses that produced them; removing those
// impulses gives back the free velocities, so solve() sees the last step's problem again,
// warm-started from its own solution (as the code does with the previous step's impulses).
void undo_impulses(Particles& p, const std::vector<Wall>& walls, const ContactSet& c, const WallContactSet& w) {
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::uint32_t i = c.i[k], j = c.j[k];
    const double dx = c.rx[k], dy = c.ry[k], dz = c.rz[k];
    const double nx = c.nx[k], ny = c.ny[k], nz = c.nz[k];
    p.vx[i] += p.inv_mass[i] * dx, p.vy[i] += p.inv_mass[i] * dy, p.vz[i] += p.inv_mass[i] * dz;
    p.vx[j] -= p.inv_mass[j] * dx, p.vy[j] -= p.inv_mass[j] * dy, p.vz[j] -= p.inv_mass[j] * dz;
    const double cx = ny * dz - nz * dy, cy = nz * dx - nx * dz, cz = nx * dy - ny * dx;
    const double si = p.inv_inertia[i] * p.radius[i], sj = p.inv_inertia[j] * p.radius[j];
    p.wx[i] += si * cx, p.wy[i] += si * cy, p.wz[i] += si * cz;
    p.wx[j] += sj * cx, p.wy[j] += sj * cy, p.wz[j] += sj * cz;
  }
  for (std::size_t k = 0; k < w.size(); ++k) {
    const std::uint32_t j = w.particle[k];
    const Vec3 n = walls[w.wall[k]].normal;
    const double dx = w.rx[k], dy = w.ry[k], dz = w.rz[k];
    p.vx[j] -= p.inv_mass[j] * dx, p.vy[j] -= p.inv_mass[j] * dy, p.vz[j] -= p.inv_mass[j] * dz;
    const double cx = n.y * dz - n.z * dy, cy = n.z * dx - n.x * dz, cz = n.x * dy - n.y * dx;
    const double sj = p.inv_inertia[j] * p.radius[j];
    p.wx[j] += sj * cx, p.wy[j] += sj * cy, p.wz[j] += sj * cz;
  }
}

struct Problem {
  Particles p;
  std::vector<Wall> walls;
  ContactSet c;
  WallContactSet w;
};

struct Measurement {
  double seconds = 0;  // best of the repeats
  double median = 0;
  std::uint64_t updates = 0;
  double residual = 0;
};

Measurement time_solve(const Problem& base, const NlgsParameters& prm, std::uint64_t step, int repeats) {
  std::vector<double> t;
  Measurement m;
  NlgsSolver solver;
  for (int r = 0; r < repeats; ++r) {
    Problem q = base;  // every repeat starts from the same data
    const auto t0 = Clock::now();
    const NlgsReport rep = solver.solve(q.p, q.walls, q.c, q.w, prm, step);
    const auto t1 = Clock::now();
    t.push_back(std::chrono::duration<double>(t1 - t0).count());
    m.updates = rep.contact_updates;
    m.residual = rep.residual;
    if (rep.iterations != prm.max_iterations)
      std::fprintf(stderr, "warning: solve stopped after %llu of %llu sweeps\n",
                   (unsigned long long)rep.iterations, (unsigned long long)prm.max_iterations);
  }
  std::sort(t.begin(), t.end());
  m.seconds = t.front();
  m.median = t[t.size() / 2];
  return m;
}

// The violation check alone (NlgsSolver::violation) on the iterate that the timed solve leaves:
// seconds per check, best of the repeats of 10 checks, and the violation it finds.
void time_checks(const Problem& base, const NlgsParameters& prm, std::uint64_t step, int repeats) {
  Problem q = base;
  NlgsSolver solver;
  solver.solve(q.p, q.walls, q.c, q.w, prm, step);  // leaves its walls' normal velocities for the check
  double best = INFINITY;
  Violation v;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    for (int k = 0; k < 10; ++k) v = solver.violation(q.p, q.walls, q.c, q.w, prm);
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count() / 10);
  }
  const double m = double(q.c.size() + q.w.size());
  std::printf("#   violation check: %.4f s per check (%.3e contacts/s), after %llu sweeps: normal %.3e, "
              "friction %.3e (length per step / R)\n",
              best, m / best, (unsigned long long)prm.max_iterations, v.normal, v.friction);
  std::fflush(stdout);
}

Problem random_relabel(const Problem& base, std::uint64_t seed, bool resort, const Domain& domain) {
  Problem q = base;
  const std::size_t n = q.p.size();
  std::vector<std::uint32_t> order(n), new_index(n);
  std::iota(order.begin(), order.end(), 0u);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  q.p.permute(order);  // new k holds old order[k]
  for (std::size_t k = 0; k < n; ++k) new_index[order[k]] = std::uint32_t(k);
  for (std::size_t k = 0; k < q.c.size(); ++k) {
    std::uint32_t a = new_index[q.c.i[k]], b = new_index[q.c.j[k]];
    if (resort && a > b) {  // keep i < j, with the normal and impulse seen from the new i
      std::swap(a, b);
      q.c.nx[k] = -q.c.nx[k], q.c.ny[k] = -q.c.ny[k], q.c.nz[k] = -q.c.nz[k];
      q.c.rx[k] = -q.c.rx[k], q.c.ry[k] = -q.c.ry[k], q.c.rz[k] = -q.c.rz[k];
    }
    q.c.i[k] = a, q.c.j[k] = b;
  }
  for (std::size_t k = 0; k < q.w.size(); ++k) q.w.particle[k] = new_index[q.w.particle[k]];
  if (resort) {  // contacts re-sorted by (i, j): memory order of their first grain
    const ContactSet c = q.c;
    std::vector<std::uint32_t> by(c.size());
    std::iota(by.begin(), by.end(), 0u);
    std::sort(by.begin(), by.end(), [&](std::uint32_t x, std::uint32_t y) {
      return c.i[x] != c.i[y] ? c.i[x] < c.i[y] : c.j[x] < c.j[y];
    });
    for (std::size_t k = 0; k < by.size(); ++k) {
      const std::uint32_t s = by[k];
      q.c.i[k] = c.i[s], q.c.j[k] = c.j[s], q.c.nx[k] = c.nx[s], q.c.ny[k] = c.ny[s], q.c.nz[k] = c.nz[s];
      q.c.gap[k] = c.gap[s], q.c.inv_an[k] = c.inv_an[s], q.c.inv_at[k] = c.inv_at[s];
      q.c.rx[k] = c.rx[s], q.c.ry[k] = c.ry[s], q.c.rz[k] = c.rz[s];
    }
  }
  (void)domain;
  return q;
}

// Mean |index distance| between the two ends of a contact and between consecutive contacts'
// first particles: a cheap measure of how scattered the memory accesses are.
void locality(const Problem& q, double& pair_span, double& step_span) {
  double a = 0, b = 0;
  for (std::size_t k = 0; k < q.c.size(); ++k) {
    a += std::abs(double(q.c.j[k]) - double(q.c.i[k]));
    if (k) b += std::abs(double(q.c.i[k]) - double(q.c.i[k - 1]));
  }
  pair_span = q.c.size() ? a / q.c.size() : 0;
  step_span = q.c.size() > 1 ? b / (q.c.size() - 1) : 0;
}

}  // namespace

int run(int argc, char** argv);

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rc = 0;
  try {
    rc = run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_nlgs: %s\n", e.what());
    rc = 1;
  }
  MPI_Finalize();
  return rc;
}

int run(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::printf("# bench_nlgs: sweeps=%llu repeats=%d warmup=%d (best of repeats; tolerance 0)\n",
              (unsigned long long)o.sweeps, o.repeats, o.warmup);
  struct Row {
    std::size_t n;
    std::string order;
    std::uint64_t block;
    std::size_t contacts;
    Measurement m;
    double pair_span, step_span;
  };
  std::vector<Row> rows;
  for (const std::size_t n_target : o.n) {
    const auto tb0 = Clock::now();
    const Lattice lat = make_lattice(n_target, o.seed);
    RunOptions ro;
    ro.progress = false;
    ro.output_dir = "/tmp/wetcd_bench_nlgs_out";
    Simulation sim(scene::parse_scene(lat.scene_yaml, "bench_nlgs.yaml"), ro, parallel::Communicator(MPI_COMM_WORLD));
    const auto tb1 = Clock::now();
    std::printf("# N=%zu: build %.2f s\n", lat.n, std::chrono::duration<double>(tb1 - tb0).count());
    for (int s = 0; s < o.warmup; ++s) {
      const auto t0 = Clock::now();
      sim.step();
      const auto t1 = Clock::now();
      const auto& st = sim.state();
      std::printf("#   warm-up step %d: %.3f s, %zu contacts + %zu wall, %llu sweeps, residual %.2e, "
                  "max overlap %.2e\n",
                  s + 1, std::chrono::duration<double>(t1 - t0).count(), st.contacts.size(),
                  st.wall_contacts.size(), (unsigned long long)st.last_solve.iterations, st.last_solve.residual,
                  st.max_overlap);
    }
    const SimulationState& st = sim.state();
    Problem base{st.particles, st.walls, st.contacts, st.wall_contacts};
    undo_impulses(base.p, base.walls, base.c, base.w);
    NlgsParameters prm;
    prm.dt = sim.scene().dt;
    prm.friction = sim.scene().friction;
    prm.tolerance = 0;
    prm.max_iterations = o.sweeps;
    prm.seed = sim.scene().solver.seed;
    prm.block_size = sim.scene().solver.block_size;
    const std::uint64_t step = st.step;
    const std::size_t m = base.c.size() + base.w.size();
    std::size_t active = 0;
    for (std::size_t k = 0; k < base.c.size(); ++k)
      if (base.c.rx[k] != 0 || base.c.ry[k] != 0 || base.c.rz[k] != 0) ++active;
    std::printf("#   %zu pair contacts (%.2f per grain, %zu carrying impulse), %zu wall contacts\n", base.c.size(),
                double(base.c.size()) / lat.n, active, base.w.size());

    auto add = [&](const std::string& name, const Problem& q, std::uint64_t bs, std::uint64_t check_every = 0) {
      NlgsParameters p2 = prm;
      p2.block_size = bs;
      if (check_every) {  // criterion violation at tolerance 0: every check runs, none stops the solve
        p2.criterion = StopCriterion::Violation;
        p2.violation_tolerance = 0;
        p2.check_every = check_every;
      }
      Row r{lat.n, name, bs, m, time_solve(q, p2, step, o.repeats), 0, 0};
      locality(q, r.pair_span, r.step_span);
      std::printf("#   %-10s block %3llu: %.4f s (median %.4f), %.3e updates/s\n", name.c_str(),
                  (unsigned long long)bs, r.m.seconds, r.m.median, double(r.m.updates) / r.m.seconds);
      std::fflush(stdout);
      rows.push_back(r);
    };
    add("sfc", base, 128);
    add("sfc+check/10", base, 128, 10);
    add("sfc+check/1", base, 128, 1);
    time_checks(base, prm, step, o.repeats);
    add("sfc", base, 1);
    const Problem rnd = random_relabel(base, o.seed + 1, false, st.domain);
    add("rand", rnd, 128);
    const Problem rnd_i = random_relabel(base, o.seed + 1, true, st.domain);
    add("rand-i", rnd_i, 128);
  }
  std::printf("\n| N | order | block | contacts | sweeps | best s | median s | updates/s/core | mean abs(j-i) | mean step of i |\n");
  std::printf("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows)
    std::printf("| %zu | %s | %llu | %zu | %llu | %.4f | %.4f | %.3e | %.0f | %.1f |\n", r.n, r.order.c_str(),
                (unsigned long long)r.block, r.contacts, (unsigned long long)o.sweeps, r.m.seconds, r.m.median,
                double(r.m.updates) / r.m.seconds, r.pair_span, r.step_span);
  return 0;
}
