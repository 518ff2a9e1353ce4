#include "io/positioned_file.hpp"

#include <cerrno>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "crust/util/error.hpp"

namespace crust::io {

namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw resource_error(path.string() + ": " + what + " (" + std::strerror(errno) + ")");
}

}  // namespace

PositionedFile::PositionedFile(std::filesystem::path path) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) fail(path_, "cannot create the file");
}

PositionedFile::PositionedFile(std::filesystem::path path, std::uint64_t keep_bytes) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) fail(path_, "cannot open the file");
  struct stat st {};
  if (::fstat(fd_, &st) != 0) fail(path_, "cannot read its size");
  if (static_cast<std::uint64_t>(st.st_size) < keep_bytes) {
    errno = EINVAL;
    fail(path_, "shorter than the " + std::to_string(keep_bytes) + " bytes to keep");
  }
  if (::ftruncate(fd_, static_cast<off_t>(keep_bytes)) != 0) fail(path_, "cannot cut the file");
}

PositionedFile::~PositionedFile() {
  if (fd_ >= 0) ::close(fd_);
}

void PositionedFile::write_at(const void* data, std::size_t bytes, std::uint64_t offset) const {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::pwrite(fd_, p, bytes, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(path_, "cannot write " + std::to_string(bytes) + " bytes at offset " + std::to_string(offset));
    p += n;
    bytes -= static_cast<std::size_t>(n);
    offset += static_cast<std::uint64_t>(n);
  }
}

void PositionedFile::read_at(void* data, std::size_t bytes, std::uint64_t offset) const {
  char* p = static_cast<char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::pread(fd_, p, bytes, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(path_, "cannot read " + std::to_string(bytes) + " bytes at offset " + std::to_string(offset));
    p += n;
    bytes -= static_cast<std::size_t>(n);
    offset += static_cast<std::uint64_t>(n);
  }
}

void PositionedFile::close() {
  const int fd = fd_;
  fd_ = -1;
  if (fd >= 0 && ::close(fd) != 0) fail(path_, "cannot close the file");
}

}  // namespace crust::io
