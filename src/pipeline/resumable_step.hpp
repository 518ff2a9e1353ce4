// A step of a run that a resumed run may take from the work directory (resume.hpp): it runs
// and marks its result complete, or its result is loaded; the test hook
// run.debug_stop_after kills the process right after the step is complete, as the OOM
// killer would.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "crust/pipeline/config.hpp"
#include "crust/pipeline/report.hpp"
#include "crust/pipeline/resume.hpp"

namespace crust::detail {

/// What a completed step keeps: the files of its result (relative to the work directory)
/// and its state.
struct StepResult {
  std::vector<std::string> files;
  nlohmann::json state = nlohmann::json::object();
  bool kept = true;  // false: not marked complete (a resumed run runs the step again)
};

struct ResumableStep {
  std::string name;                  // its manifest, and the value of run.debug_stop_after
  std::vector<std::string> depends;  // prefixes of the configuration keys it depends on
  std::function<void()> run;
  std::function<StepResult()> save;  // after run
  std::function<void(const nlohmann::json& state)> load;
};

void run_resumable(const ResumableStep& step, ResumeState& resume, const Config& config, Report& report);

/// The test hook: kills the process (SIGKILL, as the OOM killer would) when
/// run.debug_stop_after is `point` (a step, or a checkpoint such as "decimate-level-2").
void debug_stop(const Config& config, const std::string& point);

}  // namespace crust::detail
