#include "wetcd/app/walled_sample.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>

#include "wetcd/parallel/chained_sum.hpp"

namespace wetcd {

std::optional<WalledSample> find_walled_sample(const scene::Scene& scene, const SimulationState& state,
                                               const parallel::Communicator* spread) {
  if (!state.box.closed()) return std::nullopt;
  WalledSample s;
  s.box = state.box;
  for (std::size_t k = 0; k < scene.walls.size() && !s.strain_rate_driven; ++k) {
    if (!scene.walls[k].strain_rate_controlled) continue;
    s.strain_rate_driven = true;
    s.axial_wall = int(k);
    s.axial_axis = normal_axis(state.walls[k].normal);
  }
  if (!s.strain_rate_driven) s.axial_wall = s.box.upper[s.axial_axis];
  for (int m = 0; m < 2; ++m) {
    const int a = (s.axial_axis + 1 + m) % 3;
    s.lateral_walls[2 * m] = s.box.lower[a];
    s.lateral_walls[2 * m + 1] = s.box.upper[a];
  }
  const Particles& p = state.particles;
  double sums[2] = {0, 0};  // grain volume, radii
  auto add = [&](std::span<double> sum) {
    for (std::size_t k = 0; k < p.size(); ++k) {
      const double r = p.radius[k];
      sum[0] += 4.0 / 3.0 * std::numbers::pi * r * r * r;
      sum[1] += r;
    }
  };
  std::uint64_t grains = p.size();
  if (spread) {
    parallel::chained_sum(*spread, sums, add);
    grains = spread->sum(grains);
  } else {
    add(sums);
  }
  s.grain_volume = sums[0];
  s.mean_radius = grains ? sums[1] / double(grains) : 0.0;
  s.density = scene.density;
  return s;
}

std::vector<std::string> walled_series_columns() {
  return {"sigma_1", "sigma_3", "q", "p", "axial_strain", "volumetric_strain", "solid_fraction"};
}

double axial_strain(const WalledSample& sample, const std::vector<Wall>& walls) {
  const double L0 = sample.box.initial_length(sample.axial_axis, walls);
  return (L0 - sample.box.length(sample.axial_axis, walls)) / L0;
}

double wall_stress(const WalledSample& sample, const std::vector<Wall>& walls, int k) {
  const Wall& w = walls[k];
  return (0.0 - dot(w.force, w.normal)) / sample.box.area(normal_axis(w.normal), walls);
}

void append_walled_series(const WalledSample& sample, const std::vector<Wall>& walls, std::vector<double>& row) {
  const double sigma_1 = wall_stress(sample, walls, sample.axial_wall);
  double lateral = 0;
  for (int k : sample.lateral_walls) lateral += wall_stress(sample, walls, k);
  const double sigma_3 = lateral / 4;
  const WallBox& box = sample.box;
  const double V0 = box.initial_volume(walls), V = box.volume(walls);
  row.insert(row.end(), {sigma_1, sigma_3, sigma_1 - sigma_3, (sigma_1 + 2 * sigma_3) / 3,
                         axial_strain(sample, walls), (V - V0) / V0, sample.grain_volume / V});
}

std::optional<double> inertial_number(const WalledSample& sample, const std::vector<Wall>& walls) {
  if (!sample.strain_rate_driven) return std::nullopt;
  double held = 0;
  for (int k : sample.lateral_walls) {
    if (walls[k].control != Wall::Control::Stress || !(walls[k].stress > 0)) return std::nullopt;
    held += walls[k].stress;
  }
  const double sigma_3 = held / 4;
  return std::abs(walls[sample.axial_wall].strain_rate) * sample.mean_radius * std::sqrt(sample.density / sigma_3);
}

std::string walled_sample_notes(const WalledSample& sample, const std::vector<Wall>& walls) {
  char line[256];
  std::string notes = "# walled sample (derived at set-up, not scene keys):\n";
  std::snprintf(line, sizeof line, "#   mean_radius: %.17g\n#   grain_volume: %.17g\n", sample.mean_radius,
                sample.grain_volume);
  notes += line;
  if (const auto I = inertial_number(sample, walls)) {
    std::snprintf(line, sizeof line,
                  "#   inertial_number: %.17g   # I = strain_rate * mean_radius * sqrt(density / sigma_3)\n", *I);
    notes += line;
  }
  return notes;
}

}  // namespace wetcd
