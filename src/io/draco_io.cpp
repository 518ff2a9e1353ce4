// Draco (.drc) meshes through libdraco: encoding for write_mesh, decoding for read_mesh and
// read_points. Draco stores float32 positions: absolute ones (the origin added back before
// encoding) unless that loses precision, then relative ones with the offset as metadata.
#include <draco/attributes/attribute_quantization_transform.h>
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <draco/metadata/geometry_metadata.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

#include "crust/util/error.hpp"
#include "io/draco_header.hpp"
#include "io/position_bits.hpp"
#include "io/position_key.hpp"
#include "io/readers.hpp"

namespace crust::io {

namespace {

using Float3 = std::array<float, 3>;

constexpr int kNormalBits = 10;
/// The Draco metadata entry holding the offset of recentred positions (3 doubles).
constexpr const char* kOriginEntry = "crust_origin";
/// The metadata entry of a tile's scale (1 double): positions are stored in grid units.
constexpr const char* kScaleEntry = "crust_scale";

Float3 to_float(const Vec3& v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}

/// Area-weighted vertex normals (the sum of the unnormalised face normals), unit length;
/// (0, 0, 1) for a vertex without any triangle of non-zero area.
std::vector<Float3> vertex_normals(const Mesh& mesh) {
  std::vector<Vec3> sums(mesh.vertices.size());
  for (const Triangle& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[t[0]];
    const Vec3 n = cross(mesh.vertices[t[1]] - a, mesh.vertices[t[2]] - a);
    for (const PointId i : t) sums[i] += n;
  }
  std::vector<Float3> normals;
  normals.reserve(sums.size());
  for (const Vec3& s : sums) {
    const double length = norm(s);
    normals.push_back(length > 0 ? to_float(s / length) : Float3{0, 0, 1});
  }
  return normals;
}

/// Adds a float32 x 3 attribute with one value per point.
void add_attribute(draco::Mesh& out, draco::GeometryAttribute::Type type,
                   const std::vector<Float3>& values) {
  draco::GeometryAttribute attribute;
  attribute.Init(type, nullptr, 3, draco::DT_FLOAT32, false, sizeof(Float3), 0);
  const int id = out.AddAttribute(attribute, true, static_cast<std::uint32_t>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    out.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(static_cast<std::uint32_t>(i)),
                                         values[i].data());
  }
}

/// The triangles as the mesh's faces.
void set_faces(draco::Mesh& out, const std::vector<Triangle>& triangles) {
  out.SetNumFaces(triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const Triangle& t = triangles[f];
    out.SetFace(draco::FaceIndex(static_cast<std::uint32_t>(f)),
                {draco::PointIndex(t[0]), draco::PointIndex(t[1]), draco::PointIndex(t[2])});
  }
}

/// Warns about what Draco's Edgebreaker encoder (every compression level but 0) leaves out:
/// triangles with a repeated vertex and vertices used by no triangle.
void warn_about_edgebreaker_losses(const std::string& file, const Mesh& mesh) {
  std::size_t degenerate = 0;
  std::vector<bool> used(mesh.vertices.size(), false);
  for (const Triangle& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) ++degenerate;
    for (const PointId i : t) used[i] = true;
  }
  const auto unused = static_cast<std::size_t>(std::count(used.begin(), used.end(), false));
  if (degenerate > 0) {
    spdlog::warn("{}: Draco's Edgebreaker encoder drops {} degenerate triangles (a vertex "
                 "repeated); compression level 0 keeps them",
                 file, degenerate);
  }
  if (unused > 0) {
    spdlog::warn("{}: Draco's Edgebreaker encoder drops {} vertices used by no triangle; "
                 "compression level 0 keeps them",
                 file, unused);
  }
}

/// The Draco form of `mesh`: float32 positions relative to `offset` (zero: absolute),
/// optional normals, the triangles; a non-zero offset is the metadata entry kOriginEntry.
std::unique_ptr<draco::Mesh> to_draco(const Mesh& mesh, bool normals, const Vec3& offset) {
  std::vector<Float3> positions;
  positions.reserve(mesh.vertices.size());
  for (const Vec3& v : mesh.vertices) positions.push_back(to_float(mesh.origin - offset + v));
  auto out = std::make_unique<draco::Mesh>();
  out->set_num_points(static_cast<std::uint32_t>(positions.size()));
  add_attribute(*out, draco::GeometryAttribute::POSITION, positions);
  if (normals) add_attribute(*out, draco::GeometryAttribute::NORMAL, vertex_normals(mesh));
  set_faces(*out, mesh.triangles);
  if (!(offset == Vec3{})) {
    auto metadata = std::make_unique<draco::GeometryMetadata>();
    metadata->AddEntryDoubleArray(kOriginEntry, {offset.x, offset.y, offset.z});
    out->AddMetadata(std::move(metadata));
  }
  return out;
}

/// Where absolute float32 positions would lose more than a tenth of the quantization step
/// (a scan far from its coordinate origin: 6,000 km away, float32 keeps about 0.5 m), the
/// positions are stored relative to the centre of their bounding box instead (whatever
/// mesh.origin is: zero once the exact positions are absolute); zero otherwise.
Vec3 precision_offset(const Mesh& mesh, int position_bits) {
  Bounds b;
  for (const Vec3& v : mesh.vertices) b.extend(mesh.origin + v);
  if (b.empty()) return {};
  double largest = 0, extent = 0;
  for (int i = 0; i < 3; ++i) {
    largest = std::max({largest, std::fabs(b.min[i]), std::fabs(b.max[i])});
    extent = std::max(extent, b.max[i] - b.min[i]);
  }
  const double step = extent / static_cast<double>((std::uint64_t{1} << position_bits) - 1);
  const double float_spacing = std::ldexp(1.0, std::ilogb(std::max(largest, 1e-300)) - 23);
  if (float_spacing <= 0.1 * step) return {};
  // The centre rounded to a whole float32 step of the scan's own size: a short offset to print.
  const double unit = std::ldexp(1.0, std::ilogb(std::max(extent, 1e-300)) - 23);
  const auto middle = [&](int i) { return std::round(0.5 * (b.min[i] + b.max[i]) / unit) * unit; };
  return {middle(0), middle(1), middle(2)};
}

void check_params(const std::string& file, const OutputParams& params) {
  if (params.draco_position_bits < 1 || params.draco_position_bits > 30) {
    throw config_error(file + ": Draco position quantization bits must be in 1..30 (got " +
                       std::to_string(params.draco_position_bits) + ")");
  }
  if (params.draco_compression_level < 0 || params.draco_compression_level > 10) {
    throw config_error(file + ": Draco compression level must be in 0..10 (got " +
                       std::to_string(params.draco_compression_level) + ")");
  }
}

std::unique_ptr<draco::PointCloud> decode(const std::string& file, std::string_view data) {
  check_draco_claimed_sizes(file, data);
  draco::DecoderBuffer buffer;
  buffer.Init(data.data(), data.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodePointCloudFromBuffer(&buffer);
  if (!decoded.ok()) {
    throw input_error(file, "not a Draco mesh: " + decoded.status().error_msg_string());
  }
  return std::move(decoded).value();
}

/// Whether an attribute's values convert to numbers (fuzzing: converting a bool "position" of
/// value 2 is undefined behaviour inside Draco).
bool is_numeric(const draco::PointAttribute& attribute) {
  const draco::DataType type = attribute.data_type();
  return type != draco::DT_BOOL && type != draco::DT_INVALID && type < draco::DT_TYPES_COUNT;
}

/// The values of a numeric attribute, one per point; empty when `attribute` is null or not numeric.
std::vector<Vec3> point_values(const draco::PointCloud& cloud,
                               const draco::PointAttribute* attribute) {
  std::vector<Vec3> values;
  if (!attribute || !is_numeric(*attribute)) return values;
  values.reserve(cloud.num_points());
  for (draco::PointIndex p(0); p < cloud.num_points(); ++p) {
    std::array<double, 3> v{};
    attribute->ConvertValue<double, 3>(attribute->mapped_index(p), v.data());
    values.push_back({v[0], v[1], v[2]});
  }
  return values;
}

}  // namespace

std::string encode_draco(const std::string& file, Mesh& mesh, const OutputParams& configured, bool release) {
  check_params(file, configured);
  OutputParams params = configured;
  params.draco_position_bits = collision_free_position_bits(mesh, configured.draco_position_bits, file);
  const bool normals = params.draco_normals && !mesh.triangles.empty();
  const bool has_vertices = !mesh.vertices.empty(), has_triangles = !mesh.triangles.empty();
  const int speed = 10 - params.draco_compression_level;
  if (speed < 10 && has_triangles) warn_about_edgebreaker_losses(file, mesh);
  const Vec3 offset = precision_offset(mesh, params.draco_position_bits);
  if (!(offset == Vec3{}))
    spdlog::info("{}: positions recentred by ({}, {}, {}) to keep their precision in float32; the offset is the "
                 "Draco metadata entry '{}' (add it to every position)",
                 file, offset.x, offset.y, offset.z, kOriginEntry);
  const std::unique_ptr<draco::Mesh> out = to_draco(mesh, normals, offset);
  if (release) mesh = {};
  draco::Encoder encoder;
  encoder.SetSpeedOptions(speed, speed);
  if (has_vertices) {  // Draco 1.5.5 crashes quantizing an empty attribute
    encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION,
                                     params.draco_position_bits);
  }
  if (normals) encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, kNormalBits);

  // Draco cannot encode a mesh without triangles; vertices alone become a point cloud.
  draco::EncoderBuffer buffer;
  const draco::Status status = !has_triangles ? encoder.EncodePointCloudToBuffer(*out, &buffer)
                                              : encoder.EncodeMeshToBuffer(*out, &buffer);
  if (!status.ok()) {
    throw resource_error(file + ": Draco encoding failed: " + status.error_msg_string());
  }
  return {buffer.data(), buffer.size()};
}

std::string encode_draco_tile(const std::string& file, const GridTile& tile, int compression_level) {
  draco::Mesh out;
  std::vector<Float3> positions;
  positions.reserve(tile.grid.size());
  const auto f = [](std::int32_t g) { return static_cast<float>(g); };
  for (const auto& g : tile.grid) positions.push_back({f(g[0]), f(g[1]), f(g[2])});
  out.set_num_points(static_cast<std::uint32_t>(positions.size()));
  add_attribute(out, draco::GeometryAttribute::POSITION, positions);
  set_faces(out, tile.triangles);
  auto metadata = std::make_unique<draco::GeometryMetadata>();
  metadata->AddEntryDoubleArray(kOriginEntry, {tile.corner.x, tile.corner.y, tile.corner.z});
  metadata->AddEntryDoubleArray(kScaleEntry, {tile.step});
  out.AddMetadata(std::move(metadata));
  std::int32_t span = 1;
  for (int i = 0; i < 3; ++i) span = std::max(span, tile.high[i]);
  int bits = 1;
  while (bits < 30 && ((std::int64_t{1} << bits) - 1) < span) ++bits;
  const Float3 origin{0, 0, 0};
  const auto range = static_cast<float>((std::int64_t{1} << bits) - 1);  // one quantum per grid step
  draco::Encoder encoder;
  const int speed = 10 - compression_level;
  encoder.SetSpeedOptions(speed, speed);
  encoder.SetAttributeExplicitQuantization(draco::GeometryAttribute::POSITION, bits, 3, origin.data(), range);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(out, &buffer);
  if (!status.ok()) throw resource_error(file + ": Draco encoding failed: " + status.error_msg_string());
  return {buffer.data(), buffer.size()};
}

void read_draco(const std::string& file, std::string_view data, PointSink& vertices,
                Faces faces) {
  const std::unique_ptr<draco::PointCloud> cloud = decode(file, data);
  const draco::PointAttribute* position =
      cloud->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (!position || position->num_components() != 3) {
    throw input_error(file, "the Draco file has no 3D position attribute");
  }
  if (!is_numeric(*position)) throw input_error(file, "the Draco position attribute is not numeric");
  Vec3 offset{};
  double scale = 1;
  std::vector<double> origin, scales;
  if (const draco::GeometryMetadata* metadata = cloud->GetMetadata()) {
    if (metadata->GetEntryDoubleArray(kOriginEntry, &origin) && origin.size() == 3)
      offset = {origin[0], origin[1], origin[2]};
    if (metadata->GetEntryDoubleArray(kScaleEntry, &scales) && scales.size() == 1 && std::isfinite(scales[0]) &&
        scales[0] > 0)
      scale = scales[0];
  }
  const std::vector<Vec3> values = point_values(*cloud, position);
  const auto* mesh = dynamic_cast<const draco::Mesh*>(cloud.get());
  if (!faces || !mesh) {
    for (const Vec3& p : values) vertices.add(p * scale + offset);
    return;
  }
  // Edgebreaker splits a non-manifold vertex into several points at one position: welded
  // back (exact position), so that the mesh read is the mesh that was encoded.
  std::vector<PointId> vertex_of(values.size());
  PositionWelder welder;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto [vertex, fresh] = welder.add(values[i]);
    if (fresh) vertices.add(values[i] * scale + offset);
    vertex_of[i] = vertex;
  }
  faces->reserve(mesh->num_faces());
  for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh->face(f);
    for (int k = 0; k < 3; ++k)
      if (face[k].value() >= cloud->num_points())  // fuzzing: Draco does not check this itself
        throw input_error(file, "Draco triangle " + std::to_string(f.value()) + " refers to point " +
                                    std::to_string(face[k].value()) + " of " + std::to_string(cloud->num_points()));
    faces->push_back({vertex_of[face[0].value()], vertex_of[face[1].value()], vertex_of[face[2].value()]});
  }
}

Vec3 read_draco_origin(const std::string& file, std::string_view data) {
  const std::unique_ptr<draco::PointCloud> cloud = decode(file, data);
  std::vector<double> origin;
  if (const draco::GeometryMetadata* metadata = cloud->GetMetadata())
    if (metadata->GetEntryDoubleArray(kOriginEntry, &origin) && origin.size() == 3) return {origin[0], origin[1], origin[2]};
  return {};
}

double read_draco_position_step(const std::string& file, std::string_view data) {
  draco::DecoderBuffer buffer;
  buffer.Init(data.data(), data.size());
  draco::Decoder decoder;
  decoder.SetSkipAttributeTransform(draco::GeometryAttribute::POSITION);  // keep the quantized values
  auto decoded = decoder.DecodePointCloudFromBuffer(&buffer);
  if (!decoded.ok()) throw input_error(file, "not a Draco mesh: " + decoded.status().error_msg_string());
  const draco::PointAttribute* position = decoded.value()->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  draco::AttributeQuantizationTransform quantization;
  if (!position || !quantization.InitFromAttribute(*position) || quantization.quantization_bits() <= 0) return 0;
  return static_cast<double>(quantization.range()) / static_cast<double>((1u << quantization.quantization_bits()) - 1);
}

std::vector<Vec3> read_draco_normals(const std::string& file, std::string_view data) {
  const std::unique_ptr<draco::PointCloud> cloud = decode(file, data);
  return point_values(*cloud, cloud->GetNamedAttribute(draco::GeometryAttribute::NORMAL));
}

}  // namespace crust::io
