// The nearest neighbours of a rank's owned records (rank_nearest.hpp).
#include "decimate/rank_nearest.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"

namespace crust::decimation {

Nearest nearest_of_owned(const RankLevel& l, std::uint64_t level_size) {
  Nearest n;
  n.of.resize(l.owned());
  n.far.assign(l.owned(), 0);
  const DiskGrid& g = *l.grid;
  const double cell = l.geometry.cell;
  // Every point nearer than this to an owned point lies in a cell of this rank's records.
  const double reach = (l.width - 0.25) * cell;
  const int whole = *std::max_element(l.geometry.dims.begin(), l.geometry.dims.end());
  struct Part {
    NeighbourDistanceSum sum;
    int width = 0;
    std::uint64_t far = 0;
  };
  const Part total = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(l.own_first, l.own_last, 1024), Part{},
      [&](const tbb::blocked_range<std::size_t>& range, Part p) {
        for (std::size_t r = range.begin(); r < range.end(); ++r) {
          const std::size_t s = nearest_other(g, r);
          n.of[r - l.own_first] = s;
          if (s == kNoNeighbour) {
            if (level_size > 1) p.width = whole, n.far[r - l.own_first] = 1, ++p.far;  // the others are all beyond
            continue;
          }
          const double d = norm(g.position(g.record(r)) - g.position(g.record(s)));
          if (d < reach) {
            p.sum.add(d, cell);
          } else {
            p.width = std::max(p.width, static_cast<int>(std::min<double>(std::ceil(d / cell) + 1, whole)));
            n.far[r - l.own_first] = 1, ++p.far;
          }
        }
        return p;
      },
      [](Part a, const Part& b) {
        a.sum.merge(b.sum);
        a.width = std::max(a.width, b.width);
        a.far += b.far;
        return a;
      });
  n.sum = total.sum;
  n.needed_width = total.width;
  n.far_count = total.far;
  return n;
}

void answer_far(const RankLevel& l, Nearest& n) {
  const DiskGrid& g = *l.grid;
  std::vector<std::size_t> far;
  std::vector<double> bound2;
  for (std::size_t r = l.own_first; r < l.own_last; ++r) {
    if (!n.is_far(l, r)) continue;
    const std::size_t s = n.of[r - l.own_first];
    far.push_back(r);
    bound2.push_back(s == kNoNeighbour ? std::numeric_limits<double>::infinity()
                                       : squared_norm(g.position(g.record(r)) - g.position(g.record(s))));
  }
  n.far_answers = far_neighbours(l, far, bound2);
  for (const std::size_t r : far) {
    const FarNeighbour& s = n.far_answers.at(l.node[r]);
    if (s.node != FarNeighbour::kNone) n.sum.add(norm(g.position(g.record(r)) - s.position()), l.geometry.cell);
  }
}

std::unordered_map<std::uint64_t, std::uint64_t> halo_nearest(const RankLevel& l, const Nearest& n) {
  const int me = dist::ranks().rank;
  std::vector<std::string> out(static_cast<std::size_t>(dist::ranks().size));
  std::vector<int> to;
  for (std::size_t r = l.own_first; r < l.own_last; ++r) {
    const GridRecord& rec = l.grid->record(r);
    destinations(l.geometry, l.cuts, l.geometry.cell_of(rec.position() - l.geometry.origin), l.width, to);
    const std::uint64_t pair[2] = {l.node[r], n.nearest_node(l, r)};
    for (const int t : to)
      if (t != me) out[static_cast<std::size_t>(t)].append(reinterpret_cast<const char*>(pair), sizeof pair);
  }
  std::unordered_map<std::uint64_t, std::uint64_t> nearest;
  for (const std::string& in : dist::exchange(std::move(out))) {
    for (std::size_t at = 0; at + 2 * sizeof(std::uint64_t) <= in.size(); at += 2 * sizeof(std::uint64_t)) {
      std::uint64_t pair[2];
      std::memcpy(pair, in.data() + at, sizeof pair);
      nearest.emplace(pair[0], pair[1]);
    }
  }
  return nearest;
}

Partner partner_of(const RankLevel& l, const Nearest& n, std::size_t r) {
  const DiskGrid& g = *l.grid;
  if (n.is_far(l, r)) {
    const FarNeighbour& f = n.far_answers.at(l.node[r]);
    if (f.node == FarNeighbour::kNone) return {};
    const auto me = static_cast<std::uint64_t>(dist::ranks().rank);  // ranks own the level's order in rank order
    return {f.node, f.rank == me, f.record, f.rank != me ? f.rank < me : f.record < r, f.position(),
            static_cast<std::uint32_t>(f.weight)};
  }
  const std::size_t s = n.of[r - l.own_first];
  if (s == kNoNeighbour) return {};
  return {l.node[s], s >= l.own_first && s < l.own_last, s, s < r, g.position(g.record(s)), l.weight[s]};
}

}  // namespace crust::decimation
