// Mesh writers and readers. The format follows the extension: .ply (binary little endian,
// double coordinates, the origin added back), .off and .obj (ASCII, full double precision), .drc
// (Draco: float32 positions with the origin added, quantized; see OutputParams).
// Writing goes to a temporary file beside the target that is renamed on success; on any
// failure the temporary is removed and no output file is left.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "crust/io/output_params.hpp"
#include "crust/util/types.hpp"

namespace crust {

class AtomicOutput;

void write_mesh(const std::filesystem::path& path, const Mesh& mesh,
                const OutputParams& params = {});
/// The same, for a mesh that is not needed afterwards: its arrays are freed as soon as the
/// writer has copied them (Draco's encoder holds its own copy), lowering the peak memory.
void write_mesh(const std::filesystem::path& path, Mesh&& mesh, const OutputParams& params = {});

/// The same into an output's temporary, without renaming it into place (OutputSet commits
/// a run's outputs together).
void write_mesh(const AtomicOutput& output, Mesh&& mesh, const OutputParams& params = {});
void write_mesh(const AtomicOutput& output, const Mesh& mesh, const OutputParams& params = {});

/// Reads a .ply, .off, .obj or .drc mesh (vertices and triangles; polygons are
/// fan-triangulated). The origin is the bounding-box centre of the vertices, positions are
/// relative to it.
Mesh read_mesh(const std::filesystem::path& path);

/// The spacing of the grid a quantized mesh file's vertices lie on (a .drc's position
/// quantization step: each vertex within half a step of its point per coordinate); 0 for
/// formats that store positions as they are.
double mesh_position_step(const std::filesystem::path& path);

/// What a mesh file's stored positions are relative to: a .drc's crust_origin metadata (a
/// scan far from its coordinate origin, see above), which viewers that ignore it must add;
/// zero for other files.
Vec3 mesh_position_offset(const std::filesystem::path& path);

/// True when the writers know the extension of `path`.
bool is_supported_mesh_format(const std::filesystem::path& path);
/// The writers' extensions, for messages: ".ply, .off, .obj, .drc".
std::string supported_mesh_formats();
/// An upper estimate of the size of a mesh of `vertices` vertices in the format of `path`
/// (0 for an unknown format), for checking free space before the work.
std::uint64_t estimated_mesh_bytes(const std::filesystem::path& path, std::uint64_t vertices);

}  // namespace crust
