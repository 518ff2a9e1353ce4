// Internal: the nearest neighbour of every record a rank owns on a decimation level, exact
// as in one process (distributed_decimation.cpp): found in the rank's records where its halo
// proves it, asked of every rank (far_neighbours.hpp) where it does not, and the partner's
// own nearest neighbour from the partner's owner for the mutual-pair test.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "decimate/far_neighbours.hpp"
#include "decimate/level_steps.hpp"
#include "decimate/rank_levels.hpp"

namespace crust::decimation {

inline constexpr std::uint64_t kNoNode = FarNeighbour::kNone;

/// The nearest other record of each owned record, their distances' sum, and the halo width
/// that makes every answer exact. A far record's (one the halo cannot prove) comes from all
/// ranks (far_neighbours), or the level is sent again with that width when there are many.
struct Nearest {
  std::vector<std::size_t> of;    // by owned record - own_first: the nearest record here
  std::vector<std::uint8_t> far;  // by owned record - own_first: 1 when `of` is not proven
  std::uint64_t far_count = 0;
  std::unordered_map<std::uint64_t, FarNeighbour> far_answers;  // every rank's far records', by node
  NeighbourDistanceSum sum;       // of the proven ones (and the far ones once answered)
  int needed_width = 0;

  bool is_far(const RankLevel& l, std::size_t r) const { return far[r - l.own_first] != 0; }
  /// The node nearest to owned record r (kNoNode: none).
  std::uint64_t nearest_node(const RankLevel& l, std::size_t r) const {
    if (is_far(l, r)) return far_answers.at(l.node[r]).node;
    const std::size_t s = of[r - l.own_first];
    return s == kNoNeighbour ? kNoNode : l.node[s];
  }
};

/// Every owned record's nearest record here, and which of them the halo cannot prove.
Nearest nearest_of_owned(const RankLevel& l, std::uint64_t level_size);

/// The far records' nearest neighbours from all ranks, their distances added to the sum.
/// Collective.
void answer_far(const RankLevel& l, Nearest& n);

/// The nearest neighbour (by node) of every halo record, from the records' owners.
std::unordered_map<std::uint64_t, std::uint64_t> halo_nearest(const RankLevel& l, const Nearest& n);

/// The nearest record of owned record r: here (`of`; a halo record is another rank's), or a
/// far record's answer from all ranks.
struct Partner {
  std::uint64_t node = kNoNode;
  bool owned = false;     // by this rank: `record` is its record here
  std::size_t record = 0;
  bool first = false;     // before r in the level's order
  Vec3 position;
  std::uint32_t weight = 0;
};

Partner partner_of(const RankLevel& l, const Nearest& n, std::size_t r);

}  // namespace crust::decimation
