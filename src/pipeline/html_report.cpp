// The HTML run report (html_report.hpp): the run's JSON, the files it shows and the viewer
// bundle in one page.
#include "crust/pipeline/html_report.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "crust/pipeline/path_checks.hpp"
#include "crust/pipeline/work_directory.hpp"
#include "crust/util/atomic_file.hpp"
#include "crust/util/error.hpp"
#include "pipeline/report_files.hpp"

namespace crust {
namespace {

using Json = nlohmann::ordered_json;

std::string now_iso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

Json parse(const std::string& text, const std::string& source) {
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    throw input_error(source, std::string("not valid JSON (") + e.what() + ")");
  }
}

double number(const Json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && it->is_number() ? it->get<double>() : 0.0;
}

std::string text(const Json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && it->is_string() ? it->get<std::string>() : std::string();
}

/// One item's JSON report (crust reconstruct --report) as a run of one item.
Json run_of_one(const Json& report) {
  double seconds = 0;
  Json reused = Json::array();  // as run_job lists them: the stages a resumed run took
  for (const Json& stage : report["stages"]) {
    seconds += number(stage, "seconds");
    if (stage.value("reused", false)) reused.push_back(text(stage, "name"));
  }
  Json item{{"input", text(report, "input")}, {"output", text(report, "output")}, {"status", "ok"}, {"error", ""},
            {"points", number(report, "points")}, {"triangles", number(report, "triangles")},
            {"seconds", seconds}, {"peak_rss_bytes", number(report, "peak_rss_bytes")},
            {"output_bytes", output_bytes(text(report, "output"))}, {"stages_reused", reused},
            {"report", report}};
  return Json{{"crust_run", 1}, {"job", ""}, {"created", now_iso8601()},
              {"memory_budget_bytes", number(report, "memory_budget_bytes")}, {"items", Json::array({item})}};
}

/// A path of the JSON: as written (relative to where the run was started), else relative
/// to the JSON's directory (a report moved with its outputs).
std::filesystem::path locate(const std::string& path, const std::filesystem::path& base) {
  if (path.empty()) return {};
  std::error_code ec;
  const std::filesystem::path p(path);
  if (p.is_absolute() || std::filesystem::exists(p, ec) || base.empty()) return p;
  return base / p;
}

/// JSON inside <script>: every "<" as the JSON escape \u003c ("</script>" would end the
/// element early, "<!--" would open an HTML comment that hides the rest of the page); outside
/// strings JSON has no "<".
std::string script_safe(const std::string& json) {
  std::string safe;
  safe.reserve(json.size());
  for (const char c : json) safe += c == '<' ? std::string("\\u003c") : std::string(1, c);
  return safe;
}

std::string page(const Json& run, const Json& files, const std::filesystem::path& bundle) {
  std::string html = "<!doctype html><html><head><meta charset=\"utf-8\"><title>crust report</title></head><body>\n";
  html += "<script type=\"application/json\" id=\"crust-run\">" + script_safe(run.dump()) + "</script>\n";
  html += "<script type=\"application/json\" id=\"crust-files\">" + script_safe(files.dump()) + "</script>\n";
  if (bundle.empty()) {
    html += "<p>crust's report viewer was not built (tools/setup installs its npm packages; the build makes "
            "build/viewer/crust-report.js). The run's figures are in the crust-run block of this page's source.</p>\n";
  } else {
    html += "<script>\n" + read_file_bytes(bundle, "report viewer bundle") + "\n</script>\n";
  }
  return html + "</body></html>\n";
}

/// Counts as JSON integers, the rest as they are.
Json figure(double v) {
  if (v == std::floor(v) && std::fabs(v) < 9e15) return static_cast<long long>(v);
  return v;
}

/// What `crust report` reads (the JSON, each item's input and output, which the page
/// embeds) and writes (the page).
RunPaths report_paths(const std::filesystem::path& json, const Json& run, const std::filesystem::path& html) {
  RunPaths paths;
  paths.reads.push_back({"report", json});
  paths.writes.push_back({"page", html});
  const std::filesystem::path base = json.parent_path();
  const auto add = [&](const Json& object) {
    if (!object.is_object()) return;
    if (const std::string input = text(object, "input"); !input.empty()) paths.reads.push_back({"input", locate(input, base)});
    if (const std::string output = text(object, "output"); !output.empty())
      paths.reads.push_back({"output", locate(output, base)});
  };
  if (!run.is_object()) return paths;
  add(run);
  if (run.contains("items") && run["items"].is_array())
    for (const Json& item : run["items"]) add(item);
  return paths;
}

}  // namespace

namespace {

Json item_json(const RunItemRecord& r) {
  Json report = r.report_json.empty() ? Json() : Json::parse(r.report_json);
  return {{"input", r.input}, {"output", r.output}, {"status", r.status}, {"error", r.error},
          {"points", figure(r.points)}, {"triangles", figure(r.triangles)}, {"seconds", r.seconds},
          {"peak_rss_bytes", figure(r.peak_rss_bytes)}, {"output_bytes", figure(r.output_bytes)},
          {"stages_reused", r.stages_reused}, {"rank", r.rank}, {"settings", r.settings}, {"report", std::move(report)}};
}

}  // namespace

std::string run_item_json(const RunItemRecord& item) { return item_json(item).dump(); }

RunItemRecord run_item_from_json(const std::string& json) {
  const Json j = parse(json, "a rank's item");
  RunItemRecord r;
  r.input = text(j, "input"), r.output = text(j, "output"), r.status = text(j, "status"), r.error = text(j, "error");
  r.points = number(j, "points"), r.triangles = number(j, "triangles"), r.seconds = number(j, "seconds");
  r.peak_rss_bytes = number(j, "peak_rss_bytes"), r.output_bytes = number(j, "output_bytes");
  for (const Json& s : j.value("stages_reused", Json::array())) r.stages_reused.push_back(s.get<std::string>());
  r.rank = static_cast<int>(number(j, "rank"));
  r.settings = text(j, "settings");
  if (j.contains("report") && j["report"].is_object()) r.report_json = j["report"].dump();
  return r;
}

std::string run_json(const RunRecord& run) {
  Json items = Json::array();
  for (const RunItemRecord& r : run.items) items.push_back(item_json(r));
  Json json{{"crust_run", 1}, {"job", run.job}, {"created", now_iso8601()},
            {"memory_budget_bytes", run.memory_budget_bytes}, {"items", std::move(items)}};
  if (!run.ranks.empty()) {
    Json ranks = Json::array();
    for (const RankRecord& r : run.ranks)
      ranks.push_back({{"rank", r.rank}, {"host", r.host}, {"items", figure(r.items)}, {"points", figure(r.points)},
                       {"seconds", r.seconds}, {"peak_rss_bytes", figure(r.peak_rss_bytes)},
                       {"bytes_sent", figure(r.bytes_sent)}});
    json["ranks"] = std::move(ranks);
  }
  return json.dump(1) + "\n";
}

std::filesystem::path viewer_bundle_path() {
  std::error_code ec;
  if (const char* env = std::getenv("CRUST_VIEWER")) return std::filesystem::exists(env, ec) ? env : "";
  const std::filesystem::path beside = std::filesystem::read_symlink("/proc/self/exe", ec).parent_path() / "viewer" /
                                       "crust-report.js";
  if (!ec && std::filesystem::exists(beside, ec)) return beside;
#ifdef CRUST_VIEWER_BUNDLE
  if (std::filesystem::exists(CRUST_VIEWER_BUNDLE, ec)) return CRUST_VIEWER_BUNDLE;
#endif
  return {};
}

void write_html_report(const std::filesystem::path& html, const std::string& json_text, const std::string& source) {
  write_file_atomically(html, html_report_page(html, json_text, source), "HTML report");
}

std::string html_report_page(const std::filesystem::path& html, const std::string& json_text, const std::string& source,
                             const std::filesystem::path& mesh_file) {
  Json run = parse(json_text, source);
  if (!run.is_object() || (!run.contains("crust_run") && !(run.contains("stages") && run.contains("input"))))
    throw input_error(source, "not a crust report (neither a run's crust-run JSON nor one input's --report JSON)");
  if (!run.contains("crust_run")) run = run_of_one(run);
  if (!run["items"].is_array()) throw input_error(source, "'items' is not an array");
  const std::filesystem::path base = std::filesystem::path(source).parent_path();
  Json files{{"files", Json::array()}, {"omitted", Json::array()}};
  for (std::size_t i = 0; i < run["items"].size(); ++i) {
    const Json& item = run["items"][i];
    const Json& report = item.contains("report") && item["report"].is_object() ? item["report"] : Json::object();
    const std::string output = text(item, "output").empty() ? text(report, "output") : text(item, "output");
    detail::embed_item_files(files, i, mesh_file.empty() ? locate(output, base) : mesh_file, locate(text(item, "input"), base),
                             static_cast<std::uint64_t>(number(report, "points_in_file")));
  }
  const std::filesystem::path bundle = viewer_bundle_path();
  if (bundle.empty()) spdlog::warn("{}: the report viewer is not built: the page shows no figures", html.string());
  return page(run, files, bundle);
}

std::filesystem::path regenerate_html_report(const std::filesystem::path& path, const std::filesystem::path& out) {
  std::error_code ec;
  std::filesystem::path json = path;
  if (std::filesystem::is_directory(path, ec)) {
    json = path / kRunJsonName;
    if (!std::filesystem::exists(json, ec))
      throw input_error(path.string(), std::string("a directory without ") + kRunJsonName +
                                           " (the JSON `crust run` writes beside report.html)");
  }
  std::filesystem::path html = out;
  if (html.empty())
    html = json.filename() == kRunJsonName ? json.parent_path() / "report.html"
                                           : std::filesystem::path(json).replace_extension(".html");
  const std::string text = read_file_bytes(json, "report");
  check_run_paths(report_paths(json, parse(text, json.string()), html));  // -o onto what it reads: refused
  write_html_report(html, text, json.string());
  return html;
}

}  // namespace crust
