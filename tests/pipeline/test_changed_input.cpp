// An input that changes while crust runs (issue 36): overwritten in place or truncated before
// a later pass over it, it is a clear error naming the file (exit 1, no output, no temporary,
// no work directory), never a mesh of the old topology on the new points, and never a death
// by SIGBUS; a resumed run knows the input by the checksum of its whole contents, not by its
// size, mtime and first 64 KiB.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/util/interrupt.hpp"
#include "io/mapped_file.hpp"
#include "support/cli.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;
using test::read_text;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// Rewrites `path` in place (same inode): `bytes` over its start, cut to `size`.
void overwrite_in_place(const fs::path& path, const std::string& bytes, std::size_t size) {
  const int fd = ::open(path.c_str(), O_WRONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::pwrite(fd, bytes.data(), bytes.size(), 0), static_cast<ssize_t>(bytes.size()));
  ASSERT_EQ(::ftruncate(fd, static_cast<off_t>(size)), 0);
  ::close(fd);
}

struct ChangingRun {
  test::TempDir dir{"changed-input"};
  fs::path input = dir / "s.xyz", output = dir / "s.ply", log = dir / "log.txt";
  ChangingRun() { test::write_xyz(input, test::sphere_uniform(3000, 1.0, {}, 9)); }

  /// Starts a run that pauses before `stage`, calls `change` then, and returns the run's status.
  int changed_before(const std::string& stage, const std::function<void()>& change) const {
    const int pid = test::start_cli({"reconstruct", input.string(), output.string()}, log,
                                    {"CRUST_DEBUG_PAUSE_BEFORE=" + stage + ":4000"});
    for (int i = 0; i < 600 && !has(read_text(log), "test hook: pausing before " + stage); ++i) ::usleep(50000);
    EXPECT_TRUE(has(read_text(log), "test hook: pausing")) << read_text(log);
    change();
    return test::wait_cli(pid);
  }
  void expect_nothing_left() const {
    EXPECT_EQ(test::dir_entries(dir.path()), (std::vector<std::string>{"log.txt", "s.xyz"})) << read_text(log);
  }
};

TEST(ChangedInput, OverwrittenInPlaceBeforeTheExactPositionsIsAnErrorNamingIt) {
  const ChangingRun run;
  const std::string bytes = read_text(run.input);
  // other points, the same number of them, the same file (the case that gave a mesh of the old
  // topology on the new points, median edge 2.8 instead of 0.01)
  const fs::path other = run.dir / "other.xyz";
  test::write_xyz(other, test::sphere_uniform(3000, 1.0, {}, 10));
  const std::string replacement = read_text(other);
  fs::remove(other);
  const int status = run.changed_before("input_positions", [&] {
    overwrite_in_place(run.input, replacement, replacement.size());
  });
  EXPECT_EQ(status, 1) << read_text(run.log);
  EXPECT_TRUE(has(read_text(run.log), run.input.string() + ": the input changed while crust ran")) << read_text(run.log);
  run.expect_nothing_left();
}

TEST(ChangedInput, TruncatedBeforeALaterPassIsAnErrorNotASigbus) {
  const ChangingRun run;
  const std::size_t size = fs::file_size(run.input);
  const int status = run.changed_before("input_positions", [&] { fs::resize_file(run.input, size / 2); });
  EXPECT_EQ(status, 1) << "not 135 (SIGBUS)\n" << read_text(run.log);
  EXPECT_TRUE(has(read_text(run.log), "its size changed from " + std::to_string(size) + " to " +
                                          std::to_string(size / 2) + " bytes"))
      << read_text(run.log);
  run.expect_nothing_left();
}

TEST(ChangedInputDeathTest, AMappedPageThatVanishesEndsTheRunWithAnErrorNamingTheFile) {
  GTEST_FLAG_SET(death_test_style, "fast");  // forked: the child has this test's paths
  const test::TempDir dir{"sigbus"};
  const fs::path file = dir / "points.bin";
  test::write_text(file, std::string(1 << 16, 'x'));
  const fs::path temporary = dir / "temporary";
  EXPECT_EXIT(
      {
        install_interrupt_handlers();
        test::write_text(temporary, "half written");
        register_cleanup(temporary, Cleanup::file);
        const io::MappedFile map(file);
        fs::resize_file(file, 0);  // truncated by someone else while mapped
        volatile const char* p = static_cast<const char*>(map.data());
        std::printf("%c", p[40000]);  // SIGBUS
        std::exit(3);
      },
      ::testing::ExitedWithCode(1), file.string() + ": the file was truncated or replaced while crust read it");
  EXPECT_FALSE(fs::exists(temporary)) << "the temporaries were removed";
}

TEST(ChangedInput, AResumeNoticesAChangePastTheFirst64KiBWithTheMtimeKept) {
  const test::TempDir dir{"resume-checksum"};
  const fs::path input = dir / "s.xyz", output = dir / "s.ply", work = dir / "wd";
  test::write_xyz(input, test::sphere_uniform(6000, 1.0, {}, 12));
  ASSERT_GT(fs::file_size(input), 100000u);
  const auto first = test::run_cli({"reconstruct", input.string(), output.string(), "--workdir", work.string(),
                                    "--keep-workdir"});
  ASSERT_EQ(first.status, 0) << first.err;
  struct stat before {};
  ASSERT_EQ(::stat(input.c_str(), &before), 0);
  // a point past 64 KiB becomes a spike: the same number of bytes (a digit changed), the mtime kept
  std::string text = read_text(input);
  std::size_t at = text.find('\n', 90000) + 1;
  while (text[at] < '0' || text[at] > '9') ++at;
  text[at] = text[at] == '9' ? '7' : '9';
  overwrite_in_place(input, text, text.size());
  const struct timespec times[2] = {before.st_atim, before.st_mtim};
  ASSERT_EQ(::utimensat(AT_FDCWD, input.c_str(), times, 0), 0);  // touch -r
  const auto resumed = test::run_cli({"reconstruct", input.string(), output.string(), "--workdir", work.string(),
                                      "--resume"});
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_TRUE(has(resumed.err, "step grid runs again: the input file changed")) << resumed.err;
  EXPECT_FALSE(has(resumed.err, "taken from")) << resumed.err;
}

}  // namespace
}  // namespace crust
