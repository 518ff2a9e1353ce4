// Text point files (.xyz .pts .txt .csv): the first three numbers of each line are x y z.
#include <algorithm>
#include <array>
#include <cctype>
#include <optional>
#include <string>
#include <utility>

#include <spdlog/spdlog.h>

#include "crust/util/error.hpp"
#include "io/readers.hpp"
#include "io/text_scan.hpp"

namespace crust::io {

namespace {

constexpr std::string_view kSeparators = " \t\v\f,;";

bool is_comment(std::string_view line) { return line.starts_with('#') || line.starts_with("//"); }

/// One pass over the lines of a text point file.
class TextPointParser {
 public:
  TextPointParser(const std::string& file, std::string_view data, bool pts)
      : file_(file), data_(data), lines_(data), pts_(pts) {}

  void run(PointSink& points);

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw input_error(file_, "line " + std::to_string(lines_.line_number()) + ": " + what);
  }
  bool count_header(std::string_view line);
  bool pts_tag(std::string_view first);
  Vec3 point(Fields& fields, std::string_view first);

  const std::string& file_;
  std::string_view data_;
  LineReader lines_;
  bool pts_;
  bool first_record_ = true;
  std::optional<std::uint64_t> announced_;
};

void TextPointParser::run(PointSink& points) {
  std::string_view line;
  while (lines_.next(line)) {
    line = trim(line);
    if (line.empty() || is_comment(line)) continue;
    const bool first = std::exchange(first_record_, false);
    if (first && pts_ && count_header(line)) continue;
    Fields fields(line, kSeparators);
    std::string_view token;
    fields.next(token);
    if (pts_ && pts_tag(token)) continue;
    points.add(point(fields, token));
  }
  if (announced_ && *announced_ != points.count()) {
    spdlog::warn("{}: the count line announces {} points, the file holds {}", file_, *announced_,
                 points.count());
  }
}

/// A .pts file may start with a line holding only the number of points.
bool TextPointParser::count_header(std::string_view line) {
  std::uint64_t count = 0;
  if (!parse_uint(line, count)) return false;
  announced_ = count;
  return true;
}

/// Hoppe's .pts lines: "p x y z" is a point, "d", "s", "g" lines are header lines.
/// Returns true when the line is a header line (point() steps over the "p").
bool TextPointParser::pts_tag(std::string_view first) {
  if (first.size() != 1 || !std::isalpha(static_cast<unsigned char>(first[0]))) return false;
  if (first == "d" || first == "s" || first == "g") return true;
  if (first != "p") fail("unknown .pts record '" + std::string(first) + "'");
  return false;
}

Vec3 TextPointParser::point(Fields& fields, std::string_view token) {
  if (pts_ && token == "p" && !fields.next(token)) {
    fail("expected three numbers (x y z), found none");
  }
  std::array<double, 3> c{};
  for (std::size_t i = 0; i < 3; ++i) {
    if (i > 0 && !fields.next(token)) {
      fail("expected three numbers (x y z), found only " + std::to_string(i));
    }
    if (!parse_double(token, c[i])) {
      fail("'" + std::string(token.substr(0, 40)) + "' is not a number");
    }
  }
  return {c[0], c[1], c[2]};
}

}  // namespace

void read_text_points(const std::string& file, std::string_view data, bool pts,
                      PointSink& points) {
  TextPointParser(file, data, pts).run(points);
}

}  // namespace crust::io
