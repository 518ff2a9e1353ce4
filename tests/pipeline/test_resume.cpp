// Resume after a crash: the real binary kills itself (SIGKILL, run.debug_stop_after) once a
// step is complete; the run resumed from its work directory writes the same bytes as an
// uninterrupted one, taking exactly the completed steps whose configuration did not change.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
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
using test::run_cli;
using Args = std::vector<std::string>;

const Args kSteps = {"grid", "outliers", "denoise", "decimate", "reconstruct"};

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A noisy sphere: the analysis finds it noisy (denoising writes a grid of its own), and
/// decimation.target_points below its size makes every resumable step run.
struct Scan {
  test::TempDir dir{"resume"};
  fs::path input = dir / "noisy.xyz";
  fs::path output = dir / "noisy.ply";
  Scan() {
    std::vector<Vec3> points = test::sphere_uniform(5000, 1.0, {0.25, 0.5, -0.75}, 21);  // denoise.min_points
    std::mt19937 random(5);
    std::normal_distribution<double> noise(0.0, 0.01);
    for (Vec3& p : points) p = p + Vec3{noise(random), noise(random), noise(random)};
    test::write_xyz(input, points);
  }
  Args reconstruct(const Args& extra) const {
    Args args = {"reconstruct", input.string(), output.string(), "--set", "decimate.target_points=1500"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  /// The steps the resumed run took from the work directory, from its log.
  static Args reused(const std::string& log) {
    Args steps;
    for (const std::string& step : kSteps)
      if (has(log, "resume: step " + step + " taken from")) steps.push_back(step);
    return steps;
  }
};

Args steps_up_to(const std::string& last) {
  Args out;
  for (const std::string& step : kSteps) {
    out.push_back(step);
    if (step == last) break;
  }
  return out;
}

TEST(Resume, AKilledRunResumedAfterEachStepWritesTheSameMesh) {
  const Scan scan;
  const auto reference = run_cli(scan.reconstruct({}));
  ASSERT_EQ(reference.status, 0) << reference.err;
  ASSERT_TRUE(has(reference.err, "[denoise]") && has(reference.err, "[decimate]")) << "every step runs";
  const std::string expected = read_file(scan.output);
  for (const std::string& step : kSteps) {
    fs::remove(scan.output);
    const auto killed = run_cli(scan.reconstruct({"--set", "run.debug_stop_after=" + step}));
    EXPECT_EQ(killed.status, test::kKilledBySigkill) << step << ": killed by its signal\n" << killed.err;
    EXPECT_FALSE(fs::exists(scan.output)) << step;
    const auto resumed = run_cli(scan.reconstruct({"--resume", "--report", (scan.dir / "r.json").string()}));
    ASSERT_EQ(resumed.status, 0) << step << "\n" << resumed.err;
    EXPECT_EQ(Scan::reused(resumed.err), steps_up_to(step)) << resumed.err;
    EXPECT_EQ(read_file(scan.output), expected) << "resumed after " << step << ": the same bytes";
    const nlohmann::json report = nlohmann::json::parse(read_file(scan.dir / "r.json"));
    std::size_t reused_records = 0;
    for (const auto& stage : report["stages"]) reused_records += stage.value("reused", false);
    EXPECT_GT(reused_records, 0u) << step;
    EXPECT_FALSE(fs::exists(scan.dir / "noisy.crust-work")) << "a finished run removes its work directory";
  }
}

TEST(Resume, AChangedKeyRunsAgainOnlyTheStepsThatDependOnIt) {
  const Scan scan;
  const auto fresh = run_cli(scan.reconstruct({"--set", "crust.theta_deg=30"}));
  ASSERT_EQ(fresh.status, 0) << fresh.err;
  const std::string expected = read_file(scan.output);
  ASSERT_EQ(run_cli(scan.reconstruct({"--set", "run.debug_stop_after=reconstruct"})).status, test::kKilledBySigkill);
  const auto theta = run_cli(scan.reconstruct({"--resume", "--set", "crust.theta_deg=30"}));
  ASSERT_EQ(theta.status, 0) << theta.err;
  EXPECT_EQ(Scan::reused(theta.err), (Args{"grid", "outliers", "denoise", "decimate"})) << theta.err;
  EXPECT_TRUE(has(theta.err, "step reconstruct runs again: the configuration it depends on changed")) << theta.err;
  EXPECT_EQ(read_file(scan.output), expected);

  ASSERT_EQ(run_cli(scan.reconstruct({"--set", "run.debug_stop_after=reconstruct"})).status, test::kKilledBySigkill);
  const auto denoise = run_cli(scan.reconstruct({"--resume", "--set", "denoise.target_residual=0.05"}));
  ASSERT_EQ(denoise.status, 0) << denoise.err;
  EXPECT_EQ(Scan::reused(denoise.err), (Args{"grid", "outliers"})) << "the later steps use the denoised points\n"
                                                                  << denoise.err;
}

TEST(Resume, AChangedOrMissingWorkFileAndAChangedInputRunAgain) {
  const Scan scan;
  ASSERT_EQ(run_cli(scan.reconstruct({})).status, 0);
  const std::string expected = read_file(scan.output);
  const fs::path work = scan.dir / "noisy.crust-work";
  ASSERT_EQ(run_cli(scan.reconstruct({"--set", "run.debug_stop_after=reconstruct"})).status, test::kKilledBySigkill);
  {
    std::fstream mesh(work / "mesh.bin", std::ios::in | std::ios::out | std::ios::binary);
    mesh.seekp(100);
    mesh.put('\x5a');  // same size, other contents
  }
  const auto changed = run_cli(scan.reconstruct({"--resume"}));
  ASSERT_EQ(changed.status, 0) << changed.err;
  EXPECT_TRUE(has(changed.err, "step reconstruct runs again: mesh.bin has other contents")) << changed.err;
  EXPECT_EQ(Scan::reused(changed.err), (Args{"grid", "outliers", "denoise", "decimate"}));
  EXPECT_EQ(read_file(scan.output), expected);

  ASSERT_EQ(run_cli(scan.reconstruct({"--set", "run.debug_stop_after=decimate"})).status, test::kKilledBySigkill);
  fs::remove(work / "merges.bin");
  const auto missing = run_cli(scan.reconstruct({"--resume"}));
  ASSERT_EQ(missing.status, 0) << missing.err;
  EXPECT_TRUE(has(missing.err, "step decimate runs again: merges.bin is missing")) << missing.err;
  EXPECT_EQ(read_file(scan.output), expected);

  ASSERT_EQ(run_cli(scan.reconstruct({"--set", "run.debug_stop_after=denoise"})).status, test::kKilledBySigkill);
  std::ofstream(scan.input, std::ios::app) << "0.25 0.5 0.25\n";  // one point more
  const auto input = run_cli(scan.reconstruct({"--resume"}));
  ASSERT_EQ(input.status, 0) << input.err;
  EXPECT_TRUE(Scan::reused(input.err).empty()) << input.err;
  EXPECT_TRUE(has(input.err, "step grid runs again: the input file changed")) << input.err;
}

TEST(Resume, AKilledDecimationContinuesAfterItsLastCompleteIteration) {
  const Scan scan;
  const Args deep = {"--set", "decimate.target_points=500"};  // 4000 -> 500 points: several iterations
  const auto reference = run_cli(scan.reconstruct(deep));
  ASSERT_EQ(reference.status, 0) << reference.err;
  ASSERT_TRUE(has(reference.err, "decimation iteration 3:")) << reference.err;
  const std::string expected = read_file(scan.output);
  fs::remove(scan.output);

  Args kill = deep;
  kill.insert(kill.end(), {"--set", "run.debug_stop_after=decimate-level-2"});
  const auto killed = run_cli(scan.reconstruct(kill));
  ASSERT_EQ(killed.status, test::kKilledBySigkill) << killed.err;
  EXPECT_TRUE(has(killed.err, "decimation iteration 2:") && !has(killed.err, "decimation iteration 3:")) << killed.err;
  Args resume = deep;
  resume.push_back("--resume");
  const auto resumed = run_cli(scan.reconstruct(resume));
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_TRUE(has(resumed.err, "resume: step decimate continues from its checkpoint")) << resumed.err;
  EXPECT_TRUE(has(resumed.err, "decimation: continuing after iteration 2")) << resumed.err;
  EXPECT_FALSE(has(resumed.err, "decimation iteration 1:") || has(resumed.err, "decimation iteration 2:"))
      << "the completed iterations are not run again\n" << resumed.err;
  EXPECT_TRUE(has(resumed.err, "decimation iteration 3:")) << resumed.err;
  EXPECT_EQ(read_file(scan.output), expected) << "the same bytes as the uninterrupted run";

  // What a run killed inside iteration 3 appended after the checkpoint is cut off; a change
  // inside the checkpointed prefix is found by its checksums, and the decimation starts over.
  const fs::path merges = scan.dir / "noisy.crust-work" / "merges.bin";
  for (const bool corrupt : {false, true}) {
    fs::remove(scan.output);
    ASSERT_EQ(run_cli(scan.reconstruct(kill)).status, test::kKilledBySigkill);
    ASSERT_TRUE(fs::exists(merges));
    if (corrupt) {
      std::fstream f(merges, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(40);
      f.put('\x7f');
    } else {
      std::ofstream(merges, std::ios::app | std::ios::binary) << std::string(1000, '\x55');
    }
    const auto again = run_cli(scan.reconstruct(resume));
    ASSERT_EQ(again.status, 0) << again.err;
    EXPECT_EQ(has(again.err, "decimation: continuing after iteration 2"), !corrupt) << again.err;
    if (corrupt) {
      EXPECT_TRUE(has(again.err, "merges.bin has other contents")) << again.err;
    }
    EXPECT_EQ(read_file(scan.output), expected) << (corrupt ? "corrupted" : "appended to");
  }

  // A checkpoint of another configuration is not continued: the decimation starts over.
  fs::remove(scan.output);
  ASSERT_EQ(run_cli(scan.reconstruct(kill)).status, test::kKilledBySigkill);
  const auto changed = run_cli(scan.reconstruct({"--set", "decimate.target_points=400", "--resume"}));
  ASSERT_EQ(changed.status, 0) << changed.err;
  EXPECT_TRUE(has(changed.err, "its checkpoint cannot be continued (the configuration it depends on changed)"))
      << changed.err;
  EXPECT_TRUE(has(changed.err, "decimation iteration 1:")) << changed.err;
}

TEST(Resume, AJobResumesByDefaultSaysWhatItReusedAndRestartStartsOver) {
  const Scan scan;
  test::write_text(scan.dir / "job.toml", "inputs = [\"noisy.xyz\"]\noutput = \"{stem}.ply\"\n"
                                          "[decimate]\ntarget_points = 1500\n");
  const std::string job = (scan.dir / "job.toml").string();
  ASSERT_EQ(run_cli({"run", job, "--set", "run.debug_stop_after=decimate"}).status, test::kKilledBySigkill);
  const auto resumed = run_cli({"run", job});
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(Scan::reused(resumed.err), (Args{"grid", "outliers", "denoise", "decimate"})) << resumed.err;
  EXPECT_TRUE(has(resumed.err, "stages reused")) << "the summary table says which\n" << resumed.err;
  const nlohmann::json run = nlohmann::json::parse(read_file(scan.dir / "crust-run.json"));
  const nlohmann::json reused = run["items"][0]["stages_reused"];
  for (const char* stage : {"grid", "outliers", "analyse", "denoise", "decimate"})
    EXPECT_NE(std::find(reused.begin(), reused.end(), stage), reused.end()) << stage << " in " << reused;
  EXPECT_EQ(std::find(reused.begin(), reused.end(), "delaunay"), reused.end()) << reused;

  fs::remove(scan.output);
  ASSERT_EQ(run_cli({"run", job, "--set", "run.debug_stop_after=grid"}).status, test::kKilledBySigkill);
  const auto restarted = run_cli({"run", job, "--restart"});
  ASSERT_EQ(restarted.status, 0) << restarted.err;
  EXPECT_TRUE(Scan::reused(restarted.err).empty()) << restarted.err;
  EXPECT_TRUE(has(restarted.err, "stale work directory")) << "cleaned, as without resume\n" << restarted.err;
}

}  // namespace
}  // namespace crust

namespace crust {
namespace {

TEST(Resume, AKeptWorkDirectoryResumedForAnotherOutputAccountsForEveryPoint) {
  // issue 36: every step taken from a kept work directory left the summary's vertices at 0 and
  // reported every point as unaccounted
  const test::TempDir dir{"resume-kept"};
  const fs::path input = dir / "s.xyz", work = dir / "wd";
  test::write_xyz(input, test::sphere_uniform(8000, 1.0, {}, 3));
  const auto first = run_cli({"reconstruct", input.string(), (dir / "r1.ply").string(), "--workdir", work.string(),
                              "--keep-workdir"});
  ASSERT_EQ(first.status, 0) << first.err;
  const auto second = run_cli({"reconstruct", input.string(), (dir / "r2.ply").string(), "--workdir", work.string(),
                               "--resume", "--report", (dir / "r2.json").string()});
  ASSERT_EQ(second.status, 0) << second.err;
  EXPECT_TRUE(has(second.err, "resume: step reconstruct taken from")) << second.err;
  const nlohmann::json report = nlohmann::json::parse(read_file(dir / "r2.json"));
  EXPECT_EQ(report["vertices"].get<double>(), 8000) << second.err;
  EXPECT_EQ(report["not_vertex_unaccounted"].get<double>(), 0) << second.err;
  EXPECT_EQ(read_file(dir / "r1.ply"), read_file(dir / "r2.ply"));
  EXPECT_TRUE(has(second.err, "points: 8000 in the file, 8000 vertices")) << second.err;
}

}  // namespace
}  // namespace crust
