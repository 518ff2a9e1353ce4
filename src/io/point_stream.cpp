// PointStream: the reader for the file's extension, run over the mapped file, its records
// handed on in batches with their file indices, non-finite ones dropped and counted.
#include "crust/io/point_stream.hpp"

#include <algorithm>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "crust/util/checksum.hpp"
#include "crust/util/error.hpp"
#include "io/file_buffer.hpp"
#include "io/readers.hpp"

namespace crust {

namespace {

using Reader = void (*)(const std::string& file, std::string_view data, io::PointSink& points);
/// A share of the records (ReadShare); false when the file cannot be cut.
using ShareReader = bool (*)(const std::string& file, std::string_view data, const ReadShare& share,
                             io::PointSink& points);

struct PointFormat {
  std::string_view extension;
  Reader read;
  ShareReader read_share = nullptr;  // none: part 0 reads the whole file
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

bool ply_share(const std::string& file, std::string_view data, const ReadShare& share, io::PointSink& points) {
  return io::read_ply_share(file, data, share, points);
}
bool text_share(const std::string& file, std::string_view data, const ReadShare& share, io::PointSink& points) {
  io::read_text_share(file, data, false, share, points);
  return true;
}
bool pts_share(const std::string& file, std::string_view data, const ReadShare& share, io::PointSink& points) {
  io::read_text_share(file, data, true, share, points);
  return true;
}
bool las_share(const std::string& file, std::string_view data, const ReadShare& share, io::PointSink& points) {
  io::read_las_share(file, data, share, points);
  return true;
}

constexpr std::array<PointFormat, 9> kFormats{{
    {".ply", ply_points, ply_share},
    {".xyz", text_points, text_share},
    {".pts", pts_points, pts_share},
    {".txt", text_points, text_share},
    {".csv", text_points, text_share},
    {".off", off_points},
    {".obj", obj_points},
    {".drc", draco_points},
    {".las", io::read_las, las_share},
}};

const PointFormat& find_format(const std::filesystem::path& path) {
  const std::string ext = io::lowercase_extension(path);
  if (ext == ".laz") {
    throw input_error(path.string(),
                      "LAZ (compressed LAS) is not supported: decompress it to .las first, "
                      "e.g. with `laszip` or PDAL");
  }
  for (const PointFormat& f : kFormats) {
    if (f.extension == ext) return f;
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
  ShareReader read_share = nullptr;
  io::FileBuffer file;
  std::uint64_t records = 0;
  std::uint64_t dropped = 0;
  std::uint64_t scans = 0;  // the readers' warnings are logged on the first scan only
  std::optional<std::uint64_t> announced;  // a share's .pts count line
  std::optional<std::uint64_t> checksum;   // of the whole file, from the first whole pass

  /// Throws crust::Error (input) naming the file when it is no longer the file first read.
  void check_unchanged(const char* when) const {
    if (const std::string change = io::identity_change(path, file.identity); !change.empty())
      throw changed(when, change);
  }
  Error changed(const char* when, const std::string& change) const {
    return input_error(path.string(), "the input changed while crust ran (" + change + ", found " + when +
                                          "): its points would no longer be the ones the mesh was made of; run "
                                          "again on the finished file");
  }
  /// After a whole pass: the checksum of what was read, the first one kept, later ones compared.
  void check_contents() {
    const std::uint64_t now = bytes_checksum(file.view());
    if (checksum && *checksum != now) throw changed("after a later pass over it", "its contents differ");
    checksum = now;
  }
};

PointStream::PointStream(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  const PointFormat& format = find_format(path);
  impl_->read = format.read;
  impl_->read_share = format.read_share;
  impl_->file = io::load_file(path);
}

PointStream::PointStream(PointStream&&) noexcept = default;
PointStream& PointStream::operator=(PointStream&&) noexcept = default;
PointStream::~PointStream() = default;

void PointStream::scan(const Visitor& visit) { scan_share(ReadShare{}, 0, visit); }

void PointStream::scan_share(const ReadShare& share, std::uint64_t first_index, const Visitor& visit) {
  std::vector<Vec3> kept;
  std::vector<std::uint64_t> index;
  kept.reserve(kBatchSize);
  index.reserve(kBatchSize);
  std::uint64_t record = first_index;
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
  const std::string file = impl_->path.string();
  // The readers' warnings on the first pass only: a share warns of what it alone can see
  // (the last share of a PLY, data after the records); a .pts share's count line is handed on.
  sink.set_warnings(impl_->scans++ == 0);
  impl_->check_unchanged("before a pass over it");
  if (share.parts <= 1) {
    impl_->read(file, impl_->file.view(), sink);
    impl_->check_contents();
  } else {
    const bool cut = impl_->read_share && impl_->read_share(file, impl_->file.view(), share, sink);
    if (!cut && share.part == 0) impl_->read(file, impl_->file.view(), sink);
  }
  sink.finish();
  impl_->check_unchanged("after a pass over it");
  impl_->records = record - first_index;
  impl_->dropped = dropped;
  impl_->announced = sink.announced();
}

std::uint64_t PointStream::content_checksum() {
  if (!impl_->checksum) {
    impl_->check_unchanged("before its checksum");
    impl_->checksum = bytes_checksum(impl_->file.view());
  }
  return *impl_->checksum;
}

void PointStream::note_counts(std::uint64_t points_in_file, std::uint64_t dropped_nonfinite) {
  impl_->records = points_in_file;
  impl_->dropped = dropped_nonfinite;
}

const std::filesystem::path& PointStream::path() const { return impl_->path; }
std::uint64_t PointStream::file_bytes() const { return impl_->file.map.size(); }
std::uint64_t PointStream::points_in_file() const { return impl_->records; }
std::uint64_t PointStream::dropped_nonfinite() const { return impl_->dropped; }
std::optional<std::uint64_t> PointStream::announced_count() const { return impl_->announced; }
void PointStream::quiet() { impl_->scans = std::max<std::uint64_t>(impl_->scans, 1); }

}  // namespace crust
