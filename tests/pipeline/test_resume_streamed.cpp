// Resume after a crash, for the steps that do not fit memory: the streamed replay continues
// after its last complete region, the tileset after its last batch of tiles; the real binary
// kills itself (SIGKILL, run.debug_stop_after) at such a checkpoint, and the resumed run
// writes the same bytes as an uninterrupted one.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/cli_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;
using test::has;
using Args = std::vector<std::string>;


/// Every file of a tileset directory with its bytes.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = test::read_text(e.path());
  return files;
}

/// A sphere of 60,000 points, decimated to 8,000; the replay streams in regions of 10,000
/// points (the smallest: grid.memory_budget of 1 MiB) and the output is a tileset of 30 tiles.
struct StreamedScan {
  test::TempDir dir{"resume-streamed"};
  fs::path input = dir / "sphere.xyz";
  fs::path output = dir / "sphere.drc";
  fs::path tiles = dir / "sphere";
  fs::path work = dir / "sphere.crust-work";
  StreamedScan() { test::write_xyz(input, test::sphere_uniform(60000, 1.0, {0.5, -0.25, 2.0}, 8)); }
  Args reconstruct(const Args& extra) const {
    Args args = {"reconstruct", input.string(), output.string(), "--set", "decimate.target_points=8000", "--set",
                 "run.threads=2",
                 "--set", "decimate.stream_replay=on", "--set", "grid.memory_budget=1MiB", "--set", "output.tiles=true",
                 "--set", "output.tile_max_faces=4000"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  /// Killed at `stop`, then resumed: the resumed run's log.
  std::string kill_and_resume(const std::string& stop, void (*between)(const StreamedScan&) = nullptr) const {
    fs::remove_all(tiles);
    const auto killed = test::run_cli(reconstruct({"--set", "run.debug_stop_after=" + stop}));
    EXPECT_EQ(killed.status, test::kKilledBySigkill) << stop << "\n" << killed.err;
    EXPECT_FALSE(fs::exists(tiles)) << "a killed run leaves no output";
    if (between) between(*this);
    const auto resumed = test::run_cli(reconstruct({"--resume"}));
    EXPECT_EQ(resumed.status, 0) << resumed.err;
    return resumed.err;
  }
};

TEST(Resume, AKilledStreamedReplayContinuesAfterItsLastCompleteRegion) {
  const StreamedScan scan;
  const auto reference = test::run_cli(scan.reconstruct({}));
  ASSERT_EQ(reference.status, 0) << reference.err;
  std::smatch regions;
  ASSERT_TRUE(std::regex_search(reference.err, regions, std::regex("replay: ([0-9]+) regions"))) << reference.err;
  const int last_region = std::stoi(regions[1]);
  ASSERT_GE(last_region, 5);
  const auto expected = tree(scan.tiles);
  ASSERT_EQ(expected.size(), 61u) << "30 tiles of two files and tileset.json";

  const std::string log = scan.kill_and_resume("replay-region-3");
  EXPECT_TRUE(has(log, "resume: step replay continues from its checkpoint")) << log;
  EXPECT_TRUE(has(log, "replay: continuing after region 3 (")) << log;
  EXPECT_TRUE(has(log, "resume: step reconstruct taken from")) << log;
  EXPECT_EQ(tree(scan.tiles), expected) << "the same bytes as the uninterrupted run";

  // Killed after the last region (during the exact positions, which write a new file): no
  // region runs again.
  const std::string last = scan.kill_and_resume("replay-region-" + std::to_string(last_region));
  EXPECT_TRUE(has(last, "replay: continuing after region " + std::to_string(last_region) + " (60000 vertices")) << last;
  EXPECT_EQ(tree(scan.tiles), expected);

  // What a region killed after the checkpoint appended is cut off; a changed byte inside the
  // checkpointed part is found, and the replay starts over.
  for (const bool corrupt : {false, true}) {
    const std::string again = scan.kill_and_resume("replay-region-3", corrupt ? +[](const StreamedScan& s) {
      std::fstream f(s.work / "staged_faces.bin", std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(100);
      f.put('\x7f');
    } : +[](const StreamedScan& s) {
      std::ofstream(s.work / "staged_vertices.bin", std::ios::app | std::ios::binary) << std::string(320, '\x55');
    });
    EXPECT_EQ(has(again, "replay: continuing after region 3"), !corrupt) << again;
    if (corrupt) {
      EXPECT_TRUE(has(again, "staged_faces.bin has other contents")) << again;
    }
    EXPECT_EQ(tree(scan.tiles), expected) << (corrupt ? "corrupted" : "appended to");
  }

  // Killed once the replay is complete: it is taken whole.
  const std::string after = scan.kill_and_resume("replay");
  EXPECT_TRUE(has(after, "resume: step replay taken from")) << after;
  EXPECT_EQ(tree(scan.tiles), expected);
}

TEST(Resume, AKilledTilesetContinuesAfterItsLastBatchOfTiles) {
  const StreamedScan scan;
  ASSERT_EQ(test::run_cli(scan.reconstruct({})).status, 0);
  const auto expected = tree(scan.tiles);

  const std::string log = scan.kill_and_resume("tiles-batch-1");
  EXPECT_TRUE(has(log, "resume: step replay taken from")) << log;
  EXPECT_TRUE(has(log, "resume: step tiles continues from its checkpoint")) << log;
  EXPECT_TRUE(has(log, "tiles: continuing with 8 of 30 tiles written")) << log;  // batches of 4 per thread
  EXPECT_EQ(tree(scan.tiles), expected) << "the same bytes as the uninterrupted run";

  // A tile changed after the checkpoint: its checksum finds it, the tiles are written again.
  const std::string changed = scan.kill_and_resume("tiles-batch-1", [](const StreamedScan& s) {
    std::fstream f(s.work / "tileset" / "tiles" / "0003.drc", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(20);
    f.put('\x01');
  });
  EXPECT_TRUE(has(changed, "tileset/tiles/0003.drc has other contents")) << changed;
  EXPECT_FALSE(has(changed, "tiles: continuing")) << changed;
  EXPECT_EQ(tree(scan.tiles), expected);

  // Killed once every tile is written (before the output is in place): the tiles are taken.
  const std::string after = scan.kill_and_resume("tiles");
  EXPECT_TRUE(has(after, "resume: step tiles taken from")) << after;
  EXPECT_EQ(tree(scan.tiles), expected);
}

}  // namespace
}  // namespace crust
