// One existing file written by every rank of an MPI job at once, each its own byte ranges
// (MPI-IO: MPI_File_open over all ranks, MPI_File_write_at, MPI_File_close), so that a file
// on a file system every rank sees (NFS, Lustre) is written in parallel and, on one that
// caches by pages, without two ranks' pages overwriting each other. With one rank (or
// without MPI) a plain file written by pwrite.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>

namespace crust::dist {

class SharedFile {
 public:
  /// Collective: every rank opens `path` (which exists) for writing. False on every rank when
  /// any rank could not open it (then nothing is open anywhere and close() does nothing).
  bool open(const std::filesystem::path& path);
  /// Writes `bytes` at `offset` (this rank's own range: ranges do not overlap). Throws
  /// crust::Error (resource) naming the file when the write fails.
  void write_at(std::uint64_t offset, std::string_view bytes);
  /// Collective: syncs and closes the file on every rank, its writes on the storage after it.
  void close();
  SharedFile() = default;
  ~SharedFile();
  SharedFile(const SharedFile&) = delete;
  SharedFile& operator=(const SharedFile&) = delete;

 private:
  std::filesystem::path path_;
  void* handle_ = nullptr;  // MPI_File, or the descriptor's holder
  int fd_ = -1;
};

}  // namespace crust::dist
