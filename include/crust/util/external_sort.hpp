// An external sort of plain records (trivially copyable): records are added in any number;
// whenever the ones held in memory reach the memory allowance they are sorted (in parallel)
// and written to a run file in a directory; for_each then merges the runs (a heap over one
// block of each) and visits every record in order. With a single run, nothing touches the
// disk. The run files are removed with the sorter. Used where a stage must sort more than
// memory holds (crust inspect of a mesh of any size).
#pragma once

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <queue>
#include <string>
#include <type_traits>
#include <vector>

#include <tbb/parallel_sort.h>

#include "crust/util/error.hpp"

namespace crust {

template <class T, class Less = std::less<T>>
class ExternalSorter {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  /// Runs go to `dir`/`name`-K.run; at most `memory_bytes` of records are held at a time.
  ExternalSorter(std::filesystem::path dir, std::string name, std::size_t memory_bytes, Less less = {})
      : dir_(std::move(dir)), name_(std::move(name)), capacity_(std::max<std::size_t>(1024, memory_bytes / sizeof(T))),
        less_(less) {}
  ExternalSorter(const ExternalSorter&) = delete;
  ExternalSorter& operator=(const ExternalSorter&) = delete;
  ~ExternalSorter() {
    std::error_code ec;
    for (const auto& run : runs_) std::filesystem::remove(run, ec);
  }

  void add(const T& record) {
    if (buffer_.capacity() < capacity_ && buffer_.size() == buffer_.capacity()) buffer_.reserve(capacity_);  // no growth by doubling
    if (buffer_.size() >= capacity_) spill();
    buffer_.push_back(record);
    sorted_ = false;
    ++size_;
  }
  std::size_t size() const { return size_; }
  std::size_t runs() const { return runs_.size(); }

  /// Calls visit(record) for every record in order. May be called again (the runs stay).
  template <class Visit>
  void for_each(Visit&& visit) {
    if (runs_.empty()) {
      if (!sorted_) tbb::parallel_sort(buffer_.begin(), buffer_.end(), less_), sorted_ = true;
      for (const T& r : buffer_) visit(r);
      return;
    }
    if (!buffer_.empty()) spill();
    std::vector<Reader> readers;
    readers.reserve(runs_.size());
    const std::size_t block = std::max<std::size_t>(256, capacity_ / (2 * runs_.size()));
    for (const auto& run : runs_) readers.emplace_back(run, block);
    const auto later = [&](std::size_t a, std::size_t b) { return less_(readers[b].front(), readers[a].front()); };
    std::priority_queue<std::size_t, std::vector<std::size_t>, decltype(later)> heap(later);
    for (std::size_t i = 0; i < readers.size(); ++i)
      if (readers[i].fill()) heap.push(i);
    while (!heap.empty()) {
      const std::size_t i = heap.top();
      heap.pop();
      visit(readers[i].front());
      if (readers[i].pop()) heap.push(i);
    }
  }

 private:
  struct Reader {
    Reader(const std::filesystem::path& path, std::size_t block) : in(path, std::ios::binary), path(path), block(block) {
      if (!in) throw resource_error(path.string() + ": cannot read the sort run");
    }
    bool fill() {
      records.resize(block);
      in.read(reinterpret_cast<char*>(records.data()), static_cast<std::streamsize>(block * sizeof(T)));
      records.resize(static_cast<std::size_t>(in.gcount()) / sizeof(T));
      at = 0;
      if (in.bad()) throw resource_error(path.string() + ": reading the sort run failed");
      return !records.empty();
    }
    const T& front() const { return records[at]; }
    bool pop() { return ++at < records.size() || fill(); }
    std::ifstream in;
    std::filesystem::path path;
    std::size_t block, at = 0;
    std::vector<T> records;
  };

  void spill() {
    tbb::parallel_sort(buffer_.begin(), buffer_.end(), less_);
    const std::filesystem::path run = dir_ / (name_ + "-" + std::to_string(runs_.size()) + ".run");
    std::ofstream out(run, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(buffer_.data()), static_cast<std::streamsize>(buffer_.size() * sizeof(T)));
    out.close();
    if (out.fail()) throw resource_error(run.string() + ": writing the sort run failed (" + std::strerror(errno) + ")");
    runs_.push_back(run);
    buffer_.clear();
    sorted_ = false;
  }

  std::filesystem::path dir_;
  std::string name_;
  std::size_t capacity_;
  Less less_;
  std::vector<T> buffer_;
  std::vector<std::filesystem::path> runs_;
  std::size_t size_ = 0;
  bool sorted_ = false;
};

}  // namespace crust
