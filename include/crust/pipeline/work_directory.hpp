// The run's work directory: where the disk-backed grid and every later stage's files live
// while an input is processed. Owned by one run at a time (an exclusive lock on its
// `crust.lock`, which names the owner), removed at the end, also when the run fails or is
// interrupted (SIGINT, SIGTERM, SIGHUP), unless the user keeps it.
#pragma once

#include <filesystem>

namespace crust {

/// Next to the output: `<output dir>/<output stem>.crust-work`.
std::filesystem::path default_work_directory(const std::filesystem::path& output);

/// The file that marks a directory as crust's and holds the lock.
inline constexpr const char* kWorkLockFile = "crust.lock";

/// The bytes of the regular files under `dir` (0 when it cannot be read).
std::uint64_t directory_bytes(const std::filesystem::path& dir);

/// The bytes an output takes: a file's size, or a tileset directory's directory_bytes (0
/// when it is not there).
std::uint64_t output_bytes(const std::filesystem::path& output);

class WorkDirectory {
 public:
  /// Takes `path` for this run:
  /// - missing: created (with its parents);
  /// - empty: used (and emptied again at the end);
  /// - crust's (it holds crust.lock) and locked by a running process: Error (busy) naming
  ///   that process;
  /// - crust's and unlocked (left by a killed run or kept): stale, its contents removed,
  ///   unless `resume` (then the run's ResumeState decides what stays, resume.hpp);
  /// - anything else (files crust did not create, not a directory): Error (resource), the
  ///   directory untouched.
  WorkDirectory(std::filesystem::path path, bool keep, bool resume = false);
  /// Unless kept: removes the directory when this run created it, otherwise its contents.
  /// The lock is released last.
  ~WorkDirectory();
  WorkDirectory(const WorkDirectory&) = delete;
  WorkDirectory& operator=(const WorkDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  void lock_or_throw(bool had_lock_file, bool resume);
  void clean() const;

  std::filesystem::path path_;
  bool keep_;
  bool created_ = false;
  int lock_fd_ = -1;
  int slot_ = -1;  // registration for cleanup on an interrupt
};

}  // namespace crust
