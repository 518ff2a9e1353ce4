// Work files of plain binary records (a step's result or a checkpoint, read back only by the
// crust that wrote them, this machine's byte order): an 8-byte tag, then values and arrays
// (length, then elements). One field list serves both ways:
//
//   template <class Archive, class S> void fields(Archive& a, S& s) { a.value(s.n); a.array(s.v); a.finish(); }
//
// called with an ArchiveWriter and a const S, or an ArchiveReader and an S.
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "crust/util/error.hpp"

namespace crust {

class ArchiveWriter {
 public:
  ArchiveWriter(const std::filesystem::path& file, const char (&tag)[8], std::string what)
      : file_(file), what_(std::move(what)), out_(file, std::ios::binary | std::ios::trunc) {
    out_.write(tag, 8);
  }
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    write(&v, sizeof v);
  }
  template <class T>
  void array(const std::vector<T>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    write(v.data(), v.size() * sizeof(T));
  }
  /// Throws crust::Error (resource) naming the file and the reason when a write failed.
  void finish() {
    out_.close();
    if (!out_ && error_ == 0) error_ = errno;
    if (!out_) throw resource_error(file_.string() + ": cannot write the " + what_ + " (" + std::strerror(error_) + ")");
  }

 private:
  void write(const void* data, std::size_t n) {
    out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
    if (!out_ && error_ == 0) error_ = errno;  // the failing write's reason (ENOSPC, EFBIG)
  }
  std::filesystem::path file_;
  std::string what_;
  std::ofstream out_;
  int error_ = 0;
};

/// Throws crust::Error (input) naming the file when it is not what the tag says, truncated,
/// has an array longer than itself, or bytes after the last field.
class ArchiveReader {
 public:
  ArchiveReader(const std::filesystem::path& file, const char (&tag)[8]) : file_(file), in_(file, std::ios::binary) {
    char found[8] = {};
    in_.read(found, 8);
    if (!in_ || std::memcmp(found, tag, 8) != 0) fail("not a crust work file of this kind");
    bytes_left_ = std::filesystem::file_size(file) - 8;
  }
  template <class T>
  void value(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    take(sizeof v);
    in_.read(reinterpret_cast<char*>(&v), sizeof v);
  }
  template <class T>
  void array(std::vector<T>& v) {
    std::uint64_t n = 0;
    value(n);
    if (n > bytes_left_ / sizeof(T)) fail("an array longer than the file");
    take(n * sizeof(T));
    v.resize(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  }
  void finish() {
    if (!in_ || bytes_left_ != 0) fail("truncated or with trailing bytes");
  }
  [[noreturn]] void fail(const std::string& what) const { throw input_error(file_.string(), what); }

 private:
  void take(std::uint64_t n) {
    if (n > bytes_left_) fail("truncated");
    bytes_left_ -= n;
  }
  std::filesystem::path file_;
  std::ifstream in_;
  std::uint64_t bytes_left_ = 0;
};

}  // namespace crust
