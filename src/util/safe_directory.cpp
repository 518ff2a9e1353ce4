// Directories other users may share (safe_directory.hpp).
#include "crust/util/safe_directory.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include "crust/util/error.hpp"
#include "crust/util/interrupt.hpp"

namespace crust {

namespace fs = std::filesystem;

namespace {

/// Write permission for other users: for everyone, or for a group other than this user's own
/// (a user private group, umask 002, is not others).
bool others_may_write(const struct stat& st) {
  return (st.st_mode & S_IWOTH) != 0 || ((st.st_mode & S_IWGRP) != 0 && st.st_gid != ::getegid());
}

std::string owner_name(uid_t uid) { return "uid " + std::to_string(uid); }

}  // namespace

void check_own_directory(const fs::path& dir) {
  struct stat st {};
  if (::lstat(dir.c_str(), &st) != 0)
    throw resource_error(dir.string() + ": cannot check the work directory (" + std::strerror(errno) + ")");
  const std::string advice = "; give this run a directory of your own with --workdir, or remove it";
  if (S_ISLNK(st.st_mode))
    throw resource_error(dir.string() + ": the work directory is a symbolic link (crust writes only into a directory "
                                        "it can trust)" + advice);
  if (!S_ISDIR(st.st_mode)) throw resource_error(dir.string() + ": the work directory is not a directory");
  if (st.st_uid != ::geteuid())
    throw resource_error(dir.string() + ": the work directory belongs to another user (" + owner_name(st.st_uid) +
                         ", this run is " + owner_name(::geteuid()) + ")" + advice);
  if (others_may_write(st)) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%03o", static_cast<unsigned>(st.st_mode & 0777));
    throw resource_error(dir.string() + ": others may write into the work directory (mode " + mode +
                         "): they could plant links to your files there" + advice);
  }
}

void check_shared_directory(const fs::path& dir, const fs::path& target) {
  const fs::path where = dir.empty() ? "." : dir;
  struct stat st {};
  if (::stat(where.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return;  // the write itself will tell
  if (!others_may_write(st)) return;
  const bool sticky = (st.st_mode & S_ISVTX) != 0;
  if (sticky && (st.st_uid == ::geteuid() || st.st_uid == 0)) return;  // like /tmp: no one else removes our files
  throw resource_error(target.string() + ": other users may replace files in its directory " + where.string() +
                       (sticky ? " (sticky, but it belongs to " + owner_name(st.st_uid) + ")"
                               : " (it is writable by others and not sticky)") +
                       ", so crust does not write there; write the output into a directory of your own");
}

bool create_private_directory(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  if (fs::symlink_status(dir, ec).type() != fs::file_type::not_found) return false;
  if (dir.has_parent_path()) {
    fs::create_directories(dir.parent_path(), ec);
    if (ec) throw resource_error(dir.string() + ": cannot create the " + what + " (" + ec.message() + ")");
  }
  if (::mkdir(dir.c_str(), 0700) != 0) {
    if (errno == EEXIST) return false;
    throw resource_error(dir.string() + ": cannot create the " + what + " (" + std::strerror(errno) + ")");
  }
  return true;
}

int create_exclusive(const fs::path& path, int mode) {
  return ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
}

ScratchDirectory::ScratchDirectory(const std::string& prefix) {
  std::error_code ec;
  fs::path base = fs::temp_directory_path(ec);
  if (ec) base = "/tmp";
  std::string name = (base / (prefix + "-XXXXXX")).string();
  std::vector<char> buffer(name.begin(), name.end());
  buffer.push_back('\0');
  if (::mkdtemp(buffer.data()) == nullptr)
    throw resource_error(base.string() + ": cannot create a scratch directory for " + prefix + " (" +
                         std::strerror(errno) + "); set TMPDIR to a writable directory");
  path_ = buffer.data();
  slot_ = register_cleanup(path_, Cleanup::tree);
}

ScratchDirectory::~ScratchDirectory() {
  std::error_code ec;
  fs::remove_all(path_, ec);
  release_cleanup(slot_);
}

}  // namespace crust
