// Declares every configuration key once and reads TOML files and overrides into Config.
#include "crust/pipeline/config.hpp"
#include "crust/pipeline/resume.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <toml++/toml.h>
#include <utility>

#include "crust/util/error.hpp"
#include "pipeline/config_keys.hpp"

namespace crust {
namespace {

using detail::KeyDecl;
using detail::declarations;
using detail::fmt_double;
using detail::toml_quote;


std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// `output = "pattern"` at the top level is short for `[output] path = "pattern"` (TOML
// cannot have both a key and a table called output).
std::string canonical(const std::string& name) { return name == "output" ? "output.path" : name; }

const KeyDecl& find_key(const std::string& raw_name, const std::string& where) {
  const std::string name = canonical(raw_name);
  const auto& keys = declarations();
  for (const auto& k : keys)
    if (k.name == name) return k;
  const KeyDecl* best = nullptr;
  const std::size_t near = std::max<std::size_t>(3, name.size() / 3);  // a suggestion's distance at most
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& k : keys) {
    // The distance is at least the difference in length: a name of thousands of characters
    // (fuzzing found one) costs no quadratic comparisons with keys it cannot be near.
    if (std::max(name.size(), k.name.size()) - std::min(name.size(), k.name.size()) > near) continue;
    const std::size_t d = edit_distance(name, k.name);
    if (d < best_d) best_d = d, best = &k;
  }
  std::string msg = where + ": unknown key '" + name + "'";
  if (best && best_d <= near)
    msg += " (did you mean '" + best->name + "'?)";
  msg += "; `crust config --defaults` lists every key";
  throw config_error(msg);
}

void apply_table(const toml::table& table, const std::string& prefix, Config& config,
                 const std::string& where) {
  for (const auto& [k, node] : table) {
    const std::string name = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = node.as_table()) {
      apply_table(*sub, name, config, where);
      continue;
    }
    find_key(name, where).set(config, node, where);
  }
}

std::string group_of(const std::string& name) {
  const auto dot = name.find('.');
  return dot == std::string::npos ? std::string() : name.substr(0, dot);
}

// Top-level keys first (TOML puts them before any table), then one table per group in the
// order the groups are first declared.
std::string render(const Config& config, bool with_descriptions) {
  std::ostringstream out;
  out << "# crust configuration. Every key is listed with its "
      << (with_descriptions ? "default" : "value") << ".\n";
  std::vector<std::string> groups{""};
  for (const auto& k : declarations())
    if (std::find(groups.begin(), groups.end(), group_of(k.name)) == groups.end()) groups.push_back(group_of(k.name));
  for (const auto& group : groups) {
    if (!group.empty()) out << "\n[" << group << "]\n";
    for (const auto& k : declarations()) {
      if (group_of(k.name) != group) continue;
      if (with_descriptions) out << "# " << k.description << " (" << k.range << ")\n";
      out << (group.empty() ? k.name : k.name.substr(group.size() + 1)) << " = " << k.show(config) << "\n";
    }
  }
  return out.str();
}

}  // namespace

void load_config_file(const std::filesystem::path& path, Config& config) {
  const std::string where = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw config_error(where + ": config file not found" + (ec ? " (" + ec.message() + ")" : ""));
  if (std::filesystem::is_directory(path, ec)) throw config_error(where + ": is a directory, not a config file (TOML)");
  toml::table table;
  try {
    table = toml::parse_file(where);
  } catch (const toml::parse_error& e) {
    throw config_error(where + ":" + std::to_string(e.source().begin.line) + ": " +
                       std::string(e.description()));
  }
  apply_table(table, "", config, where);
}

void apply_override(const std::string& assignment, Config& config) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw config_error("--set '" + assignment + "': expected key=value");
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  const std::string where = "--set " + key;
  const KeyDecl& decl = find_key(key, where);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    std::string quoted;
    for (char ch : value) quoted += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
    try {
      parsed = toml::parse("v = \"" + quoted + "\"");
    } catch (const toml::parse_error&) {
      throw config_error(where + ": cannot parse value '" + value + "'");
    }
  }
  decl.set(config, *parsed.get("v"), where);
}

std::string defaults_as_toml() { return render(Config{}, true); }

std::string config_as_toml(const Config& config) { return render(config, false); }

std::string config_values(const Config& config, const std::vector<std::string>& prefixes) {
  std::string out;
  for (const auto& k : declarations())
    for (const std::string& prefix : prefixes)
      if (k.name.starts_with(prefix)) {
        out += k.name + " = " + k.show(config) + "\n";
        break;
      }
  return out;
}

std::vector<std::string> config_keys() {
  std::vector<std::string> names;
  for (const auto& k : declarations()) names.push_back(k.name);
  return names;
}

}  // namespace crust
