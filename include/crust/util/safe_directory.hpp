// Directories crust writes into when other users may share them (issue 36): the work
// directory, the output's directory (temporaries beside the output), scratch space in
// $TMPDIR. A file crust creates there is created exclusively (O_CREAT | O_EXCL | O_NOFOLLOW,
// or mkdtemp), so that a link another user planted is never followed; a directory crust did
// not create itself is checked before anything is written into it.
#pragma once

#include <filesystem>
#include <string>

namespace crust {

/// A directory crust writes files with predictable names into (a work directory it did not
/// create, a kept or stale one): not a symbolic link, a directory owned by this user, and
/// writable by no one else (no write permission for others, nor for a group other than the
/// user's own). Throws crust::Error
/// (resource) naming `dir` and what is wrong, and what to do.
void check_own_directory(const std::filesystem::path& dir);

/// A directory crust creates temporaries in (an output's directory): when others may write
/// into it, it must be sticky (like /tmp) and owned by this user or root, so that no one else
/// can replace a file crust created there. Throws crust::Error (resource) naming `target`,
/// the directory and what is wrong.
void check_shared_directory(const std::filesystem::path& dir, const std::filesystem::path& target);

/// Creates `dir` (with its missing parents) for crust alone: the last component with mode
/// 0700, exclusively (it did not exist). Returns false when `dir` already existed (then
/// nothing was created). Throws crust::Error (resource) naming `dir` and `what` it is.
bool create_private_directory(const std::filesystem::path& dir, const std::string& what);

/// Opens a new file for writing, exclusively: O_CREAT | O_EXCL | O_NOFOLLOW (a file or link
/// already at `path` fails with EEXIST). Returns the descriptor or -1 with errno set.
int create_exclusive(const std::filesystem::path& path, int mode = 0644);

/// A fresh private directory in $TMPDIR (mkdtemp, mode 0700) named `<prefix>-XXXXXX`,
/// removed with everything in it when this goes.
class ScratchDirectory {
 public:
  /// Throws crust::Error (resource) naming $TMPDIR when it cannot be created.
  explicit ScratchDirectory(const std::string& prefix);
  ~ScratchDirectory();
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int slot_ = -1;  // removed on an interrupt too
};

}  // namespace crust
