// Internal: the format readers behind PointStream, read_points and read_mesh, and the Draco
// encoder. Each reader parses a whole (mapped) file and puts every vertex record (finite or
// not) into a PointSink in file order, and with a `faces` vector the triangles; the callers
// drop non-finite points (PointStream) or recentre (read_mesh).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "crust/io/output_params.hpp"
#include "crust/io/point_stream.hpp"
#include "crust/util/types.hpp"
#include "io/point_sink.hpp"

namespace crust::io {

/// `faces`: nullptr skips the faces (points only).
using Faces = std::vector<Triangle>*;

/// PLY (ascii, binary little/big endian): x, y, z of the 'vertex' element, and with
/// `faces` the 'vertex_indices' (or 'vertex_index') lists of the 'face' element.
void read_ply(const std::string& file, std::string_view data, PointSink& vertices, Faces faces);

/// OFF and its NOFF/COFF/... variants (ASCII).
void read_off(const std::string& file, std::string_view data, PointSink& vertices, Faces faces);

/// Wavefront OBJ (ASCII): the `v x y z` lines and, with `faces`, the `f` lines (entries
/// `i`, `i/t`, `i//n`, `i/t/n`; negative indices count back from the last vertex read).
void read_obj(const std::string& file, std::string_view data, PointSink& vertices, Faces faces);

/// Text points: the first three numbers of each line. `pts` enables the .pts conventions
/// (a leading count line; Hoppe's "p x y z" lines with d/s/g header lines).
void read_text_points(const std::string& file, std::string_view data, bool pts,
                      PointSink& points);

/// The share readers (ReadShare, point_stream.hpp): `share`'s records into `points`, in file
/// order. read_ply_share returns false, reading nothing, when the file cannot be cut (binary
/// vertex records of varying size, or elements of varying size before them; too short for
/// its vertices): part 0 then reads it whole. An ASCII PLY is cut at its vertex lines.
bool read_ply_share(const std::string& file, std::string_view data, const ReadShare& share, PointSink& points);
void read_text_share(const std::string& file, std::string_view data, bool pts, const ReadShare& share,
                     PointSink& points);
void read_las_share(const std::string& file, std::string_view data, const ReadShare& share, PointSink& points);

/// The first record of `share` of `count` records (the last share ends at `count`).
inline std::uint64_t share_begin(std::uint64_t count, const ReadShare& share, std::size_t part) {
  return share.parts == 0 ? 0 : count * part / share.parts;
}

/// ASPRS LAS 1.0-1.4, uncompressed, point data record formats 0-10 (las_reader.cpp): the
/// scaled and offset X, Y, Z of every record. Throws crust::Error (input) naming the file and
/// the header field for a non-LAS file and for any header field out of range
/// (parse_las_header, las_header.hpp), and for truncated point data.
void read_las(const std::string& file, std::string_view data, PointSink& points);

/// Draco (.drc, draco_io.cpp): the position of every point and, with `faces`, the
/// triangles (none for a Draco point cloud), points at one position welded into one vertex. Throws crust::Error (input) "not a Draco mesh:
/// <Draco's message>" for a file Draco cannot decode. Decodes the whole file at once.
void read_draco(const std::string& file, std::string_view data, PointSink& vertices,
                Faces faces);

/// The offset a Draco file's positions are stored relative to (its crust_origin metadata,
/// written for a scan far from its coordinate origin); zero when it has none.
Vec3 read_draco_origin(const std::string& file, std::string_view data);

/// The quantization step of a Draco file's positions (the grid spacing its decoded vertices
/// lie on, from the attribute's quantization transform); 0 when they are not quantized.
double read_draco_position_step(const std::string& file, std::string_view data);

/// The normal attribute of a Draco file, one per point in read_draco's order; empty when the
/// file has none.
std::vector<Vec3> read_draco_normals(const std::string& file, std::string_view data);

/// Encodes `mesh` (origin added, as float32) for a .drc file: positions quantized with
/// params.draco_position_bits, encoder speed 10 - params.draco_compression_level, and with
/// params.draco_normals area-weighted vertex normals (10 bits). A mesh without triangles
/// becomes a Draco point cloud. Throws crust::Error
/// (config) for parameters out of range, (resource) when Draco fails; both name `file`.
/// With `release`, the mesh's arrays are freed once Draco has its copy (before encoding).
std::string encode_draco(const std::string& file, Mesh& mesh, const OutputParams& params, bool release = false);

/// One tile of a tiled output on the tileset's quantization grid (tile_split.cpp): vertex
/// positions are `corner + grid * step` exactly, `grid` counted from the tile's lowest grid
/// point (0 .. high per axis, below 2^24), with `step` a power of two.
struct GridTile {
  Vec3 corner;  // the tile's lowest grid point, in the input's coordinates
  double step = 0;
  std::vector<std::array<std::int32_t, 3>> grid;
  std::vector<Triangle> triangles;
  std::array<std::int32_t, 3> high{};  // the grid's bounds over the tile's vertices
};

/// A tile as .drc data, lossless: positions in grid units (small integers, exact in float32
/// and quantized by Draco with a step of exactly 1; Draco's options keep explicit quantization
/// parameters as 6-decimal text, which only integers survive), with the metadata entries
/// crust_origin (the corner) and crust_scale (the step) that crust's reader applies, so that
/// a seam vertex decodes to the same position in every tile.
std::string encode_draco_tile(const std::string& file, const GridTile& tile, int compression_level);

/// Appends the fan triangulation (p0, pi, pi+1) of a polygon.
inline void fan_triangulate(const std::vector<PointId>& polygon, std::vector<Triangle>& out) {
  for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
    out.push_back({polygon[0], polygon[i], polygon[i + 1]});
  }
}

}  // namespace crust::io
