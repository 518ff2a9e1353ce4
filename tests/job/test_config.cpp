// Config keys: declared once, TOML files, --set overrides, clear errors.
#include <gtest/gtest.h>

#include <fstream>

#include "crust/config.hpp"
#include "crust/error.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::config);
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return {};
}

TEST(Config, DefaultsDocumentEveryKeyAndParseBack) {
  const std::string text = defaults_as_toml();
  for (const auto& key : config_keys()) {
    const auto dot = key.find('.');
    if (dot != std::string::npos) {
      EXPECT_NE(text.find("[" + key.substr(0, dot) + "]"), std::string::npos) << key;
    }
    const std::string name = dot == std::string::npos ? key : key.substr(dot + 1);
    EXPECT_NE(text.find("\n" + name + " = "), std::string::npos) << key;
  }
  test::TempDir dir("config");
  std::ofstream(dir / "defaults.toml") << text;
  Config config;
  config.crust.theta_deg = 10;
  load_config_file(dir / "defaults.toml", config);
  EXPECT_EQ(config.crust.theta_deg, 22.5) << "the printed defaults are the defaults";
  EXPECT_EQ(config_as_toml(config), config_as_toml(Config{}));
}

TEST(Config, FileValuesAndOverrides) {
  test::TempDir dir("config");
  std::ofstream(dir / "job.toml") << "[crust]\ntheta_deg = 30\nnormals = \"pole\"\nprefilter = false\n[run]\nthreads = 2\n";
  Config config;
  load_config_file(dir / "job.toml", config);
  EXPECT_EQ(config.crust.theta_deg, 30);
  EXPECT_EQ(config.crust.normals, NormalMethod::pole);
  EXPECT_FALSE(config.crust.prefilter);
  EXPECT_EQ(config.run.threads, 2);
  apply_override("crust.theta_deg=12.5", config);
  apply_override("crust.extraction_rule=smallest_angle", config);  // bare word = string
  apply_override("crust.normals=\"average\"", config);
  EXPECT_EQ(config.crust.theta_deg, 12.5);
  EXPECT_EQ(config.crust.extraction_rule, ExtractionRule::smallest_angle);
  EXPECT_EQ(config.crust.normals, NormalMethod::average);
}

TEST(Config, UnknownKeyNamesTheFileAndSuggestsTheNearestKey) {
  test::TempDir dir("config");
  const auto path = dir / "typo.toml";
  std::ofstream(path) << "[crust]\ntheta_dg = 30\n";
  Config config;
  const std::string msg = error_of([&] { load_config_file(path, config); });
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("crust.theta_dg"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'crust.theta_deg'"), std::string::npos) << msg;
}

TEST(Config, WrongTypesAndRangesAreErrorsThatNameTheKeyAndTheRange) {
  Config config;
  std::string msg = error_of([&] { apply_override("crust.theta_deg=120", config); });
  EXPECT_NE(msg.find("crust.theta_deg"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[0.0, 90.0]"), std::string::npos) << msg;
  msg = error_of([&] { apply_override("crust.prefilter=3", config); });
  EXPECT_NE(msg.find("true or false"), std::string::npos) << msg;
  msg = error_of([&] { apply_override("crust.normals=best", config); });
  EXPECT_NE(msg.find("\"average\""), std::string::npos) << msg;
  msg = error_of([&] { apply_override("run.threads=1.5", config); });
  EXPECT_NE(msg.find("integer"), std::string::npos) << msg;
  msg = error_of([&] { apply_override("nonsense", config); });
  EXPECT_NE(msg.find("key=value"), std::string::npos) << msg;
  EXPECT_EQ(config_as_toml(config), config_as_toml(Config{})) << "failed overrides change nothing";
}

TEST(Config, MalformedTomlNamesTheFileAndLine) {
  test::TempDir dir("config");
  const auto path = dir / "broken.toml";
  std::ofstream(path) << "[crust]\ntheta_deg = = 3\n";
  Config config;
  const std::string msg = error_of([&] { load_config_file(path, config); });
  EXPECT_NE(msg.find(path.string() + ":2"), std::string::npos) << msg;
  EXPECT_NE(error_of([&] { load_config_file(dir / "missing.toml", config); }).find("not found"), std::string::npos);
}

}  // namespace
}  // namespace crust
