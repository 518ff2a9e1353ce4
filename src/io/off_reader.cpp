// OFF meshes (ASCII): optional "OFF" header (also NOFF, COFF, STCNOFF...), the counts line
// "nv nf ne", nv vertex lines (the first three numbers are x y z), nf face lines "n i0 ...".
#include <algorithm>
#include <array>
#include <string>

#include "crust/util/error.hpp"
#include "io/readers.hpp"
#include "io/text_scan.hpp"

namespace crust::io {

namespace {

class OffParser {
 public:
  OffParser(const std::string& file, std::string_view data)
      : file_(file), lines_(data), max_records_(data.size() / 6 + 1) {}

  void run(PointSink& vertices, Faces faces);

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw input_error(file_, "line " + std::to_string(lines_.line_number()) + ": " + what);
  }
  [[noreturn]] void truncated(std::uint64_t expected, bool vertices, std::uint64_t k) const {
    throw input_error(file_, "truncated: expected " + std::to_string(expected) +
                                 (vertices ? " vertices" : " faces") + ", file ends in " +
                                 (vertices ? "vertex " : "face ") + std::to_string(k) +
                                 " at line " + std::to_string(lines_.line_number()));
  }
  bool next_line(std::string_view& line);
  std::uint64_t integer(Fields& fields, const char* what);
  void header();
  void counts(Fields fields);
  Vec3 vertex(std::string_view line);
  static bool is_face_line(std::string_view line);
  void warn_extra_vertices(const PointSink& log) const;
  void face(std::string_view line, std::vector<Triangle>& out);

  const std::string& file_;
  LineReader lines_;
  std::size_t max_records_;  // bounds what a lying counts line can make us reserve
  std::uint64_t nv_ = 0, nf_ = 0;
  std::vector<PointId> polygon_;
};

void OffParser::run(PointSink& vertices, Faces faces) {
  header();
  vertices.expect(std::min<std::uint64_t>(nv_, max_records_));
  std::string_view line;
  for (std::uint64_t k = 0; k < nv_; ++k) {
    if (!next_line(line)) truncated(nv_, true, k);
    vertices.add(vertex(line));
  }
  warn_extra_vertices(vertices);
  if (!faces) return;
  faces->reserve(std::min<std::uint64_t>(nf_, max_records_));
  for (std::uint64_t k = 0; k < nf_; ++k) {
    if (!next_line(line)) truncated(nf_, false, k);
    face(line, *faces);
  }
}

/// The next line that is not empty once its '#' comment is removed.
bool OffParser::next_line(std::string_view& line) {
  while (lines_.next(line)) {
    line = trim(line.substr(0, line.find('#')));
    if (!line.empty()) return true;
  }
  return false;
}

std::uint64_t OffParser::integer(Fields& fields, const char* what) {
  std::string_view token;
  std::uint64_t v = 0;
  if (!fields.next(token)) fail(std::string("missing ") + what);
  if (!parse_uint(token, v)) fail(std::string("bad ") + what + " '" + std::string(token) + "'");
  return v;
}

void OffParser::header() {
  std::string_view line;
  if (!next_line(line)) throw input_error(file_, "no OFF counts line");
  Fields fields(line, kWhitespace);
  Fields after_keyword = fields;
  std::string_view first, rest;
  after_keyword.next(first);
  if (!first.ends_with("OFF")) {  // the header line is optional
    counts(fields);
    return;
  }
  if (first.substr(0, first.size() - 3).find_first_not_of("STCN") != std::string_view::npos) {
    fail("unsupported OFF variant '" + std::string(first) + "'");
  }
  Fields probe = after_keyword;
  if (!probe.next(rest)) {  // the counts are on a line of their own
    if (!next_line(line)) throw input_error(file_, "no OFF counts line");
    counts(Fields(line, kWhitespace));
    return;
  }
  if (rest == "BINARY") fail("binary OFF is not supported");
  counts(after_keyword);
}

void OffParser::counts(Fields fields) {
  nv_ = integer(fields, "vertex count");
  nf_ = integer(fields, "face count");
  if (nv_ > kNone) fail("too many vertices");
}

Vec3 OffParser::vertex(std::string_view line) {
  Fields fields(line, kWhitespace);
  std::array<double, 3> c{};
  std::string_view token;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!fields.next(token)) {
      fail("expected three numbers (x y z), found only " + std::to_string(i));
    }
    if (!parse_double(token, c[i])) {
      fail("'" + std::string(token.substr(0, 40)) + "' is not a number");
    }
  }
  return {c[0], c[1], c[2]};
}

/// "n i0 ... i(n-1)" with n >= 3 and integer indices (a colour may follow).
bool OffParser::is_face_line(std::string_view line) {
  Fields fields(line, kWhitespace);
  std::string_view token;
  std::uint64_t n = 0, index = 0;
  if (!fields.next(token) || !parse_uint(token, n) || n < 3) return false;
  for (std::uint64_t j = 0; j < n; ++j) {
    if (!fields.next(token) || !parse_uint(token, index)) return false;
  }
  return true;
}

/// Vertex lines after the nv the counts line declares (up to the first face line) are
/// not read: a warning gives both numbers.
void OffParser::warn_extra_vertices(const PointSink& log) const {
  OffParser ahead = *this;  // reads on without moving this parser
  std::uint64_t found = nv_;
  for (std::string_view line; ahead.next_line(line) && !is_face_line(line);) ++found;
  if (found > nv_) {
    log.warn(file_ + ": the OFF counts line declares " + std::to_string(nv_) + " vertices, but " +
             std::to_string(found) + " vertex lines follow it; only the first " + std::to_string(nv_) +
             " are read (is the counts line right?)");
  }
}

void OffParser::face(std::string_view line, std::vector<Triangle>& out) {
  Fields fields(line, kWhitespace);
  const std::uint64_t n = integer(fields, "face size");
  if (n < 3) fail("face with " + std::to_string(n) + " vertices (at least 3 needed)");
  polygon_.clear();
  for (std::uint64_t j = 0; j < n; ++j) {
    const std::uint64_t v = integer(fields, "vertex index");
    if (v >= nv_) {
      fail("vertex index " + std::to_string(v) + " out of range (" + std::to_string(nv_) +
           " vertices)");
    }
    polygon_.push_back(static_cast<PointId>(v));
  }
  fan_triangulate(polygon_, out);
}

}  // namespace

void read_off(const std::string& file, std::string_view data, PointSink& vertices, Faces faces) {
  OffParser(file, data).run(vertices, faces);
}

}  // namespace crust::io
