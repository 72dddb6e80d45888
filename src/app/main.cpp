// The wetcd executable: parse the command line, build the simulation, run it.
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include <mpi.h>

#include "wetcd/app/petsc_session.hpp"
#include "wetcd/app/simulation.hpp"
#include "wetcd/core/errors.hpp"
#include "wetcd/liquid/bridge_table.hpp"
#include "wetcd/parallel/communicator.hpp"
#include "wetcd/scene/parameter_table.hpp"

namespace {

const char* const kUsage =
    "usage:\n"
    "  wetcd run SCENE.yaml [--output DIR] [--restart CHECKPOINT.h5] [--set KEY=VALUE]... [PETSc options]\n"
    "  wetcd check SCENE.yaml [--set KEY=VALUE]...   validate and print the resolved scene\n"
    "  wetcd docs                                     print the reference of every scene key (docs/SCENES.md)\n"
    "  wetcd bridge-table OUT.h5 [options]            tabulate Young-Laplace bridges (--help for options)\n"
    "  wetcd --version | --help\n"
    "Options with a single dash (-log_view, -ksp_type cg) go to PETSc.\n";

struct CommandLine {
  std::string command, scene, output, restart;
  std::vector<std::string> overrides, petsc;
};

CommandLine parse(int argc, char** argv) {
  CommandLine cl;
  if (argc < 2) throw wetcd::InputError(std::string("missing command\n") + kUsage);
  cl.command = argv[1];
  int k = 2;
  if (cl.command == "run" || cl.command == "check") {
    if (k >= argc || argv[k][0] == '-') throw wetcd::InputError(cl.command + ": missing SCENE.yaml\n" + kUsage);
    cl.scene = argv[k++];
  }
  bool in_petsc = false;
  for (; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&](const char* opt) {
      if (k + 1 >= argc) throw wetcd::InputError(std::string(opt) + ": missing value");
      return std::string(argv[++k]);
    };
    if (a == "--set") {
      cl.overrides.push_back(value("--set"));
      in_petsc = false;
    } else if (a == "--output" && cl.command == "run") {
      cl.output = value("--output");
      in_petsc = false;
    } else if (a == "--restart" && cl.command == "run") {
      cl.restart = value("--restart");
      in_petsc = false;
    } else if (a.size() > 1 && a[0] == '-' && a[1] != '-' && cl.command == "run") {
      cl.petsc.push_back(a);
      in_petsc = true;
    } else if (in_petsc && a[0] != '-') {
      cl.petsc.push_back(a);  // the value of a PETSc option
    } else {
      throw wetcd::InputError("unknown option '" + a + "'\n" + kUsage);
    }
  }
  return cl;
}

}  // namespace

int main(int argc, char** argv) {
  CommandLine cl;
  try {
    if (argc >= 2 && (!std::strcmp(argv[1], "--version") || !std::strcmp(argv[1], "version"))) {
      std::printf("wetcd %s\n", WETCD_VERSION);
      return 0;
    }
    if (argc >= 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "help"))) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (argc >= 2 && !std::strcmp(argv[1], "bridge-table")) return wetcd::liquid::bridge_table_command(argc, argv);
    cl = parse(argc, argv);
    if (cl.command == "docs") {
      std::cout << wetcd::scene::scene_keys_markdown();
      return 0;
    }
    if (cl.command == "check") {
      const auto scene = wetcd::scene::load_scene(cl.scene, cl.overrides);
      std::cout << wetcd::scene::emit_resolved(scene);
      return 0;
    }
    if (cl.command != "run") throw wetcd::InputError("unknown command '" + cl.command + "'\n" + kUsage);
  } catch (const wetcd::InputError& e) {
    std::fprintf(stderr, "wetcd: error: %s\n", e.what());
    return wetcd::kBadInput;
  }

  wetcd::PetscSession session(argv[0], cl.petsc);
  wetcd::install_stop_signal_handlers();  // after PETSc, which installs handlers of its own
  const int rank = wetcd::parallel::Communicator(MPI_COMM_WORLD).rank();
  int code = wetcd::kDone;
  try {
    wetcd::RunOptions options;
    options.output_dir = cl.output;
    options.restart = cl.restart;
    wetcd::Simulation sim(wetcd::scene::load_scene(cl.scene, cl.overrides), options, MPI_COMM_WORLD);
    code = sim.run();
    if (rank == 0 && code == wetcd::kDone)
      std::printf("wetcd: done, %llu steps, output in %s\n",
                  static_cast<unsigned long long>(sim.state().step), sim.output_dir().c_str());
  } catch (const wetcd::InputError& e) {
    if (rank == 0) std::fprintf(stderr, "wetcd: error: %s\n", e.what());
    code = wetcd::kBadInput;
  } catch (const wetcd::RuntimeFailure& e) {
    if (rank == 0) std::fprintf(stderr, "wetcd: runtime failure: %s\n", e.what());
    code = wetcd::kRuntimeFailure;
  }
  return code;
}
