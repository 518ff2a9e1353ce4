// Internal: occupied cells while the grid is built: Morton code -> dense cell number and the
// points counted in it, an open-addressing hash table (linear probing) whose slot holds the
// code, the number and the count together (one cache line for a lookup, which prefetch()
// can start ahead: the build's per-point lookups are cache misses in random input order).
#pragma once

#include <bit>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace crust::grid {

class CellTable {
 public:
  static constexpr std::uint32_t kMissing = std::numeric_limits<std::uint32_t>::max();
  /// How far ahead of a lookup its slot is prefetched.
  static constexpr std::size_t kPrefetchAhead = 16;

  CellTable() { rehash(1024); }

  /// The number of `code`'s cell, numbering new cells 0, 1, 2, ... in order of appearance;
  /// counts one more point in it.
  std::uint32_t insert(std::uint64_t code) {
    std::size_t i = slot_of(code);
    for (;; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (s.id == kMissing) break;
      if (s.key == code) {
        ++s.count;
        return s.id;
      }
    }
    if ((codes_.size() + 1) * 2 > slots_.size()) {
      rehash(slots_.size() * 2);
      return insert(code);
    }
    slots_[i] = {code, static_cast<std::uint32_t>(codes_.size()), 1};
    codes_.push_back(code);
    return slots_[i].id;
  }
  std::uint32_t find(std::uint64_t code) const {
    for (std::size_t i = slot_of(code);; i = (i + 1) & mask_) {
      if (slots_[i].id == kMissing) return kMissing;
      if (slots_[i].key == code) return slots_[i].id;
    }
  }
  /// Inserts every code in order, each slot prefetched kPrefetchAhead codes ahead.
  void insert_all(std::span<const std::uint64_t> codes) {
    for (std::size_t i = 0; i < codes.size(); ++i) {
      if (i + kPrefetchAhead < codes.size()) prefetch(codes[i + kPrefetchAhead]);
      insert(codes[i]);
    }
  }
  /// Starts loading `code`'s slot into the cache.
  void prefetch(std::uint64_t code) const { __builtin_prefetch(&slots_[slot_of(code)]); }
  std::size_t size() const { return codes_.size(); }
  /// Codes by cell number.
  const std::vector<std::uint64_t>& codes() const { return codes_; }
  /// Points counted by cell number.
  std::vector<std::uint64_t> counts() const {
    std::vector<std::uint64_t> c(codes_.size(), 0);
    for (const Slot& s : slots_)
      if (s.id != kMissing) c[s.id] = s.count;
    return c;
  }
  std::uint64_t memory_bytes() const { return slots_.size() * sizeof(Slot) + codes_.capacity() * 8; }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t id = kMissing;
    std::uint32_t count = 0;
  };
  std::size_t slot_of(std::uint64_t code) const {
    return static_cast<std::size_t>((code * 0x9E3779B97F4A7C15ULL) >> shift_);
  }
  void rehash(std::size_t capacity) {
    std::vector<Slot> old(capacity);
    old.swap(slots_);
    mask_ = capacity - 1;
    shift_ = 64 - std::countr_zero(capacity);
    for (const Slot& s : old) {
      if (s.id == kMissing) continue;
      std::size_t i = slot_of(s.key);
      while (slots_[i].id != kMissing) i = (i + 1) & mask_;
      slots_[i] = s;
    }
  }

  std::vector<Slot> slots_;
  std::vector<std::uint64_t> codes_;
  std::size_t mask_ = 0;
  int shift_ = 64;
};

}  // namespace crust::grid
