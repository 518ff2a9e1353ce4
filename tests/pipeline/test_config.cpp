// Config keys: declared once, TOML files, --set overrides, clear errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "crust/pipeline/config.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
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

/// The error of loading a config file NAME holding `text`; it must name the file.
std::string load_error(const std::string& name, const std::string& text) {
  test::TempDir dir("config");
  const auto path = dir / name;
  std::ofstream(path) << text;
  Config config;
  const std::string msg = error_of([&] { load_config_file(path, config); });
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  return msg;
}

TEST(Config, UnknownKeyNamesTheFileAndSuggestsTheNearestKey) {
  const std::string msg = load_error("typo.toml", "[crust]\ntheta_dg = 30\n");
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

/// The keys whose default is a floating-point number.
std::vector<std::string> float_keys() {
  const toml::table defaults = toml::parse(defaults_as_toml());
  std::vector<std::string> keys;
  for (const std::string& key : config_keys()) {
    const auto* node = defaults.at_path(key).node();
    if (node && node->is_floating_point()) keys.push_back(key);
  }
  return keys;
}

TEST(Config, NanAndInfinitiesAreErrorsNamingTheKeyForEveryFloatKey) {
  const std::vector<std::string> keys = float_keys();
  EXPECT_GE(keys.size(), 2u) << "the float keys are found from the defaults";
  for (const std::string& key : keys) {
    for (const std::string value : {"nan", "-nan", "inf", "+inf", "-inf"}) {
      SCOPED_TRACE(key + "=" + value);
      Config config;
      const std::string msg = error_of([&] { apply_override(key + "=" + value, config); });
      EXPECT_NE(msg.find("--set " + key + ": key '" + key + "' must be a number in ["), std::string::npos) << msg;
      const std::string shown = value.find("nan") != std::string::npos ? "nan" : value.substr(value[0] == '+');
      EXPECT_NE(msg.find(shown, msg.find("], not ")), std::string::npos) << msg;
      EXPECT_EQ(config_as_toml(config), config_as_toml(Config{})) << "a rejected value changes nothing";
    }
  }
  const std::string msg = load_error("nan.toml", "[crust]\ntheta_deg = nan\n");
  EXPECT_NE(msg.find("'crust.theta_deg' must be a number in [0.0, 90.0], not nan"), std::string::npos) << msg;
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

namespace crust {
namespace {

TEST(ConfigMemoryBudget, SizesWithUnitsBytesAndAuto) {
  Config c;
  apply_override("grid.memory_budget=\"2GiB\"", c);
  EXPECT_EQ(c.grid.memory_budget, std::uint64_t{2} << 30);
  apply_override("grid.memory_budget=\"512 MiB\"", c);
  EXPECT_EQ(c.grid.memory_budget, std::uint64_t{512} << 20);
  apply_override("grid.memory_budget=\"1.5GB\"", c);
  EXPECT_EQ(c.grid.memory_budget, std::uint64_t{1500000000});
  apply_override("grid.memory_budget=1048576", c);
  EXPECT_EQ(c.grid.memory_budget, std::uint64_t{1} << 20);
  EXPECT_NE(config_as_toml(c).find("memory_budget = \"1MiB\""), std::string::npos) << config_as_toml(c);
  apply_override("grid.memory_budget=\"auto\"", c);
  EXPECT_EQ(c.grid.memory_budget, 0u);
  EXPECT_NE(config_as_toml(c).find("memory_budget = \"auto\""), std::string::npos);
  const std::string msg = error_of([&] { apply_override("grid.memory_budget=\"2 parsecs\"", c); });
  EXPECT_NE(msg.find("grid.memory_budget"), std::string::npos) << msg;
  EXPECT_NE(msg.find("2GiB"), std::string::npos) << msg;
  EXPECT_EQ(parse_byte_size("800M"), std::uint64_t{800} << 20);
  EXPECT_EQ(parse_byte_size("-1GiB"), std::nullopt);
  EXPECT_GT(resolve_memory_budget(0), 0u);
  EXPECT_EQ(resolve_memory_budget(12345), 12345u);
}

}  // namespace
}  // namespace crust

namespace crust {
namespace {

TEST(ConfigFiles, EveryShippedConfigLoadsAndDefaultsMatchTheGeneratedFile) {
  const std::filesystem::path dir = std::filesystem::path(CRUST_SOURCE_DIR) / "configs";
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    Config c;
    EXPECT_NO_THROW(load_config_file(entry.path(), c)) << entry.path();
    ++files;
  }
  EXPECT_GE(files, 4u);
  // configs/default.toml is `crust config --defaults` with a two-line preface.
  std::ifstream in(dir / "default.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find(defaults_as_toml()), std::string::npos) << "regenerate configs/default.toml";
}

}  // namespace
}  // namespace crust
