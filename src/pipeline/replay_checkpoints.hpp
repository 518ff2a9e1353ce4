// The streamed replay's checkpoints, region by region (resume after a crash): a killed replay
// continues after its last complete region instead of starting over.
#pragma once

#include <filesystem>

#include "crust/pipeline/config.hpp"
#include "crust/pipeline/resume.hpp"
#include "crust/replay/streamed_replay.hpp"

namespace crust::detail {

/// The staged mesh's files in the work directory, which the streamed replay appends to.
inline constexpr const char* kStagedVerticesFile = "staged_vertices.bin";
inline constexpr const char* kStagedFacesFile = "staged_faces.bin";

/// Checkpoints through `resume` (the step "replay", whose key was made last): after each
/// region, the replay's state file (replay-state-0.bin and -1.bin alternate) and the staged
/// files as far as they are written; a resumed run continues after the last region a killed
/// run recorded. The test hook run.debug_stop_after = "replay-region-N" kills the process
/// once region N is recorded.
StreamedReplayCheckpoints replay_checkpoints(ResumeState& resume, const std::filesystem::path& workdir,
                                             const Config& config);

}  // namespace crust::detail
