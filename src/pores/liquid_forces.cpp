#include "wetcd/pores/liquid_forces.hpp"

#include <cmath>

namespace wetcd::pores {

namespace {
Vec3 unit(Vec3 v) { return (1.0 / norm(v)) * v; }
}  // namespace

Vec3 cone_patch_vector_area(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  // The patch and the cone's three flat sides (circular sectors of radius 1) close a surface:
  // the patch's vector area is minus the sides' outward ones, i.e. sum of (theta/2) nu_inward.
  const std::array<Vec3, 3> u{unit(b - a), unit(c - a), unit(d - a)};
  Vec3 s{};
  for (int k = 0; k < 3; ++k) {
    const Vec3 u1 = u[k], u2 = u[(k + 1) % 3], u3 = u[(k + 2) % 3];
    const Vec3 n = cross(u1, u2);
    const double sin_t = norm(n);
    if (!(sin_t > 0)) continue;  // a degenerate side has no area
    const double theta = std::atan2(sin_t, dot(u1, u2));
    Vec3 nu = (1.0 / sin_t) * n;
    if (dot(nu, u3) < 0) nu = -nu;
    s = s + (0.5 * theta) * nu;
  }
  return s;
}

std::array<Vec3, 3> meniscus_grain_forces(const Throat& t, Vec3 T, double pressure) {
  std::array<Vec3, 3> f{};
  for (int i = 0; i < 3; ++i) {
    const Vec3 to_t = T - t.p[i];
    const double lt = norm(to_t);
    if (!(lt > 0) || !(t.R[i] > 0)) continue;
    const Vec3 e = (1.0 / lt) * to_t;
    const Vec3 C = t.p[i] + t.R[i] * e;
    Vec3 A[2];
    for (int m = 0; m < 2; ++m) {
      const int j = (i + 1 + m) % 3;
      const Vec3 dij = t.p[j] - t.p[i];
      const double d = norm(dij);
      const double s = (d * d + t.R[i] * t.R[i] - t.R[j] * t.R[j]) / (2 * d);  // radical plane
      A[m] = t.p[i] + (s / d) * dij;
    }
    const double area = 0.5 * norm(cross(A[0] - C, A[1] - C));
    f[i] = (-pressure * area) * e;
  }
  return f;
}

}  // namespace wetcd::pores
