// Geometry of pore bodies (tetrahedra of four spheres) and pore throats (triangles of three
// circles), chapter Sec. 3.3.1 and 3.4; definitions and their readings in docs/PORES.md.
#include "wetcd/pores/pore_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace wetcd::pores {

namespace {

constexpr double kPi = std::numbers::pi;

double triangle_area(Vec3 a, Vec3 b, Vec3 c) { return 0.5 * norm(cross(b - a, c - a)); }

// Interior angle at a of the triangle abc; atan2 keeps its digits near 0 and pi.
double angle_at(Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 u = b - a, v = c - a;
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

double signed_volume6(Vec3 a, Vec3 b, Vec3 c, Vec3 d) { return dot(b - a, cross(c - a, d - a)); }

// Closest point of the triangle abc to p (Voronoi regions of the vertices, edges and face).
Vec3 closest_point_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + (vb * denom) * ab + (vc * denom) * ac;
}

// Clearance of the point x of the throat plane: distance to the nearest of the three circles'
// rims, negative inside a circle (2-D coordinates in the face frame).
struct Point2 {
  double x = 0, y = 0;
};

double clearance(Point2 x, const std::array<Point2, 3>& q, const std::array<double, 3>& r) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double dx = x.x - q[i].x, dy = x.y - q[i].y;
    best = std::min(best, std::sqrt(dx * dx + dy * dy) - r[i]);
  }
  return best;
}

}  // namespace

double tetrahedron_volume(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  return std::abs(signed_volume6(a, b, c, d)) / 6.0;
}

// Van Oosterom & Strackee (1983): tan(Omega/2) = |R1.(R2 x R3)| /
// (r1 r2 r3 + (R1.R2) r3 + (R1.R3) r2 + (R2.R3) r1); atan2 gives Omega in [0, 2 pi).
double solid_angle(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  const Vec3 r1 = b - a, r2 = c - a, r3 = d - a;
  const double l1 = norm(r1), l2 = norm(r2), l3 = norm(r3);
  const double numerator = std::abs(dot(r1, cross(r2, r3)));
  const double denominator = l1 * l2 * l3 + dot(r1, r2) * l3 + dot(r1, r3) * l2 + dot(r2, r3) * l1;
  return 2.0 * std::atan2(numerator, denominator);
}

double free_pore_volume(const std::array<Vec3, 4>& p, const std::array<double, 4>& r) {
  double solid = 0;
  for (int i = 0; i < 4; ++i) {
    const double omega = solid_angle(p[i], p[(i + 1) % 4], p[(i + 2) % 4], p[(i + 3) % 4]);
    solid += r[i] * r[i] * r[i] * omega / 3.0;
  }
  return tetrahedron_volume(p[0], p[1], p[2], p[3]) - solid;
}

double throat_free_area(const std::array<Vec3, 3>& p, const std::array<double, 3>& r) {
  double sectors = 0;
  for (int i = 0; i < 3; ++i)
    sectors += 0.5 * r[i] * r[i] * angle_at(p[i], p[(i + 1) % 3], p[(i + 2) % 3]);
  return triangle_area(p[0], p[1], p[2]) - sectors;
}

// r_c is the largest clearance over the triangle, max_x min_i (|x - p_i| - r_i). The maximum
// lies either at an interior point of equal clearance to all three circles (the Apollonius
// circle externally tangent to the three, the reading of Bryant et al.) or on an edge; edge
// candidates are the equal-clearance points of two circles and the end points (along an edge the
// clearances of its two circles are linear and the third is convex, so no other maximum exists).
// fallback = true when the winner is not an Apollonius circle inside the triangle, or when the
// circles cover the triangle (r_c = 0).
double throat_inscribed_radius(const std::array<Vec3, 3>& p, const std::array<double, 3>& r, bool& fallback) {
  // Orthonormal frame of the face plane, p0 at the origin, p1 on the first axis.
  const Vec3 d1 = p[1] - p[0], d2 = p[2] - p[0];
  const double l1 = norm(d1);
  const Vec3 e1 = (1.0 / l1) * d1;
  const Vec3 n = cross(d1, d2);
  const double nn = norm(n);
  std::array<Point2, 3> q{};
  q[1] = {l1, 0};
  q[2] = {dot(d2, e1), 0};
  if (nn > 0) q[2].y = dot(d2, cross((1.0 / nn) * n, e1));

  double best = -std::numeric_limits<double>::infinity();
  bool best_is_apollonius = false;
  const double scale = std::max({l1, norm(d2), r[0], r[1], r[2]});

  // Apollonius: |x - q_i| = rho + r_i. Differences of the squared equations are linear in
  // (x, rho): 2 q_i.x + 2 rho (r_i - r_0) = |q_i|^2 - r_i^2 + r_0^2, i = 1, 2, so x = A + B rho,
  // and |A + B rho|^2 = (rho + r_0)^2 is a quadratic in rho.
  const double det = q[1].x * q[2].y - q[1].y * q[2].x;  // = l1 * q2.y, twice the area
  if (det > 1e-14 * scale * scale) {
    auto solve = [&](double b1, double b2) {  // [q1; q2] x = (b1, b2)
      return Point2{(b1 * q[2].y - b2 * q[1].y) / det, (q[1].x * b2 - q[2].x * b1) / det};
    };
    const double c1 = 0.5 * (q[1].x * q[1].x + q[1].y * q[1].y - r[1] * r[1] + r[0] * r[0]);
    const double c2 = 0.5 * (q[2].x * q[2].x + q[2].y * q[2].y - r[2] * r[2] + r[0] * r[0]);
    const Point2 A = solve(c1, c2);
    const Point2 Bm = solve(r[1] - r[0], r[2] - r[0]);
    const Point2 B{-Bm.x, -Bm.y};
    const double qa = B.x * B.x + B.y * B.y - 1.0;
    const double qb = 2.0 * (A.x * B.x + A.y * B.y - r[0]);
    const double qc = A.x * A.x + A.y * A.y - r[0] * r[0];
    double roots[2];
    int count = 0;
    if (std::abs(qa) <= 1e-14 * (std::abs(qb) / scale + std::abs(qc) / (scale * scale))) {
      if (qb != 0) roots[count++] = -qc / qb;
    } else {
      const double disc = qb * qb - 4.0 * qa * qc;
      if (disc >= 0) {
        const double h = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
        roots[count++] = h / qa;
        if (h != 0) roots[count++] = qc / h;
      }
    }
    for (int k = 0; k < count; ++k) {
      const double rho = roots[k];
      if (!std::isfinite(rho) || rho + r[0] < 0 || rho + r[1] < 0 || rho + r[2] < 0) continue;
      const Point2 x{A.x + B.x * rho, A.y + B.y * rho};
      // Barycentric coordinates in the triangle q0 q1 q2.
      const double w1 = (x.x * q[2].y - x.y * q[2].x) / det;
      const double w2 = (q[1].x * x.y - q[1].y * x.x) / det;
      const double w0 = 1.0 - w1 - w2;
      const double tol = -1e-12;
      if (w0 < tol || w1 < tol || w2 < tol) continue;
      const double value = clearance(x, q, r);
      if (value > best) {
        best = value;
        best_is_apollonius = true;
      }
    }
  }

  // Edge candidates.
  for (int j = 0; j < 3; ++j) {
    const int k = (j + 1) % 3, l = (j + 2) % 3;
    const double ux = q[k].x - q[j].x, uy = q[k].y - q[j].y;
    const double len = std::sqrt(ux * ux + uy * uy);
    if (!(len > 0)) continue;
    // Along the edge the clearance is at most min(t - r_j, len - t - r_k) <= (len - r_j - r_k)/2.
    if (0.5 * (len - r[j] - r[k]) <= best + 1e-13 * scale) continue;
    const Point2 u{ux / len, uy / len};
    const Point2 w{q[j].x - q[l].x, q[j].y - q[l].y};
    const double ww = w.x * w.x + w.y * w.y, wu = w.x * u.x + w.y * u.y;
    double ts[5];
    int nt = 0;
    ts[nt++] = 0;
    ts[nt++] = len;
    ts[nt++] = 0.5 * (len + r[j] - r[k]);  // equal clearance of j and k
    const double s = r[l] - r[j];           // |w + t u| = t + s
    if (wu - s != 0) ts[nt++] = (s * s - ww) / (2.0 * (wu - s));
    const double sk = len - r[k] + r[l];  // |w + t u| = sk - t
    if (wu + sk != 0) ts[nt++] = (sk * sk - ww) / (2.0 * (wu + sk));
    for (int i = 0; i < nt; ++i) {
      const double t = std::clamp(ts[i], 0.0, len);
      const double value = clearance({q[j].x + t * u.x, q[j].y + t * u.y}, q, r);
      // An Apollonius winner keeps its place against an edge point of equal clearance.
      if (value > best + 1e-13 * scale) {
        best = value;
        best_is_apollonius = false;
      }
    }
  }

  if (!(best > 0)) {
    fallback = true;
    return 0.0;
  }
  fallback = !best_is_apollonius;
  return best;
}

// Circumcentre, relative to p0: x = (|b|^2 (c x d) + |c|^2 (d x b) + |d|^2 (b x c)) / (2 b.(c x d)).
// Outside the cell it is replaced by its Euclidean projection onto the cell, i.e. the closest
// point of the nearest face triangle (the chapter's "projection onto the nearest cell face").
Vec3 cell_centre(const std::array<Vec3, 4>& p) {
  const Vec3 b = p[1] - p[0], c = p[2] - p[0], d = p[3] - p[0];
  const double det = dot(b, cross(c, d));
  if (det == 0) return 0.25 * (p[0] + p[1] + p[2] + p[3]);  // flat: no circumcentre
  const Vec3 x = (1.0 / (2.0 * det)) * (dot(b, b) * cross(c, d) + dot(c, c) * cross(d, b) +
                                        dot(d, d) * cross(b, c));
  const Vec3 centre = p[0] + x;
  // Barycentric signs: the circumcentre is on the outer side of face k when replacing p_k by it
  // flips the orientation.
  bool inside = true;
  std::array<bool, 4> outside{};
  for (int k = 0; k < 4; ++k) {
    std::array<Vec3, 4> q = p;
    q[k] = centre;
    const double v = signed_volume6(q[0], q[1], q[2], q[3]);
    outside[k] = (det > 0) ? (v < 0) : (v > 0);
    if (outside[k]) inside = false;
  }
  if (inside) return centre;
  Vec3 best{};
  double best_distance = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    if (!outside[k]) continue;
    const Vec3 y = closest_point_on_triangle(centre, p[(k + 1) % 4], p[(k + 2) % 4], p[(k + 3) % 4]);
    const double dist = norm(y - centre);
    if (dist < best_distance) {
      best_distance = dist;
      best = y;
    }
  }
  return best;
}

FaceSides face_sides(const PoreNetwork& net, std::size_t f) {
  FaceSides out;
  const std::int64_t a = net.face_cell[f][0], b = net.face_cell[f][1];
  for (int k = 0; k < 4 && out.ka < 0; ++k)
    if (net.cell_face[std::size_t(a)][k] == f) out.ka = k;
  if (b == kNoCell) return out;
  for (int k = 0; k < 4; ++k)
    if (net.cell_face[std::size_t(b)][k] == f && !(a == b && k == out.ka)) {
      out.kb = k;
      break;
    }
  auto centroid = [&](std::size_t cell, int opposite) {
    Vec3 sum{};
    for (int k = 0; k < 4; ++k)
      if (k != opposite) sum = sum + net.vertex(net.cell_vertex[cell][k]);
    return (1.0 / 3.0) * sum;
  };
  out.shift = centroid(std::size_t(a), out.ka) - centroid(std::size_t(b), out.kb);
  return out;
}

ThroatGeometry throat_geometry(const PoreNetwork& net, std::size_t f) {
  std::array<Vec3, 3> p;
  std::array<double, 3> r;
  for (int k = 0; k < 3; ++k) {
    const std::uint32_t v = net.face_vertex[f][k];
    p[k] = net.vertex(v);
    r[k] = net.vradius[v];
  }
  ThroatGeometry g;
  g.area = triangle_area(p[0], p[1], p[2]);
  g.free_area = throat_free_area(p, r);
  g.r_c = throat_inscribed_radius(p, r, g.rc_fallback);
  // overlapping circles close the throat: r_e = 0 (counted, see docs/PORES.md)
  g.r_e = g.free_area > 0 ? std::sqrt(g.free_area / kPi) : 0.0;
  g.r_eff = 0.5 * (g.r_c + g.r_e);
  const std::int64_t a = net.face_cell[f][0], b = net.face_cell[f][1];
  // The neighbour may sit across a periodic face (face_sides: the lattice shift between copies).
  if (b != kNoCell) g.length = norm(net.centre(std::size_t(a)) - (net.centre(std::size_t(b)) + face_sides(net, f).shift));
  return g;
}

void resize_throat_arrays(PoreNetwork& net) {
  const std::size_t faces = net.faces();
  for (std::vector<double>* v : {&net.face_area, &net.free_area, &net.r_c, &net.r_e, &net.r_eff, &net.length})
    v->resize(faces);
  net.rc_fallback.resize(faces);
  net.closed_throats = 0;
}

void set_throat_geometry(PoreNetwork& net, std::size_t f, const ThroatGeometry& g) {
  net.face_area[f] = g.area;
  net.free_area[f] = g.free_area;
  net.r_c[f] = g.r_c;
  net.r_e[f] = g.r_e;
  net.r_eff[f] = g.r_eff;
  net.length[f] = g.length;
  net.rc_fallback[f] = g.rc_fallback ? 1 : 0;
  if (!(g.free_area > 0)) ++net.closed_throats;
}

void compute_geometry(PoreNetwork& net) {
  const std::size_t cells = net.cells(), faces = net.faces();
  net.cell_volume.resize(cells);
  net.pore_volume.resize(cells);
  net.cx.resize(cells);
  net.cy.resize(cells);
  net.cz.resize(cells);
  for (std::size_t c = 0; c < cells; ++c) {
    std::array<Vec3, 4> p;
    std::array<double, 4> r;
    for (int k = 0; k < 4; ++k) {
      const std::uint32_t v = net.cell_vertex[c][k];
      p[k] = net.vertex(v);
      r[k] = net.vradius[v];
    }
    net.cell_volume[c] = tetrahedron_volume(p[0], p[1], p[2], p[3]);
    net.pore_volume[c] = free_pore_volume(p, r);
    const Vec3 centre = cell_centre(p);
    net.cx[c] = centre.x;
    net.cy[c] = centre.y;
    net.cz[c] = centre.z;
  }

  resize_throat_arrays(net);
  for (std::size_t f = 0; f < faces; ++f) set_throat_geometry(net, f, throat_geometry(net, f));
}

}  // namespace wetcd::pores
