#pragma once
// A Simulation built from scene YAML text, quiet and with an output directory it never writes to
// (the unit tests step it and read its state), on MPI_COMM_WORLD.
#include <string>

#include "wetcd/app/simulation.hpp"

namespace wetcd::test_support {

inline Simulation simulation_from_yaml(const std::string& yaml) {
  RunOptions options;
  options.progress = false;
  options.output_dir = "/tmp/wetcd_unit_unused";
  return Simulation(scene::parse_scene(yaml, "test.yaml"), options, parallel::Communicator(MPI_COMM_WORLD));
}

}  // namespace wetcd::test_support
