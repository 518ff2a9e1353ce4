// Internal: occupied cells while the grid is built: Morton code -> dense cell number, an
// open-addressing hash table (linear probing), several times faster than a node-based map
// for the per-point lookups of the build's passes.
#pragma once

#include <bit>
#include <cstdint>
#include <limits>
#include <vector>

namespace crust::grid {

class CellTable {
 public:
  static constexpr std::uint32_t kMissing = std::numeric_limits<std::uint32_t>::max();

  CellTable() { rehash(1024); }

  /// The number of `code`'s cell, numbering new cells 0, 1, 2, ... in order of appearance.
  std::uint32_t insert(std::uint64_t code) {
    std::size_t i = slot_of(code);
    for (;; i = (i + 1) & mask_) {
      if (keys_[i] == code && ids_[i] != kMissing) return ids_[i];
      if (ids_[i] == kMissing) break;
    }
    if ((codes_.size() + 1) * 2 > keys_.size()) {
      rehash(keys_.size() * 2);
      return insert(code);
    }
    keys_[i] = code;
    ids_[i] = static_cast<std::uint32_t>(codes_.size());
    codes_.push_back(code);
    return ids_[i];
  }
  std::uint32_t find(std::uint64_t code) const {
    for (std::size_t i = slot_of(code);; i = (i + 1) & mask_) {
      if (ids_[i] == kMissing) return kMissing;
      if (keys_[i] == code) return ids_[i];
    }
  }
  std::size_t size() const { return codes_.size(); }
  /// Codes by cell number.
  const std::vector<std::uint64_t>& codes() const { return codes_; }
  std::uint64_t memory_bytes() const {
    return keys_.size() * (sizeof(std::uint64_t) + sizeof(std::uint32_t)) + codes_.capacity() * 8;
  }

 private:
  std::size_t slot_of(std::uint64_t code) const {
    return static_cast<std::size_t>((code * 0x9E3779B97F4A7C15ULL) >> shift_);
  }
  void rehash(std::size_t capacity) {
    keys_.assign(capacity, 0);
    ids_.assign(capacity, kMissing);
    mask_ = capacity - 1;
    shift_ = 64 - std::countr_zero(capacity);
    for (std::uint32_t id = 0; id < codes_.size(); ++id) {
      std::size_t i = slot_of(codes_[id]);
      while (ids_[i] != kMissing) i = (i + 1) & mask_;
      keys_[i] = codes_[id];
      ids_[i] = id;
    }
  }

  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> ids_;
  std::vector<std::uint64_t> codes_;
  std::size_t mask_ = 0;
  int shift_ = 64;
};

}  // namespace crust::grid
