// The stages of a run, declared once, in the order a run goes through them: each has a typed
// id, the name the report, the progress display, the log and tools/bench use, its group, what
// it does, and whether the configuration enables it. `crust config --stages` prints the list
// (as JSON with --json). The code that runs each stage is the function named after it in
// src/pipeline/ (pipeline.cpp, preprocess_stage.cpp, core_stages.cpp, repair_stages.cpp).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "crust/pipeline/config.hpp"

namespace crust {

enum class StageId : std::uint8_t {
  grid, knn, outliers, analyse, denoise, decimate, load, prepare, delaunay, circumcentres, normals,
  voronoi_filter, prefilter, manifold_extraction, fan_filter, boundary_filter, hole_filling, stray_components,
  assemble, replay, input_positions, translate_back, manifold, write, inspect,
};

/// The groups: the front end (input to the points handed to the core), the CRUST core, the
/// repair, and the back end (back to the input's points, the output).
enum class StageGroup : std::uint8_t { front, core, repair, back };

struct StageInfo {
  StageId id;
  std::string_view name;
  StageGroup group;
  std::string_view description;  // what it does, and when it runs beyond the configuration
  bool (*enabled)(const Config&);  // whether the configuration switches it on
};

/// Every stage in run order.
std::span<const StageInfo> stages();
const StageInfo& stage_info(StageId id);
std::string_view group_name(StageGroup group);

/// The list as text (one line per stage: name, group, on/off under `config`, description)
/// or as JSON (an array of {name, group, enabled, description}).
std::string stages_as_text(const Config& config);
std::string stages_as_json(const Config& config);

}  // namespace crust
