// Nothing lost, nothing silently wrong (issue 13): a run never writes onto what it reads, owns
// its work directory alone, leaves nothing behind when it is stopped, fails before the work
// when an output cannot be written, and writes all of its outputs or none. Every test runs the
// real binary on real files and compares the inputs' bytes before and after.
#include <gtest/gtest.h>

#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <string>
#include <sys/file.h>
#include <unistd.h>
#include <vector>

#include "crust/util/atomic_file.hpp"
#include "crust/util/error.hpp"
#include "crust/io/mesh_io.hpp"
#include "crust/pipeline/work_directory.hpp"
#include "support/cli.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;
using Names = std::vector<std::string>;
using test::read_text;
using test::run_cli;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// A directory with one small scan, s.xyz, whose bytes are remembered.
struct Scan {
  test::TempDir dir{"safety"};
  fs::path input = dir / "s.xyz";
  std::string bytes;
  explicit Scan(std::size_t points = 3000) {
    test::write_xyz(input, test::sphere_uniform(points, 1.0, {}, 11));
    bytes = read_text(input);
  }
  void expect_input_intact() const {
    EXPECT_EQ(read_text(input), bytes) << input << " was modified";
    EXPECT_FALSE(fs::is_symlink(input));
  }
};

/// The lock of a work directory held by this (test) process, as a running crust would hold it.
struct HeldLock {
  int fd = -1;
  explicit HeldLock(const fs::path& dir) {
    fs::create_directories(dir);
    fd = ::open((dir / kWorkLockFile).c_str(), O_RDWR | O_CREAT, 0644);
    const std::string owner = "pid " + std::to_string(::getpid()) + " on test since now\n";
    EXPECT_EQ(::pwrite(fd, owner.data(), owner.size(), 0), static_cast<ssize_t>(owner.size()));
    EXPECT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  }
  ~HeldLock() { ::close(fd); }
};

// ---- outputs onto inputs -----------------------------------------------------------------

struct SameFileCase {
  const char* name;
  // Makes the output path that names the input (given the scan's directory).
  fs::path (*output)(const fs::path& dir);
};

class OutputOntoInput : public ::testing::TestWithParam<SameFileCase> {};

TEST_P(OutputOntoInput, IsRefusedBeforeAnyWorkAndTheInputKeepsItsBytes) {
  const Scan scan;
  const fs::path output = GetParam().output(scan.dir.path());
  const Names before = test::dir_entries(scan.dir.path());
  const auto r = run_cli({"reconstruct", scan.input.string(), output.string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, output.string())) << "names the output: " << r.err;
  EXPECT_TRUE(has(r.err, scan.input.string())) << "names the input: " << r.err;
  EXPECT_FALSE(has(r.err, "[grid]")) << "refused before any work";
  scan.expect_input_intact();
  EXPECT_EQ(test::dir_entries(scan.dir.path()), before) << "nothing was created";
}

INSTANTIATE_TEST_SUITE_P(
    Paths, OutputOntoInput,
    ::testing::Values(SameFileCase{"same_path", [](const fs::path& d) { return d / "s.xyz"; }},
                      SameFileCase{"dot_dot", [](const fs::path& d) {
                                     fs::create_directories(d / "a");
                                     return d / "a" / ".." / "s.xyz";
                                   }},
                      SameFileCase{"symlink", [](const fs::path& d) {
                                     fs::create_symlink(d / "s.xyz", d / "link.ply");
                                     return d / "link.ply";
                                   }},
                      SameFileCase{"hard_link", [](const fs::path& d) {
                                     fs::create_hard_link(d / "s.xyz", d / "hard.ply");
                                     return d / "hard.ply";
                                   }}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(OutputOntoInput, AJobPatternMappingAnInputOntoItselfIsRefusedEvenWithForce) {
  const Scan scan;
  test::write_xyz(scan.dir / "t.xyz", test::sphere_uniform(2000, 1.0, {}, 12));
  const std::string t_bytes = read_text(scan.dir / "t.xyz");
  // `{stem}.xyz` maps every input onto itself (the writer would refuse .xyz only at the end).
  test::write_text(scan.dir / "job.toml", "inputs = \"*.xyz\"\noutput = \"{stem}.ply\"\nreport = \"{stem}.xyz\"\n");
  const auto r = run_cli({"run", (scan.dir / "job.toml").string(), "--force"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "job.toml")) << "names the job file: " << r.err;
  EXPECT_TRUE(has(r.err, "the report")) << r.err;
  EXPECT_TRUE(has(r.err, "s.xyz")) << r.err;
  scan.expect_input_intact();
  EXPECT_EQ(read_text(scan.dir / "t.xyz"), t_bytes);
  EXPECT_EQ(test::dir_entries(scan.dir.path()), (Names{"job.toml", "s.xyz", "t.xyz"}));
}

TEST(OutputOntoInput, ReportAndLogOntoTheOutputTheInputOrTheConfigAreRefused) {
  const Scan scan;
  test::write_text(scan.dir / "c.toml", "[crust]\ntheta_deg = 22.5\n");
  const std::string config_bytes = read_text(scan.dir / "c.toml");
  const std::string in = scan.input.string(), out = (scan.dir / "m.ply").string();
  const std::string config = (scan.dir / "c.toml").string();
  const std::vector<std::vector<std::string>> cases = {
      {"reconstruct", in, out, "--report", out},
      {"reconstruct", in, out, "--report", in},
      {"reconstruct", in, out, "--report", config, "--config", config},
      {"reconstruct", in, out, "--log", in},
      {"reconstruct", in, (scan.dir / "c.ply").string(), "--log", config, "--config", config},
  };
  for (const auto& args : cases) {
    SCOPED_TRACE(args[3] + " " + args[4]);
    const auto r = run_cli(args);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(has(r.err, "nothing was done")) << r.err;
    EXPECT_TRUE(has(r.err, args[4])) << r.err;
  }
  scan.expect_input_intact();
  EXPECT_EQ(read_text(scan.dir / "c.toml"), config_bytes);
  EXPECT_EQ(test::dir_entries(scan.dir.path()), (Names{"c.toml", "s.xyz"}));
}

TEST(OutputOntoInput, AnInputOrOutputInsideTheWorkDirectoryIsRefused) {
  const Scan scan;
  fs::create_directories(scan.dir / "out");
  // The work directory is emptied at the end: an output inside it would be deleted, an input
  // inside it (a stale work directory is cleaned) too.
  const auto out_inside = run_cli({"reconstruct", scan.input.string(), (scan.dir / "out/m.ply").string(),
                                   "--workdir", (scan.dir / "out").string()});
  EXPECT_EQ(out_inside.status, 1) << out_inside.err;
  EXPECT_TRUE(has(out_inside.err, "inside the work directory")) << out_inside.err;
  const auto in_inside = run_cli({"reconstruct", scan.input.string(), (scan.dir / "out/m.ply").string(),
                                  "--workdir", scan.dir.path().string()});
  EXPECT_EQ(in_inside.status, 1) << in_inside.err;
  EXPECT_TRUE(has(in_inside.err, "the input " + scan.input.string())) << in_inside.err;
  scan.expect_input_intact();
  EXPECT_EQ(test::dir_entries(scan.dir / "out"), Names{});
}

// ---- the work directory --------------------------------------------------------------------

TEST(WorkDirectoryLock, ASecondRunOnALockedWorkDirectoryFailsAtOnceNamingTheOwner) {
  const Scan scan;
  const HeldLock lock(scan.dir / "m.crust-work");  // as a running crust holds it
  const auto r = run_cli({"reconstruct", scan.input.string(), (scan.dir / "m.ply").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "in use by another crust run")) << r.err;
  EXPECT_TRUE(has(r.err, "pid " + std::to_string(::getpid()))) << "names the other process: " << r.err;
  EXPECT_FALSE(has(r.err, "[grid]")) << "nothing was built on the other run's files";
  EXPECT_EQ(test::dir_entries(scan.dir / "m.crust-work"), Names{kWorkLockFile}) << "the owner's files are untouched";
  EXPECT_FALSE(fs::exists(scan.dir / "m.ply"));
}

TEST(WorkDirectoryLock, TwoRealRunsOnOneOutputDoNotShareTheWorkDirectory) {
  const Scan scan(400000);
  const fs::path out = scan.dir / "m.ply";
  const int first = test::start_cli({"-q", "reconstruct", scan.input.string(), out.string(), "--set",
                                     "decimate.target_points=50000"});
  ASSERT_TRUE(test::wait_for_path(scan.dir / "m.crust-work" / kWorkLockFile, 30));
  const auto second = run_cli({"reconstruct", scan.input.string(), out.string()});
  EXPECT_EQ(second.status, 1) << second.err;
  EXPECT_TRUE(has(second.err, "pid " + std::to_string(first))) << second.err;
  EXPECT_EQ(test::wait_cli(first), 0);
  EXPECT_EQ(read_mesh(out).vertices.size(), 400000u) << "the first run's mesh, of its own points";
  EXPECT_FALSE(fs::exists(scan.dir / "m.crust-work"));
}

TEST(WorkDirectoryLock, InABatchALockedItemIsSkippedWithALogLineAndTheOthersRun) {
  const Scan scan;
  test::write_xyz(scan.dir / "t.xyz", test::sphere_uniform(2000, 1.0, {}, 13));
  test::write_text(scan.dir / "job.toml", "inputs = [\"s.xyz\", \"t.xyz\"]\noutput = \"out/{stem}.ply\"\n");
  const HeldLock lock(scan.dir / "out/s.crust-work");
  const auto r = run_cli({"run", (scan.dir / "job.toml").string()});
  EXPECT_EQ(r.status, 1) << "an input was not reconstructed: " << r.err;
  EXPECT_TRUE(has(r.err, "skipped")) << r.err;
  EXPECT_TRUE(has(r.err, "busy")) << "the summary table says why" << r.err;
  EXPECT_EQ(test::dir_entries(scan.dir / "out"), (Names{"crust-run.json", "report.html", "s.crust-work", "t.ply"}));
}

TEST(WorkDirectoryLock, AWorkDirectoryLeftBySigkillIsCleanedAsStale) {
  const Scan scan(400000);
  const fs::path out = scan.dir / "m.ply";
  const int killed = test::start_cli({"-q", "reconstruct", scan.input.string(), out.string(), "--set",
                                      "decimate.target_points=50000"});
  ASSERT_TRUE(test::wait_for_path(scan.dir / "m.crust-work/level-1", 60));
  ::kill(killed, SIGKILL);
  EXPECT_EQ(test::wait_cli(killed), -SIGKILL);
  ASSERT_TRUE(fs::exists(scan.dir / "m.crust-work/merges.bin")) << "SIGKILL cannot clean up";
  const auto r = run_cli({"reconstruct", scan.input.string(), out.string(), "--set", "decimate.target_points=50000"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "stale work directory")) << r.err;
  EXPECT_TRUE(has(r.err, "pid " + std::to_string(killed))) << "names the dead run: " << r.err;
  EXPECT_EQ(read_mesh(out).vertices.size(), 400000u);
  EXPECT_EQ(test::dir_entries(scan.dir.path()), (Names{"m.ply", "s.xyz"})) << "the stale directory is gone too";
}

TEST(WorkDirectoryLock, AGivenDirectoryWithForeignFilesIsRefusedUntouched) {
  const Scan scan;
  fs::create_directories(scan.dir / "scratch");
  test::write_text(scan.dir / "scratch/mine.txt", "not ours");
  const auto r = run_cli({"reconstruct", scan.input.string(), (scan.dir / "m.ply").string(), "--workdir",
                          (scan.dir / "scratch").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "crust did not create")) << r.err;
  EXPECT_TRUE(has(r.err, "mine.txt")) << r.err;
  EXPECT_EQ(test::dir_entries(scan.dir / "scratch"), Names{"mine.txt"});
  EXPECT_EQ(read_text(scan.dir / "scratch/mine.txt"), "not ours");
  EXPECT_FALSE(fs::exists(scan.dir / "m.ply"));
}

TEST(WorkDirectoryLock, AGivenEmptyDirectoryIsUsedAndLeftEmpty) {
  const Scan scan;
  fs::create_directories(scan.dir / "scratch");
  const auto r = run_cli({"reconstruct", scan.input.string(), (scan.dir / "m.ply").string(), "--workdir",
                          (scan.dir / "scratch").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_directory(scan.dir / "scratch"));
  EXPECT_EQ(test::dir_entries(scan.dir / "scratch"), Names{});
}

// ---- interrupts ----------------------------------------------------------------------------

class InterruptDuringDecimation : public ::testing::TestWithParam<int> {};

TEST_P(InterruptDuringDecimation, LeavesNothingBehindAndExitsWith128PlusTheSignal) {
  const Scan scan(400000);
  const int pid = test::start_cli({"-q", "reconstruct", scan.input.string(), (scan.dir / "m.ply").string(), "--set",
                                   "decimate.target_points=50000"});
  ASSERT_TRUE(test::wait_for_path(scan.dir / "m.crust-work/merges.bin", 60));
  ::kill(pid, GetParam());
  EXPECT_EQ(test::wait_cli(pid), 128 + GetParam());
  EXPECT_EQ(test::dir_entries(scan.dir.path()), Names{"s.xyz"}) << "no work directory, no temporary, no output";
  scan.expect_input_intact();
}

INSTANTIATE_TEST_SUITE_P(Signals, InterruptDuringDecimation, ::testing::Values(SIGINT, SIGTERM, SIGHUP),
                         [](const auto& info) { return std::string(::sigabbrev_np(info.param)); });

TEST(InterruptAfterCommit, ACtrlCOnceTheOutputsAreInPlaceExitsZero) {
  const Scan scan;
  const fs::path out = scan.dir / "m.ply", report = scan.dir / "m.json";
  // The test hook holds the finished run for a moment after its outputs were renamed.
  const int pid = test::start_cli({"-q", "reconstruct", scan.input.string(), out.string(), "--report", report.string()},
                                  {}, {"CRUST_DEBUG_PAUSE_AFTER_COMMIT_MS=20000"});
  ASSERT_TRUE(test::wait_for_path(report, 60));
  ::kill(pid, SIGINT);
  EXPECT_EQ(test::wait_cli(pid), 0);
  EXPECT_EQ(read_mesh(out).vertices.size(), 3000u);
  EXPECT_TRUE(has(read_text(report), "\"stages\"")) << "the report is complete";
  EXPECT_EQ(test::dir_entries(scan.dir.path()), (Names{"m.json", "m.ply", "s.xyz"})) << "the work directory is gone";
}

// ---- fail early, all or nothing ------------------------------------------------------------

TEST(FailEarly, AnOutputThatCannotBeWrittenIsFoundBeforeTheWork) {
  const Scan scan;
  fs::create_directories(scan.dir / "out/mesh.ply");  // the output path is a directory
  const auto is_dir = run_cli({"reconstruct", scan.input.string(), (scan.dir / "out/mesh.ply").string()});
  EXPECT_EQ(is_dir.status, 1) << is_dir.err;
  EXPECT_TRUE(has(is_dir.err, "is a directory")) << is_dir.err;
  EXPECT_FALSE(has(is_dir.err, "[grid]")) << "found before the work: " << is_dir.err;
  // A directory nobody may create files in (as root, permissions do not stop writes: /proc).
  fs::create_directories(scan.dir / "work");
  const auto unwritable = run_cli({"reconstruct", scan.input.string(), "/proc/crust-test-mesh.ply", "--workdir",
                                   (scan.dir / "work").string()});
  EXPECT_EQ(unwritable.status, 1) << unwritable.err;
  EXPECT_TRUE(has(unwritable.err, "/proc/crust-test-mesh.ply: cannot write")) << unwritable.err;
  EXPECT_FALSE(has(unwritable.err, "[grid]")) << "found before the work: " << unwritable.err;
  EXPECT_EQ(test::dir_entries(scan.dir / "work"), Names{});
  EXPECT_EQ(test::dir_entries(scan.dir / "out"), Names{"mesh.ply"});
}

TEST(FailEarly, NotEnoughFreeSpaceNamesTheDirectoryAndTheSizes) {
  const test::TempDir dir("freespace");
  EXPECT_NO_THROW(check_free_space(dir.path(), 1, "a small output"));
  try {
    check_free_space(dir.path(), std::uint64_t{1} << 62, "m.ply");
    ADD_FAILURE() << "4 EiB fit on this disk?";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::resource);
    EXPECT_TRUE(has(e.what(), dir.path().string())) << e.what();
    EXPECT_TRUE(has(e.what(), "not enough free space for m.ply")) << e.what();
    EXPECT_TRUE(has(e.what(), "TiB needed")) << e.what();
    EXPECT_TRUE(has(e.what(), "free)")) << e.what();
  }
  // The estimate grows with the mesh and is larger for text than for Draco.
  EXPECT_GT(estimated_mesh_bytes("m.ply", 2'000'000), estimated_mesh_bytes("m.ply", 1'000'000));
  EXPECT_GT(estimated_mesh_bytes("m.off", 1'000'000), estimated_mesh_bytes("m.drc", 1'000'000));
  EXPECT_GE(estimated_mesh_bytes("m.ply", 1'000'000), 1'000'000u * (24 + 2 * 13));
}

TEST(AllOrNothing, AReportThatCannotBeWrittenLeavesNoMesh) {
  const Scan scan;
  fs::create_directories(scan.dir / "r.json");  // the report path is a directory
  const auto r = run_cli({"reconstruct", scan.input.string(), (scan.dir / "m.ply").string(), "--report",
                          (scan.dir / "r.json").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "r.json")) << r.err;
  EXPECT_FALSE(fs::exists(scan.dir / "m.ply")) << "exit 1 with a mesh left behind";
  EXPECT_EQ(test::dir_entries(scan.dir.path()), (Names{"r.json", "s.xyz"}));
}

TEST(AllOrNothing, OutputSetRenamesEveryOutputOrNone) {
  const test::TempDir dir("outputset");
  test::write_text(dir / "a.txt", "old a");
  {
    OutputSet set;
    test::write_text(set.add(dir / "a.txt").temp_path(), "new a");
    test::write_text(set.add(dir / "b.txt").temp_path(), "new b");
    EXPECT_EQ(read_text(dir / "a.txt"), "old a") << "nothing changes before commit";
  }  // destroyed without commit: a failure
  EXPECT_EQ(test::dir_entries(dir.path()), Names{"a.txt"}) << "no temporary left";
  EXPECT_EQ(read_text(dir / "a.txt"), "old a");
  OutputSet set;
  test::write_text(set.add(dir / "a.txt").temp_path(), "new a");
  test::write_text(set.add(dir / "b.txt").temp_path(), "new b");
  set.commit();
  EXPECT_EQ(read_text(dir / "a.txt"), "new a");
  EXPECT_EQ(read_text(dir / "b.txt"), "new b");
  EXPECT_EQ(test::dir_entries(dir.path()), (Names{"a.txt", "b.txt"}));
}

TEST(AllOrNothing, TemporariesOfDeadRunsAreRemovedNextTime) {
  const Scan scan;
  // What a run killed with SIGKILL while writing leaves: `.<name>.tmp-<pid>-<n>` of a dead pid.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ASSERT_EQ(test::wait_cli(dead), 0);
  const std::string stale = ".m.ply.tmp-" + std::to_string(dead) + "-0";
  test::write_text(scan.dir / stale, "half a mesh");
  const auto r = run_cli({"reconstruct", scan.input.string(), (scan.dir / "m.ply").string(), "-q"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::dir_entries(scan.dir.path()), (Names{"m.ply", "s.xyz"}));
}

// ---- config and job files ------------------------------------------------------------------

TEST(BadJob, ADirectoryAsConfigOrJobIsAnError) {
  const Scan scan;
  const auto config = run_cli({"reconstruct", scan.input.string(), (scan.dir / "m.ply").string(), "--config",
                               scan.dir.path().string()});
  EXPECT_EQ(config.status, 1) << config.err;
  EXPECT_TRUE(has(config.err, scan.dir.path().string() + ": is a directory")) << config.err;
  const auto job = run_cli({"run", scan.dir.path().string()});
  EXPECT_EQ(job.status, 1) << job.err;
  EXPECT_TRUE(has(job.err, "is a directory")) << job.err;
  EXPECT_EQ(test::dir_entries(scan.dir.path()), Names{"s.xyz"});
}

TEST(BadJob, AnUnknownPlaceholderIsAnErrorListingTheValidOnes) {
  const Scan scan;
  test::write_text(scan.dir / "job.toml", "inputs = \"s.xyz\"\noutput = \"out/{name}.ply\"\n");
  const auto r = run_cli({"run", (scan.dir / "job.toml").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "job.toml")) << "names the job file: " << r.err;
  EXPECT_TRUE(has(r.err, "unknown placeholder {name}")) << r.err;
  EXPECT_TRUE(has(r.err, "valid: {stem}")) << r.err;
  EXPECT_EQ(test::dir_entries(scan.dir.path()), (Names{"job.toml", "s.xyz"}));
}

TEST(BadJob, TheOutputFormatListNamesEverySupportedExtension) {
  const Scan scan;
  const auto r = run_cli({"reconstruct", scan.input.string(), (scan.dir / "m.stl").string()});
  EXPECT_NE(r.status, 0);
  for (const char* ext : {".ply", ".off", ".obj", ".drc"}) EXPECT_TRUE(has(r.err, ext)) << ext << ": " << r.err;
  EXPECT_TRUE(has(r.err, "m.stl")) << r.err;
}

}  // namespace
}  // namespace crust
