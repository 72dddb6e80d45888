#include "wetcd/app/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <numbers>
#include <ostream>
#include <span>

#include "wetcd/app/wall_controls.hpp"
#include "wetcd/contact/contact_detection.hpp"
#include "wetcd/core/errors.hpp"
#include "wetcd/core/wall_box.hpp"
#include "wetcd/packing/generator.hpp"
#include "wetcd/parallel/chained_sum.hpp"
#include "wetcd/parallel/records.hpp"

namespace wetcd {

Domain make_domain(const scene::Scene& s) {
  Domain d;
  d.lo = s.domain_min;
  d.hi = s.domain_max;
  d.periodic = s.periodic;
  return d;
}

std::vector<Wall> make_walls(const scene::Scene& s) {
  std::vector<Wall> walls;
  for (const auto& ws : s.walls) walls.push_back(make_wall(ws, s));
  find_wall_box(walls, s.domain_length()).measure(walls);  // the stress walls' loaded areas
  return walls;
}

void build_particles(const scene::Scene& scene, SimulationState& state, const parallel::Communicator& comm,
                     std::ostream* progress) {
  Particles& p = state.particles;
  std::vector<scene::ParticleRow> rows = scene.rows;
  if (scene.source == scene::Scene::Source::Generate) {
    // Rank 0 generates and sends the packing: every rank would compute the same one, and a dense
    // packing takes a minute (1750 grains grown to 0.64), so the others wait instead of competing
    // for the node's cores. A refusal is every rank's.
    packing::Packing packing;
    std::string problem;
    if (comm.rank() == 0) {
      try {
        packing = packing::generate_packing(scene.generate, state.domain, state.walls, scene.file, progress);
      } catch (const InputError& e) {
        problem = e.what();
      }
    }
    comm.sleeping_barrier();
    comm.broadcast(problem);
    if (!problem.empty()) throw InputError(problem);
    std::uint64_t count = packing.position.size();
    comm.broadcast(&count, 1);
    packing.position.resize(count);
    packing.radius.resize(count);
    comm.broadcast(packing.position.data(), count);
    comm.broadcast(packing.radius.data(), count);
    rows.resize(packing.position.size());
    for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = {packing.position[k], packing.radius[k], {}};
  }
  p.resize(rows.size());
  p.owned = rows.size();
  const double rho = scene.density;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    p.id[k] = k;
    p.x[k] = rows[k].position.x;
    p.y[k] = rows[k].position.y;
    p.z[k] = rows[k].position.z;
    p.vx[k] = rows[k].velocity.x;
    p.vy[k] = rows[k].velocity.y;
    p.vz[k] = rows[k].velocity.z;
    p.wx[k] = p.wy[k] = p.wz[k] = 0;
    const double r = rows[k].radius;
    p.radius[k] = r;
    const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    p.inv_mass[k] = scene.fixed ? 0.0 : 1.0 / m;
    p.inv_inertia[k] = scene.fixed ? 0.0 : 1.0 / (0.4 * m * r * r);
  }
}

void glue_to_walls(const scene::Scene& scene, SimulationState& state) {
  // Glued grains travel rigidly with their wall, so their distance to it, and with it the
  // glued set, is the same when a restart recomputes it.
  Particles& p = state.particles;
  std::vector<char> glued(p.size(), 0);
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const double depth = scene.walls[w].glue_depth;
    if (!(depth > 0)) continue;
    const Wall& wall = state.walls[w];
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (glued[k] || dot(p.position(k) - wall.point, wall.normal) - p.radius[k] >= depth) continue;
      glued[k] = 1;
      state.glued.emplace_back(p.id[k], std::uint32_t(w));
      p.inv_mass[k] = p.inv_inertia[k] = 0;
      p.film[k] = 0;  // rough walls are dry
      p.vx[k] = wall.velocity.x, p.vy[k] = wall.velocity.y, p.vz[k] = wall.velocity.z;
      p.wx[k] = p.wy[k] = p.wz[k] = 0;
    }
  }
  std::sort(state.glued.begin(), state.glued.end());
}

void restore_dry_state(const scene::Scene& scene, const std::string& f, const io::StateRecord& r,
                       SimulationState& state) {
  if (r.scene_hash != scene.physics_hash)
    throw InputError(f + ": checkpoint of another scene (its physics keys differ from " + scene.file +
                     "; only the parallel keys and the phase keys may change on restart: docs/SCENES.md, Protocols)");
  if (r.step > scene.steps)
    throw InputError(f + ": checkpoint at step " + std::to_string(r.step) + " lies beyond the scene's last step " +
                     std::to_string(scene.steps));
  if (r.wall_name.size() != state.walls.size())
    throw InputError(f + ": checkpoint has " + std::to_string(r.wall_name.size()) + " walls, the scene " +
                     std::to_string(state.walls.size()));
  Particles& p = state.particles;
  const std::size_t n = r.id.size();
  p.resize(n);
  p.owned = n;
  const double rho = scene.density;
  for (std::size_t k = 0; k < n; ++k) {
    p.id[k] = r.id[k];
    if (k > 0 && r.id[k] <= r.id[k - 1]) throw InputError(f + ": particle ids are not ascending");
    p.x[k] = r.position[3 * k];
    p.y[k] = r.position[3 * k + 1];
    p.z[k] = r.position[3 * k + 2];
    p.vx[k] = r.velocity[3 * k];
    p.vy[k] = r.velocity[3 * k + 1];
    p.vz[k] = r.velocity[3 * k + 2];
    p.wx[k] = r.angular_velocity[3 * k];
    p.wy[k] = r.angular_velocity[3 * k + 1];
    p.wz[k] = r.angular_velocity[3 * k + 2];
    const double rad = r.radius[k];
    p.radius[k] = rad;
    const double m = rho * 4.0 / 3.0 * std::numbers::pi * rad * rad * rad;
    p.inv_mass[k] = scene.fixed ? 0.0 : 1.0 / m;
    p.inv_inertia[k] = scene.fixed ? 0.0 : 1.0 / (0.4 * m * rad * rad);
  }
  // (Read in blocks, this rank holds only some ids: distribute_spread checks them as it routes.)
  auto known = [&](std::uint64_t id) {
    if (!r.spread && !std::binary_search(r.id.begin(), r.id.end(), id))
      throw InputError(f + ": a contact names particle id " + std::to_string(id) + ", which the checkpoint lacks");
  };
  const std::size_t m = r.contact_ids.size() / 2;
  state.pending_contacts.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint64_t lo = r.contact_ids[2 * k], hi = r.contact_ids[2 * k + 1];
    known(lo);
    known(hi);
    if (!(lo < hi)) throw InputError(f + ": contact " + std::to_string(k) + " is not ordered by ids");
    state.pending_contacts[k] = {lo, hi, r.contact_impulse[3 * k], r.contact_impulse[3 * k + 1],
                                  r.contact_impulse[3 * k + 2]};
  }
  const std::size_t mw = r.wall_contact_particle.size();
  state.pending_wall_contacts.resize(mw);
  for (std::size_t k = 0; k < mw; ++k) {
    known(r.wall_contact_particle[k]);
    if (r.wall_contact_wall[k] >= state.walls.size())
      throw InputError(f + ": a wall contact names a wall that does not exist");
    state.pending_wall_contacts[k] = {r.wall_contact_particle[k], r.wall_contact_wall[k], r.wall_contact_impulse[3 * k],
                                       r.wall_contact_impulse[3 * k + 1], r.wall_contact_impulse[3 * k + 2]};
  }
  state.pending_records = true;
  for (std::size_t k = 0; k < state.walls.size(); ++k) {
    Wall& wall = state.walls[k];
    if (r.wall_name[k] != wall.name)
      throw InputError(f + ": checkpoint wall " + std::to_string(k) + " is '" + r.wall_name[k] + "', the scene's '" +
                       wall.name + "'");
    wall.point = {r.wall_position[3 * k], r.wall_position[3 * k + 1], r.wall_position[3 * k + 2]};
    // A kinematic wall moves as the scene says (a restart or a protocol phase may give it another
    // velocity); a stress wall's velocity is its state, and a strain-rate wall's control sets it.
    if (wall.control != Wall::Control::Kinematic || wall.advance)
      wall.velocity = {r.wall_velocity[3 * k], r.wall_velocity[3 * k + 1], r.wall_velocity[3 * k + 2]};
    wall.force = {r.wall_force[3 * k], r.wall_force[3 * k + 1], r.wall_force[3 * k + 2]};
    // (a checkpoint without them is of a scene without a closed box: the strains count from the
    // scene's points, which make_walls set)
    if (!r.wall_initial_position.empty())
      wall.initial_point = {r.wall_initial_position[3 * k], r.wall_initial_position[3 * k + 1],
                            r.wall_initial_position[3 * k + 2]};
  }
  state.step = r.step;
  state.capped_steps = r.capped_steps;  // since the series' last row before the checkpoint
  state.displacement_exceeded = r.displacement_exceeded;
  state.neighbour_rebuilds = r.neighbour_rebuilds;
  // Time goes on from the checkpoint's: with the same step as the checkpoint's time step began
  // (so that a restart continues bitwise), from the checkpoint's step with another.
  if (r.dt == state.dt) {
    state.time_origin = r.time_origin;
    state.step_origin = r.step_origin;
  } else {
    state.time_origin = r.time;
    state.step_origin = r.step;
  }
}

void restore_glue(const scene::Scene& scene, const std::string& f, const io::StateRecord& r, SimulationState& state,
                  bool print_warning) {
  if (r.glued_wall.empty()) {
    // A checkpoint written before the glued set was stored: recompute it from the positions
    // (exact only while no free grain has come within a wall's glue_depth).
    if (print_warning && std::any_of(scene.walls.begin(), scene.walls.end(), [](const auto& w) { return w.glue_depth > 0; }))
      std::fprintf(stderr, "wetcd: %s: checkpoint without /particles/glued_wall (an older version wrote it): the "
                   "glued grains are found again from the positions; the restart may not continue bitwise\n",
                   f.c_str());
    glue_to_walls(scene, state);
    return;
  }
  // The set the run started with, kept as it was: positions and velocities stay as written.
  Particles& p = state.particles;
  state.glued.clear();
  for (std::size_t k = 0; k < r.glued_wall.size(); ++k) {
    if (r.glued_wall[k] < 0) continue;
    if (!(scene.walls[r.glued_wall[k]].glue_depth > 0))
      throw InputError(f + ": particle " + std::to_string(r.id[k]) + " is glued to wall '" +
                       state.walls[r.glued_wall[k]].name + "', which the scene gives no glue_depth");
    state.glued.emplace_back(r.id[k], std::uint32_t(r.glued_wall[k]));
  }
  std::sort(state.glued.begin(), state.glued.end());
  for (std::size_t k = 0; k < p.size(); ++k)
    if (state.glued_wall(p.id[k]) >= 0) p.inv_mass[k] = p.inv_inertia[k] = 0;
}

void validate_initial_state(const scene::Scene& scene, const SimulationState& state, double reach, bool restarted,
                            const parallel::Communicator* spread) {
  const Particles& p = state.particles;
  const std::string where = scene.source == scene::Scene::Source::File ? "particles.file" : "particles.list";
  double rmin = INFINITY, rmax = 0;
  for (double r : p.radius) rmin = std::min(rmin, r), rmax = std::max(rmax, r);
  if (spread) rmin = -spread->max(-rmin), rmax = spread->max(rmax);  // (exact in any order)
  ContactDetection detection(state.domain);
  const double range = 2 * rmax + std::max(scene.search_margin * rmin, reach);
  if (!detection.range_fits(range))
    throw InputError(scene.file + ": key 'domain.periodic': every periodic extent must be at least twice the "
                     "interaction range 2 r_max + max(margin, bridge rupture gap) = " + std::to_string(range));
  if (restarted || scene.source == scene::Scene::Source::Generate) return;
  // Explicit grains: no overlap between two grains or with a wall beyond what the packing generator
  // itself leaves (its default particles.generate.overlap_tolerance, 1e-5 r_min), so that a
  // generated packing written out as a grains file reads back.
  const double allowed = scene::kExplicitOverlapTolerance * rmin;
  ContactSet found, none;
  WallContactSet found_walls, none_walls;
  Particles probe = p;
  for (auto& m : probe.inv_mass) m = 1;  // include pairs of fixed grains in the check
  detection.detect(probe, state.walls, 0.0, none, none_walls, found, found_walls);
  const auto overlap_text = [&](double gap) {
    char text[96];
    std::snprintf(text, sizeof text, "%.3g (%.3g r_min; at most %g r_min allowed)", -gap, -gap / rmin,
                  scene::kExplicitOverlapTolerance);
    return std::string(text);
  };
  for (std::size_t k = 0; k < found.size(); ++k)
    if (found.gap[k] < -allowed)
      throw InputError(scene.file + ": key '" + where + "': particles " + std::to_string(p.id[found.i[k]]) + " and " +
                       std::to_string(p.id[found.j[k]]) + " overlap by " + overlap_text(found.gap[k]));
  for (std::size_t k = 0; k < found_walls.size(); ++k)
    if (found_walls.gap[k] < -allowed)
      throw InputError(scene.file + ": key 'walls." + std::to_string(found_walls.wall[k]) + "': particle " +
                       std::to_string(p.id[found_walls.particle[k]]) + " crosses the wall by " +
                       overlap_text(found_walls.gap[k]));
}

void distribute(SimulationState& state, parallel::Context& ctx, bool partition) {
  // Every rank built or read the same particles; the decomposition (METIS) picks each rank's.
  Particles& p = state.particles;
  if (partition) ctx.decomposition.partition(p, ContactSet{}, true);
  if (ctx.comm.size() == 1) return;
  Particles mine;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (ctx.decomposition.owner_of(p, k) == ctx.comm.rank()) parallel::append(mine, parallel::pack(p, k));
  mine.owned = mine.size();
  std::vector<std::uint64_t> ids(mine.id);
  std::sort(ids.begin(), ids.end());
  auto owned = [&](std::uint64_t id) { return std::binary_search(ids.begin(), ids.end(), id); };
  std::vector<parallel::ContactRecord> contacts;
  for (const auto& r : state.pending_contacts)
    if (owned(r.lo)) contacts.push_back(r);
  std::vector<parallel::WallContactRecord> walls;
  for (const auto& r : state.pending_wall_contacts)
    if (owned(r.particle)) walls.push_back(r);
  std::vector<parallel::BridgeRecord> bridges;
  std::vector<std::pair<double, double>> bridge_values;
  for (std::size_t k = 0; k < state.pending_bridges.size(); ++k)
    if (owned(state.pending_bridges[k].lo)) {
      bridges.push_back(state.pending_bridges[k]);
      bridge_values.push_back(state.pending_bridge_values[k]);
    }
  state.pending_contacts.swap(contacts);
  state.pending_wall_contacts.swap(walls);
  state.pending_bridges.swap(bridges);
  state.pending_bridge_values.swap(bridge_values);
  p = std::move(mine);
}

void share_glue(SimulationState& state, const parallel::Communicator& comm) {
  struct Glued {
    std::uint64_t id;
    std::uint32_t wall;
  };
  std::vector<Glued> mine;
  for (const auto& [id, wall] : state.glued) mine.push_back({id, wall});
  state.glued.clear();
  for (const Glued& g : comm.all_gather(mine)) state.glued.emplace_back(g.id, g.wall);
  std::sort(state.glued.begin(), state.glued.end());
}

namespace {

// Sends records[k] to rank to[k]; returns what arrives here, concatenated in the senders' rank
// order (so rows sent in file order from blocks in file order arrive in file order).
template <class T>
std::vector<T> route(const parallel::Communicator& comm, const std::vector<T>& records, const std::vector<int>& to) {
  std::vector<std::vector<T>> send(comm.size());
  for (std::size_t k = 0; k < records.size(); ++k)
    if (to[k] >= 0) send[to[k]].push_back(records[k]);
  std::vector<T> out;
  for (const auto& part : comm.exchange(send)) out.insert(out.end(), part.begin(), part.end());
  return out;
}

struct PendingBridge {
  parallel::BridgeRecord bridge;
  double pressure, force;
};

}  // namespace

void distribute_spread(SimulationState& state, parallel::Context& ctx, bool partition, const std::string& f) {
  const parallel::Communicator& comm = ctx.comm;
  Particles& p = state.particles;
  // The ids each rank read (its block of /particles, ascending): the rank that holds the row of
  // an id, its "home", answers for it until the rows reach their owners.
  struct Block {
    std::uint64_t first, last, rows;
  };
  const Block mine{p.size() ? p.id.front() : 0, p.size() ? p.id.back() : 0, p.size()};
  const std::vector<Block> blocks = comm.all_gather(std::vector<Block>{mine});
  std::vector<std::pair<std::uint64_t, int>> firsts;  // (first id, rank) of the blocks with rows
  for (int r = 0; r < comm.size(); ++r) {
    if (blocks[r].rows == 0) continue;
    if (!firsts.empty() && blocks[r].first <= blocks[firsts.back().second].last)
      throw InputError(f + ": particle ids are not ascending");  // (every rank sees the same blocks)
    firsts.emplace_back(blocks[r].first, r);
  }
  auto home = [&](std::uint64_t id) {
    const auto it = std::upper_bound(firsts.begin(), firsts.end(), std::make_pair(id, comm.size()));
    return it == firsts.begin() ? -1 : std::prev(it)->second;
  };
  auto row_of = [&](std::uint64_t id) -> std::ptrdiff_t {
    const auto it = std::lower_bound(p.id.begin(), p.id.end(), id);
    return it != p.id.end() && *it == id ? it - p.id.begin() : -1;
  };
  // Problems found on some ranks only are raised on all, once every exchange is done.
  std::string problem;
  auto lacks = [&](const char* what, std::uint64_t id) {
    if (problem.empty())
      problem = f + ": a " + what + " names particle id " + std::to_string(id) + ", which the checkpoint lacks";
  };

  // The partition of the restarted run: weights from the particles of every block, summed over
  // the ranks, are the set-up's (integer counts, no contacts), so this is the partition that
  // distribute() would compute from the whole set.
  if (partition) ctx.decomposition.partition(p, ContactSet{}, false);
  std::vector<int> owner(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) owner[k] = ctx.decomposition.owner_of(p, k);

  // Per-pair records go to the home of their lower id, which knows its owner; the upper id of a
  // pair is only checked at its home. Tags of those checks: 0 contact, 1 bridge.
  struct Query {
    std::uint64_t id;
    std::uint32_t kind;
  };
  std::vector<Query> queries;
  std::vector<int> query_to;
  auto to_home = [&](std::uint64_t id, const char* what) {
    const int h = home(id);
    if (h < 0) lacks(what, id);
    return h;
  };
  std::vector<int> to;
  for (const auto& c : state.pending_contacts) {
    to.push_back(to_home(c.lo, "contact"));
    queries.push_back({c.hi, 0});
    query_to.push_back(to_home(c.hi, "contact"));
  }
  std::vector<parallel::ContactRecord> contacts = route(comm, state.pending_contacts, to);
  to.clear();
  for (const auto& c : state.pending_wall_contacts) to.push_back(to_home(c.particle, "contact"));
  std::vector<parallel::WallContactRecord> wall_contacts = route(comm, state.pending_wall_contacts, to);
  to.clear();
  std::vector<PendingBridge> bridges;
  for (std::size_t k = 0; k < state.pending_bridges.size(); ++k) {
    const parallel::BridgeRecord& b = state.pending_bridges[k];
    bridges.push_back({b, state.pending_bridge_values[k].first, state.pending_bridge_values[k].second});
    to.push_back(to_home(b.lo, "bridge"));
    queries.push_back({b.hi, 1});
    query_to.push_back(to_home(b.hi, "bridge"));
  }
  bridges = route(comm, bridges, to);

  // From the homes to the owners.
  auto owner_of_id = [&](std::uint64_t id, const char* what) {
    const std::ptrdiff_t k = row_of(id);
    if (k < 0) lacks(what, id);
    return k < 0 ? -1 : owner[k];
  };
  to.clear();
  for (const auto& c : contacts) to.push_back(owner_of_id(c.lo, "contact"));
  contacts = route(comm, contacts, to);
  to.clear();
  for (const auto& c : wall_contacts) to.push_back(owner_of_id(c.particle, "contact"));
  wall_contacts = route(comm, wall_contacts, to);
  to.clear();
  for (const auto& b : bridges) to.push_back(owner_of_id(b.bridge.lo, "bridge"));
  bridges = route(comm, bridges, to);
  // (after the lower ids, which the whole read checked first)
  for (const Query& q : route(comm, queries, query_to))
    if (row_of(q.id) < 0) lacks(q.kind == 0 ? "contact" : "bridge", q.id);
  std::vector<parallel::ParticleRecord> rows(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) rows[k] = parallel::pack(p, k);
  rows = route(comm, rows, owner);

  problem = comm.first_non_empty(problem);
  if (!problem.empty()) throw InputError(problem);
  // Blocks in id order, each in id order: the owner's rows arrive in id order, as distribute()
  // keeps them, and its per-pair records in file order.
  Particles kept;
  for (const auto& r : rows) parallel::append(kept, r);
  kept.owned = kept.size();
  p = std::move(kept);
  state.pending_contacts = std::move(contacts);
  state.pending_wall_contacts = std::move(wall_contacts);
  state.pending_bridges.clear();
  state.pending_bridge_values.clear();
  for (const auto& b : bridges) {
    state.pending_bridges.push_back(b.bridge);
    state.pending_bridge_values.emplace_back(b.pressure, b.force);
  }
}

void resolve_wall_masses(scene::Scene& scene, SimulationState& state, const parallel::Communicator* spread) {
  double grain_mass = 0;
  auto add = [&](std::span<double> sum) {
    for (std::size_t k = 0; k < state.particles.size(); ++k)
      sum[0] += scene.density * 4.0 / 3.0 * std::numbers::pi * std::pow(state.particles.radius[k], 3);
  };
  if (spread)
    parallel::chained_sum(*spread, std::span<double>(&grain_mass, 1), add);
  else
    add(std::span<double>(&grain_mass, 1));
  for (std::size_t k = 0; k < state.walls.size(); ++k) {
    Wall& w = state.walls[k];
    if (w.control != Wall::Control::Stress) continue;
    if (w.mass == 0) {
      w.mass = grain_mass;
      scene.resolved["walls"][k]["mass"] = grain_mass;
    }
  }
}

}  // namespace wetcd
