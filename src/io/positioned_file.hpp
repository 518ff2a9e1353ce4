// Internal: a file written and read at explicit offsets (pwrite/pread): the way to fill a
// big file in a few sequential streams. Writing through a shared mapping instead costs a
// page fault with file-system work per page (measured: 2.5 s for 480 MB on ext4 here).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>

namespace crust::io {

class PositionedFile {
 public:
  /// Creates (truncates) `path` for reading and writing. Throws crust::Error (resource).
  explicit PositionedFile(std::filesystem::path path);
  /// Opens the existing `path` for reading and writing, cut to its first `keep_bytes` (a
  /// resumed run continuing a file). Throws crust::Error (resource) when it is shorter.
  PositionedFile(std::filesystem::path path, std::uint64_t keep_bytes);
  ~PositionedFile();
  PositionedFile(const PositionedFile&) = delete;
  PositionedFile& operator=(const PositionedFile&) = delete;

  /// Thread-safe for disjoint ranges. Throw crust::Error (resource) naming the file.
  void write_at(const void* data, std::size_t bytes, std::uint64_t offset) const;
  void read_at(void* data, std::size_t bytes, std::uint64_t offset) const;
  /// Closes the file, reporting a failed close. Throws crust::Error (resource).
  void close();

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace crust::io
