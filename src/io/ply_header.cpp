#include "io/ply_header.hpp"

#include <array>
#include <utility>

#include "crust/util/error.hpp"
#include "io/text_scan.hpp"

namespace crust::io {

namespace {

constexpr std::array<std::pair<std::string_view, PlyType>, 16> kTypeNames{{
    {"char", PlyType::int8},
    {"int8", PlyType::int8},
    {"uchar", PlyType::uint8},
    {"uint8", PlyType::uint8},
    {"short", PlyType::int16},
    {"int16", PlyType::int16},
    {"ushort", PlyType::uint16},
    {"uint16", PlyType::uint16},
    {"int", PlyType::int32},
    {"int32", PlyType::int32},
    {"uint", PlyType::uint32},
    {"uint32", PlyType::uint32},
    {"float", PlyType::float32},
    {"float32", PlyType::float32},
    {"double", PlyType::float64},
    {"float64", PlyType::float64},
}};

constexpr std::array<std::pair<std::string_view, PlyFormat>, 3> kFormatNames{{
    {"ascii", PlyFormat::ascii},
    {"binary_little_endian", PlyFormat::binary_little_endian},
    {"binary_big_endian", PlyFormat::binary_big_endian},
}};

/// Parses one header line after another; fail() names the line in the error.
class HeaderParser {
 public:
  HeaderParser(const std::string& file, std::string_view data)
      : file_(file), data_(data), lines_(data) {}

  PlyHeader run();

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw input_error(file_, "malformed header at line " + std::to_string(lines_.line_number()) +
                                 ": " + what + " in '" + std::string(line_.substr(0, 80)) + "'");
  }
  std::string_view field(Fields& fields, const char* what) {
    std::string_view f;
    if (!fields.next(f)) fail(std::string("missing ") + what);
    return f;
  }
  void no_more(Fields& fields) {
    std::string_view extra;
    if (fields.next(extra)) fail("unexpected '" + std::string(extra) + "'");
  }
  PlyType type(Fields& fields);
  void format(Fields& fields);
  void element(Fields& fields);
  void property(Fields& fields);
  std::size_t offset_after_line() const;

  const std::string& file_;
  std::string_view data_;
  LineReader lines_;
  std::string_view line_;
  PlyHeader header_;
  bool have_format_ = false;
};

PlyHeader HeaderParser::run() {
  lines_.next(line_);  // the magic, checked by the caller
  while (lines_.next(line_)) {
    Fields fields(line_, kWhitespace);
    std::string_view keyword;
    if (!fields.next(keyword)) continue;  // tolerate blank lines
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      format(fields);
    } else if (keyword == "element") {
      element(fields);
    } else if (keyword == "property") {
      property(fields);
    } else if (keyword == "end_header") {
      if (!have_format_) fail("end_header before any format line");
      header_.header_lines = lines_.line_number();
      header_.data_offset = offset_after_line();
      return header_;
    } else {
      fail("unknown keyword '" + std::string(keyword) + "'");
    }
  }
  throw input_error(file_, "malformed header: no end_header line");
}

PlyType HeaderParser::type(Fields& fields) {
  const std::string_view name = field(fields, "property type");
  for (const auto& [n, t] : kTypeNames) {
    if (n == name) return t;
  }
  fail("unknown property type '" + std::string(name) + "'");
}

void HeaderParser::format(Fields& fields) {
  if (have_format_) fail("second format line");
  const std::string_view name = field(fields, "format name");
  field(fields, "format version");
  no_more(fields);
  for (const auto& [n, f] : kFormatNames) {
    if (n == name) {
      header_.format = f;
      have_format_ = true;
      return;
    }
  }
  fail("unknown format '" + std::string(name) + "'");
}

void HeaderParser::element(Fields& fields) {
  PlyElement e;
  e.name = std::string(field(fields, "element name"));
  if (!parse_uint(field(fields, "element count"), e.count)) fail("bad element count");
  no_more(fields);
  header_.elements.push_back(std::move(e));
}

void HeaderParser::property(Fields& fields) {
  if (header_.elements.empty()) fail("property before any element");
  PlyProperty p;
  std::string_view first;
  Fields peek = fields;
  if (peek.next(first) && first == "list") {
    fields.next(first);
    p.is_list = true;
    p.count_type = type(fields);
    if (p.count_type == PlyType::float32 || p.count_type == PlyType::float64) {
      fail("list count type must be an integer type");
    }
  }
  p.type = type(fields);
  p.name = std::string(field(fields, "property name"));
  no_more(fields);
  PlyElement& e = header_.elements.back();
  if (e.find(p.name) >= 0) fail("duplicate property '" + p.name + "'");
  e.properties.push_back(std::move(p));
}

std::size_t HeaderParser::offset_after_line() const {
  const auto begin = static_cast<std::size_t>(line_.data() - data_.data());
  const std::size_t newline = data_.find('\n', begin);
  return newline == std::string_view::npos ? data_.size() : newline + 1;
}

}  // namespace

std::size_t type_size(PlyType type) {
  switch (type) {
    case PlyType::int8:
    case PlyType::uint8: return 1;
    case PlyType::int16:
    case PlyType::uint16: return 2;
    case PlyType::int32:
    case PlyType::uint32:
    case PlyType::float32: return 4;
    case PlyType::float64: return 8;
  }
  return 0;
}

bool PlyElement::has_lists() const {
  for (const PlyProperty& p : properties) {
    if (p.is_list) return true;
  }
  return false;
}

std::size_t PlyElement::record_size() const {
  std::size_t size = 0;
  for (const PlyProperty& p : properties) size += type_size(p.type);
  return size;
}

int PlyElement::find(std::string_view property) const {
  for (std::size_t i = 0; i < properties.size(); ++i) {
    if (properties[i].name == property) return static_cast<int>(i);
  }
  return -1;
}

PlyHeader parse_ply_header(const std::string& file, std::string_view data) {
  if (!(data.starts_with("ply\n") || data.starts_with("ply\r\n"))) {
    throw input_error(file, "not a PLY file: missing ply magic");
  }
  return HeaderParser(file, data).run();
}

}  // namespace crust::io
