#include "wetcd/core/particles.hpp"

#include "wetcd/core/contacts.hpp"

namespace wetcd {

namespace {
template <class T>
void apply_order(std::vector<T>& v, const std::vector<std::uint32_t>& order, std::vector<T>& scratch) {
  scratch.resize(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = v[order[k]];
  v.swap(scratch);
}
}  // namespace

void Particles::resize(std::size_t n) {
  id.resize(n);
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &radius, &inv_mass, &inv_inertia, &film}) v->resize(n);
}

void Particles::permute(const std::vector<std::uint32_t>& order) {
  static thread_local std::vector<double> scratch;
  static thread_local std::vector<std::uint64_t> scratch_id;
  apply_order(id, order, scratch_id);
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &radius, &inv_mass, &inv_inertia, &film})
    apply_order(*v, order, scratch);
}

void Particles::copy_within(std::size_t from, std::size_t to) {
  id[to] = id[from];
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &radius, &inv_mass, &inv_inertia, &film}) (*v)[to] = (*v)[from];
}

void ContactSet::clear() { resize(0); }
void ContactSet::resize(std::size_t m) {
  i.resize(m);
  j.resize(m);
  for (auto* v : {&nx, &ny, &nz, &gap, &inv_an, &inv_at, &rx, &ry, &rz, &cohesion}) v->resize(m);
}

void WallContactSet::clear() { resize(0); }
void WallContactSet::copy_within(std::size_t from, std::size_t to) {
  wall[to] = wall[from];
  particle[to] = particle[from];
  for (auto* v : {&gap, &nx, &ny, &nz, &vx, &vy, &lx, &ly, &inv_an, &inv_at, &rx, &ry, &rz}) (*v)[to] = (*v)[from];
}
void WallContactSet::resize(std::size_t m) {
  wall.resize(m);
  particle.resize(m);
  for (auto* v : {&gap, &nx, &ny, &nz, &vx, &vy, &lx, &ly, &inv_an, &inv_at, &rx, &ry, &rz}) v->resize(m);
}

}  // namespace wetcd
