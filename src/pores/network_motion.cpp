#include "wetcd/pores/network_motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "wetcd/pores/pore_geometry.hpp"

namespace wetcd::pores {

namespace {

double volume6(Vec3 a, Vec3 b, Vec3 c, Vec3 d) { return dot(b - a, cross(c - a, d - a)); }

// Circumcentre of a tetrahedron (Cramer's rule on 2 e_i . x = |e_i|^2, e_i = p_i - p_0).
Vec3 circumcentre(Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3) {
  const Vec3 e1 = p1 - p0, e2 = p2 - p0, e3 = p3 - p0;
  const double det2 = 2 * dot(e1, cross(e2, e3));
  const Vec3 num = dot(e1, e1) * cross(e2, e3) + dot(e2, e2) * cross(e3, e1) + dot(e3, e3) * cross(e1, e2);
  return p0 + (1.0 / det2) * num;
}

}  // namespace

void displace_vertices(PoreNetwork& net, std::span<const Vec3> d, std::array<bool, 3> wall_axis) {
  for (std::size_t v = 0; v < net.vertices(); ++v) {
    const Vec3 g = d[net.vertex_grain[v]];
    const auto& label = net.vertex_label[v];
    const auto& foot = net.vertex_projection[v];
    double m[3];
    for (int a = 0; a < 3; ++a) {
      if (foot[a] != 0) m[a] = 0;  // on the wall plane
      else if (wall_axis[a] && (label[a] % 2 != 0)) m[a] = -g[a];  // mirrored across a wall
      else m[a] = g[a];
    }
    net.vx[v] += m[0], net.vy[v] += m[1], net.vz[v] += m[2];
  }
}

DelaunayCheck check_delaunay(const PoreNetwork& net, double tolerance) {
  DelaunayCheck out;
  for (std::size_t c = 0; c < net.cells(); ++c) {
    const auto& v = net.cell_vertex[c];
    if (!(volume6(net.vertex(v[0]), net.vertex(v[1]), net.vertex(v[2]), net.vertex(v[3])) > 0)) ++out.inverted;
  }
  for (std::size_t f = 0; f < net.faces(); ++f) {
    const auto fc = net.face_cell[f];
    if (fc[1] == kNoCell) continue;
    const std::size_t a = std::size_t(fc[0]), b = std::size_t(fc[1]);
    const FaceSides sides = face_sides(net, f);
    if (sides.ka < 0 || sides.kb < 0) continue;
    const auto& va = net.cell_vertex[a];
    const auto& vb = net.cell_vertex[b];
    const Vec3 q = net.vertex(vb[sides.kb]) + sides.shift;  // b's far vertex next to a
    const Vec3 cc = circumcentre(net.vertex(va[0]), net.vertex(va[1]), net.vertex(va[2]), net.vertex(va[3]));
    const Vec3 r0 = net.vertex(va[0]) - cc, rq = q - cc;
    const double R2 = dot(r0, r0);
    const double excess = (R2 - dot(rq, rq)) / R2;
    if (!std::isfinite(excess)) {
      ++out.violated;  // a flat cell: no circumsphere
      continue;
    }
    out.worst = std::max(out.worst, excess);
    if (excess > tolerance) ++out.violated;
  }
  return out;
}

CellLocator::CellLocator(const PoreNetwork& net, const Domain& domain) : net_(net), domain_(domain) {
  const std::size_t nc = net.cells();
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  double volume = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    for (std::uint32_t v : net.cell_vertex[c])
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], net.vertex(v)[a]), hi[a] = std::max(hi[a], net.vertex(v)[a]);
    volume += net.cell_volume[c];
  }
  lo_ = lo;
  // bins of about two cells' edge
  const double edge = nc ? 2.0 * std::cbrt(std::max(volume, 1e-300) / double(nc)) : 1.0;
  inv_bin_ = 1.0 / edge;
  for (int a = 0; a < 3; ++a) bins_[a] = std::max(1L, long(std::floor((hi[a] - lo[a]) * inv_bin_)) + 1);
  const std::size_t nb = std::size_t(bins_[0] * bins_[1] * bins_[2]);
  std::vector<std::uint32_t> count(nb + 1, 0);
  auto for_bins = [&](std::size_t c, auto&& fn) {
    std::array<long, 3> b0{}, b1{};
    for (int a = 0; a < 3; ++a) {
      double mn = 1e300, mx = -1e300;
      for (std::uint32_t v : net.cell_vertex[c]) mn = std::min(mn, net.vertex(v)[a]), mx = std::max(mx, net.vertex(v)[a]);
      b0[a] = std::clamp(long(std::floor((mn - lo_[a]) * inv_bin_)), 0L, bins_[a] - 1);
      b1[a] = std::clamp(long(std::floor((mx - lo_[a]) * inv_bin_)), 0L, bins_[a] - 1);
    }
    for (long i = b0[0]; i <= b1[0]; ++i)
      for (long j = b0[1]; j <= b1[1]; ++j)
        for (long k = b0[2]; k <= b1[2]; ++k) fn(std::size_t((i * bins_[1] + j) * bins_[2] + k));
  };
  for (std::size_t c = 0; c < nc; ++c) for_bins(c, [&](std::size_t b) { ++count[b + 1]; });
  for (std::size_t b = 0; b < nb; ++b) count[b + 1] += count[b];
  bin_start_ = count;
  bin_cells_.resize(count[nb]);
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (std::size_t c = 0; c < nc; ++c) for_bins(c, [&](std::size_t b) { bin_cells_[fill[b]++] = std::uint32_t(c); });
}

double CellLocator::min_barycentric(std::uint32_t c, Vec3 x) const {
  const auto& v = net_.cell_vertex[c];
  const Vec3 a = net_.vertex(v[0]), b = net_.vertex(v[1]), p = net_.vertex(v[2]), d = net_.vertex(v[3]);
  const double vol = volume6(a, b, p, d);
  if (!(vol > 0)) return -std::numeric_limits<double>::infinity();
  return std::min({volume6(x, b, p, d), volume6(a, x, p, d), volume6(a, b, x, d), volume6(a, b, p, x)}) / vol;
}

std::uint32_t CellLocator::locate(Vec3 x) const {
  double best = -std::numeric_limits<double>::infinity();
  std::uint32_t best_cell = 0;
  bool found = false;
  std::array<int, 3> range{};
  for (int a = 0; a < 3; ++a) range[a] = domain_.periodic[a] ? 1 : 0;
  // the point itself first, then its periodic copies
  static constexpr int kOrder[3] = {0, -1, 1};
  for (int i = 0; i < 2 * range[0] + 1; ++i)
    for (int j = 0; j < 2 * range[1] + 1; ++j)
      for (int k = 0; k < 2 * range[2] + 1; ++k) {
        const Vec3 p{x.x + kOrder[i] * domain_.length(0), x.y + kOrder[j] * domain_.length(1),
                     x.z + kOrder[k] * domain_.length(2)};
        std::array<long, 3> b{};
        bool inside = true;
        for (int a = 0; a < 3; ++a) {
          b[a] = long(std::floor((p[a] - lo_[a]) * inv_bin_));
          if (b[a] < 0 || b[a] >= bins_[a]) inside = false;
        }
        if (!inside) continue;
        const std::size_t bin = std::size_t((b[0] * bins_[1] + b[1]) * bins_[2] + b[2]);
        for (std::uint32_t q = bin_start_[bin]; q < bin_start_[bin + 1]; ++q) {
          const std::uint32_t c = bin_cells_[q];
          const double m = min_barycentric(c, p);
          if (m >= -1e-12) return c;
          if (m > best) best = m, best_cell = c, found = true;
        }
      }
  if (found) return best_cell;
  double d_best = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < net_.cells(); ++c) {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double d = domain_.minimum_image(a, net_.centre(c)[a] - x[a]);
      d2 += d * d;
    }
    if (d2 < d_best) d_best = d2, best_cell = std::uint32_t(c);
  }
  return best_cell;
}

}  // namespace wetcd::pores
