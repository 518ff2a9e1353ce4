// The staged mesh (see staged_mesh.hpp): buffered appends through PositionedFile, read back
// through read-only mappings, exact positions through a writable mapping.
#include "crust/io/staged_mesh.hpp"

#include <algorithm>
#include <cerrno>
#include <bit>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "crust/util/error.hpp"
#include "io/mapped_file.hpp"
#include "io/positioned_file.hpp"
#include "io/staged_records.hpp"

namespace crust {

namespace {

/// Appends records to a file in blocks.
class Appender {
 public:
  explicit Appender(const std::filesystem::path& path) : file_(path) { buffer_.reserve(kBlock); }
  /// Continues the file after its first `keep` bytes (what follows is cut off).
  Appender(const std::filesystem::path& path, std::uint64_t keep) : file_(path, keep), offset_(keep) {
    buffer_.reserve(kBlock);
  }
  void append(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const char*>(data);
    buffer_.insert(buffer_.end(), p, p + bytes);
    if (buffer_.size() >= kBlock) flush();
  }
  void flush() {
    if (buffer_.empty()) return;
    file_.write_at(buffer_.data(), buffer_.size(), offset_);
    offset_ += buffer_.size();
    buffer_.clear();
  }
  void close() {
    flush();
    file_.close();
  }

 private:
  static constexpr std::size_t kBlock = std::size_t{1} << 20;
  io::PositionedFile file_;
  std::vector<char> buffer_;
  std::uint64_t offset_ = 0;
};

}  // namespace

struct StagedMeshWriter::Impl {
  Impl(const std::filesystem::path& v, const std::filesystem::path& f) : vertices(v), faces(f) {}
  Impl(const std::filesystem::path& v, const std::filesystem::path& f, const StagedMesh& s)
      : vertices(v, s.vertex_count * sizeof(StagedVertex)), faces(f, s.face_count * sizeof(StagedFace)), staged(s) {}
  Appender vertices, faces;
  StagedMesh staged;
  std::uint64_t numbered_from = 0;
};

StagedMeshWriter::StagedMeshWriter(const std::filesystem::path& vertices, const std::filesystem::path& faces,
                                   const StagedMesh* so_far, std::uint64_t numbered_from)
    : impl_(so_far ? std::make_unique<Impl>(vertices, faces, *so_far) : std::make_unique<Impl>(vertices, faces)) {
  impl_->numbered_from = numbered_from;
  impl_->staged.vertices = vertices;
  impl_->staged.faces = faces;
}

void StagedMeshWriter::flush() {
  impl_->vertices.flush();
  impl_->faces.flush();
}

const StagedMesh& StagedMeshWriter::so_far() const { return impl_->staged; }

StagedMeshWriter::~StagedMeshWriter() = default;

std::uint64_t StagedMeshWriter::vertices() const { return impl_->numbered_from + impl_->staged.vertex_count; }
std::uint64_t StagedMeshWriter::faces() const { return impl_->staged.face_count; }

void StagedMeshWriter::vertex(const StagedVertex& v) {
  impl_->vertices.append(&v, sizeof v);
  impl_->staged.bounds.extend({v.x, v.y, v.z});
  impl_->staged.wide_index = impl_->staged.wide_index || (v.input_index != kNoInputIndex && v.input_index >= kNone);
  ++impl_->staged.vertex_count;
}

void StagedMeshWriter::face(const StagedFace& f) {
  impl_->faces.append(&f, sizeof f);
  ++impl_->staged.face_count;
}

StagedMesh StagedMeshWriter::finish() {
  impl_->vertices.close();
  impl_->faces.close();
  return impl_->staged;
}

void append_staged_mesh(StagedMeshWriter& out, const StagedMesh& part, bool as_numbered) {
  const std::uint64_t before = out.vertices(), offset = as_numbered ? 0 : before;
  const std::uint64_t named = as_numbered ? before + part.vertex_count : part.vertex_count;  // vertices it may name
  if (before + part.vertex_count >= 0xffffffffu) throw resource_error("a staged mesh of too many vertices for 32-bit numbers");
  if (part.vertex_count > 0) {
    const io::MappedFile vmap(part.vertices);
    for (const StagedVertex& v : io::staged_records<StagedVertex>(vmap, part.vertex_count, part.vertices)) out.vertex(v);
  }
  if (part.face_count > 0) {
    const io::MappedFile fmap(part.faces);
    for (const StagedFace& f : io::staged_records<StagedFace>(fmap, part.face_count, part.faces)) {
      for (const std::uint32_t i : f.v)
        if (i >= named) throw input_error(part.faces.string(), "a staged triangle names a missing vertex");
      out.face({{static_cast<std::uint32_t>(f.v[0] + offset), static_cast<std::uint32_t>(f.v[1] + offset),
                 static_cast<std::uint32_t>(f.v[2] + offset)}});
    }
  }
}

Mesh read_staged_mesh(const StagedMesh& staged) {
  Mesh mesh;
  const io::MappedFile vmap(staged.vertices), fmap(staged.faces);
  const auto vertices = io::staged_records<StagedVertex>(vmap, staged.vertex_count, staged.vertices);
  const auto faces = io::staged_records<StagedFace>(fmap, staged.face_count, staged.faces);
  mesh.vertices.reserve(vertices.size());
  mesh.vertex_input_index.reserve(vertices.size());
  for (const StagedVertex& v : vertices) {
    mesh.vertices.push_back({v.x, v.y, v.z});
    mesh.vertex_input_index.push_back(v.input_index);
  }
  mesh.triangles.reserve(faces.size());
  for (const StagedFace& f : faces) {
    for (const std::uint32_t i : f.v)
      if (i >= vertices.size()) throw input_error(staged.faces.string(), "a staged triangle names a missing vertex");
    mesh.triangles.push_back({f.v[0], f.v[1], f.v[2]});
  }
  return mesh;
}

std::uint64_t restore_staged_positions(StagedMesh& staged, PointStream& stream, const std::filesystem::path& workdir,
                                       std::uint64_t window_bytes) {
  if (staged.vertex_count == 0) return 0;
  if (staged.vertex_count >= kNone)
    throw resource_error(staged.vertices.string() + ": too many vertices for the position index");
  std::uint64_t end = 0;  // one past the largest input index
  {
    const io::MappedFile vmap(staged.vertices);
    for (const StagedVertex& v : io::staged_records<StagedVertex>(vmap, staged.vertex_count, staged.vertices))
      if (v.input_index != kNoInputIndex) end = std::max(end, v.input_index + 1);
  }
  if (end == 0) return 0;
  // Input record -> vertex + 1 (0: none), in a mapped file: 4 bytes per record, on disk.
  const std::filesystem::path index_file = workdir / "staged_index.bin";
  io::MappedFile index_map = io::MappedFile::writable(index_file, end * sizeof(std::uint32_t));
  auto* index = static_cast<std::uint32_t*>(index_map.data());
  std::uint64_t wanted = 0;
  {
    const io::MappedFile vmap(staged.vertices);
    const auto vertices = io::staged_records<StagedVertex>(vmap, staged.vertex_count, staged.vertices);
    for (std::uint64_t v = 0; v < vertices.size(); ++v) {
      if (vertices[v].input_index == kNoInputIndex) continue;
      index[vertices[v].input_index] = static_cast<std::uint32_t>(v + 1);
      ++wanted;
    }
  }
  // Windows of vertices whose positions fit `window_bytes`: one pass over the input each,
  // the positions gathered in memory, then written over the window's records in order.
  const std::uint64_t window = std::max<std::uint64_t>(1 << 16, window_bytes / sizeof(StagedVertex));
  // Into a new file, renamed over the old one at the end: until then the old one is intact
  // (a resumed run's checkpoint of the replay names it).
  std::ifstream file(staged.vertices, std::ios::binary);
  if (!file) throw resource_error(staged.vertices.string() + ": cannot open the staged vertices");
  const std::filesystem::path exact_file = staged.vertices.string() + ".exact";
  std::ofstream exact(exact_file, std::ios::binary | std::ios::trunc);
  if (!exact) throw resource_error(exact_file.string() + ": cannot create it");
  std::uint64_t set = 0;
  Bounds bounds;
  std::vector<StagedVertex> block;
  for (std::uint64_t lo = 0; lo < staged.vertex_count; lo += window) {
    const std::uint64_t hi = std::min(staged.vertex_count, lo + window);
    block.resize(hi - lo);
    file.seekg(static_cast<std::streamoff>(lo * sizeof(StagedVertex)));
    file.read(reinterpret_cast<char*>(block.data()), static_cast<std::streamsize>(block.size() * sizeof(StagedVertex)));
    if (!file) throw resource_error(staged.vertices.string() + ": reading the staged vertices failed");
    stream.scan([&](const PointBatch& batch) {
      for (std::size_t k = 0; k < batch.input_index.size(); ++k) {
        const std::uint64_t i = batch.input_index[k];
        if (i >= end || index[i] == 0) continue;
        const std::uint64_t v = index[i] - 1;
        if (v < lo || v >= hi) continue;
        StagedVertex& r = block[v - lo];
        r.x = batch.positions[k].x, r.y = batch.positions[k].y, r.z = batch.positions[k].z;
        index[i] = 0;  // found
        ++set;
      }
    });
    for (const StagedVertex& r : block) bounds.extend({r.x, r.y, r.z});
    exact.write(reinterpret_cast<const char*>(block.data()), static_cast<std::streamsize>(block.size() * sizeof(StagedVertex)));
    if (!exact) throw resource_error(exact_file.string() + ": writing the staged vertices failed (" + std::strerror(errno) + ")");
  }
  file.close();
  exact.close();
  if (!exact) throw resource_error(exact_file.string() + ": writing the staged vertices failed (" + std::strerror(errno) + ")");
  if (set != wanted) {
    for (std::uint64_t i = 0; i < end; ++i)
      if (index[i] != 0)
        throw input_error(stream.path().string(),
                          "record " + std::to_string(i) + " is no longer a finite point: the file changed during the run");
  }
  staged.bounds = bounds;
  index_map = {};
  std::error_code ec;
  std::filesystem::remove(index_file, ec);
  std::filesystem::rename(exact_file, staged.vertices, ec);
  if (ec) throw resource_error(staged.vertices.string() + ": cannot replace it (" + ec.message() + ")");
  return set;
}

}  // namespace crust
