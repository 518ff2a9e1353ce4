// Internal: the nearest neighbours a rank's halo cannot prove (distributed_decimation.cpp).
// A point farther from its nearest local record than the halo reaches (a stray point, a
// sparse patch) asks every rank instead of widening every rank's halo: the few such queries
// go to all ranks, each answers with its nearest owned record, the query's owner keeps the
// nearest (ties in the level's order, as DiskGrid::knn breaks them in one process), and every
// rank learns every answer (a far point's partner is far too: both need them).
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <unordered_map>

#include "decimate/rank_levels.hpp"

namespace crust::decimation {

/// A far point's nearest other record in the whole level, as its owner has it.
struct FarNeighbour {
  static constexpr std::uint64_t kNone = ~std::uint64_t{0};
  std::uint64_t node = kNone;           // the neighbour's merge-graph node; kNone: there is none
  std::uint64_t rank = 0, record = 0;   // its owner and its record there: its place in the level's order
  double x = 0, y = 0, z = 0;           // its absolute position (DiskGrid::position)
  double d2 = std::numeric_limits<double>::infinity();  // as DiskGrid::knn measures it
  std::uint64_t weight = 0;             // the original points it stands for
  Vec3 position() const { return {x, y, z}; }
  /// Before `o`: nearer, or as near and earlier in the level's order.
  bool before(const FarNeighbour& o) const {
    if (d2 != o.d2) return d2 < o.d2;
    return rank != o.rank ? rank < o.rank : record < o.record;
  }
};

/// The whole level's nearest other record of each owned record in `far` (record numbers of
/// this rank), `bound2[i]` the squared distance of far[i]'s nearest local record (infinity
/// for none): no rank farther than that answers. Returns every rank's far points' answers, by
/// the far point's node. Collective.
std::unordered_map<std::uint64_t, FarNeighbour> far_neighbours(const RankLevel& l, std::span<const std::size_t> far,
                                                                std::span<const double> bound2);

}  // namespace crust::decimation
