// estimated_point_count (point_stream.hpp): a PLY or LAS header's count, or the file's size
// over the mean line length of its first MiB.
#include <algorithm>
#include <cstdint>
#include <string_view>

#include "crust/io/point_stream.hpp"
#include "crust/util/error.hpp"
#include "io/file_buffer.hpp"
#include "io/las_header.hpp"
#include "io/ply_header.hpp"

namespace crust {

namespace {

constexpr std::size_t kSampledBytes = std::size_t{1} << 20;

/// The size over the mean length of the lines in the first kSampledBytes (a file of one
/// partial line: one point).
std::uint64_t text_lines(std::string_view data) {
  const std::string_view sample = data.substr(0, std::min(data.size(), kSampledBytes));
  const auto lines = static_cast<std::uint64_t>(std::count(sample.begin(), sample.end(), '\n'));
  if (lines == 0) return 1;
  if (sample.size() == data.size()) return lines + (data.back() == '\n' ? 0 : 1);
  return static_cast<std::uint64_t>(static_cast<double>(data.size()) * static_cast<double>(lines) /
                                    static_cast<double>(sample.size()));
}

}  // namespace

std::uint64_t estimated_point_count(const std::filesystem::path& path) {
  try {
    const io::FileBuffer file = io::load_file(path);
    const std::string_view data = file.view();
    const std::string ext = io::lowercase_extension(path);
    if (ext == ".ply") {
      for (const io::PlyElement& e : io::parse_ply_header(path.string(), data).elements)
        if (e.name == "vertex") return e.count;
      return 0;
    }
    if (ext == ".las") return io::parse_las_header(path.string(), data).count;
    if (ext == ".drc") return data.size();
    return text_lines(data);
  } catch (const Error&) {
    return 0;  // the reader says what is wrong when the input is read
  }
}

}  // namespace crust
