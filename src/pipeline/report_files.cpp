// The files an HTML report carries (report_files.hpp).
#include "pipeline/report_files.hpp"

#include <algorithm>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/io/point_io.hpp"
#include "crust/util/atomic_file.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "crust/util/safe_directory.hpp"
#include "io/file_buffer.hpp"

namespace crust::detail {
namespace {

std::string read_bytes(const std::filesystem::path& path) { return read_file_bytes(path, "file to embed"); }

void add_file(nlohmann::ordered_json& files, std::size_t item, const char* role, const std::string& name,
              const char* format, const std::string& bytes) {
  files["files"].push_back({{"item", item}, {"role", role}, {"name", name}, {"format", format}, {"base64", base64(bytes)}});
}

void omit(nlohmann::ordered_json& files, std::size_t item, const char* role, const std::string& reason) {
  files["omitted"].push_back({{"item", item}, {"role", role}, {"reason", reason}});
}

std::string too_large(std::uint64_t bytes) {
  return "the mesh is " + format_byte_size(bytes) + ", more than the " + format_byte_size(kEmbedMaxBytes) +
         " a report embeds (open the output in a viewer)";
}

/// A tileset directory: tileset.json and its .glb tiles (the .drc copies are not needed).
void embed_tileset(nlohmann::ordered_json& files, std::size_t item, const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> tiles;
  std::uint64_t bytes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "tiles"))
    if (entry.is_regular_file() && io::lowercase_extension(entry.path()) == ".glb") {
      tiles.push_back(entry.path());
      bytes += entry.file_size();
    }
  if (bytes > kEmbedMaxBytes) return omit(files, item, "tileset", too_large(bytes));
  std::sort(tiles.begin(), tiles.end());
  add_file(files, item, "tileset", "tileset.json", "tileset", read_bytes(dir / "tileset.json"));
  for (const auto& tile : tiles) add_file(files, item, "tile", "tiles/" + tile.filename().string(), "glb", read_bytes(tile));
}

/// .off and .obj, which the viewer does not read, go in as binary PLY.
std::string as_ply(const std::filesystem::path& mesh_file) {
  const ScratchDirectory scratch("crust-report");
  const std::filesystem::path temp = scratch.path() / "mesh.ply";
  write_mesh(temp, read_mesh(mesh_file));
  return read_bytes(temp);
}

void embed_mesh(nlohmann::ordered_json& files, std::size_t item, const std::filesystem::path& output) {
  std::error_code ec;
  if (std::filesystem::is_directory(output, ec)) {
    if (std::filesystem::exists(output / "tileset.json", ec)) return embed_tileset(files, item, output);
    return omit(files, item, "mesh", output.string() + " is a directory without a tileset.json");
  }
  if (!std::filesystem::is_regular_file(output, ec)) return omit(files, item, "mesh", "no output file");
  const std::uint64_t bytes = std::filesystem::file_size(output);
  if (bytes > kEmbedMaxBytes) return omit(files, item, "mesh", too_large(bytes));
  const std::string ext = io::lowercase_extension(output);
  const std::string name = output.filename().string();
  if (ext == ".drc") {
    add_file(files, item, "mesh", name, "drc", read_bytes(output));
    // DRACOLoader ignores the metadata that recentred positions are relative to
    if (const Vec3 origin = mesh_position_offset(output); origin.x != 0 || origin.y != 0 || origin.z != 0)
      files["files"].back()["origin"] = {origin.x, origin.y, origin.z};
    return;
  }
  if (ext == ".ply") return add_file(files, item, "mesh", name, "ply", read_bytes(output));
  add_file(files, item, "mesh", output.stem().string() + ".ply", "ply", as_ply(output));
}

std::string too_many(std::uint64_t points) {
  return std::to_string(points) + " input points, more than the " + std::to_string(kOverlayMaxPoints) +
         " the overlay shows";
}

void embed_points(nlohmann::ordered_json& files, std::size_t item, const std::filesystem::path& input,
                  std::uint64_t points_in_file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(input, ec)) return omit(files, item, "points", "the input is not there");
  if (points_in_file > kOverlayMaxPoints) return omit(files, item, "points", too_many(points_in_file));
  // Unknown count: a file this large has too many points in any format (no read to find out).
  if (std::filesystem::file_size(input) > kEmbedMaxBytes) return omit(files, item, "points", "the input is too large");
  const PointCloud cloud = read_points(input);
  if (cloud.positions.size() > kOverlayMaxPoints) return omit(files, item, "points", too_many(cloud.positions.size()));
  // float32 relative to the points' centre (the entry's "origin"): absolute float32 put the
  // points of a georeferenced scan on 0.5 m steps beside the mesh
  Bounds bounds;
  for (const Vec3& p : cloud.positions) bounds.extend(p);
  const Vec3 centre = bounds.empty() ? Vec3{} : bounds.centre();
  std::string bytes(cloud.positions.size() * 3 * sizeof(float), '\0');
  auto* out = reinterpret_cast<float*>(bytes.data());  // little endian, as on every target
  for (const Vec3& p : cloud.positions) {
    *out++ = static_cast<float>(p.x - centre.x);
    *out++ = static_cast<float>(p.y - centre.y);
    *out++ = static_cast<float>(p.z - centre.z);
  }
  add_file(files, item, "points", input.filename().string(), "xyz32", bytes);
  files["files"].back()["origin"] = {centre.x, centre.y, centre.z};
}

}  // namespace

std::string base64(const std::string& bytes) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto v = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16 |
                   static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8 |
                   static_cast<unsigned char>(bytes[i + 2]);
    for (const int shift : {18, 12, 6, 0}) out += kDigits[(v >> shift) & 63];
  }
  if (i < bytes.size()) {
    std::uint32_t v = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kDigits[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

void embed_item_files(nlohmann::ordered_json& files, std::size_t index, const std::filesystem::path& output,
                      const std::filesystem::path& input, std::uint64_t points_in_file) {
  // A file that cannot be read (an input that failed the run) is left out, with the error.
  try {
    if (!output.empty()) embed_mesh(files, index, output);
  } catch (const std::exception& e) {  // crust::Error, std::filesystem::filesystem_error
    omit(files, index, "mesh", e.what());
  }
  try {
    if (!input.empty()) embed_points(files, index, input, points_in_file);
  } catch (const std::exception& e) {
    omit(files, index, "points", e.what());
  }
}

}  // namespace crust::detail
