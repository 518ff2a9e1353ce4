// Internal: three 64-bit words as a hash key: a position bit for bit (welding points at one
// position) or its quantized coordinates (finding points that would share one).
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <utility>

#include "crust/util/types.hpp"

namespace crust::io {

using PositionKey = std::array<std::uint64_t, 3>;

struct PositionKeyHash {
  std::size_t operator()(const PositionKey& k) const {
    return std::hash<std::uint64_t>()(k[0] * 0x9E3779B97F4A7C15ull ^ k[1] * 0xC2B2AE3D27D4EB4Full ^ k[2]);
  }
};

/// The exact position as a key.
inline PositionKey position_key(const Vec3& p) {
  return {std::bit_cast<std::uint64_t>(p.x), std::bit_cast<std::uint64_t>(p.y), std::bit_cast<std::uint64_t>(p.z)};
}

/// Points at one position become one vertex: add() gives each position's vertex number, in
/// the order positions are first seen, and whether it is new.
class PositionWelder {
 public:
  std::pair<PointId, bool> add(const Vec3& p) {
    const auto [it, fresh] = first_.try_emplace(position_key(p), static_cast<PointId>(first_.size()));
    return {it->second, fresh};
  }

 private:
  std::unordered_map<PositionKey, PointId, PositionKeyHash> first_;
};

}  // namespace crust::io
