// inspection_text and inspection_json: the two renderings of an Inspection.
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "crust/mesh/inspect.hpp"

namespace crust {
namespace {

constexpr std::size_t kComponentsInText = 10;
constexpr std::size_t kComponentsInJson = 1000;

/// Shortest round-trip form; null when not finite.
std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::array<char, 32> chars;
  const auto end = std::to_chars(chars.data(), chars.data() + chars.size(), v).ptr;
  return {chars.data(), static_cast<std::size_t>(end - chars.data())};
}

std::string fixed(double v, int digits) {
  std::array<char, 64> chars;
  std::snprintf(chars.data(), chars.size(), "%.*f", digits, v);
  return chars.data();
}

std::string general(double v) {
  std::array<char, 64> chars;
  std::snprintf(chars.data(), chars.size(), "%.4g", v);
  return chars.data();
}

std::string loop_list(const std::vector<std::size_t>& loops) {
  std::string out;
  for (const std::size_t n : loops) out += (out.empty() ? "" : ", ") + std::to_string(n);
  return out;
}

std::string component_line(std::size_t i, const ComponentSummary& c) {
  return "  component " + std::to_string(i + 1) + ": " + std::to_string(c.triangles) + " triangles, " +
         (c.closed ? "closed" : "open") + ", " + (c.orientable ? "orientable" : "non-orientable") +
         ", euler " + std::to_string(c.euler) + ", genus " + (c.genus >= 0 ? std::to_string(c.genus) : "n/a") + "\n";
}

void text_topology(std::ostringstream& out, const Inspection& in) {
  const Topology& t = in.topology;
  out << "vertices               " << t.vertices << " (" << t.referenced_vertices << " used by triangles)\n"
      << "faces                  " << t.triangles << "\n"
      << "degenerate faces       " << t.degenerate_triangles << "\n"
      << "duplicate faces        " << t.duplicate_triangles << "\n"
      << "edges                  " << t.edges << "\n"
      << "non-manifold edges     " << t.nonmanifold_edges << "\n"
      << "non-manifold vertices  " << t.nonmanifold_vertices << "\n"
      << "boundary edges         " << t.boundary_edges << "\n"
      << "boundary loops         " << t.boundary_loops;
  if (!in.largest_loops.empty()) out << " (largest: " << loop_list(in.largest_loops) << " edges)";
  out << "\n"
      << "orientation            "
      << (t.is_consistently_oriented() ? "consistent"
                                       : "inconsistent (" + std::to_string(t.inconsistent_edges) + " edges)")
      << "\n"
      << "euler characteristic   " << t.euler_characteristic << "\n"
      << "components             " << t.components << "\n";
  for (std::size_t i = 0; i < in.components.size() && i < kComponentsInText; ++i)
    out << component_line(i, in.components[i]);
  if (in.components.size() > kComponentsInText)
    out << "  ... and " << in.components.size() - kComponentsInText << " smaller components\n";
}

void text_distances(std::ostringstream& out, const DistanceSummary& d) {
  out << "distances to the reference, relative to its bbox diagonal " << general(d.diagonal) << " ("
      << d.samples << " samples):\n"
      << "  chamfer-L1             " << general(d.chamfer_l1) << "\n"
      << "  rms                    " << general(d.rms) << "\n"
      << "  hausdorff              " << general(d.hausdorff) << "\n"
      << "  F-score at 0.5%        " << fixed(d.f_score_05, 4) << "\n"
      << "  F-score at 1%          " << fixed(d.f_score_1, 4) << "\n";
}

std::string json_bool(bool b) { return b ? "true" : "false"; }

std::string json_component(const ComponentSummary& c) {
  return "{\"triangles\": " + std::to_string(c.triangles) + ", \"closed\": " + json_bool(c.closed) +
         ", \"orientable\": " + json_bool(c.orientable) + ", \"euler\": " + std::to_string(c.euler) +
         ", \"genus\": " + (c.genus >= 0 ? std::to_string(c.genus) : "null") + "}";
}

void json_topology(std::ostringstream& out, const Inspection& in) {
  const Topology& t = in.topology;
  out << "  \"vertices\": " << t.vertices << ",\n  \"referenced_vertices\": " << t.referenced_vertices
      << ",\n  \"faces\": " << t.triangles << ",\n  \"edges\": " << t.edges
      << ",\n  \"degenerate_faces\": " << t.degenerate_triangles << ",\n  \"duplicate_faces\": " << t.duplicate_triangles
      << ",\n  \"non_manifold_edges\": " << t.nonmanifold_edges
      << ",\n  \"non_manifold_vertices\": " << t.nonmanifold_vertices << ",\n  \"boundary_edges\": " << t.boundary_edges
      << ",\n  \"boundary_loops\": " << t.boundary_loops << ",\n  \"largest_boundary_loops\": [" << loop_list(in.largest_loops)
      << "],\n  \"components\": " << t.components << ",\n  \"euler_characteristic\": " << t.euler_characteristic
      << ",\n  \"orientation_consistent\": " << json_bool(t.is_consistently_oriented())
      << ",\n  \"inconsistent_edges\": " << t.inconsistent_edges
      << ",\n  \"closed_manifold\": " << json_bool(t.is_closed_manifold()) << ",\n  \"largest_components\": [";
  for (std::size_t i = 0; i < in.components.size() && i < kComponentsInJson; ++i)
    out << (i ? ",\n    " : "\n    ") << json_component(in.components[i]);
  out << (in.components.empty() ? "]" : "\n  ]");
}

void json_distances(std::ostringstream& out, const DistanceSummary& d) {
  out << ",\n  \"distances\": {\"ref_bbox_diag\": " << json_number(d.diagonal)
      << ", \"chamfer_l1\": " << json_number(d.chamfer_l1) << ", \"rms\": " << json_number(d.rms)
      << ", \"hausdorff\": " << json_number(d.hausdorff) << ", \"f_score@0.5%\": " << json_number(d.f_score_05)
      << ", \"f_score@1%\": " << json_number(d.f_score_1) << ", \"samples\": " << d.samples << "}";
}

}  // namespace

std::string inspection_text(const Inspection& inspection) {
  std::ostringstream out;
  text_topology(out, inspection);
  if (inspection.used_input_fraction)
    out << "used input fraction    " << fixed(*inspection.used_input_fraction, 6) << "\n";
  if (inspection.distances) text_distances(out, *inspection.distances);
  return out.str();
}

std::string inspection_json(const Inspection& inspection) {
  std::ostringstream out;
  out << "{\n";
  json_topology(out, inspection);
  if (inspection.used_input_fraction)
    out << ",\n  \"used_input_fraction\": " << json_number(*inspection.used_input_fraction);
  if (inspection.distances) json_distances(out, *inspection.distances);
  out << "\n}\n";
  return out.str();
}

}  // namespace crust
