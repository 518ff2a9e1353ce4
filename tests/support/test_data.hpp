// Where tests find external data and scratch space. A test whose data is missing calls
// GTEST_SKIP() when these return nullopt.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace crust::test {

/// CRUST_TEST_DATA_DIR "/" relative (e.g. "data/meshes/bunny00.off"). When the file is
/// missing it is extracted once per process from the CGAL demo archive
/// (/usr/share/doc/libcgal-demo/data.tar.gz) if that exists; nullopt when still absent.
std::optional<std::filesystem::path> cgal_data_file(const std::string& relative);

/// CRUST_SHARED_DATA_DIR "/" relative when it exists, nullopt otherwise.
std::optional<std::filesystem::path> shared_data_file(const std::string& relative);

/// shared_data_file(relative + ".gz") decompressed once into CRUST_TEST_DATA_DIR/shared
/// (or the file itself when it is stored uncompressed); nullopt when absent.
std::optional<std::filesystem::path> shared_data_unzipped(const std::string& relative);

/// Creates a new, empty, uniquely named directory under temp_directory_path().
std::filesystem::path make_temp_dir(const std::string& tag);

/// A make_temp_dir() directory that is removed with its contents on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) : path_(make_temp_dir(tag)) {}
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace crust::test
