// POSIX read-only memory mappings of whole files (inputs, the grid's point file).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>

namespace crust::io {

class MappedFile {
 public:
  enum class Advice { sequential, random };
  MappedFile() = default;
  /// Maps the existing file read-only. Throws crust::Error (resource) naming it.
  explicit MappedFile(const std::filesystem::path& path);
  /// Maps the file for reading and writing (shared: writes go to the file, file-backed
  /// pages, not private memory); with `size`, the file is first created or resized to it
  /// (new bytes are zero). Throws crust::Error (resource) naming it.
  static MappedFile writable(const std::filesystem::path& path, std::optional<std::size_t> size = std::nullopt);
  MappedFile(MappedFile&& o) noexcept;
  MappedFile& operator=(MappedFile&& o) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  void advise(Advice advice) const;
  void* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  MappedFile(const std::filesystem::path& path, bool writable, std::optional<std::size_t> size);
  void reset() noexcept;
  std::filesystem::path path_;
  void* data_ = nullptr;
  std::size_t size_ = 0;
  int slot_ = -1;  // register_mapping's: a SIGBUS in it names the file
};

}  // namespace crust::io
