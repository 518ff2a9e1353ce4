// The in-memory results of resumable steps as work files (src/pipeline/checkpoints.hpp):
// what is written is read back exactly; a truncated or foreign file is an error naming it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "crust/util/error.hpp"
#include "pipeline/checkpoints.hpp"
#include "support/meshes.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

TEST(Checkpoints, AMeshAndItsStrayPointsComeBackExactly) {
  test::TempDir dir("checkpoints");
  Mesh mesh = test::torus_grid(20, 12, 3.0, 1.0);
  mesh.origin = {6.4e6, -1.25e5, 0.1};
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) mesh.vertex_input_index.push_back(3 * v + 1);
  const std::vector<std::uint64_t> stray = {7, 11, 1ull << 40};
  detail::save_mesh(mesh, stray, dir / "mesh.bin");
  Mesh back;
  std::vector<std::uint64_t> stray_back;
  detail::load_mesh(back, stray_back, dir / "mesh.bin");
  EXPECT_EQ(back.origin, mesh.origin);
  EXPECT_EQ(back.vertices, mesh.vertices);
  EXPECT_EQ(back.triangles, mesh.triangles);
  EXPECT_EQ(back.vertex_input_index, mesh.vertex_input_index);
  EXPECT_EQ(stray_back, stray);
}

TEST(Checkpoints, ReducedPointsComeBackExactly) {
  test::TempDir dir("checkpoints");
  DecimationResult d;
  d.reduced.positions = test::sphere_uniform(500, 2.0, {1, 2, 3}, 4);
  for (std::size_t i = 0; i < 500; ++i) d.reduced.input_index.push_back(i), d.reduced_nodes.push_back(NodeId(i * 2));
  d.reduced.points_in_file = 1234;
  d.reduced.dropped_nonfinite = 3;
  detail::save_reduced_points(d, dir / "reduced.bin");
  DecimationResult back;
  detail::load_reduced_points(back, dir / "reduced.bin");
  EXPECT_EQ(back.reduced.positions, d.reduced.positions);
  EXPECT_EQ(back.reduced.input_index, d.reduced.input_index);
  EXPECT_EQ(back.reduced_nodes, d.reduced_nodes);
  EXPECT_EQ(back.reduced.points_in_file, 1234u);
  EXPECT_EQ(back.reduced.dropped_nonfinite, 3u);
}

TEST(Checkpoints, ATruncatedOrForeignFileIsAnErrorNamingIt) {
  test::TempDir dir("checkpoints");
  const Mesh mesh = test::torus_grid(8, 6, 3.0, 1.0);
  detail::save_mesh(mesh, {}, dir / "mesh.bin");
  std::filesystem::resize_file(dir / "mesh.bin", std::filesystem::file_size(dir / "mesh.bin") - 5);
  Mesh back;
  std::vector<std::uint64_t> stray;
  try {
    detail::load_mesh(back, stray, dir / "mesh.bin");
    FAIL() << "a truncated checkpoint was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mesh.bin: truncated"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "other.bin") << "not a checkpoint at all";
  EXPECT_THROW(detail::load_mesh(back, stray, dir / "other.bin"), Error);
}

}  // namespace
}  // namespace crust
