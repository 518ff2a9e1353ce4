// Internal: where a reader puts the vertex records it parses, in file order. Either collects
// them all (meshes, small files) or hands them on in fixed-size batches (streaming).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include "crust/util/types.hpp"

namespace crust::io {

class PointSink {
 public:
  using Flush = std::function<void(std::span<const Vec3> records)>;

  /// Collects every record; take() returns them.
  PointSink() = default;
  /// Calls `flush` with each `batch` consecutive records (the last batch may be shorter, on
  /// finish()).
  PointSink(Flush flush, std::size_t batch) : flush_(std::move(flush)), batch_(batch) {
    buffer_.reserve(batch);
  }

  /// A hint from the header; collecting sinks reserve it (bounded by the caller).
  void expect(std::uint64_t n) {
    if (!flush_) buffer_.reserve(static_cast<std::size_t>(n));
  }
  void add(const Vec3& p) {
    buffer_.push_back(p);
    if (buffer_.size() == batch_) flush();
  }
  /// Hands on what is left (batched sinks).
  void finish() {
    if (flush_ && !buffer_.empty()) flush();
  }
  std::uint64_t count() const { return flushed_ + buffer_.size(); }
  /// A reader's warning about the file; logged unless the warnings are off (a source read
  /// in several passes warns on the first only).
  void warn(const std::string& message) const {
    if (warnings_) spdlog::warn("{}", message);
  }
  void set_warnings(bool on) { warnings_ = on; }
  /// A share's count line (a .pts file read in shares): the whole file's count is known only
  /// when every share's records are summed, so the share hands it on instead of warning.
  void announce(std::uint64_t count) { announced_ = count; }
  std::optional<std::uint64_t> announced() const { return announced_; }
  std::vector<Vec3> take() { return std::move(buffer_); }

 private:
  void flush() {
    if (!flush_) return;
    flush_(buffer_);
    flushed_ += buffer_.size();
    buffer_.clear();
  }

  Flush flush_;
  std::size_t batch_ = std::numeric_limits<std::size_t>::max();
  std::vector<Vec3> buffer_;
  std::uint64_t flushed_ = 0;
  bool warnings_ = true;
  std::optional<std::uint64_t> announced_;
};

}  // namespace crust::io
