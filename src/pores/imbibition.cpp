#include "wetcd/pores/imbibition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "wetcd/core/errors.hpp"
#include "wetcd/parallel/communicator.hpp"
#include "wetcd/pores/liquid_forces.hpp"
#include "wetcd/pores/meniscus.hpp"
#include "wetcd/pores/pore_geometry.hpp"
#include "wetcd/pores/pressure_system.hpp"

namespace wetcd::pores {

namespace {
constexpr double kHuge = 1e300;
constexpr double kInfinite = std::numeric_limits<double>::infinity();
constexpr double kShortThroat = 0.05;        // l_ij below this fraction of the centroid path: degenerate
// A pore that has just become full goes back to filling only once its content has fallen 2 % of
// its pore volume below full (without it, round-off-sized losses toggle it every substep).
constexpr double kRefillMargin = 0.02;
// Passes of the filling cells' active set in which a freed cell may be held at its bound again;
// after them cells are only freed, so the set settles.
constexpr int kFreeBoundPasses = 50;
// Layers of Empty cells around the liquid that the reuse path keeps as (decoupled) rows: the front
// may advance by as many cells before the pattern, and with it the AMG hierarchy, changes.
constexpr int kRowMargin = 2;
}  // namespace

PressureImbibition::PressureImbibition(PoreNetwork network, const ImbibitionParameters& params,
                                       const parallel::Communicator& comm)
    : net_(std::move(network)), par_(params), comm_(comm) {
  prepare_network();
  state_.assign(net_.cells(), PoreState::Empty);
  system_ = std::make_unique<PressureSystem>(comm_, "pressure_", par_.tolerance);
  reset();
}

void PressureImbibition::prepare_network() {
  // Everything the model derives from the network's geometry: conductances, d1 radii, the
  // hydrostatic reference. Called again whenever the grains (and so the network) move.
  const std::size_t nf = net_.faces();
  row_index_.clear();  // the reuse path's rows are chosen again on this network
  double rmax = 0;
  for (double r : net_.vradius) rmax = std::max(rmax, r);
  point_radius_ = 1e-9 * rmax;
  grains_ = 0;
  for (std::uint32_t g : net_.vertex_grain) grains_ = std::max<std::size_t>(grains_, std::size_t(g) + 1);
  g_.assign(nf, 0.0);
  stable_radius_.assign(nf, 0.0);
  short_throats_ = 0;
  closed_throats_ = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const std::size_t a = std::size_t(net_.face_cell[f][0]);
    int k = 0;
    while (k < 4 && net_.cell_face[a][k] != f) ++k;
    if (k == 4) throw RuntimeFailure("pore network: face " + std::to_string(f) + " is not among its cell's faces");
    stable_radius_[f] = d1_radius(cell_throat(a, k, false));
    if (net_.face_cell[f][1] == kNoCell) continue;
    if (!(net_.r_eff[f] > 0)) {  // three grains overlapping across the whole throat: no flow
      ++closed_throats_;
      continue;
    }
    g_[f] = pores::conductance(net_.r_eff[f], par_.viscosity, flow_length(f));
  }
  // Hydrostatic reference: the entry layer's outer edge (outermost grain centre on the entry side).
  double z_edge = par_.entry_top ? -kHuge : kHuge;
  for (std::size_t v = 0; v < net_.vertices(); ++v) {
    if (net_.vertex_kind[v] == VertexKind::WallMirror || net_.vertex_kind[v] == VertexKind::WallFoot) continue;
    z_edge = par_.entry_top ? std::max(z_edge, net_.vz[v]) : std::min(z_edge, net_.vz[v]);
  }
  z_edge_ = z_edge;
  phi_reservoir_ = par_.reservoir_pressure - par_.liquid_density * par_.gravity.z * z_edge;
}

bool PressureImbibition::entry_cell(std::size_t c) const {
  for (std::uint32_t v : net_.cell_vertex[c]) {
    if (net_.vertex_kind[v] == VertexKind::WallMirror || net_.vertex_kind[v] == VertexKind::WallFoot) continue;
    const double depth = par_.entry_top ? z_edge_ - net_.vz[v] : net_.vz[v] - z_edge_;
    if (depth <= par_.entry_depth) return true;
  }
  return false;
}

double PressureImbibition::flow_length(std::size_t f) {
  // l_ij between the cell centres (Sec. 3.4). Where both centres were projected onto (nearly) the
  // same point of the shared face, that distance says nothing about the path: then the path
  // through the two cells' centroids is used instead (counted in short_throats).
  double via_centroids = 0;
  for (int side = 0; side < 2; ++side) {
    const std::size_t c = std::size_t(net_.face_cell[f][side]);
    const auto& cv = net_.cell_vertex[c];
    int k = 0;
    while (net_.cell_face[c][k] != f) ++k;
    Vec3 centroid{}, face{};
    for (int m = 0; m < 4; ++m) {
      centroid = centroid + 0.25 * net_.vertex(cv[m]);
      if (m != k) face = face + (1.0 / 3.0) * net_.vertex(cv[m]);
    }
    via_centroids += norm(centroid - face);
  }
  if (net_.length[f] >= kShortThroat * via_centroids) return net_.length[f];
  ++short_throats_;
  return via_centroids;
}

double PressureImbibition::sphere_radius(std::uint32_t v) const {
  // A wall foot (radius 0) is the wall's point on the grain's normal: to the menisci a sphere of
  // negligible radius, so that a meniscus can meet the wall there.
  return std::max(net_.vradius[v], point_radius_);
}

Throat PressureImbibition::cell_throat(std::size_t c, int k, bool gas_in_c) const {
  // The face of cell c opposite its vertex k, in c's frame; the gas is in c or across the face.
  const auto& cv = net_.cell_vertex[c];
  Throat t;
  int j = 0;
  for (int m = 0; m < 4; ++m)
    if (m != k) t.p[j] = net_.vertex(cv[m]), t.R[j] = sphere_radius(cv[m]), ++j;
  const Vec3 towards_c = net_.vertex(cv[k]) - (1.0 / 3.0) * (t.p[0] + t.p[1] + t.p[2]);
  t.normal_into_gas = gas_in_c ? towards_c : -towards_c;
  return t;
}

double PressureImbibition::d1_radius(const Throat& t) const {
  // The smallest r_men whose meniscus is not drained by d1 (axis height H >= lambda R): H grows
  // with r from -r_entry at the entry radius towards about R for flat menisci. Bisection.
  const double theta = par_.contact_angle, lambda = par_.drainage_lambda;
  const double r_entry = entry_radius(t, theta);
  if (!std::isfinite(r_entry)) return kInfinite;
  auto drains = [&](double r) { return drainage_d1_thin_meniscus(t, place_meniscus(t, r, theta), lambda).fires; };
  double lo = r_entry, hi = 2 * r_entry;
  while (drains(hi)) {
    lo = hi, hi *= 2;
    if (hi > 1e6 * r_entry) return kInfinite;  // no meniscus in this throat is thick enough
  }
  for (int it = 0; it < 200 && hi - lo > 1e-14 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (drains(mid) ? lo : hi) = mid;
  }
  return hi;
}

PressureImbibition::~PressureImbibition() = default;

void PressureImbibition::reset() {
  const std::size_t nc = net_.cells();
  state_.assign(nc, PoreState::Empty);
  sits_out_.assign(nc, 0);
  pressure_.assign(nc, 0.0);
  content_.assign(nc, 0.0);
  inflow_ = 0;
  for (std::size_t c = 0; c < nc; ++c)
    if (entry_cell(c)) {
      state_[c] = PoreState::Reservoir;
      pressure_[c] = phi_reservoir_ + potential_offset(c);
    }
}

double PressureImbibition::potential_offset(std::size_t c) const {
  const Vec3 x = net_.centre(c);
  return par_.liquid_density * dot(par_.gravity, x);
}

bool PressureImbibition::has_meniscus_face(std::size_t c) const {
  for (int k = 0; k < 4; ++k) {
    const std::int64_t o = neighbour(c, k);
    if (o != kNoCell && state_[std::size_t(o)] == PoreState::Empty) return true;
  }
  return false;
}

std::int64_t PressureImbibition::neighbour(std::size_t c, int k) const {
  // A throat closed by overlapping grains (no conductance) separates its cells like a wall.
  const std::uint32_t f = net_.cell_face[c][k];
  if (g_[f] == 0) return kNoCell;
  const auto fc = net_.face_cell[f];
  return fc[0] == std::int64_t(c) ? fc[1] : fc[0];
}

double PressureImbibition::menisci_volume(std::size_t c, double r) const {
  // Liquid of c's menisci on the far side of its throats to Empty cells (V_cyl, Eq. 7 without
  // bridges: the pressure model has none).
  double v = 0;
  for (int k = 0; k < 4; ++k) {
    const std::int64_t o = neighbour(c, k);
    if (o == kNoCell || state_[std::size_t(o)] != PoreState::Empty) continue;
    if (!std::isfinite(stable_radius_[net_.cell_face[c][k]])) continue;  // no meniscus: imbibes at once
    const Meniscus m = place_meniscus(cell_throat(c, k, false), r, par_.contact_angle);
    if (!m.exists) return std::numeric_limits<double>::quiet_NaN();
    v += m.volume;
  }
  return v;
}

double PressureImbibition::lowest_stable_radius(std::size_t c) const {
  // The smallest r_men at which no meniscus of c is drained by d1. A cell without menisci: the
  // same bound over all its throats (the pressure it fills at; no meniscus forms).
  double r_menisci = 0, r_any = 0;
  for (int k = 0; k < 4; ++k) {
    const double r = stable_radius_[net_.cell_face[c][k]];
    if (!std::isfinite(r)) continue;  // a throat too wide for any meniscus sets no bound
    r_any = std::max(r_any, r);
    const std::int64_t o = neighbour(c, k);
    if (o != kNoCell && state_[std::size_t(o)] == PoreState::Empty) r_menisci = std::max(r_menisci, r);
  }
  return r_menisci > 0 ? r_menisci : (r_any > 0 ? r_any : kInfinite);
}

double PressureImbibition::filling_pressure(std::size_t c) const {
  // The lowest pressure at which its menisci would be stable (Sec. 3.4): the most a pore being
  // filled draws on its neighbours. Where they cannot give that much it takes nothing (see
  // solve_pressures: the bound is one side of a complementarity condition).
  return laplace_pressure(par_.surface_tension, lowest_stable_radius(c));
}

bool PressureImbibition::held_meniscus(std::size_t c, int k, std::size_t& front, Throat& t, Meniscus& m) const {
  // The meniscus in Empty cell c's throat k from a Saturated or Reservoir neighbour, at that
  // neighbour's radius. Only one the throat can hold (at or above its d1 radius) counts: below it
  // (an entry cell's suction in a wide throat, a throat next to a wall at nearly flat menisci) the
  // cap reaches through the face and Eq. 7 gives a negative volume.
  const std::int64_t o = neighbour(c, k);
  if (o == kNoCell) return false;
  front = std::size_t(o);
  if (state_[front] != PoreState::Saturated && state_[front] != PoreState::Reservoir) return false;
  const double r = front_radius(front);
  const double r_stable = stable_radius_[net_.cell_face[c][k]];
  if (!std::isfinite(r) || !std::isfinite(r_stable) || r < r_stable) return false;
  t = cell_throat(c, k, true);
  m = place_meniscus(t, r, par_.contact_angle);
  return m.exists;
}

double PressureImbibition::front_radius(std::size_t c) const {
  return meniscus_radius_for_pressure(par_.surface_tension, pressure_[c]);
}

void PressureImbibition::select_unknowns() {
  // Unknowns: Saturated cells (fronts only with a capacitance) and the Filling cells whose bound
  // is not active. Dirichlet: Reservoir cells, Filling cells at their bound, fronts without
  // capacitance. A connected group of unknowns with no anchor (a capacitance or a Dirichlet
  // neighbour) has no defined pressure this step: it sits out, its liquid stays where it is.
  const std::size_t nc = net_.cells();
  auto candidate = [&](std::size_t c) {
    if (state_[c] == PoreState::Filling) return !filling_bound_[c];
    return state_[c] == PoreState::Saturated && !(has_meniscus_face(c) && !(capacity_[c] > 0));
  };
  component_.assign(nc, -1);
  unknown_index_.assign(nc, -1);
  unknown_cell_.clear();
  sits_out_.assign(nc, 0);
  for (std::size_t seed = 0; seed < nc; ++seed) {
    if (!candidate(seed) || component_[seed] >= 0) continue;
    queue_.clear();
    queue_.push_back(std::uint32_t(seed));
    component_[seed] = std::int64_t(seed);
    bool anchored = false;
    for (std::size_t q = 0; q < queue_.size(); ++q) {
      const std::size_t c = queue_[q];
      anchored = anchored || capacity_[c] > 0;
      for (int k = 0; k < 4; ++k) {
        const std::int64_t o = neighbour(c, k);
        if (o == kNoCell || std::size_t(o) == c || !is_liquid(std::size_t(o))) continue;
        if (!candidate(std::size_t(o))) {
          anchored = true;
        } else if (component_[std::size_t(o)] < 0) {
          component_[std::size_t(o)] = std::int64_t(seed);
          queue_.push_back(std::uint32_t(o));
        }
      }
    }
    for (std::uint32_t c : queue_) {
      if (anchored) unknown_index_[c] = 1;  // numbered in cell order below
      else sits_out_[c] = 1;
    }
  }
  for (std::size_t c = 0; c < nc; ++c)
    if (unknown_index_[c] == 1) {
      unknown_index_[c] = std::int64_t(unknown_cell_.size());
      unknown_cell_.push_back(std::uint32_t(c));
    } else {
      unknown_index_[c] = -1;
    }
}

void PressureImbibition::solve_pressures(double dt) {
  // Unknowns (select_unknowns), numbered in cell order; rank r owns a contiguous slice. Interior
  // Saturated cells conserve volume (Eq. 9), with a source (content - V_pore) / dt that hands back
  // within one step what a drained neighbour or the solver's residual left in them; a front cell's
  // menisci take Q_eff (Eq. 10), linearised as C (Phi - Phi_old) / dt with C = dV/dp: a coupling of
  // conductance C / dt to its own old potential. Dirichlet: Reservoir cells (and fronts without
  // capacitance) at their potentials Phi = p - rho_l g.x.
  // A Filling cell only takes liquid, and at most at its filling pressure: Phi <= Phi_fill, net
  // inflow >= 0, one of them an equality (an obstacle problem on an M-matrix). Primal-dual active
  // set: a cell at its bound that would give liquid is freed (it passes liquid on at zero net
  // inflow); a free cell above its bound is held at it again. The set is warm started from the
  // pressures (a cell below its bound was free), so that a step usually needs one or two solves;
  // after kFreeBoundPasses passes cells are only freed, which ends it.
  const std::size_t nc = net_.cells();
  capacity_.assign(nc, 0.0);
  for (std::size_t c = 0; c < nc; ++c)
    if (state_[c] == PoreState::Saturated && has_meniscus_face(c)) capacity_[c] = capacitance(c);
  filling_bound_.assign(nc, 0);
  bound_pressure_.assign(nc, 0.0);
  std::size_t filling = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    if (state_[c] != PoreState::Filling) continue;
    ++filling;
    bound_pressure_[c] = filling_pressure(c);
    filling_bound_[c] = !(pressure_[c] < bound_pressure_[c]);
    if (filling_bound_[c]) pressure_[c] = bound_pressure_[c];
  }
  // once cells are only freed, each pass frees one at least: this many passes always suffice
  const std::size_t max_passes = kFreeBoundPasses + filling + 1;
  for (std::size_t pass = 0; pass < max_passes; ++pass) {
    select_unknowns();
    if (system_->preconditioner_reuse() > 0)
      solve_all_rows(dt);
    else
      solve_unknowns(dt);
    bool changed = false;
    for (std::size_t c = 0; c < nc; ++c) {
      if (state_[c] != PoreState::Filling || sits_out_[c]) continue;
      const double phi_c = pressure_[c] - potential_offset(c);
      if (filling_bound_[c]) {
        double in = 0;
        for (int k = 0; k < 4; ++k) {
          const std::int64_t o = neighbour(c, k);
          if (o == kNoCell || std::size_t(o) == c || !flows(std::size_t(o))) continue;
          in += g_[net_.cell_face[c][k]] * ((pressure_[std::size_t(o)] - potential_offset(std::size_t(o))) - phi_c);
        }
        if (in < 0) filling_bound_[c] = 0, changed = true;
      } else if (pass < std::size_t(kFreeBoundPasses)) {
        const double phi_bound = bound_pressure_[c] - potential_offset(c);
        if (phi_c - phi_bound > par_.tolerance * std::max(1.0, std::abs(phi_bound))) {
          filling_bound_[c] = 1, pressure_[c] = bound_pressure_[c], changed = true;
        }
      }
    }
    if (!changed) return;
  }
  throw RuntimeFailure("pressure model: the filling pores' active set did not settle in " + std::to_string(max_passes) +
                       " passes");
}

void PressureImbibition::solve_unknowns(double dt) {
  const int rank = comm_.rank(), size = comm_.size();
  const std::int64_t n = std::int64_t(unknown_cell_.size());
  const std::int64_t begin = n * rank / size, end = n * (rank + 1) / size;
  couplings_.clear();
  sources_.assign(std::size_t(end - begin), 0.0);
  for (std::int64_t u = begin; u < end; ++u) {
    const std::size_t c = unknown_cell_[std::size_t(u)];
    for (std::uint32_t f : net_.cell_face[c]) {
      const auto fc = net_.face_cell[f];
      const std::int64_t other = fc[0] == std::int64_t(c) ? fc[1] : fc[0];
      if (other == kNoCell || g_[f] == 0 || !flows(std::size_t(other))) continue;
      Coupling k;
      k.row = u;
      k.g = g_[f];
      k.col = unknown_index_[std::size_t(other)];
      if (k.col < 0) k.dirichlet_pressure = pressure_[std::size_t(other)] - potential_offset(std::size_t(other));
      couplings_.push_back(k);
    }
    if (capacity_[c] > 0) {
      Coupling k;
      k.row = u;
      k.g = capacity_[c] / dt;
      k.dirichlet_pressure = pressure_[c] - potential_offset(c);
      couplings_.push_back(k);
    } else if (state_[c] == PoreState::Saturated) {
      sources_[std::size_t(u - begin)] = (content_[c] - net_.pore_volume[c]) / dt;
    }  // a freed Filling cell: zero net inflow
  }
  // With no unknowns (every liquid cell a Dirichlet value) there is nothing to solve, but the
  // filling cells' bounds are still checked: one at its bound may face only lower potentials.
  if (n > 0) {
    phi_owned_.resize(std::size_t(end - begin));
    for (std::int64_t u = begin; u < end; ++u) {
      const std::size_t c = unknown_cell_[std::size_t(u)];
      phi_owned_[std::size_t(u - begin)] = pressure_[c] - potential_offset(c);
    }
    system_->assemble(begin, end - begin, couplings_, sources_);
    const PressureSolveResult res = system_->solve(phi_owned_);
    count_solve(res);
    spread_solution(unknown_cell_);
  }
}

void PressureImbibition::spread_solution(const std::vector<std::uint32_t>& cell_of_row) {
  // Every rank needs every row's solution (the network is replicated); rows are owned in
  // contiguous blocks, n r / P to n (r + 1) / P, as the system was assembled.
  const std::int64_t n = std::int64_t(cell_of_row.size());
  const int size = comm_.size();
  counts_.assign(size, 0);
  displs_.assign(size, 0);
  for (int r = 0; r < size; ++r) {
    const std::int64_t b = n * r / size, e = n * (r + 1) / size;
    counts_[r] = int(e - b), displs_[r] = int(b);
  }
  phi_all_.resize(std::size_t(n));
  comm_.all_gather(phi_owned_, phi_all_, counts_, displs_);
  // The fixed-row path also carries rows of Dirichlet cells, whose pressure stays as it is.
  for (std::int64_t u = 0; u < n; ++u) {
    const std::size_t c = cell_of_row[std::size_t(u)];
    if (unknown_index_[c] >= 0) pressure_[c] = phi_all_[std::size_t(u)] + potential_offset(c);
  }
}

void PressureImbibition::count_solve(const PressureSolveResult& res) {
  report_.pressure_iterations += res.iterations;
  ++report_.pressure_solves;
  ++report_.solves;
  report_.preconditioner_setups += res.preconditioner_built;
}

void PressureImbibition::select_rows() {
  // The reuse path's rows: every liquid (non-entry) cell and kRowMargin layers of Empty cells
  // around them, in cell order. Kept while every liquid cell has a row, so that the fills of a
  // few steps' front advance leave the pattern (and the kept AMG hierarchy) alone.
  const std::size_t nc = net_.cells();
  auto liquid = [&](std::size_t c) { return state_[c] == PoreState::Saturated || state_[c] == PoreState::Filling; };
  bool complete = row_index_.size() == nc;
  for (std::size_t c = 0; c < nc && complete; ++c) complete = !liquid(c) || row_index_[c] >= 0;
  if (complete) return;
  std::vector<char> take(nc, 0);
  queue_.clear();
  for (std::size_t c = 0; c < nc; ++c)
    if (liquid(c)) take[c] = 1, queue_.push_back(std::uint32_t(c));
  std::size_t layer_begin = 0;
  for (int layer = 0; layer < kRowMargin; ++layer) {
    const std::size_t layer_end = queue_.size();
    for (std::size_t q = layer_begin; q < layer_end; ++q)
      for (int k = 0; k < 4; ++k) {
        const std::int64_t o = neighbour(queue_[q], k);
        if (o == kNoCell || take[std::size_t(o)] || state_[std::size_t(o)] != PoreState::Empty) continue;
        take[std::size_t(o)] = 1;
        queue_.push_back(std::uint32_t(o));
      }
    layer_begin = layer_end;
  }
  row_index_.assign(nc, -1);
  row_cell_.clear();
  for (std::size_t c = 0; c < nc; ++c)
    if (take[c]) row_index_[c] = std::int64_t(row_cell_.size()), row_cell_.push_back(std::uint32_t(c));
}

void PressureImbibition::solve_all_rows(double dt) {
  // The system of solve_unknowns() on the rows of select_rows(): an unknown's row is the same
  // (its couplings to rows that are no unknown this pass are structural zeros, their values go to
  // the right-hand side as before), every other row is decoupled, d x = 0 with d its cells'
  // conductance sum. The unknowns' solution is the same; the pattern depends only on the rows.
  // Their right-hand side and guess are 0, so that ||b|| (the stopping test's reference) is the
  // unknowns' alone.
  if (unknown_cell_.empty()) return;  // nothing to solve (the bounds are still checked)
  select_rows();
  const int rank = comm_.rank(), size = comm_.size();
  const std::int64_t n = std::int64_t(row_cell_.size());
  const std::int64_t begin = n * rank / size, end = n * (rank + 1) / size;
  couplings_.clear();
  sources_.assign(std::size_t(end - begin), 0.0);
  phi_owned_.assign(std::size_t(end - begin), 0.0);
  for (std::int64_t u = begin; u < end; ++u) {
    const std::size_t c = row_cell_[std::size_t(u)];
    const bool unknown = unknown_index_[c] >= 0;
    double scale = 0;
    for (std::uint32_t f : net_.cell_face[c]) {
      const auto fc = net_.face_cell[f];
      const std::int64_t other = fc[0] == std::int64_t(c) ? fc[1] : fc[0];
      if (other == kNoCell || std::size_t(other) == c) continue;
      scale += g_[f];
      const std::int64_t col = row_index_[std::size_t(other)];
      const bool flow = unknown && g_[f] > 0 && flows(std::size_t(other));
      if (flow && unknown_index_[std::size_t(other)] >= 0) {
        couplings_.push_back({u, col, g_[f], 0.0});
        continue;
      }
      if (col >= 0) couplings_.push_back({u, col, 0.0, 0.0});
      if (flow)
        couplings_.push_back(
            {u, kDirichletNeighbour, g_[f], pressure_[std::size_t(other)] - potential_offset(std::size_t(other))});
    }
    if (!unknown) {
      couplings_.push_back({u, kDirichletNeighbour, scale > 0 ? scale : 1.0, 0.0});
      continue;
    }
    phi_owned_[std::size_t(u - begin)] = pressure_[c] - potential_offset(c);
    if (capacity_[c] > 0)
      couplings_.push_back({u, kDirichletNeighbour, capacity_[c] / dt, pressure_[c] - potential_offset(c)});
    else if (state_[c] == PoreState::Saturated)
      sources_[std::size_t(u - begin)] = (content_[c] - net_.pore_volume[c]) / dt;
  }
  system_->assemble(begin, end - begin, couplings_, sources_);
  count_solve(system_->solve(phi_owned_));
  spread_solution(row_cell_);
}

double PressureImbibition::compute_fluxes(double dt) {
  // q = g (Phi_a - Phi_b) dt leaves a and enters b (into delta_); the reservoir's side goes to
  // the reservoir account. Returns the largest change of a cell's content over its pore volume.
  delta_.assign(net_.cells(), 0.0);
  delta_inflow_ = 0;
  for (std::size_t f = 0; f < net_.faces(); ++f) {
    const auto fc = net_.face_cell[f];
    if (fc[1] == kNoCell) continue;
    const std::size_t a = std::size_t(fc[0]), b = std::size_t(fc[1]);
    if (!flows(a) || !flows(b)) continue;
    const bool ra = state_[a] == PoreState::Reservoir, rb = state_[b] == PoreState::Reservoir;
    if (ra && rb) continue;
    const double q = g_[f] * ((pressure_[a] - potential_offset(a)) - (pressure_[b] - potential_offset(b))) * dt;
    if (ra) delta_inflow_ += q; else delta_[a] -= q;
    if (rb) delta_inflow_ -= q; else delta_[b] += q;
  }
  // Only the cells whose content the step integrates (fronts, with or without a capacitance, and
  // Filling cells): interior cells hand back their excess by design, whatever the step.
  double worst = 0;
  for (std::size_t c = 0; c < net_.cells(); ++c)
    if (delta_[c] != 0 && (state_[c] == PoreState::Filling ||
                           (state_[c] == PoreState::Saturated && (capacity_[c] > 0 || has_meniscus_face(c)))))
      worst = std::max(worst, std::abs(delta_[c]) / std::abs(net_.pore_volume[c]));
  return worst;
}

void PressureImbibition::move_fluxes() {
  for (std::size_t c = 0; c < net_.cells(); ++c) content_[c] += delta_[c];
  inflow_ += delta_inflow_;
}

void PressureImbibition::update_fronts() {
  // Front and Filling cells: the content fixes the pressure (menisci) or the cell completes.
  const std::size_t nc = net_.cells();
  const double gamma = par_.surface_tension;
  for (std::size_t c = 0; c < nc; ++c) {
    if (state_[c] == PoreState::Empty || state_[c] == PoreState::Reservoir) continue;
    const double r_lo = lowest_stable_radius(c);
    if (state_[c] == PoreState::Filling) {
      const double full = net_.pore_volume[c] + menisci_volume(c, r_lo);
      if (content_[c] >= full) state_[c] = PoreState::Saturated;
      else continue;  // its pressure: its bound, or what the last solve gave a freed cell
    }
    if (!has_meniscus_face(c)) continue;  // interior: the solve gives its pressure
    const double excess = content_[c] - net_.pore_volume[c];
    const double v_lo = menisci_volume(c, r_lo);
    if (!(excess >= v_lo - kRefillMargin * net_.pore_volume[c])) {
      // The menisci would have to be thinner than d1 allows: they drain into the pore, which is
      // no longer full. It goes back to Filling: it draws at most at its lowest stable pressure
      // and only takes liquid until it is full again (its content stays where it is, nothing
      // jumps); where its neighbours cannot give that pressure it waits, passing liquid on.
      state_[c] = PoreState::Filling;
      pressure_[c] = laplace_pressure(gamma, r_lo);
      ++report_.drained;
      continue;
    }
    // V(r) grows with r; bracket [r_lo, r_hi] and bisect to round-off. Where the menisci cannot
    // hold the excess (flat ones hold no more, or a meniscus stops existing, or its volume falls
    // again, before the excess is reached) they spill: pressure 0, so that the next instability
    // pass invades the Empty neighbours.
    double lo = r_lo, hi = 2 * r_lo;
    double v_lo_bracket = v_lo, v_hi = menisci_volume(c, hi);
    bool holds = v_hi >= v_lo_bracket;
    while (holds && v_hi < excess && hi < 1e12 * r_lo) {
      lo = hi, v_lo_bracket = v_hi, hi *= 2;
      v_hi = menisci_volume(c, hi);
      holds = v_hi >= v_lo_bracket;
    }
    if (!holds || !(v_hi >= excess)) {
      pressure_[c] = 0.0;
      continue;
    }
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
      const double mid = 0.5 * (lo + hi);
      (menisci_volume(c, mid) < excess ? lo : hi) = mid;
    }
    pressure_[c] = laplace_pressure(gamma, 0.5 * (lo + hi));
  }
}

void PressureImbibition::fire_instabilities() {
  // For every Empty cell with menisci (in its own frame): i4 (a meniscus touches the cell's fourth
  // grain) or i3 (two of its menisci touch) fill it; with all four throats wetted the gas is
  // trapped and it stays. A meniscus at a pressure >= 0 (flat) always invades.
  const std::size_t nc = net_.cells();
  const double theta = par_.contact_angle;
  to_fill_.clear();
  for (std::size_t c = 0; c < nc; ++c) {
    if (state_[c] != PoreState::Empty) continue;
    const auto& cv = net_.cell_vertex[c];
    PoreBody body;
    for (int k = 0; k < 4; ++k) body.p[k] = net_.vertex(cv[k]), body.R[k] = sphere_radius(cv[k]);
    Meniscus m[4];
    int wetted = 0, liquid_faces = 0, opposite[4];
    bool fire = false;
    std::array<bool, 4> on_face{false, false, false, false};
    for (int k = 0; k < 4; ++k) {
      const std::int64_t o = neighbour(c, k);
      if (o == kNoCell || !is_liquid(std::size_t(o))) continue;
      ++liquid_faces;
      if (state_[std::size_t(o)] == PoreState::Filling) continue;  // no menisci until full
      const double r = front_radius(std::size_t(o));
      if (!std::isfinite(r) || !std::isfinite(stable_radius_[net_.cell_face[c][k]])) {
        fire = true;  // a flat meniscus, or a throat no meniscus can span: the liquid invades
        continue;
      }
      const Meniscus men = place_meniscus(cell_throat(c, k, true), r, theta);
      if (!men.exists) continue;
      on_face[k] = true;
      opposite[wetted] = k;
      m[wetted++] = men;
    }
    if (liquid_faces == 4 || gas_trapped(on_face)) continue;  // the gas cannot leave
    for (int a = 0; a < wetted && !fire; ++a) {
      const int k = opposite[a];
      fire = imbibition_i4_grain_touch(m[a], body.p[k], body.R[k], theta).fires;
      for (int b = a + 1; b < wetted && !fire; ++b) fire = imbibition_i3_menisci_touch(body, m[a], m[b]);
    }
    if (fire) to_fill_.push_back(std::uint32_t(c));
  }
  for (std::uint32_t c : to_fill_) {
    // The menisci's liquid (on this cell's side of its throats) becomes the new pore's content.
    double v = 0;
    for (int k = 0; k < 4; ++k) {
      std::size_t o = 0;
      Throat t;
      Meniscus men;
      if (!held_meniscus(c, k, o, t, men)) continue;
      v += men.volume;
      if (state_[o] == PoreState::Reservoir) inflow_ += men.volume; else content_[o] -= men.volume;
    }
    content_[c] = v;
  }
  // All fills of this pass at once: a cell filled now is no Empty neighbour for the next one's
  // liquid transfer above, so the order does not matter.
  for (std::uint32_t c : to_fill_) state_[c] = PoreState::Filling, ++report_.filled;
  for (std::uint32_t c : to_fill_) pressure_[c] = filling_pressure(c);
}

double PressureImbibition::capacitance(std::size_t c) const {
  // dV/dp of a front cell's menisci at its present radius (r = -2 gamma / p, so dr/dp = r^2 / 2 gamma).
  const double r = front_radius(c);
  if (!std::isfinite(r)) return 0.0;
  const double dr = 1e-6 * r;
  double dvdr = (menisci_volume(c, r + dr) - menisci_volume(c, r)) / dr;
  // at the edge of a meniscus' existence (the root solve may end there) only the side below it
  if (!std::isfinite(dvdr)) dvdr = (menisci_volume(c, r) - menisci_volume(c, r - dr)) / dr;
  const double dvdp = dvdr * r * r / (2 * par_.surface_tension);
  return std::isfinite(dvdp) && dvdp > 0 ? dvdp : 0.0;
}

void PressureImbibition::step(double dt) {
  // Events first (they change which cells are unknowns), then one linearly implicit solve:
  // the front cells' menisci enter as capacitances, so the step is stable for any dt.
  report_.pressure_iterations = 0;
  report_.pressure_solves = 0;
  report_.substeps = 0;
  try {
    // Substeps: a substep in which some cell would gain or lose more than par_.substep_fill of
    // its pore volume is shortened (the menisci's capacitance is linearised, and fills and drains are
    // checked between substeps), down to dt / 2^12. The fluxes scale about with the substep, so
    // the next try is sized from the change it would make; after an accepted substep the next
    // one may grow again by up to 2.
    const double h_min = dt * 0x1p-12;
    double left = dt, h = dt;
    // update_fronts() is idempotent while no cell changes between Empty and liquid and no content
    // changes, so it is left out where it just ran: at the start of a substep after the first (the
    // previous one ended with it) and after an instability pass that filled nothing. The results
    // are the same bit for bit.
    bool fronts_current = false;
    while (left > 0) {
      if (!fronts_current) update_fronts();
      fire_instabilities();
      if (!to_fill_.empty()) update_fronts();
      h = std::min(h, left);
      if (left - h < 1e-3 * h) h = left;  // no sliver of a substep at the end
      double worst = 0;
      pressure_start_ = pressure_;  // a shorter try starts again from here (the fronts' old potentials)
      for (;;) {
        solve_pressures(h);
        worst = compute_fluxes(h);
        if (worst <= par_.substep_fill || h <= h_min) break;
        h = std::max(h_min, h * std::clamp(0.9 * par_.substep_fill / worst, 1.0 / 16, 0.5));
        pressure_ = pressure_start_;
      }
      move_fluxes();
      update_fronts();
      fronts_current = true;
      left = h == left ? 0.0 : left - h;
      ++report_.substeps;
      h *= worst > 0 ? std::clamp(0.9 * par_.substep_fill / worst, 1.0, 2.0) : 2.0;
    }
  } catch (const InputError& e) {  // a geometry routine refusing a state the model reached
    throw RuntimeFailure(std::string("pressure model: ") + e.what());
  }
}

std::vector<double> PressureImbibition::meniscus_radius() const {
  std::vector<double> r(net_.faces(), 0.0);
  for (std::size_t f = 0; f < net_.faces(); ++f) {
    const auto fc = net_.face_cell[f];
    if (fc[1] == kNoCell || g_[f] == 0) continue;
    const std::size_t a = std::size_t(fc[0]), b = std::size_t(fc[1]);
    const bool la = state_[a] == PoreState::Saturated || state_[a] == PoreState::Reservoir;
    const bool lb = state_[b] == PoreState::Saturated || state_[b] == PoreState::Reservoir;
    if (la && state_[b] == PoreState::Empty) r[f] = front_radius(a);
    if (lb && state_[a] == PoreState::Empty) r[f] = front_radius(b);
  }
  return r;
}

double PressureImbibition::liquid_volume() const {
  double v = 0;
  for (std::size_t c = 0; c < net_.cells(); ++c)
    if (state_[c] == PoreState::Saturated || state_[c] == PoreState::Filling) v += content_[c];
  return v;
}

std::uint64_t PressureImbibition::saturated_pores() const {
  std::uint64_t n = 0;
  for (PoreState s : state_) n += s == PoreState::Saturated || s == PoreState::Filling;
  return n;
}

double PressureImbibition::front_height() const {
  double z = 0;
  std::uint64_t n = 0;
  for (std::size_t c = 0; c < net_.cells(); ++c)
    if ((state_[c] == PoreState::Saturated || state_[c] == PoreState::Reservoir || state_[c] == PoreState::Filling) &&
        has_meniscus_face(c))
      z += net_.cz[c], ++n;
  return n ? z / double(n) : z_edge_;
}

void PressureImbibition::restore(const std::vector<PoreState>& state, const std::vector<double>& content,
                                 const std::vector<double>& pressure, double inflow) {
  if (state.size() != net_.cells() || content.size() != net_.cells() || pressure.size() != net_.cells())
    throw InputError("checkpoint: /pores holds " + std::to_string(state.size()) + " cells, the pore network of the "
                     "scene has " + std::to_string(net_.cells()));
  state_ = state;
  content_ = content;
  pressure_ = pressure;
  inflow_ = inflow;
}

// ---- moving grains -------------------------------------------------------------------------

DelaunayCheck PressureImbibition::move_grains(std::span<const Vec3> displacement, std::array<bool, 3> wall_axis,
                                              double tolerance) {
  if (displacement.size() < grains_)
    throw RuntimeFailure("pressure model: " + std::to_string(displacement.size()) + " grain displacements for " +
                         std::to_string(grains_) + " grains");
  displace_vertices(net_, displacement, wall_axis);
  compute_geometry(net_);
  const DelaunayCheck check = check_delaunay(net_, tolerance);
  if (!check.holds()) return check;  // the caller adopts a rebuilt network (prepared there)
  prepare_network();
  for (std::size_t c = 0; c < net_.cells(); ++c)
    if (state_[c] == PoreState::Reservoir) pressure_[c] = phi_reservoir_ + potential_offset(c);
  return check;
}

void PressureImbibition::adopt_network(PoreNetwork rebuilt, const Domain& domain) {
  const PoreNetwork old = std::move(net_);
  const std::vector<PoreState> old_state = std::move(state_);
  const std::vector<double> old_content = std::move(content_), old_pressure = std::move(pressure_);
  net_ = std::move(rebuilt);
  prepare_network();
  carry_liquid(old, old_state, old_content, old_pressure, domain);
  ++report_.rebuilds;
}

void PressureImbibition::carry_liquid(const PoreNetwork& old, const std::vector<PoreState>& old_state,
                                      const std::vector<double>& old_content, const std::vector<double>& old_pressure,
                                      const Domain& domain) {
  if (old_state.size() != old.cells() || old_content.size() != old.cells() || old_pressure.size() != old.cells())
    throw InputError("pore liquid: " + std::to_string(old_state.size()) + " cell states for a network of " +
                     std::to_string(old.cells()) + " cells");
  const std::size_t nc = net_.cells();
  state_.assign(nc, PoreState::Empty);
  content_.assign(nc, 0.0);
  pressure_.assign(nc, 0.0);
  sits_out_.assign(nc, 0);
  std::vector<char> reservoir(nc, 0), got_full(nc, 0), got_pressure(nc, 0);
  for (std::size_t c = 0; c < nc; ++c) reservoir[c] = entry_cell(c);
  const CellLocator locator(net_, domain);
  constexpr double kPart = 0.2;  // five sample points per old cell
  std::vector<char> seen(nc, 0);        // holds a sample point of some old cell
  std::vector<char> got_liquid(nc, 0);  // ... of a liquid one (a Filling cell's content may be <= 0)
  for (std::size_t c = 0; c < old.cells(); ++c) {
    const bool was_empty = old_state[c] == PoreState::Empty;
    const bool was_reservoir = old_state[c] == PoreState::Reservoir;
    // liquid the old cell held; a reservoir cell counts as full (its liquid is the reservoir's)
    const double amount = was_empty ? 0.0 : was_reservoir ? old.pore_volume[c] : old_content[c];
    const Vec3 centroid = cell_centroid(old, c);
    for (int s = 0; s < 5; ++s) {
      Vec3 x = s == 0 ? centroid : 0.5 * (centroid + old.vertex(old.cell_vertex[c][s - 1]));
      for (int a = 0; a < 3; ++a) x[a] = domain.wrap(a, x[a]);
      const std::uint32_t m = locator.locate(x);
      seen[m] = 1;
      if (was_empty) continue;
      const double part = kPart * amount;
      if (reservoir[m]) {
        if (!was_reservoir) inflow_ -= part;  // back into the reservoir
        continue;
      }
      content_[m] += part;
      got_liquid[m] = 1;
      if (was_reservoir) inflow_ += part;
      if (old_state[c] == PoreState::Saturated || was_reservoir) got_full[m] = 1;
      if (!got_pressure[m] && old_state[c] != PoreState::Filling) pressure_[m] = old_pressure[c], got_pressure[m] = 1;
    }
  }
  for (std::size_t c = 0; c < nc; ++c) {
    if (reservoir[c]) {
      state_[c] = PoreState::Reservoir;
      pressure_[c] = phi_reservoir_ + potential_offset(c);
      content_[c] = 0;
    } else if (got_liquid[c]) {
      state_[c] = got_full[c] && content_[c] >= (1 - kRefillMargin) * net_.pore_volume[c] ? PoreState::Saturated
                                                                                          : PoreState::Filling;
    }
  }
  // A new cell that holds no sample point of any old cell but lies inside the liquid (every
  // neighbour liquid) is a piece of the old liquid body cut differently, not trapped gas (an old
  // Empty cell's point would have marked it): it is saturated, and its deficit is drawn from its
  // neighbours by the next solve's source term.
  for (std::size_t c = 0; c < nc; ++c) {
    if (state_[c] != PoreState::Empty || seen[c]) continue;
    bool inside = true;
    double p = 0;
    int liquid = 0;
    for (int k = 0; k < 4 && inside; ++k) {
      const std::int64_t o = neighbour(c, k);
      if (o == kNoCell || !(state_[std::size_t(o)] == PoreState::Saturated || state_[std::size_t(o)] == PoreState::Reservoir))
        inside = false;
      else p += pressure_[std::size_t(o)], ++liquid;
    }
    if (inside && liquid == 4) state_[c] = PoreState::Saturated, pressure_[c] = 0.25 * p;
  }
  for (std::size_t c = 0; c < nc; ++c)
    if (state_[c] == PoreState::Filling) pressure_[c] = filling_pressure(c);
}

void PressureImbibition::grain_forces(std::vector<double>& force) const {
  force.assign(3 * grains_, 0.0);
  auto add = [&](std::uint32_t v, Vec3 f) {
    const std::size_t g = net_.vertex_grain[v];
    force[3 * g] += f.x, force[3 * g + 1] += f.y, force[3 * g + 2] += f.z;
  };
  for (std::size_t c = 0; c < net_.cells(); ++c) {
    if (state_[c] == PoreState::Empty) continue;
    // A pore being filled wets its grains in proportion to its content.
    const double wet = state_[c] == PoreState::Filling
                           ? std::clamp(content_[c] / net_.pore_volume[c], 0.0, 1.0)
                           : 1.0;
    const auto& cv = net_.cell_vertex[c];
    for (int k = 0; k < 4; ++k) {
      if (net_.vertex_kind[cv[k]] == VertexKind::WallFoot) continue;  // the wall's, not a grain's
      const double R = net_.vradius[cv[k]];
      const Vec3 S = cone_patch_vector_area(net_.vertex(cv[k]), net_.vertex(cv[(k + 1) % 4]),
                                            net_.vertex(cv[(k + 2) % 4]), net_.vertex(cv[(k + 3) % 4]));
      add(cv[k], (-pressure_[c] * wet * R * R) * S);
    }
  }
  // Menisci: in the throats between a front cell and an Empty one.
  for (std::size_t c = 0; c < net_.cells(); ++c) {
    if (state_[c] != PoreState::Empty) continue;
    for (int k = 0; k < 4; ++k) {
      std::size_t a = 0;
      Throat t;
      Meniscus m;
      if (!held_meniscus(c, k, a, t, m)) continue;
      const std::array<Vec3, 3> f = meniscus_grain_forces(t, m.axis_point, pressure_[a]);
      const auto& cv = net_.cell_vertex[c];
      int j = 0;
      for (int q = 0; q < 4; ++q) {
        if (q == k) continue;
        if (net_.vertex_kind[cv[q]] != VertexKind::WallFoot) add(cv[q], f[j]);
        ++j;
      }
    }
  }
}

void PressureImbibition::save(PoreLiquidSnapshot& s, bool with_network) const {
  s.has_network = with_network;
  if (with_network) s.network = net_;
  s.state = state_;
  s.content = content_;
  s.pressure = pressure_;
  s.inflow = inflow_;
}

void PressureImbibition::restore(const PoreLiquidSnapshot& s) {
  if (s.has_network) {
    net_ = s.network;
    prepare_network();
    sits_out_.assign(net_.cells(), 0);
  }
  state_ = s.state;
  content_ = s.content;
  pressure_ = s.pressure;
  inflow_ = s.inflow;
}

}  // namespace wetcd::pores
