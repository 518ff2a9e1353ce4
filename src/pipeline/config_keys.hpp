// Internal: the configuration's key declarations and the builders for each kind of value
// (config.cpp reads and writes with them, config_declarations.cpp lists every key).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <toml++/toml.h>
#include <utility>
#include <vector>

#include "crust/pipeline/config.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"

namespace crust::detail {

struct KeyDecl {
  std::string name;         // dotted: "crust.theta_deg"
  std::string description;  // one line
  std::string range;        // human-readable valid values
  std::function<void(Config&, const toml::node&, const std::string& where)> set;
  std::function<std::string(const Config&)> show;  // TOML literal of the current value
};

inline std::string fmt_double(double v) {
  std::ostringstream s;
  s.precision(std::numeric_limits<double>::max_digits10);
  s << v;
  std::string out = s.str();
  if (out.find_first_of(".eEn") == std::string::npos) out += ".0";
  return out;
}

inline std::string toml_quote(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

[[noreturn]] inline void bad_value(const std::string& where, const std::string& key, const std::string& range) {
  throw config_error(where + ": key '" + key + "' must be " + range);
}

template <class Get>
KeyDecl real_key(std::string name, Get get, double lo, double hi, std::string desc) {
  std::string range = "a number in [" + fmt_double(lo) + ", " + fmt_double(hi) + "]";
  KeyDecl k{std::move(name), std::move(desc), range, {}, {}};
  k.set = [get, lo, hi, range, key = k.name](Config& c, const toml::node& n, const std::string& where) {
    const auto v = n.value<double>();
    if (!v || !(n.is_number())) bad_value(where, key, range);
    if (!std::isfinite(*v)) bad_value(where, key, range + ", not " + fmt_double(*v));  // nan, inf
    if (!(*v >= lo && *v <= hi)) bad_value(where, key, range);
    get(c) = *v;
  };
  k.show = [get](const Config& c) { return fmt_double(get(const_cast<Config&>(c))); };
  return k;
}

template <class Get>
KeyDecl int_key(std::string name, Get get, std::int64_t lo, std::int64_t hi, std::string desc) {
  std::string range = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  KeyDecl k{std::move(name), std::move(desc), range, {}, {}};
  k.set = [get, lo, hi, range, key = k.name](Config& c, const toml::node& n, const std::string& where) {
    const auto v = n.as_integer();
    if (!v || v->get() < lo || v->get() > hi) bad_value(where, key, range);
    get(c) = static_cast<std::remove_reference_t<decltype(get(c))>>(v->get());
  };
  k.show = [get](const Config& c) { return std::to_string(get(const_cast<Config&>(c))); };
  return k;
}

template <class Get>
KeyDecl string_key(std::string name, Get get, std::string desc) {
  KeyDecl k{std::move(name), std::move(desc), "a string", {}, {}};
  k.set = [get, key = k.name](Config& c, const toml::node& n, const std::string& where) {
    const auto v = n.as_string();
    if (!v) bad_value(where, key, "a string");
    get(c) = v->get();
  };
  k.show = [get](const Config& c) { return toml_quote(get(const_cast<Config&>(c))); };
  return k;
}

template <class Get>
KeyDecl string_list_key(std::string name, Get get, std::string desc) {
  KeyDecl k{std::move(name), std::move(desc), "a string or a list of strings", {}, {}};
  k.set = [get, key = k.name](Config& c, const toml::node& n, const std::string& where) {
    std::vector<std::string> values;
    if (const auto v = n.as_string()) {
      values.push_back(v->get());
    } else if (const auto* a = n.as_array()) {
      for (const auto& item : *a) {
        const auto s = item.as_string();
        if (!s) bad_value(where, key, "a string or a list of strings");
        values.push_back(s->get());
      }
    } else {
      bad_value(where, key, "a string or a list of strings");
    }
    get(c) = std::move(values);
  };
  k.show = [get](const Config& c) {
    std::string out = "[";
    for (const auto& v : get(const_cast<Config&>(c))) out += (out.size() > 1 ? ", " : "") + toml_quote(v);
    return out + "]";
  };
  return k;
}

/// A byte count: an integer, or a string with a unit ("2GiB", "512MiB"); "auto" or 0 = 0.
template <class Get>
KeyDecl size_key(std::string name, Get get, std::string desc) {
  const std::string range = "\"auto\", a byte count, or a size such as \"2GiB\" or \"512MiB\"";
  KeyDecl k{std::move(name), std::move(desc), range, {}, {}};
  k.set = [get, range, key = k.name](Config& c, const toml::node& n, const std::string& where) {
    if (const auto v = n.as_integer(); v && v->get() >= 0) {
      get(c) = static_cast<std::uint64_t>(v->get());
      return;
    }
    const auto text = n.as_string();
    if (!text) bad_value(where, key, range);
    if (text->get() == "auto") {
      get(c) = 0;
      return;
    }
    const auto bytes = parse_byte_size(text->get());
    if (!bytes) bad_value(where, key, range);
    get(c) = *bytes;
  };
  k.show = [get](const Config& c) {
    const std::uint64_t v = get(const_cast<Config&>(c));
    return toml_quote(v == 0 ? "auto" : format_byte_size(v));
  };
  return k;
}

template <class Get>
KeyDecl bool_key(std::string name, Get get, std::string desc) {
  KeyDecl k{std::move(name), std::move(desc), "true or false", {}, {}};
  k.set = [get, key = k.name](Config& c, const toml::node& n, const std::string& where) {
    const auto v = n.as_boolean();
    if (!v) bad_value(where, key, "true or false");
    get(c) = v->get();
  };
  k.show = [get](const Config& c) { return get(const_cast<Config&>(c)) ? "true" : "false"; };
  return k;
}

template <class E, class Get>
KeyDecl enum_key(std::string name, Get get, std::vector<std::pair<std::string, E>> choices,
                 std::string desc) {
  std::string range = "one of";
  for (std::size_t i = 0; i < choices.size(); ++i)
    range += (i ? ", \"" : " \"") + choices[i].first + "\"";
  KeyDecl k{std::move(name), std::move(desc), range, {}, {}};
  k.set = [get, choices, range, key = k.name](Config& c, const toml::node& n, const std::string& where) {
    const auto v = n.as_string();
    if (v) {
      for (const auto& [text, value] : choices)
        if (text == v->get()) { get(c) = value; return; }
    }
    bad_value(where, key, range);
  };
  k.show = [get, choices](const Config& c) {
    for (const auto& [text, value] : choices)
      if (value == get(const_cast<Config&>(c))) return "\"" + text + "\"";
    return std::string("\"?\"");
  };
  return k;
}

/// Every key, in the order of `crust config --defaults`.
const std::vector<KeyDecl>& declarations();

}  // namespace crust::detail
