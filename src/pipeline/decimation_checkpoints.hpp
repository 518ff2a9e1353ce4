// The decimation's checkpoints, level by level (resume after a crash): a killed decimation
// continues after its last complete iteration instead of starting over.
#pragma once

#include <filesystem>

#include "crust/decimate/decimation.hpp"
#include "crust/pipeline/config.hpp"
#include "crust/pipeline/resume.hpp"

namespace crust::detail {

/// Checkpoints through `resume` (the step "decimate", whose key was made last): each
/// complete iteration is recorded with merges.bin, nodes.bin and its level's grid files; a
/// resumed run continues from the last one a killed run left. The test hook
/// run.debug_stop_after = "decimate-level-N" kills the process once iteration N is recorded.
DecimationCheckpoints decimation_checkpoints(ResumeState& resume, const std::filesystem::path& workdir,
                                             const Config& config);

}  // namespace crust::detail
