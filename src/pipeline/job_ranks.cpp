// A job's inputs over the ranks of an MPI job (job_ranks.hpp).
#include "pipeline/job_ranks.hpp"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>

#include "crust/dist/ranks.hpp"
#include "crust/io/point_stream.hpp"

namespace crust::detail {

std::vector<int> item_ranks(const std::vector<JobItem>& items, int ranks, std::uint64_t shared_above) {
  std::vector<std::uintmax_t> bytes(items.size(), 0);
  std::vector<int> owner(items.size(), 0);
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (ranks > 1 && estimated_point_count(items[i].input) > shared_above) owner[i] = kEveryRank;
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(items[i].input, ec);
    bytes[i] = ec ? 0 : size;  // a missing input fails on whichever rank takes it
  }
  std::vector<std::size_t> order(items.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return bytes[a] > bytes[b]; });
  std::vector<std::uintmax_t> load(static_cast<std::size_t>(std::max(ranks, 1)), 0);
  for (const std::size_t i : order) {
    if (owner[i] == kEveryRank) continue;
    const auto least = std::min_element(load.begin(), load.end());
    owner[i] = static_cast<int>(least - load.begin());
    *least += bytes[i] + 1;  // + 1: empty inputs still spread
  }
  return owner;
}

std::pair<std::vector<RunItemRecord>, std::vector<RankRecord>> gather_parts(const RankPart& mine) {
  using Json = nlohmann::json;
  Json part{{"rank", mine.figures.rank}, {"host", mine.figures.host}, {"items", mine.figures.items},
            {"points", mine.figures.points}, {"seconds", mine.figures.seconds},
            {"peak_rss_bytes", mine.figures.peak_rss_bytes}, {"rows", Json::array()}};
  for (const auto& [index, row] : mine.rows) part["rows"].push_back({{"index", index}, {"row", run_item_json(row)}});
  const std::string sent = part.dump();  // rank 0 sends nothing: its part stays in its memory
  std::vector<std::pair<std::size_t, RunItemRecord>> rows;
  std::vector<RankRecord> figures;
  const std::vector<std::string> parts = dist::gather_to_root(sent);
  for (std::size_t r = 0; r < parts.size(); ++r) {
    const Json p = Json::parse(parts[r]);
    figures.push_back({p["rank"].get<int>(), p["host"].get<std::string>(), p["items"].get<double>(),
                       p["points"].get<double>(), p["seconds"].get<double>(), p["peak_rss_bytes"].get<double>(),
                       r == 0 ? 0.0 : static_cast<double>(parts[r].size())});
    for (const Json& r : p["rows"]) rows.emplace_back(r["index"].get<std::size_t>(), run_item_from_json(r["row"].get<std::string>()));
  }
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<RunItemRecord> ordered;
  for (auto& [index, row] : rows) ordered.push_back(std::move(row));
  return {std::move(ordered), std::move(figures)};
}

}  // namespace crust::detail
