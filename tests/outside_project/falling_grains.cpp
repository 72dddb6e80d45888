// An outside program on wetcd's API (include/wetcd/api.hpp): three grains fall onto a floor.
// Before the first touches it, every grain's velocity is g N dt and the series' kinetic energy
// sum m (g N dt)^2 / 2; at rest on the floor, the floor carries their weight. Prints what it
// measured and exits 1 if a figure is off (tests/outside_project/run.cmake). The same on any
// number of ranks (mpirun -n 2): each rank checks the grains it holds and the series.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <wetcd/api.hpp>

namespace {

const char* const kScene = R"(
name: falling_grains
domain: {min: [0, 0, 0], max: [6, 2, 6]}
gravity: [0, 0, -9.81]
particles:
  density: 2500
  list: [[1, 1, 1.5, 0.5], [3, 1, 2.5, 0.4], [5, 1, 3.5, 0.3]]
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
contact: {friction: 0.3}
solver: {tolerance: 1e-10, max_iterations: 200}
time: {dt: 0.001, steps: 100000}
output: {every: 50}
)";

int failures = 0;
char prefix[32] = "";  // "[rank R] " on several ranks

void check(const char* what, double measured, double expected, double tolerance) {
  const double error = std::abs(measured - expected) / std::abs(expected);
  const bool ok = error <= tolerance;
  std::printf("%s%-40s measured %.15g expected %.15g relative error %.2e (<= %.0e) %s\n", prefix, what, measured, expected,
              error, tolerance, ok ? "ok" : "FAILED");
  if (!ok) ++failures;
}

}  // namespace

int main() {
  try {
    wetcd::api::Session session;
    if (session.size() > 1) std::snprintf(prefix, sizeof prefix, "[rank %d] ", session.rank());
    wetcd::api::Run run(session, kScene);
    std::printf("%swetcd %s, %d rank(s), series columns %zu\n", prefix, wetcd::api::version().c_str(), session.size(),
                run.series().columns.size());
    const double g = 9.81, dt = 0.001, density = 2500;
    // Free fall: the lowest grain (gap 1.0) touches after sqrt(2 / g) = 0.45 s, i.e. 452 steps.
    const int n = 300;
    run.advance(n);
    double energy = 0, weight = 0;  // of all three grains, whichever rank holds them
    for (const double r : {0.5, 0.4, 0.3}) {
      const double mass = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
      energy += 0.5 * mass * (g * n * dt) * (g * n * dt);
      weight += mass * g;
    }
    const wetcd::api::Grains grains = run.grains();  // this rank's
    for (std::size_t k = 0; k < grains.size(); ++k)
      check("velocity z after N steps / -g N dt", grains.velocity[3 * k + 2], -g * n * dt, 1e-12);
    const wetcd::api::Series& s = run.series();
    check("series step", s.last("step"), n, 0);
    check("series time", s.last("time"), n * dt, 1e-12);
    check("series kinetic_energy", s.last("kinetic_energy"), energy, 1e-12);
    check("series rows (every 50, from step 0)", double(s.rows.size()), n / 50 + 1, 0);
    // Landed and at rest: the floor holds the weight of the three grains.
    run.advance(700);
    check("wall.floor.force at rest / weight", run.series().last("wall.floor.force"), weight, 1e-6);
    const wetcd::api::Grains rest = run.grains();
    for (std::size_t k = 0; k < rest.size(); ++k)
      check("height at rest / radius", rest.position[3 * k + 2], rest.radius[k], 1e-6);
  } catch (const wetcd::InputError& e) {
    std::fprintf(stderr, "falling_grains: bad input: %s\n", e.what());
    return 2;
  } catch (const wetcd::RuntimeFailure& e) {
    std::fprintf(stderr, "falling_grains: runtime failure: %s\n", e.what());
    return 2;
  }
  std::printf("%sfalling_grains: %s\n", prefix, failures ? "FAILED" : "all figures ok");
  return failures ? 1 : 0;
}
