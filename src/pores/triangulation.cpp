// The pore network of a sphere packing: Delaunay triangulation (CGAL) of the sphere centres,
// their periodic images and their mirror images across walls, reduced to one cell per periodic
// class inside the box and between the walls (docs/PORES.md, "Geometry").
//
// Every triangulated point is a "base" point carried by a lattice/reflection label per axis.
// A base is a grain, or the foot of a grain's perpendicular on one wall plane (or on two
// perpendicular walls at an edge). Labels: on a periodic axis the image shift k (x + k L); on a
// wall axis the reflection index j (0: in the chamber between the walls, odd: a mirror, even
// nonzero: a double mirror); 0 on a free axis. A cell's periodic class is its set of (base,
// label) vertices up to a common shift, so classes are found combinatorially, without
// comparing coordinates.
#include "wetcd/pores/triangulation.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "wetcd/core/errors.hpp"
#include "wetcd/pores/pore_geometry.hpp"

namespace wetcd::pores {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, Kernel>;
using CellBase = CGAL::Triangulation_cell_base_with_info_3<std::int64_t, Kernel,
                                                          CGAL::Delaunay_triangulation_cell_base_3<Kernel>>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
using CellHandle = Delaunay::Cell_handle;
using CgalPoint = Kernel::Point_3;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Cell categories kept in the CGAL cell's info (a kept cell holds its index, >= 0).
constexpr std::int64_t kChamberCopy = -2;  // between the walls, but another copy of its class is kept
constexpr std::int64_t kOutsideChamber = -3;  // has a mirror vertex (beyond a wall)

enum class AxisKind { Free, Periodic, Walls };

// How one axis closes the domain.
struct AxisModel {
  AxisKind kind = AxisKind::Free;
  double lo = -kInf, hi = kInf;  // periodic: box bounds; walls: lower / upper wall (inf if none)
  bool lower = false, upper = false;  // which walls exist
  double period = 0;            // periodic: L; two walls: H = hi - lo (the gap)
  int max_label = 0;            // labels stay within [-max_label, max_label]
};

// (coordinate, label) of the copies of one coordinate along one axis, inside the shell.
struct AxisCopy {
  double coordinate;
  int label;
};

// Copies of coordinate x along the axis (x = the wall position for a foot on that axis' wall).
void axis_copies(const AxisModel& m, double x, bool foot, double shell, std::vector<AxisCopy>& out) {
  out.clear();
  switch (m.kind) {
    case AxisKind::Free:
      out.push_back({x, 0});
      return;
    case AxisKind::Periodic:
      out.push_back({x, 0});  // the label-0 copy first (see insert_new_points)
      for (int k = -m.max_label; k <= m.max_label; ++k) {
        const double c = x + k * m.period;
        if (k != 0 && c >= m.lo - shell && c < m.hi + shell) out.push_back({c, k});
      }
      return;
    case AxisKind::Walls:
      if (m.lower && m.upper) {
        // Reflections across two parallel planes: x + j H (j even), 2 lo - x + (j + 1) H (j odd).
        out.push_back({x, 0});
        for (int j = -m.max_label; j <= m.max_label; ++j) {
          if (j == 0 || (foot && (j % 2 != 0))) continue;  // a foot is its own mirror
          const double c = (j % 2 == 0) ? x + j * m.period : 2.0 * m.lo - x + (j + 1) * m.period;
          if (c > m.lo - shell && c < m.hi + shell) out.push_back({c, j});
        }
      } else {
        out.push_back({x, 0});
        if (!foot) {
          const double w = m.lower ? m.lo : m.hi;
          const double c = 2.0 * w - x;
          if (std::abs(x - w) < shell) out.push_back({c, m.lower ? -1 : 1});
        }
      }
      return;
  }
}

// A base point: a grain, or a grain's foot on the walls given by `projection` (per axis:
// 0 none, -1 the lower wall, +1 the upper wall).
struct Base {
  std::uint32_t grain;
  std::array<std::int8_t, 3> projection;
  Vec3 position;  // label-0 position
};

// Triangulated points, structure of arrays.
struct PointSet {
  std::vector<std::uint32_t> base;
  std::vector<std::array<std::int8_t, 3>> label;
  std::vector<double> x, y, z;
  std::size_t size() const { return base.size(); }
  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
};

// 64-bit identity of a point up to nothing: base (40 bits) and three labels (8 bits each).
std::uint64_t point_key(std::uint32_t base, const std::array<int, 3>& label) {
  return (std::uint64_t(base) << 24) | (std::uint64_t(label[0] + 128) << 16) |
         (std::uint64_t(label[1] + 128) << 8) | std::uint64_t(label[2] + 128);
}

struct FaceKey {
  std::array<std::uint64_t, 3> v;
  bool operator==(const FaceKey& o) const { return v == o.v; }
};
struct FaceKeyHash {
  std::size_t operator()(const FaceKey& k) const {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (std::uint64_t x : k.v) {
      h ^= x + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
      h *= 0xBF58476D1CE4E5B9ull;
    }
    return std::size_t(h ^ (h >> 31));
  }
};

long floor_div(long a, long b) {
  long q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

// Axis-aligned region (bounds may be infinite) where points of the ideal (infinite) image set
// exist that were not triangulated; a kept cell's circumsphere must stay out of them.
struct MissingRegion {
  std::array<double, 3> lo, hi;
  std::string what;
};

double distance_to_box(Vec3 c, const MissingRegion& r) {
  double d2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max({0.0, r.lo[a] - c[a], c[a] - r.hi[a]});
    d2 += d * d;
  }
  return std::sqrt(d2);
}

class Builder {
 public:
  explicit Builder(const TriangulationInput& in) : in_(in) {}

  PoreNetwork build() {
    validate_and_model_axes();
    add_grain_bases();
    insert_new_points(0);
    if (dt_.number_of_vertices() != points_.size())
      throw InputError("build_pore_network: coincident sphere centres (" +
                       std::to_string(points_.size() - dt_.number_of_vertices()) + " duplicates)");
    if (dt_.dimension() != 3)
      throw InputError("build_pore_network: the sphere centres (with their images) are coplanar");
    if (has_walls_) add_wall_feet();
    classify_cells();
    check_circumspheres();
    PoreNetwork net = assemble();
    compute_geometry(net);
    set_flags(net);
    return net;
  }

 private:
  const TriangulationInput& in_;
  std::size_t grains_ = 0;
  double shell_ = 0;
  double scale_ = 1;  // length scale of the input, for tolerances
  std::array<AxisModel, 3> axis_{};
  bool has_walls_ = false;
  std::vector<Base> bases_;
  PointSet points_;
  Delaunay dt_;
  std::vector<CellHandle> kept_;

  // ---- input -------------------------------------------------------------------------------
  void validate_and_model_axes() {
    grains_ = in_.x.size();
    if (in_.y.size() != grains_ || in_.z.size() != grains_ || in_.radius.size() != grains_)
      throw InputError("build_pore_network: x, y, z and radius differ in length");
    if (grains_ < 4) throw InputError("build_pore_network: fewer than four spheres");
    if (grains_ >= (std::size_t(1) << 31))
      throw InputError("build_pore_network: too many spheres for 32-bit vertex indices");
    if (!(in_.image_shell >= 0) || !std::isfinite(in_.image_shell))
      throw InputError("build_pore_network: image_shell must be finite and >= 0");
    if (in_.front_axis < 0 || in_.front_axis > 2)
      throw InputError("build_pore_network: front_axis must be 0, 1 or 2");
    if (!(in_.boundary_layer >= 0))
      throw InputError("build_pore_network: boundary_layer must be >= 0");
    shell_ = in_.image_shell;
    const Domain& d = in_.domain;
    scale_ = 0;
    for (int a = 0; a < 3; ++a) {
      if (d.periodic[a] && !(d.hi[a] > d.lo[a]))
        throw InputError("build_pore_network: periodic axis with hi <= lo");
      if (d.periodic[a]) scale_ = std::max(scale_, d.length(a));
    }
    for (std::size_t i = 0; i < grains_; ++i) {
      const Vec3 p{in_.x[i], in_.y[i], in_.z[i]};
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
          !std::isfinite(in_.radius[i]) || in_.radius[i] < 0)
        throw InputError("build_pore_network: sphere " + std::to_string(i) +
                         " has a non-finite centre or a negative radius");
      for (int a = 0; a < 3; ++a) {
        if (d.periodic[a] && !(p[a] >= d.lo[a] && p[a] < d.hi[a]))
          throw InputError("build_pore_network: sphere " + std::to_string(i) +
                           " lies outside the box along periodic axis " + std::to_string(a));
        scale_ = std::max(scale_, std::abs(p[a]));
      }
    }
    if (!(scale_ > 0)) scale_ = 1;

    for (int a = 0; a < 3; ++a) {
      AxisModel& m = axis_[a];
      if (d.periodic[a]) {
        m.kind = AxisKind::Periodic;
        m.lo = d.lo[a];
        m.hi = d.hi[a];
        m.period = d.length(a);
        if (shell_ > 100 * m.period)
          throw InputError("build_pore_network: image_shell exceeds 100 box lengths");
        m.max_label = int(std::ceil(shell_ / m.period)) + 1;
      }
    }
    for (const WallPlane& w : in_.walls) {
      int axis = -1;
      for (int a = 0; a < 3; ++a)
        if (std::abs(std::abs(w.normal[a]) - 1.0) < 1e-9 && std::abs(w.normal[(a + 1) % 3]) < 1e-9 &&
            std::abs(w.normal[(a + 2) % 3]) < 1e-9)
          axis = a;
      if (axis < 0)
        throw InputError("build_pore_network: a wall's normal is not a unit vector along an axis");
      AxisModel& m = axis_[axis];
      if (m.kind == AxisKind::Periodic)
        throw InputError("build_pore_network: a wall normal to periodic axis " + std::to_string(axis));
      m.kind = AxisKind::Walls;
      const bool lower = w.normal[axis] > 0;  // grains above it
      if ((lower && m.lower) || (!lower && m.upper))
        throw InputError("build_pore_network: two walls facing the same way on axis " +
                         std::to_string(axis));
      (lower ? m.lo : m.hi) = w.point[axis];
      (lower ? m.lower : m.upper) = true;
      has_walls_ = true;
      scale_ = std::max(scale_, std::abs(w.point[axis]));
    }
    for (int a = 0; a < 3; ++a) {
      AxisModel& m = axis_[a];
      if (m.kind != AxisKind::Walls) continue;
      if (m.lower && m.upper) {
        if (!(m.hi > m.lo)) throw InputError("build_pore_network: walls on axis " + std::to_string(a) +
                                             " face away from each other");
        m.period = m.hi - m.lo;
        if (shell_ > 100 * m.period)
          throw InputError("build_pore_network: image_shell exceeds 100 wall gaps");
        m.max_label = 2 * int(std::ceil(shell_ / m.period)) + 2;
      } else {
        m.max_label = 1;
      }
      // Every centre strictly on the grains' side, so that mirrors lie strictly beyond.
      const double tol = 1e-12 * scale_;
      for (std::size_t i = 0; i < grains_; ++i) {
        const double c = (a == 0 ? in_.x[i] : a == 1 ? in_.y[i] : in_.z[i]);
        if ((m.lower && !(c - m.lo > tol)) || (m.upper && !(m.hi - c > tol)))
          throw InputError("build_pore_network: sphere " + std::to_string(i) +
                           " has its centre on or behind a wall (axis " + std::to_string(a) + ")");
      }
    }
  }

  // ---- points ------------------------------------------------------------------------------
  void add_grain_bases() {
    bases_.reserve(grains_ + grains_ / 8);
    for (std::size_t i = 0; i < grains_; ++i)
      bases_.push_back({std::uint32_t(i), {0, 0, 0}, {in_.x[i], in_.y[i], in_.z[i]}});
  }

  // Generates the copies of bases [first, end) and inserts them (one batch, spatially sorted).
  // The label-0 copies come first, so that points 0..N-1 are the grains themselves.
  void insert_new_points(std::size_t first_base) {
    const std::size_t first_point = points_.size();
    auto push = [&](std::size_t b, const AxisCopy& cx, const AxisCopy& cy, const AxisCopy& cz) {
      points_.base.push_back(std::uint32_t(b));
      points_.label.push_back({std::int8_t(cx.label), std::int8_t(cy.label), std::int8_t(cz.label)});
      points_.x.push_back(cx.coordinate);
      points_.y.push_back(cy.coordinate);
      points_.z.push_back(cz.coordinate);
    };
    for (std::size_t b = first_base; b < bases_.size(); ++b) {
      const Vec3& p = bases_[b].position;
      push(b, {p.x, 0}, {p.y, 0}, {p.z, 0});
    }
    std::array<std::vector<AxisCopy>, 3> copies;
    for (std::size_t b = first_base; b < bases_.size(); ++b) {
      const Base& base = bases_[b];
      for (int a = 0; a < 3; ++a)
        axis_copies(axis_[a], base.position[a], base.projection[a] != 0, shell_, copies[a]);
      for (const AxisCopy& cx : copies[0])
        for (const AxisCopy& cy : copies[1])
          for (const AxisCopy& cz : copies[2])
            if (cx.label != 0 || cy.label != 0 || cz.label != 0) push(b, cx, cy, cz);
    }
    if (points_.size() > std::numeric_limits<std::uint32_t>::max())
      throw InputError("build_pore_network: too many points (images) for 32-bit indices");
    std::vector<std::pair<CgalPoint, std::uint32_t>> batch;
    batch.reserve(points_.size() - first_point);
    for (std::size_t i = first_point; i < points_.size(); ++i)
      batch.emplace_back(CgalPoint(points_.x[i], points_.y[i], points_.z[i]), std::uint32_t(i));
    dt_.insert(batch.begin(), batch.end());
  }

  // Mirrors alone leave, along each wall, Delaunay polytopes centred on the wall plane (every
  // grain whose Voronoi cell reaches the wall is cospherical with its mirror), split arbitrarily
  // into tetrahedra that cross the wall. The feet of those grains on the wall lie strictly inside
  // such spheres, so inserting them removes every crossing cell (docs/PORES.md): repeat until no
  // cell has vertices on both sides of a wall plane.
  void add_wall_feet() {
    std::unordered_map<std::uint64_t, std::uint32_t> foot_of;  // (base, axis, side) -> foot base
    std::unordered_map<std::uint64_t, std::uint32_t> foot_at;  // hash of position -> foot base
    auto position_hash = [](const Vec3& p, const std::array<std::int8_t, 3>& proj) {
      std::uint64_t h = 1469598103934665603ull;
      auto mix = [&h](std::uint64_t v) {
        h ^= v;
        h *= 1099511628211ull;
        h ^= h >> 29;
      };
      for (int a = 0; a < 3; ++a) {
        const double value = p[a];
        std::uint64_t bits;
        std::memcpy(&bits, &value, sizeof bits);
        mix(bits);
        mix(std::uint64_t(proj[a] + 2));
      }
      return h;
    };
    for (int round = 0;; ++round) {
      const std::size_t first_new = bases_.size();
      for (auto c = dt_.finite_cells_begin(); c != dt_.finite_cells_end(); ++c) {
        for (int a = 0; a < 3; ++a) {
          if (axis_[a].kind != AxisKind::Walls) continue;
          bool interior = false, below = false, above = false;
          for (int k = 0; k < 4; ++k) {
            const std::uint32_t p = c->vertex(k)->info();
            const int j = points_.label[p][a];
            if (j < 0) below = true;
            if (j > 0) above = true;
            if (j == 0 && bases_[points_.base[p]].projection[a] == 0) interior = true;
          }
          if (!interior || !(below || above)) continue;
          for (int k = 0; k < 4; ++k) {
            const std::uint32_t p = c->vertex(k)->info();
            const std::uint32_t b = points_.base[p];
            if (points_.label[p][a] != 0 || bases_[b].projection[a] != 0) continue;
            for (int side = -1; side <= 1; side += 2) {
              if ((side < 0 && !below) || (side > 0 && !above)) continue;
              const std::uint64_t key = (std::uint64_t(b) << 3) | std::uint64_t(a << 1) | (side > 0);
              if (foot_of.count(key)) continue;
              Base foot = bases_[b];
              foot.projection[a] = std::int8_t(side);
              foot.position[a] = side < 0 ? axis_[a].lo : axis_[a].hi;
              // Two grains on one normal line share their foot: one point, not two.
              const std::uint64_t h = position_hash(foot.position, foot.projection);
              auto found = foot_at.find(h);
              std::uint32_t index;
              if (found != foot_at.end() && bases_[found->second].position.x == foot.position.x &&
                  bases_[found->second].position.y == foot.position.y &&
                  bases_[found->second].position.z == foot.position.z &&
                  bases_[found->second].projection == foot.projection) {
                index = found->second;
              } else {
                index = std::uint32_t(bases_.size());
                bases_.push_back(foot);
                foot_at.emplace(h, index);
              }
              foot_of.emplace(key, index);
            }
          }
        }
      }
      if (bases_.size() == first_new) return;
      if (round >= 30)
        throw RuntimeFailure("build_pore_network: cells still cross a wall after 30 rounds of wall "
                             "feet (degenerate packing?)");
      const std::size_t before_points = points_.size(), before_vertices = dt_.number_of_vertices();
      insert_new_points(first_new);
      // A foot that landed on an existing point would have overwritten that vertex's index.
      if (dt_.number_of_vertices() - before_vertices != points_.size() - before_points)
        throw RuntimeFailure("build_pore_network: a wall foot coincides with another point");
    }
  }

  // ---- cells -------------------------------------------------------------------------------
  // Shift (per periodic axis) that brings a simplex of n vertices into its representative copy,
  // the one whose centroid lies in [lo, hi). Computed from the base coordinates (identical for
  // every copy) and the integer labels, so that exactly one copy of every class gets shift 0.
  template <std::size_t N>
  std::array<int, 3> representative_shift(const std::array<std::uint32_t, N>& pts) const {
    constexpr long n = long(N);
    std::array<int, 3> shift{0, 0, 0};
    std::array<std::uint32_t, N> order = pts;
    std::sort(order.begin(), order.end(),
              [&](std::uint32_t p, std::uint32_t q) { return points_.base[p] < points_.base[q]; });
    for (int a = 0; a < 3; ++a) {
      const AxisModel& m = axis_[a];
      if (m.kind != AxisKind::Periodic) continue;
      double sum = 0;
      long labels = 0;
      for (std::uint32_t p : order) {
        sum += bases_[points_.base[p]].position[a];
        labels += points_.label[p][a];
      }
      const double u = (sum / double(n) - m.lo) / m.period;
      const long q = floor_div(labels, n);
      const long r = labels - n * q;
      shift[a] = int(q + long(std::floor(u + double(r) / double(n))));
    }
    return shift;
  }

  void classify_cells() {
    for (auto c = dt_.finite_cells_begin(); c != dt_.finite_cells_end(); ++c) {
      std::array<std::uint32_t, 4> pts;
      bool chamber = true;
      for (int k = 0; k < 4; ++k) {
        pts[k] = c->vertex(k)->info();
        for (int a = 0; a < 3; ++a)
          if (axis_[a].kind == AxisKind::Walls && points_.label[pts[k]][a] != 0) chamber = false;
      }
      if (!chamber) {
        c->info() = kOutsideChamber;
        continue;
      }
      const std::array<int, 3> s = representative_shift<4>(pts);
      if (s[0] == 0 && s[1] == 0 && s[2] == 0) {
        c->info() = std::int64_t(kept_.size());
        kept_.push_back(c);
      } else {
        c->info() = kChamberCopy;
      }
    }
    for (auto c = dt_.all_cells_begin(); c != dt_.all_cells_end(); ++c)
      if (dt_.is_infinite(c)) c->info() = kOutsideChamber;
    if (kept_.empty()) throw InputError("build_pore_network: no cell inside the box");
  }

  // A kept cell is Delaunay for the whole (infinite) image set only if its circumsphere stays
  // clear of the regions where images or mirrors exist but were not triangulated.
  void check_circumspheres() const {
    std::vector<MissingRegion> regions;
    // Extent of the ideal points along each axis, for the lateral bounds of the regions.
    std::array<double, 3> ext_lo, ext_hi;
    for (int a = 0; a < 3; ++a) {
      double mn = kInf, mx = -kInf;
      for (std::size_t i = 0; i < grains_; ++i) {
        const double c = a == 0 ? in_.x[i] : a == 1 ? in_.y[i] : in_.z[i];
        mn = std::min(mn, c);
        mx = std::max(mx, c);
      }
      const AxisModel& m = axis_[a];
      ext_lo[a] = mn;
      ext_hi[a] = mx;
      if (m.kind == AxisKind::Periodic || (m.kind == AxisKind::Walls && m.lower && m.upper)) {
        ext_lo[a] = -kInf;
        ext_hi[a] = kInf;
      } else if (m.kind == AxisKind::Walls) {
        if (m.lower) ext_lo[a] = std::min(m.lo, 2 * m.lo - mx);
        if (m.upper) ext_hi[a] = std::max(m.hi, 2 * m.hi - mn);
      }
    }
    for (int a = 0; a < 3; ++a) {
      const AxisModel& m = axis_[a];
      auto add = [&](double lo, double hi, const std::string& what) {
        if (!(hi >= lo)) return;
        MissingRegion r{ext_lo, ext_hi, what};
        r.lo[a] = lo;
        r.hi[a] = hi;
        regions.push_back(r);
      };
      const std::string axis_name = std::string(1, char('x' + a));
      if (m.kind == AxisKind::Periodic) {
        add(-kInf, m.lo - shell_, "periodic images below " + axis_name + " = lo - image_shell");
        add(m.hi + shell_, kInf, "periodic images above " + axis_name + " = hi + image_shell");
      } else if (m.kind == AxisKind::Walls) {
        if (m.lower) add(ext_lo[a], m.lo - shell_, "wall mirrors deeper than image_shell behind the lower " + axis_name + " wall");
        if (m.upper) add(m.hi + shell_, ext_hi[a], "wall mirrors deeper than image_shell behind the upper " + axis_name + " wall");
      }
    }
    if (regions.empty()) return;
    const double tol = 1e-12 * scale_;
    for (const CellHandle& c : kept_) {
      std::array<Vec3, 4> p;
      for (int k = 0; k < 4; ++k) p[k] = points_.position(c->vertex(k)->info());
      const Vec3 b = p[1] - p[0], cc = p[2] - p[0], d = p[3] - p[0];
      const double det = dot(b, cross(cc, d));
      const Vec3 x = (1.0 / (2.0 * det)) * (dot(b, b) * cross(cc, d) + dot(cc, cc) * cross(d, b) +
                                            dot(d, d) * cross(b, cc));
      const double radius = norm(x);
      const Vec3 centre = p[0] + x;
      for (const MissingRegion& r : regions) {
        if (!(distance_to_box(centre, r) + tol >= radius)) {
          std::ostringstream msg;
          msg << "build_pore_network: image_shell " << shell_ << " is too thin: the circumsphere of a "
              << "kept cell (centre " << centre.x << ' ' << centre.y << ' ' << centre.z << ", radius "
              << radius << ") reaches the " << r.what
              << ", so the cell need not be Delaunay; increase image_shell";
          bool open_side = false;  // an axis end closed neither by a period nor by a wall
          for (int a = 0; a < 3; ++a)
            open_side = open_side || axis_[a].kind == AxisKind::Free ||
                        (axis_[a].kind == AxisKind::Walls && !(axis_[a].lower && axis_[a].upper));
          if (open_side)
            msg << " (an open side next to periodic axes or walls gives convex-hull slivers whose "
                   "spheres are unbounded: close it with a wall plane instead)";
          throw RuntimeFailure(msg.str());
        }
      }
    }
  }

  // ---- network -----------------------------------------------------------------------------
  static constexpr int kOutwardFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

  FaceKey canonical_face_key(CellHandle c, int k) const {
    std::array<std::uint32_t, 3> pts;
    for (int i = 0; i < 3; ++i) pts[i] = c->vertex(kOutwardFace[k][i])->info();
    const std::array<int, 3> s = representative_shift<3>(pts);
    FaceKey key;
    for (int i = 0; i < 3; ++i) {
      std::array<int, 3> l;
      for (int a = 0; a < 3; ++a) l[a] = points_.label[pts[i]][a] - s[a];
      key.v[i] = point_key(points_.base[pts[i]], l);
    }
    std::sort(key.v.begin(), key.v.end());
    return key;
  }

  PoreNetwork assemble() {
    PoreNetwork net;
    // Vertices: the grains first (index = grain), then the other points kept cells use.
    std::vector<std::int64_t> vertex_of(points_.size(), -1);
    for (std::size_t i = 0; i < grains_; ++i) vertex_of[i] = std::int64_t(i);  // points 0..N-1 = grains
    auto push_vertex = [&](std::size_t p) {
      const Base& b = bases_[points_.base[p]];
      const bool foot = b.projection[0] != 0 || b.projection[1] != 0 || b.projection[2] != 0;
      bool mirror = false, image = false;
      for (int a = 0; a < 3; ++a) {
        if (points_.label[p][a] == 0) continue;
        (axis_[a].kind == AxisKind::Walls ? mirror : image) = true;
      }
      net.vertex_grain.push_back(b.grain);
      net.vertex_kind.push_back(foot     ? VertexKind::WallFoot
                                : mirror ? VertexKind::WallMirror
                                : image  ? VertexKind::PeriodicImage
                                         : VertexKind::Grain);
      net.vx.push_back(points_.x[p]);
      net.vy.push_back(points_.y[p]);
      net.vz.push_back(points_.z[p]);
      net.vradius.push_back(foot ? 0.0 : in_.radius[b.grain]);
    };
    const std::size_t cells = kept_.size();
    const std::size_t vertices_guess = grains_ + grains_ / 4;
    net.vertex_grain.reserve(vertices_guess);
    net.vertex_kind.reserve(vertices_guess);
    net.vx.reserve(vertices_guess);
    net.vy.reserve(vertices_guess);
    net.vz.reserve(vertices_guess);
    net.vradius.reserve(vertices_guess);
    net.face_cell.reserve(2 * cells + cells / 16);
    net.face_vertex.reserve(2 * cells + cells / 16);
    for (std::size_t i = 0; i < grains_; ++i) push_vertex(i);

    net.cell_vertex.resize(cells);
    net.cell_face.assign(cells, {0, 0, 0, 0});
    constexpr std::uint32_t kUnset = std::numeric_limits<std::uint32_t>::max();
    for (auto& f : net.cell_face) f = {kUnset, kUnset, kUnset, kUnset};
    for (std::size_t c = 0; c < cells; ++c)
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t p = kept_[c]->vertex(k)->info();
        if (vertex_of[p] < 0) {
          vertex_of[p] = std::int64_t(net.vertex_grain.size());
          push_vertex(p);
        }
        net.cell_vertex[c][k] = std::uint32_t(vertex_of[p]);
      }
    // CGAL's finite cells are positively oriented; a check keeps the promise of the header.
    for (std::size_t c = 0; c < cells; ++c) {
      const auto& v = net.cell_vertex[c];
      const double vol6 = dot(net.vertex(v[1]) - net.vertex(v[0]),
                              cross(net.vertex(v[2]) - net.vertex(v[0]), net.vertex(v[3]) - net.vertex(v[0])));
      if (!(vol6 > 0) && CGAL::orientation(kept_[c]->vertex(0)->point(), kept_[c]->vertex(1)->point(),
                                           kept_[c]->vertex(2)->point(),
                                           kept_[c]->vertex(3)->point()) != CGAL::POSITIVE)
        throw RuntimeFailure("build_pore_network: a kept cell is not positively oriented");
    }

    auto new_face = [&](std::size_t c, int k, std::int64_t other) {
      const std::uint32_t f = std::uint32_t(net.face_cell.size());
      net.face_cell.push_back({std::int64_t(c), other});
      std::array<std::uint32_t, 3> fv;
      for (int i = 0; i < 3; ++i) fv[i] = net.cell_vertex[c][kOutwardFace[k][i]];
      net.face_vertex.push_back(fv);
      net.cell_face[c][k] = f;
      return f;
    };
    std::unordered_map<FaceKey, std::pair<std::uint32_t, int>, FaceKeyHash> open_faces;  // across a periodic face
    for (std::size_t c = 0; c < cells; ++c) {
      const CellHandle h = kept_[c];
      for (int k = 0; k < 4; ++k) {
        const CellHandle n = h->neighbor(k);
        const std::int64_t category = n->info();
        if (category == kOutsideChamber) {
          new_face(c, k, kNoCell);
        } else if (category >= 0) {
          if (std::size_t(category) > c) {
            const std::uint32_t f = new_face(c, k, category);
            net.cell_face[std::size_t(category)][n->index(h)] = f;
          }
        } else {  // a copy of a kept cell across a periodic face: pair the two open throats
          const FaceKey key = canonical_face_key(h, k);
          auto it = open_faces.find(key);
          if (it == open_faces.end()) {
            open_faces.emplace(key, std::make_pair(std::uint32_t(c), k));
          } else {
            const auto [c0, k0] = it->second;
            const std::uint32_t f = new_face(c0, k0, std::int64_t(c));
            net.cell_face[c][k] = f;
            open_faces.erase(it);
          }
        }
      }
    }
    if (!open_faces.empty())
      throw RuntimeFailure("build_pore_network: " + std::to_string(open_faces.size()) +
                           " throats across periodic faces found no partner: the triangulation is "
                           "not periodic (degenerate, e.g. lattice, positions or a too thin "
                           "image_shell)");
    for (const auto& f : net.cell_face)
      for (std::uint32_t x : f)
        if (x == kUnset) throw RuntimeFailure("build_pore_network: internal error, cell face unset");
    return net;
  }

  void set_flags(PoreNetwork& net) const {
    const int fa = in_.front_axis;
    const std::span<const double> coord = fa == 0 ? in_.x : fa == 1 ? in_.y : in_.z;
    const double lowest = *std::min_element(coord.begin(), coord.end());
    const double highest = *std::max_element(coord.begin(), coord.end());
    const double bottom = lowest + in_.boundary_layer, top = highest - in_.boundary_layer;
    net.cell_flags.assign(net.cells(), kLocallyOwned);
    for (std::size_t c = 0; c < net.cells(); ++c) {
      std::uint8_t flags = kLocallyOwned;
      for (std::uint32_t v : net.cell_vertex[c]) {
        const VertexKind kind = net.vertex_kind[v];
        if (kind == VertexKind::WallFoot) flags |= kWallAdjacent;
        if (kind != VertexKind::Grain && kind != VertexKind::PeriodicImage) continue;
        const double h = net.vertex(v)[fa];
        if (h <= bottom) flags |= kBoundaryBottom;
        if (h >= top) flags |= kBoundaryTop;
      }
      net.cell_flags[c] = flags;
    }
  }
};

}  // namespace

PoreNetwork build_pore_network(const TriangulationInput& in) { return Builder(in).build(); }

}  // namespace wetcd::pores
