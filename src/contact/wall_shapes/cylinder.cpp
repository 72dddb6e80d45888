// The cylinder wall: an infinite circular cylinder coaxial with z through walls[].point, of
// radius walls[].radius, holding the grains inside or outside it (walls[].side), turning about
// its axis at walls[].angular_velocity (the inner cylinder and the fixed outer wall of the
// split-bottom cell, chapter Sec. 2.2). A grain at distance rho from the axis has the gap
// R - rho - r inside (rho - R - r outside) and the radial normal towards its centre; the wall's
// material velocity at the contact is omega e_z x (R e_rho).
#include <algorithm>
#include <cmath>

#include "wetcd/contact/wall_shapes.hpp"

namespace wetcd {

namespace {

void check(const scene::WallSpec& s, const WallKeyFail& fail) {
  if (!s.has_radius) fail("radius", "missing (required for shape cylinder)");
  if (s.side.empty()) fail("side", "missing (required for shape cylinder: inside or outside)");
  if (s.has_normal) fail("normal", "a cylinder is coaxial with z and has no normal");
  if (s.has_r_min) fail("r_min", "only a plane has r_min");
  if (s.has_r_max) fail("r_max", "only a plane has r_max");
  if (s.stress_controlled) fail("stress", "a cylinder is kinematic (it turns, it does not move)");
  if (s.strain_rate_controlled) fail("strain_rate", "a cylinder is kinematic (it turns, it does not move)");
  if (!(s.velocity.x == 0 && s.velocity.y == 0 && s.velocity.z == 0))
    fail("velocity", "expected [0, 0, 0] for a cylinder (it turns about its axis: angular_velocity)");
  if (s.glue_depth > 0) fail("glue_depth", "grains are glued to planes only");
}

void configure(const scene::WallSpec& s, Wall& w) {
  w.normal = {0, 0, 0};
  w.radius = s.radius;
  w.inside = s.side == "inside";
  w.angular_velocity = s.angular_velocity;
  w.has_axis = true;
}

// Gap of a centre at offset (dx, dy) from the axis, and its distance rho from it.
inline double radial_gap(const Wall& w, double dx, double dy, double r, double& rho) {
  rho = std::sqrt(dx * dx + dy * dy);
  return w.inside ? w.radius - rho - r : rho - w.radius - r;
}

void detect(const Wall& wall, std::uint32_t index, const Particles& p, double margin, WallContactSet& out) {
  const double omega = wall.angular_velocity, side = wall.inside ? -1.0 : 1.0;
  for (std::size_t i = 0; i < p.owned; ++i) {
    if (p.inv_mass[i] == 0) continue;  // (the cylinder is immobile)
    const double dx = p.x[i] - wall.point.x, dy = p.y[i] - wall.point.y;
    double rho;
    const double gap = radial_gap(wall, dx, dy, p.radius[i], rho);
    if (gap >= margin || !(rho > 0)) continue;  // (a centre on the axis has no radial direction)
    const double ex = dx / rho, ey = dy / rho;
    const std::size_t m = out.size();
    out.resize(m + 1);
    out.wall[m] = index;
    out.particle[m] = std::uint32_t(i);
    out.gap[m] = gap;
    out.nx[m] = side * ex, out.ny[m] = side * ey, out.nz[m] = 0;
    out.lx[m] = wall.radius * ex, out.ly[m] = wall.radius * ey;
    out.vx[m] = -omega * out.ly[m], out.vy[m] = omega * out.lx[m];
    out.rx[m] = out.ry[m] = out.rz[m] = 0;
  }
}

double max_overlap(const Wall& wall, std::uint32_t index, const Particles& p, const WallContactSet& w) {
  double worst = 0;
  for (std::size_t k = 0; k < w.size(); ++k) {
    if (w.wall[k] != index) continue;
    const std::uint32_t i = w.particle[k];
    double rho;
    worst = std::max(worst, -radial_gap(wall, p.x[i] - wall.point.x, p.y[i] - wall.point.y, p.radius[i], rho));
  }
  return worst;
}

double gap(const Wall& wall, const Vec3& x, double r) {
  double rho;
  return radial_gap(wall, x.x - wall.point.x, x.y - wall.point.y, r, rho);
}

double series_position(const Wall& w) { return w.radius; }
double series_load(const Wall& w) { return w.normal_load; }

}  // namespace

WallShapeEntry cylinder_wall_shape() {
  return {"cylinder",
          "a circular cylinder coaxial with z through walls[].point, of walls[].radius, the grains on walls[].side "
          "(inside or outside), turning about its axis at walls[].angular_velocity; kinematic and fixed",
          check, configure, detect, max_overlap, gap, series_position, series_load};
}

}  // namespace wetcd
