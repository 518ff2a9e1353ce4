// PointStream: the reader for the file's extension, run over the mapped file, its records
// handed on in batches with their file indices, non-finite ones dropped and counted.
#include "crust/io/point_stream.hpp"

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "crust/util/error.hpp"
#include "io/file_buffer.hpp"
#include "io/readers.hpp"

namespace crust {

namespace {

using Reader = void (*)(const std::string& file, std::string_view data, io::PointSink& points);

struct PointFormat {
  std::string_view extension;
  Reader read;
};

void ply_points(const std::string& file, std::string_view data, io::PointSink& points) {
  io::read_ply(file, data, points, nullptr);
}
void off_points(const std::string& file, std::string_view data, io::PointSink& points) {
  io::read_off(file, data, points, nullptr);
}
void obj_points(const std::string& file, std::string_view data, io::PointSink& points) {
  io::read_obj(file, data, points, nullptr);
}
void draco_points(const std::string& file, std::string_view data, io::PointSink& points) {
  io::read_draco(file, data, points, nullptr);
}
void text_points(const std::string& file, std::string_view data, io::PointSink& points) {
  io::read_text_points(file, data, false, points);
}
void pts_points(const std::string& file, std::string_view data, io::PointSink& points) {
  io::read_text_points(file, data, true, points);
}

constexpr std::array<PointFormat, 9> kFormats{{
    {".ply", ply_points},
    {".xyz", text_points},
    {".pts", pts_points},
    {".txt", text_points},
    {".csv", text_points},
    {".off", off_points},
    {".obj", obj_points},
    {".drc", draco_points},
    {".las", io::read_las},
}};

Reader find_reader(const std::filesystem::path& path) {
  const std::string ext = io::lowercase_extension(path);
  if (ext == ".laz") {
    throw input_error(path.string(),
                      "LAZ (compressed LAS) is not supported: decompress it to .las first, "
                      "e.g. with `laszip` or PDAL");
  }
  for (const PointFormat& f : kFormats) {
    if (f.extension == ext) return f.read;
  }
  std::string supported;
  for (const PointFormat& f : kFormats) {
    supported += (supported.empty() ? "" : ", ") + std::string(f.extension);
  }
  const std::string what =
      ext.empty() ? "no file extension" : "unsupported extension '" + ext + "'";
  throw input_error(path.string(),
                    "cannot read points: " + what + " (supported: " + supported + ")");
}

}  // namespace

struct PointStream::Impl {
  std::filesystem::path path;
  Reader read = nullptr;
  io::FileBuffer file;
  std::uint64_t records = 0;
  std::uint64_t dropped = 0;
  std::uint64_t scans = 0;  // the readers' warnings are logged on the first scan only
};

PointStream::PointStream(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->read = find_reader(path);
  impl_->file = io::load_file(path);
}

PointStream::PointStream(PointStream&&) noexcept = default;
PointStream& PointStream::operator=(PointStream&&) noexcept = default;
PointStream::~PointStream() = default;

void PointStream::scan(const Visitor& visit) {
  std::vector<Vec3> kept;
  std::vector<std::uint64_t> index;
  kept.reserve(kBatchSize);
  index.reserve(kBatchSize);
  std::uint64_t record = 0;
  std::uint64_t dropped = 0;
  io::PointSink sink(
      [&](std::span<const Vec3> records) {
        kept.clear();
        index.clear();
        for (const Vec3& p : records) {
          if (is_finite(p)) {
            kept.push_back(p);
            index.push_back(record);
          } else {
            ++dropped;
          }
          ++record;
        }
        if (!kept.empty()) visit(PointBatch{kept, index});
      },
      kBatchSize);
  sink.set_warnings(impl_->scans++ == 0);
  impl_->read(impl_->path.string(), impl_->file.view(), sink);
  sink.finish();
  impl_->records = record;
  impl_->dropped = dropped;
}

const std::filesystem::path& PointStream::path() const { return impl_->path; }
std::uint64_t PointStream::file_bytes() const { return impl_->file.map.size(); }
std::uint64_t PointStream::points_in_file() const { return impl_->records; }
std::uint64_t PointStream::dropped_nonfinite() const { return impl_->dropped; }

}  // namespace crust
