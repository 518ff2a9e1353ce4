// Internal: an input file mapped into memory (read-only, sequential access advice), and
// extension helpers. Mapped pages belong to the page cache, not to the process's private
// memory, so a reader can walk a file larger than memory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "io/mapped_file.hpp"

namespace crust::io {

/// What tells a file from the same file changed: a write changes the change time (ctime),
/// which no one can set back (`touch -r` sets only the modification time).
struct FileIdentity {
  std::uint64_t device = 0, inode = 0, size = 0;
  std::int64_t mtime_ns = 0, ctime_ns = 0;
};

/// The identity of an open file (zeros when fstat fails).
FileIdentity file_identity(int fd);
/// How `path` differs from `was` now ("it was written to", "its size changed from A to B
/// bytes", ...), or "" when it does not.
std::string identity_change(const std::filesystem::path& path, const FileIdentity& was);

struct FileBuffer {
  MappedFile map;
  FileIdentity identity;  // when it was mapped
  std::string_view view() const { return {static_cast<const char*>(map.data()), map.size()}; }
};

/// Maps the whole file. Throws crust::Error (input) naming the file: "cannot open: ...",
/// "file is empty", not a regular file (a FIFO or a device: it is read more than once).
FileBuffer load_file(const std::filesystem::path& path);

/// The extension of `path` in lower case, with its dot (".ply"); empty when there is none.
std::string lowercase_extension(const std::filesystem::path& path);

}  // namespace crust::io
