// The facade of include/wetcd/api.hpp (docs/ECOSYSTEM.md): runs from YAML text, the series
// rows, bad input by key, protocols refused. The outside-project test (tests/outside_project/)
// runs the same API from an installed tree.
#include <gtest/gtest.h>
#include <petscsys.h>

#include <cmath>

#include "wetcd/api.hpp"
#include "wetcd/app/simulation.hpp"

namespace {

const char* const kTwoGrains = R"(
name: api_two_grains
domain: {min: [0, 0, 0], max: [10, 10, 10]}
gravity: [0, 0, -2]
particles:
  density: 1
  list: [[2, 5, 5, 0.5, 1, 0, 0], [8, 5, 5, 0.5]]
time: {dt: 0.01, steps: 10}
output: {every: 4}
)";

// PETSc as the other unit tests start it (never finalised: one process runs several tests),
// so that the session starts and finalises nothing.
void petsc_up() {
  PetscBool up = PETSC_FALSE;
  PetscInitialized(&up);
  if (!up) {
    ASSERT_EQ(PetscInitializeNoArguments(), 0);
  }
}

}  // namespace

TEST(Api, AdvancesAndRecordsTheSeries) {
  petsc_up();
  wetcd::api::Session session;
  wetcd::api::Run run(session, kTwoGrains);
  EXPECT_EQ(run.scene().name, "api_two_grains");
  ASSERT_EQ(run.series().rows.size(), 1u);  // step 0
  run.advance(9);  // past time.steps: advance() ignores it
  run.advance(3);
  EXPECT_EQ(run.step(), 12u);
  EXPECT_DOUBLE_EQ(run.time(), 0.12);
  const wetcd::api::Series& s = run.series();
  EXPECT_EQ(s.column("step"), (std::vector<double>{0, 4, 8, 12}));
  EXPECT_EQ(s.columns, run.simulation().series_columns());
  const wetcd::api::Grains g = run.grains();
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g.id, (std::vector<std::uint64_t>{0, 1}));
  // free flight: v = v0 + g n dt, and the kinetic energy of the series is of those velocities
  const double vz = -2 * 12 * 0.01, m = 4.0 / 3.0 * M_PI * 0.125;
  EXPECT_NEAR(g.velocity[2], vz, 1e-14);
  EXPECT_NEAR(g.velocity[0], 1.0, 1e-14);
  EXPECT_NEAR(s.last("kinetic_energy"), 0.5 * m * (1 + 2 * vz * vz), 1e-13);
  EXPECT_THROW(s.index("no_such_column"), wetcd::InputError);
}

TEST(Api, OverridesAndBadInput) {
  petsc_up();
  wetcd::api::Session session;
  wetcd::api::RunSettings settings;
  settings.overrides = {"output.every=1"};
  wetcd::api::Run run(session, kTwoGrains, settings);
  run.advance(2);
  EXPECT_EQ(run.series().rows.size(), 3u);
  settings.overrides = {"time.dt=-1"};
  settings.label = "mine.yaml";
  try {
    wetcd::api::Run bad(session, kTwoGrains, settings);
    FAIL() << "a negative time step was accepted";
  } catch (const wetcd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mine.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("time.dt"), std::string::npos) << e.what();
  }
  EXPECT_THROW(wetcd::api::Run::from_file(session, "no/such/scene.yaml"), wetcd::InputError);
}

TEST(Api, RefusesProtocols) {
  petsc_up();
  wetcd::api::Session session;
  const std::string scene = std::string(kTwoGrains) +
                            "protocol:\n  - {name: a, until: {steps: 5}}\n  - {name: b, until: {steps: 5}}\n";
  try {
    wetcd::api::Run run(session, scene);
    FAIL() << "a protocol was accepted";
  } catch (const wetcd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("protocol"), std::string::npos) << e.what();
  }
}
