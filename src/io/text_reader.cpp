// Text point files (.xyz .pts .txt .csv): the first three numbers of each line are x y z.
#include <algorithm>
#include <array>
#include <cctype>
#include <optional>
#include <string>
#include <utility>


#include "crust/util/error.hpp"
#include "io/readers.hpp"
#include "io/text_scan.hpp"

namespace crust::io {

namespace {

constexpr std::string_view kSeparators = " \t\v\f,;";

bool is_comment(std::string_view line) { return line.starts_with('#') || line.starts_with("//"); }

/// Whether `line` reads as numbers with decimal commas: at least two fields between
/// whitespace, each of them digits, one ',' and digits ("94,886 91,554 98,416", which ','
/// as a separator would read as (94, 886, 91)); "1 2,3 4" and "1.5 2.5,3.5" are only untidy.
bool decimal_commas(std::string_view line) {
  std::size_t fields = 0;
  Fields words(line, kWhitespace);
  for (std::string_view w; words.next(w); ++fields) {
    if (!w.empty() && (w[0] == '-' || w[0] == '+')) w.remove_prefix(1);
    const std::size_t comma = w.find(',');
    if (comma == 0 || comma == std::string_view::npos || comma + 1 == w.size()) return false;
    for (std::size_t i = 0; i < w.size(); ++i)
      if (i != comma && (w[i] < '0' || w[i] > '9')) return false;
  }
  return fields >= 2;
}

/// Whether `text` holds a line that is neither blank nor a comment (the first such line of a
/// .pts file may be its count line: a share after blank and comment lines alone starts there).
bool has_record(std::string_view text) {
  LineReader lines(text);
  std::string_view line;
  while (lines.next(line)) {
    line = trim(line);
    if (!line.empty() && !is_comment(line)) return true;
  }
  return false;
}

/// One pass over the lines of a text point file.
class TextPointParser {
 public:
  /// The lines of `whole` in [begin, end) (line starts; the whole file: 0, size).
  TextPointParser(const std::string& file, std::string_view whole, std::size_t begin, std::size_t end, bool pts)
      : file_(file),
        whole_(whole),
        begin_(begin),
        lines_(whole.substr(begin, end - begin), begin == 0 ? 1 : 2),  // no byte order mark inside
        pts_(pts),
        first_record_(begin == 0 || (pts && !has_record(whole.substr(0, begin)))),
        whole_file_(begin == 0 && end == whole.size()) {}

  void run(PointSink& points);

 private:
  [[noreturn]] void fail(const std::string& what) const {
    // A share's lines are numbered from 2 (see the constructor): the lines before it added.
    const std::size_t before =
        begin_ == 0 ? 0 : static_cast<std::size_t>(std::count(whole_.begin(), whole_.begin() + begin_, '\n')) - 1;
    throw input_error(file_, "line " + std::to_string(lines_.line_number() + before) + ": " + what);
  }
  bool count_header(std::string_view line);
  bool pts_tag(std::string_view first);
  Vec3 point(Fields& fields, std::string_view first);
  std::string_view line_;  // the line point() parses

  const std::string& file_;
  std::string_view whole_;
  std::size_t begin_;
  LineReader lines_;
  bool pts_;
  bool first_record_;
  bool whole_file_;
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
    line_ = line;
    std::string_view token;
    fields.next(token);
    if (pts_ && pts_tag(token)) continue;
    points.add(point(fields, token));
  }
  if (whole_file_ && announced_ && *announced_ != points.count())  // on the stream's first pass only
    points.warn(file_ + ": the count line announces " + std::to_string(*announced_) + " points, the file holds " +
                std::to_string(points.count()));
  if (!whole_file_ && announced_) points.announce(*announced_);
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
  if (decimal_commas(line_)) {
    fail("'" + std::string(line_.substr(0, 60)) +
         "' has decimal commas (every field between spaces is digits, ',' and digits)? crust reads '.' as the "
         "decimal point and ',' as a separator; write the numbers with '.' (e.g. tr ',' '.')");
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
  TextPointParser(file, data, 0, data.size(), pts).run(points);
}

namespace {

/// The first line start at or after byte `at`.
std::size_t line_start(std::string_view data, std::uint64_t at) {
  if (at == 0) return 0;
  if (at >= data.size()) return data.size();
  const std::size_t end = data.find('\n', static_cast<std::size_t>(at) - 1);
  return end == std::string_view::npos ? data.size() : end + 1;
}

}  // namespace

void read_text_share(const std::string& file, std::string_view data, bool pts, const ReadShare& share,
                     PointSink& points) {
  const std::size_t begin = line_start(data, share_begin(data.size(), share, share.part));
  const std::size_t end = line_start(data, share_begin(data.size(), share, share.part + 1));
  if (begin < end) TextPointParser(file, data, begin, end, pts).run(points);
}

}  // namespace crust::io
