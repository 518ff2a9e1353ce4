// Which rank of an MPI job runs which input of a job (job_ranks.hpp): the biggest first,
// each to the least loaded rank; the same answer on every rank.
#include <gtest/gtest.h>

#include <numeric>

#include "pipeline/job_ranks.hpp"
#include "support/cli.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

std::vector<JobItem> items_of_sizes(const test::TempDir& dir, const std::vector<std::size_t>& sizes) {
  std::vector<JobItem> items;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    const auto path = dir / ("in" + std::to_string(i) + ".xyz");
    test::write_text(path, std::string(sizes[i], 'x'));
    items.push_back({path, dir / ("out" + std::to_string(i) + ".ply"), {}});
  }
  return items;
}

std::vector<std::size_t> loads(const std::vector<int>& owners, const std::vector<std::size_t>& sizes, int ranks) {
  std::vector<std::size_t> load(static_cast<std::size_t>(ranks), 0);
  for (std::size_t i = 0; i < owners.size(); ++i) load.at(static_cast<std::size_t>(owners[i])) += sizes[i];
  return load;
}

TEST(JobRanks, OneRankRunsEverything) {
  const test::TempDir dir("job-ranks");
  const auto owners = detail::item_ranks(items_of_sizes(dir, {5, 1, 9}), 1);
  EXPECT_EQ(owners, (std::vector<int>{0, 0, 0}));
}

TEST(JobRanks, TheBiggestInputsGoFirstEachToTheLeastLoadedRank) {
  const test::TempDir dir("job-ranks");
  const std::vector<std::size_t> sizes{100, 900, 300, 800, 200, 700};
  const auto owners = detail::item_ranks(items_of_sizes(dir, sizes), 2);
  // 900 -> 0, 800 -> 1, 700 -> 1 (800 < 900), 300 -> 0, 200 -> 0 (1200 < 1500), 100 -> 0 (1400 < 1500).
  EXPECT_EQ(owners, (std::vector<int>{0, 0, 0, 1, 0, 1}));
  const auto load = loads(owners, sizes, 2);
  EXPECT_EQ(load[0] + load[1], 3000u);
  EXPECT_EQ(load[0], load[1]) << "1500 bytes each";
}

TEST(JobRanks, MoreRanksThanInputsLeavesTheRestIdleAndEmptyInputsStillSpread) {
  const test::TempDir dir("job-ranks");
  const auto owners = detail::item_ranks(items_of_sizes(dir, {0, 0, 0}), 5);
  EXPECT_EQ(owners, (std::vector<int>{0, 1, 2}));
  // A missing input counts as empty (it fails on whichever rank takes it).
  std::vector<JobItem> items = items_of_sizes(dir, {10});
  items.push_back({dir / "missing.xyz", dir / "m.ply", {}});
  EXPECT_EQ(detail::item_ranks(items, 2), (std::vector<int>{0, 1}));
}

}  // namespace
}  // namespace crust
