#include "wetcd/parallel/decomposition.hpp"

#include <algorithm>
#include <cmath>

#include <metis.h>

#include "wetcd/core/errors.hpp"

namespace wetcd::parallel {

BinGrid::BinGrid(const Domain& domain, double edge) : domain_(domain) {
  for (int a = 0; a < 3; ++a) dims_[a] = std::max(1, int(std::floor(domain.length(a) / edge)));
  // a bounded graph: coarsen while there are more than 2^20 bins
  while (double(dims_[0]) * dims_[1] * dims_[2] > double(1 << 20))
    for (int a = 0; a < 3; ++a) dims_[a] = std::max(1, dims_[a] / 2);
  neighbours_.resize(bins());
  for (int c2 = 0; c2 < dims_[2]; ++c2)
    for (int c1 = 0; c1 < dims_[1]; ++c1)
      for (int c0 = 0; c0 < dims_[0]; ++c0) {
        const int c[3] = {c0, c1, c2};
        auto& list = neighbours_[(std::uint32_t(c2) * dims_[1] + c1) * dims_[0] + c0];
        for (int d2 = -1; d2 <= 1; ++d2)
          for (int d1 = -1; d1 <= 1; ++d1)
            for (int d0 = -1; d0 <= 1; ++d0) {
              const int d[3] = {d0, d1, d2};
              int q[3];
              bool inside = true;
              for (int a = 0; a < 3; ++a) {
                q[a] = c[a] + d[a];
                if (domain_.periodic[a]) q[a] = (q[a] + dims_[a]) % dims_[a];
                else inside = inside && q[a] >= 0 && q[a] < dims_[a];
              }
              if (!inside) continue;
              const std::uint32_t b = (std::uint32_t(q[2]) * dims_[1] + q[1]) * dims_[0] + q[0];
              if (std::find(list.begin(), list.end(), b) == list.end()) list.push_back(b);
            }
        std::sort(list.begin(), list.end());
      }
}

std::uint32_t BinGrid::bin_of(double x, double y, double z) const {
  const double pos[3] = {x, y, z};
  int c[3];
  for (int a = 0; a < 3; ++a) {
    const double q = std::floor((pos[a] - domain_.lo[a]) / domain_.length(a) * dims_[a]);
    c[a] = q < 0 ? 0 : (q >= dims_[a] ? dims_[a] - 1 : int(q));
  }
  return (std::uint32_t(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0];
}

Decomposition::Decomposition(const Domain& domain, double bin_edge, const Communicator& comm)
    : comm_(comm), grid_(domain, bin_edge), owner_(grid_.bins(), 0) {}

bool Decomposition::adopt(const std::vector<std::int32_t>& owners) {
  if (owners.size() != owner_.size()) return false;
  for (std::int32_t o : owners)
    if (o < 0 || o >= comm_.size()) return false;
  owner_.assign(owners.begin(), owners.end());
  ++revision_;
  return true;
}

double Decomposition::imbalance(const Particles& p, const ContactSet& c) const {
  if (comm_.size() == 1) return 1.0;
  const double load = double(p.owned + c.size());
  const double total = comm_.sum(load);
  const double worst = comm_.max(load);
  return total > 0 ? worst / (total / comm_.size()) : 1.0;
}

void Decomposition::partition(const Particles& p, const ContactSet& c, bool replicated) {
  ++partitions_;
  ++revision_;
  if (comm_.size() == 1) return;
  const bool counts = !replicated || comm_.rank() == 0;
  const std::uint32_t nb = grid_.bins();
  // CSR adjacency without self loops; weights summed over ranks.
  std::vector<idx_t> xadj(nb + 1, 0), adjncy;
  for (std::uint32_t b = 0; b < nb; ++b) {
    for (std::uint32_t q : grid_.neighbours(b))
      if (q != b) adjncy.push_back(idx_t(q));
    xadj[b + 1] = idx_t(adjncy.size());
  }
  std::vector<double> weights(nb + adjncy.size(), 0.0);  // vertex weights, then edge weights
  std::vector<std::uint32_t> bin(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) bin[k] = grid_.bin_of(p.x[k], p.y[k], p.z[k]);
  for (std::size_t k = 0; k < p.owned && counts; ++k) weights[bin[k]] += 1.0;
  for (std::size_t k = 0; k < c.size() && counts; ++k) {
    const std::uint32_t a = bin[c.i[k]], b = bin[c.j[k]];
    weights[a] += 1.0;
    if (a == b) continue;
    for (std::uint32_t e : {a, b}) {
      const std::uint32_t other = e == a ? b : a;
      const auto first = adjncy.begin() + xadj[e], last = adjncy.begin() + xadj[e + 1];
      const auto it = std::lower_bound(first, last, idx_t(other));
      if (it != last && *it == idx_t(other)) weights[nb + (it - adjncy.begin())] += 1.0;
    }
  }
  comm_.sum(weights);  // exact: integer counts
  std::vector<idx_t> part(nb, 0);
  if (comm_.rank() == 0) {
    std::vector<idx_t> vwgt(nb), adjwgt(adjncy.size());
    for (std::uint32_t b = 0; b < nb; ++b) vwgt[b] = idx_t(weights[b]) + 1;
    for (std::size_t e = 0; e < adjncy.size(); ++e) adjwgt[e] = idx_t(weights[nb + e]) + 1;
    idx_t nvtxs = idx_t(nb), ncon = 1, nparts = comm_.size(), objval = 0;
    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_SEED] = 1;  // the same graph gives the same partition
    if (nb <= std::uint32_t(nparts)) {
      for (std::uint32_t b = 0; b < nb; ++b) part[b] = idx_t(b);
    } else {
      const int status = METIS_PartGraphKway(&nvtxs, &ncon, xadj.data(), adjncy.data(), vwgt.data(), nullptr,
                                             adjwgt.data(), &nparts, nullptr, nullptr, options, &objval, part.data());
      if (status != METIS_OK) throw RuntimeFailure("METIS_PartGraphKway failed with status " + std::to_string(status));
    }
  }
  MPI_Bcast(part.data(), int(nb), sizeof(idx_t) == 8 ? MPI_INT64_T : MPI_INT32_T, 0, comm_.comm());
  for (std::uint32_t b = 0; b < nb; ++b) owner_[b] = int(part[b]);
}

}  // namespace wetcd::parallel
