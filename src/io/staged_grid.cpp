// The quantization grid of a staged tileset (staged_grid.hpp).
#include "io/staged_grid.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <tuple>
#include <unordered_set>
#include <vector>

#include "crust/util/external_sort.hpp"
#include "io/position_key.hpp"
#include "io/tile_split.hpp"

namespace crust::io {

namespace {

constexpr int kMaxTileBits = kMaxTileGridBits;

using Key = std::array<std::int64_t, 3>;

struct KeyHash {
  std::size_t operator()(const Key& k) const {
    return PositionKeyHash{}({static_cast<std::uint64_t>(k[0]), static_cast<std::uint64_t>(k[1]),
                              static_cast<std::uint64_t>(k[2])});
  }
};

Key key_of(const StagedVertex& v, double step) {
  return {std::llround(v.x / step), std::llround(v.y / step), std::llround(v.z / step)};
}

struct KeyedVertex {
  Key key;
  std::uint32_t vertex;
  bool operator<(const KeyedVertex& o) const { return std::tie(key, vertex) < std::tie(o.key, o.vertex); }
};

/// The vertices among the first `count` that share their grid point with one of a lower number.
std::vector<std::uint32_t> sharing(const StagedVertex* vertices, std::uint64_t count, double step,
                                   const std::filesystem::path& scratch, std::size_t memory) {
  ExternalSorter<KeyedVertex> keys(scratch, "grid-keys", memory);
  for (std::uint64_t v = 0; v < count; ++v)
    keys.add({key_of(vertices[v], step), static_cast<std::uint32_t>(v)});
  std::vector<std::uint32_t> shared;
  bool first = true;
  Key last{};
  keys.for_each([&](const KeyedVertex& k) {
    if (!first && k.key == last) shared.push_back(k.vertex);
    last = k.key, first = false;
  });
  return shared;
}

/// The 26 neighbours of a grid point, nearest first.
std::vector<Key> neighbour_offsets() {
  std::vector<Key> offsets;
  for (std::int64_t x = -1; x <= 1; ++x)
    for (std::int64_t y = -1; y <= 1; ++y)
      for (std::int64_t z = -1; z <= 1; ++z)
        if (x || y || z) offsets.push_back({x, y, z});
  std::stable_sort(offsets.begin(), offsets.end(), [](const Key& a, const Key& b) {
    return a[0] * a[0] + a[1] * a[1] + a[2] * a[2] < b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
  });
  return offsets;
}

/// Moves each of `shared` to the nearest neighbouring grid point no vertex holds (one more
/// pass over the vertices finds which of the candidates are held).
void separate(const StagedVertex* vertices, const StagedMesh& staged, const std::vector<std::uint32_t>& shared,
              StagedGrid& grid) {
  const std::vector<Key> offsets = neighbour_offsets();
  const auto plus = [](const Key& k, const Key& o) { return Key{k[0] + o[0], k[1] + o[1], k[2] + o[2]}; };
  std::unordered_set<Key, KeyHash> wanted, taken;
  for (const std::uint32_t v : shared)
    for (const Key& o : offsets) wanted.insert(plus(key_of(vertices[v], grid.step), o));
  for (std::uint64_t v = 0; v < staged.vertex_count; ++v) {
    const Key k = key_of(vertices[v], grid.step);
    if (wanted.count(k)) taken.insert(k);
  }
  for (const std::uint32_t v : shared) {
    const Key k = key_of(vertices[v], grid.step);
    const auto free = std::find_if(offsets.begin(), offsets.end(), [&](const Key& o) { return !taken.count(plus(k, o)); });
    if (free == offsets.end()) {
      ++grid.unseparated;
      continue;
    }
    const Key to = plus(k, *free);
    taken.insert(to);
    grid.moved[v] = Vec3{static_cast<double>(to[0]) * grid.step, static_cast<double>(to[1]) * grid.step,
                         static_cast<double>(to[2]) * grid.step};
  }
}

}  // namespace

StagedGrid staged_grid(const StagedVertex* vertices, const StagedMesh& staged, int bits,
                       const std::filesystem::path& scratch, std::size_t memory) {
  StagedGrid grid;
  grid.bits = std::min(bits, kMaxTileBits);
  grid.step = tile_grid_step(staged.bounds, grid.bits);
  // The vertices that fit the memory first, sorted without touching the disk: when they
  // share grid points already, the sort of all of them is not needed.
  const std::uint64_t n = staged.vertex_count;
  const std::uint64_t prefix = std::min<std::uint64_t>(n, std::max<std::size_t>(1024, memory / sizeof(KeyedVertex)));
  std::vector<std::uint32_t> shared = sharing(vertices, prefix, grid.step, scratch, memory);
  if (shared.empty() && prefix < n) shared = sharing(vertices, n, grid.step, scratch, memory);
  if (shared.empty()) return grid;
  const std::size_t at_configured = shared.size();
  if (grid.bits < kMaxTileBits) {
    grid.bits = kMaxTileBits;
    grid.step = tile_grid_step(staged.bounds, grid.bits);
    shared = sharing(vertices, n, grid.step, scratch, memory);
  }
  spdlog::info("{}: positions quantized with {} bits instead of output.draco_position_bits = {}: at {} bits, {} "
               "vertices{} share a grid point with another",
               scratch.string(), grid.bits, bits, bits, at_configured, prefix < n ? " of the first " + std::to_string(prefix) : "");
  if (shared.empty()) return grid;
  separate(vertices, staged, shared, grid);
  spdlog::info("{}: {} vertices of the closest pairs moved to a free neighbouring grid point (at most {:.3g} away, "
               "sqrt(3) steps), {} left sharing one",
               scratch.string(), grid.moved.size(), std::sqrt(3.0) * grid.step, grid.unseparated);
  return grid;
}

}  // namespace crust::io
