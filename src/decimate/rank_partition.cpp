#include "decimate/rank_partition.hpp"

#include <bit>
#include <limits>

#include "crust/util/morton.hpp"

namespace crust::decimation {

CodeHistogram::CodeHistogram(const GridGeometry& geometry) {
  const int longest = *std::max_element(geometry.dims.begin(), geometry.dims.end());
  const int bits = 3 * std::bit_width(static_cast<unsigned>(std::max(longest - 1, 1)));
  shift_ = std::max(0, bits - 16);
  count_.assign((std::size_t{1} << (bits - shift_)) + 1, 0);
}

RankCuts CodeHistogram::cuts(int ranks) {
  dist::sum_over_ranks(count_);
  std::uint64_t total = 0;
  for (const std::uint64_t c : count_) total += c;
  RankCuts c;
  c.cuts.assign(static_cast<std::size_t>(ranks) + 1, std::numeric_limits<std::uint64_t>::max());
  c.cuts[0] = 0;
  std::uint64_t seen = 0;
  int next = 1;  // the rank whose range starts next
  for (std::size_t b = 0; b < count_.size() && next < ranks; ++b) {
    // A range starts at the first bucket whose points lie beyond its share.
    while (next < ranks && seen >= total * static_cast<std::uint64_t>(next) / static_cast<std::uint64_t>(ranks) &&
           seen > 0) {
      c.cuts[static_cast<std::size_t>(next++)] = static_cast<std::uint64_t>(b) << shift_;
    }
    seen += count_[b];
  }
  for (int r = next; r < ranks; ++r) c.cuts[static_cast<std::size_t>(r)] = std::numeric_limits<std::uint64_t>::max();
  return c;
}

namespace {

/// Halos up to this width are found cell by cell ((2w + 1)^3 cells); wider ones, which only an
/// isolated point far from the others needs, take every rank between the block's corner codes.
constexpr int kEnumeratedWidth = 2;

}  // namespace

void destinations(const GridGeometry& geometry, const RankCuts& cuts, const std::array<int, 3>& cell, int width,
                  std::vector<int>& out) {
  out.clear();
  const auto code = [](int x, int y, int z) {
    return morton_code(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), static_cast<std::uint32_t>(z));
  };
  const int owner = cuts.owner(code(cell[0], cell[1], cell[2]));
  out.push_back(owner);
  if (width <= 0 || cuts.cuts.size() <= 2) return;
  std::array<int, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(0, cell[a] - width);
    hi[a] = std::min(geometry.dims[a] - 1, cell[a] + width);
  }
  // Morton order grows along every axis: the block's codes lie between its corners' codes.
  const int first = cuts.owner(code(lo[0], lo[1], lo[2])), last = cuts.owner(code(hi[0], hi[1], hi[2]));
  if (first == owner && last == owner) return;
  if (width > kEnumeratedWidth) {  // a widened halo: every rank owning codes between the corners' (a superset)
    for (int r = first; r <= last; ++r)
      if (r != owner) out.push_back(r);
    return;
  }
  for (int x = lo[0]; x <= hi[0]; ++x)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int z = lo[2]; z <= hi[2]; ++z) {
        const int r = cuts.owner(code(x, y, z));
        if (std::find(out.begin(), out.end(), r) == out.end()) out.push_back(r);
      }
}

}  // namespace crust::decimation
