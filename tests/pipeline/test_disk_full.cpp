// A full disk at every stage: the real binary runs with a limit on the size of every file it
// writes (prlimit --fsize, SIGXFSZ ignored, so a write past it fails with EFBIG as one past a
// full disk fails with ENOSPC). Limits from a few KiB up to what the run needs make it fail in
// the grid, in the decimation's levels, in the checkpoints and in the output: every failure
// exits 1 with an error naming the file, leaves no output, no temporary and no work directory,
// and the input keeps its bytes.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "support/cli.hpp"
#include "support/cli_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;
using test::has;

/// `crust ARGS` with every file it writes limited to `bytes`.
test::CliResult run_with_file_limit(std::uint64_t bytes, const std::vector<std::string>& args) {
  std::string command = "trap '' XFSZ; exec prlimit --fsize=" + std::to_string(bytes) + " \"$0\" \"$@\"";
  std::vector<std::string> sh_args = {"-c", command, CRUST_CLI_PATH};
  sh_args.insert(sh_args.end(), args.begin(), args.end());
  return test::run_program("/bin/sh", sh_args);
}

/// What the error says failed: the kind of file that could not be written.
std::string failed_write(const std::string& log) {
  if (has(log, "cannot write the grid")) return "grid";
  if (has(log, "level.tmp") || has(log, "merges.bin") || has(log, "nodes.bin") || has(log, "/level-")) return "decimation";
  if (has(log, "staged_") || has(log, "replay-state")) return "replay";
  if (has(log, "/tileset")) return "tiles";
  if (has(log, "checkpoint") || has(log, "manifest")) return "checkpoint";
  if (has(log, "/pre-")) return "preprocessing";
  if (has(log, "out.ply: writing failed")) return "output";
  return "other: " + log;
}

/// Runs `args` (on `input` in `dir`) with every file limited to sizes from `from` up by 12.5%
/// until the run succeeds, each after `before`; checks each failure; returns the kinds of file
/// that failed.
std::set<std::string> fail_at_every_limit(const test::TempDir& dir, const fs::path& input, const fs::path& output,
                                          const std::vector<std::string>& args,
                                          const std::function<void()>& before = {}, std::uint64_t from = 64 << 10) {
  const std::string bytes = test::read_text(input);
  std::set<std::string> failed_in;
  bool finished = false;
  for (std::uint64_t limit = from; limit < (64u << 20) && !finished; limit = limit * 9 / 8) {
    if (before) before();
    const auto r = run_with_file_limit(limit, args);
    if (r.status == 0) {
      finished = true;
      EXPECT_TRUE(fs::exists(output)) << limit;
      continue;
    }
    EXPECT_EQ(r.status, 1) << "limit " << limit << "\n" << r.err;
    EXPECT_TRUE(has(r.err, "File too large")) << "the error says why\n" << r.err;
    EXPECT_TRUE(has(r.err, dir.path().string())) << "and names the file\n" << r.err;
    failed_in.insert(failed_write(r.err));
    EXPECT_EQ(test::dir_entries(dir.path()), std::vector<std::string>{input.filename().string()})
        << "limit " << limit << ": no output, temporary or work directory left\n" << r.err;
    EXPECT_EQ(test::read_text(input), bytes) << "the input keeps its bytes";
  }
  EXPECT_TRUE(finished) << "the run succeeds once every file fits";
  std::string seen;
  for (const std::string& stage : failed_in) seen += " " + stage;
  std::printf("writes that failed:%s\n", seen.c_str());
  for (const std::string& stage : failed_in) EXPECT_EQ(stage.rfind("other", 0), std::string::npos) << stage;
  return failed_in;
}

TEST(DiskFull, AWriteFailingAtEveryStageFailsCleanlyAndLosesNothing) {
  if (!fs::exists("/usr/bin/prlimit")) GTEST_SKIP() << "prlimit (util-linux) not installed";
  const auto bunny = test::cgal_data_file("data/meshes/bunny00.off");
  if (!bunny) GTEST_SKIP() << "CGAL's example data (libcgal-demo) not installed";
  const test::TempDir dir("disk-full");
  // CGAL's bunny (37,706 points): its first decimation level's file is larger than its grid's
  const fs::path input = dir / "scan.off", output = dir / "out.ply";
  fs::copy_file(*bunny, input);
  const std::set<std::string> failed_in = fail_at_every_limit(
      dir, input, output, {"reconstruct", input.string(), output.string(), "-q", "--set", "decimate.target_points=20000"});
  for (const char* stage : {"grid", "decimation", "output"})
    EXPECT_TRUE(failed_in.contains(stage)) << "no limit made the " << stage << " fail";
}

TEST(DiskFull, AWriteFailingInTheStreamedReplayOrTheTilesFailsCleanlyAndLosesNothing) {
  if (!fs::exists("/usr/bin/prlimit")) GTEST_SKIP() << "prlimit (util-linux) not installed";
  const test::TempDir dir("disk-full-streamed");
  // 60,000 points decimated to 8,000, replayed in regions of 10,000 into a tileset of 30
  // tiles. The earlier steps' files are larger than the replay's: each limited run resumes a
  // run killed after the replay's first region, so that what it writes is the replay's state
  // and staged files, the tiles, the manifests and the output.
  const fs::path input = dir / "sphere.xyz", output = dir / "out.drc";
  test::write_xyz(input, test::sphere_uniform(60000, 1.0, {0.5, -0.25, 2.0}, 8));
  const std::vector<std::string> args = {"reconstruct", input.string(), output.string(), "-q", "--set",
                                         "decimate.target_points=8000", "--set", "decimate.stream_replay=on", "--set",
                                         "grid.memory_budget=1MiB", "--set", "output.tiles=true", "--set",
                                         "output.tile_max_faces=4000"};
  std::vector<std::string> resume = args;
  resume.push_back("--resume");
  // Killed after the replay's first region: the replay writes; killed after the replay: the tiles.
  for (const auto& [stop, stage, from] : {std::tuple{"replay-region-1", "replay", 256 << 10}, {"replay", "tiles", 8 << 10}}) {
    fs::remove_all(dir / "out");  // the tileset the pass before finished with
    std::vector<std::string> kill = args;
    kill.insert(kill.end(), {"--set", std::string("run.debug_stop_after=") + stop});
    const std::set<std::string> failed_in = fail_at_every_limit(
        dir, input, dir / "out", resume, [&] { ASSERT_EQ(test::run_cli(kill).status, test::kKilledBySigkill); },
        static_cast<std::uint64_t>(from));
    EXPECT_TRUE(failed_in.contains(stage)) << "killed after " << stop << ": no limit made the " << stage << " fail";
  }
}

}  // namespace
}  // namespace crust
