// POSIX read-only memory mappings of whole files (inputs, the grid's point file).
#pragma once

#include <cstddef>
#include <filesystem>

namespace crust::io {

class MappedFile {
 public:
  enum class Advice { sequential, random };
  MappedFile() = default;
  /// Maps the existing file read-only. Throws crust::Error (resource) naming it.
  explicit MappedFile(const std::filesystem::path& path);
  MappedFile(MappedFile&& o) noexcept;
  MappedFile& operator=(MappedFile&& o) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  void advise(Advice advice) const;
  void* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  void reset() noexcept;
  std::filesystem::path path_;
  void* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace crust::io
