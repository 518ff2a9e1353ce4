// Internal: the two ways PLY element data are stored, behind one small interface that the
// element readers of ply_reader.cpp are written against:
//   bool value(PlyType, double&)     reads one scalar; false at the end of the data
//   bool skip(PlyType, uint64_t n)   skips n scalars; false at the end of the data
//   uint64_t skip_records(size, n)   (binary only) skips up to n fixed-size records
//   std::string where()              the current position, for messages
//   bool rest_is_blank()             nothing (ASCII: only blank lines) follows
//   bool begin_record(const PlyElement&)  before each record; false at the end of the data
//   void end_record()                after each record
// and, binary only, take(n) / decode(p, type) for records of fixed size. An ASCII record is
// one line: its values must be exactly those the header's properties declare.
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

#include "crust/util/error.hpp"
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
  bool rest_is_blank() const { return remaining() == 0; }
  bool begin_record(const PlyElement&) { return true; }
  void end_record() {}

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

  /// The next non-blank line holds the next record of `e` (an element without properties
  /// takes no line). False at the end of the data.
  bool begin_record(const PlyElement& e) {
    element_ = &e;
    taken_ = 0;
    if (e.properties.empty()) return true;
    do {
      if (!lines_.next(line_)) return false;
    } while (line_.find_first_not_of(kWhitespace) == std::string_view::npos);
    fields_ = Fields(line_, kWhitespace);
    return true;
  }
  /// Values left on the line are an error.
  void end_record() {
    std::string_view extra;
    if (fields_.next(extra)) wrong_count(true);
  }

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
  bool rest_is_blank() const { return lines_.rest_is_blank(); }

 private:
  /// The record's next value. A line that ends early is the truncation of the file when it
  /// is the last line and has no line end, a wrong number of values otherwise.
  bool next(std::string_view& token) {
    if (fields_.next(token)) {
      ++taken_;
      return true;
    }
    if (!lines_.terminated()) return false;
    wrong_count(false);
  }
  /// "line 57: 4 values, the header declares 3 properties per vertex".
  [[noreturn]] void wrong_count(bool too_many) const {
    const PlyElement& e = *element_;
    const std::string what = e.name == "vertex" ? "vertex" : "'" + e.name + "' element";
    const std::size_t n = e.properties.size();
    const std::string declared = std::to_string(n) + (n == 1 ? " property" : " properties");
    std::string needs = "the header declares " + declared + " per " + what;
    if (e.has_lists()) {
      needs = (too_many ? "the header's " + declared + " per " + what + " take " +
                              std::to_string(taken_) + " here"
                        : "too few for the header's " + declared + " per " + what) +
              " (a list takes its count and that many values)";
    }
    const std::size_t found = fields_.count();
    throw input_error(file_, "line " + std::to_string(lines_.line_number()) + ": " +
                                 std::to_string(found) + (found == 1 ? " value, " : " values, ") +
                                 needs);
  }

  const std::string& file_;
  std::size_t size_;
  LineReader lines_;
  std::string_view line_;
  Fields fields_;
  const PlyElement* element_ = nullptr;
  std::size_t taken_ = 0;  // values of the current record read so far
};

}  // namespace crust::io
