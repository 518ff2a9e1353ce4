// Planted links (issue 36): another local user who can write where crust works must not be
// able to make it write over a file of the person running it. A file crust creates in such a
// place is created exclusively; a directory crust did not create itself is checked first.
// "Another user" is nobody (uid 65534): the tests chown what that user would have planted,
// so the cases that need it run only as root.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/pipeline/inspect_file.hpp"
#include "crust/util/error.hpp"
#include "crust/util/safe_directory.hpp"
#include "support/cli.hpp"
#include "support/meshes.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;
using test::read_text;
using test::run_cli;

constexpr uid_t kNobody = 65534;
constexpr const char* kVictimText = "the victim's own file\n";

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// A scan, and a file of the person running crust that a planted link points at.
struct Planted {
  test::TempDir dir{"planted"};
  fs::path input = dir / "scan.xyz";
  fs::path victim = dir / "victim.txt";
  Planted() {
    test::write_xyz(input, test::sphere_uniform(2000, 1.0, {}, 5));
    test::write_text(victim, kVictimText);
  }
  void expect_victim_intact() const { EXPECT_EQ(read_text(victim), kVictimText) << victim << " was written"; }
};

void chown_to_nobody(const fs::path& path) { ASSERT_EQ(::lchown(path.c_str(), kNobody, kNobody), 0) << path; }

TEST(PlantedLinks, ALockLinkInAWorkDirectoryOfAnotherUserIsRefusedAndTheVictimKeepsItsBytes) {
  if (::geteuid() != 0) GTEST_SKIP() << "planting as another user needs root";
  const Planted p;
  const fs::path shared = p.dir / "shared";
  fs::create_directory(shared);
  fs::permissions(shared, fs::perms::all | fs::perms::sticky_bit);  // like /tmp/shared
  const fs::path work = shared / "out.crust-work";
  fs::create_directory(work);
  fs::create_symlink(p.victim, work / "crust.lock");
  chown_to_nobody(work / "crust.lock");
  chown_to_nobody(work);
  const auto r = run_cli({"reconstruct", p.input.string(), (p.dir / "out.ply").string(), "--workdir", work.string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, work.string() + ": the work directory belongs to another user")) << r.err;
  EXPECT_FALSE(has(r.err, "[grid]")) << "refused before any work";
  p.expect_victim_intact();
  EXPECT_FALSE(fs::exists(p.dir / "out.ply"));
}

TEST(PlantedLinks, ALockThatIsALinkIsNeverFollowedEvenInOurOwnDirectory) {
  const Planted p;
  const fs::path work = p.dir / "out.crust-work";
  fs::create_directory(work);
  fs::permissions(work, fs::perms::owner_all);
  fs::create_symlink(p.victim, work / "crust.lock");
  const auto r = run_cli({"reconstruct", p.input.string(), (p.dir / "out.ply").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, (work / "crust.lock").string())) << "names the lock: " << r.err;
  EXPECT_TRUE(has(r.err, "symbolic link")) << r.err;
  p.expect_victim_intact();
}

TEST(PlantedLinks, AWorkDirectoryOthersMayWriteIntoIsRefused) {
  const Planted p;
  const fs::path work = p.dir / "open-work";
  fs::create_directory(work);
  fs::permissions(work, fs::perms::all);  // 0777: anyone could plant links in it
  const auto r = run_cli({"reconstruct", p.input.string(), (p.dir / "out.ply").string(), "--workdir", work.string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, work.string() + ": others may write into the work directory (mode 777)")) << r.err;
  EXPECT_TRUE(fs::is_empty(work)) << "nothing written into it";
}

TEST(PlantedLinks, ACreatedWorkDirectoryIsPrivate) {
  const test::TempDir dir{"private-work"};
  const fs::path work = dir / "a" / "work";
  EXPECT_TRUE(create_private_directory(work, "work directory"));
  struct stat st {};
  ASSERT_EQ(::stat(work.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  EXPECT_FALSE(create_private_directory(work, "work directory")) << "it existed: not created again";
}

TEST(PlantedLinks, AnOutputDirectoryAnyoneMayReplaceFilesInIsRefusedBeforeTheWork) {
  const Planted p;
  const fs::path open = p.dir / "open";
  fs::create_directory(open);
  fs::permissions(open, fs::perms::all);  // 0777, not sticky
  const fs::path out = open / "out.ply";
  const auto r = run_cli({"reconstruct", p.input.string(), out.string(), "--workdir", (p.dir / "w").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, out.string() + ": other users may replace files in its directory")) << r.err;
  EXPECT_FALSE(has(r.err, "[grid]")) << "refused before any work";
  EXPECT_TRUE(fs::is_empty(open));

  fs::permissions(open, fs::perms::all | fs::perms::sticky_bit);  // like /tmp: taken
  const auto ok = run_cli({"reconstruct", p.input.string(), out.string(), "--workdir", (p.dir / "w").string()});
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_TRUE(fs::exists(out));
}

TEST(PlantedLinks, AStickyDirectoryOfAnotherUserIsRefused) {
  if (::geteuid() != 0) GTEST_SKIP() << "a directory of another user needs root";
  const Planted p;
  const fs::path theirs = p.dir / "theirs";
  fs::create_directory(theirs);
  fs::permissions(theirs, fs::perms::all | fs::perms::sticky_bit);
  chown_to_nobody(theirs);
  const fs::path out = theirs / "out.ply";
  const auto r = run_cli({"reconstruct", p.input.string(), out.string(), "--workdir", (p.dir / "w").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "sticky, but it belongs to uid 65534")) << r.err;
}

TEST(PlantedLinks, TemporariesOfAnotherUserAreNotRemoved) {
  if (::geteuid() != 0) GTEST_SKIP() << "a file of another user needs root";
  const Planted p;
  const fs::path theirs = p.dir / ".out.ply.tmp-999999999-0";  // a dead pid's name
  test::write_text(theirs, "theirs");
  chown_to_nobody(theirs);
  const auto r = run_cli({"reconstruct", p.input.string(), (p.dir / "out.ply").string()});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_text(theirs), "theirs") << "only our own temporaries are cleaned";
}

TEST(PlantedLinks, StreamedInspectNeverWritesIntoAPlantedScratchDirectory) {
  const Planted p;
  const fs::path tmp = p.dir / "tmp", trap = p.dir / "trap";
  fs::create_directory(tmp);
  fs::create_directory(trap);
  fs::create_symlink(p.victim, trap / "edges-0.run");
  // The name the old code used: $TMPDIR/crust-inspect-<pid>, here this process's.
  fs::create_directory_symlink(trap, tmp / ("crust-inspect-" + std::to_string(::getpid())));
  const fs::path mesh = p.dir / "torus.ply";
  write_mesh(mesh, test::torus_grid(16, 12));
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  ::setenv("TMPDIR", tmp.c_str(), 1);
  InspectFileOptions o;
  o.mode = InspectFileOptions::Mode::streamed;
  const Inspection inspection = inspect_file(mesh, o);
  old ? ::setenv("TMPDIR", saved.c_str(), 1) : ::unsetenv("TMPDIR");
  EXPECT_EQ(inspection.topology.triangles, 16u * 12 * 2);
  p.expect_victim_intact();
  EXPECT_EQ(test::dir_entries(trap), std::vector<std::string>{"edges-0.run"}) << "nothing written into the trap";
  EXPECT_EQ(test::dir_entries(tmp).size(), 1u) << "the scratch directory is gone afterwards";
}

TEST(PlantedLinks, ScratchDirectoriesAreFreshAndPrivate) {
  const ScratchDirectory a("crust-test"), b("crust-test");
  EXPECT_NE(a.path(), b.path());
  struct stat st {};
  ASSERT_EQ(::stat(a.path().c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  fs::path gone;
  {
    const ScratchDirectory c("crust-test");
    gone = c.path();
    test::write_text(c.path() / "run", "x");
  }
  EXPECT_FALSE(fs::exists(gone));
}

TEST(PlantedLinks, AnExistingFileIsNeverOpenedByCreateExclusive) {
  const Planted p;
  const fs::path link = p.dir / "link";
  fs::create_symlink(p.victim, link);
  EXPECT_LT(create_exclusive(link), 0);
  EXPECT_LT(create_exclusive(p.victim), 0);
  p.expect_victim_intact();
}

}  // namespace
}  // namespace crust
