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
};

struct ResumableStep {
  std::string name;                  // its manifest, and the value of run.debug_stop_after
  std::vector<std::string> depends;  // prefixes of the configuration keys it depends on
  std::function<void()> run;
  std::function<StepResult()> save;  // after run
  std::function<void(const nlohmann::json& state)> load;
};

void run_resumable(const ResumableStep& step, ResumeState& resume, const Config& config, Report& report);

}  // namespace crust::detail
