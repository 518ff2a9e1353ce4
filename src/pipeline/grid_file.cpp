// `crust grid`: the input's grid built into a kept work directory, and optionally its
// k-nearest-neighbour figures (pipeline.hpp).
#include "crust/io/point_stream.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/pipeline/work_directory.hpp"
#include "crust/util/memory.hpp"
#include "pipeline/run_stages.hpp"

namespace crust {

void build_grid_file(const std::filesystem::path& input, const std::filesystem::path& workdir, const Config& config,
                     Report& report, std::size_t knn_k) {
  PrivateMemorySampler sampler;
  report.input = input.string();
  report.output = workdir.string();
  PointStream stream(input);
  const WorkDirectory work(workdir, true);  // kept: the grid is what `crust grid` is for
  const DiskGrid grid = grid_stage(stream, workdir, config, report);
  if (knn_k > 0) knn_stage(grid, knn_k, config, report);
  report.peak_rss_bytes = peak_rss_bytes();
  report.peak_private_bytes = sampler.peak();
}

}  // namespace crust
