#include "support/test_data.hpp"

#include <gtest/gtest.h>

namespace crust::test {
namespace {

namespace fs = std::filesystem;

TEST(TestData, TempDirsAreUniqueAndRemoved) {
  fs::path kept;
  {
    const TempDir a("unique"), b("unique");
    EXPECT_NE(a.path(), b.path());
    EXPECT_TRUE(fs::is_directory(a.path()));
    EXPECT_TRUE(fs::is_empty(a.path()));
    kept = a.path();
  }
  EXPECT_FALSE(fs::exists(kept));
  const fs::path made = make_temp_dir("plain");
  EXPECT_TRUE(fs::is_directory(made));
  fs::remove_all(made);
}

TEST(TestData, CgalBunnyIsExtractedOnDemand) {
  const auto path = cgal_data_file("data/meshes/bunny00.off");
  if (!path) GTEST_SKIP() << "CGAL demo data not installed";
  EXPECT_TRUE(fs::is_regular_file(*path));
  EXPECT_GT(fs::file_size(*path), 1000u);
  EXPECT_EQ(cgal_data_file("data/meshes/bunny00.off"), path);
}

TEST(TestData, MissingFilesGiveNullopt) {
  EXPECT_FALSE(cgal_data_file("data/no/such/file.off"));
  EXPECT_FALSE(cgal_data_file("../escape.off"));
  EXPECT_FALSE(shared_data_file("no/such/file.ply"));
}

TEST(TestData, SharedDataManifest) {
  const auto path = shared_data_file("MANIFEST.md");
  if (!path) GTEST_SKIP() << "shared data not present";
  EXPECT_TRUE(fs::is_regular_file(*path));
}

}  // namespace
}  // namespace crust::test
