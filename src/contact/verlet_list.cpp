#include "wetcd/contact/verlet_list.hpp"

#include <algorithm>
#include <cmath>

namespace wetcd {

VerletList::VerletList(const Domain& domain, double skin) : domain_(domain), skin_(skin) {
  // Room for round-off in the positions and distances (relative 1e-16 of coordinates of the
  // domain's size), far below any useful skin.
  double size = 0;
  for (int a = 0; a < 3; ++a) size = std::max({size, std::abs(domain.lo[a]), std::abs(domain.hi[a])});
  slack_ = 1e-6 * skin + 1e-12 * size;
}

void VerletList::build(ContactDetection& detection, const Particles& p, double margin) {
  detection.find_candidates(p, margin + skin_, start_, partner_);
  range_ = margin + skin_;
  owned_ = p.owned;
  ref_x_ = p.x;
  ref_y_ = p.y;
  ref_z_ = p.z;
  ids_ = p.id;
  built_ = true;
  ++builds_;
}

bool VerletList::follow(const Particles& p) {
  if (!built_) return false;
  const std::size_t n = p.size();
  if (n != ids_.size() || p.owned != owned_) return built_ = false;
  if (std::equal(ids_.begin(), ids_.end(), p.id.begin())) return true;  // the usual case: nothing moved in memory
  // A permutation of the same grains? Map every present index to its old one by id, through an
  // open-addressing table of the old ids (a sorted table's binary searches cost three times more).
  std::size_t cap = 2, bits = 1;
  while (cap < 2 * n) cap <<= 1, ++bits;
  constexpr std::uint32_t kEmpty = 0xffffffffu;
  slot_.assign(cap, kEmpty);
  const auto home = [&](std::uint64_t id) { return std::size_t((id * 0x9E3779B97F4A7C15ull) >> (64 - bits)); };
  for (std::size_t old = 0; old < n; ++old) {
    std::size_t h = home(ids_[old]);
    while (slot_[h] != kEmpty) h = (h + 1) & (cap - 1);
    slot_[h] = std::uint32_t(old);
  }
  new_of_old_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t h = home(p.id[k]);
    while (slot_[h] != kEmpty && ids_[slot_[h]] != p.id[k]) h = (h + 1) & (cap - 1);
    if (slot_[h] == kEmpty) return built_ = false;                           // a grain that was not here
    if ((k < owned_) != (slot_[h] < owned_)) return built_ = false;         // owned became ghost or back
    new_of_old_[slot_[h]] = std::uint32_t(k);
  }
  // Equal sizes and unique ids: new_of_old_ is a bijection. Reference positions follow their grains.
  tmp_.resize(n);
  for (std::vector<double>* ref : {&ref_x_, &ref_y_, &ref_z_}) {
    for (std::size_t k = 0; k < n; ++k) tmp_[new_of_old_[k]] = (*ref)[k];
    ref->swap(tmp_);
  }
  // Pairs (a, b) = (min, max) of the new indices, a always owned (an owned-ghost pair keeps the
  // ghost second); counting sort by a, then each particle's few partners by b.
  start_tmp_.assign(owned_ + 1, 0);
  for (std::size_t i = 0; i < owned_; ++i)
    for (std::uint32_t s = start_[i]; s < start_[i + 1]; ++s)
      ++start_tmp_[std::min(new_of_old_[i], new_of_old_[partner_[s]]) + 1];
  for (std::size_t i = 0; i < owned_; ++i) start_tmp_[i + 1] += start_tmp_[i];
  fill_.assign(start_tmp_.begin(), start_tmp_.end() - 1);
  partner_tmp_.resize(partner_.size());
  for (std::size_t i = 0; i < owned_; ++i)
    for (std::uint32_t s = start_[i]; s < start_[i + 1]; ++s) {
      const std::uint32_t a = new_of_old_[i], b = new_of_old_[partner_[s]];
      partner_tmp_[fill_[std::min(a, b)]++] = std::max(a, b);
    }
  for (std::size_t i = 0; i < owned_; ++i)
    for (std::uint32_t s = start_tmp_[i] + 1; s < start_tmp_[i + 1]; ++s)
      for (std::uint32_t t = s; t > start_tmp_[i] && partner_tmp_[t - 1] > partner_tmp_[t]; --t)
        std::swap(partner_tmp_[t - 1], partner_tmp_[t]);
  start_.swap(start_tmp_);
  partner_.swap(partner_tmp_);
  std::copy(p.id.begin(), p.id.end(), ids_.begin());
  return true;
}

double VerletList::max_displacement(const Particles& p) const {
  double worst = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double dx = domain_.minimum_image(0, p.x[k] - ref_x_[k]);
    const double dy = domain_.minimum_image(1, p.y[k] - ref_y_[k]);
    const double dz = domain_.minimum_image(2, p.z[k] - ref_z_[k]);
    worst = std::max(worst, dx * dx + dy * dy + dz * dz);
  }
  return std::sqrt(worst);
}

}  // namespace wetcd
