// The nearest neighbours a rank's halo cannot prove, asked of every rank (far_neighbours.hpp).
#include "decimate/far_neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <tbb/parallel_for.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"

namespace crust::decimation {

namespace {

/// A far point as every rank gets it.
struct FarQuery {
  double x, y, z, bound2;
  std::uint64_t node, owner, slot;  // slot: its place in the owner's far list
};

struct Answer {
  std::uint64_t slot;
  FarNeighbour neighbour;
};

struct Resolved {
  std::uint64_t node;  // the far point's
  FarNeighbour neighbour;
};

/// Squared distance from p to the box (0 inside).
double box_distance2(const Bounds& b, const Vec3& p) {
  double d2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double gap = std::max({b.min[a] - p[a], 0.0, p[a] - b.max[a]});
    d2 += gap * gap;
  }
  return d2;
}

/// This rank's nearest owned record to every query that is not its own point, when no other
/// record of this rank is nearer (then that record's owner answers).
std::vector<Answer> answers_here(const RankLevel& l, const std::vector<FarQuery>& queries) {
  const DiskGrid& g = *l.grid;
  const auto me = static_cast<std::uint64_t>(dist::ranks().rank);
  Bounds owned;
  for (std::size_t r = l.own_first; r < l.own_last; ++r) owned.extend(g.position(g.record(r)));
  std::vector<FarNeighbour> best(queries.size());
  if (l.owned() > 0) {
    tbb::parallel_for(std::size_t{0}, queries.size(), [&](std::size_t i) {
      const FarQuery& q = queries[i];
      const Vec3 p{q.x, q.y, q.z};
      // Beyond the bound (with a margin for rounding): every owned record is farther than the owner's own candidate.
      if (box_distance2(owned, p) > q.bound2 * (1 + 1e-9)) return;
      // Within the bound only (the cells a ring search would visit on beyond it are not read).
      const std::vector<std::size_t> near =
          std::isfinite(q.bound2) ? g.radius_search(p, std::sqrt(q.bound2) * (1 + 1e-9)) : g.knn(p, 2);
      for (const std::size_t s : near) {
        if (l.node[s] == q.node) continue;  // the far point itself
        if (s < l.own_first || s >= l.own_last) return;  // a halo record is nearer: its owner answers
        const GridRecord& rec = g.record(s);
        const Vec3 at = g.position(rec);
        best[i] = {l.node[s], me, s, at.x, at.y, at.z, squared_norm(at - p),
                   l.weight[s]};
        return;
      }
    });
  }
  std::vector<Answer> out;
  for (std::size_t i = 0; i < queries.size(); ++i)
    if (best[i].node != FarNeighbour::kNone) out.push_back({i, best[i]});
  return out;
}

}  // namespace

std::unordered_map<std::uint64_t, FarNeighbour> far_neighbours(const RankLevel& l, std::span<const std::size_t> far,
                                                                std::span<const double> bound2) {
  const DiskGrid& g = *l.grid;
  const auto me = static_cast<std::uint64_t>(dist::ranks().rank);
  std::vector<FarQuery> mine;
  for (std::size_t i = 0; i < far.size(); ++i) {
    const Vec3 p = g.position(g.record(far[i]));
    mine.push_back({p.x, p.y, p.z, bound2[i], l.node[far[i]], me, i});
  }
  std::vector<FarQuery> queries;  // every rank's, in rank order
  for (const std::string& part : dist::all_gather(dist::bytes_of(mine))) dist::append_items(part, queries);
  // Each answer to the query's owner, which keeps the first by FarNeighbour::before.
  std::vector<std::string> out(static_cast<std::size_t>(dist::ranks().size));
  for (const Answer& a : answers_here(l, queries)) {
    const FarQuery& q = queries[a.slot];
    out[q.owner].append(reinterpret_cast<const char*>(&a), sizeof a);
  }
  std::vector<FarNeighbour> nearest(far.size());
  for (const std::string& in : dist::exchange(std::move(out))) {
    std::vector<Answer> answers;
    dist::append_items(in, answers);
    for (const Answer& a : answers) {
      FarNeighbour& n = nearest[queries[a.slot].slot];
      if (a.neighbour.before(n)) n = a.neighbour;
    }
  }
  std::vector<Resolved> resolved;
  for (std::size_t i = 0; i < far.size(); ++i) resolved.push_back({l.node[far[i]], nearest[i]});
  std::unordered_map<std::uint64_t, FarNeighbour> all;
  for (const std::string& part : dist::all_gather(dist::bytes_of(resolved))) {
    std::vector<Resolved> items;
    dist::append_items(part, items);
    for (const Resolved& r : items) all.emplace(r.node, r.neighbour);
  }
  return all;
}

}  // namespace crust::decimation
