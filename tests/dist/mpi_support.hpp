// Running crust under mpirun in the tests of label mpi (more ranks than cores allowed; as
// root when the suite is).
#pragma once

#include <gtest/gtest.h>
#include <sys/types.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace crust {

inline bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// What mpirun needs here: more ranks than cores, and running as root when the suite does.
inline std::vector<std::string> mpi_environment() {
  return {"OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1", "OMPI_MCA_rmaps_base_oversubscribe=1"};
}

/// `mpirun -n RANKS crust ARGS...`.
inline test::CliResult run_mpi(int ranks, std::vector<std::string> args, const std::filesystem::path& cwd = {}) {
  for (const std::string& e : mpi_environment())
    ::setenv(e.substr(0, e.find('=')).c_str(), e.substr(e.find('=') + 1).c_str(), 1);
  std::vector<std::string> all{"-n", std::to_string(ranks), CRUST_CLI_PATH};
  all.insert(all.end(), args.begin(), args.end());
  return test::run_program(CRUST_MPIEXEC, all, cwd);
}

/// Starts `mpirun -n RANKS crust ARGS...` in the background (output to `log`): its pid.
inline int start_mpi(int ranks, const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::vector<std::string> all{"-n", std::to_string(ranks), CRUST_CLI_PATH};
  all.insert(all.end(), args.begin(), args.end());
  return test::start_program(CRUST_MPIEXEC, all, log, mpi_environment());
}

/// Starts `mpirun -n 2 crust ARGS...` with `pause` (a test hook's NAME=MS) set, waits for
/// rank 1's work directory `rank_dir` to hold `sign`, kills rank 1 (SIGKILL, its pid from its
/// lock) and waits for mpirun: its exit status into `status`. The log goes to `log`. Call it
/// with ASSERT_NO_FATAL_FAILURE.
inline void kill_rank_one(const std::vector<std::string>& args, const std::string& pause,
                          const std::filesystem::path& rank_dir, const std::string& sign,
                          const std::filesystem::path& log, int& status) {
  std::vector<std::string> env = mpi_environment();
  env.push_back(pause);
  std::vector<std::string> all{"-n", "2", CRUST_CLI_PATH};
  all.insert(all.end(), args.begin(), args.end());
  const int mpirun = test::start_program(CRUST_MPIEXEC, all, log, env);
  ASSERT_TRUE(test::wait_for_path(rank_dir / sign, 60)) << test::read_text(log);
  const std::string lock = test::read_text(rank_dir / "crust.lock");
  ASSERT_EQ(lock.rfind("pid ", 0), 0u) << lock;
  ::kill(static_cast<pid_t>(std::stol(lock.substr(4))), SIGKILL);
  status = test::wait_cli(mpirun);
}

/// Every file under `dir` (relative path -> bytes).
inline std::map<std::string, std::string> files_under(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[std::filesystem::relative(e.path(), dir).string()] = test::read_text(e.path());
  return files;
}

}  // namespace crust
