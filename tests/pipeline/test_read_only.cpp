// A read-only output: the real binary, with the output's directory or its work directory
// not writable (run as the user nobody when the tests run as root, who may write anywhere),
// fails at once with an error naming the path and the reason, writes nothing and leaves the
// input as it was.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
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

constexpr const char* kSetpriv = "/usr/bin/setpriv";

/// `crust ARGS` as a user without the right to write to read-only directories.
test::CliResult run_unprivileged(const std::vector<std::string>& args) {
  if (::geteuid() != 0) return test::run_cli(args);
  std::vector<std::string> argv = {"--reuid=65534", "--regid=65534", "--clear-groups", CRUST_CLI_PATH};
  argv.insert(argv.end(), args.begin(), args.end());
  return test::run_program(kSetpriv, argv);
}

struct ReadOnlyCase {
  test::TempDir dir{"read-only"};
  fs::path input = dir / "sphere.xyz";
  fs::path locked = dir / "locked";
  ReadOnlyCase() {
    test::write_xyz(input, test::sphere_uniform(3000, 1.0, {0, 0, 0}, 4));
    fs::create_directory(locked);
    fs::permissions(dir.path(), fs::perms::all | fs::perms::sticky_bit);  // the others may write beside the input (like /tmp)
    fs::permissions(input, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read);
    fs::permissions(locked, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                fs::perms::others_read | fs::perms::others_exec);
  }
  ~ReadOnlyCase() { fs::permissions(locked, fs::perms::owner_all); }
};

TEST(ReadOnly, AnOutputDirectoryThatCannotBeWrittenFailsAtOnceNamingTheOutput) {
  if (::geteuid() == 0 && !fs::exists(kSetpriv)) GTEST_SKIP() << "setpriv (util-linux) not installed";
  const ReadOnlyCase c;
  const std::string bytes = test::read_text(c.input);
  const fs::path output = c.locked / "mesh.ply";
  const auto r = run_unprivileged({"reconstruct", c.input.string(), output.string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, output.string() + ": cannot write the output here (Permission denied)")) << r.err;
  EXPECT_FALSE(has(r.err, "[grid]")) << "it fails before any work\n" << r.err;
  EXPECT_TRUE(test::dir_entries(c.locked).empty()) << "nothing written";
  EXPECT_EQ(test::read_text(c.input), bytes) << "the input keeps its bytes";
}

TEST(ReadOnly, AWorkDirectoryThatCannotBeCreatedFailsAtOnceAndLeavesNoOutput) {
  if (::geteuid() == 0 && !fs::exists(kSetpriv)) GTEST_SKIP() << "setpriv (util-linux) not installed";
  const ReadOnlyCase c;
  const fs::path output = c.dir / "mesh.ply", work = c.locked / "work";
  const auto r = run_unprivileged({"reconstruct", c.input.string(), output.string(), "--set",
                                   "run.workdir=\"" + work.string() + "\""});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, work.string() + ": cannot create the work directory (Permission denied)")) << r.err;
  EXPECT_EQ(test::dir_entries(c.dir.path()), (std::vector<std::string>{"locked", "sphere.xyz"}))
      << "no output and no temporary left";
}

}  // namespace
}  // namespace crust
