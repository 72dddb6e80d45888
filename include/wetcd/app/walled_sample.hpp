#pragma once
// A walled sample (chapter Sec. 4.4, the triaxial test): grains in a closed box of axis-aligned
// walls (core/wall_box.hpp: one pair of opposite walls on each of the three axes). Its series
// columns measure the box from the walls' present and initial points and the loads on them
// (docs/SCENES.md); its inertial number goes into scene.resolved.yaml and the progress line.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "wetcd/app/state.hpp"
#include "wetcd/core/wall_box.hpp"
#include "wetcd/parallel/communicator.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd {

struct WalledSample {
  WallBox box;
  int axial_axis = 2;              // the axis of the strain-rate wall, else z
  int axial_wall = -1;             // the box's (first) strain-rate wall, else the upper wall of z
  bool strain_rate_driven = false;  // whether the axial wall is a strain-rate wall
  std::array<int, 4> lateral_walls{};  // the walls of the two other axes
  // Of all grains, summed in id order at set-up: the same on every rank count and restart.
  double grain_volume = 0;
  double mean_radius = 0;
  double density = 0;
};

// The sample of a scene whose walls close a box, else nullopt. At set-up, while every rank
// holds all grains in id order (before they are spread over the ranks), or, with `spread`, while
// its ranks hold the blocks of a checkpoint read in blocks (in id order; collective then).
std::optional<WalledSample> find_walled_sample(const scene::Scene& scene, const SimulationState& state,
                                               const parallel::Communicator* spread = nullptr);

std::vector<std::string> walled_series_columns();
// The columns' values. The walls are the same on every rank and their forces are already summed
// over the ranks (contact solve), so this is no collective.
void append_walled_series(const WalledSample& sample, const std::vector<Wall>& walls, std::vector<double>& row);

// (L0 - L) / L0 along the axial axis (compression > 0), from the walls' initial and present points.
double axial_strain(const WalledSample& sample, const std::vector<Wall>& walls);

// Normal stress the grains put on wall k (its normal load over the present area, compression > 0).
double wall_stress(const WalledSample& sample, const std::vector<Wall>& walls, int k);

// I = R_strain r sqrt(rho / sigma_3): the strain rate of the axial wall, the mean radius, the
// grain density and the mean stress the four lateral walls hold (their walls[].stress). nullopt
// unless the axial wall is a strain-rate wall and the lateral walls are stress walls with
// stresses > 0.
std::optional<double> inertial_number(const WalledSample& sample, const std::vector<Wall>& walls);

// Comment lines for scene.resolved.yaml (they keep it a valid scene): the mean radius, grain
// volume and, where defined, the inertial number.
std::string walled_sample_notes(const WalledSample& sample, const std::vector<Wall>& walls);

}  // namespace wetcd
