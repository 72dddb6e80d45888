// The wetcd executable: parse the command line, build the simulation, run it.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <filesystem>

#include "wetcd/app/bridge_table_command.hpp"
#include "wetcd/app/permeability.hpp"
#include "wetcd/app/petsc_session.hpp"
#include "wetcd/app/simulation.hpp"
#include "wetcd/core/errors.hpp"
#include "wetcd/io/hdf5_handle.hpp"
#include "wetcd/liquid/pressure/pressure_model.hpp"
#include "wetcd/parallel/communicator.hpp"
#include "wetcd/parallel/mpi_scope.hpp"
#include "wetcd/scene/parameter_table.hpp"

namespace {

const char* const kUsage =
    "usage:\n"
    "  wetcd run SCENE.yaml [--output DIR] [--restart CHECKPOINT.h5] [--set KEY=VALUE]... [PETSc options]\n"
    "  wetcd check SCENE.yaml [--set KEY=VALUE]...   validate and print the resolved scene\n"
    "  wetcd docs                                     print the reference of every scene key (docs/SCENES.md)\n"
    "  wetcd bridge-table OUT.h5 [options]            tabulate Young-Laplace bridges (--help for options)\n"
    "  wetcd permeability SCENE.yaml --output OUT.h5 [--set KEY=VALUE]... [PETSc options]\n"
    "                                                 Darcy permeability of a pressure scene's pore network\n"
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
  if (cl.command == "run" || cl.command == "check" || cl.command == "permeability") {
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
    } else if (a == "--output" && (cl.command == "run" || cl.command == "permeability")) {
      cl.output = value("--output");
      in_petsc = false;
    } else if (a == "--restart" && cl.command == "run") {
      cl.restart = value("--restart");
      in_petsc = false;
    } else if (a.size() > 1 && a[0] == '-' && a[1] != '-' && (cl.command == "run" || cl.command == "permeability")) {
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

int permeability(const wetcd::Simulation& sim, const std::string& out,
                 const wetcd::parallel::Communicator& world) {
  // permeability() is called for pressure scenes only
  const auto& model = dynamic_cast<const wetcd::PressureModel&>(sim.liquid_model()).imbibition();
  const auto& net = model.network();
  const auto& L = sim.scene().liquid;
  const auto& d = sim.state().domain;
  const double area = d.length(0) * d.length(1);
  const auto r = wetcd::measure_permeability(net, model.conductance(), L.entry_depth, L.viscosity, area,
                                             L.pressure_tolerance, world);
  if (!std::filesystem::path(out).parent_path().empty())
    std::filesystem::create_directories(std::filesystem::path(out).parent_path());
  wetcd::write_permeability_file(out, net, model.conductance(), r, world);
  if (world.rank() == 0)
    std::printf("wetcd: permeability k = %.10g (cells %zu, throats %zu, inflow %.10g, outflow %.10g, L %.6g, "
                "%d iterations, setup %.3f s, solve %.3f s); written to %s\n",
                r.permeability, net.cells(), net.faces(), r.inflow, r.outflow, r.length, r.iterations,
                r.setup_seconds, r.solve_seconds, out.c_str());
  return wetcd::kDone;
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
    if (argc >= 2 && !std::strcmp(argv[1], "bridge-table")) return wetcd::bridge_table_command(argc, argv);
    cl = parse(argc, argv);
    if (cl.command == "docs") {
      std::cout << wetcd::scene::scene_keys_markdown();
      return 0;
    }
    if (cl.command == "check") {
      auto scene = wetcd::scene::load_scene(cl.scene, cl.overrides);
      if (scene.liquid_model == "pendular" || scene.liquid_model == "funicular") {
        // `wetcd check` runs without PETSc (fast), but the bridge table of a pendular or funicular
        // scene is read with HDF5, which needs MPI
        const wetcd::parallel::MpiScope mpi;  // read again, now with the bridge table's range checked
        scene = wetcd::scene::load_scene(cl.scene, cl.overrides);
      }
      std::cout << wetcd::scene::emit_resolved(scene);
      return 0;
    }
    if (cl.command != "run" && cl.command != "permeability")
      throw wetcd::InputError("unknown command '" + cl.command + "'\n" + kUsage);
    if (cl.command == "permeability" && cl.output.empty())
      throw wetcd::InputError("permeability: missing --output OUT.h5\n" + std::string(kUsage));
  } catch (const wetcd::InputError& e) {
    std::fprintf(stderr, "wetcd: error: %s\n", e.what());
    return wetcd::kBadInput;
  }

  wetcd::PetscSession session(argv[0], cl.petsc);
  wetcd::install_stop_signal_handlers();  // after PETSc, which installs handlers of its own
  const wetcd::parallel::Communicator world = session.world();
  const int rank = world.rank();
  int code = wetcd::kDone;
  try {
    wetcd::RunOptions options;
    options.output_dir = cl.output;
    options.restart = cl.restart;
    auto scene = wetcd::scene::load_scene(cl.scene, cl.overrides);
    if (cl.command == "permeability") {
      if (scene.liquid_model != "pressure")
        throw wetcd::InputError(cl.scene + ": key 'liquid.model': permeability needs a pressure scene (liquid.model: pressure)");
      options.output_dir = std::filesystem::path(cl.output).parent_path().string();
      wetcd::Simulation sim(std::move(scene), options, world);
      return permeability(sim, cl.output, world);
    }
    // A protocol goes from phase to phase through the checkpoint of each phase's end.
    auto sim = std::make_unique<wetcd::Simulation>(scene, options, world);
    code = sim->run();
    while (code == wetcd::kPhaseEnded) {
      options.restart = sim->phase_end_checkpoint();
      options.output_dir = sim->output_dir();
      sim.reset();
      sim = std::make_unique<wetcd::Simulation>(scene, options, world);
      code = sim->run();
    }
    if (rank == 0 && code == wetcd::kDone)
      std::printf("wetcd: done, %llu steps, output in %s\n",
                  static_cast<unsigned long long>(sim->state().step), sim->output_dir().c_str());
  } catch (const wetcd::InputError& e) {
    if (rank == 0) std::fprintf(stderr, "wetcd: error: %s\n", e.what());
    code = wetcd::kBadInput;
  } catch (const wetcd::RuntimeFailure& e) {
    if (rank == 0) std::fprintf(stderr, "wetcd: runtime failure: %s\n", e.what());
    code = wetcd::kRuntimeFailure;
  }
  // A file whose write failed (a failing disk, or one that filled before the file's room was held)
  // is left open by HDF5, and HDF5 1.10 crashes finalising it at MPI finalisation: exit 139 instead of
  // this code. Everything of ours
  // is closed and the message printed, so the process ends here, without finalising MPI.
  if (wetcd::io::hdf5_file_abandoned()) {
    std::fflush(nullptr);
    std::_Exit(code);
  }
  return code;
}
