// Streaming point input: passes over a point file in batches, so that files larger than
// memory can be read (the file is memory-mapped with sequential access advice; its pages
// belong to the page cache, not to the process). Formats as in point_io.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <functional>
#include <memory>
#include <span>

#include "crust/util/types.hpp"

namespace crust {

/// Consecutive finite points of a file: absolute double positions and each point's record
/// index in the file (non-finite records are dropped, so indices may skip).
struct PointBatch {
  std::span<const Vec3> positions;
  std::span<const std::uint64_t> input_index;
};

/// A share of a file's records that one of `parts` readers (the ranks of an MPI job) reads by
/// itself: binary PLY and LAS by record offsets (records [n * part / parts, n * (part + 1) /
/// parts)), text by byte ranges moved to the next line start, so that every line is in one
/// share; ASCII PLY by its vertex lines (every reader finds them with one pass over the line
/// ends). The shares in part order are the file's records in order. Formats that cannot be
/// cut (OFF, OBJ, Draco, binary PLY whose vertex records vary in size, a truncated file) are
/// part 0's whole, so that its errors are the one-reader errors.
struct ReadShare {
  std::size_t part = 0, parts = 1;
};

class PointStream {
 public:
  static constexpr std::size_t kBatchSize = std::size_t{1} << 16;
  using Visitor = std::function<void(const PointBatch&)>;

  /// Checks the extension and maps the file. Throws crust::Error (input) naming the file:
  /// unknown extension, LAZ, cannot open, empty file.
  explicit PointStream(const std::filesystem::path& path);
  PointStream(PointStream&&) noexcept;
  PointStream& operator=(PointStream&&) noexcept;
  ~PointStream();

  /// One pass over the whole file in file order, `visit` called once per batch (at most
  /// kBatchSize points). Repeatable: every pass yields the same points. A malformed or
  /// truncated file throws crust::Error (input) naming the file and the line or byte offset.
  /// A file that changed since it was opened (its inode, size, modification or change time,
  /// checked before and after every pass, or the checksum of its bytes after each whole pass
  /// against the first's) throws crust::Error (input) naming it: the points must be the same
  /// on every pass. A page of the mapped file that vanishes during a pass (the file truncated
  /// meanwhile) ends the process with that error through interrupt.hpp's SIGBUS handler.
  void scan(const Visitor& visit);

  /// One pass over `share`'s records in file order, their indices counted from `first_index`
  /// (the records of the shares before it: the pass's records_in_share(), summed). Records
  /// dropped and records read by the pass are its own: points_in_file() and
  /// dropped_nonfinite() after it are the share's. Of the readers' warnings about the whole
  /// file, the last share of a PLY gives the one of data after the declared records (as the
  /// whole read does, on the stream's first pass), and a .pts share hands its count line on
  /// (announced_count) for the caller to compare with the shares' records summed.
  void scan_share(const ReadShare& share, std::uint64_t first_index, const Visitor& visit);
  /// The counts of the whole file when the ranks read it in shares (rank 0 reports them).
  void note_counts(std::uint64_t points_in_file, std::uint64_t dropped_nonfinite);
  /// After scan_share of a .pts file cut in shares: the count line the share held (the share
  /// with the first record), which the whole file's record count (every share's, summed)
  /// should match; nothing otherwise (a whole read warns itself).
  std::optional<std::uint64_t> announced_count() const;
  /// No reader's warning from this stream's passes: a second stream of a file another one
  /// has read (they were given then).
  void quiet();

  /// The checksum (util/checksum.hpp) of the whole file's bytes: the first whole pass's, or
  /// computed now by reading the file when no pass has been made (a resumed run).
  std::uint64_t content_checksum();

  const std::filesystem::path& path() const;
  std::uint64_t file_bytes() const;
  /// Records in the file and those dropped for non-finite coordinates (after a pass).
  std::uint64_t points_in_file() const;
  std::uint64_t dropped_nonfinite() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// About how many points `path` holds, without reading them: the count in a PLY or LAS
/// header, else the file's size over the mean length of its first lines (text formats; for
/// OBJ and OFF the face lines count too) or one point per byte (Draco). For planning only (which
/// inputs of a job the ranks share): an unreadable file gives 0, its error comes when it is read.
std::uint64_t estimated_point_count(const std::filesystem::path& path);

}  // namespace crust
