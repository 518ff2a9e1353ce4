// Which rank of an MPI job runs which input of a job (job_ranks.hpp): the biggest first,
// each to the least loaded rank; the same answer on every rank.
#include <gtest/gtest.h>

#include <numeric>

#include "pipeline/job_ranks.hpp"
#include "support/cli.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

constexpr std::uint64_t kNoSharing = ~std::uint64_t{0};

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
  const auto owners = detail::item_ranks(items_of_sizes(dir, {5, 1, 9}), 1, kNoSharing);
  EXPECT_EQ(owners, (std::vector<int>{0, 0, 0}));
}

TEST(JobRanks, TheBiggestInputsGoFirstEachToTheLeastLoadedRank) {
  const test::TempDir dir("job-ranks");
  const std::vector<std::size_t> sizes{100, 900, 300, 800, 200, 700};
  const auto owners = detail::item_ranks(items_of_sizes(dir, sizes), 2, kNoSharing);
  // 900 -> 0, 800 -> 1, 700 -> 1 (800 < 900), 300 -> 0, 200 -> 0 (1200 < 1500), 100 -> 0 (1400 < 1500).
  EXPECT_EQ(owners, (std::vector<int>{0, 0, 0, 1, 0, 1}));
  const auto load = loads(owners, sizes, 2);
  EXPECT_EQ(load[0] + load[1], 3000u);
  EXPECT_EQ(load[0], load[1]) << "1500 bytes each";
}

TEST(JobRanks, MoreRanksThanInputsLeavesTheRestIdleAndEmptyInputsStillSpread) {
  const test::TempDir dir("job-ranks");
  const auto owners = detail::item_ranks(items_of_sizes(dir, {0, 0, 0}), 5, kNoSharing);
  EXPECT_EQ(owners, (std::vector<int>{0, 1, 2}));
  // A missing input counts as empty (it fails on whichever rank takes it).
  std::vector<JobItem> items = items_of_sizes(dir, {10});
  items.push_back({dir / "missing.xyz", dir / "m.ply", {}});
  EXPECT_EQ(detail::item_ranks(items, 2, kNoSharing), (std::vector<int>{0, 1}));
}

TEST(JobRanks, InputsOfMorePointsThanOneRankTakesAreSharedByAllRanks) {
  const test::TempDir dir("job-ranks");
  // Inputs of 10, 400, 60 and 300 lines: above 100 points two are shared, the others spread.
  std::vector<JobItem> items;
  for (const std::size_t lines : {10, 400, 60, 300}) {
    std::string text;
    for (std::size_t i = 0; i < lines; ++i) text += "1 2 3\n";
    const auto path = dir / ("in" + std::to_string(lines) + ".xyz");
    test::write_text(path, text);
    items.push_back({path, dir / ("out" + std::to_string(lines) + ".ply"), {}});
  }
  EXPECT_EQ(detail::item_ranks(items, 2, 100), (std::vector<int>{1, detail::kEveryRank, 0, detail::kEveryRank}));
  EXPECT_EQ(detail::item_ranks(items, 2, 1000), (std::vector<int>{1, 0, 1, 1})) << "none shared: 400 | 300 + 60 + 10";
  EXPECT_EQ(detail::item_ranks(items, 1, 100), (std::vector<int>{0, 0, 0, 0})) << "one process shares nothing";
}

TEST(JobRanks, RowsGoToRankZeroWholeAndInItemOrder) {
  // In one process the gather is local, but each row still goes through the JSON the ranks
  // send: every field must come back as it was.
  RunItemRecord a;
  a.input = "/data/a.ply", a.output = "/out/a.drc", a.status = "ok", a.points = 1234567, a.triangles = 2469000;
  a.seconds = 12.5, a.peak_rss_bytes = 3.5e9, a.output_bytes = 4096, a.stages_reused = {"grid", "outliers"};
  a.report_json = R"({"input": "/data/a.ply", "stages": [{"name": "grid", "seconds": 0.25}]})";
  a.rank = 0;
  RunItemRecord b;
  b.input = "/data/b \"odd\" name.xyz", b.status = "FAILED", b.error = "/data/b.xyz: line 2: not a number";
  detail::RankPart part;
  part.rows = {{7, a}, {2, b}};
  part.figures = {0, "node-1", 2, 1234567, 20.0, 4e9, 0};
  const auto [rows, ranks] = detail::gather_parts(part);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].input, b.input) << "item 2 before item 7";
  EXPECT_EQ(rows[0].status, "FAILED");
  EXPECT_EQ(rows[0].error, b.error);
  EXPECT_TRUE(rows[0].report_json.empty());
  const RunItemRecord& back = rows[1];
  EXPECT_EQ(back.input, a.input);
  EXPECT_EQ(back.output, a.output);
  EXPECT_EQ(back.points, a.points);
  EXPECT_EQ(back.triangles, a.triangles);
  EXPECT_EQ(back.seconds, a.seconds);
  EXPECT_EQ(back.peak_rss_bytes, a.peak_rss_bytes);
  EXPECT_EQ(back.output_bytes, a.output_bytes);
  EXPECT_EQ(back.stages_reused, a.stages_reused);
  EXPECT_NE(back.report_json.find("\"seconds\":0.25"), std::string::npos) << back.report_json;
  ASSERT_EQ(ranks.size(), 1u);
  EXPECT_EQ(ranks[0].host, "node-1");
  EXPECT_EQ(ranks[0].items, 2);
  EXPECT_EQ(ranks[0].bytes_sent, 0) << "rank 0 sends nothing";
}

}  // namespace
}  // namespace crust
