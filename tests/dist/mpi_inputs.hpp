// Point files of one surface in every format the ranks read in shares (and OFF, read by rank
// 0 alone), for the MPI tests that compare them with one process.
#pragma once

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "crust/util/types.hpp"
#include "support/las_file.hpp"

namespace crust::test {

template <class T>
inline void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

/// Binary PLY (little endian): double x, y, z and a float property; every 53rd record NaN.
inline std::string binary_ply(const std::vector<Vec3>& pts) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(pts.size()) +
                  "\nproperty double x\nproperty double y\nproperty double z\nproperty float intensity\nend_header\n";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    put(s, i % 53 == 9 ? std::numeric_limits<double>::quiet_NaN() : pts[i].x);
    put(s, pts[i].y), put(s, pts[i].z), put(s, 1.0f);
  }
  return s;
}

/// Text: a header comment, comment lines, blank lines and CRLF line ends among the points.
inline std::string messy_text(const std::vector<Vec3>& pts) {
  std::string s = "# x y z\n";
  char line[128];
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i % 40 == 3) s += "# more\n\n";
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g%s", pts[i].x, pts[i].y, pts[i].z, i % 3 ? "\n" : "\r\n");
    s += line;
  }
  return s;
}

inline std::string las_file(const std::vector<Vec3>& pts) {
  test::LasSpec spec;
  spec.offset = {400000, 5000000, 100};
  for (const Vec3& p : pts)
    spec.records.push_back({static_cast<std::int32_t>(std::lround(p.x * 1e5)), static_cast<std::int32_t>(std::lround(p.y * 1e5)),
                            static_cast<std::int32_t>(std::lround(p.z * 1e5))});
  spec.scale = {1e-5, 1e-5, 1e-5};
  return test::las_bytes(spec);
}

/// ASCII PLY with faces after the vertices (cut at its vertex lines).
inline std::string ascii_ply(const std::vector<Vec3>& pts) {
  std::string s = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(pts.size()) +
                  "\nproperty double x\nproperty double y\nproperty double z\nelement face 0\n"
                  "property list uchar int vertex_indices\nend_header\n";
  char line[128];
  for (const Vec3& p : pts) {
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", p.x, p.y, p.z);
    s += line;
  }
  return s;
}

inline std::string off_file(const std::vector<Vec3>& pts) {
  std::string s = "OFF\n" + std::to_string(pts.size()) + " 0 0\n";
  char line[128];
  for (const Vec3& p : pts) {
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", p.x, p.y, p.z);
    s += line;
  }
  return s;
}

}  // namespace crust::test
