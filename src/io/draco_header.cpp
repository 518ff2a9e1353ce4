// The Draco header check (see draco_header.hpp): the header's fields read with a bounded
// cursor (bitstream 2.x: the 11-byte header, the metadata blocks when flagged, then the point
// count of a point cloud or the vertex and triangle counts of a mesh's connectivity).
#include "io/draco_header.hpp"

#include <cstdint>
#include <cstring>

#include "crust/util/error.hpp"

namespace crust::io {

namespace {

/// Points or triangles a Draco file may hold per byte: far more than Draco's best compression
/// of real data (about 1-2 bits per triangle of connectivity), so that only a header's claim
/// beyond what the file could carry is refused.
constexpr std::uint64_t kDracoElementsPerByte = 256;

/// Reads Draco's header fields (the Draco bitstream specification, versions 2.x), never past the data.
class DracoCursor {
 public:
  explicit DracoCursor(std::string_view data) : data_(data) {}
  bool byte(std::uint8_t& v) {
    if (at_ >= data_.size()) return false;
    v = static_cast<std::uint8_t>(data_[at_++]);
    return true;
  }
  bool varint(std::uint64_t& v) {
    v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      std::uint8_t b = 0;
      if (!byte(b)) return false;
      v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) return true;
    }
    return false;
  }
  bool skip(std::uint64_t n) {
    if (n > data_.size() - at_) return false;
    at_ += n;
    return true;
  }
  bool int32(std::int32_t& v) {
    if (data_.size() - at_ < 4) return false;
    std::memcpy(&v, data_.data() + at_, 4);
    at_ += 4;
    return true;
  }
  /// One metadata block: entries (name, value) and nested blocks (name, block).
  bool metadata(int depth = 0) {
    std::uint64_t entries = 0, children = 0;
    std::uint8_t name = 0;
    if (depth > 32 || !varint(entries)) return false;
    for (std::uint64_t e = 0; e < entries; ++e) {
      std::uint64_t size = 0;
      if (!byte(name) || !skip(name) || !varint(size) || !skip(size)) return false;
    }
    if (!varint(children)) return false;
    for (std::uint64_t c = 0; c < children; ++c)
      if (!byte(name) || !skip(name) || !metadata(depth + 1)) return false;
    return true;
  }

 private:
  std::string_view data_;
  std::size_t at_ = 0;
};

}  // namespace

void check_draco_claimed_sizes(const std::string& file, std::string_view data) {
  if (data.size() < 11 || data.substr(0, 5) != "DRACO") return;  // the decoder says what is wrong
  const auto major = static_cast<std::uint8_t>(data[5]), minor = static_cast<std::uint8_t>(data[6]);
  const auto type = static_cast<std::uint8_t>(data[7]), method = static_cast<std::uint8_t>(data[8]);
  const auto flags = static_cast<std::uint16_t>(static_cast<std::uint8_t>(data[9]) |
                                                static_cast<std::uint8_t>(data[10]) << 8);
  if (major < 2)
    throw input_error(file, "Draco bitstream " + std::to_string(major) + "." + std::to_string(minor) +
                                " (written by Draco before 1.3) is not read: encode it again with a recent draco_encoder");
  DracoCursor in(data);
  in.skip(11);
  std::uint64_t attribute_blocks = 0, id = 0, vertices = 0, faces = 0;
  if (flags & 0x8000) {  // metadata: attribute blocks (id, block), then the geometry's block
    if (!in.varint(attribute_blocks)) return;
    for (std::uint64_t a = 0; a < attribute_blocks; ++a)
      if (!in.varint(id) || !in.metadata()) return;
    if (!in.metadata()) return;
  }
  const auto refuse = [&](std::uint64_t claimed, const char* what) {
    if (claimed > kDracoElementsPerByte * data.size())
      throw input_error(file, "the Draco header claims " + std::to_string(claimed) + " " + what +
                                  ", more than a file of " + std::to_string(data.size()) + " bytes can hold");
  };
  if (type == 0 && method == 1 && major == 2 && minor < 3)  // fuzzing: libdraco's legacy kd-tree decoder trusts
    throw input_error(file, "a Draco " + std::to_string(major) + "." + std::to_string(minor) +  // its attribute data
                                " kd-tree point cloud (an old Draco's) is not read: encode it again with a recent "
                                "draco_encoder (it writes 2.3)");
  if (type == 0) {  // point cloud: an int32 count for both methods
    std::int32_t points = 0;
    if (in.int32(points)) refuse(points < 0 ? std::uint64_t{1} << 40 : static_cast<std::uint64_t>(points), "points");
    return;
  }
  if (type != 1 || major != 2) return;
  std::uint8_t traversal = 0;
  std::uint64_t new_vertices = 0;
  if (method == 1 && (!in.byte(traversal) || (minor < 2 && !in.varint(new_vertices)))) return;  // edgebreaker
  if (method == 1 ? !(in.varint(vertices) && in.varint(faces)) : !(minor >= 2 && in.varint(faces) && in.varint(vertices)))
    return;
  refuse(faces, "triangles");
  refuse(vertices, "vertices");
}

}  // namespace crust::io
