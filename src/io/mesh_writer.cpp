// write_mesh: binary PLY, ASCII OFF or Draco, written to a temporary file and renamed into
// place.
#include "crust/io/mesh_io.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>

#include "crust/util/atomic_file.hpp"
#include "crust/util/error.hpp"
#include "io/file_buffer.hpp"
#include "io/readers.hpp"

namespace crust {

namespace {

/// Collects bytes in memory and hands them to the stream in large blocks.
class BlockWriter {
 public:
  explicit BlockWriter(std::ofstream& out) : out_(out) { buffer_.reserve(kBlock + 64); }

  void text(std::string_view s) {
    if (s.size() >= kBlock) {  // large blocks go straight to the stream
      flush();
      if (out_) out_.write(s.data(), static_cast<std::streamsize>(s.size()));
      return;
    }
    buffer_.append(s);
    maybe_flush();
  }
  void number(double v) {
    std::array<char, 32> chars;
    const auto end = std::to_chars(chars.data(), chars.data() + chars.size(), v).ptr;
    text({chars.data(), static_cast<std::size_t>(end - chars.data())});
  }
  void number(std::uint64_t v) {
    std::array<char, 24> chars;
    const auto end = std::to_chars(chars.data(), chars.data() + chars.size(), v).ptr;
    text({chars.data(), static_cast<std::size_t>(end - chars.data())});
  }
  template <class T>
  void little_endian(T v) {
    auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(v);
    if constexpr (std::endian::native == std::endian::big) std::reverse(bytes.begin(), bytes.end());
    buffer_.append(bytes.data(), bytes.size());
    maybe_flush();
  }
  void flush() {  // after a failure the stream stays failed and write_mesh reports it
    if (out_) out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }

 private:
  static constexpr std::size_t kBlock = std::size_t{1} << 20;
  void maybe_flush() {
    if (buffer_.size() >= kBlock) flush();
  }

  std::ofstream& out_;
  std::string buffer_;
};

void write_ply(BlockWriter& w, const std::string&, const Mesh& mesh, const OutputParams& params) {
  const bool indexed = params.input_index && mesh.vertex_input_index.size() == mesh.vertices.size();
  bool wide = false;  // an index (or kNoInputIndex, written as -1) beyond uint32
  if (indexed) {
    for (const std::uint64_t i : mesh.vertex_input_index) wide = wide || (i != kNoInputIndex && i >= kNone);
  }
  w.text("ply\nformat binary_little_endian 1.0\ncomment written by crust\nelement vertex ");
  w.number(std::uint64_t{mesh.vertices.size()});
  w.text("\nproperty double x\nproperty double y\nproperty double z\n");
  if (indexed) w.text(wide ? "property double input_index\n" : "property uint input_index\n");
  w.text("element face ");
  w.number(std::uint64_t{mesh.triangles.size()});
  w.text("\nproperty list uchar int vertex_indices\nend_header\n");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3 p = mesh.origin + mesh.vertices[i];
    w.little_endian(p.x);
    w.little_endian(p.y);
    w.little_endian(p.z);
    if (!indexed) continue;
    const std::uint64_t index = mesh.vertex_input_index[i];
    if (wide) {
      w.little_endian(index == kNoInputIndex ? -1.0 : static_cast<double>(index));
    } else {
      w.little_endian(index == kNoInputIndex ? kNone : static_cast<std::uint32_t>(index));
    }
  }
  for (const Triangle& t : mesh.triangles) {
    w.little_endian(std::uint8_t{3});
    for (const PointId i : t) w.little_endian(static_cast<std::int32_t>(i));
  }
}

// Vertex lines ("<prefix>x y z") and face lines ("<prefix>i j k", indices + base) of the
// text formats.
void text_vertices(BlockWriter& w, const Mesh& mesh, const char* prefix) {
  for (const Vec3& v : mesh.vertices) {
    const Vec3 p = mesh.origin + v;
    w.text(prefix);
    w.number(p.x);
    w.text(" ");
    w.number(p.y);
    w.text(" ");
    w.number(p.z);
    w.text("\n");
  }
}

void text_faces(BlockWriter& w, const Mesh& mesh, const char* prefix, std::uint64_t base) {
  for (const Triangle& t : mesh.triangles) {
    w.text(prefix);
    for (int k = 0; k < 3; ++k) {
      if (k) w.text(" ");
      w.number(std::uint64_t{t[k]} + base);
    }
    w.text("\n");
  }
}

void write_off(BlockWriter& w, const std::string&, const Mesh& mesh, const OutputParams&) {
  w.text("OFF\n");
  w.number(std::uint64_t{mesh.vertices.size()});
  w.text(" ");
  w.number(std::uint64_t{mesh.triangles.size()});
  w.text(" 0\n");
  text_vertices(w, mesh, "");
  text_faces(w, mesh, "3 ", 0);
}

void write_obj(BlockWriter& w, const std::string&, const Mesh& mesh, const OutputParams&) {
  w.text("# crust\n");
  text_vertices(w, mesh, "v ");
  text_faces(w, mesh, "f ", 1);
}

void write_draco(BlockWriter& w, const std::string& file, Mesh& mesh, const OutputParams& params,
                 bool release) {
  w.text(io::encode_draco(file, mesh, params, release));
}

// The text and PLY writers only read the mesh.
template <void (*Write)(BlockWriter&, const std::string&, const Mesh&, const OutputParams&)>
void reading(BlockWriter& w, const std::string& file, Mesh& mesh, const OutputParams& params, bool) {
  Write(w, file, mesh, params);
}

/// `release`: the writer may free the mesh's arrays once it has what it needs.
using MeshWriter = void (*)(BlockWriter&, const std::string& file, Mesh&, const OutputParams&, bool release);

struct MeshFormat {
  std::string_view extension;
  MeshWriter write;
  double bytes_per_vertex;  // an upper estimate for a surface mesh (about 2 triangles per vertex)
};

// PLY: 24 B position + 4 B index + 2 x 13 B triangles; OFF/OBJ: about 3 x 25 digits per vertex
// and 2 x 30 per triangle; Draco at 14 bits: measured 2-4 B per vertex.
constexpr std::array<MeshFormat, 4> kFormats{{{".ply", reading<write_ply>, 56},
                                              {".off", reading<write_off>, 150},
                                              {".obj", reading<write_obj>, 150},
                                              {".drc", write_draco, 8}}};

const MeshFormat* find_format(const std::filesystem::path& path) {
  const std::string ext = io::lowercase_extension(path);
  for (const MeshFormat& f : kFormats) {
    if (f.extension == ext) return &f;
  }
  return nullptr;
}

void check_indices(const std::filesystem::path& path, const Mesh& mesh) {
  if (mesh.vertices.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw resource_error(path.string() + ": too many vertices for a mesh file");
  }
  for (const Triangle& t : mesh.triangles) {
    for (const PointId i : t) {
      if (i >= mesh.vertices.size()) {
        throw geometry_error(path.string() + ": triangle with vertex index " + std::to_string(i) +
                             " out of range (" + std::to_string(mesh.vertices.size()) +
                             " vertices)");
      }
    }
  }
}

}  // namespace

bool is_supported_mesh_format(const std::filesystem::path& path) {
  return find_format(path) != nullptr;
}

std::string supported_mesh_formats() {
  std::string list;
  for (const MeshFormat& f : kFormats) list += (list.empty() ? "" : ", ") + std::string(f.extension);
  return list;
}

std::uint64_t estimated_mesh_bytes(const std::filesystem::path& path, std::uint64_t vertices) {
  const MeshFormat* format = find_format(path);
  return format ? static_cast<std::uint64_t>(format->bytes_per_vertex * static_cast<double>(vertices)) + 4096 : 0;
}

namespace {

const MeshFormat& format_or_throw(const std::filesystem::path& path) {
  const MeshFormat* format = find_format(path);
  if (!format) {
    throw input_error(path.string(), "unsupported output format '" + io::lowercase_extension(path) +
                                         "' (supported: " + supported_mesh_formats() + ")");
  }
  return *format;
}

/// Writes `mesh` in `format` into `temp`, the temporary of an AtomicOutput for `path`.
void write_into(const MeshFormat& format, const std::filesystem::path& path, const std::filesystem::path& temp,
                Mesh& mesh, const OutputParams& params, bool release) {
  check_indices(path, mesh);
  std::ofstream out(temp, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw resource_error(path.string() + ": cannot create the output file (" +
                         std::strerror(errno) + ")");
  }
  BlockWriter writer(out);
  format.write(writer, path.string(), mesh, params, release);
  writer.flush();
  out.close();
  if (out.fail()) {
    throw resource_error(path.string() + ": writing failed (" + std::strerror(errno) +
                         "); is the disk full?");
  }
}

}  // namespace

void write_mesh(const std::filesystem::path& path, const Mesh& mesh, const OutputParams& params) {
  const MeshFormat& format = format_or_throw(path);  // before a temporary exists
  AtomicOutput output(path);
  write_into(format, path, output.temp_path(), const_cast<Mesh&>(mesh), params, false);  // release = false: only read
  output.commit();
}

void write_mesh(const std::filesystem::path& path, Mesh&& mesh, const OutputParams& params) {
  const MeshFormat& format = format_or_throw(path);
  AtomicOutput output(path);
  write_into(format, path, output.temp_path(), mesh, params, true);
  mesh = {};
  output.commit();
}

void write_mesh(const AtomicOutput& output, Mesh&& mesh, const OutputParams& params) {
  write_into(format_or_throw(output.target()), output.target(), output.temp_path(), mesh, params, true);
  mesh = {};
}

void write_mesh(const AtomicOutput& output, const Mesh& mesh, const OutputParams& params) {
  write_into(format_or_throw(output.target()), output.target(), output.temp_path(), const_cast<Mesh&>(mesh), params,
             false);
}

}  // namespace crust
