// The job's work directory: where the disk-backed grid (and later stages' files) live while
// an input is processed. Removed at the end, also when the run fails or is interrupted,
// unless the user keeps it.
#pragma once

#include <filesystem>
#include <set>
#include <vector>

namespace crust {

/// Next to the output: `<output dir>/<output stem>.crust-work`.
std::filesystem::path default_work_directory(const std::filesystem::path& output);

class WorkDirectory {
 public:
  /// Creates `path` (and its parents) when missing. Throws crust::Error (resource).
  WorkDirectory(std::filesystem::path path, bool keep);
  /// Unless kept: removes the directory when this object created it, otherwise only the
  /// entries that appeared in it since.
  ~WorkDirectory();
  WorkDirectory(const WorkDirectory&) = delete;
  WorkDirectory& operator=(const WorkDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  bool keep_;
  bool created_ = false;
  std::set<std::filesystem::path> existing_;  // entries before we started
  std::vector<int> slots_;                    // interrupt registrations
};

}  // namespace crust
