#pragma once
// Plain records that travel between ranks: a particle (migration and ghost copies) and the
// per-pair state that must follow it (contact impulses keyed by global ids, held by the owner
// of the lower id).
#include <cstdint>
#include <vector>

#include "wetcd/core/contacts.hpp"
#include "wetcd/core/particles.hpp"

namespace wetcd::parallel {

struct ParticleRecord {
  std::uint64_t id;
  double x, y, z, vx, vy, vz, wx, wy, wz, radius, inv_mass, inv_inertia;
};

struct ContactRecord {
  std::uint64_t lo, hi;  // global ids, lo < hi
  double rx, ry, rz;     // impulse lo gives hi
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

}  // namespace wetcd::parallel
