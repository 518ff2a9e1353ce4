// Internal: a level's points over the ranks of an MPI job (distributed_decimation.cpp). Each
// rank owns a contiguous range of the level grid's cells in Morton order, balanced by point
// count; a point also goes, as halo, to every other rank that owns a cell within `width`
// cells of its own, so that a rank answers the nearest-neighbour queries of its points
// within `width` cells exactly as the whole grid would.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "crust/grid/disk_grid.hpp"
#include "io/positioned_file.hpp"

namespace crust::decimation {

/// Rank r owns the cells whose Morton code is in [cuts[r], cuts[r + 1]).
struct RankCuts {
  std::vector<std::uint64_t> cuts;
  int owner(std::uint64_t code) const {
    return static_cast<int>(std::upper_bound(cuts.begin() + 1, cuts.end() - 1, code) - cuts.begin()) - 1;
  }
};

/// Points per coarse Morton range (at most 2^16 ranges: the top bits of the cell codes of
/// `geometry`), added up over the ranks, cut into `ranks` runs of about equal counts.
class CodeHistogram {
 public:
  explicit CodeHistogram(const GridGeometry& geometry);
  void add(std::uint64_t code) { ++count_[code >> shift_]; }
  /// Collective: every rank calls it with its own points added.
  RankCuts cuts(int ranks);

 private:
  int shift_ = 0;
  std::vector<std::uint64_t> count_;
};

/// The ranks that get a point of cell `cell`: its owner first, then every other rank owning
/// a cell within `width` cells (Chebyshev) of it; beyond a width of 2, every rank owning a
/// code between the block's corner codes (a superset: extra halo records change no answer).
void destinations(const GridGeometry& geometry, const RankCuts& cuts, const std::array<int, 3>& cell, int width,
                  std::vector<int>& out);

/// Sends this rank's `count` items to the ranks `route(i, out)` names (the item is `item(i)`),
/// in rounds of at most `per_round` items per rank, and writes what arrives to `file`, every
/// sender's items in its order, the senders in rank order: the items of a level file that
/// every rank wrote in global order arrive in global order. Returns the items received.
/// Collective.
template <class T>
std::uint64_t route_items(std::uint64_t count, std::uint64_t per_round, const std::function<T(std::uint64_t)>& item,
                          const std::function<void(std::uint64_t, std::vector<int>&)>& route,
                          const io::PositionedFile& file) {
  const auto k = static_cast<std::size_t>(dist::ranks().size);
  std::vector<int> to;
  std::vector<std::uint64_t> sent(k, 0);
  for (std::uint64_t i = 0; i < count; ++i) {
    route(i, to);
    for (const int r : to) ++sent[static_cast<std::size_t>(r)];
  }
  std::vector<std::string> counts(k, std::string(sizeof(std::uint64_t), '\0'));
  for (std::size_t r = 0; r < k; ++r) std::memcpy(counts[r].data(), &sent[r], sizeof(std::uint64_t));
  counts = dist::exchange(std::move(counts));
  std::vector<std::uint64_t> at(k + 1, 0);  // where each sender's items go
  for (std::size_t r = 0; r < k; ++r) {
    std::uint64_t n = 0;
    std::memcpy(&n, counts[r].data(), sizeof n);
    at[r + 1] = at[r] + n;
  }
  const std::uint64_t received = at[k];
  const std::uint64_t rounds = dist::max_over_ranks((count + per_round - 1) / per_round);
  std::vector<std::string> out(k);
  for (std::uint64_t round = 0, i = 0; round < rounds; ++round) {
    for (std::string& o : out) o.clear();
    for (const std::uint64_t end = std::min(count, i + per_round); i < end; ++i) {
      const T t = item(i);
      route(i, to);
      for (const int r : to) out[static_cast<std::size_t>(r)].append(reinterpret_cast<const char*>(&t), sizeof t);
    }
    const std::vector<std::string> in = dist::exchange(out);
    for (std::size_t r = 0; r < k; ++r) {
      file.write_at(in[r].data(), in[r].size(), at[r] * sizeof(T));
      at[r] += in[r].size() / sizeof(T);
    }
  }
  return received;
}

}  // namespace crust::decimation
