// Malformed configuration given to the real binary (issue 13): exit 1, one error line naming
// the config file (and its line) or the --set key, nothing written.
#include <gtest/gtest.h>

#include <string>

#include "support/cli_checks.hpp"
#include "support/surfaces.hpp"

namespace crust {
namespace {

using test::Strings;

/// Runs `reconstruct in/sphere.xyz out/mesh.ply` with in/NAME (holding `toml`) as the config
/// and EXTRA arguments; expects exit 1, a message holding every needle, nothing written.
void expect_bad_config(const std::string& name, const std::string& toml, Strings needles,
                       const Strings& extra = {}) {
  SCOPED_TRACE(name);
  const test::Sandbox box;
  test::write_xyz(box.in / "sphere.xyz", test::sphere_uniform(200));
  test::write_text(box.in / name, toml);
  Strings args{"reconstruct", box.input("sphere.xyz"), box.output("mesh.ply"), "--config", box.input(name)};
  args.insert(args.end(), extra.begin(), extra.end());
  test::expect_failure(test::run_cli(args), 1, needles, box.out);
}

TEST(MalformedConfig, TomlSyntaxErrorNamesTheFileAndLine) {
  expect_bad_config("syntax.toml", "[crust]\ntheta_deg = 30\nprefilter = = true\n", {"syntax.toml:3"});
}

TEST(MalformedConfig, UnknownKeyNamesTheFileTheKeyAndTheNearestOne) {
  expect_bad_config("typo.toml", "[repair]\nfill_hole = true\n",
                    {"typo.toml", "unknown key 'repair.fill_hole'", "did you mean 'repair.fill_holes'"});
}

TEST(MalformedConfig, NanValueNamesTheFileAndTheKey) {
  expect_bad_config("nan.toml", "[crust]\ntheta_deg = nan\n", {"nan.toml", "'crust.theta_deg'", "not nan"});
  expect_bad_config("inf.toml", "[grid]\ndensity = inf\n", {"inf.toml", "'grid.density'", "not inf"});
}

TEST(MalformedConfig, NanOverrideNamesTheKey) {
  expect_bad_config("empty.toml", "", {"--set crust.theta_deg", "not nan"}, {"--set", "crust.theta_deg=nan"});
}

TEST(MalformedConfig, WrongTypeNamesTheFileTheKeyAndTheType) {
  expect_bad_config("type.toml", "[crust]\ntheta_deg = \"thirty\"\n", {"type.toml", "'crust.theta_deg' must be a number"});
  expect_bad_config("bool.toml", "[crust]\nprefilter = 1\n", {"bool.toml", "'crust.prefilter' must be true or false"});
}

}  // namespace
}  // namespace crust
