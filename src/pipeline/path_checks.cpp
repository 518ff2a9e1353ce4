// Writes never land on reads (path_checks.hpp).
#include "crust/pipeline/path_checks.hpp"

#include <algorithm>
#include <system_error>

#include <spdlog/spdlog.h>

#include "crust/io/tileset.hpp"
#include "crust/pipeline/config.hpp"
#include "crust/util/atomic_file.hpp"
#include "crust/util/error.hpp"

namespace crust {

namespace fs = std::filesystem;

namespace {

fs::path resolved(const fs::path& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::absolute(p).lexically_normal() : r;
}

bool inside(const fs::path& path, const fs::path& dir) {
  const fs::path p = resolved(path), d = resolved(dir);
  const auto [mismatch_d, mismatch_p] = std::mismatch(d.begin(), d.end(), p.begin(), p.end());
  if (mismatch_d == d.end()) return true;
  // A trailing slash leaves one empty element in `d`.
  return std::next(mismatch_d) == d.end() && mismatch_d->empty();
}

[[noreturn]] void refuse(const RunPath& w, const std::string& what, const RunPath& r) {
  throw config_error("the " + w.role + " " + w.path.string() + " " + what + " the " + r.role + " " +
                     r.path.string() + ": nothing was done; choose another " + w.role + " path");
}

}  // namespace

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool same = fs::equivalent(a, b, ec);
    if (!ec) return same;
  }
  return resolved(a) == resolved(b);
}

void check_run_paths(const RunPaths& paths) {
  for (std::size_t i = 0; i < paths.writes.size(); ++i) {
    const RunPath& w = paths.writes[i];
    if (w.path.empty()) continue;
    for (const RunPath& r : paths.reads)
      if (!r.path.empty() && same_file(w.path, r.path)) refuse(w, "is", r);
    for (std::size_t j = i + 1; j < paths.writes.size(); ++j)
      if (!paths.writes[j].path.empty() && same_file(w.path, paths.writes[j].path)) refuse(w, "is also", paths.writes[j]);
  }
  // A path inside a directory the run empties or replaces would go with it.
  const auto refuse_inside = [&](const std::vector<fs::path>& dirs, const std::string& before, const std::string& after) {
    for (const fs::path& dir : dirs) {
      if (dir.empty()) continue;
      for (const auto* list : {&paths.reads, &paths.writes})
        for (const RunPath& p : *list)
          if (!p.path.empty() && inside(p.path, dir))
            throw config_error("the " + p.role + " " + p.path.string() + " lies inside " + before + dir.string() + after);
    }
  };
  refuse_inside(paths.work_directories, "the work directory ",
                ", which is emptied at the end: nothing was done; choose another work directory");
  refuse_inside(paths.replaced_directories, "",
                ", the directory a tileset output replaces: nothing was done; put it elsewhere");
}

/// Creates the missing directories above an output (as `crust run` always did).
void create_parent_directory(const std::filesystem::path& path) {
  if (path.empty() || path.parent_path().empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) throw resource_error(path.string() + ": cannot create its directory " + path.parent_path().string() + " (" +
                               ec.message() + ")");
}

/// A .drc output that may become a tileset (output.tiles, or a mesh too large for one .drc)
/// takes the directory named after it: one that is not a tileset of crust's is refused now,
/// before any work, when the output is a tileset for sure; otherwise a warning says that it
/// would be refused then.
void check_tileset_directory(const std::filesystem::path& output, const Config& config) {
  const std::filesystem::path dir = tileset_directory(output);
  if (dir.empty()) return;
  if (config.output.tiles) return check_tileset_target(dir);
  if (std::error_code ec; !std::filesystem::exists(dir, ec)) return;
  if (const std::filesystem::path foreign = foreign_tileset_entry(dir); !foreign.empty())
    spdlog::warn("{}: should this output become a tileset (a mesh too large for one .drc), {} is in the way and "
                 "the run would fail then: it is not a tileset of crust's",
                 output.string(), dir.string());
}

}  // namespace crust
