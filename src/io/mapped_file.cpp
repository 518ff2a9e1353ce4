#include "io/mapped_file.hpp"

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "crust/error.hpp"

namespace crust::io {

namespace {

Error fail(const std::filesystem::path& path, const std::string& what) {
  return resource_error(path.string() + ": " + what + " (" + std::strerror(errno) + ")");
}

}  // namespace

MappedFile::MappedFile(const std::filesystem::path& path, Mode mode, std::size_t bytes)
    : path_(path), writable_(mode == Mode::create) {
  const int fd = writable_ ? ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)
                           : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw fail(path, writable_ ? "cannot create the file" : "cannot open the file");
  if (writable_) {
    // Reserve the blocks now: a write through the map to a sparse file on a full disk
    // would raise SIGBUS instead of an error.
    const int rc = bytes > 0 ? ::posix_fallocate(fd, 0, static_cast<off_t>(bytes)) : 0;
    if (rc != 0) {
      errno = rc;
      const Error e = fail(path, "cannot reserve " + std::to_string(bytes) + " bytes");
      ::close(fd);
      throw e;
    }
    size_ = bytes;
  } else {
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      const Error e = fail(path, "cannot stat the file");
      ::close(fd);
      throw e;
    }
    size_ = static_cast<std::size_t>(st.st_size);
  }
  if (size_ > 0) {
    const int prot = writable_ ? PROT_READ | PROT_WRITE : PROT_READ;
    void* p = ::mmap(nullptr, size_, prot, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) {
      const Error e = fail(path, "cannot map the file");
      ::close(fd);
      throw e;
    }
    data_ = p;
  }
  ::close(fd);  // the mapping keeps the file
}

MappedFile::MappedFile(MappedFile&& o) noexcept
    : path_(std::move(o.path_)),
      data_(std::exchange(o.data_, nullptr)),
      size_(std::exchange(o.size_, 0)),
      writable_(o.writable_) {}

MappedFile& MappedFile::operator=(MappedFile&& o) noexcept {
  if (this != &o) {
    reset();
    path_ = std::move(o.path_);
    data_ = std::exchange(o.data_, nullptr);
    size_ = std::exchange(o.size_, 0);
    writable_ = o.writable_;
  }
  return *this;
}

MappedFile::~MappedFile() { reset(); }

void MappedFile::reset() noexcept {
  if (data_ != nullptr) ::munmap(data_, size_);
  data_ = nullptr;
  size_ = 0;
}

void MappedFile::advise(Advice advice) const {
  if (data_ == nullptr) return;
  ::madvise(data_, size_, advice == Advice::sequential ? MADV_SEQUENTIAL : MADV_RANDOM);
}

void MappedFile::close() { reset(); }

}  // namespace crust::io
