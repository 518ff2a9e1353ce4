// A job's inputs over the ranks of an MPI job (`mpirun -n K crust run JOB.toml`): which rank
// reconstructs which input, and every rank's rows gathered on rank 0 for the summary and the
// reports. In one process every input is rank 0's and nothing is sent.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "crust/pipeline/html_report.hpp"
#include "crust/pipeline/job.hpp"

namespace crust::detail {

/// An item all ranks share: rank 0 runs it, every rank takes part in its decimation.
constexpr int kEveryRank = -1;

/// The rank of each item. On more than one rank, an input of about more than `shared_above`
/// points (estimated_point_count: more than one rank's in-memory stages take, so it will be
/// decimated) is kEveryRank's. The others go the biggest first, each to the rank with the
/// fewest input bytes so far (ties to the lowest rank), so that every rank gets about the
/// same work and the choice is the same on every rank.
std::vector<int> item_ranks(const std::vector<JobItem>& items, int ranks, std::uint64_t shared_above);

/// What this rank did: its rows with their item numbers, and its own figures.
struct RankPart {
  std::vector<std::pair<std::size_t, RunItemRecord>> rows;
  RankRecord figures;
};

/// Every rank's part on rank 0: the rows in item order and the ranks' figures in rank order.
/// The other ranks get nothing. Collective: every rank calls it.
std::pair<std::vector<RunItemRecord>, std::vector<RankRecord>> gather_parts(const RankPart& mine);

}  // namespace crust::detail
