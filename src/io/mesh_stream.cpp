// The triangles of a mesh file as a stream (see mesh_stream.hpp).
#include "crust/io/mesh_stream.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/io/tileset.hpp"
#include "crust/util/error.hpp"
#include "io/file_buffer.hpp"
#include "io/mapped_file.hpp"
#include "io/ply_header.hpp"
#include "io/ply_sources.hpp"
#include "io/readers.hpp"

namespace crust {

namespace {

bool is_binary_ply(const std::filesystem::path& path, io::PlyHeader* header) {
  if (io::lowercase_extension(path) != ".ply") return false;
  const io::MappedFile map(path);
  const std::string_view data(static_cast<const char*>(map.data()), map.size());
  io::PlyHeader h = io::parse_ply_header(path.string(), data);
  if (h.format == io::PlyFormat::ascii) return false;
  if (header) *header = std::move(h);
  return true;
}

void stream_binary_ply(const std::filesystem::path& path, const io::PlyHeader& h, const TriangleVisitor& visit) {
  const std::string file = path.string();
  const io::MappedFile map(path);
  map.advise(io::MappedFile::Advice::sequential);
  const std::string_view data(static_cast<const char*>(map.data()), map.size());
  io::BinarySource src(data, h.data_offset, h.format == io::PlyFormat::binary_big_endian);
  const char* vertex_data = nullptr;
  const io::PlyElement* vertex_element = nullptr;
  std::size_t offset[3] = {0, 0, 0};
  for (const io::PlyElement& e : h.elements) {
    if (e.name == "vertex") {
      if (e.has_lists()) throw input_error(file, "vertex element with list properties");
      for (int c = 0; c < 3; ++c) {
        const int p = e.find(std::string(1, static_cast<char>('x' + c)));
        if (p < 0) throw input_error(file, "vertex element without x, y, z");
        for (int i = 0; i < p; ++i) offset[c] += io::type_size(e.properties[static_cast<std::size_t>(i)].type);
      }
      vertex_element = &e;
      vertex_data = src.take(e.record_size() * e.count);
      if (!vertex_data && e.count > 0) throw input_error(file, "truncated in the vertex element");
    } else if (e.name == "face") {
      if (!vertex_element) throw input_error(file, "faces before the vertices");
      const int list = std::max(e.find("vertex_indices"), e.find("vertex_index"));
      if (list < 0) throw input_error(file, "face element without vertex_indices");
      const std::size_t size = vertex_element->record_size();
      const auto& props = vertex_element->properties;
      const auto position = [&](std::uint64_t v) {
        const char* r = vertex_data + v * size;
        double xyz[3];
        for (int c = 0; c < 3; ++c) {
          const int p = vertex_element->find(std::string(1, static_cast<char>('x' + c)));
          xyz[c] = src.decode(r + offset[c], props[static_cast<std::size_t>(p)].type);
        }
        const Vec3 at{xyz[0], xyz[1], xyz[2]};
        if (!is_finite(at)) throw input_error(file, "vertex " + std::to_string(v) + " is not finite");
        return at;
      };
      std::vector<std::uint64_t> polygon;
      for (std::uint64_t f = 0; f < e.count; ++f) {
        for (std::size_t p = 0; p < e.properties.size(); ++p) {
          const io::PlyProperty& prop = e.properties[p];
          double n = 0;
          if (!prop.is_list) {
            if (!src.value(prop.type, n)) throw input_error(file, "truncated at face " + std::to_string(f));
            continue;
          }
          if (!src.value(prop.count_type, n)) throw input_error(file, "truncated at face " + std::to_string(f));
          if (static_cast<int>(p) == list && n < 3)  // as the reading in memory says it
            throw input_error(file, "face " + std::to_string(f) + " has " + std::to_string(static_cast<long long>(n)) +
                                        " vertices (at least 3 needed)");
          polygon.clear();
          for (std::uint64_t k = 0; k < static_cast<std::uint64_t>(n); ++k) {
            double index = 0;
            if (!src.value(prop.type, index)) throw input_error(file, "truncated at face " + std::to_string(f));
            if (static_cast<int>(p) != list) continue;
            if (!(index >= 0) || index >= static_cast<double>(vertex_element->count))
              throw input_error(file, "face " + std::to_string(f) + " refers to a missing vertex");
            polygon.push_back(static_cast<std::uint64_t>(index));
          }
          for (std::size_t k = 2; k < polygon.size(); ++k) {  // a fan
            const std::array<std::uint64_t, 3> keys{polygon[0], polygon[k - 1], polygon[k]};
            visit(keys, {position(keys[0]), position(keys[1]), position(keys[2])});
          }
        }
      }
    } else {
      if (e.has_lists()) return;  // an element of its own after the faces: nothing more for us
      if (src.skip_records(e.record_size(), e.count) != e.count) throw input_error(file, "truncated in " + e.name);
    }
  }
}

/// The key of a tileset's grid point p: exact when the grid indices fit 21 bits per axis.
struct GridKeys {
  Vec3 low;
  double step;
  bool exact;
  std::uint64_t operator()(const Vec3& p) const {
    std::int64_t i[3] = {std::llround((p.x - low.x) / step), std::llround((p.y - low.y) / step),
                         std::llround((p.z - low.z) / step)};
    if (exact) return static_cast<std::uint64_t>(i[0]) | static_cast<std::uint64_t>(i[1]) << 21 | static_cast<std::uint64_t>(i[2]) << 42;
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (const std::int64_t x : i) {
      std::uint64_t z = static_cast<std::uint64_t>(x) + h;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
      h = z ^ (z >> 31);
    }
    return h;
  }
};

void stream_tileset(const std::filesystem::path& path, const TriangleVisitor& visit) {
  const double step = tileset_position_step(path);
  const Bounds box = tileset_bounds(path);
  GridKeys keys{{}, step > 0 ? step : 1e-9, false};
  const auto below = [&](double x) { return (std::floor(x / keys.step) - 1) * keys.step; };  // a grid point
  keys.low = {below(box.min.x), below(box.min.y), below(box.min.z)};
  const Vec3 size = box.max - box.min;
  keys.exact = step > 0 && std::max({size.x, size.y, size.z}) / keys.step + 4 < double(1 << 21);
  for_each_tile(path, [&](const std::vector<Vec3>& positions, const std::vector<Triangle>& faces) {
    std::vector<std::uint64_t> key(positions.size());
    for (std::size_t v = 0; v < positions.size(); ++v) key[v] = keys(positions[v]);
    for (const Triangle& t : faces)
      visit({key[t[0]], key[t[1]], key[t[2]]}, {positions[t[0]], positions[t[1]], positions[t[2]]});
  });
}

}  // namespace

MeshStreamInfo mesh_stream_info(const std::filesystem::path& path) {
  MeshStreamInfo info;
  if (is_tileset_path(path)) {
    info.triangles = tileset_faces(path);
    info.streams = true;
    return info;
  }
  io::PlyHeader h;
  if (is_binary_ply(path, &h)) {
    for (const io::PlyElement& e : h.elements) {
      if (e.name == "vertex") info.vertices = e.count;
      if (e.name == "face") info.triangles = e.count;
    }
    info.streams = true;
  }
  return info;
}

void stream_mesh_triangles(const std::filesystem::path& path, const TriangleVisitor& visit) {
  if (is_tileset_path(path)) return stream_tileset(path, visit);
  io::PlyHeader h;
  if (is_binary_ply(path, &h)) return stream_binary_ply(path, h, visit);
  const Mesh mesh = read_mesh(path);
  for (const Triangle& t : mesh.triangles)
    visit({t[0], t[1], t[2]},
          {mesh.origin + mesh.vertices[t[0]], mesh.origin + mesh.vertices[t[1]], mesh.origin + mesh.vertices[t[2]]});
}

}  // namespace crust
