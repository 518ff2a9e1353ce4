// The work directory of reconstruct/run: next to the output by default, removed at the end
// (also after a failure) unless kept (tests/job/test_data_safety.cpp: locks, stale and foreign ones).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "crust/grid/disk_grid.hpp"
#include "support/cli.hpp"
#include "support/cli_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;
using Names = std::vector<std::string>;

TEST(WorkDirectory, DefaultOneBesideTheOutputIsRemovedAtTheEnd) {
  test::TempDir dir("workdir_default");
  test::write_xyz(dir / "s.xyz", test::sphere_uniform(3000, 1.0, {}, 1));
  fs::create_directories(dir / "out");
  const auto r = test::run_cli({"reconstruct", (dir / "s.xyz").string(), (dir / "out/s.ply").string(), "-q"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::dir_entries(dir / "out"), Names{"s.ply"});
}

TEST(WorkDirectory, KeepWorkdirLeavesTheGridWhichOpensAgain) {
  test::TempDir dir("workdir_keep");
  test::write_xyz(dir / "s.xyz", test::sphere_uniform(3000, 1.0, {}, 2));
  const auto r = test::run_cli({"reconstruct", (dir / "s.xyz").string(), (dir / "s.ply").string(), "-q",
                                "--keep-workdir"});
  ASSERT_EQ(r.status, 0) << r.err;
  // the grid, the reduced mesh and the steps' manifests (resume.hpp): a kept directory resumes
  EXPECT_EQ(test::dir_entries(dir / "s.crust-work"), (Names{"cells.vdb", "crust.lock", "mesh.bin", "points.bin", "stages"}));
  EXPECT_EQ(test::dir_entries(dir / "s.crust-work" / "stages"), (Names{"denoise.json", "grid.json", "outliers.json", "reconstruct.json"}));
  const DiskGrid g = DiskGrid::open(dir / "s.crust-work");
  EXPECT_EQ(g.size(), 3000u);
  const auto again = test::run_cli({"reconstruct", (dir / "s.xyz").string(), (dir / "s.ply").string(), "--resume"});
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_TRUE(test::has(again.err, "resume: step reconstruct taken from")) << again.err;
}

TEST(WorkDirectory, AFailedRunRemovesItToo) {
  test::TempDir dir("workdir_fail");
  // Collinear points: the Delaunay stage fails after the grid was built.
  std::vector<Vec3> line;
  for (int i = 0; i < 50; ++i) line.push_back({i * 0.1, i * 0.2, -i * 0.05});
  test::write_xyz(dir / "line.xyz", line);
  const auto r = test::run_cli({"reconstruct", (dir / "line.xyz").string(), (dir / "line.ply").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("line.xyz"), std::string::npos) << r.err;
  EXPECT_EQ(test::dir_entries(dir.path()), Names{"line.xyz"});
}

TEST(WorkDirectory, JobWithSeveralInputsUsesOneSubdirectoryEach) {
  test::TempDir dir("workdir_job");
  test::write_xyz(dir / "a.xyz", test::sphere_uniform(2000, 1.0, {}, 4));
  test::write_xyz(dir / "b.xyz", test::sphere_uniform(2500, 1.0, {}, 5));
  test::write_text(dir / "job.toml",
                   "inputs = [\"a.xyz\", \"b.xyz\"]\noutput = \"out/{stem}.ply\"\n"
                   "[run]\nworkdir = \"work\"\nkeep_workdir = true\n");
  const auto r = test::run_cli({"run", (dir / "job.toml").string(), "-q"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::dir_entries(dir / "work"), (Names{"a.crust-work", "b.crust-work"}));
  EXPECT_EQ(DiskGrid::open(dir / "work/b.crust-work").size(), 2500u);
}

TEST(CliGrid, KnnBenchmarkReportsQueriesAndTheMeanNeighbourDistance) {
  test::TempDir dir("cligrid_knn");
  test::write_xyz(dir / "s.xyz", test::sphere_uniform(20000, 1.0, {}, 6));
  const auto r = test::run_cli({"grid", (dir / "s.xyz").string(), "--workdir", (dir / "w").string(), "--knn", "20",
                                "--report", (dir / "g.json").string(), "--set", "grid.memory_budget=\"1MiB\""});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string report = test::read_text(dir / "g.json");
  EXPECT_NE(report.find("\"name\": \"knn\""), std::string::npos) << report;
  // 20 neighbours of a uniform sample of the unit sphere lie within about sqrt(20 / N) * 2.
  const auto at = report.find("\"mean_kth_distance\": ");
  ASSERT_NE(at, std::string::npos) << report;
  const double mean = std::stod(report.substr(at + 21));
  const double spacing = std::sqrt(4 * M_PI / 20000);
  EXPECT_GT(mean, 1.5 * spacing);
  EXPECT_LT(mean, 4.0 * spacing);
  const auto bricks = report.find("\"bricks\": ");
  ASSERT_NE(bricks, std::string::npos);
  EXPECT_GT(std::stod(report.substr(bricks + 10)), 4.0) << "a 1 MiB budget splits the grid";
}

}  // namespace
}  // namespace crust
