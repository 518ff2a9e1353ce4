// Taking, locking and cleaning the work directory (work_directory.hpp).
#include "crust/pipeline/work_directory.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <string>
#include <string_view>
#include <sys/file.h>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include "crust/util/error.hpp"
#include "crust/util/interrupt.hpp"
#include "crust/util/safe_directory.hpp"

namespace crust {

namespace fs = std::filesystem;

namespace {

/// The lock file's text: "pid N on HOST since TIME\n", then "created\n" when crust created
/// the directory (so that it is removed, not only emptied, whoever cleans it).
constexpr std::string_view kCreatedLine = "created\n";

std::string lock_text(int fd) {
  char text[512] = {};
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  return n > 0 ? std::string(text, static_cast<std::size_t>(n)) : std::string();
}

std::string lock_owner(int fd) {
  std::string owner = lock_text(fd);
  owner = owner.substr(0, owner.find('\n'));
  return owner.empty() ? "an unknown process" : owner;
}

std::string this_owner() {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  const std::time_t now = std::time(nullptr);
  char when[64] = {};
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
  return "pid " + std::to_string(::getpid()) + " on " + host + " since " + when + "\n";
}

/// The first entry of `dir` other than the lock file, or an empty path.
fs::path first_foreign_entry(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().filename() != kWorkLockFile) return entry.path();
  return {};
}

}  // namespace

fs::path default_work_directory(const fs::path& output) {
  return output.parent_path() / (output.stem().string() + ".crust-work");
}

WorkDirectory::WorkDirectory(fs::path path, bool keep, bool resume) : path_(std::move(path)), keep_(keep) {
  std::error_code ec;
  created_ = create_private_directory(path_, "work directory");
  if (!created_) check_own_directory(path_);  // a directory someone else made: not a link, ours alone
  const bool had_lock_file = fs::symlink_status(path_ / kWorkLockFile, ec).type() != fs::file_type::not_found;
  if (!had_lock_file && !created_) {  // refused before anything is written into it
    const fs::path foreign = first_foreign_entry(path_);
    if (!foreign.empty())
      throw resource_error(path_.string() + ": the work directory holds files crust did not create (" +
                           foreign.filename().string() + "); give a new or empty directory");
  }
  lock_or_throw(had_lock_file, resume);
  if (!keep_) slot_ = register_cleanup(path_, created_ ? Cleanup::tree : Cleanup::contents);
}

void WorkDirectory::lock_or_throw(bool had_lock_file, bool resume) {
  const fs::path lock_path = path_ / kWorkLockFile;
  // Never through a link: a new lock is created exclusively, an old one opened without following one.
  lock_fd_ = had_lock_file ? ::open(lock_path.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC) : create_exclusive(lock_path);
  if (lock_fd_ < 0)
    throw resource_error(lock_path.string() + ": cannot " + (had_lock_file ? "open" : "create") +
                         " the work directory's lock (" + std::strerror(errno) +
                         (errno == ELOOP ? ": it is a symbolic link" : "") + ")");
  struct stat st {};
  if (::fstat(lock_fd_, &st) != 0 || !S_ISREG(st.st_mode) || st.st_uid != ::geteuid() || st.st_nlink != 1) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw resource_error(lock_path.string() + ": the work directory's lock is not a plain file of this user's; "
                                              "remove it, or give this run another --workdir");
  }
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const std::string owner = lock_owner(lock_fd_);
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw Error(Error::Kind::busy, path_.string() + ": the work directory is in use by another crust run (" + owner +
                                       "); wait for it to end, or give this run another output or --workdir");
  }
  if (had_lock_file) {  // ours now: whoever made it is gone (a lock dies with its process)
    if (lock_text(lock_fd_).find(kCreatedLine) != std::string::npos) created_ = true;
    const fs::path entry = first_foreign_entry(path_);
    if (!entry.empty() && resume) {
      spdlog::info("{}: work directory of a run that ended without cleaning up ({}): resuming from it",
                   path_.string(), lock_owner(lock_fd_));
    } else if (!entry.empty()) {
      spdlog::info("{}: stale work directory of a run that ended without cleaning up ({}): its files are removed",
                   path_.string(), lock_owner(lock_fd_));
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(path_, ec))
        if (e.path().filename() != kWorkLockFile) fs::remove_all(e.path(), ec);
      if (ec) throw resource_error(path_.string() + ": cannot clean the stale work directory (" + ec.message() + ")");
    }
  }
  const std::string owner = this_owner() + (created_ ? std::string(kCreatedLine) : std::string());
  if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, owner.data(), owner.size(), 0) < 0)
    spdlog::warn("{}: cannot write the lock's owner ({})", lock_path.string(), std::strerror(errno));
}

void WorkDirectory::clean() const {
  std::error_code ec;
  clean_up(path_, created_ ? Cleanup::tree : Cleanup::contents, ec);
  if (ec) spdlog::warn("{}: could not remove the work directory: {}", path_.string(), ec.message());
}

WorkDirectory::~WorkDirectory() {
  if (!keep_) clean();
  release_cleanup(slot_);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
}

std::uint64_t directory_bytes(const std::filesystem::path& dir) {
  std::uint64_t bytes = 0;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec); !ec && it != std::filesystem::end(it);
       it.increment(ec)) {
    std::error_code size_ec;
    if (it->is_regular_file(size_ec)) {
      const std::uintmax_t size = it->file_size(size_ec);
      if (!size_ec) bytes += size;
    }
  }
  return bytes;
}

std::uint64_t output_bytes(const std::filesystem::path& output) {
  std::error_code ec;
  if (std::filesystem::is_directory(output, ec)) return directory_bytes(output);
  const auto bytes = std::filesystem::file_size(output, ec);
  return ec ? 0 : bytes;
}

}  // namespace crust
