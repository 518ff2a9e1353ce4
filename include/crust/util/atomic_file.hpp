// Output through a temporary file and an atomic rename: nothing half-written is ever left,
// also when the process is interrupted (the temporary is registered with interrupt.hpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace crust {

class AtomicOutput {
 public:
  /// Creates an empty temporary beside `target` (same file system), so that an output that
  /// cannot be written fails here, before any work. Temporaries of `target` left by dead
  /// processes (killed with SIGKILL) are removed. Throws crust::Error (resource) naming
  /// `target` when the temporary cannot be created.
  explicit AtomicOutput(std::filesystem::path target);
  ~AtomicOutput();  // removes the temporary when commit() was not reached
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  /// Renames the temporary onto the target. Throws crust::Error (resource) on failure.
  void commit();
  /// Makes the output a directory `target` instead (a tiled output): the file's temporary is
  /// removed and a temporary directory beside `target` takes its place; commit() replaces a
  /// directory already at `target` only when it is a tileset crust wrote and nothing else
  /// (check_tileset_target: throws here, before the encoding, otherwise), removing the old
  /// tileset file by file after the new one is in place.
  void become_directory(std::filesystem::path target);

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
  bool directory_ = false;
  int slot_ = -1;  // registration for removal on Ctrl-C (crust/interrupt.hpp)
};

/// The outputs of one run (the mesh, the report): each is written to its temporary, then
/// all are renamed into place by commit(), with interrupts held off, so that either every
/// output exists or none was changed.
class OutputSet {
 public:
  /// Adds an output (its temporary is created at once: see AtomicOutput).
  AtomicOutput& add(const std::filesystem::path& target);
  /// Renames every output into place; afterwards an interrupt exits with `exit_status`
  /// (see set_interrupt_exit_status) when it is >= 0.
  void commit(int exit_status = -1);

 private:
  std::vector<std::unique_ptr<AtomicOutput>> outputs_;
};

/// The first entry of `dir` that is not part of a tileset crust wrote (a tileset.json naming
/// crust as its generator, tiles/NNNN.glb and tiles/NNNN.drc, no links): `dir` itself when it
/// is not a directory, its tileset.json when that is not crust's; empty when `dir` is wholly
/// such a tileset.
std::filesystem::path foreign_tileset_entry(const std::filesystem::path& dir);
/// Throws crust::Error (resource) naming `dir` and what is in it when a tileset output may not
/// replace it (foreign_tileset_entry is not empty); nothing when `dir` does not exist.
void check_tileset_target(const std::filesystem::path& dir);
/// Removes a tileset crust wrote, file by file (its tiles, tileset.json, the emptied
/// directories): nothing else that may have come into it.
void remove_crust_tileset(const std::filesystem::path& dir);

/// Writes `bytes` into `temp`, an AtomicOutput's temporary for `target`. Throws crust::Error
/// (resource) naming `target` and `what` it is (a full disk, a file-size limit).
void write_bytes(const std::filesystem::path& temp, std::string_view bytes, const std::filesystem::path& target,
                 const std::string& what);

/// Writes `bytes` to `target` through an AtomicOutput (a temporary renamed into place). With
/// `durable`, the temporary and then its directory are synced, so that after a power cut the
/// file is either complete or absent (resume manifests). Throws crust::Error (resource) naming
/// `target` and `what` it is.
void write_file_atomically(const std::filesystem::path& target, std::string_view bytes, const std::string& what,
                           bool durable = false);

/// Flushes a file's (or a directory's) data to the disk (fsync); a path that cannot be opened is
/// left alone.
void sync_to_disk(const std::filesystem::path& path);

/// The whole file as bytes. Throws crust::Error (input) naming the file and `what` it is when
/// it cannot be read.
std::string read_file_bytes(const std::filesystem::path& path, const std::string& what);

/// Throws crust::Error (resource) naming `dir`, the bytes needed and the bytes free when the
/// file system of `dir` has fewer than `bytes` available to this user for `what`.
void check_free_space(const std::filesystem::path& dir, std::uint64_t bytes, const std::string& what);

}  // namespace crust
