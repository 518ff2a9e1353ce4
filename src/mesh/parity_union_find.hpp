// Internal: the union-finds of the streamed inspection: faces with the parity of their
// orientation (components and orientability in 5 bytes per face), and sparse ids.
#pragma once

#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <utility>
#include <vector>

namespace crust {

/// Disjoint sets of faces with the parity of each face's orientation relative to its root.
class ParityUnionFind {
 public:
  explicit ParityUnionFind(std::size_t n) : parent_(n), rank_(n, 0) {
    std::iota(parent_.begin(), parent_.end(), std::uint32_t{0});
  }
  std::size_t size() const { return parent_.size(); }
  void grow(std::size_t n) {
    const std::size_t old = parent_.size();
    parent_.resize(n);
    rank_.resize(n, 0);
    for (std::size_t i = old; i < n; ++i) parent_[i] = static_cast<std::uint32_t>(i);
  }
  /// The root of x and x's parity relative to it.
  std::pair<std::uint32_t, bool> find(std::uint32_t x) {
    std::uint32_t r = x;
    bool parity = false;
    while (up(r) != r) parity ^= bit(r), r = up(r);
    bool p = parity;  // compress: every node on the path points at the root
    for (std::uint32_t y = x; up(y) != y;) {
      const std::uint32_t next = up(y);
      const bool b = bit(y);
      parent_[y] = r | (p ? kParity : 0u);
      p ^= b;
      y = next;
    }
    return {r, parity};
  }
  /// Joins a and b so that their parities differ by `flip`; false when they were joined with
  /// the other relation (a conflict).
  bool unite(std::uint32_t a, std::uint32_t b, bool flip) {
    auto [ra, pa] = find(a);
    auto [rb, pb] = find(b);
    if (ra == rb) return (pa ^ pb) == flip;
    if (rank_[ra] < rank_[rb]) std::swap(ra, rb);
    parent_[rb] = ra | ((pa ^ pb ^ flip) ? kParity : 0u);
    if (rank_[ra] == rank_[rb]) ++rank_[ra];
    return true;
  }

 private:
  static constexpr std::uint32_t kParity = 0x80000000u;
  std::uint32_t up(std::uint32_t x) const { return parent_[x] & ~kParity; }
  bool bit(std::uint32_t x) const { return (parent_[x] & kParity) != 0; }
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint8_t> rank_;
};

/// A union-find over sparse 32-bit ids (parity roots joined by non-manifold edges).
class SparseUnionFind {
 public:
  std::uint32_t find(std::uint32_t x) {
    auto it = parent_.find(x);
    if (it == parent_.end()) return x;
    const std::uint32_t r = find(it->second);
    it->second = r;
    return r;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::unordered_map<std::uint32_t, std::uint32_t> parent_;
};

}  // namespace crust
