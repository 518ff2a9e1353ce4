// The exact input positions of a mesh whose parts stay on the ranks (run_stages.hpp): every
// rank reads only its own share of the input, once, into a table by record on its disk;
// then, window by window, every rank asks the owners of its vertices' input records
// (MPI_Alltoallv) and writes the answers over its staged vertices. Rank 0's border vertices
// are asked for as its part's are. The positions are those restore_staged_positions gives.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "crust/util/clock.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "io/mapped_file.hpp"
#include "io/positioned_file.hpp"
#include "io/staged_records.hpp"
#include "pipeline/run_stages.hpp"

namespace crust {

namespace {

namespace fs = std::filesystem;

/// A record of a rank's share: its exact position, `present` 0 for a record never read (not
/// finite).
struct ExactRecord {
  double x, y, z;
  std::uint64_t present;
};

struct Position {
  double x, y, z;
};

/// This rank's share of `input` as a table by record number within the share (on disk).
struct ShareTable {
  io::MappedFile map;
  std::uint64_t records = 0;
  const ExactRecord* at() const { return static_cast<const ExactRecord*>(map.data()); }
};

ShareTable read_share(const fs::path& input, const fs::path& file) {
  PointStream stream(input);
  stream.quiet();  // the grid step's read gave its warnings
  std::uint64_t read = 0;
  {
    io::PositionedFile out(file);
    std::vector<ExactRecord> batch;
    stream.scan_share({static_cast<std::size_t>(dist::ranks().rank), static_cast<std::size_t>(dist::ranks().size)}, 0,
                      [&](const PointBatch& b) {
                        batch.resize(b.positions.size());
                        for (std::size_t i = 0; i < batch.size(); ++i) {
                          const Vec3& p = b.positions[i];
                          batch[i] = {p.x, p.y, p.z, 1};
                        }
                        // Runs of consecutive records in one write each (non-finite ones skip).
                        for (std::size_t i = 0; i < batch.size();) {
                          std::size_t j = i + 1;
                          while (j < batch.size() && b.input_index[j] == b.input_index[j - 1] + 1) ++j;
                          out.write_at(batch.data() + i, (j - i) * sizeof(ExactRecord),
                                       b.input_index[i] * sizeof(ExactRecord));
                          i = j;
                        }
                        read += batch.size();
                      });
    out.close();
  }
  ShareTable t;
  t.records = stream.points_in_file();
  if (t.records > 0) t.map = io::MappedFile::writable(file, t.records * sizeof(ExactRecord));  // zero: not read
  return t;
}

/// The staged vertex files of this rank, one index space over them.
struct VertexFiles {
  std::vector<io::MappedFile> maps;
  std::vector<std::uint64_t> starts{0};  // the first vertex of each file, then the count
  StagedVertex& operator[](std::uint64_t v) {
    const auto f = static_cast<std::size_t>(std::upper_bound(starts.begin(), starts.end(), v) - starts.begin() - 1);
    return static_cast<StagedVertex*>(maps[f].data())[v - starts[f]];
  }
  std::uint64_t size() const { return starts.back(); }
};

VertexFiles vertex_files(const StagedOnRanks& mesh) {
  VertexFiles files;
  for (const StagedMesh* s : {&mesh.part, &mesh.border}) {
    if (s->vertex_count == 0) continue;
    files.maps.push_back(io::MappedFile::writable(s->vertices));
    io::staged_records<StagedVertex>(files.maps.back(), s->vertex_count, s->vertices);  // long enough
    files.starts.push_back(files.starts.back() + s->vertex_count);
  }
  return files;
}

/// Every share's first file index, in rank order, then the file's record count.
std::vector<std::uint64_t> share_starts(std::uint64_t records) {
  std::vector<std::uint64_t> first{0};
  for (const std::string& b : dist::all_gather(std::string(reinterpret_cast<const char*>(&records), sizeof records))) {
    std::uint64_t n = 0;
    std::memcpy(&n, b.data(), sizeof n);
    first.push_back(first.back() + n);
  }
  return first;
}

/// One window's requests: `asked[r]`, records of rank r's share, to their owners; this
/// rank's table answers what it is asked (NaN for a record that is not there: `missing`, by
/// its file index); the answers from every rank, in the order asked.
std::vector<std::string> answered(std::vector<std::vector<std::uint64_t>> asked, const ShareTable& table,
                                  std::uint64_t first_here, std::optional<std::uint64_t>& missing) {
  std::vector<std::string> out(asked.size());
  for (std::size_t r = 0; r < asked.size(); ++r) out[r] = dist::bytes_of(asked[r]), asked[r] = {};
  std::vector<std::string> in = dist::exchange(std::move(out));
  std::vector<std::string> answers(in.size());
  for (std::size_t r = 0; r < in.size(); ++r) {
    std::vector<std::uint64_t> records;
    dist::append_items(in[r], records);
    in[r] = {};
    std::vector<Position> found(records.size());
    for (std::size_t k = 0; k < records.size(); ++k) {
      const std::uint64_t n = records[k];
      if (n < table.records && table.at()[n].present) {
        found[k] = {table.at()[n].x, table.at()[n].y, table.at()[n].z};
      } else {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        found[k] = {nan, nan, nan};
        missing = n + first_here;
      }
    }
    answers[r] = dist::bytes_of(found);
  }
  return dist::exchange(std::move(answers));
}

}  // namespace

std::uint64_t restore_positions_on_ranks(StagedOnRanks& mesh, const fs::path& input, const fs::path& dir,
                                         std::uint64_t window_bytes, std::vector<RankFigures>* figures) {
  const dist::CollectivePhase phase;
  const auto t0 = std::chrono::steady_clock::now();
  const PrivateMemorySampler memory(20);
  const std::uint64_t sent_before = dist::bytes_sent();
  const int ranks = dist::ranks().size;
  const fs::path table_file = dir / "exact_share.bin";
  ShareTable table;
  if (!dist::agree_on_errors([&] { table = read_share(input, table_file); })) return 0;
  const std::vector<std::uint64_t> first = share_starts(table.records);
  const auto owner_of = [&](std::uint64_t index) {
    return static_cast<int>(std::upper_bound(first.begin(), first.end(), index) - first.begin() - 1);
  };
  VertexFiles vertices;
  if (!dist::agree_on_errors([&] { vertices = vertex_files(mesh); })) return 0;
  // Per vertex asked for: its index out (8 bytes), its answer back (24), its slot (8).
  const std::uint64_t window = std::max<std::uint64_t>(1 << 16, window_bytes / 40);
  const std::uint64_t rounds = dist::max_over_ranks((vertices.size() + window - 1) / window);
  std::optional<std::uint64_t> missing;  // an index that is no finite record (here or asked of here)
  std::uint64_t set = 0;
  for (std::uint64_t round = 0; round < rounds; ++round) {
    const std::uint64_t lo = std::min(vertices.size(), round * window), hi = std::min(vertices.size(), lo + window);
    std::vector<std::vector<std::uint64_t>> asked(static_cast<std::size_t>(ranks)), slots(asked.size());
    for (std::uint64_t v = lo; v < hi; ++v) {
      const std::uint64_t i = vertices[v].input_index;
      if (i == kNoInputIndex) continue;
      const int owner = owner_of(i);
      if (owner < 0 || owner >= ranks) {
        missing = i;
        continue;
      }
      asked[static_cast<std::size_t>(owner)].push_back(i - first[static_cast<std::size_t>(owner)]);
      slots[static_cast<std::size_t>(owner)].push_back(v);
    }
    const std::uint64_t first_here = first[static_cast<std::size_t>(dist::ranks().rank)];
    const std::vector<std::string> back = answered(std::move(asked), table, first_here, missing);
    for (std::size_t r = 0; r < back.size(); ++r) {
      std::vector<Position> found;
      dist::append_items(back[r], found);
      for (std::size_t k = 0; k < found.size() && k < slots[r].size(); ++k) {
        if (std::isnan(found[k].x)) continue;  // the owner names it
        StagedVertex& v = vertices[slots[r][k]];
        v.x = found[k].x, v.y = found[k].y, v.z = found[k].z;
        ++set;
      }
    }
  }
  table = {};
  std::error_code ec;
  fs::remove(table_file, ec);
  RankFigures mine{set, seconds_since(t0), memory.peak(), dist::bytes_sent() - sent_before};
  const std::vector<RankFigures> all = dist::gather_values_to_root(mine);
  if (figures && dist::ranks().rank == 0) *figures = all;
  const bool ok = dist::agree_on_errors([&] {
    if (missing)
      throw input_error(input.string(), "record " + std::to_string(*missing) +
                                            " is no longer a finite point: the file changed during the run");
  });
  if (!ok) return 0;
  std::array<std::uint64_t, 1> total{set};
  dist::sum_over_ranks(total);
  return total[0];
}

}  // namespace crust
