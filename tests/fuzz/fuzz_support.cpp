#include "fuzz_support.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "wetcd/parallel/mpi_scope.hpp"

namespace wetcd::fuzz {

void start_mpi() {
  // Open MPI catches SIGABRT, SIGBUS, SIGFPE and SIGSEGV for its own backtrace, and libFuzzer does not
  // replace a handler that is already there: an uncaught exception then ended the run with no crash
  // file. An empty opal_signal list leaves the signals to libFuzzer (a setting in the environment wins).
  setenv("OMPI_MCA_opal_signal", "", 0);
  // Never finalised: libFuzzer ends the process from inside its loop.
  static parallel::MpiScope* const scope = new parallel::MpiScope();
  (void)scope;
}

const parallel::Communicator& world() {
  static const parallel::Communicator comm(MPI_COMM_WORLD);
  return comm;
}

const std::string& scratch() {
  // Never destroyed, so that the removal at exit can still read it.
  static const std::string* const dir = [] {
    const char* base = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::getenv("TMPDIR");
    auto* d = new std::string(std::string(base ? base : "/tmp") + "/wetcd-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(*d);
    // tmpfs is memory: leave nothing behind when libFuzzer ends the run (a crash keeps it)
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(scratch(), ignored);
    });
    return d;
  }();
  return *dir;
}

void report(const std::optional<std::string>& refusal) {
  static const bool verbose = std::getenv("WETCD_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "%s\n", refusal ? ("refused: " + *refusal).c_str() : "accepted");
}

}  // namespace wetcd::fuzz
