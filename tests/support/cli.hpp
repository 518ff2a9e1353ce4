// Runs the crust command line (CRUST_CLI_PATH) as a child process for end-to-end tests.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace crust::test {

struct CliResult {
  int status = -1;   // exit status; -1 when the process did not exit normally (a signal)
  std::string out;   // everything written to stdout
  std::string err;   // everything written to stderr (the log)
};

/// Runs `crust ARGS...` (each argument shell-quoted) with stdin from /dev/null, in `cwd`
/// when given. Stdout and stderr go to files in a private TempDir, so the directories the
/// test inspects see nothing but what the CLI itself writes.
CliResult run_cli(const std::vector<std::string>& args, const std::filesystem::path& cwd = {});
/// The same for any program (e.g. the peer runners of tools/compare).
CliResult run_program(const std::filesystem::path& program, const std::vector<std::string>& args,
                      const std::filesystem::path& cwd = {});

/// Starts `crust ARGS...` in the background (stdin from /dev/null, stdout and stderr to
/// `log`, or to /dev/null when empty), with the environment variables `env` ("NAME=value")
/// added. Returns its process id.
int start_cli(const std::vector<std::string>& args, const std::filesystem::path& log = {},
              const std::vector<std::string>& env = {});
/// The same for any program.
int start_program(const std::filesystem::path& program, const std::vector<std::string>& args,
                  const std::filesystem::path& log = {}, const std::vector<std::string>& env = {});
/// Waits for a process of start_cli(): its exit status, or -N when signal N ended it.
int wait_cli(int pid);
/// Polls until `path` exists (true) or `seconds` have passed (false).
bool wait_for_path(const std::filesystem::path& path, double seconds);

/// The exit status run_cli reports for a child killed by SIGKILL (as the shell does).
inline constexpr int kKilledBySigkill = 128 + 9;

/// The whole content of a file (empty when it cannot be read).
std::string read_text(const std::filesystem::path& path);
/// Writes `text` to `path`, replacing it. Throws crust::Error (resource).
void write_text(const std::filesystem::path& path, const std::string& text);

/// Names of the entries of `dir` (sorted), e.g. to check that a failed run left nothing.
std::vector<std::string> dir_entries(const std::filesystem::path& dir);

}  // namespace crust::test
