#pragma once
// A liquid bridge between two equal spheres, axisymmetric about the line of centres
// (chapter Sec. 3.2, Eq. 3). Everything here is dimensionless: sphere radius R = 1 and
// surface tension gamma = 1; volume is V/R^3, gap the full surface gap s/R, theta the contact
// angle in radians, pressure the Laplace pressure (inside minus outside) in units of gamma/R,
// force the attraction between the spheres in units of gamma R (> 0 pulls them together).
#include <numbers>
#include <vector>

namespace wetcd::liquid {

// The solver is validated for contact angles up to 70 deg (V/R^3 from 1e-8 to 0.5); beyond,
// the family of bridges changes character (repulsive, convex bridges) and it is not.
inline constexpr double kLargestContactAngle = 70 * std::numbers::pi / 180;

struct BridgeShape {
  bool exists = false;       // false: no bridge of this volume at this gap (beyond rupture)
  double volume = 0;         // of the liquid, excluding the sphere caps it wets
  double pressure = 0;       // inside minus outside
  double force = 0;          // 2 pi y0 - pi y0^2 pressure, y0 the neck radius
  double neck_radius = 0;    // y at the mid plane
  double filling_angle = 0;  // half angle of the wetted cap, seen from a sphere's centre
};

// The toroidal (circular-arc meridian) approximation of Fisher (1926) for the given
// filling angle: the closed form against which the numerical solution is checked for small
// bridges. exists = false where the arc would cross the axis (neck radius r2 <= 0).
BridgeShape toroidal_bridge_at_filling_angle(double filling_angle, double gap, double theta);
// Same, for a given volume (the filling angle found by bisection); exists = false when no
// toroidal bridge at this gap holds the volume.
BridgeShape toroidal_bridge(double volume, double gap, double theta);

// Numerical solution of the Young-Laplace equation: shooting on the meridian profile between
// the mid plane (horizontal at the neck, by symmetry) and the three-phase line (contact-angle
// condition), the pressure the unknown for a given neck radius; see young_laplace.cpp and
// docs/YOUNG_LAPLACE.md. At a given gap the bridges form a one-parameter family (neck radius);
// the functions below pick from it:
// - at a filling angle: the bridge with the thicker neck (the branch that continues the bridges
//   between touching spheres); absent below the smallest filling angle of the family;
// - at a volume: the stable bridge, the thicker-necked of the two that share a volume (absent
//   beyond rupture, where the family's smallest volume exceeds the given one).
// Arguments outside volume > 0, gap >= 0, theta in [0, kLargestContactAngle], filling angle in
// (0, pi/2), or not finite, throw std::invalid_argument (here and in the toroidal functions). A
// bridge the solver cannot find (beyond rupture, or one that would wet more than a hemisphere)
// comes back with exists = false.
BridgeShape young_laplace_bridge_at_filling_angle(double filling_angle, double gap, double theta);
BridgeShape young_laplace_bridge(double volume, double gap, double theta);
// The largest gap at which a bridge of this volume still exists (rupture distance s_c/R): the gap
// at which the smallest volume of the family reaches the given one. Throws std::invalid_argument
// as above, wetcd::RuntimeFailure when the fold cannot be found (not seen for V in [1e-8, 0.5],
// theta in [0, 70 deg]).
double young_laplace_rupture_gap(double volume, double theta);

// The rupture point: the largest gap and the marginal bridge there (the fold of the family).
struct BridgeRupture {
  double gap = 0;
  BridgeShape bridge;
};
BridgeRupture young_laplace_rupture(double volume, double theta);
// Stable bridges of one volume at the given gaps (increasing, in [0, rupture.gap]; rupture from
// young_laplace_rupture for the same volume and angle), each search started from the last
// solution: the same bridges as young_laplace_bridge, found faster (the table generator).
std::vector<BridgeShape> young_laplace_bridges_at_gaps(double volume, double theta,
                                                       const std::vector<double>& gaps,
                                                       const BridgeRupture& rupture);

}  // namespace wetcd::liquid
