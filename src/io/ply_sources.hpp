// Internal: the two ways PLY element data are stored, behind one small interface that the
// element readers of ply_reader.cpp are written against:
//   bool value(PlyType, double&)     reads one scalar; false at the end of the data
//   bool skip(PlyType, uint64_t n)   skips n scalars; false at the end of the data
//   uint64_t skip_records(size, n)   (binary only) skips up to n fixed-size records
//   std::string where()              the current position, for messages
// and, binary only, take(n) / decode(p, type) for records of fixed size.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>

#include "crust/error.hpp"
#include "io/ply_header.hpp"
#include "io/text_scan.hpp"

namespace crust::io {

class BinarySource {
 public:
  static constexpr bool kBinary = true;

  BinarySource(std::string_view data, std::size_t offset, bool big_endian)
      : data_(data), pos_(offset), swap_(big_endian != (std::endian::native == std::endian::big)) {}

  bool value(PlyType type, double& v) {
    const std::size_t n = type_size(type);
    if (remaining() < n) return fail();
    v = decode(data_.data() + pos_, type);
    pos_ += n;
    return true;
  }
  bool skip(PlyType type, std::uint64_t count) {
    if (count > remaining() / type_size(type)) return fail();
    pos_ += static_cast<std::size_t>(count) * type_size(type);
    return true;
  }
  /// Skips up to `count` records of `size` bytes; returns how many were complete.
  std::uint64_t skip_records(std::size_t size, std::uint64_t count) {
    if (size == 0) return count;
    const std::uint64_t available = remaining() / size;
    if (available < count) {
      pos_ = data_.size();
      return available;
    }
    pos_ += static_cast<std::size_t>(count) * size;
    return count;
  }
  std::size_t remaining() const { return data_.size() - pos_; }
  std::string where() const { return "byte offset " + std::to_string(pos_); }

  /// The next `n` bytes (and steps over them), or nullptr when fewer are left.
  const char* take(std::size_t n) {
    if (remaining() < n) return fail(), nullptr;
    const char* p = data_.data() + pos_;
    pos_ += n;
    return p;
  }
  double decode(const char* p, PlyType type) const {
    switch (type) {
      case PlyType::int8: return load<std::int8_t>(p);
      case PlyType::uint8: return load<std::uint8_t>(p);
      case PlyType::int16: return load<std::int16_t>(p);
      case PlyType::uint16: return load<std::uint16_t>(p);
      case PlyType::int32: return load<std::int32_t>(p);
      case PlyType::uint32: return load<std::uint32_t>(p);
      case PlyType::float32: return load<float>(p);
      case PlyType::float64: return load<double>(p);
    }
    return 0;
  }

 private:
  bool fail() {
    pos_ = data_.size();
    return false;
  }
  template <class T>
  T load(const char* p) const {
    std::array<char, sizeof(T)> bytes;
    std::memcpy(bytes.data(), p, sizeof(T));
    if (swap_) std::reverse(bytes.begin(), bytes.end());
    return std::bit_cast<T>(bytes);
  }
  std::string_view data_;
  std::size_t pos_;
  bool swap_;
};

class AsciiSource {
 public:
  static constexpr bool kBinary = false;

  /// `body` starts after the header, whose last line is `header_lines`.
  AsciiSource(const std::string& file, std::string_view body, std::size_t header_lines)
      : file_(file), size_(body.size()), lines_(body, header_lines + 1), fields_({}, kWhitespace) {}

  /// A float property gives the float nearest to the text, as the binary encodings would.
  bool value(PlyType type, double& v) {
    std::string_view token;
    if (!next(token)) return false;
    if (!parse_double(token, v)) {
      throw input_error(file_, "line " + std::to_string(lines_.line_number()) + ": bad number '" +
                                   std::string(token.substr(0, 40)) + "'");
    }
    if (type == PlyType::float32 && std::fabs(v) <= std::numeric_limits<float>::max()) {
      v = static_cast<float>(v);
    }
    return true;
  }
  bool skip(PlyType, std::uint64_t count) {
    std::string_view token;
    for (std::uint64_t i = 0; i < count; ++i) {
      if (!next(token)) return false;
    }
    return true;
  }
  std::size_t remaining() const { return size_; }  // an upper bound is enough
  std::string where() const { return "line " + std::to_string(lines_.line_number()); }

 private:
  bool next(std::string_view& token) {
    while (!fields_.next(token)) {
      std::string_view line;
      if (!lines_.next(line)) return false;
      fields_ = Fields(line, kWhitespace);
    }
    return true;
  }

  const std::string& file_;
  std::size_t size_;
  LineReader lines_;
  Fields fields_;
};

}  // namespace crust::io
