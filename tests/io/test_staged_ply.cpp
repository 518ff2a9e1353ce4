// The binary PLY of a staged mesh in pieces (io/staged_ply.hpp): the header and any run of
// vertex or face records made apart and put at their layout's places are write_staged_ply's
// file byte for byte, also for a part numbered after another's vertices (StagedMeshWriter's
// numbered_from, as the border replay of the ranks writes); read_staged_ply reads it back as
// the general PLY reader does; the layout switches to a double input index and to uint
// vertex numbers where their 32-bit forms end.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/io/point_io.hpp"
#include "crust/io/staged_mesh.hpp"
#include "crust/util/error.hpp"
#include "io/staged_ply.hpp"
#include "support/cli.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;

struct Pieces {
  StagedMesh a, b;  // b numbered after a's vertices
  std::vector<StagedVertex> vertices;
  std::vector<StagedFace> faces;  // in the whole mesh's numbers
};

/// Two parts of random vertices and triangles; b's triangles use a's vertices too.
Pieces two_parts(const fs::path& dir, std::uint64_t index_base) {
  Pieces p;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-1e3, 1e3);
  const std::uint32_t na = 300, nb = 200;
  for (std::uint32_t v = 0; v < na + nb; ++v)
    p.vertices.push_back({coordinate(rng), coordinate(rng), coordinate(rng), v % 17 == 5 ? kNoInputIndex : index_base + v});
  std::uniform_int_distribution<std::uint32_t> in_a(0, na - 1), in_all(0, na + nb - 1);
  StagedMeshWriter a(dir / "a_v.bin", dir / "a_f.bin");
  for (std::uint32_t v = 0; v < na; ++v) a.vertex(p.vertices[v]);
  std::vector<StagedFace> a_faces, b_faces;
  for (int f = 0; f < 400; ++f) a_faces.push_back({{in_a(rng), in_a(rng), in_a(rng)}});
  for (int f = 0; f < 300; ++f) b_faces.push_back({{in_all(rng), na + f % nb, in_all(rng)}});
  for (const StagedFace& f : a_faces) a.face(f);
  p.a = a.finish();
  StagedMeshWriter b(dir / "b_v.bin", dir / "b_f.bin", nullptr, na);
  EXPECT_EQ(b.vertices(), na) << "numbered from a's vertices";
  for (std::uint32_t v = na; v < na + nb; ++v) b.vertex(p.vertices[v]);
  EXPECT_EQ(b.vertices(), na + nb);
  for (const StagedFace& f : b_faces) b.face(f);
  p.b = b.finish();
  EXPECT_EQ(p.b.vertex_count, nb) << "the file holds only what was written";
  p.faces = a_faces;
  p.faces.insert(p.faces.end(), b_faces.begin(), b_faces.end());
  return p;
}

/// The whole file from the pieces, each at its layout place, b's faces as they are.
std::string assembled(const Pieces& p, const io::StagedPlyLayout& layout) {
  std::string file(layout.file_bytes(), '\0');
  file.replace(0, layout.header.size(), layout.header);
  std::string run;
  io::append_ply_vertices(layout, {p.vertices.data(), p.a.vertex_count}, run);
  file.replace(layout.vertex_at(0), run.size(), run);
  run.clear();
  io::append_ply_vertices(layout, {p.vertices.data() + p.a.vertex_count, p.b.vertex_count}, run);
  file.replace(layout.vertex_at(p.a.vertex_count), run.size(), run);
  run.clear();
  io::append_ply_faces({p.faces.data() + p.a.face_count, p.b.face_count}, 0, run);  // whole-mesh numbers
  file.replace(layout.face_at(p.a.face_count), run.size(), run);
  run.clear();
  io::append_ply_faces({p.faces.data(), p.a.face_count}, 0, run);
  file.replace(layout.face_at(0), run.size(), run);
  return file;
}

TEST(StagedPly, PiecesAtTheirPlacesAreTheWholeFileAndReadBack) {
  for (const std::uint64_t base : {std::uint64_t{0}, std::uint64_t{1} << 33}) {
    SCOPED_TRACE(base);
    test::TempDir dir("staged-ply");
    const Pieces p = two_parts(dir.path(), base);
    StagedMeshWriter whole(dir / "v.bin", dir / "f.bin");
    append_staged_mesh(whole, p.a);
    for (std::uint64_t v = 0; v < p.b.vertex_count; ++v) whole.vertex(p.vertices[p.a.vertex_count + v]);
    for (std::uint64_t f = 0; f < p.b.face_count; ++f) whole.face(p.faces[p.a.face_count + f]);
    const StagedMesh staged = whole.finish();
    EXPECT_EQ(staged.wide_index, base > 0);
    write_staged_ply(dir / "whole.ply", staged, {});
    const io::StagedPlyLayout layout = io::staged_ply_layout(staged.vertex_count, staged.face_count, staged.wide_index, {});
    EXPECT_EQ(test::read_text(dir / "whole.ply"), assembled(p, layout));
    EXPECT_NE(layout.header.find(base > 0 ? "property double input_index" : "property uint input_index"),
              std::string::npos) << layout.header;
    const Mesh back = io::read_staged_ply(dir / "whole.ply", layout);
    ASSERT_EQ(back.vertices.size(), p.vertices.size());
    ASSERT_EQ(back.vertex_input_index.size(), p.vertices.size());
    for (std::size_t v = 0; v < p.vertices.size(); ++v) {
      EXPECT_EQ(back.vertices[v].x, p.vertices[v].x);
      EXPECT_EQ(back.vertices[v].z, p.vertices[v].z);
      EXPECT_EQ(back.vertex_input_index[v], p.vertices[v].input_index) << v;
    }
    // The general reader agrees: the same triangles, the same positions.
    const Mesh general = read_mesh(dir / "whole.ply");
    ASSERT_EQ(general.triangles.size(), p.faces.size());
    for (std::size_t f = 0; f < p.faces.size(); ++f)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(general.triangles[f][k], p.faces[f].v[k]);
    EXPECT_EQ(read_points(dir / "whole.ply").positions[7].y, p.vertices[7].y);
    // A file of other counts is not this layout's.
    const io::StagedPlyLayout other = io::staged_ply_layout(staged.vertex_count + 1, staged.face_count, staged.wide_index, {});
    EXPECT_THROW(io::read_staged_ply(dir / "whole.ply", other), Error);
  }
}

TEST(StagedPly, WithoutTheIndexAndBeyondIntVertexNumbers) {
  OutputParams no_index;
  no_index.input_index = false;
  const io::StagedPlyLayout plain = io::staged_ply_layout(10, 5, false, no_index);
  EXPECT_EQ(plain.vertex_bytes, 24u);
  EXPECT_EQ(plain.header.find("input_index"), std::string::npos);
  EXPECT_NE(plain.header.find("property list uchar int vertex_indices"), std::string::npos);
  const io::StagedPlyLayout big = io::staged_ply_layout(std::uint64_t{1} << 31, 5, false, {});
  EXPECT_NE(big.header.find("property list uchar uint vertex_indices"), std::string::npos) << big.header;
  EXPECT_EQ(big.face_at(1) - big.face_at(0), 13u);
  EXPECT_EQ(big.vertex_at(1) - big.vertex_at(0), 28u);
  std::string faces;
  const std::vector<StagedFace> f{{{1, 2, 3}}};
  io::append_ply_faces(f, 0x7ffffffeu, faces);
  ASSERT_EQ(faces.size(), 13u);
  std::uint32_t second = 0;
  std::memcpy(&second, faces.data() + 5, sizeof second);
  EXPECT_EQ(second, 0x80000000u) << "offset numbers past int32 keep their unsigned bits";
}

}  // namespace
}  // namespace crust
