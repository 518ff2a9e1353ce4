#include "support/test_data.hpp"

#include <atomic>
#include <cstdlib>
#include <mutex>
#include <random>
#include <set>
#include <system_error>

#include "crust/util/error.hpp"

#ifndef CRUST_TEST_DATA_DIR
#error "CRUST_TEST_DATA_DIR must be defined (tests/CMakeLists.txt does it)"
#endif
#ifndef CRUST_SHARED_DATA_DIR
#error "CRUST_SHARED_DATA_DIR must be defined (tests/CMakeLists.txt does it)"
#endif

namespace fs = std::filesystem;

namespace crust::test {
namespace {

const fs::path kCgalArchive = "/usr/share/doc/libcgal-demo/data.tar.gz";

std::string shell_quote(const std::string& s) { return "'" + s + "'"; }

/// Extracts `relative` into a private directory, then renames it into place, so that
/// concurrent test processes never see a half-written file.
void extract_from_archive(const std::string& relative, const fs::path& target) {
  std::error_code ec;
  const fs::path staging = make_temp_dir("cgal-data");
  const std::string command = "tar xzf " + shell_quote(kCgalArchive.string()) + " -C " +
                              shell_quote(staging.string()) + " " + shell_quote(relative) +
                              " 2>/dev/null";
  if (std::system(command.c_str()) == 0 && fs::exists(staging / relative, ec)) {
    fs::create_directories(target.parent_path(), ec);
    fs::rename(staging / relative, target, ec);
    if (ec) fs::copy_file(staging / relative, target, fs::copy_options::skip_existing, ec);
  }
  fs::remove_all(staging, ec);
}

bool is_safe_relative(const std::string& relative) {
  const fs::path p(relative);
  if (relative.empty() || p.is_absolute() || relative.find('\'') != std::string::npos) return false;
  for (const fs::path& part : p)
    if (part == "..") return false;
  return true;
}

}  // namespace

std::optional<fs::path> cgal_data_file(const std::string& relative) {
  static std::mutex mutex;
  static std::set<std::string> attempted;
  const fs::path target = fs::path(CRUST_TEST_DATA_DIR) / relative;
  std::error_code ec;
  if (fs::exists(target, ec)) return target;
  if (!is_safe_relative(relative) || !fs::exists(kCgalArchive, ec)) return std::nullopt;
  std::lock_guard lock(mutex);
  if (attempted.insert(relative).second) extract_from_archive(relative, target);
  if (fs::exists(target, ec)) return target;
  return std::nullopt;
}

std::optional<fs::path> shared_data_file(const std::string& relative) {
  const fs::path target = fs::path(CRUST_SHARED_DATA_DIR) / relative;
  std::error_code ec;
  if (fs::exists(target, ec)) return target;
  return std::nullopt;
}

std::optional<fs::path> shared_data_unzipped(const std::string& relative) {
  const std::optional<fs::path> gz = shared_data_file(relative + ".gz");
  if (!gz || !is_safe_relative(relative)) return shared_data_file(relative);
  const fs::path target = fs::path(CRUST_TEST_DATA_DIR) / "shared" / relative;
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  std::error_code ec;
  if (fs::exists(target, ec)) return target;
  fs::create_directories(target.parent_path(), ec);
  const fs::path partial = target.string() + ".partial";
  const std::string command = "gzip -dc " + shell_quote(gz->string()) + " > " + shell_quote(partial.string());
  if (std::system(command.c_str()) == 0) fs::rename(partial, target, ec);
  fs::remove(partial, ec);
  if (fs::exists(target, ec)) return target;
  return std::nullopt;
}

fs::path make_temp_dir(const std::string& tag) {
  static std::atomic<unsigned> counter{0};
  static const std::uint64_t process_salt = std::random_device{}();
  const fs::path base = fs::temp_directory_path();
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path dir = base / ("crust-" + tag + "-" + std::to_string(process_salt) + "-" +
                                 std::to_string(counter++));
    std::error_code ec;
    if (fs::create_directory(dir, ec)) return dir;
  }
  throw resource_error("make_temp_dir: cannot create a directory under " + base.string());
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

}  // namespace crust::test
