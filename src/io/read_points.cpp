// read_points: one pass of a PointStream, collected in memory.
#include "crust/io/point_io.hpp"

#include <spdlog/spdlog.h>

#include "crust/io/point_stream.hpp"

namespace crust {

PointCloud read_points(const std::filesystem::path& path) {
  PointStream stream(path);
  PointCloud cloud;
  stream.scan([&](const PointBatch& batch) {
    cloud.positions.insert(cloud.positions.end(), batch.positions.begin(), batch.positions.end());
    cloud.input_index.insert(cloud.input_index.end(), batch.input_index.begin(),
                             batch.input_index.end());
  });
  cloud.points_in_file = stream.points_in_file();
  cloud.dropped_nonfinite = stream.dropped_nonfinite();
  if (cloud.dropped_nonfinite > 0) {
    spdlog::warn("{}: dropped {} of {} points with non-finite coordinates", path.string(),
                 cloud.dropped_nonfinite, cloud.points_in_file);
  }
  return cloud;
}

}  // namespace crust
