// Haines menisci in pore throats and the instability criteria; see docs/MENISCI.md for the
// derivations (equation numbers M1..M11 below refer to it).
#include "wetcd/pores/meniscus.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "wetcd/core/errors.hpp"

namespace wetcd::pores {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool positive_finite(double v) { return std::isfinite(v) && v > 0; }

void require_contact_angle(double theta) {
  if (!(theta >= 0 && theta <= kPi / 2)) {
    throw InputError("meniscus: contact angle must lie in [0, pi/2] (radians), got " + std::to_string(theta));
  }
}

double angle_between(Vec3 u, Vec3 v) { return std::atan2(norm(cross(u, v)), dot(u, v)); }

// The face in its own orthonormal frame: origin p0, e1 along p0->p1, e2 in the plane, n into B.
// In-plane coordinates: p1 = (b, 0), p2 = (cx, cy) with cy > 0 or < 0 (never 0).
struct FaceFrame {
  Vec3 origin, e1, e2, n;
  double b, cx, cy;
};

FaceFrame face_frame(const Throat& t) {
  for (int i = 0; i < 3; ++i) {
    if (!positive_finite(t.R[i])) throw InputError("meniscus: throat radii must be finite and > 0");
  }
  const Vec3 u = t.p[1] - t.p[0], v = t.p[2] - t.p[0];
  const Vec3 area_normal = cross(u, v);
  const double twice_area = norm(area_normal), b = norm(u);
  // Collinear (or coincident) centres span no face.
  if (!(twice_area > 1e-12 * dot(u, u) + 1e-12 * dot(v, v)) || !std::isfinite(twice_area)) {
    throw InputError("meniscus: throat centres are collinear");
  }
  FaceFrame f;
  f.origin = t.p[0];
  f.n = (1.0 / twice_area) * area_normal;
  const double side = dot(f.n, t.normal_into_gas);
  if (!(std::abs(side) > 0) || !std::isfinite(side)) {
    throw InputError("meniscus: normal_into_gas lies in the face plane");
  }
  if (side < 0) f.n = -f.n;
  f.e1 = (1.0 / b) * u;
  f.e2 = cross(f.n, f.e1);
  f.b = b;
  f.cx = dot(v, f.e1);
  f.cy = dot(v, f.e2);
  return f;
}

// In-plane foot T(r) = T0 + r cos(theta) W of the meniscus centre (Eq. M2: T is affine in r).
// Coordinates in the face frame.
struct FootLine {
  double x0, y0, x1, y1;
};

FootLine foot_line(const Throat& t, const FaceFrame& f) {
  const double r0 = t.R[0], r1 = t.R[1], r2 = t.R[2];
  FootLine l;
  l.x0 = (r0 * r0 - r1 * r1 + f.b * f.b) / (2 * f.b);
  l.x1 = (r0 - r1) / f.b;
  l.y0 = (r0 * r0 - r2 * r2 + f.cx * f.cx + f.cy * f.cy - 2 * f.cx * l.x0) / (2 * f.cy);
  l.y1 = ((r0 - r2) - f.cx * l.x1) / f.cy;
  return l;
}

// a = min_i |p_i T| - R_i with T = (x, y) in the face frame; also the distances |p_i T|.
double free_disc_radius(const Throat& t, const FaceFrame& f, double x, double y, std::array<double, 3>& dist) {
  dist[0] = std::hypot(x, y);
  dist[1] = std::hypot(x - f.b, y);
  dist[2] = std::hypot(x - f.cx, y - f.cy);
  double a = kInf;
  for (int i = 0; i < 3; ++i) a = std::min(a, dist[i] - t.R[i]);
  return a;
}

}  // namespace

double meniscus_cylinder_volume(double a, double h, double r) {
  if (!(a >= 0) || !(r >= a) || !std::isfinite(r) || !std::isfinite(h)) {
    throw InputError("meniscus_cylinder_volume: needs 0 <= a <= r, finite h");
  }
  // r^3 - s^3 = (r - s)(r^2 + rs + s^2) with r - s = a^2 / (r + s): no cancellation for a << r.
  const double s = std::sqrt((r - a) * (r + a));
  if (r + s == 0) return 0;
  return kPi * a * a * (h - (2.0 / 3.0) * (r * r + r * s + s * s) / (r + s));
}

Meniscus place_meniscus(const Throat& throat, double r_men, double contact_angle) {
  if (!positive_finite(r_men)) throw InputError("place_meniscus: r_men must be finite and > 0");
  require_contact_angle(contact_angle);
  const FaceFrame f = face_frame(throat);
  const FootLine l = foot_line(throat, f);
  const double c = std::cos(contact_angle), s = std::sin(contact_angle);

  Meniscus m;
  m.radius = r_men;
  m.normal = f.n;
  // Eq. M1-M3: the foot T and the height h of the point at distance d_i from p_i.
  const double x = l.x0 + r_men * c * l.x1, y = l.y0 + r_men * c * l.y1;
  const double d0_sq = throat.R[0] * throat.R[0] + r_men * r_men + 2 * throat.R[0] * r_men * c;
  double h_sq = d0_sq - x * x - y * y;
  // h^2 is a difference of terms of size d0^2: within its rounding, h = 0 (so that the entry
  // radius itself gives a meniscus).
  if (std::abs(h_sq) <= 16 * kEps * d0_sq) h_sq = 0;
  const double h = h_sq >= 0 ? std::sqrt(h_sq) : -std::sqrt(-h_sq);
  m.axis_point = f.origin + x * f.e1 + y * f.e2;
  m.height_centre = h;
  m.height_axis = h - r_men;
  m.centre = m.axis_point + h * f.n;

  std::array<double, 3> dist{};
  const double a = free_disc_radius(throat, f, x, y, dist);
  m.cylinder_radius = a;
  double a_clamped = a;
  // r >= a follows from h^2 >= 0 (docs/MENISCI.md, M5); the test only guards against round-off.
  m.exists = h_sq >= 0 && a > 0 && r_men >= a * (1 - 64 * kEps);
  if (m.exists) a_clamped = std::min(a, r_men);
  if (!m.exists) return m;
  for (int i = 0; i < 3; ++i) {
    // Eq. M4: direction of M seen from p_i minus the half angle delta_i of the contact circle,
    // tan delta_i = r sin(theta) / (R_i + r cos(theta)).
    m.filling_angle[i] = std::atan2(h, dist[i]) - std::atan2(r_men * s, throat.R[i] + r_men * c);
  }
  m.cylinder_radius = a_clamped;
  m.volume = meniscus_cylinder_volume(a_clamped, h, r_men);
  return m;
}

double entry_radius(const Throat& throat, double contact_angle) {
  require_contact_angle(contact_angle);
  const FaceFrame f = face_frame(throat);
  const FootLine l = foot_line(throat, f);
  const double c = std::cos(contact_angle);
  const double r0 = throat.R[0];
  // Eq. M7: h^2(r) = alpha r^2 + beta r + gamma.
  const double alpha = 1 - c * c * (l.x1 * l.x1 + l.y1 * l.y1);
  const double beta = 2 * c * (r0 - (l.x0 * l.x1 + l.y0 * l.y1));
  const double gamma = r0 * r0 - l.x0 * l.x0 - l.y0 * l.y0;
  // gamma >= 0: the foot at r = 0 (radical centre) lies inside all three circles, a <= 0: closed.
  if (gamma >= 0) return kInf;
  const double disc = beta * beta - 4 * alpha * gamma;
  if (disc < 0) return kInf;
  double r;
  if (beta >= 0) {
    r = -2 * gamma / (beta + std::sqrt(disc));  // the smaller positive root, any alpha
  } else if (alpha > 0) {
    r = (std::sqrt(disc) - beta) / (2 * alpha);
  } else {
    return kInf;  // h^2 < 0 for every r > 0
  }
  std::array<double, 3> dist{};
  const double a = free_disc_radius(throat, f, l.x0 + r * c * l.x1, l.y0 + r * c * l.y1, dist);
  return a > 0 ? r : kInf;
}

double meniscus_volume_eq7(double v_cyl, std::span<const double> bridge_volumes, double epsilon) {
  if (bridge_volumes.size() > 3) throw InputError("meniscus_volume_eq7: a meniscus has at most 3 bridges");
  if (!std::isfinite(v_cyl) || !std::isfinite(epsilon)) throw InputError("meniscus_volume_eq7: not finite");
  double sum = 0;
  for (double v : bridge_volumes) {
    if (!(v >= 0) || !std::isfinite(v)) throw InputError("meniscus_volume_eq7: bridge volumes must be >= 0");
    sum += v;
  }
  return v_cyl + (0.5 + epsilon) * sum;
}

double laplace_pressure(double surface_tension, double r_men) {
  if (!positive_finite(surface_tension) || !(r_men > 0)) {
    throw InputError("laplace_pressure: needs surface tension > 0 and r_men > 0");
  }
  return -2 * surface_tension / r_men;  // r_men = +inf gives -0: the flat interface
}

double meniscus_radius_for_pressure(double surface_tension, double pressure) {
  if (!positive_finite(surface_tension) || std::isnan(pressure)) {
    throw InputError("meniscus_radius_for_pressure: needs surface tension > 0 and a pressure");
  }
  if (pressure >= 0) return kInf;
  return -2 * surface_tension / pressure;
}

double face_edge_angle(const Throat& throat, const Meniscus& meniscus, int grain, Vec3 fourth_centre) {
  if (grain < 0 || grain > 2) throw InputError("face_edge_angle: grain must be 0, 1 or 2");
  const Vec3 pi = throat.p[grain];
  return angle_between(meniscus.axis_point - pi, fourth_centre - pi);
}

CriterionResult imbibition_i2_melrose(const Throat& throat, const Meniscus& meniscus, int grain,
                                      Vec3 fourth_centre, double bridge_opening_angle) {
  if (!meniscus.exists) throw InputError("imbibition_i2_melrose: the meniscus does not exist");
  if (!(bridge_opening_angle >= 0) || !(bridge_opening_angle <= kPi)) {
    throw InputError("imbibition_i2_melrose: bridge opening angle must lie in [0, pi]");
  }
  const double phi = face_edge_angle(throat, meniscus, grain, fourth_centre);
  const double margin = meniscus.filling_angle[grain] + 0.5 * bridge_opening_angle - phi;
  return {margin > 0, margin};
}

namespace {

// A constraint on the circle x(t) = c0 + rho (cos t e + sin t f): A cos t + B sin t + C >= 0.
struct ArcConstraint {
  double A, B, C;
  double at(double t) const { return A * std::cos(t) + B * std::sin(t) + C; }
};

}  // namespace

bool imbibition_i3_menisci_touch(const PoreBody& gas_cell, const Meniscus& first, const Meniscus& second) {
  if (!first.exists || !second.exists) throw InputError("imbibition_i3_menisci_touch: a meniscus does not exist");
  const Vec3 m1 = first.centre, m2 = second.centre;
  const double r1 = first.radius, r2 = second.radius;
  const Vec3 d = m2 - m1;
  const double dist = norm(d);
  // Eq. M10: the spheres meet along a circle (a point when tangent); none: no common point.
  if (!(dist > 0) || dist > r1 + r2 || dist < std::abs(r1 - r2)) return false;
  const Vec3 u = (1.0 / dist) * d;
  const double along = (dist * dist + r1 * r1 - r2 * r2) / (2 * dist);
  const double rho = std::sqrt(std::max(0.0, r1 * r1 - along * along));
  const Vec3 c0 = m1 + along * u;
  // Orthonormal e, f perpendicular to u.
  const Vec3 helper = std::abs(u.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 e = (1.0 / norm(cross(u, helper))) * cross(u, helper);
  const Vec3 fv = cross(u, e);

  std::array<ArcConstraint, 10> g{};
  int count = 0;
  auto linear = [&](Vec3 normal, Vec3 point) {  // (x - point).normal >= 0
    g[count++] = {rho * dot(e, normal), rho * dot(fv, normal), dot(c0 - point, normal)};
  };
  // Inside B's tetrahedron: one half-space per face, normal towards the opposite vertex.
  double scale = r1 + r2;
  for (int k = 0; k < 4; ++k) {
    const Vec3 a = gas_cell.p[(k + 1) % 4], b = gas_cell.p[(k + 2) % 4], cc = gas_cell.p[(k + 3) % 4];
    Vec3 nf = cross(b - a, cc - a);
    const double len = norm(nf);
    if (!(len > 0)) throw InputError("imbibition_i3_menisci_touch: degenerate pore body");
    nf = (1.0 / len) * nf;
    if (dot(gas_cell.p[k] - a, nf) < 0) nf = -nf;
    linear(nf, a);
    scale = std::max(scale, norm(gas_cell.p[k] - gas_cell.p[0]));
  }
  // On the central cap of each meniscus, the part of its sphere within its cylinder of radius a:
  // on the sphere, distance from the axis <= a and facing A  <=>  (M_k - x).n_k >= sqrt(r^2 - a^2).
  for (const Meniscus* m : {&first, &second}) {
    const double a = m->cylinder_radius, r = m->radius;
    const Vec3 n = m->normal;
    g[count++] = {-rho * dot(e, n), -rho * dot(fv, n), dot(m->centre - c0, n) - std::sqrt((r - a) * (r + a))};
  }
  // Outside each grain: (|x - p|^2 - R^2) / (2R) >= 0, linear in cos t, sin t on the circle.
  for (int k = 0; k < 4; ++k) {
    const Vec3 w = c0 - gas_cell.p[k];
    const double rk = gas_cell.R[k];
    g[count++] = {rho * dot(e, w) / rk, rho * dot(fv, w) / rk, (dot(w, w) + rho * rho - rk * rk) / (2 * rk)};
  }

  // Feasible set = intersection of arcs. Its boundary points are roots of single constraints, so
  // testing every root (touching) and every midpoint between consecutive roots decides it.
  std::array<double, 2 * 10 + 1> t{};
  int nt = 0;
  for (int k = 0; k < count; ++k) {
    const double amp = std::hypot(g[k].A, g[k].B);
    if (!(amp > 0) || amp < std::abs(g[k].C)) continue;
    const double phase = std::atan2(g[k].B, g[k].A), half = std::acos(std::clamp(-g[k].C / amp, -1.0, 1.0));
    for (double root : {phase - half, phase + half}) {
      double w = std::fmod(root, 2 * kPi);
      if (w < 0) w += 2 * kPi;
      t[nt++] = w;
    }
  }
  if (nt == 0) t[nt++] = 0;
  std::sort(t.begin(), t.begin() + nt);
  const double tolerance = 1e-12 * scale;
  auto feasible = [&](double angle, double tol) {
    for (int k = 0; k < count; ++k) {
      if (g[k].at(angle) < -tol) return false;
    }
    return true;
  };
  for (int i = 0; i < nt; ++i) {
    const double next = i + 1 < nt ? t[i + 1] : t[0] + 2 * kPi;
    if (feasible(t[i], tolerance) || feasible(0.5 * (t[i] + next), 0)) return true;
  }
  return false;
}

bool gas_trapped(const std::array<bool, 4>& meniscus_on_face) {
  return std::all_of(meniscus_on_face.begin(), meniscus_on_face.end(), [](bool b) { return b; });
}

CriterionResult imbibition_i4_grain_touch(const Meniscus& meniscus, Vec3 fourth_centre, double fourth_radius,
                                          double contact_angle) {
  if (!meniscus.exists) throw InputError("imbibition_i4_grain_touch: the meniscus does not exist");
  if (!positive_finite(fourth_radius)) throw InputError("imbibition_i4_grain_touch: radius must be > 0");
  require_contact_angle(contact_angle);
  const double r = meniscus.radius, rl = fourth_radius;
  const double touch = std::sqrt(rl * rl + r * r + 2 * rl * r * std::cos(contact_angle));  // M1 for grain l
  const double margin = touch - norm(meniscus.centre - fourth_centre);
  return {margin >= 0, margin};
}

double throat_reference_radius(const Throat& throat) {
  double inverse_sum = 0;
  for (double r : throat.R) {
    if (!positive_finite(r)) throw InputError("throat_reference_radius: radii must be > 0");
    inverse_sum += 1 / r;
  }
  return 3 / inverse_sum;
}

CriterionResult drainage_d1_thin_meniscus(const Throat& throat, const Meniscus& meniscus, double lambda) {
  if (!(lambda >= 0) || !std::isfinite(lambda)) throw InputError("drainage_d1: lambda must be >= 0");
  const double margin = lambda * throat_reference_radius(throat) - meniscus.height_axis;
  return {margin > 0, margin};
}

CriterionResult drainage_d2_centre_on_face(const Meniscus& meniscus) {
  // h = 0 exactly (the entry radius) is the marginal, still stable meniscus, so that a cell set to
  // its entry pressure keeps its menisci; any smaller radius has no meniscus (h < 0 continued).
  const double margin = -meniscus.height_centre;
  return {margin > 0, margin};
}

}  // namespace wetcd::pores
