// Internal: the pieces both tileset writers share (tileset.cpp; the staged one,
// staged_tileset.cpp): the tileset directory, one tile's two files, and tileset.json.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "crust/io/tileset.hpp"

namespace crust::io {

void create_tileset_directory(const std::filesystem::path& dir);

/// Tiles `todo` encoded (by `encoder`, else here in parallel; mesh_of(i) is tile i's mesh)
/// and written into `dir`, in batches of a few tiles per thread and process (their encoded
/// bytes are in memory at once): tiles[i] and bytes[i] set, and after each batch
/// batch_done(its tiles, their two files each with checksums) when given.
using TileBatchDone = std::function<void(std::span<const std::size_t> tiles, const std::vector<std::array<WrittenFile, 2>>& written)>;
void write_tiles(const std::filesystem::path& dir, std::span<const std::size_t> todo,
                 const std::function<Mesh(std::size_t)>& mesh_of, double step, const OutputParams& params,
                 const TileEncoder& encoder, std::vector<TileEntry>& tiles, std::vector<std::uint64_t>& bytes,
                 const TileBatchDone& batch_done = {});

/// tileset.json over `tiles`, and the figures of the whole tileset.
TilesetStats finish_tileset(const std::filesystem::path& dir, const std::vector<TileEntry>& tiles,
                            const std::vector<std::uint64_t>& bytes, const Bounds& bounds, double step);

}  // namespace crust::io
