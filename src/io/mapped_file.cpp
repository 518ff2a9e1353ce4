#include "io/mapped_file.hpp"

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "crust/util/error.hpp"
#include "crust/util/interrupt.hpp"

namespace crust::io {

namespace {

Error fail(const std::filesystem::path& path, const std::string& what) {
  return resource_error(path.string() + ": " + what + " (" + std::strerror(errno) + ")");
}

}  // namespace

MappedFile::MappedFile(const std::filesystem::path& path) : MappedFile(path, false, std::nullopt) {}

MappedFile MappedFile::writable(const std::filesystem::path& path, std::optional<std::size_t> size) {
  return MappedFile(path, true, size);
}

MappedFile::MappedFile(const std::filesystem::path& path, bool writable, std::optional<std::size_t> size) : path_(path) {
  const int fd = writable ? ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644) : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw fail(path, "cannot open the file");
  if (size && ::ftruncate(fd, static_cast<off_t>(*size)) != 0) {
    const Error e = fail(path, "cannot size the file");
    ::close(fd);
    throw e;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const Error e = fail(path, "cannot stat the file");
    ::close(fd);
    throw e;
  }
  size_ = static_cast<std::size_t>(st.st_size);
  if (size_ > 0) {
    void* p = ::mmap(nullptr, size_, writable ? PROT_READ | PROT_WRITE : PROT_READ, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) {
      const Error e = fail(path, "cannot map the file");
      ::close(fd);
      throw e;
    }
    data_ = p;
    slot_ = register_mapping(data_, size_, path);
  }
  ::close(fd);  // the mapping keeps the file
}

MappedFile::MappedFile(MappedFile&& o) noexcept
    : path_(std::move(o.path_)),
      data_(std::exchange(o.data_, nullptr)),
      size_(std::exchange(o.size_, 0)),
      slot_(std::exchange(o.slot_, -1)) {}

MappedFile& MappedFile::operator=(MappedFile&& o) noexcept {
  if (this != &o) {
    reset();
    path_ = std::move(o.path_);
    data_ = std::exchange(o.data_, nullptr);
    size_ = std::exchange(o.size_, 0);
    slot_ = std::exchange(o.slot_, -1);
  }
  return *this;
}

MappedFile::~MappedFile() { reset(); }

void MappedFile::reset() noexcept {
  release_mapping(std::exchange(slot_, -1));
  if (data_ != nullptr) ::munmap(data_, size_);
  data_ = nullptr;
  size_ = 0;
}

void MappedFile::advise(Advice advice) const {
  if (data_ == nullptr) return;
  ::madvise(data_, size_, advice == Advice::sequential ? MADV_SEQUENTIAL : MADV_RANDOM);
}

}  // namespace crust::io
