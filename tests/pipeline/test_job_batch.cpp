// Batch behaviour of `crust run`: glob inputs, skip up-to-date outputs, --force, summary,
// clean interruption.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "crust/io/mesh_io.hpp"
#include "support/cli.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

struct Batch {
  test::TempDir dir{"batch"};
  Batch() {
    test::write_xyz(dir / "scan_a.xyz", test::sphere_uniform(700, 1.0, {}, 3));
    test::write_xyz(dir / "scan_b.xyz", test::sphere_uniform(800, 1.0, {}, 4));
    test::write_xyz(dir / "other.xyz", test::sphere_uniform(900, 1.0, {}, 5));
    test::write_text(dir / "job.toml", "inputs = \"scan_*.xyz\"\noutput = \"out/{stem}.off\"\n[run]\nthreads = 1\n");
  }
};

TEST(CliBatch, GlobPatternsPickTheMatchingFilesOnly) {
  Batch b;
  const auto r = test::run_cli({"run", (b.dir / "job.toml").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::dir_entries(b.dir / "out"), (std::vector<std::string>{"crust-run.json", "report.html", "scan_a.off", "scan_b.off"}));
  EXPECT_EQ(read_mesh(b.dir / "out/scan_b.off").vertices.size(), 800u);
  EXPECT_TRUE(has(r.err, "triangles")) << "summary table";
  EXPECT_TRUE(has(r.err, "scan_a.xyz")) << r.err;
}

TEST(CliBatch, UpToDateOutputsAreSkippedUnlessForced) {
  Batch b;
  ASSERT_EQ(test::run_cli({"run", (b.dir / "job.toml").string()}).status, 0);
  const auto before = fs::last_write_time(b.dir / "out/scan_a.off");
  const auto again = test::run_cli({"run", (b.dir / "job.toml").string()});
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_TRUE(has(again.err, "skipped")) << again.err;
  EXPECT_EQ(fs::last_write_time(b.dir / "out/scan_a.off"), before);
  // A newer input is redone; --force redoes everything.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  test::write_xyz(b.dir / "scan_a.xyz", test::sphere_uniform(750, 1.0, {}, 6));
  ASSERT_EQ(test::run_cli({"run", (b.dir / "job.toml").string()}).status, 0);
  EXPECT_EQ(read_mesh(b.dir / "out/scan_a.off").vertices.size(), 750u);
  const auto forced_before = fs::last_write_time(b.dir / "out/scan_b.off");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(test::run_cli({"run", (b.dir / "job.toml").string(), "--force"}).status, 0);
  EXPECT_GT(fs::last_write_time(b.dir / "out/scan_b.off"), forced_before);
}

TEST(CliBatch, ACorruptInputFailsAloneAndTheRestFinish) {
  Batch b;
  test::write_text(b.dir / "scan_c.xyz", "1 2 3\n4 5 six\n");  // matches the pattern, corrupt
  const auto r = test::run_cli({"run", (b.dir / "job.toml").string()});
  EXPECT_EQ(r.status, 1) << "a failure makes the batch exit non-zero";
  EXPECT_TRUE(has(r.err, "scan_c.xyz")) << r.err;
  EXPECT_TRUE(has(r.err, "FAILED")) << "the summary table lists it";
  EXPECT_EQ(test::dir_entries(b.dir / "out"), (std::vector<std::string>{"crust-run.json", "report.html", "scan_a.off", "scan_b.off"}));
  // A re-run skips the finished ones and fails the corrupt one again.
  const auto again = test::run_cli({"run", (b.dir / "job.toml").string()});
  EXPECT_EQ(again.status, 1);
  EXPECT_TRUE(has(again.err, "skipped")) << again.err;
}

TEST(CliBatch, APatternMatchingNothingIsAnError) {
  Batch b;
  test::write_text(b.dir / "none.toml", "inputs = \"missing_*.ply\"\noutput = \"out/{stem}.ply\"\n");
  const auto r = test::run_cli({"run", (b.dir / "none.toml").string()});
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(has(r.err, "no file matches")) << r.err;
}

TEST(CliInterrupt, CtrlCStopsCleanlyWithoutOutput) {
  test::TempDir dir("interrupt");
  test::write_xyz(dir / "big.xyz", test::sphere_uniform(800000, 1.0, {}, 8));  // runs ~6 s here
  const int pid = test::start_cli({"-q", "reconstruct", (dir / "big.xyz").string(), (dir / "big.ply").string()});
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(pid, SIGINT);
  EXPECT_EQ(test::wait_cli(pid), 128 + SIGINT);
  EXPECT_EQ(test::dir_entries(dir.path()), (std::vector<std::string>{"big.xyz"})) << "no output, no temporary";
}

}  // namespace
}  // namespace crust

namespace crust {
namespace {

TEST(CliDemo, TheDemoJobWritesADracoMeshThatInspectReadsBack) {
  const auto bunny = test::cgal_data_file("data/meshes/bunny00.off");
  if (!bunny) GTEST_SKIP() << "libcgal-demo data not installed";
  test::TempDir dir("demo");
  const auto r = test::run_cli({"run", std::string(CRUST_SOURCE_DIR) + "/configs/demo.toml", "--set",
                                "inputs=" + bunny->string(), "--set", "output=" + (dir / "{stem}.drc").string(),
                                "--set", "report=" + (dir / "{stem}.json").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "manifold_extraction")) << "the stage table closes each input";
  const auto inspected = test::run_cli({"inspect", (dir / "bunny00.drc").string(), "--json"});
  ASSERT_EQ(inspected.status, 0) << inspected.err;
  EXPECT_TRUE(has(inspected.out, "\"faces\": 75408")) << inspected.out;
  EXPECT_TRUE(has(inspected.out, "\"boundary_loops\": 0")) << inspected.out;
  EXPECT_TRUE(has(test::read_text(dir / "bunny00.json"), "\"inspection\"")) << "the report carries the inspection";
}

}  // namespace
}  // namespace crust
