// POSIX memory mappings of whole files: read-only for queries, read-write to fill a new file.
#pragma once

#include <cstddef>
#include <filesystem>

namespace crust::io {

class MappedFile {
 public:
  enum class Mode { read, create };
  enum class Advice { sequential, random };
  MappedFile() = default;
  /// `create`: makes (truncates) the file with `bytes` bytes, mapped read-write.
  /// `read`: maps the existing file read-only (`bytes` is ignored). Throws crust::Error.
  MappedFile(const std::filesystem::path& path, Mode mode, std::size_t bytes = 0);
  MappedFile(MappedFile&& o) noexcept;
  MappedFile& operator=(MappedFile&& o) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  void advise(Advice advice) const;
  /// Unmaps. The kernel writes dirty pages of a `create` mapping back in its own time (the
  /// blocks were reserved when the file was made, so that cannot fail for lack of space).
  void close();
  void* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  void reset() noexcept;
  std::filesystem::path path_;
  void* data_ = nullptr;
  std::size_t size_ = 0;
  bool writable_ = false;
};

}  // namespace crust::io
