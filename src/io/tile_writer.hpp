// Internal: the pieces both tileset writers share (tileset.cpp; the staged one,
// staged_tileset.cpp): the tileset directory, one tile's two files, and tileset.json.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "crust/io/tileset.hpp"

namespace crust::io {

void create_tileset_directory(const std::filesystem::path& dir);

/// Tile i of the tileset: `faces` of `mesh` on the grid of `step`, as tiles/NNNN.drc and
/// .glb; `bytes` gets their size, `written` (when given) both files with their checksums.
TileEntry write_tile(const std::filesystem::path& dir, std::size_t i, const Mesh& mesh, const std::vector<FaceId>& faces,
                     double step, const OutputParams& params, std::uint64_t& bytes,
                     std::array<WrittenFile, 2>* written = nullptr);

/// An encoded tile's two files into the tileset's directory; `bytes` and `written` as write_tile's.
void write_encoded_tile(const std::filesystem::path& dir, const EncodedTile& tile, std::uint64_t& bytes,
                        std::array<WrittenFile, 2>* written = nullptr);

/// tileset.json over `tiles`, and the figures of the whole tileset.
TilesetStats finish_tileset(const std::filesystem::path& dir, const std::vector<TileEntry>& tiles,
                            const std::vector<std::uint64_t>& bytes, const Bounds& bounds, double step);

}  // namespace crust::io
