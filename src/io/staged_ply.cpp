// The binary PLY of a staged mesh (staged_ply.hpp, write_staged_ply in staged_mesh.hpp):
// double positions, the input index when asked for, triangles as uchar-counted int32 lists.
#include "io/staged_ply.hpp"

#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>

#include "crust/util/error.hpp"
#include "crust/util/types.hpp"
#include "io/mapped_file.hpp"
#include "io/staged_records.hpp"

namespace crust::io {

static_assert(std::endian::native == std::endian::little, "the staged PLY writer copies native records");

StagedPlyLayout staged_ply_layout(std::uint64_t vertices, std::uint64_t faces, bool wide, const OutputParams& params) {
  StagedPlyLayout l;
  l.vertices = vertices, l.faces = faces;
  l.indexed = params.input_index, l.wide = wide;
  l.header = "ply\nformat binary_little_endian 1.0\ncomment written by crust\nelement vertex " + std::to_string(vertices) +
             "\nproperty double x\nproperty double y\nproperty double z\n";
  l.vertex_bytes = 3 * sizeof(double);
  if (l.indexed) {
    l.header += wide ? "property double input_index\n" : "property uint input_index\n";
    l.vertex_bytes += wide ? sizeof(double) : sizeof(std::uint32_t);
  }
  // int32 numbers as write_mesh gives them; beyond them the same bits read as uint32.
  const bool beyond_int = vertices > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max());
  l.header += "element face " + std::to_string(faces) + "\nproperty list uchar " + (beyond_int ? "uint" : "int") +
              " vertex_indices\nend_header\n";
  return l;
}

void append_ply_vertices(const StagedPlyLayout& layout, std::span<const StagedVertex> vertices, std::string& out) {
  const std::size_t at = out.size();
  out.resize(at + vertices.size() * layout.vertex_bytes);
  char* p = out.data() + at;
  for (const StagedVertex& v : vertices) {
    std::memcpy(p, &v.x, 3 * sizeof(double));
    p += 3 * sizeof(double);
    if (!layout.indexed) continue;
    if (layout.wide) {
      const double index = v.input_index == kNoInputIndex ? -1.0 : static_cast<double>(v.input_index);
      std::memcpy(p, &index, sizeof index);
      p += sizeof index;
    } else {
      const std::uint32_t index = v.input_index == kNoInputIndex ? kNone : static_cast<std::uint32_t>(v.input_index);
      std::memcpy(p, &index, sizeof index);
      p += sizeof index;
    }
  }
}

void append_ply_faces(std::span<const StagedFace> faces, std::uint64_t first_vertex, std::string& out) {
  const std::size_t at = out.size();
  out.resize(at + faces.size() * StagedPlyLayout::kFaceBytes);
  char* p = out.data() + at;
  for (const StagedFace& f : faces) {
    *p++ = 3;
    for (const std::uint32_t i : f.v) {
      const auto k = static_cast<std::uint32_t>(i + first_vertex);
      std::memcpy(p, &k, sizeof k);
      p += sizeof k;
    }
  }
}

Mesh read_staged_ply(const std::filesystem::path& path, const StagedPlyLayout& layout) {
  const MappedFile map(path);
  const auto* bytes = static_cast<const char*>(map.data());
  if (map.size() != layout.file_bytes() || std::string_view(bytes, layout.header.size()) != layout.header)
    throw input_error(path.string(), "not the mesh of " + std::to_string(layout.vertices) + " vertices and " +
                                         std::to_string(layout.faces) + " triangles written");
  Mesh mesh;
  mesh.vertices.resize(layout.vertices);
  if (layout.indexed) mesh.vertex_input_index.resize(layout.vertices);
  const char* p = bytes + layout.header.size();
  for (std::uint64_t v = 0; v < layout.vertices; ++v, p += layout.vertex_bytes) {
    std::memcpy(&mesh.vertices[v], p, 3 * sizeof(double));
    if (!layout.indexed) continue;
    if (layout.wide) {
      double index = 0;
      std::memcpy(&index, p + 3 * sizeof(double), sizeof index);
      mesh.vertex_input_index[v] = index < 0 ? kNoInputIndex : static_cast<std::uint64_t>(index);
    } else {
      std::uint32_t index = 0;
      std::memcpy(&index, p + 3 * sizeof(double), sizeof index);
      mesh.vertex_input_index[v] = index == kNone ? kNoInputIndex : index;
    }
  }
  mesh.triangles.resize(layout.faces);
  for (std::uint64_t f = 0; f < layout.faces; ++f, p += StagedPlyLayout::kFaceBytes) {
    std::uint32_t v[3];
    std::memcpy(v, p + 1, sizeof v);
    for (const std::uint32_t i : v)
      if (*p != 3 || i >= layout.vertices) throw input_error(path.string(), "triangle " + std::to_string(f) + " is malformed");
    mesh.triangles[f] = {v[0], v[1], v[2]};
  }
  return mesh;
}

}  // namespace crust::io

namespace crust {

void write_staged_ply(const std::filesystem::path& path, const StagedMesh& staged, const OutputParams& params) {
  const io::MappedFile vmap(staged.vertices), fmap(staged.faces);
  const auto vertices = io::staged_records<StagedVertex>(vmap, staged.vertex_count, staged.vertices);
  const auto faces = io::staged_records<StagedFace>(fmap, staged.face_count, staged.faces);
  vmap.advise(io::MappedFile::Advice::sequential);
  fmap.advise(io::MappedFile::Advice::sequential);
  const io::StagedPlyLayout layout = io::staged_ply_layout(staged.vertex_count, staged.face_count, staged.wide_index, params);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(layout.header.data(), static_cast<std::streamsize>(layout.header.size()));
  constexpr std::size_t kRecordsPerBlock = std::size_t{1} << 16;
  std::string block;
  for (std::size_t at = 0; at < vertices.size(); at += kRecordsPerBlock) {
    block.clear();
    io::append_ply_vertices(layout, vertices.subspan(at, std::min(kRecordsPerBlock, vertices.size() - at)), block);
    out.write(block.data(), static_cast<std::streamsize>(block.size()));
  }
  for (std::size_t at = 0; at < faces.size(); at += kRecordsPerBlock) {
    block.clear();
    io::append_ply_faces(faces.subspan(at, std::min(kRecordsPerBlock, faces.size() - at)), 0, block);
    out.write(block.data(), static_cast<std::streamsize>(block.size()));
  }
  out.close();
  if (out.fail()) throw resource_error(path.string() + ": writing the mesh failed (" + std::strerror(errno) + ")");
}

}  // namespace crust
