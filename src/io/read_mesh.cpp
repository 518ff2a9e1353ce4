// read_mesh: a .ply, .off, .obj or .drc mesh, recentred on the bounding-box centre of its vertices.
#include "crust/io/mesh_io.hpp"
#include "crust/io/tileset.hpp"

#include <string>

#include "crust/util/error.hpp"
#include "io/file_buffer.hpp"
#include "io/readers.hpp"

namespace crust {

namespace {

struct RawMesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
};

RawMesh read_raw(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string ext = io::lowercase_extension(path);
  if (ext != ".ply" && ext != ".off" && ext != ".obj" && ext != ".drc") {
    throw input_error(file,
                      "cannot read a mesh from '" + ext + "' (supported: .ply, .off, .obj, .drc)");
  }
  const io::FileBuffer buffer = io::load_file(path);
  const auto reader = ext == ".obj"   ? io::read_obj
                      : ext == ".drc" ? io::read_draco
                      : ext == ".ply" ? io::read_ply
                                      : io::read_off;
  io::PointSink vertices;
  RawMesh raw;
  reader(file, buffer.view(), vertices, &raw.triangles);
  raw.vertices = vertices.take();
  return raw;
}

}  // namespace

Mesh read_mesh(const std::filesystem::path& path) {
  if (is_tileset_path(path)) return read_tileset(path);
  RawMesh raw = read_raw(path);
  Bounds bounds;
  for (std::size_t i = 0; i < raw.vertices.size(); ++i) {
    if (!is_finite(raw.vertices[i])) {
      throw input_error(path.string(), "vertex " + std::to_string(i) + " is not finite");
    }
    bounds.extend(raw.vertices[i]);
  }
  Mesh mesh;
  mesh.origin = bounds.empty() ? Vec3{} : bounds.centre();
  for (Vec3& v : raw.vertices) v -= mesh.origin;
  mesh.vertices = std::move(raw.vertices);
  mesh.triangles = std::move(raw.triangles);
  return mesh;
}

Vec3 mesh_position_offset(const std::filesystem::path& path) {
  if (io::lowercase_extension(path) != ".drc") return {};
  const io::FileBuffer buffer = io::load_file(path);
  return io::read_draco_origin(path.string(), buffer.view());
}

double mesh_position_step(const std::filesystem::path& path) {
  if (is_tileset_path(path)) return tileset_position_step(path);
  if (io::lowercase_extension(path) != ".drc") return 0;
  const io::FileBuffer buffer = io::load_file(path);
  return io::read_draco_position_step(path.string(), buffer.view());
}

}  // namespace crust
