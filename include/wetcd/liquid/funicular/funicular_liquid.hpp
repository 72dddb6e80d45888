#pragma once
// The funicular state (chapter Sec. 3.3, 4.2): liquid bodies on the pore network of a packing
// of fixed grains. A body is a single bridge (pendular) or a cluster: filled pore bodies, wet
// throats with their menisci, and the bridges on the edges of those throats, all at one Laplace
// pressure P = -2 gamma / r_men. Liquid volume is the state that is conserved; pressures follow
// from it (Eq. 6-7). Instability criteria i1-i4 and d1-d3 (Sec. 3.3.2) change the bodies' shape
// one jump at a time, film flux (Eq. 8) moves liquid between bodies that share a grain, and a
// source (condensation, injection) adds or removes liquid. docs/FUNICULAR.md states every
// reading. This class makes no MPI call: every rank holds the same network and runs the same
// arithmetic in the same order, so results do not depend on the rank count.
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <span>

#include "wetcd/core/domain.hpp"
#include "wetcd/core/vec3.hpp"
#include "wetcd/liquid/bridge_law.hpp"
#include "wetcd/pores/meniscus.hpp"
#include "wetcd/pores/network_motion.hpp"
#include "wetcd/pores/pore_network.hpp"

namespace wetcd::funicular {

struct Parameters {
  double surface_tension = 0;
  double contact_angle = 0;     // radians
  double epsilon = 0;           // Eq. 7: geometric correction of the menisci's bridge shares
  double drainage_lambda = 0;   // d1: a liquid throat drains when a meniscus height < lambda R
  double film_conductance = 0;  // omega of Eq. 8, 1/time
  std::uint64_t max_events = 0; // criteria fired in one relaxation before it is called runaway
};

// Morphology classes (Sec. 3.3; Scheel 2008, Melnikov et al. 2016).
enum class Morphology : std::uint8_t { Bridge = 0, Trimer = 1, Pentamer = 2, Heptamer = 3, Tetrahedral = 4, Large = 5 };
inline constexpr int kMorphologies = 6;
const char* morphology_name(Morphology m);

// Criteria in the order they are tested.
enum Criterion : int { kI1 = 0, kI2, kI3, kI4, kD1, kD2, kD3, kCriteria };
const char* criterion_name(int c);

// A liquid bridge between two grains (slots lo < hi), on a network edge or not.
struct BridgeSite {
  std::uint32_t lo = 0, hi = 0;
  double gap = 0;     // surface gap (fixed grains)
  double radius = 0;  // harmonic mean radius of the pair
};

// What the relaxation did (cumulative over the run).
struct Report {
  std::array<std::uint64_t, kCriteria> fired{};  // per criterion
  std::uint64_t deferred = 0;      // i1 and pore fillings refused: the liquid would not hold the new menisci
  std::uint64_t film_limited = 0;  // film steps in which a pair's exchange was capped (stability)
  std::uint64_t overfull = 0;      // cluster solves whose volume exceeded what the bracket holds
  std::uint64_t dissolved = 0;     // parts of a split that held no liquid at the common pressure
  std::uint64_t relaxations = 0;
  std::uint64_t solves = 0;        // cluster pressure solves
  double source_volume = 0;        // liquid added by the source so far (negative: removed)
  std::uint64_t rebuilds = 0;      // networks adopted after the grains moved (moving grains)
  double rebuild_change = 0;       // liquid created (+) or lost (-) by those rebuilds, summed
  std::uint64_t formed = 0;        // bridges formed where moving grains came into contact
};

// One cluster, for files and series.
struct ClusterSummary {
  double volume = 0, pressure = 0, radius = 0, trapped_gas = 0;
  std::uint32_t pores = 0, throats = 0, menisci = 0, bridges = 0;
  Morphology morphology = Morphology::Large;
};

class FunicularLiquid {
 public:
  // `net` is the pore network of the grains (vertices: grains, periodic images and the feet of
  // grains on walls); slot_radius the grains' radii by slot (the network's vertex_grain). Walls
  // are dry: no bridge joins a grain to a wall, and a wall takes no liquid force.
  FunicularLiquid(pores::PoreNetwork net, std::vector<double> slot_radius,
                  std::shared_ptr<const liquid::BridgeLaw> law, Parameters par);

  // --- set-up (before the first relaxation)
  // A bridge site with its liquid, in ascending (lo, hi) order. Throws InputError for an
  // unordered pair; the first relaxation refuses a bridge too small to span its gap.
  void add_bridge(const BridgeSite& site, double volume);
  void set_film(std::vector<double> film) { film_ = std::move(film); }
  // Restores a saved state (the arrays of the accessors below, bridges in add_bridge order);
  // the clusters are placed at the radii written, without a new solve, so that a run continues
  // bitwise. Throws InputError naming `what` on inconsistent sizes or values.
  void restore(const std::vector<double>& bridge_volume, const std::vector<std::uint8_t>& bridge_alive,
               const std::vector<std::int32_t>& face_cluster, const std::vector<std::int32_t>& cell_cluster,
               const std::vector<double>& cell_gas, const std::vector<double>& cluster_volume,
               const std::vector<double>& cluster_radius, double source_volume, const std::string& what);

  // --- evolution
  // Criteria i1, i2, i3, i4, d1, d2, d3 in this order, each fired where it holds and followed by
  // the cluster updates, from i1 again after any fired, until none fires (the convergence test:
  // no criterion fires and every cluster's volume is matched to 1e-13 relative by its radius).
  void relax();
  // Film flux of Eq. 8 over dt (capped where it would overshoot). Call relax() after.
  void film_flux(double dt);
  // Condensation (volume > 0) or evaporation (< 0) spread over the bodies in proportion to
  // their liquid-gas area; evaporation takes at most half of a body per call. Returns the
  // volume applied. Call relax() after.
  double condense(double volume);
  // Injection into the body at `point` (InputError-free: RuntimeFailure when the cell there
  // holds no liquid). Call relax() after.
  double inject(double volume, Vec3 point);
  // Laplace pressure of the body an injection at `point` feeds (NaN if none).
  double pressure_at(Vec3 point) const;
  // The cell whose tetrahedron contains `point`, or -1.
  std::int64_t locate(Vec3 point) const;

  // --- moving grains (docs/FUNICULAR.md, "Moving grains"); `position` is every grain's centre
  // by slot, `domain` the periodic box.
  // The network follows the grains: each vertex moves by its grain's displacement, then the
  // geometry, the bridges' gaps and each cluster's pressure (from its conserved volume) are
  // recomputed. Returns the Delaunay test of the moved network; where it fails nothing has
  // changed and the caller adopts a network triangulated anew (adopt_network). Call relax() after.
  // `wall_axis[a]`: axis a is closed by walls; a grain's foot on a wall moves with the grain
  // within the wall plane and stands at `wall_at[a][0]` (lower wall) or `[1]` (upper) along a:
  // a wall that moved takes its feet along.
  pores::DelaunayCheck move_grains(std::span<const Vec3> position, std::span<const Vec3> displacement,
                                   const Domain& domain, std::array<bool, 3> wall_axis,
                                   const std::array<std::array<double, 2>, 3>& wall_at, double tolerance);
  // Carries the liquid onto a network triangulated anew from the grains at `position`: living
  // bridges by their grain pair, wet throats and filled pores by their grains; each old cluster's
  // volume goes to the clusters its members form on the new network, in proportion to the members
  // each takes (to the films of its grains where none is left). Call relax() after.
  void adopt_network(pores::PoreNetwork rebuilt, std::span<const Vec3> position, const Domain& domain);
  // New bridges where grains touch (the pendular rule, chapter Sec. 3.2; docs/FUNICULAR.md
  // "Moving grains"). `pairs`: the touching grain pairs (slots lo < hi, ascending, no repeats),
  // found by pendular::contact_forms_bridge; `position` the grains' centres (the gaps). A pair
  // without a living bridge and with film liquid on either grain forms one, fed with `fraction`
  // of each grain's film split over the grain's new bridges (pendular::new_bridge_volume), unless
  // that is below pendular::formation_floor(min_bridge_volume); above the table's largest volume
  // the excess stays in the films. A new bridge on an edge of a wet throat joins that throat's
  // cluster with its liquid (and joins two clusters into one where both have a throat on its
  // edge). The bridge set stays in ascending (lo, hi) order (a ruptured site is revived).
  // Returns the number formed. Call relax() after.
  std::uint64_t form_bridges(std::span<const std::pair<std::uint32_t, std::uint32_t>> pairs,
                             std::span<const Vec3> position, const Domain& domain, double fraction,
                             double min_bridge_volume);
  // A living bridge joins slots a and b.
  bool bridged(std::uint32_t a, std::uint32_t b) const {
    const std::int64_t k = bridge_of(a, b);
    return k >= 0 && bridge_alive_[std::size_t(k)];
  }
  // Every bridge stretched past its rupture distance ruptures (d3) instead of being refused, as
  // at the set-up of fixed grains (moving grains, and their restarts).
  void set_moving(bool moving) { moving_ = moving; }
  // Puts back the rebuild counters of `r` (a rebuild that only a checkpoint asked for).
  void restore_counters(const Report& r) { report_.rebuilds = r.rebuilds, report_.rebuild_change = r.rebuild_change; }
  // The liquid's force on each grain slot (3 per slot): pore bodies and menisci of the clusters at
  // their pressures (pores::cone_patch_vector_area, meniscus_grain_forces) and every bridge that
  // is not submerged in a filled pore (the bridge law's force at its volume and gap). Each
  // cluster's forces are made to sum to zero (a massless body); returns the sum over clusters of
  // the magnitude of what was taken back over the sum of their force magnitudes.
  double grain_forces(std::span<const Vec3> position, const Domain& domain, std::vector<double>& force) const;

  // --- state
  double liquid_volume() const;  // all liquid: free bridges, clusters, films
  double film_volume() const;
  // Empty when no body and no film holds a negative (or NaN) volume; else the first that does.
  std::string negative_liquid() const;
  const Report& report() const { return report_; }
  const pores::PoreNetwork& network() const { return *net_; }
  const std::vector<BridgeSite>& bridges() const { return sites_; }
  const std::vector<std::uint8_t>& bridge_alive() const { return bridge_alive_; }
  // Volume of each bridge now: its own (free bridges) or the one its cluster's pressure gives.
  const std::vector<double>& bridge_volume() const { return bridge_volume_; }
  std::vector<double> bridge_pressure() const;
  // Canonical cluster index (ascending smallest wet face) of each member, -1 for none.
  std::vector<std::int32_t> bridge_cluster() const;  // -1: free bridge (or ruptured)
  std::vector<std::int32_t> face_cluster() const;    // -1: dry throat
  std::vector<std::int32_t> cell_cluster() const;    // -1: not filled
  const std::vector<double>& cell_gas() const { return cell_gas_; }
  const std::vector<double>& film() const { return film_; }
  std::vector<ClusterSummary> clusters() const;  // canonical order
  std::size_t menisci() const;
  // Eq. 6-7: the liquid cluster k (canonical index) holds at meniscus radius r (tests, tools).
  double cluster_volume_at_radius(std::size_t k, double radius);

 private:
  struct Side {  // one side of a face, seen from the cell there
    std::array<std::uint32_t, 3> corner{};  // the cell's copies of the face's vertices (face order)
    std::uint32_t fourth = 0xffffffffu;     // the cell's vertex opposite the face; none outside
    std::int64_t cell = pores::kNoCell;
  };
  struct MeniscusSite {
    std::uint32_t face = 0;
    std::uint8_t side = 0;
    pores::Meniscus geometry;  // at the cluster's radius (after a solve)
    bool closed = false;       // the throat has no opening (overlapping grains): no meniscus
  };
  struct MeniscusRef {
    std::int32_t cluster = -1;
    std::uint32_t index = 0;
  };
  struct Cluster {
    bool alive = false;
    double volume = 0;         // conserved
    double radius = 0;         // r_men of the last solve
    double pressure = 0;       // -2 gamma / radius (0 without an interface: saturated and closed)
    bool feasible = true;      // the volume holds every meniscus (r above every entry radius)
    std::size_t limiting = 0;  // the meniscus with the largest entry radius
    double entry = 0;          // that radius
    std::vector<std::uint32_t> faces, cells;  // wet throats, filled pores (ascending)
    std::vector<MeniscusSite> menisci;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> bridge_share;  // (bridge, cells with its menisci)
    double pore_volume = 0;    // filled pores minus trapped gas
  };
  static constexpr std::uint32_t kNone = 0xffffffffu;
  static constexpr std::int64_t kNoBody = std::numeric_limits<std::int64_t>::max();

  // --- bridges and geometry
  void prepare_sites();
  void set_gaps(std::span<const Vec3> position, const Domain& domain);  // per-face bridges, bridges per grain, rupture volumes
  std::int64_t bridge_of(std::uint32_t slot_a, std::uint32_t slot_b) const;
  std::optional<double> bridge_volume_at(std::uint32_t b, double pressure) const;  // nullopt: cannot span the gap
  std::optional<double> bridge_volume_solve(std::uint32_t b, double pressure) const;  // bridge_volume_at unmemoised
  // Bounds [lo, hi] on what Eq. 7 takes for bridge b at `pressure` (its volume there, the stable
  // volume where none spans), from the bracket the inversion would start from, without inverting.
  void bridge_volume_bounds(std::uint32_t b, double pressure, double& lo, double& hi) const;
  double bridge_high_pressure(std::uint32_t b) const;  // P at the table's largest volume (memoised)
  // P at the present volume (k < 0) or at the k-th node of the bracket search up (up) or down
  // from it, memoised for the present volume; `log_volume` is that node's log V.
  double bridge_node_pressure(std::uint32_t b, bool up, int k, double log_volume) const;
  double bridge_pressure_of(std::uint32_t b, double volume) const;
  double filling_angle(std::uint32_t b, double volume) const;
  double bridge_area(std::uint32_t b, double volume) const;
  pores::Throat throat(std::uint32_t face, int side) const;
  Vec3 vertex(std::uint32_t v) const { return net_->vertex(v); }
  // A wall foot (radius 0) is to the menisci a sphere of negligible radius (as in the pressure
  // model), so that a meniscus can meet the wall there.
  double vertex_radius(std::uint32_t v) const { return std::max(net_->vradius[v], point_radius_); }

  // --- clusters
  // The component of wet throats and filled pores reached from `seed` (through filled pores and
  // living bridges shared by throats), with its menisci and bridge shares.
  void collect(std::uint32_t seed, Cluster& c);
  double cluster_volume_at(Cluster& c, double radius, bool place) const;  // Eq. 6-7
  double menisci_volume_at(Cluster& c, double radius, bool place) const;  // its pores and menisci
  // A lower bound on cluster_volume_at(c, radius, false) (the same sum with each bridge's lower
  // bound: rounding is monotone, so the sum in the same order is not larger).
  double cluster_volume_below(Cluster& c, double radius) const;
  double entry_of(std::uint32_t face, int side) const;  // pores::entry_radius of the throat, memoised
  void bracket(Cluster& c) const;      // entry radii: the lower end of the radius bracket
  void place(Cluster& c, double radius);
  void hold_bridges(const Cluster& c);  // its bridges' volumes at its pressure (installed clusters)
  void solve(Cluster& c);              // radius from volume
  std::int32_t install(Cluster&& c);   // takes a slot, owns its members
  void drop(std::int32_t k);
  double absorbed_volume(const Cluster& c, std::vector<std::int32_t>& old) const;
  bool try_merge(std::uint32_t seed, std::uint32_t new_face, bool check_new_face);
  bool try_wet_face(std::uint32_t f);
  bool try_fill_cell(std::uint32_t cell);
  double bubble_volume(std::uint32_t cell) const;
  void split(std::int32_t k);
  Morphology classify(const Cluster& c) const;
  std::vector<std::int32_t> canonical_order() const;
  void canonicalize();  // cluster slots in canonical order (end of a relaxation)

  // --- bodies (cluster k -> k, free bridge b -> -1 - b)
  void grain_bodies(std::uint32_t slot, std::vector<std::int64_t>& bodies) const;
  void give_to_grain_bodies(std::uint32_t slot, double volume);
  void add_to_body(std::int64_t body, double volume);
  double body_pressure(std::int64_t body) const;
  double body_volume(std::int64_t body) const;
  std::int64_t body_at(Vec3 point) const;
  void resolve_dirty();

  // --- criteria: each scans in index order, fires where it holds, returns the number fired
  std::uint64_t i1_trimer_formation();
  std::uint64_t i2_melrose();
  std::uint64_t i3_menisci_touch();
  std::uint64_t i4_grain_touch();
  std::uint64_t d1_throat_drainage();
  std::uint64_t d2_pore_drainage();
  std::uint64_t d3_bridge_rupture();
  template <class Test>
  std::uint64_t fill_where(Test&& test);

  std::shared_ptr<const pores::PoreNetwork> net_;  // shared by copies (the step's start)
  std::vector<double> slot_radius_;
  std::shared_ptr<const liquid::BridgeLaw> law_;
  Parameters par_;

  std::vector<std::array<Side, 2>> sides_;                // per face
  std::vector<std::array<std::int64_t, 3>> face_bridge_;  // per face edge k (opposite corner k): bridge or -1
  std::vector<std::uint32_t> bridge_face_start_, bridge_face_;  // faces containing each bridge's edge
  std::vector<std::uint32_t> slot_bridge_start_, slot_bridge_;  // bridges of each grain
  std::vector<double> rupture_volume_;  // smallest bridge spanning each site's gap (free bridges, d3)
  mutable std::vector<double> psi_volume_, psi_;  // filling angle cache: the volume it is for, the angle
  // grain_forces' work arrays, kept so that a step allocates nothing once they have grown
  mutable std::vector<std::uint8_t> forces_submerged_;
  mutable std::vector<std::pair<std::int64_t, Vec3>> forces_part_;
  // Start of the stable branch under pressure control (the minimum of P(V) at the gap): the
  // smallest volume and lowest pressure of a bridge in a cluster.
  std::vector<double> stable_volume_, stable_pressure_;
  bool sites_ready_ = false;
  // film_flux's working arrays, kept so that a step allocates nothing once they have grown.
  struct FilmFluxScratch {
    std::vector<std::pair<std::int64_t, std::int64_t>> pairs, up;
    std::vector<double> pair_rate, rate, P, C, dV, flow, outflow, scale;
    std::vector<std::int64_t> bodies, keys;
    std::vector<std::size_t> order;
    std::vector<std::uint32_t> deg;
  } film_scratch_;
  // Exact memos of pure functions (docs/PERFORMANCE.md, "The funicular model"): Eq. 6-7 is
  // evaluated again and again over the same menisci and bridges (the i1 candidates next to a
  // large cluster, the first bracket ends of each solve), so each meniscus side and each bridge
  // keeps its last kMemo results, keyed by the bits of every input that varies (the radius; the
  // pressure and the bridge's present volume, where its inversion starts). A hit returns the
  // value the function computed before, so results stay bitwise. Used only while sites_ready_,
  // and emptied where prepare_sites recomputes (the gaps, the geometry or the bridges changed):
  // code that moves vertices or changes a gap must leave sites_ready_ false, as set_gaps does.
  static constexpr int kMemo = 4;
  struct MeniscusMemo {
    std::uint64_t r = 0;
    double volume = 0;
    bool exists = false, valid = false;
  };
  struct BridgeMemo {
    std::uint64_t pressure = 0, v0 = 0;
    double volume = 0;
    bool spans = false, valid = false;
  };
  mutable std::vector<std::array<MeniscusMemo, kMemo>> meniscus_memo_;  // per face side (2 f + s)
  mutable std::vector<double> entry_memo_;                              // per face side; NaN: not yet
  mutable std::vector<std::array<BridgeMemo, kMemo>> bridge_memo_;      // per bridge
  // The inversion's first table values per bridge: P at its present volume v0 and at the bracket
  // search's nodes up and down from it (they depend on v0 alone), and P at the largest volume.
  static constexpr int kNodes = 4;
  struct NodeMemo {
    std::uint64_t v0 = 0;
    bool valid = false;
    std::uint8_t n_up = 0, n_down = 0;
    double p0 = 0;
    std::array<double, kNodes> up{}, down{};
  };
  mutable std::vector<NodeMemo> node_memo_;
  mutable std::vector<double> p_high_memo_;  // NaN: not yet
  bool moving_ = false;
  double point_radius_ = 0;  // 1e-9 of the largest grain radius

  // the state
  std::vector<BridgeSite> sites_;
  std::vector<double> bridge_volume_;
  std::vector<std::uint8_t> bridge_alive_;
  std::vector<std::uint8_t> face_wet_, cell_filled_;
  std::vector<double> cell_gas_;
  std::vector<double> film_;
  std::vector<Cluster> clusters_;  // slots; dead ones reused lowest first
  // derived
  std::vector<std::int32_t> bridge_owner_, face_owner_, cell_owner_;
  std::vector<std::array<MeniscusRef, 2>> face_meniscus_;
  // scratch
  std::vector<std::uint8_t> deferred_face_, deferred_cell_;  // refused in this relaxation
  std::vector<std::uint32_t> face_stamp_, cell_stamp_, queue_;
  std::uint32_t stamp_ = 0;
  std::vector<std::uint32_t> bridge_stamp_, bridge_list_;  // collect's bridges of the member faces
  std::vector<std::int64_t> cell_list_;                    // collect's cells of one bridge's menisci
  Cluster trial_;                                          // try_merge's candidate
  std::vector<std::int32_t> trial_old_;                    // the bodies it would take over
  std::vector<std::int32_t> dirty_;  // clusters whose volume changed
  Report report_;
};

// Liquid-gas area of a toroidal bridge (Fisher 1926) of filling angle psi at gap s between
// spheres of radius R at contact angle theta: the meridian arc's surface of revolution.
double toroidal_bridge_area(double filling_angle, double gap, double radius, double contact_angle);

}  // namespace wetcd::funicular
