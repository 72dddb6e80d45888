// The plane wall: the half-space on the side of its normal. With walls[].r_min / r_max it is
// the annulus r_min <= rho < r_max of the distance rho from the z axis through its point (a
// part of a split floor, chapter Sec. 2.2), and with walls[].angular_velocity it turns about
// that axis; both need a normal along z, so that the turning plane stays in itself.
#include <algorithm>
#include <cmath>

#include "wetcd/contact/wall_shapes.hpp"
#include "wetcd/core/wall_box.hpp"

namespace wetcd {

namespace {

bool annular(const Wall& w) { return w.r_min > 0 || w.r_max < std::numeric_limits<double>::infinity(); }

// Whether a centre at offset (dx, dy) from the axis lies in the annulus (squares: no root).
bool in_annulus(const Wall& w, double dx, double dy) {
  const double rho2 = dx * dx + dy * dy;
  return rho2 >= w.r_min * w.r_min && rho2 < w.r_max * w.r_max;
}

void check(const scene::WallSpec& s, const WallKeyFail& fail) {
  if (!s.has_normal) fail("normal", "missing (required for shape plane)");
  if (s.has_radius) fail("radius", "only a wall of shape cylinder has a radius");
  if (!s.side.empty()) fail("side", "only a wall of shape cylinder has a side");
  const bool axis = s.has_r_min || s.has_r_max || s.angular_velocity != 0;
  if (axis && normal_axis(s.normal) != 2)
    fail("normal", "a plane with r_min, r_max or angular_velocity needs a normal along z ([0, 0, 1] or [0, 0, -1])");
  if (s.has_r_min && s.has_r_max && !(s.r_min < s.r_max))
    fail("r_max", "expected a value > r_min = " + std::to_string(s.r_min) + ", got " + std::to_string(s.r_max));
  if ((s.has_r_min || s.has_r_max) && s.glue_depth > 0)
    fail("glue_depth", "grains are glued to whole planes only (no r_min, r_max)");
}

void configure(const scene::WallSpec& s, Wall& w) {
  if (s.has_r_min) w.r_min = s.r_min;
  if (s.has_r_max) w.r_max = s.r_max;
  w.angular_velocity = s.angular_velocity;
  w.has_axis = s.has_r_min || s.has_r_max || s.angular_velocity != 0;
}

void detect(const Wall& wall, std::uint32_t index, const Particles& p, double margin, WallContactSet& out) {
  const bool cut = annular(wall), turns = wall.angular_velocity != 0;
  const double omega = wall.angular_velocity;
  for (std::size_t i = 0; i < p.owned; ++i) {
    if (p.inv_mass[i] == 0 && wall.inv_mass() == 0) continue;
    const double gap = (p.x[i] - wall.point.x) * wall.normal.x + (p.y[i] - wall.point.y) * wall.normal.y +
                       (p.z[i] - wall.point.z) * wall.normal.z - p.radius[i];
    if (gap >= margin) continue;
    const double dx = p.x[i] - wall.point.x, dy = p.y[i] - wall.point.y;
    if (cut && !in_annulus(wall, dx, dy)) continue;
    const std::size_t m = out.size();
    out.resize(m + 1);
    out.wall[m] = index;
    out.particle[m] = std::uint32_t(i);
    out.gap[m] = gap;
    out.nx[m] = wall.normal.x, out.ny[m] = wall.normal.y, out.nz[m] = wall.normal.z;
    // (a plane that does not turn moves with its velocity alone: exact zeros)
    out.vx[m] = turns ? -omega * dy : 0.0;
    out.vy[m] = turns ? omega * dx : 0.0;
    out.lx[m] = dx, out.ly[m] = dy;  // the normal is along z where the lever counts
    out.rx[m] = out.ry[m] = out.rz[m] = 0;
  }
}

double max_overlap(const Wall& wall, std::uint32_t index, const Particles& p, const WallContactSet& w) {
  double worst = 0;
  for (std::size_t k = 0; k < w.size(); ++k) {
    if (w.wall[k] != index) continue;
    const std::uint32_t i = w.particle[k];
    const double gap = dot(p.position(i) - wall.point, wall.normal) - p.radius[i];
    worst = std::max(worst, -gap);
  }
  return worst;
}

double gap(const Wall& wall, const Vec3& x, double r) {
  if (annular(wall) && !in_annulus(wall, x.x - wall.point.x, x.y - wall.point.y))
    return std::numeric_limits<double>::infinity();
  return dot(x - wall.point, wall.normal) - r;
}

double series_position(const Wall& w) { return w.normal_position(); }
// (0 - x: no negative zero) compressive load on the wall
double series_load(const Wall& w) { return 0.0 - dot(w.force, w.normal); }

}  // namespace

WallShapeEntry plane_wall_shape() {
  return {"plane",
          "the half-space on the side of walls[].normal; with r_min / r_max an annulus about the z axis through "
          "walls[].point, turning about it at walls[].angular_velocity",
          check, configure, detect, max_overlap, gap, series_position, series_load};
}

}  // namespace wetcd
