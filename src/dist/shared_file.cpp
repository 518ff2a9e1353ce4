// A file every rank writes its own ranges of (shared_file.hpp): MPI-IO with several ranks,
// pwrite with one.
#include "crust/dist/shared_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <unistd.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "crust/util/error.hpp"

#if CRUST_HAVE_MPI
#include <mpi.h>
#endif

namespace crust::dist {

namespace {

/// MPI counts are ints: big writes go in pieces of at most 1 GiB.
constexpr std::size_t kPiece = std::size_t{1} << 30;

}  // namespace

bool SharedFile::open(const std::filesystem::path& path) {
  path_ = path;
  std::uint64_t failed = 0;
#if CRUST_HAVE_MPI
  if (ranks().size > 1) {
    auto* file = new MPI_File;
    const int rc = MPI_File_open(MPI_COMM_WORLD, path.c_str(), MPI_MODE_WRONLY, MPI_INFO_NULL, file);
    if (rc == MPI_SUCCESS) handle_ = file;
    else delete file;
    failed = rc == MPI_SUCCESS ? 0 : 1;
    sum_over_ranks({&failed, 1});
    if (failed > 0 && handle_) {  // opened here but not everywhere: every rank closes what it has
      MPI_File_close(static_cast<MPI_File*>(handle_));
      delete static_cast<MPI_File*>(handle_);
      handle_ = nullptr;
    }
    return failed == 0;
  }
#endif
  fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  failed = fd_ < 0 ? 1 : 0;
  sum_over_ranks({&failed, 1});
  return failed == 0;
}

void SharedFile::write_at(std::uint64_t offset, std::string_view bytes) {
  for (std::size_t at = 0; at < bytes.size();) {
    const std::size_t n = std::min(kPiece, bytes.size() - at);
#if CRUST_HAVE_MPI
    if (handle_) {
      MPI_Status status;
      const int rc = MPI_File_write_at(*static_cast<MPI_File*>(handle_), static_cast<MPI_Offset>(offset + at),
                                       bytes.data() + at, static_cast<int>(n), MPI_BYTE, &status);
      int written = 0;
      if (rc == MPI_SUCCESS) MPI_Get_count(&status, MPI_BYTE, &written);
      if (rc != MPI_SUCCESS || written != static_cast<int>(n))
        throw resource_error(path_.string() + ": writing at byte " + std::to_string(offset + at) + " failed (MPI-IO)");
      at += n;
      continue;
    }
#endif
    const ssize_t w = ::pwrite(fd_, bytes.data() + at, n, static_cast<off_t>(offset + at));
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0)
      throw resource_error(path_.string() + ": writing at byte " + std::to_string(offset + at) + " failed (" +
                           std::strerror(errno) + ")");
    at += static_cast<std::size_t>(w);
  }
}

void SharedFile::close() {
#if CRUST_HAVE_MPI
  if (handle_) {
    MPI_File_sync(*static_cast<MPI_File*>(handle_));  // every rank's writes on the storage, not in its cache
    MPI_File_close(static_cast<MPI_File*>(handle_));
    delete static_cast<MPI_File*>(handle_);
    handle_ = nullptr;
  }
#endif
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

SharedFile::~SharedFile() {
  // Not collective here: an exception between open() and close() leaves the job stopping.
#if CRUST_HAVE_MPI
  delete static_cast<MPI_File*>(handle_);
#endif
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace crust::dist
