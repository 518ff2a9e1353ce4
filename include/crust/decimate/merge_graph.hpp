// The merge graph of the decimation (thesis 7.3, 12.1): a forest whose leaves are the original
// points (ids 0 .. leaves-1: the records of the first grid) and whose inner nodes are merged
// points (ids leaves, leaves + 1, ... in order of creation); the roots are the reduced points.
//
// On disk, in the work directory, append-only:
//   merges.bin  "CRUSTMRG", uint32 version (2), uint32 0, uint64 leaves, then per iteration
//               "ITER", uint32 iteration, uint64 merge count, count x {uint64 parent, a, b}
//   nodes.bin   per node id: float64 x, y, z (relative to the first grid's origin), uint32
//               weight (the number of original points it stands for) and uint32 0
// Version 1 held float32 positions: 1e6 from the origin their steps of 0.06 folded the
// replay of unit spheres (1,285 of 80k triangles tilted past 25 degrees, against 2).
// All integers little endian.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace crust {

struct Merge {
  std::uint64_t parent, a, b;
};

struct GraphNode {
  double x, y, z;
  std::uint32_t weight;
  std::uint32_t reserved = 0;  // written as 0: no uninitialised padding reaches the file
};

inline constexpr std::uint32_t kMergeGraphVersion = 2;

/// Appends iterations to merges.bin. Throws crust::Error (resource) naming the file.
class MergeGraphWriter {
 public:
  MergeGraphWriter(const std::filesystem::path& path, std::uint64_t leaves);
  /// Continues the graph of `path` after its first `bytes` (complete iterations; a resumed
  /// decimation), cutting what a killed run wrote after them.
  static MergeGraphWriter resume(const std::filesystem::path& path, std::uint64_t bytes);
  /// The bytes written so far (complete iterations after end_iteration).
  std::uint64_t bytes() const;
  ~MergeGraphWriter();
  MergeGraphWriter(const MergeGraphWriter&) = delete;
  MergeGraphWriter& operator=(const MergeGraphWriter&) = delete;
  MergeGraphWriter(MergeGraphWriter&&) noexcept;
  /// An iteration's merges may come in several pieces, between begin and end.
  void begin_iteration(std::uint32_t iteration);
  void append(std::span<const Merge> merges);
  void end_iteration();
  void close();

 private:
  struct Impl;
  explicit MergeGraphWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Reads merges.bin: the iteration table on open, one iteration's merges on demand.
/// Throws crust::Error (input) naming the file for a bad magic, version or a truncated file.
class MergeGraphReader {
 public:
  explicit MergeGraphReader(const std::filesystem::path& path);
  ~MergeGraphReader();
  MergeGraphReader(MergeGraphReader&&) noexcept;
  MergeGraphReader& operator=(MergeGraphReader&&) noexcept;

  std::uint64_t leaves() const;
  std::size_t iterations() const;
  std::uint64_t merges(std::size_t iteration) const;  // count
  std::vector<Merge> read(std::size_t iteration) const;
  /// The merge that made node `parent` (read from the mapped file), none for a leaf or an id
  /// beyond the last merge. Throws crust::Error (input) when the file breaks the numbering.
  std::optional<Merge> merge_of(std::uint64_t parent) const;
  /// The iteration that made node `parent` (none for a leaf or an id beyond the last merge).
  std::optional<std::size_t> iteration_of(std::uint64_t parent) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A copy of a merge graph that holds only some of its merges (a rank's share of a replay
/// spread over ranks): the layout and size of the whole graph's merges.bin, a sparse file
/// with every iteration's header, each merge set in its place; MergeGraphReader reads it
/// (the merges never set read as zeros). Throws crust::Error (resource) naming the file.
class SparseMergeGraph {
 public:
  SparseMergeGraph(const std::filesystem::path& path, std::uint64_t leaves, const std::vector<std::uint64_t>& counts);
  ~SparseMergeGraph();
  SparseMergeGraph(const SparseMergeGraph&) = delete;
  SparseMergeGraph& operator=(const SparseMergeGraph&) = delete;
  /// Merge m in its place (m.parent: leaves + the merges before it). Throws crust::Error
  /// (input) for a parent beyond the graph.
  void set(const Merge& m);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct MergeGraphCheck {
  bool ok = false;
  std::string problem;  // the first violated invariant, empty when ok
  std::uint64_t leaves = 0, merges = 0, roots = 0;
};

/// Verifies the invariants: parents numbered leaves, leaves + 1, ... in order; children
/// existing before their parent; every node a child at most once (so every original point is
/// exactly one leaf of exactly one tree); and, with `nodes` (nodes.bin), leaf weights 1,
/// weight(parent) = weight(a) + weight(b), root weights summing to the leaves.
MergeGraphCheck check_merge_graph(const std::filesystem::path& merges,
                                  const std::filesystem::path& nodes = {});

}  // namespace crust
