// The manifold extraction's priority queue.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "crust/util/types.hpp"

namespace crust::detail {

// The growth queue: the thesis orders triangles by the angle to the triangle they were
// reached from. A binary heap over millions of triangles is dominated by cache misses;
// buckets of 2 sin(angle / 2) (0.1 degree wide near 0) with FIFO order inside a bucket keep
// the order that matters (flat continuations first) at O(1) per operation.
class BucketQueue {
 public:
  static constexpr int kBuckets = 2048;
  void push(double one_minus_cos, FaceId t) {
    const double key = std::sqrt(std::fmax(0.0, 2.0 * one_minus_cos));  // 2 sin(angle/2) in [0, 2]
    const int b = std::min(kBuckets - 1, static_cast<int>(key * (kBuckets / 2)));
    buckets_[b].items.push_back(t);
    if (b < cursor_) cursor_ = b;
    ++size_;
  }
  bool empty() const { return size_ == 0; }
  FaceId pop() {
    while (buckets_[cursor_].head == buckets_[cursor_].items.size()) {
      buckets_[cursor_].items.clear();
      buckets_[cursor_].head = 0;
      ++cursor_;
    }
    --size_;
    return buckets_[cursor_].items[buckets_[cursor_].head++];
  }

 private:
  struct Bucket {
    std::vector<FaceId> items;
    std::size_t head = 0;
  };
  std::array<Bucket, kBuckets> buckets_{};
  int cursor_ = 0;
  std::size_t size_ = 0;
};

}  // namespace crust::detail
