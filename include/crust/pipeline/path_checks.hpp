// Before any work: a run never writes where it reads. Paths are compared by file identity
// (device and inode, std::filesystem::equivalent) when both exist, otherwise after resolving
// `.`, `..` and symbolic links, so `./a/../a/scan.ply`, symlinks and hard links are caught.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace crust {

struct RunPath {
  std::string role;  // what the run does with it: "input", "config", "output", "report", "log"
  std::filesystem::path path;
};

struct RunPaths {
  std::vector<RunPath> reads;                        // inputs, config and job files
  std::vector<RunPath> writes;                       // outputs, reports, the log
  std::vector<std::filesystem::path> work_directories;  // removed at the end
  std::vector<std::filesystem::path> replaced_directories;  // a tileset output's directory (replaced whole)
};

/// Throws crust::Error (config) naming both paths when a written path is a read one, when
/// two written paths are the same file, when a read or written path lies inside a work
/// directory (which is emptied at the end), or inside a directory an output replaces. Empty
/// paths are ignored.
void check_run_paths(const RunPaths& paths);

/// Creates the missing directories above an output (`reconstruct` as `run`). Throws
/// crust::Error (resource) naming the path when they cannot be created.
void create_parent_directory(const std::filesystem::path& path);

struct Config;
/// A .drc output that may become a tileset (output.tiles, or a mesh too large for one .drc)
/// takes the directory named after it: one that is not a tileset of crust's is refused
/// (crust::Error, resource) now, before any work, when the output is a tileset for sure
/// (output.tiles); otherwise a warning says that it would be refused then.
void check_tileset_directory(const std::filesystem::path& output, const Config& config);

/// True when `a` and `b` name the same file (see above).
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace crust
