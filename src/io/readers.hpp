// Internal: the format readers behind read_points and read_mesh, and the Draco encoder.
// Each reader parses a whole file held in memory and returns every vertex record (finite
// or not) in file order; the callers drop non-finite points (read_points) or recentre
// (read_mesh).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "crust/output_params.hpp"
#include "crust/types.hpp"

namespace crust::io {

struct RawMesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;  // polygons fan-triangulated
};

enum class Faces { skip, read };

/// PLY (ascii, binary little/big endian): x, y, z of the 'vertex' element, and with
/// Faces::read the 'vertex_indices' (or 'vertex_index') lists of the 'face' element.
RawMesh read_ply(const std::string& file, std::string_view data, Faces faces);

/// OFF and its NOFF/COFF/... variants (ASCII).
RawMesh read_off(const std::string& file, std::string_view data, Faces faces);

/// Wavefront OBJ (ASCII): the `v x y z` lines and, with Faces::read, the `f` lines (entries
/// `i`, `i/t`, `i//n`, `i/t/n`; negative indices count back from the last vertex read).
RawMesh read_obj(const std::string& file, std::string_view data, Faces faces);

/// Text points: the first three numbers of each line. `pts` enables the .pts conventions
/// (a leading count line; Hoppe's "p x y z" lines with d/s/g header lines).
std::vector<Vec3> read_text_points(const std::string& file, std::string_view data, bool pts);

/// ASPRS LAS 1.0-1.4, uncompressed, point data record formats 0-10 (las_reader.cpp): the
/// scaled and offset X, Y, Z of every record; input_index is the record index. Throws
/// crust::Error (input) for a non-LAS file, an unsupported format, a record length below the
/// format's minimum and truncated point data.
PointCloud read_las(const std::filesystem::path& path);

/// Draco (.drc, draco_io.cpp): the position of every point and, with Faces::read, the
/// triangles (none for a Draco point cloud). Throws crust::Error (input) "not a Draco mesh:
/// <Draco's message>" for a file Draco cannot decode.
RawMesh read_draco(const std::string& file, std::string_view data, Faces faces);

/// The normal attribute of a Draco file, one per point in read_draco's order; empty when the
/// file has none.
std::vector<Vec3> read_draco_normals(const std::string& file, std::string_view data);

/// Encodes `mesh` (origin added, as float32) for a .drc file: positions quantized with
/// params.draco_position_bits, encoder speed 10 - params.draco_compression_level, and with
/// params.draco_normals area-weighted vertex normals (10 bits). A mesh without triangles
/// becomes a Draco point cloud. Throws crust::Error
/// (config) for parameters out of range, (resource) when Draco fails; both name `file`.
std::string encode_draco(const std::string& file, const Mesh& mesh, const OutputParams& params);

/// Appends the fan triangulation (p0, pi, pi+1) of a polygon.
inline void fan_triangulate(const std::vector<PointId>& polygon, std::vector<Triangle>& out) {
  for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
    out.push_back({polygon[0], polygon[i], polygon[i + 1]});
  }
}

}  // namespace crust::io
