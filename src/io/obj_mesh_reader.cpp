// Wavefront OBJ meshes (ASCII): `v` lines give the vertices, `f` lines the polygons; every
// other statement (vt, vn, g, o, s, usemtl, mtllib, l, p, ...) and '#' comments are ignored.
#include <array>
#include <string>

#include "crust/util/error.hpp"
#include "io/readers.hpp"
#include "io/text_scan.hpp"

namespace crust::io {

namespace {

class ObjParser {
 public:
  ObjParser(const std::string& file, std::string_view data) : file_(file), lines_(data) {}

  void run(PointSink& vertices, Faces faces);

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw input_error(file_, "line " + std::to_string(lines_.line_number()) + ": " + what);
  }
  Vec3 vertex(Fields& fields);
  void face(Fields& fields, std::vector<Triangle>& out);
  PointId index(std::string_view entry);
  void check_indices(const std::vector<Triangle>& triangles) const;

  const std::string& file_;
  LineReader lines_;
  std::vector<PointId> polygon_;
  std::size_t vertices_ = 0;  // read so far (negative indices count back from here)
};

void ObjParser::run(PointSink& vertices, Faces faces) {
  std::string_view line;
  while (lines_.next(line)) {
    Fields fields(trim(line.substr(0, line.find('#'))), kWhitespace);
    std::string_view keyword;
    if (!fields.next(keyword)) continue;
    if (keyword == "v") {
      vertices.add(vertex(fields));
      ++vertices_;
    } else if (keyword == "f" && faces) {
      face(fields, *faces);
    }
  }
  if (faces) check_indices(*faces);
}

Vec3 ObjParser::vertex(Fields& fields) {
  std::array<double, 3> c{};
  std::string_view token;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!fields.next(token)) fail("expected three numbers after 'v', found only " + std::to_string(i));
    if (!parse_double(token, c[i])) fail("'" + std::string(token.substr(0, 40)) + "' is not a number");
  }
  return {c[0], c[1], c[2]};
}

void ObjParser::face(Fields& fields, std::vector<Triangle>& out) {
  polygon_.clear();
  std::string_view entry;
  while (fields.next(entry)) polygon_.push_back(index(entry));
  if (polygon_.size() < 3) fail("face with " + std::to_string(polygon_.size()) + " vertices (at least 3 needed)");
  fan_triangulate(polygon_, out);
}

/// The vertex of one face entry ("i", "i/t", "i//n" or "i/t/n"), 0-based.
PointId ObjParser::index(std::string_view entry) {
  std::string_view digits = entry.substr(0, entry.find('/'));
  const bool negative = digits.starts_with('-');
  if (negative) digits.remove_prefix(1);
  std::uint64_t v = 0;
  if (!parse_uint(digits, v) || v == 0) fail("bad vertex index '" + std::string(entry.substr(0, 40)) + "'");
  if (negative && v > vertices_) {
    fail("vertex index -" + std::to_string(v) + " reaches before the first vertex");
  }
  const std::uint64_t zero_based = negative ? vertices_ - v : v - 1;
  if (zero_based >= kNone) fail("vertex index too large");
  return static_cast<PointId>(zero_based);
}

/// Positive indices may name vertices defined later in the file: checked once at the end.
void ObjParser::check_indices(const std::vector<Triangle>& triangles) const {
  for (const Triangle& t : triangles)
    for (const PointId v : t)
      if (v >= vertices_) {
        throw input_error(file_, "vertex index " + std::to_string(v + 1) + " out of range (" +
                                     std::to_string(vertices_) + " vertices)");
      }
}

}  // namespace

void read_obj(const std::string& file, std::string_view data, PointSink& vertices, Faces faces) {
  ObjParser(file, data).run(vertices, faces);
}

}  // namespace crust::io
