// Checks for end-to-end tests of the CLI: a sandbox with in/ and out/, the error lines of a
// log, and the expectations of a failed run (exit status, the message, nothing written).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/test_data.hpp"

namespace crust::test {

using Strings = std::vector<std::string>;

/// A scratch directory with in/ for the inputs and out/ for everything the CLI writes.
struct Sandbox {
  TempDir dir{"cli"};
  std::filesystem::path in = dir / "in";
  std::filesystem::path out = dir / "out";
  Sandbox();
  std::string input(const std::string& name) const { return (in / name).string(); }
  std::string output(const std::string& name) const { return (out / name).string(); }
};

bool has(const std::string& text, const std::string& what);

/// The lines the CLI logged at level error.
Strings error_lines(const std::string& log);
/// The lines the CLI logged at level warning.
Strings warning_lines(const std::string& log);

/// A failed run: the exit status, the message (for status 1: exactly one error line) holding
/// every needle, and nothing at all (no output, no temporary) in `out_dir`.
void expect_failure(const CliResult& r, int status, const Strings& needles, const std::filesystem::path& out_dir);

/// Writes in/NAME (unless `content` is nullopt), runs `reconstruct in/NAME out/mesh.ply EXTRA...`
/// and expects exit 1 with a message naming the file and holding every needle.
void expect_bad_input(const std::string& name, const std::optional<std::string>& content, Strings needles,
                      const Strings& extra = {});

}  // namespace crust::test
