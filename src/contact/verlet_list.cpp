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
  by_id_.resize(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) by_id_[k] = {p.id[k], std::uint32_t(k)};
  std::sort(by_id_.begin(), by_id_.end());
  built_ = true;
  ++builds_;
}

bool VerletList::follow(const Particles& p) {
  if (!built_) return false;
  const std::size_t n = p.size();
  if (n != ids_.size() || p.owned != owned_) return built_ = false;
  if (std::equal(ids_.begin(), ids_.end(), p.id.begin())) return true;  // the usual case: nothing moved in memory
  // A permutation of the same grains? Map every present index to its old one by id.
  new_of_old_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto it = std::lower_bound(by_id_.begin(), by_id_.end(), std::make_pair(p.id[k], std::uint32_t(0)));
    if (it == by_id_.end() || it->first != p.id[k]) return built_ = false;  // a grain that was not here
    if ((k < owned_) != (it->second < owned_)) return built_ = false;      // owned became ghost or back
    new_of_old_[it->second] = std::uint32_t(k);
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
  for (auto& e : by_id_) e.second = new_of_old_[e.second];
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
