// read_points: choose the reader by extension, then keep the finite points.
#include "crust/point_io.hpp"

#include <array>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

#include "crust/error.hpp"
#include "io/file_buffer.hpp"
#include "io/readers.hpp"

namespace crust {

namespace {

using PointReader = std::vector<Vec3> (*)(const std::string& file, std::string_view data);

struct PointFormat {
  std::string_view extension;
  PointReader read;
};

std::vector<Vec3> ply_points(const std::string& file, std::string_view data) {
  return io::read_ply(file, data, io::Faces::skip).vertices;
}
std::vector<Vec3> off_points(const std::string& file, std::string_view data) {
  return io::read_off(file, data, io::Faces::skip).vertices;
}
std::vector<Vec3> obj_points(const std::string& file, std::string_view data) {
  return io::read_obj(file, data, io::Faces::skip).vertices;
}
std::vector<Vec3> draco_points(const std::string& file, std::string_view data) {
  return io::read_draco(file, data, io::Faces::skip).vertices;
}
std::vector<Vec3> text_points(const std::string& file, std::string_view data) {
  return io::read_text_points(file, data, false);
}
std::vector<Vec3> pts_points(const std::string& file, std::string_view data) {
  return io::read_text_points(file, data, true);
}

constexpr std::array<PointFormat, 8> kFormats{{
    {".ply", ply_points},
    {".xyz", text_points},
    {".pts", pts_points},
    {".txt", text_points},
    {".csv", text_points},
    {".off", off_points},
    {".obj", obj_points},
    {".drc", draco_points},
}};

const PointFormat& find_format(const std::filesystem::path& path) {
  const std::string ext = io::lowercase_extension(path);
  for (const PointFormat& f : kFormats) {
    if (f.extension == ext) return f;
  }
  std::string supported;
  for (const PointFormat& f : kFormats) {
    supported += (supported.empty() ? "" : ", ") + std::string(f.extension);
  }
  supported += ", .las";
  const std::string what =
      ext.empty() ? "no file extension" : "unsupported extension '" + ext + "'";
  throw input_error(path.string(),
                    "cannot read points: " + what + " (supported: " + supported + ")");
}

/// Moves the finite records to the front, remembering their index in the file.
PointCloud keep_finite(std::vector<Vec3> records) {
  PointCloud cloud;
  cloud.points_in_file = records.size();
  cloud.input_index.reserve(records.size());
  std::size_t kept = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (!is_finite(records[i])) continue;
    records[kept++] = records[i];
    cloud.input_index.push_back(i);
  }
  records.resize(kept);
  cloud.positions = std::move(records);
  cloud.dropped_nonfinite = cloud.points_in_file - kept;
  return cloud;
}

}  // namespace

PointCloud read_points(const std::filesystem::path& path) {
  const std::string ext = io::lowercase_extension(path);
  if (ext == ".las") return io::read_las(path);
  if (ext == ".laz") {
    throw input_error(path.string(),
                      "LAZ (compressed LAS) is not supported: decompress it to .las first, "
                      "e.g. with `laszip` or PDAL");
  }
  const PointFormat& format = find_format(path);
  const io::FileBuffer buffer = io::load_file(path);
  PointCloud cloud = keep_finite(format.read(path.string(), buffer.view()));
  if (cloud.dropped_nonfinite > 0) {
    spdlog::warn("{}: dropped {} of {} points with non-finite coordinates", path.string(),
                 cloud.dropped_nonfinite, cloud.points_in_file);
  }
  return cloud;
}

}  // namespace crust
