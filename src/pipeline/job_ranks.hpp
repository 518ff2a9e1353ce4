// A job's inputs over the ranks of an MPI job (`mpirun -n K crust run JOB.toml`): which rank
// reconstructs which input, and every rank's rows gathered on rank 0 for the summary and the
// reports. In one process every input is rank 0's and nothing is sent.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "crust/pipeline/html_report.hpp"
#include "crust/pipeline/job.hpp"

namespace crust::detail {

/// The rank of each item: the biggest inputs first, each to the rank with the fewest input
/// bytes so far (ties to the lowest rank), so that every rank gets about the same work and
/// the choice is the same on every rank.
std::vector<int> item_ranks(const std::vector<JobItem>& items, int ranks);

/// What this rank did: its rows with their item numbers, and its own figures.
struct RankPart {
  std::vector<std::pair<std::size_t, RunItemRecord>> rows;
  RankRecord figures;
};

/// Every rank's part on rank 0: the rows in item order and the ranks' figures in rank order.
/// The other ranks get nothing. Collective: every rank calls it.
std::pair<std::vector<RunItemRecord>, std::vector<RankRecord>> gather_parts(const RankPart& mine);

}  // namespace crust::detail
