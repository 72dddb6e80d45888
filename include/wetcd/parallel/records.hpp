#pragma once
// Plain records that travel between ranks: a particle (migration and ghost copies) and the
// per-pair state that must follow it (contact impulses keyed by global ids, held by the owner
// of the lower id).
#include <cstdint>
#include <vector>

#include "wetcd/core/bridges.hpp"
#include "wetcd/core/contacts.hpp"
#include "wetcd/core/particles.hpp"

namespace wetcd::parallel {

struct ParticleRecord {
  std::uint64_t id;
  double x, y, z, vx, vy, vz, wx, wy, wz, radius, inv_mass, inv_inertia, film;
};

struct ContactRecord {
  std::uint64_t lo, hi;  // global ids, lo < hi
  double rx, ry, rz;     // impulse lo gives hi
};

// A liquid bridge, held (like a contact) by the owner of the lower id.
struct BridgeRecord {
  std::uint64_t lo, hi;
  double volume;
};

struct WallContactRecord {
  std::uint64_t particle;
  std::uint32_t wall;
  double rx, ry, rz;
};

ParticleRecord pack(const Particles& p, std::size_t k);
void append(Particles& p, const ParticleRecord& r);

// Contacts of local indices -> records keyed by ids, and back (records whose partner is not
// locally relevant are dropped; the result is ordered by (i, j) with i < j).
void to_records(const Particles& p, const ContactSet& c, const WallContactSet& w, std::vector<ContactRecord>& out,
                std::vector<WallContactRecord>& out_walls);
void from_records(const Particles& p, const std::vector<ContactRecord>& in, const std::vector<WallContactRecord>& in_walls,
                  ContactSet& c, WallContactSet& w);
// Bridges likewise. A bridge whose partner is not locally relevant would lose its liquid, so
// it is reported (returned as the count of such bridges) instead of dropped silently.
void to_records(const Particles& p, const BridgeSet& b, std::vector<BridgeRecord>& out);
std::size_t from_records(const Particles& p, const std::vector<BridgeRecord>& in, BridgeSet& b);

}  // namespace wetcd::parallel
