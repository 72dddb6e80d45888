// The pore network of a sphere packing: Delaunay triangulation (CGAL) of the sphere centres,
// their periodic images and their mirror images across walls, reduced to one cell per periodic
// class inside the box and between the walls (docs/PORES.md, "Geometry"), built across the ranks
// of a communicator (docs/PORES.md, "Building across ranks").
//
// Every triangulated point is a "base" point carried by a lattice/reflection label per axis.
// A base is a grain, or the foot of a grain's perpendicular on one wall plane (or on two
// perpendicular walls at an edge). Labels: on a periodic axis the image shift k (x + k L); on a
// wall axis the reflection index j (0: in the chamber between the walls, odd: a mirror, even
// nonzero: a double mirror); 0 on a free axis. A cell's periodic class is its set of (base,
// label) vertices up to a common shift, so classes are found combinatorially, without
// comparing coordinates. Every point has a global 64-bit key (grain, projection, label), the same
// on every rank, from which its position is recomputed bit for bit.
#include "wetcd/pores/triangulation.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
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
using Clock = std::chrono::steady_clock;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

// Cell categories kept in the CGAL cell's info (a cell owned here holds its owned index, >= 0).
constexpr std::int64_t kChamber = -2;         // between the walls, but not kept here (another copy
                                              // of its class, or owned by another rank)
constexpr std::int64_t kOutsideChamber = -3;  // has a mirror vertex (beyond a wall), or infinite

enum class AxisKind { Free, Periodic, Walls };

// How one axis closes the domain.
struct AxisModel {
  AxisKind kind = AxisKind::Free;
  double lo = -kInf, hi = kInf;  // periodic: box bounds; walls: lower / upper wall (inf if none)
  bool lower = false, upper = false;  // which walls exist
  double period = 0;            // periodic: L; two walls: H = hi - lo (the gap)
  int max_label = 0;            // labels stay within [-max_label, max_label]
};

// The copy `label` of coordinate x along the axis: the one formula for generation and for the
// reconstruction of a point from its key.
double copy_coordinate(const AxisModel& m, double x, int label) {
  if (label == 0) return x;
  switch (m.kind) {
    case AxisKind::Periodic:
      return x + label * m.period;
    case AxisKind::Walls:
      if (m.lower && m.upper)
        return (label % 2 == 0) ? x + label * m.period : 2.0 * m.lo - x + (label + 1) * m.period;
      return 2.0 * (m.lower ? m.lo : m.hi) - x;
    case AxisKind::Free:
      break;
  }
  return x;
}

// (coordinate, label) of the copies of one coordinate along one axis, inside the shell.
struct AxisCopy {
  double coordinate;
  int label;
};

// Copies of coordinate x along the axis (x = the wall position for a foot on that axis' wall).
void axis_copies(const AxisModel& m, double x, bool foot, double shell, std::vector<AxisCopy>& out) {
  out.clear();
  out.push_back({x, 0});  // the label-0 copy first
  switch (m.kind) {
    case AxisKind::Free:
      return;
    case AxisKind::Periodic:
      for (int k = -m.max_label; k <= m.max_label; ++k) {
        const double c = copy_coordinate(m, x, k);
        if (k != 0 && c >= m.lo - shell && c < m.hi + shell) out.push_back({c, k});
      }
      return;
    case AxisKind::Walls:
      if (m.lower && m.upper) {
        // Reflections across two parallel planes: x + j H (j even), 2 lo - x + (j + 1) H (j odd).
        for (int j = -m.max_label; j <= m.max_label; ++j) {
          if (j == 0 || (foot && (j % 2 != 0))) continue;  // a foot is its own mirror
          const double c = copy_coordinate(m, x, j);
          if (c > m.lo - shell && c < m.hi + shell) out.push_back({c, j});
        }
      } else if (!foot) {
        const double w = m.lower ? m.lo : m.hi;
        if (std::abs(x - w) < shell) out.push_back({copy_coordinate(m, x, m.lower ? -1 : 1), m.lower ? -1 : 1});
      }
      return;
  }
}

// ---- global keys ---------------------------------------------------------------------------
// Base key: grain (31 bits) and the projection per axis (2 bits each: 0 none, 1 lower, 2 upper).
// Point key: base key and the three labels (8 bits each, offset 128). Sorting point keys sorts
// by (grain, projection, label); a grain itself is (grain, 0, 0).
using Projection = std::array<std::int8_t, 3>;
using Label = std::array<std::int8_t, 3>;

std::uint64_t base_key(std::uint32_t grain, const Projection& proj) {
  std::uint64_t bits = 0;
  for (int a = 0; a < 3; ++a) bits |= std::uint64_t(proj[a] < 0 ? 1 : proj[a] > 0 ? 2 : 0) << (2 * a);
  return (std::uint64_t(grain) << 6) | bits;
}
std::uint64_t point_key(std::uint64_t base, const std::array<int, 3>& label) {
  return (base << 24) | (std::uint64_t(label[0] + 128) << 16) | (std::uint64_t(label[1] + 128) << 8) |
         std::uint64_t(label[2] + 128);
}
std::uint64_t point_key(std::uint64_t base, const Label& label) {
  return point_key(base, std::array<int, 3>{label[0], label[1], label[2]});
}
std::uint64_t key_base(std::uint64_t key) { return key >> 24; }
std::uint32_t key_grain(std::uint64_t key) { return std::uint32_t(key >> 30); }
Projection key_projection(std::uint64_t key) {
  Projection p;
  for (int a = 0; a < 3; ++a) {
    const unsigned bits = unsigned(key >> (24 + 2 * a)) & 3u;
    p[a] = std::int8_t(bits == 1 ? -1 : bits == 2 ? 1 : 0);
  }
  return p;
}
std::array<int, 3> key_label(std::uint64_t key) {
  return {int((key >> 16) & 255u) - 128, int((key >> 8) & 255u) - 128, int(key & 255u) - 128};
}
bool key_is_grain(std::uint64_t key) { return (key & ((std::uint64_t(1) << 30) - 1)) == 0x808080u; }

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

// A base point: a grain, or a grain's foot on the walls given by `projection` (per axis:
// 0 none, -1 the lower wall, +1 the upper wall).
struct Base {
  std::uint32_t grain;
  Projection projection;
  Vec3 position;  // label-0 position
  std::uint64_t key;
};

// Triangulated points of this rank, structure of arrays.
struct PointSet {
  std::vector<std::uint32_t> base;  // local base index
  std::vector<Label> label;
  std::vector<double> x, y, z;
  std::vector<std::uint64_t> key;
  std::size_t size() const { return base.size(); }
  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  void clear() {
    base.clear(), label.clear(), x.clear(), y.clear(), z.clear(), key.clear();
  }
};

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

struct Sphere {
  Vec3 centre;
  double radius;
};
Sphere circumsphere(const std::array<Vec3, 4>& p) {
  const Vec3 b = p[1] - p[0], cc = p[2] - p[0], d = p[3] - p[0];
  const double det = dot(b, cross(cc, d));
  const Vec3 x = (1.0 / (2.0 * det)) *
                 (dot(b, b) * cross(cc, d) + dot(cc, cc) * cross(d, b) + dot(d, d) * cross(b, cc));
  return {p[0] + x, norm(x)};
}

// What a rank sends for each cell it owns.
struct CellRecord {
  std::array<std::uint64_t, 4> key;            // vertex keys, canonical order (see orient())
  std::array<std::int32_t, 4> local_neighbour;  // owned index (same rank) across face k, or -1
  double volume, pore_volume, cx, cy, cz;
  std::uint8_t outside;  // bit k: the face opposite vertex k is an outside face
  std::uint8_t pad[7];
};
static_assert(std::is_trivially_copyable_v<CellRecord>);

constexpr int kOutwardFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// MPI helpers: records of a trivially copyable type gathered in rank order.
template <class T>
std::vector<T> all_gather_records(const std::vector<T>& local, MPI_Comm comm, std::vector<std::size_t>* offsets) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  MPI_Datatype type;
  MPI_Type_contiguous(int(sizeof(T)), MPI_BYTE, &type);
  MPI_Type_commit(&type);
  int mine = int(local.size());
  std::vector<int> counts(size), displs(size);
  MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  std::size_t total = 0;
  for (int r = 0; r < size; ++r) {
    if (total > std::size_t(std::numeric_limits<int>::max()))
      throw RuntimeFailure("build_pore_network: too many records for one MPI_Allgatherv");
    displs[r] = int(total);
    total += std::size_t(counts[r]);
  }
  std::vector<T> all(total);
  MPI_Allgatherv(local.data(), mine, type, all.data(), counts.data(), displs.data(), type, comm);
  MPI_Type_free(&type);
  if (offsets) {
    offsets->assign(size + 1, 0);
    for (int r = 0; r < size; ++r) (*offsets)[r + 1] = (*offsets)[r] + std::size_t(counts[r]);
  }
  return all;
}

bool any_rank(bool v, MPI_Comm comm) {
  int in = v ? 1 : 0, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_MAX, comm);
  return out != 0;
}

// Collective: throws RuntimeFailure on every rank when any rank has a message (the message of the
// lowest such rank).
void fail_together(const std::string& message, MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int mine = message.empty() ? size : rank, first = size;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == size) return;
  std::string text = message;
  int length = int(text.size());
  MPI_Bcast(&length, 1, MPI_INT, first, comm);
  text.resize(std::size_t(length));
  MPI_Bcast(text.data(), length, MPI_CHAR, first, comm);
  if (size > 1 && rank != first) text += " (reported by rank " + std::to_string(first) + ")";
  throw RuntimeFailure(text);
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

class Builder {
 public:
  Builder(const TriangulationInput& in, MPI_Comm comm) : in_(in), comm_(comm) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }

  PoreNetwork build(TriangulationStats* stats) {
    const auto t_start = Clock::now();
    validate_and_model_axes();
    model_missing_regions();
    for (int a = 0; a < 3; ++a) any_periodic_ = any_periodic_ || axis_[a].kind == AxisKind::Periodic;
    check_coincident_grains();
    choose_split();
    double ghost = in_.image_shell > 0 ? in_.image_shell : default_ghost();
    int attempts = 0;
    const auto t0 = Clock::now();
    std::vector<CellRecord> owned;
    for (;; ghost *= 2) {
      ++attempts;
      if (attempt(ghost, owned)) break;
      if (attempts >= 60) throw RuntimeFailure("build_pore_network: the ghost shell never sufficed");
    }
    stats_.triangulate_s = seconds_since(t0) - stats_.cell_geometry_s;
    stats_.attempts = attempts;
    stats_.ghost = ghost;
    stats_.split_axis = split_;
    stats_.owned_cells = owned.size();
    dt_.reset();  // free the triangulation and the point set before the gathers
    points_ = PointSet{};
    bases_ = std::vector<Base>{};
    owned_ = std::vector<CellHandle>{};
    PoreNetwork net = assemble(owned);
    stats_.total_s = seconds_since(t_start);
    if (stats) *stats = stats_;
    return net;
  }

 private:
  const TriangulationInput& in_;
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::size_t grains_ = 0;
  double shell_ = 0;
  double scale_ = 1;  // length scale of the input, for tolerances
  std::array<AxisModel, 3> axis_{};
  bool has_walls_ = false;
  bool any_periodic_ = false;
  std::vector<MissingRegion> missing_;  // regions of the ideal image set outside the shell
  // Split: slab r owns the cells whose centroid c along split_ has bounds_[r-1] <= c < bounds_[r].
  int split_ = 0;
  std::vector<double> bounds_;
  double region_lo_ = -kInf, region_hi_ = kInf;  // the points this rank triangulates (split axis)
  std::array<double, 3> all_lo_{}, all_hi_{};     // bounding box of every generated point
  // Per attempt:
  std::vector<Base> bases_;
  std::vector<std::uint64_t> feet_;  // base keys of the feet inserted so far (sorted, global)
  PointSet points_;
  std::unique_ptr<Delaunay> dt_;
  std::vector<CellHandle> owned_;
  // Canonical grain of a foot (the smallest grain with the same unprojected coordinates), per
  // projection mask; built on first use.
  std::array<std::vector<std::pair<std::array<double, 3>, std::uint32_t>>, 8> canon_;
  std::array<bool, 8> canon_built_{};
  TriangulationStats stats_;

  double grain_coord(std::size_t i, int a) const { return a == 0 ? in_.x[i] : a == 1 ? in_.y[i] : in_.z[i]; }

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

  void check_coincident_grains() const {
    std::vector<std::uint32_t> order(grains_);
    std::iota(order.begin(), order.end(), 0u);
    auto pos = [&](std::uint32_t i) { return std::array<double, 3>{in_.x[i], in_.y[i], in_.z[i]}; };
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return pos(a) < pos(b); });
    std::size_t duplicates = 0;
    for (std::size_t i = 1; i < grains_; ++i) duplicates += pos(order[i]) == pos(order[i - 1]);
    if (duplicates)
      throw InputError("build_pore_network: coincident sphere centres (" + std::to_string(duplicates) +
                       " duplicates)");
  }

  // The longest extent of the grains (ties: the lower axis); equal grain counts per slab.
  void choose_split() {
    double best = -1;
    for (int a = 0; a < 3; ++a) {
      double mn = kInf, mx = -kInf;
      for (std::size_t i = 0; i < grains_; ++i) {
        mn = std::min(mn, grain_coord(i, a));
        mx = std::max(mx, grain_coord(i, a));
      }
      if (mx - mn > best) best = mx - mn, split_ = a;
    }
    bounds_.clear();
    if (size_ == 1) return;
    std::vector<std::pair<double, std::uint32_t>> order(grains_);
    for (std::size_t i = 0; i < grains_; ++i) order[i] = {grain_coord(i, split_), std::uint32_t(i)};
    std::sort(order.begin(), order.end());
    for (int r = 1; r < size_; ++r) bounds_.push_back(order[std::size_t(r) * grains_ / std::size_t(size_)].first);
  }

  // Three mean spacings of the grains (for an input without image shell: the open box).
  double default_ghost() const {
    double volume = 1, longest = 0;
    for (int a = 0; a < 3; ++a) {
      double mn = kInf, mx = -kInf;
      for (std::size_t i = 0; i < grains_; ++i) {
        mn = std::min(mn, grain_coord(i, a));
        mx = std::max(mx, grain_coord(i, a));
      }
      volume *= (mx - mn);
      longest = std::max(longest, mx - mn);
    }
    const double spacing = volume > 0 ? std::cbrt(volume / double(grains_)) : longest / std::cbrt(double(grains_));
    return spacing > 0 ? 3 * spacing : 1.0;
  }

  int owner_of(double c) const {
    return int(std::upper_bound(bounds_.begin(), bounds_.end(), c) - bounds_.begin());
  }

  // ---- keys and positions ------------------------------------------------------------------
  Vec3 base_position(std::uint32_t grain, const Projection& proj) const {
    Vec3 p{in_.x[grain], in_.y[grain], in_.z[grain]};
    for (int a = 0; a < 3; ++a)
      if (proj[a] != 0) p[a] = proj[a] < 0 ? axis_[a].lo : axis_[a].hi;
    return p;
  }
  Vec3 key_position(std::uint64_t key) const {
    Vec3 p = base_position(key_grain(key), key_projection(key));
    const std::array<int, 3> l = key_label(key);
    for (int a = 0; a < 3; ++a) p[a] = copy_coordinate(axis_[a], p[a], l[a]);
    return p;
  }
  double key_radius(std::uint64_t key) const {
    const Projection pr = key_projection(key);
    return (pr[0] != 0 || pr[1] != 0 || pr[2] != 0) ? 0.0 : in_.radius[key_grain(key)];
  }

  std::uint32_t canonical_grain(std::uint32_t grain, const Projection& proj) {
    int mask = 0;
    for (int a = 0; a < 3; ++a)
      if (proj[a] != 0) mask |= 1 << a;
    auto masked = [&](std::uint32_t i) {
      std::array<double, 3> c{in_.x[i], in_.y[i], in_.z[i]};
      for (int a = 0; a < 3; ++a)
        if (mask & (1 << a)) c[a] = 0.0;
      return c;
    };
    auto& table = canon_[mask];
    if (!canon_built_[mask]) {
      table.resize(grains_);
      for (std::size_t i = 0; i < grains_; ++i) table[i] = {masked(std::uint32_t(i)), std::uint32_t(i)};
      std::sort(table.begin(), table.end());
      canon_built_[mask] = true;
    }
    const auto c = masked(grain);
    const auto it = std::lower_bound(table.begin(), table.end(), std::make_pair(c, std::uint32_t(0)));
    return (it != table.end() && it->first == c) ? it->second : grain;
  }

  // Shift (per periodic axis) that brings a simplex of n vertices into its representative copy,
  // the one whose centroid lies in [lo, hi). Computed from the base coordinates (identical for
  // every copy) summed in base-key order and the integer labels, so that exactly one copy of
  // every class gets shift 0, on every rank alike.
  template <std::size_t N>
  std::array<int, 3> representative_shift(std::array<std::uint64_t, N> keys) const {
    constexpr long n = long(N);
    std::array<int, 3> shift{0, 0, 0};
    bool periodic = false;
    for (int a = 0; a < 3; ++a) periodic = periodic || axis_[a].kind == AxisKind::Periodic;
    if (!periodic) return shift;
    std::sort(keys.begin(), keys.end());  // base-major: equal bases are adjacent, in base order
    std::array<Vec3, N> base;
    std::array<std::array<int, 3>, N> label;
    for (std::size_t i = 0; i < N; ++i) {
      base[i] = base_position(key_grain(keys[i]), key_projection(keys[i]));
      label[i] = key_label(keys[i]);
    }
    for (int a = 0; a < 3; ++a) {
      const AxisModel& m = axis_[a];
      if (m.kind != AxisKind::Periodic) continue;
      double sum = 0;
      long labels = 0;
      for (std::size_t i = 0; i < N; ++i) {
        sum += base[i][a];
        labels += label[i][a];
      }
      const double u = (sum / double(n) - m.lo) / m.period;
      const long q = floor_div(labels, n);
      const long r = labels - n * q;
      shift[a] = int(q + long(std::floor(u + double(r) / double(n))));
    }
    return shift;
  }

  // The same shift for a cell of this rank's triangulation, from the local arrays (the same values
  // in the same order as from the keys: base positions are computed alike).
  std::array<int, 3> local_shift(CellHandle c) const {
    std::array<int, 3> shift{0, 0, 0};
    if (!any_periodic_) return shift;
    std::array<std::uint32_t, 4> pts;
    for (int k = 0; k < 4; ++k) pts[k] = c->vertex(k)->info();
    std::sort(pts.begin(), pts.end(), [&](std::uint32_t p, std::uint32_t q) { return points_.key[p] < points_.key[q]; });
    for (int a = 0; a < 3; ++a) {
      const AxisModel& m = axis_[a];
      if (m.kind != AxisKind::Periodic) continue;
      double sum = 0;
      long labels = 0;
      for (std::uint32_t p : pts) {
        sum += bases_[points_.base[p]].position[a];
        labels += points_.label[p][a];
      }
      const double u = (sum / 4.0 - m.lo) / m.period;
      const long q = floor_div(labels, 4);
      const long r = labels - 4 * q;
      shift[a] = int(q + long(std::floor(u + double(r) / 4.0)));
    }
    return shift;
  }
  // Centroid (summed in key order) of a cell of this rank's triangulation.
  Vec3 local_centroid(CellHandle c) const {
    std::array<std::uint32_t, 4> pts;
    for (int k = 0; k < 4; ++k) pts[k] = c->vertex(k)->info();
    std::sort(pts.begin(), pts.end(), [&](std::uint32_t p, std::uint32_t q) { return points_.key[p] < points_.key[q]; });
    Vec3 sum{};
    for (std::uint32_t p : pts) sum = sum + points_.position(p);
    return 0.25 * sum;
  }
  bool owned_here(CellHandle c) const { return size_ == 1 || owner_of(local_centroid(c)[split_]) == rank_; }

  std::array<std::uint64_t, 4> cell_keys(CellHandle c) const {
    std::array<std::uint64_t, 4> k;
    for (int i = 0; i < 4; ++i) k[i] = points_.key[c->vertex(i)->info()];
    return k;
  }
  bool sphere_inside_region(CellHandle c) const {
    if (covers_all()) return true;
    std::array<Vec3, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = points_.position(c->vertex(k)->info());
    const Sphere s = circumsphere(p);
    const double tol = 1e-9 * scale_;
    return std::isfinite(s.radius) && s.centre[split_] - s.radius >= region_lo_ + tol &&
           s.centre[split_] + s.radius <= region_hi_ - tol;
  }
  // Every generated point lies in this rank's region (then its triangulation is the whole one).
  bool covers_all() const { return all_lo_[split_] >= region_lo_ && all_hi_[split_] <= region_hi_; }

  // Regions where images or mirrors of the ideal (infinite) set exist but are not generated.
  void model_missing_regions() {
    missing_.clear();
    std::array<double, 3> ext_lo, ext_hi;
    for (int a = 0; a < 3; ++a) {
      double mn = kInf, mx = -kInf;
      for (std::size_t i = 0; i < grains_; ++i) {
        mn = std::min(mn, grain_coord(i, a));
        mx = std::max(mx, grain_coord(i, a));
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
        missing_.push_back(r);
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
  }

  // A kept cell is Delaunay for the whole (infinite) image set only if its circumsphere stays
  // clear of the regions where images or mirrors exist but were not generated. Empty if it does.
  std::string shell_violation(CellHandle c) const {
    if (missing_.empty()) return {};
    const double tol = 1e-12 * scale_;
    std::array<Vec3, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = points_.position(c->vertex(k)->info());
    const Sphere s = circumsphere(p);
    for (const MissingRegion& r : missing_) {
      if (!(distance_to_box(s.centre, r) + tol >= s.radius)) {
        std::ostringstream msg;
        msg << "build_pore_network: image_shell " << shell_ << " is too thin: the circumsphere of a "
            << "kept cell (centre " << s.centre.x << ' ' << s.centre.y << ' ' << s.centre.z << ", radius "
            << s.radius << ") reaches the " << r.what << ", so the cell need not be Delaunay; increase image_shell";
        bool open_side = false;  // an axis end closed neither by a period nor by a wall
        for (int a = 0; a < 3; ++a)
          open_side = open_side || axis_[a].kind == AxisKind::Free ||
                      (axis_[a].kind == AxisKind::Walls && !(axis_[a].lower && axis_[a].upper));
        if (open_side)
          msg << " (an open side next to periodic axes or walls gives convex-hull slivers whose "
                 "spheres are unbounded: close it with a wall plane instead)";
        return msg.str();
      }
    }
    return {};
  }

  // ---- points ------------------------------------------------------------------------------
  void add_base(std::uint32_t grain, const Projection& proj) {
    bases_.push_back({grain, proj, base_position(grain, proj), base_key(grain, proj)});
  }

  // Generates the copies of bases [first, end), keeps those in this rank's region along the split
  // axis and inserts them (one batch, spatially sorted by CGAL). Returns false when two points
  // coincide (a vertex lost).
  bool insert_new_points(std::size_t first_base) {
    const std::size_t first_point = points_.size();
    std::array<std::vector<AxisCopy>, 3> copies;
    for (std::size_t b = first_base; b < bases_.size(); ++b) {
      const Base& base = bases_[b];
      for (int a = 0; a < 3; ++a)
        axis_copies(axis_[a], base.position[a], base.projection[a] != 0, shell_, copies[a]);
      for (const AxisCopy& cx : copies[0])
        for (const AxisCopy& cy : copies[1])
          for (const AxisCopy& cz : copies[2]) {
            const double c[3] = {cx.coordinate, cy.coordinate, cz.coordinate};
            for (int a = 0; a < 3; ++a) {
              all_lo_[a] = std::min(all_lo_[a], c[a]);
              all_hi_[a] = std::max(all_hi_[a], c[a]);
            }
            if (!(c[split_] >= region_lo_ && c[split_] <= region_hi_)) continue;
            const Label l{std::int8_t(cx.label), std::int8_t(cy.label), std::int8_t(cz.label)};
            points_.base.push_back(std::uint32_t(b));
            points_.label.push_back(l);
            points_.x.push_back(c[0]);
            points_.y.push_back(c[1]);
            points_.z.push_back(c[2]);
            points_.key.push_back(point_key(base.key, l));
          }
    }
    if (points_.size() > std::numeric_limits<std::uint32_t>::max())
      throw InputError("build_pore_network: too many points (images) for 32-bit indices");
    std::vector<std::pair<CgalPoint, std::uint32_t>> batch;
    batch.reserve(points_.size() - first_point);
    for (std::size_t i = first_point; i < points_.size(); ++i)
      batch.emplace_back(CgalPoint(points_.x[i], points_.y[i], points_.z[i]), std::uint32_t(i));
    const std::size_t before = dt_->number_of_vertices();
    dt_->insert(batch.begin(), batch.end());
    return dt_->number_of_vertices() - before == batch.size();
  }

  // ---- one attempt with ghost shell `ghost` ---------------------------------------------------
  // Returns false (on every rank) when some rank's owned cells reach beyond its region.
  bool attempt(double ghost, std::vector<CellRecord>& records) {
    const auto t_begin = Clock::now();
    region_lo_ = rank_ == 0 ? -kInf : bounds_[rank_ - 1] - ghost;
    region_hi_ = rank_ == size_ - 1 ? kInf : bounds_[rank_] + ghost;
    all_lo_ = {kInf, kInf, kInf};
    all_hi_ = {-kInf, -kInf, -kInf};
    bases_.clear();
    feet_.clear();
    points_.clear();
    owned_.clear();
    records.clear();
    dt_ = std::make_unique<Delaunay>();
    bases_.reserve(grains_ + grains_ / 8);
    for (std::size_t i = 0; i < grains_; ++i) add_base(std::uint32_t(i), {0, 0, 0});
    insert_new_points(0);  // grains are distinct (checked) and so are their copies
    const bool flat = dt_->dimension() != 3;
    if (any_rank(flat, comm_)) {
      if (!any_rank(!covers_all(), comm_))
        throw InputError("build_pore_network: the sphere centres (with their images) are coplanar");
      return false;  // a slab too thin to span three dimensions
    }
    if (has_walls_ && !add_wall_feet()) return false;
    stats_.local_points = points_.size();
    return classify_and_record(records, t_begin);
  }

  // Mirrors alone leave, along each wall, Delaunay polytopes centred on the wall plane (every
  // grain whose Voronoi cell reaches the wall is cospherical with its mirror), split arbitrarily
  // into tetrahedra that cross the wall. The feet of those grains on the wall lie strictly inside
  // such spheres, so inserting them removes every crossing cell (docs/PORES.md): in rounds, the
  // feet of the grain-side vertices of the crossing cells (one per periodic class, the
  // representative, on the rank that owns its centroid) are gathered from all ranks and inserted
  // everywhere, until no rank finds a crossing cell.
  bool add_wall_feet() {
    for (int round = 0;; ++round) {
      std::vector<std::uint64_t> proposals;
      bool wider = false;
      for (auto c = dt_->finite_cells_begin(); c != dt_->finite_cells_end(); ++c) {
        int state = 0;  // 0 unknown, 1 owned here, -1 not
        Vec3 centroid{};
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
          if (state == 0) {
            const auto s = local_shift(c);
            centroid = local_centroid(c);
            state = (s[0] == 0 && s[1] == 0 && s[2] == 0 && (size_ == 1 || owner_of(centroid[split_]) == rank_)) ? 1 : -1;
          }
          if (state < 0) break;
          // One copy of each crossing cell: its centroid in the chamber along the other wall axes
          // (cells beyond another wall, among them the hull slivers at the outer end of the
          // mirror layers, do not count).
          bool inside = true;
          for (int b = 0; b < 3; ++b)
            if (b != a && axis_[b].kind == AxisKind::Walls)
              inside = inside && centroid[b] >= axis_[b].lo && centroid[b] <= axis_[b].hi;
          if (!inside) continue;
          if (!sphere_inside_region(c)) wider = true;
          for (int k = 0; k < 4; ++k) {
            const std::uint32_t p = c->vertex(k)->info();
            const Base& b = bases_[points_.base[p]];
            if (points_.label[p][a] != 0 || b.projection[a] != 0) continue;
            for (int side = -1; side <= 1; side += 2) {
              if ((side < 0 && !below) || (side > 0 && !above)) continue;
              Projection proj = b.projection;
              proj[a] = std::int8_t(side);
              // Two grains on one normal line share their foot: one point, keyed by the smaller.
              proposals.push_back(base_key(canonical_grain(b.grain, proj), proj));
            }
          }
        }
      }
      if (any_rank(wider, comm_)) return false;
      std::vector<std::uint64_t> all = all_gather_records(proposals, comm_, nullptr);
      std::sort(all.begin(), all.end());
      all.erase(std::unique(all.begin(), all.end()), all.end());
      std::vector<std::uint64_t> fresh;
      std::set_difference(all.begin(), all.end(), feet_.begin(), feet_.end(), std::back_inserter(fresh));
      if (fresh.empty()) return true;
      if (round >= 30)
        throw RuntimeFailure("build_pore_network: cells still cross a wall after 30 rounds of wall "
                             "feet (degenerate packing?)");
      const std::size_t first_new = bases_.size();
      for (std::uint64_t k : fresh) {
        const std::uint32_t grain = std::uint32_t(k >> 6);
        add_base(grain, key_projection(k << 24));
      }
      std::vector<std::uint64_t> merged;
      std::merge(feet_.begin(), feet_.end(), fresh.begin(), fresh.end(), std::back_inserter(merged));
      feet_.swap(merged);
      // A foot that landed on an existing point would have overwritten that vertex's index.
      const bool lost = !insert_new_points(first_new);
      fail_together(lost ? "build_pore_network: a wall foot coincides with another point" : "", comm_);
    }
  }

  // Keeps the owned cells (chamber, representative copy, centroid in this slab), checks them and
  // fills their records (canonical vertex order, neighbours, outside faces, cell geometry).
  bool classify_and_record(std::vector<CellRecord>& records, Clock::time_point) {
    for (auto c = dt_->all_cells_begin(); c != dt_->all_cells_end(); ++c) {
      if (dt_->is_infinite(c)) {
        c->info() = kOutsideChamber;
        continue;
      }
      bool chamber = true;
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t p = c->vertex(k)->info();
        for (int a = 0; a < 3; ++a)
          if (axis_[a].kind == AxisKind::Walls && points_.label[p][a] != 0) chamber = false;
      }
      if (!chamber) {
        c->info() = kOutsideChamber;
        continue;
      }
      const auto s = local_shift(c);
      if (s[0] == 0 && s[1] == 0 && s[2] == 0 && owned_here(c)) {
        c->info() = std::int64_t(owned_.size());
        owned_.push_back(c);
      } else {
        c->info() = kChamber;
      }
    }
    // Checks: Delaunay in the whole point set (circumsphere inside the region), the image shell
    // (as on one rank), and the outside faces (a wall face, or a hull face with nothing beyond).
    bool wider = false;
    std::string failure;
    const bool whole = covers_all();
    for (const CellHandle& c : owned_) {
      if (!sphere_inside_region(c)) wider = true;
      if (failure.empty()) failure = shell_violation(c);
      if (whole) continue;
      for (int k = 0; k < 4; ++k) {
        const CellHandle n = c->neighbor(k);
        if (n->info() != kOutsideChamber) continue;
        std::array<Vec3, 3> q;
        std::array<std::uint32_t, 3> qp;
        for (int i = 0; i < 3; ++i) {
          qp[i] = c->vertex(kOutwardFace[k][i])->info();
          q[i] = points_.position(qp[i]);
        }
        if (dt_->is_infinite(n)) {
          // Nothing beyond the face's plane among the points outside the region.
          const Vec3 normal = cross(q[1] - q[0], q[2] - q[0]);
          for (int side = 0; side < 2 && !wider; ++side) {
            std::array<double, 3> lo = all_lo_, hi = all_hi_;
            if (side == 0) hi[split_] = std::min(hi[split_], region_lo_);
            else lo[split_] = std::max(lo[split_], region_hi_);
            if (!(hi[split_] >= lo[split_])) continue;
            for (int corner = 0; corner < 8; ++corner) {
              const Vec3 x{(corner & 1) ? hi[0] : lo[0], (corner & 2) ? hi[1] : lo[1], (corner & 4) ? hi[2] : lo[2]};
              if (dot(normal, x - q[0]) > 0) wider = true;
            }
          }
        } else {
          // A wall face: three feet on one wall plane.
          bool wall_face = false;
          for (int a = 0; a < 3 && !wall_face; ++a) {
            const int side = bases_[points_.base[qp[0]]].projection[a];
            if (side == 0) continue;
            wall_face = true;
            for (int i = 0; i < 3; ++i)
              wall_face = wall_face && bases_[points_.base[qp[i]]].projection[a] == side && points_.label[qp[i]][a] == 0;
          }
          if (!wall_face) wider = true;
        }
      }
    }
    fail_together(failure, comm_);
    if (any_rank(wider, comm_)) return false;

    const auto t_geometry = Clock::now();
    records.resize(owned_.size());
    for (std::size_t i = 0; i < owned_.size(); ++i) {
      const CellHandle c = owned_[i];
      CellRecord& r = records[i];
      std::memset(&r, 0, sizeof r);
      // Canonical order: the keys sorted, the last two swapped when that permutation is odd (so
      // that the order keeps CGAL's positive orientation).
      std::array<int, 4> perm{0, 1, 2, 3};
      const auto keys = cell_keys(c);
      std::sort(perm.begin(), perm.end(), [&](int a, int b) { return keys[a] < keys[b]; });
      int inversions = 0;
      for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b) inversions += perm[a] > perm[b];
      if (inversions % 2) std::swap(perm[2], perm[3]);
      std::array<Vec3, 4> p;
      std::array<double, 4> radius;
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t v = c->vertex(perm[k])->info();
        r.key[k] = points_.key[v];
        p[k] = points_.position(v);
        radius[k] = key_radius(r.key[k]);
        const CellHandle n = c->neighbor(perm[k]);
        r.local_neighbour[k] = n->info() >= 0 ? std::int32_t(n->info()) : -1;
        if (n->info() == kOutsideChamber) r.outside |= std::uint8_t(1u << k);
      }
      const double vol6 = dot(p[1] - p[0], cross(p[2] - p[0], p[3] - p[0]));
      if (!(vol6 > 0) &&
          CGAL::orientation(c->vertex(perm[0])->point(), c->vertex(perm[1])->point(), c->vertex(perm[2])->point(),
                            c->vertex(perm[3])->point()) != CGAL::POSITIVE)
        failure = "build_pore_network: a kept cell is not positively oriented";
      r.volume = tetrahedron_volume(p[0], p[1], p[2], p[3]);
      r.pore_volume = free_pore_volume(p, radius);
      const Vec3 centre = cell_centre(p);
      r.cx = centre.x, r.cy = centre.y, r.cz = centre.z;
    }
    stats_.cell_geometry_s = seconds_since(t_geometry);
    fail_together(failure, comm_);
    return true;
  }

  // ---- network (replicated) ------------------------------------------------------------------
  FaceKey canonical_face_key(const std::array<std::uint64_t, 4>& cell, int k) const {
    std::array<std::uint64_t, 3> pts;
    for (int i = 0; i < 3; ++i) pts[i] = cell[kOutwardFace[k][i]];
    const std::array<int, 3> s = representative_shift<3>(pts);
    FaceKey key;
    for (int i = 0; i < 3; ++i) {
      std::array<int, 3> l = key_label(pts[i]);
      for (int a = 0; a < 3; ++a) l[a] -= s[a];
      key.v[i] = point_key(key_base(pts[i]), l);
    }
    std::sort(key.v.begin(), key.v.end());
    return key;
  }

  PoreNetwork assemble(const std::vector<CellRecord>& owned) {
    auto t = Clock::now();
    std::vector<std::size_t> offsets;  // records of rank r: [offsets[r], offsets[r + 1])
    const std::vector<CellRecord> all = all_gather_records(owned, comm_, &offsets);
    const std::size_t cells = all.size();
    if (cells == 0) throw InputError("build_pore_network: no cell inside the box");
    std::vector<int> rank_of(cells);
    for (int r = 0; r < size_; ++r)
      for (std::size_t i = offsets[r]; i < offsets[r + 1]; ++i) rank_of[i] = r;
    // Canonical cell order: by the Z-order (Morton) code of the cell centre on a 2^21 grid over
    // the grains' bounding box (neighbours stay near in memory and in the pressure matrix), ties
    // by the sorted vertex keys. Both are functions of the cell alone, the same on every rank.
    struct SortKey {
      std::uint64_t code;
      std::array<std::uint64_t, 4> keys;
      std::uint32_t record;
      bool operator<(const SortKey& o) const { return code != o.code ? code < o.code : keys < o.keys; }
    };
    std::array<double, 3> box_lo, box_hi;
    for (int a = 0; a < 3; ++a) {
      box_lo[a] = kInf, box_hi[a] = -kInf;
      for (std::size_t i = 0; i < grains_; ++i) {
        box_lo[a] = std::min(box_lo[a], grain_coord(i, a));
        box_hi[a] = std::max(box_hi[a], grain_coord(i, a));
      }
    }
    auto morton = [&](const CellRecord& r) {
      const double c[3] = {r.cx, r.cy, r.cz};
      std::uint64_t code = 0;
      std::array<std::uint64_t, 3> q;
      for (int a = 0; a < 3; ++a) {
        const double extent = box_hi[a] - box_lo[a];
        const double u = extent > 0 ? (c[a] - box_lo[a]) / extent : 0.0;
        const double scaled = std::floor(u * double(1 << 21));
        q[a] = !(scaled > 0) ? 0 : scaled >= double((1 << 21) - 1) ? std::uint64_t((1 << 21) - 1) : std::uint64_t(scaled);
      }
      const int axes[3] = {in_.front_axis, (in_.front_axis + 1) % 3, (in_.front_axis + 2) % 3};
      for (int bit = 20; bit >= 0; --bit)
        for (int a : axes) code = (code << 1) | ((q[a] >> bit) & 1u);
      return code;
    };
    std::vector<SortKey> sort_keys(cells);
    for (std::size_t i = 0; i < cells; ++i) {
      const auto& k = all[i].key;
      sort_keys[i] = {morton(all[i]), {k[0], k[1], std::min(k[2], k[3]), std::max(k[2], k[3])}, std::uint32_t(i)};
    }
    std::sort(sort_keys.begin(), sort_keys.end());
    for (std::size_t c = 1; c < cells; ++c)
      if (sort_keys[c].keys == sort_keys[c - 1].keys)
        throw RuntimeFailure("build_pore_network: a cell was kept twice (internal error)");
    std::vector<std::uint32_t> order(cells);
    for (std::size_t c = 0; c < cells; ++c) order[c] = sort_keys[c].record;
    sort_keys = std::vector<SortKey>{};
    std::vector<std::uint32_t> index_of(cells);
    for (std::size_t c = 0; c < cells; ++c) index_of[order[c]] = std::uint32_t(c);

    PoreNetwork net;
    // Vertices: the grains (index = grain), then the other points in key order.
    std::vector<std::uint64_t> others;
    for (const CellRecord& r : all)
      for (std::uint64_t k : r.key)
        if (!key_is_grain(k)) others.push_back(k);
    std::sort(others.begin(), others.end());
    others.erase(std::unique(others.begin(), others.end()), others.end());
    const std::size_t vertices = grains_ + others.size();
    net.vertex_grain.reserve(vertices);
    net.vertex_kind.reserve(vertices);
    net.vx.reserve(vertices);
    net.vy.reserve(vertices);
    net.vz.reserve(vertices);
    net.vradius.reserve(vertices);
    net.vertex_label.reserve(vertices);
    net.vertex_projection.reserve(vertices);
    auto push_vertex = [&](std::uint64_t key) {
      const Projection proj = key_projection(key);
      const std::array<int, 3> label = key_label(key);
      const bool foot = proj[0] != 0 || proj[1] != 0 || proj[2] != 0;
      bool mirror = false, image = false;
      for (int a = 0; a < 3; ++a)
        if (label[a] != 0) (axis_[a].kind == AxisKind::Walls ? mirror : image) = true;
      const Vec3 p = key_position(key);
      net.vertex_grain.push_back(key_grain(key));
      net.vertex_kind.push_back(foot     ? VertexKind::WallFoot
                                : mirror ? VertexKind::WallMirror
                                : image  ? VertexKind::PeriodicImage
                                         : VertexKind::Grain);
      net.vx.push_back(p.x);
      net.vy.push_back(p.y);
      net.vz.push_back(p.z);
      net.vradius.push_back(key_radius(key));
      net.vertex_label.push_back({std::int8_t(label[0]), std::int8_t(label[1]), std::int8_t(label[2])});
      net.vertex_projection.push_back(proj);
    };
    for (std::size_t i = 0; i < grains_; ++i) push_vertex(point_key(base_key(std::uint32_t(i), {0, 0, 0}), Label{0, 0, 0}));
    for (std::uint64_t k : others) push_vertex(k);
    auto vertex_of = [&](std::uint64_t key) -> std::uint32_t {
      if (key_is_grain(key)) return key_grain(key);
      return std::uint32_t(grains_ + std::size_t(std::lower_bound(others.begin(), others.end(), key) - others.begin()));
    };

    net.cell_vertex.resize(cells);
    net.cell_volume.resize(cells);
    net.pore_volume.resize(cells);
    net.cx.resize(cells);
    net.cy.resize(cells);
    net.cz.resize(cells);
    for (std::size_t c = 0; c < cells; ++c) {
      const CellRecord& r = all[order[c]];
      for (int k = 0; k < 4; ++k) net.cell_vertex[c][k] = vertex_of(r.key[k]);
      net.cell_volume[c] = r.volume;
      net.pore_volume[c] = r.pore_volume;
      net.cx[c] = r.cx;
      net.cy[c] = r.cy;
      net.cz[c] = r.cz;
    }

    // Faces, numbered in order of first appearance over the sorted cells; face_cell {a, b}, a < b
    // (or a = b: a cell next to its own image) or b = kNoCell. Neighbours owned by the same rank
    // are paired directly, the others by the canonical face key.
    constexpr std::uint32_t kUnset = std::numeric_limits<std::uint32_t>::max();
    net.cell_face.assign(cells, {kUnset, kUnset, kUnset, kUnset});
    net.face_cell.reserve(2 * cells + cells / 16);
    net.face_vertex.reserve(2 * cells + cells / 16);
    auto new_face = [&](std::size_t c, int k, std::int64_t other) {
      const std::uint32_t f = std::uint32_t(net.face_cell.size());
      net.face_cell.push_back({std::int64_t(c), other});
      std::array<std::uint32_t, 3> fv;
      for (int i = 0; i < 3; ++i) fv[i] = net.cell_vertex[c][kOutwardFace[k][i]];
      net.face_vertex.push_back(fv);
      net.cell_face[c][k] = f;
      return f;
    };
    std::unordered_map<FaceKey, std::uint32_t, FaceKeyHash> open_faces;
    std::size_t unpaired_outside = 0;
    for (std::size_t c = 0; c < cells; ++c) {
      const std::size_t ri = order[c];
      const CellRecord& r = all[ri];
      for (int k = 0; k < 4; ++k) {
        if (net.cell_face[c][k] != kUnset) continue;
        if (r.outside & (1u << k)) {
          new_face(c, k, kNoCell);
          ++unpaired_outside;
          continue;
        }
        if (r.local_neighbour[k] >= 0) {
          const std::size_t ni = offsets[rank_of[ri]] + std::size_t(r.local_neighbour[k]);
          const std::size_t n = index_of[ni];
          if (n <= c) throw RuntimeFailure("build_pore_network: internal error, neighbours disagree");
          int kn = -1;
          for (int j = 0; j < 4; ++j) {
            bool shared = false;
            for (int i = 0; i < 3; ++i) shared = shared || all[ni].key[j] == r.key[kOutwardFace[k][i]];
            if (!shared) kn = j;
          }
          const std::uint32_t f = new_face(c, k, std::int64_t(n));
          net.cell_face[n][kn] = f;
          continue;
        }
        const FaceKey key = canonical_face_key(r.key, k);
        auto it = open_faces.find(key);
        if (it == open_faces.end()) {
          open_faces.emplace(key, new_face(c, k, kNoCell));
        } else {
          net.face_cell[it->second][1] = std::int64_t(c);
          net.cell_face[c][k] = it->second;
          open_faces.erase(it);
        }
      }
    }
    if (!open_faces.empty())
      throw RuntimeFailure("build_pore_network: " + std::to_string(open_faces.size()) +
                           " throats found no partner: the triangulation is not periodic (degenerate, "
                           "e.g. lattice, positions or a too thin image_shell) or cells are missing");
    for (const auto& f : net.cell_face)
      for (std::uint32_t x : f)
        if (x == kUnset) throw RuntimeFailure("build_pore_network: internal error, cell face unset");
    set_flags(net, order, rank_of);
    stats_.assemble_s = seconds_since(t);

    // Face geometry: each face by the rank that owns face_cell[f][0], then gathered.
    t = Clock::now();
    face_geometry(net, order, rank_of);
    stats_.face_geometry_s = seconds_since(t);
    return net;
  }

  void face_geometry(PoreNetwork& net, const std::vector<std::uint32_t>& order, const std::vector<int>& rank_of) {
    const std::size_t faces = net.faces();
    auto face_owner = [&](std::size_t f) { return rank_of[order[std::size_t(net.face_cell[f][0])]]; };
    constexpr int kFields = 7;
    std::vector<std::array<double, kFields>> mine;
    for (std::size_t f = 0; f < faces; ++f) {
      if (face_owner(f) != rank_) continue;
      const ThroatGeometry t = throat_geometry(net, f);
      const std::array<double, kFields> g{t.area, t.free_area, t.r_c, t.r_e, t.r_eff, t.length, t.rc_fallback ? 1.0 : 0.0};
      mine.push_back(g);
    }
    stats_.held_faces = mine.size();
    std::vector<std::size_t> offsets;
    const auto all = all_gather_records(mine, comm_, &offsets);
    resize_throat_arrays(net);
    std::vector<std::size_t> cursor(offsets.begin(), offsets.end() - 1);
    for (std::size_t f = 0; f < faces; ++f) {
      const auto& g = all[cursor[face_owner(f)]++];
      set_throat_geometry(net, f, {g[0], g[1], g[2], g[3], g[4], g[5], g[6] != 0});
    }
  }

  void set_flags(PoreNetwork& net, const std::vector<std::uint32_t>& order, const std::vector<int>& rank_of) const {
    const int fa = in_.front_axis;
    const std::span<const double> coord = fa == 0 ? in_.x : fa == 1 ? in_.y : in_.z;
    const double lowest = *std::min_element(coord.begin(), coord.end());
    const double highest = *std::max_element(coord.begin(), coord.end());
    const double bottom = lowest + in_.boundary_layer, top = highest - in_.boundary_layer;
    net.cell_flags.assign(net.cells(), 0);
    for (std::size_t c = 0; c < net.cells(); ++c) {
      std::uint8_t flags = rank_of[order[c]] == rank_ ? kLocallyOwned : 0;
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

PoreNetwork build_pore_network(const TriangulationInput& in, MPI_Comm comm, TriangulationStats* stats) {
  return Builder(in, comm).build(stats);
}

PoreNetwork build_pore_network(const TriangulationInput& in) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized)
    throw RuntimeFailure("build_pore_network: MPI is not initialised (MPI_COMM_SELF is used)");
  return build_pore_network(in, MPI_COMM_SELF, nullptr);
}

}  // namespace wetcd::pores
