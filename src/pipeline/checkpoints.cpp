// The in-memory results of resumable steps as work files (checkpoints.hpp).
#include "pipeline/checkpoints.hpp"

#include <bit>

#include <nlohmann/json.hpp>

#include "crust/util/binary_archive.hpp"
#include "pipeline/replay_checkpoints.hpp"

namespace crust::detail {
namespace {

constexpr char kMagic[8] = {'c', 'r', 'u', 's', 't', 'c', 'k', '1'};

struct Writer : ArchiveWriter {
  explicit Writer(const std::filesystem::path& file) : ArchiveWriter(file, kMagic, "checkpoint") {}
};
struct Reader : ArchiveReader {
  explicit Reader(const std::filesystem::path& file) : ArchiveReader(file, kMagic) {}
};

}  // namespace

namespace {

// One field list per file, for writing (const) and reading alike.
template <class Archive, class Decimation>
void reduced_points_fields(Archive& a, Decimation& d) {
  a.array(d.reduced.positions);
  a.array(d.reduced.input_index);
  a.value(d.reduced.points_in_file);
  a.value(d.reduced.dropped_nonfinite);
  a.array(d.reduced_nodes);
  a.finish();
}

template <class Archive, class M, class Stray>
void mesh_fields(Archive& a, M& mesh, Stray& stray_points) {
  a.value(mesh.origin);
  a.array(mesh.vertices);
  a.array(mesh.triangles);
  a.array(mesh.vertex_input_index);
  a.array(stray_points);
  a.finish();
}

}  // namespace

void save_reduced_points(const DecimationResult& decimation, const std::filesystem::path& file) {
  Writer w(file);
  reduced_points_fields(w, decimation);
}

void load_reduced_points(DecimationResult& decimation, const std::filesystem::path& file) {
  Reader r(file);
  reduced_points_fields(r, decimation);
}

void save_mesh(const Mesh& mesh, const std::vector<std::uint64_t>& stray_points, const std::filesystem::path& file) {
  Writer w(file);
  mesh_fields(w, mesh, stray_points);
}

void load_mesh(Mesh& mesh, std::vector<std::uint64_t>& stray_points, const std::filesystem::path& file) {
  Reader r(file);
  mesh_fields(r, mesh, stray_points);
}

StepResult save_replay_result(const StagedMesh* staged) {
  // In memory, the replay takes seconds and its mesh fits the budget: keeping it would write
  // a file as large as the output on every run. It runs again.
  if (!staged) return {{}, nlohmann::json::object(), false};
  const Bounds& b = staged->bounds;  // as bit patterns: an empty mesh's are infinite
  nlohmann::json bounds = nlohmann::json::array();
  for (const double v : {b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z}) bounds.push_back(std::bit_cast<std::uint64_t>(v));
  return {{kStagedVerticesFile, kStagedFacesFile},
          {{"staged", {{"vertices", staged->vertex_count}, {"faces", staged->face_count}, {"bounds", bounds},
                       {"wide_index", staged->wide_index}}}}};
}

void load_replay_result(const nlohmann::json& state, const std::filesystem::path& workdir,
                        std::optional<StagedMesh>& staged) {
  const nlohmann::json& j = state.at("staged");  // only a streamed replay is kept
  StagedMesh& s = staged.emplace();
  s.vertices = workdir / kStagedVerticesFile;
  s.faces = workdir / kStagedFacesFile;
  s.vertex_count = j.at("vertices").get<std::uint64_t>();
  s.face_count = j.at("faces").get<std::uint64_t>();
  s.wide_index = j.at("wide_index").get<bool>();
  const auto at = [&](int i) { return std::bit_cast<double>(j.at("bounds").at(i).get<std::uint64_t>()); };
  s.bounds.min = {at(0), at(1), at(2)};
  s.bounds.max = {at(3), at(4), at(5)};
}

}  // namespace crust::detail
