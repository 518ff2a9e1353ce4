// PLY reading: the header (ply_header.cpp) says what is where; the element readers below
// take x, y, z from 'vertex', the index lists from 'face', and skip everything else.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "crust/util/error.hpp"
#include "io/ply_header.hpp"
#include "io/ply_sources.hpp"
#include "io/readers.hpp"
#include "io/text_scan.hpp"

namespace crust::io {

namespace {

/// Where the wanted data sit in the header.
struct PlyPlan {
  const PlyElement* vertex = nullptr;
  std::array<int, 3> xyz{-1, -1, -1};
  const PlyElement* face = nullptr;  // only when faces are wanted
  int face_list = -1;
};

std::string plural(const PlyElement& e) {
  return e.name == "vertex" ? "vertices" : "'" + e.name + "' elements";
}
std::string singular(const PlyElement& e) {
  return e.name == "vertex" ? "vertex" : "'" + e.name + "' element";
}

/// Where x, y, z sit in a binary vertex record of fixed size.
struct FixedVertex {
  std::array<std::size_t, 3> offset{};
  std::array<PlyType, 3> type{};
  std::size_t size = 0;
  template <class Source>
  Vec3 point(const Source& src, const char* record) const {
    return {src.decode(record + offset[0], type[0]), src.decode(record + offset[1], type[1]),
            src.decode(record + offset[2], type[2])};
  }
};

FixedVertex fixed_vertex(const PlyPlan& plan) {
  const PlyElement& e = *plan.vertex;
  FixedVertex v;
  for (std::size_t c = 0; c < 3; ++c) {
    const auto p = static_cast<std::size_t>(plan.xyz[c]);
    v.type[c] = e.properties[p].type;
    for (std::size_t i = 0; i < p; ++i) v.offset[c] += type_size(e.properties[i].type);
  }
  v.size = e.record_size();
  return v;
}

template <class Source>
class ElementReader {
 public:
  ElementReader(const std::string& file, Source source) : file_(file), src_(std::move(source)) {}

  /// Records [first, last) of the vertex element, the source at the first (ASCII shares).
  void read_vertices(const PlyPlan& plan, PointSink& out, std::uint64_t first = 0,
                     std::uint64_t last = std::numeric_limits<std::uint64_t>::max());
  void read_faces(const PlyPlan& plan, std::vector<Triangle>& out);
  void read_fixed_vertices(const PlyPlan& plan, PointSink& out);
  void skip_element(const PlyElement& e);
  /// After the last element (`last`: the last one with records): data that follow are
  /// ignored, with a warning (the header's count may be too small).
  void warn_trailing(const PlyElement& last, const PointSink& log) const {
    if (src_.rest_is_blank()) return;
    const std::string what = Source::kBinary ? " bytes after " : " lines after ";
    log.warn(file_ + ": the" + what + src_.where() + " are ignored: the header declares " +
             std::to_string(last.count) + " " + plural(last) + " and they end there");
  }

 private:
  [[noreturn]] void truncated(const PlyElement& e, std::uint64_t k) const {
    throw input_error(file_, "truncated: expected " + std::to_string(e.count) + " " + plural(e) +
                                 ", file ends in " + singular(e) + " " + std::to_string(k) +
                                 " at " + src_.where());
  }
  bool skip_property(const PlyProperty& p) {
    if (!p.is_list) return src_.skip(p.type, 1);
    std::uint64_t n = 0;
    return list_count(p, n) && src_.skip(p.type, n);
  }
  bool list_count(const PlyProperty& p, std::uint64_t& n) {
    double v = 0;
    if (!src_.value(p.count_type, v)) return false;
    if (!(v >= 0) || v != std::floor(v) || v > 1e9) {
      throw input_error(
          file_, "bad list length " + number_text(v) + " of '" + p.name + "' at " + src_.where());
    }
    n = static_cast<std::uint64_t>(v);
    return true;
  }
  bool read_polygon(const PlyProperty& p, std::uint64_t vertex_count, std::uint64_t k);

  const std::string& file_;
  Source src_;
  std::vector<PointId> polygon_;
};

template <class Source>
void ElementReader<Source>::read_vertices(const PlyPlan& plan, PointSink& out, std::uint64_t first, std::uint64_t last) {
  const PlyElement& e = *plan.vertex;
  last = std::min<std::uint64_t>(last, e.count);
  const std::size_t min_bytes = std::max<std::size_t>(1, Source::kBinary ? e.record_size() : 6);
  out.expect(std::min<std::uint64_t>(last - first, src_.remaining() / min_bytes));
  if constexpr (Source::kBinary) {
    if (!e.has_lists()) return read_fixed_vertices(plan, out);
  }
  std::vector<int> role(e.properties.size(), -1);
  for (int c = 0; c < 3; ++c) role[static_cast<std::size_t>(plan.xyz[c])] = c;
  for (std::uint64_t k = first; k < last; ++k) {
    if (!src_.begin_record(e)) truncated(e, k);
    std::array<double, 3> c{};
    for (std::size_t i = 0; i < role.size(); ++i) {
      const PlyProperty& p = e.properties[i];
      const bool ok = role[i] >= 0 ? src_.value(p.type, c[static_cast<std::size_t>(role[i])])
                                   : skip_property(p);
      if (!ok) truncated(e, k);
    }
    src_.end_record();
    out.add({c[0], c[1], c[2]});
  }
}

/// Binary records of fixed size: x, y, z sit at fixed offsets, the rest is stepped over.
template <class Source>
void ElementReader<Source>::read_fixed_vertices(const PlyPlan& plan, PointSink& out) {
  const PlyElement& e = *plan.vertex;
  const FixedVertex v = fixed_vertex(plan);
  for (std::uint64_t k = 0; k < e.count; ++k) {
    const char* record = src_.take(v.size);
    if (record == nullptr) truncated(e, k);
    out.add(v.point(src_, record));
  }
}

template <class Source>
void ElementReader<Source>::read_faces(const PlyPlan& plan, std::vector<Triangle>& out) {
  const PlyElement& e = *plan.face;
  const auto list = static_cast<std::size_t>(plan.face_list);
  out.reserve(std::min<std::uint64_t>(e.count, src_.remaining() / 4));
  for (std::uint64_t k = 0; k < e.count; ++k) {
    if (!src_.begin_record(e)) truncated(e, k);
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const bool ok = i == list ? read_polygon(e.properties[i], plan.vertex->count, k)
                                : skip_property(e.properties[i]);
      if (!ok) truncated(e, k);
    }
    src_.end_record();
    fan_triangulate(polygon_, out);
  }
}

template <class Source>
bool ElementReader<Source>::read_polygon(const PlyProperty& p, std::uint64_t vertex_count,
                                         std::uint64_t k) {
  std::uint64_t n = 0;
  if (!list_count(p, n)) return false;
  if (n < 3) {
    throw input_error(file_, "face " + std::to_string(k) + " has " + std::to_string(n) +
                                 " vertices (at least 3 needed) at " + src_.where());
  }
  polygon_.clear();
  for (std::uint64_t j = 0; j < n; ++j) {
    double v = 0;
    if (!src_.value(p.type, v)) return false;
    if (!(v >= 0 && v < static_cast<double>(vertex_count)) || v != std::floor(v)) {
      throw input_error(file_, "face " + std::to_string(k) + ": vertex index " + number_text(v) +
                                   " out of range (" + std::to_string(vertex_count) +
                                   " vertices) at " + src_.where());
    }
    polygon_.push_back(static_cast<PointId>(v));
  }
  return true;
}

template <class Source>
void ElementReader<Source>::skip_element(const PlyElement& e) {
  if (e.properties.empty()) return;  // records without data (fuzzing: a count of 10^13 looped for hours)
  if constexpr (Source::kBinary) {
    if (!e.has_lists()) {
      const std::uint64_t complete = src_.skip_records(e.record_size(), e.count);
      if (complete < e.count) truncated(e, complete);
      return;
    }
  }
  for (std::uint64_t k = 0; k < e.count; ++k) {
    if (!src_.begin_record(e)) truncated(e, k);
    for (const PlyProperty& p : e.properties) {
      if (!skip_property(p)) truncated(e, k);
    }
    src_.end_record();
  }
}

PlyPlan make_plan(const std::string& file, const PlyHeader& header, bool faces) {
  PlyPlan plan;
  for (const PlyElement& e : header.elements) {
    if (!plan.vertex && e.name == "vertex") plan.vertex = &e;
    if (!plan.face && e.name == "face" && faces) plan.face = &e;
  }
  if (!plan.vertex) throw input_error(file, "no 'vertex' element in the PLY header");
  for (int c = 0; c < 3; ++c) {
    const char* name = c == 0 ? "x" : (c == 1 ? "y" : "z");
    const int i = plan.vertex->find(name);
    if (i < 0 || plan.vertex->properties[static_cast<std::size_t>(i)].is_list) {
      throw input_error(file,
                        std::string("the 'vertex' element has no scalar property '") + name + "'");
    }
    plan.xyz[static_cast<std::size_t>(c)] = i;
  }
  if (plan.face) {
    if (plan.vertex->count > kNone) throw input_error(file, "too many vertices for a mesh");
    plan.face_list = plan.face->find("vertex_indices");
    if (plan.face_list < 0) plan.face_list = plan.face->find("vertex_index");
    const auto list = static_cast<std::size_t>(plan.face_list);
    if (plan.face_list < 0 || !plan.face->properties[list].is_list) {
      throw input_error(file, "the 'face' element has no 'vertex_indices' list");
    }
  }
  return plan;
}

template <class Source>
void read_elements(const std::string& file, const PlyHeader& header, const PlyPlan& plan,
                   Source source, PointSink& vertices, Faces faces) {
  ElementReader<Source> reader(file, std::move(source));
  bool vertices_done = false;
  bool faces_done = plan.face == nullptr;
  const PlyElement* last = &header.elements.front();  // the last one with records
  for (const PlyElement& e : header.elements) {
    if (e.count == 0) continue;
    if (vertices_done && faces_done) return;  // nothing wanted follows
    last = &e;
    if (&e == plan.vertex) {
      reader.read_vertices(plan, vertices);
      vertices_done = true;
    } else if (&e == plan.face) {
      reader.read_faces(plan, *faces);
      faces_done = true;
    } else {
      reader.skip_element(e);
    }
  }
  reader.warn_trailing(*last, vertices);
}

}  // namespace

void read_ply(const std::string& file, std::string_view data, PointSink& vertices, Faces faces) {
  const PlyHeader header = parse_ply_header(file, data);
  const PlyPlan plan = make_plan(file, header, faces != nullptr);
  if (header.format == PlyFormat::ascii) {
    return read_elements(file, header, plan,
                         AsciiSource(file, data.substr(header.data_offset), header.header_lines),
                         vertices, faces);
  }
  const bool big = header.format == PlyFormat::binary_big_endian;
  read_elements(file, header, plan, BinarySource(data, header.data_offset, big), vertices, faces);
}

namespace {

/// ASCII PLY: the bytes [begin, end) holding vertex records [first, last), and the lines
/// before `begin`.
struct AsciiRange {
  std::size_t begin = 0, end = 0, lines_before = 0;
};

/// A record is one non-blank line (as AsciiSource reads them), after the records of the
/// elements before the vertices (an element without properties takes none). nullopt when the
/// file holds fewer records than the header declares up to the last vertex: part 0 then reads
/// it whole, for the whole read's error.
std::optional<AsciiRange> ascii_vertex_range(std::string_view data, const PlyHeader& header, const PlyElement& vertex,
                                             std::uint64_t first, std::uint64_t last) {
  std::uint64_t skip = 0;
  for (const PlyElement& e : header.elements) {
    if (&e == &vertex) break;
    if (e.count > data.size()) return std::nullopt;  // more records than bytes
    if (!e.properties.empty()) skip += e.count;
  }
  if (vertex.count > data.size() || skip > data.size()) return std::nullopt;
  const std::uint64_t total = skip + vertex.count;
  AsciiRange r{header.data_offset, header.data_offset, header.header_lines};
  std::uint64_t records = 0;
  std::size_t pos = header.data_offset, lines = header.header_lines;
  while (records < total && pos < data.size()) {
    const std::size_t newline = data.find('\n', pos);
    const std::size_t next = newline == std::string_view::npos ? data.size() : newline + 1;
    std::string_view line = data.substr(pos, (newline == std::string_view::npos ? data.size() : newline) - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = next, ++lines;
    if (line.find_first_not_of(kWhitespace) == std::string_view::npos) continue;
    ++records;
    if (records == skip + first) r.begin = pos, r.lines_before = lines;
    if (records == skip + last) r.end = pos;
  }
  if (records < total) return std::nullopt;
  return r;
}

}  // namespace

namespace {

/// The last element with records (read_elements' `last`), or null.
const PlyElement* last_with_records(const PlyHeader& header) {
  const PlyElement* last = nullptr;
  for (const PlyElement& e : header.elements)
    if (e.count > 0) last = &e;
  return last;
}

}  // namespace

bool read_ply_share(const std::string& file, std::string_view data, const ReadShare& share, PointSink& vertices) {
  const PlyHeader header = parse_ply_header(file, data);
  const PlyPlan plan = make_plan(file, header, false);
  const PlyElement& e = *plan.vertex;
  const std::uint64_t first = share_begin(e.count, share, share.part);
  const std::uint64_t last = share_begin(e.count, share, share.part + 1);
  // What follows the vertex records is the last share's to warn of, when they are the last
  // records of the file, as read_elements does (the header's count may be too small).
  const bool warn_after = share.part + 1 == share.parts && last_with_records(header) == &e;
  if (header.format == PlyFormat::ascii) {
    const std::optional<AsciiRange> r = ascii_vertex_range(data, header, e, first, last);
    if (!r) return false;
    const std::size_t end = warn_after ? data.size() : r->end;
    ElementReader<AsciiSource> reader(file, AsciiSource(file, data.substr(r->begin, end - r->begin), r->lines_before));
    reader.read_vertices(plan, vertices, first, last);
    if (warn_after) reader.warn_trailing(e, vertices);
    return true;
  }
  if (e.has_lists()) return false;
  std::uint64_t offset = header.data_offset;  // of the first vertex record
  for (const PlyElement& before : header.elements) {
    if (&before == &e) break;
    const std::size_t size = before.record_size();
    if (before.has_lists() || offset > data.size() || (size > 0 && before.count > (data.size() - offset) / size))
      return false;
    offset += before.count * size;
  }
  const FixedVertex v = fixed_vertex(plan);
  if (v.size == 0 || offset > data.size() || e.count > (data.size() - offset) / v.size) return false;
  const BinarySource src(data, 0, header.format == PlyFormat::binary_big_endian);
  vertices.expect(last - first);
  for (std::uint64_t k = first; k < last; ++k) vertices.add(v.point(src, data.data() + offset + k * v.size));
  if (warn_after) {
    const bool big = header.format == PlyFormat::binary_big_endian;
    ElementReader<BinarySource>(file, BinarySource(data, offset + e.count * v.size, big)).warn_trailing(e, vertices);
  }
  return true;
}

}  // namespace crust::io
