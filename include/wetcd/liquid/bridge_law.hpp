#pragma once
// Force, rupture distance and Laplace pressure of one liquid bridge between grains of radii
// R1, R2 (R = 2 R1 R2 / (R1 + R2), the harmonic mean), for the pendular model.
//   force and rupture: the closed forms of Willett et al. (2000) (fast mode) or the
//     Young-Laplace table (accurate mode);
//   pressure, filling angle and the volume at a pressure: always the Young-Laplace table (Willett
//     gives neither).
// Below the table's smallest volume the small-bridge similarity of the toroidal solution is
// used (axial lengths scale with sqrt(V/R), the pressure with sqrt(R/V), the filling angle with
// (V/R^3)^(1/4)); gaps beyond the table's rupture gap (of the similar bridge, below the table)
// take the values at that gap.
#include <memory>

#include "wetcd/liquid/bridge_table.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd::liquid {

// Harmonic mean radius of a pair.
inline double pair_radius(double r1, double r2) { return 2 * r1 * r2 / (r1 + r2); }

class BridgeLaw {
 public:
  // `table` may be null when the scene needs no pressure and no table force.
  BridgeLaw(const scene::LiquidSpec& spec, std::shared_ptr<const BridgeTable> table);

  // Surface gap at which a bridge of volume v ruptures (criterion d3).
  double rupture_gap(double volume, double radius) const;
  // Attraction (> 0) at surface gap s (s <= 0: at contact); 0 below the threshold volume.
  double force(double volume, double gap, double radius) const;
  // Laplace pressure (inside minus outside; < 0 for concave bridges).
  double pressure(double volume, double gap, double radius) const;
  // dP/dV at fixed gap (central difference).
  double pressure_slope(double volume, double gap, double radius) const;
  // Half angle psi (radians) of the wetted cap seen from the centre of a sphere of radius R, the
  // contact line at radius R sin psi (for unequal grains: of the equal-sphere bridge of the
  // pair's R).
  double filling_angle(double volume, double gap, double radius) const;
  // The inverse of pressure() at fixed gap (s <= 0: at contact): the volume of the bridge whose
  // Laplace pressure is `pressure`, on the rising side of P(V) (VolumeAtPressure in
  // bridge_table.hpp: no_bridge where the pressure lies below the least any bridge at this gap
  // holds; beyond_table where only a bridge above the table's largest volume could hold it; never
  // below_table, the similarity continuing below the table). pressure(volume, gap, radius) then
  // returns `pressure` to 1e-14 (|P| + gamma sqrt(R/V)) (docs/YOUNG_LAPLACE.md), within the
  // rupture gap of pressure()'s own bridge (below the table the similar bridge's, which is
  // shorter than rupture_gap()). Not limited to max_volume(). Throws RuntimeFailure where
  // pressure() does (contact angle outside the table, arguments not finite).
  VolumeAtPressure volume_at_pressure(double pressure, double gap, double radius) const;
  // The largest volume a bridge may hold (V_max R^3).
  double max_volume(double radius) const { return volume_within(spec_.max_bridge_volume, radius); }
  // The largest volume the table covers for this radius.
  double table_volume_limit(double radius) const { return volume_within(table_->axes().volume.back(), radius); }
  // v R^3, lowered by the ulps that keep its own scaled volume (V / R^3, as the law reads a
  // volume) at or below v: (v R^3) / R^3 can exceed v by rounding, and a bridge held at a limit
  // would then be beyond it (a 20 000-grain funicular run failed so at its first step).
  static double volume_within(double v, double radius);

  // Willett et al. (2000), the closed forms of the fast mode (dimensionless: R = 1, gamma = 1).
  static double willett_force(double volume, double gap, double theta);
  static double willett_rupture_gap(double volume, double theta);

 private:
  // Where the table is read for a bridge of volume v at gap g (dimensionless): at (v, g) itself,
  // or below the table's smallest volume at that volume and the gap stretched by
  // sqrt(V_min / v) (the similar bridge). Throws RuntimeFailure beyond the table.
  struct TablePoint {
    double volume, gap, stretch;
  };
  TablePoint table_point(double v, double g) const;
  double table_pressure(double v, double g) const;  // dimensionless
  scene::LiquidSpec spec_;
  std::shared_ptr<const BridgeTable> table_;
  double cos_theta_;
};

}  // namespace wetcd::liquid
