// What the HTML report embeds for each item: its output mesh (or tileset) and its input
// points, as base64, within size limits; what is left out, with the reason.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace crust::detail {

/// An item's output embedded up to this many bytes (a tileset: all its .glb tiles together).
inline constexpr std::uint64_t kEmbedMaxBytes = 64ull << 20;
/// An item's input points embedded (for the viewer's point overlay) up to this many points.
inline constexpr std::uint64_t kOverlayMaxPoints = 250'000;

/// RFC 4648 base64 of `bytes`.
std::string base64(const std::string& bytes);

/// Appends the files of item `index` (output at `output`, input at `input` with
/// `points_in_file` records, 0 when unknown) to `files["files"]`, and what is left out, with
/// the reason, to `files["omitted"]`.
void embed_item_files(nlohmann::ordered_json& files, std::size_t index, const std::filesystem::path& output,
                      const std::filesystem::path& input, std::uint64_t points_in_file);

}  // namespace crust::detail
