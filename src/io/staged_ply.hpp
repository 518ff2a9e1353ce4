// Internal: the binary PLY a staged mesh is written as (write_staged_ply), in pieces that
// can be made apart: its header, and the bytes of any run of its vertex or face records, so
// that each rank of an MPI job can write its own part of one file at its place.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "crust/io/output_params.hpp"
#include "crust/io/staged_mesh.hpp"

namespace crust::io {

struct StagedPlyLayout {
  std::string header;
  std::uint64_t vertex_bytes = 0;  // per vertex record
  std::uint64_t vertices = 0, faces = 0;
  bool indexed = false, wide = false;  // the input_index property: none, uint, double

  static constexpr std::uint64_t kFaceBytes = 13;  // uchar 3, int32 a, b, c
  /// Where vertex `v`'s and face `f`'s records start in the file.
  std::uint64_t vertex_at(std::uint64_t v) const { return header.size() + v * vertex_bytes; }
  std::uint64_t face_at(std::uint64_t f) const { return vertex_at(vertices) + f * kFaceBytes; }
  std::uint64_t file_bytes() const { return face_at(faces); }
};

/// The layout of a mesh of `vertices` and `faces` (`wide`: an input index beyond 32 bits).
StagedPlyLayout staged_ply_layout(std::uint64_t vertices, std::uint64_t faces, bool wide, const OutputParams& params);

/// Appends the records of `vertices` to `out`.
void append_ply_vertices(const StagedPlyLayout& layout, std::span<const StagedVertex> vertices, std::string& out);

/// Appends the records of `faces` to `out`, their vertex numbers plus `first_vertex` (a part's
/// place in the whole mesh). The numbers are int32 in the header, uint32 from 2^31 vertices.
void append_ply_faces(std::span<const StagedFace> faces, std::uint64_t first_vertex, std::string& out);

/// The mesh of a PLY written in `layout` (origin 0; with the input index when the layout has
/// it, kNoInputIndex for none). Throws crust::Error (input) naming the file when it is not
/// that layout's file.
Mesh read_staged_ply(const std::filesystem::path& path, const StagedPlyLayout& layout);

}  // namespace crust::io
