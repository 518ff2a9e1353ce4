// Stage records, their log lines and the JSON report.
#include "crust/pipeline/report.hpp"

#include "crust/pipeline/stages.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <spdlog/spdlog.h>

#include "crust/util/atomic_file.hpp"
#include "crust/util/error.hpp"
#include "crust/util/progress.hpp"

namespace crust {
namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\', out += ch;
    else if (static_cast<unsigned char>(ch) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", ch);
      out += buf;
    } else out += ch;
  }
  return out + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  if (v == std::floor(v) && std::fabs(v) < 9e15) return std::to_string(static_cast<long long>(v));
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

void json_counts(std::ostringstream& out, const std::vector<std::pair<std::string, double>>& counts) {
  for (const auto& [k, v] : counts) out << ", " << json_string(k) << ": " << json_number(v);
}

}  // namespace

const StageRecord* Report::stage(const std::string& name) const {
  for (const auto& s : stages)
    if (s.name == name) return &s;
  return nullptr;
}

double Report::count(const std::string& stage_name, const std::string& key, double fallback) const {
  if (const StageRecord* s = stage(stage_name))
    for (const auto& [k, v] : s->counts)
      if (k == key) return v;
  return fallback;
}

std::string Report::to_json() const {
  std::ostringstream out;
  out << "{\n  \"input\": " << json_string(input) << ",\n  \"output\": " << json_string(output)
      << ",\n  \"peak_rss_bytes\": " << peak_rss_bytes << ",\n  \"peak_private_bytes\": " << peak_private_bytes;
  for (const auto& [k, v] : summary) out << ",\n  " << json_string(k) << ": " << json_number(v);
  if (!inspection_json.empty()) out << ",\n  \"inspection\": " << inspection_json;
  if (memory_budget_bytes > 0) out << ",\n  \"memory_budget_bytes\": " << memory_budget_bytes;
  if (!memory.seconds.empty()) {
    const auto row = [&out](const char* key, const auto& values, const char* end) {
      out << "\"" << key << "\": [";
      for (std::size_t i = 0; i < values.size(); ++i) out << (i ? ", " : "") << json_number(static_cast<double>(values[i]));
      out << "]" << end;
    };
    out << ",\n  \"memory_samples\": {";
    row("seconds", memory.seconds, ", ");
    row("private_bytes", memory.private_bytes, ", ");
    row("rss_bytes", memory.rss_bytes, "}");
  }
  out << ",\n  \"stages\": [";
  for (std::size_t i = 0; i < stages.size(); ++i) {
    out << (i ? ",\n" : "\n") << "    {\"name\": " << json_string(stages[i].name)
        << ", \"start\": " << json_number(stages[i].start) << ", \"seconds\": " << json_number(stages[i].seconds);
    if (stages[i].reused) out << ", \"reused\": true";
    json_counts(out, stages[i].counts);
    out << "}";
  }
  out << "\n  ]\n}\n";
  return out.str();
}

std::string Report::stage_table() const {
  double total = 0;
  for (const auto& st : stages) total += st.seconds;
  std::string out;
  char line[128];
  std::snprintf(line, sizeof line, "%-22s %10s %7s\n", "stage", "seconds", "share");
  out += line;
  for (const auto& st : stages) {
    std::snprintf(line, sizeof line, "%-22s %10.3f %6.1f%%%s\n", st.name.c_str(), st.seconds,
                  total > 0 ? 100 * st.seconds / total : 0.0, st.reused ? "  (reused)" : "");
    out += line;
  }
  std::snprintf(line, sizeof line, "%-22s %10.3f   peak RSS %.0f MiB\n", "total", total,
                static_cast<double>(peak_rss_bytes) / (1 << 20));
  return out + line;
}

void Report::write_json(const std::string& path) const {
  AtomicOutput file(path);
  write_json(file);
  file.commit();
}

void Report::write_json(const AtomicOutput& output) const {
  std::ofstream out(output.temp_path(), std::ios::binary | std::ios::trunc);
  out << to_json();
  out.flush();
  if (!out) throw resource_error(output.target().string() + ": cannot write the report (" + std::strerror(errno) + ")");
}

std::string json_quote(std::string_view text) { return json_string(std::string(text)); }

StageTimer::StageTimer(Report& report, StageId id) : report_(report), start_(std::chrono::steady_clock::now()) {
  record_.name = std::string(stage_info(id).name);
  record_.start = std::chrono::duration<double>(start_ - report_.started).count();
  if (report_.progress) report_.progress->begin(record_.name);
}

StageTimer::~StageTimer() {
  if (!done_ && std::uncaught_exceptions() == 0) finish();
  if (!done_ && report_.progress) report_.progress->end();
}

void StageTimer::count(const std::string& key, double value) { record_.counts.emplace_back(key, value); }

void StageTimer::finish() {
  if (done_) return;
  done_ = true;
  if (report_.progress) report_.progress->end();
  record_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string counts;
  for (const auto& [k, v] : record_.counts) counts += " " + k + "=" + json_number(v);
  spdlog::info("[{}] {:.3f} s{}", record_.name, record_.seconds, counts);
  report_.stages.push_back(std::move(record_));
}

}  // namespace crust
