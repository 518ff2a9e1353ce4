// The results of the resumable steps that live only in memory, as files of the work
// directory: the decimation's reduced points (the merge graph is on disk already) and the
// reduced mesh after the repair, with the stray points. Plain binary, this machine's byte
// order (a work directory is read back by the crust that wrote it).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <optional>

#include <nlohmann/json_fwd.hpp>

#include "crust/decimate/decimation.hpp"
#include "crust/io/staged_mesh.hpp"
#include "crust/util/types.hpp"
#include "pipeline/resumable_step.hpp"

namespace crust::detail {

inline constexpr const char* kReducedPointsFile = "reduced.bin";
inline constexpr const char* kReducedMeshFile = "mesh.bin";

void save_reduced_points(const DecimationResult& decimation, const std::filesystem::path& file);
/// `decimation`'s reduced points and nodes from `file` (its other fields are the caller's).
void load_reduced_points(DecimationResult& decimation, const std::filesystem::path& file);

void save_mesh(const Mesh& mesh, const std::vector<std::uint64_t>& stray_points, const std::filesystem::path& file);
void load_mesh(Mesh& mesh, std::vector<std::uint64_t>& stray_points, const std::filesystem::path& file);

/// The replay's result: a streamed replay's staged files, where they are (their counts,
/// bounds and index width as the state); an in-memory replay's is not kept.
StepResult save_replay_result(const StagedMesh* staged);
/// That result back into `staged`, its files in `workdir`.
void load_replay_result(const nlohmann::json& state, const std::filesystem::path& workdir,
                        std::optional<StagedMesh>& staged);

}  // namespace crust::detail
