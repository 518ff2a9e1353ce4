// inspect_file (see inspect_file.hpp).
#include "crust/pipeline/inspect_file.hpp"

#include <spdlog/spdlog.h>

#include "crust/io/mesh_io.hpp"
#include "crust/io/mesh_stream.hpp"
#include "crust/io/point_io.hpp"
#include "crust/io/point_stream.hpp"
#include "crust/mesh/streamed_inspect.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "crust/util/safe_directory.hpp"
#include "io/file_buffer.hpp"

namespace crust {

namespace {

/// Bytes per triangle of an inspection in memory: the mesh read (about 40), the sorted
/// half-edges, the union-finds over faces and corners (measured: 20 GiB for the 60M
/// triangles of a 30M-point mesh, 350 per triangle).
constexpr double kInMemoryBytesPerTriangle = 360;
/// Bytes per triangle a streamed inspection keeps in memory (its union-find with parity).
constexpr double kStreamedBytesPerTriangle = 5;

struct Reference {
  Mesh mesh;
  std::vector<Vec3> points;
};

void load_reference(const std::filesystem::path& path, Reference& ref, InspectOptions& options) {
  const std::string ext = io::lowercase_extension(path);
  if (ext == ".ply" || ext == ".off" || ext == ".obj") ref.mesh = read_mesh(path);
  if (!ref.mesh.triangles.empty()) {
    options.reference_mesh = &ref.mesh;
    return;
  }
  ref.points = read_points(path).positions;
  options.reference_points = &ref.points;
}

Inspection streamed(const std::filesystem::path& mesh, const MeshStreamInfo& info, const InspectFileOptions& o,
                    InspectOptions& options, std::uint64_t budget) {
  const ScratchDirectory scratch("crust-inspect");  // for the sort runs: private, fresh (mkdtemp)
  // The union-find takes 5 bytes per triangle; the sorts and the distance batches share most of the rest.
  const double rest = static_cast<double>(budget) - kStreamedBytesPerTriangle * static_cast<double>(info.triangles);
  const auto sorts = static_cast<std::size_t>(std::max(64.0 * (1 << 20), 0.6 * rest));
  StreamedInspector inspector(scratch.path(), sorts, options, info.vertices, info.triangles);
  if (!o.points.empty()) inspector.match_inputs();
  stream_mesh_triangles(mesh, [&](const std::array<std::uint64_t, 3>& k, const std::array<Vec3, 3>& p) {
    inspector.add(k, p);
  });
  if (!o.points.empty()) {
    PointStream points(o.points);
    points.scan([&](const PointBatch& batch) {
      for (const Vec3& p : batch.positions) inspector.add_input_point(position_key(p, options.input_tolerance));
    });
  }
  return inspector.finish();
}

}  // namespace

Inspection inspect_file(const std::filesystem::path& mesh, const InspectFileOptions& o) {
  InspectOptions options;
  options.samples = o.samples;
  options.seed = o.seed;
  if (!o.points.empty()) options.input_tolerance = mesh_position_step(mesh);  // a .drc or tiles: their grid
  Reference reference;
  if (!o.reference.empty()) load_reference(o.reference, reference, options);
  const std::uint64_t budget = resolve_memory_budget(o.memory_budget);
  const MeshStreamInfo info = mesh_stream_info(mesh);
  const double needed = kInMemoryBytesPerTriangle * static_cast<double>(info.triangles);
  const bool stream = o.mode == InspectFileOptions::Mode::streamed ||
                      (o.mode == InspectFileOptions::Mode::automatic && info.streams && needed > static_cast<double>(budget));
  try {
    if (stream) {
      spdlog::info("{}: inspected as a stream ({} triangles; in memory it would need about {}, the budget is {})",
                   mesh.string(), info.triangles, format_byte_size(static_cast<std::uint64_t>(needed)),
                   format_byte_size(budget));
      return streamed(mesh, info, o, options, budget);
    }
    const Mesh m = read_mesh(mesh);
    std::vector<Vec3> input;
    if (!o.points.empty()) {
      input = read_points(o.points).positions;
      options.input_points = &input;
    }
    return inspect_mesh(m, options);
  } catch (const Error& e) {  // the measures know no file names: say which files
    const std::string files = o.reference.empty() ? mesh.string() : mesh.string() + " (reference " + o.reference.string() + ")";
    throw Error(e.kind(), files + ": " + e.what());
  }
}

}  // namespace crust
