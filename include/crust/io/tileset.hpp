// Tiled output: a mesh as a 3D Tiles 1.1 tileset (tileset.json, one .glb per tile with the
// KHR_draco_mesh_compression extension, and the same tile as a plain .drc), for meshes
// whose single Draco file would not fit the memory budget or a viewer's limits. Every tile
// is a spatial region of at most OutputParams::tile_max_faces triangles; tiles store their
// positions in grid units from their own lowest grid point, which the tile's transform (and
// each .drc's metadata entries crust_scale and crust_origin) scales and moves back in double
// precision; all tiles share one quantization grid, so that a vertex on a seam decodes to the
// same position in every tile.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "crust/io/output_params.hpp"
#include "crust/io/staged_mesh.hpp"
#include "crust/util/types.hpp"

namespace crust {

struct TilesetStats {
  std::size_t tiles = 0;
  std::uint64_t bytes = 0;     // of every file written
  double position_step = 0;    // the shared quantization grid's spacing
  std::uint64_t moved_vertices = 0;  // moved to a free neighbouring grid point (staged tilesets)
};


/// A file a writer wrote, with the size and checksum (util/checksum.hpp) of its bytes.
struct WrittenFile {
  std::string name;  // relative to the tileset's directory
  std::uint64_t size = 0, checksum = 0;
};

/// A staged tileset's checkpoints (resume after a crash). After every batch of tiles,
/// batch_done(done, files): `done` (JSON) holds what tileset.json needs of every tile written
/// so far and the grid they share (its file is among `files`), `files` every file written so
/// far. With `resume_from` (such a `done`, its files in the directory as written), those
/// tiles are kept and the others written: the same bytes as a writer never stopped.
struct TilesetCheckpoints {
  std::function<void(const nlohmann::json& done, const std::vector<WrittenFile>& files)> batch_done;
  const nlohmann::json* resume_from = nullptr;
};

/// What tileset.json says of one tile.
struct TileEntry {
  std::string glb, drc;          // the tile's files, relative to the tileset's directory
  Vec3 corner;                   // the tile's lowest grid point
  std::array<double, 3> high{};  // its extent in grid steps
  std::size_t vertices = 0, faces = 0;
};

/// Tile i encoded: its entry and the bytes of its two files.
struct EncodedTile {
  TileEntry entry;
  std::string drc, glb;
};

/// Encodes tile i of a tileset: every triangle of `mesh` (absolute positions) on the shared
/// grid of `step`. Throws crust::Error (resource) when Draco fails.
EncodedTile encode_tile(std::size_t i, const Mesh& mesh, double step, const OutputParams& params);

/// Who encodes a staged tileset's tiles: `encode(tiles, mesh_of, step)` returns the tiles
/// (in that order) encoded, mesh_of(i) giving tile i's mesh; `workers` the processes
/// encoding (batches are that many times bigger). Empty: this process, in parallel.
struct TileEncoder {
  std::function<std::vector<EncodedTile>(std::span<const std::size_t> tiles,
                                         const std::function<Mesh(std::size_t)>& mesh_of, double step)>
      encode;
  std::size_t workers = 1;
};

/// Writes the tileset of `mesh` into the directory `dir` (created if missing; its
/// tileset.json and tiles/ are what it writes): tiles encoded in parallel, or by `encoder`
/// (tile i's mesh: its triangles' vertices in their order in `mesh`, absolute). Throws
/// crust::Error (resource) naming the file that could not be written.
TilesetStats write_tileset(const std::filesystem::path& dir, const Mesh& mesh, const OutputParams& params,
                           const TileEncoder& encoder = {});

/// The tileset of a staged mesh (the streamed replay's output), never in memory as a whole:
/// tiles are consecutive runs of at most tile_max_faces of its triangles (spatially compact
/// in the replay's order), encoded in parallel, on the grid of draco_position_bits over its
/// bounds, or of 22 bits when two vertices share a grid point at those, with the vertices
/// that still share one moved to a free neighbouring point (io/staged_grid.hpp; external
/// sorts within `memory` bytes, their runs in `dir`).
TilesetStats write_staged_tileset(const std::filesystem::path& dir, const StagedMesh& staged, const OutputParams& params,
                                  std::size_t memory = std::size_t{256} << 20, const TilesetCheckpoints& checkpoints = {},
                                  const TileEncoder& encoder = {});

/// Reads a tileset written by write_tileset (the path of its tileset.json or its directory):
/// the tiles' .drc files joined into one mesh by their shared vertices (equal positions).
/// Throws crust::Error (input) naming the file for a missing or malformed tileset or tile.
Mesh read_tileset(const std::filesystem::path& path);

/// Calls visit(positions, triangles) for each tile (absolute positions), in tileset.json's
/// order. Throws crust::Error (input) naming the file for a missing or malformed one.
using TileVisitor = std::function<void(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles)>;
void for_each_tile(const std::filesystem::path& path, const TileVisitor& visit);
/// The triangles tileset.json's tiles say they hold.
std::uint64_t tileset_faces(const std::filesystem::path& path);
/// The root bounding box of tileset.json.
Bounds tileset_bounds(const std::filesystem::path& path);

/// The directory a .drc `output` becomes when it is written as a tileset: the output without
/// its extension (out/bunny.drc -> out/bunny); empty for other formats.
std::filesystem::path tileset_directory(const std::filesystem::path& output);

/// Whether `path` names a tileset (a tileset.json, or a directory holding one).
bool is_tileset_path(const std::filesystem::path& path);

/// The spacing of the tileset's quantization grid (tileset.json's extras), 0 if unknown.
double tileset_position_step(const std::filesystem::path& path);

}  // namespace crust
