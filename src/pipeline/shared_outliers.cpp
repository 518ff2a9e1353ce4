// The local outliers' candidates over the ranks of a shared job (run_stages.hpp): the pass
// over every cell (the per-cell distance bound of every record, preprocess/neighbour_distance)
// runs on every rank over its part of the input grid; a cell is never cut between ranks and
// the parts hold the grid's records in its order, so each rank's bounds are those of its
// records in the whole grid. Rank 0 takes the candidates rank by rank (the parts are the
// grid's records in rank order) and evaluates them on its whole grid, as in one process.
#include <array>
#include <chrono>
#include <string_view>
#include <vector>

#include "crust/dist/collectives.hpp"
#include "crust/util/clock.hpp"
#include "crust/util/memory.hpp"
#include "pipeline/run_stages.hpp"
#include "preprocess/neighbour_distance.hpp"

namespace crust {

std::vector<std::size_t> outlier_candidates_on_ranks(const GridPart& part, std::size_t k, double floor,
                                                     std::vector<RankFigures>* figures) {
  const dist::CollectivePhase phase;  // an exception on one rank leaves the others in a collective
  const auto t0 = std::chrono::steady_clock::now();
  const PrivateMemorySampler memory(20);
  const std::uint64_t sent_before = dist::bytes_sent();
  std::array<double, 2> asked{static_cast<double>(k), floor};  // rank 0's
  dist::broadcast_value(asked);
  std::vector<std::uint64_t> mine;
  for (const std::size_t r : neighbourhood::bounded_above(part.grid, static_cast<std::size_t>(asked[0]), asked[1]))
    mine.push_back(part.first + r);
  std::vector<std::uint64_t> all;
  dist::stream_to_root(dist::bytes_of(mine), [&](int, std::string_view bytes) { dist::append_items(bytes, all); });
  const RankFigures f{part.grid.size(), seconds_since(t0),
                      memory.peak(), dist::bytes_sent() - sent_before};
  const std::vector<RankFigures> every = dist::gather_values_to_root(f);
  if (figures) *figures = every;
  return {all.begin(), all.end()};
}

}  // namespace crust
