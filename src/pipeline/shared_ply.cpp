// A binary PLY output written by the ranks whose parts of the mesh stay on them
// (run_stages.hpp): rank 0 writes the header, every rank checks that it sees the file, then
// every rank writes its part's vertex and face records at their place (MPI-IO, ordered by
// the parts' prefix sums) and rank 0 the border replay's; where a rank does not see the
// output (a directory that is not shared), the records come to rank 0 in pieces and it
// writes them at the same places. Either way the file is write_staged_ply's of the mesh rank
// 0 would have gathered, byte for byte.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "crust/dist/shared_file.hpp"
#include "crust/util/clock.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "io/mapped_file.hpp"
#include "io/positioned_file.hpp"
#include "io/staged_ply.hpp"
#include "io/staged_records.hpp"
#include "pipeline/run_stages.hpp"

namespace crust {

namespace {

namespace fs = std::filesystem;

/// A run of this rank's records and where it goes: a part's or the border's vertices or faces.
struct Section {
  io::MappedFile map;
  std::uint64_t count = 0, record_bytes = 0, at = 0;  // records, bytes each in the file, first byte there
  bool faces = false;
  std::uint64_t first_vertex = 0;  // faces: added to their numbers
  std::uint64_t bytes() const { return count * record_bytes; }
};

constexpr std::size_t kSections = 4;  // the part's vertices and faces, the border's (rank 0)

std::array<Section, kSections> sections_of(const StagedOnRanks& mesh, const io::StagedPlyLayout& layout) {
  std::array<Section, kSections> s;
  const auto fill = [&](Section& v, Section& f, const StagedMesh& m, std::uint64_t first_vertex,
                        std::uint64_t first_face, std::uint64_t numbered_from) {
    if (m.vertex_count > 0) v.map = io::MappedFile(m.vertices);
    if (m.face_count > 0) f.map = io::MappedFile(m.faces);
    io::staged_records<StagedVertex>(v.map, m.vertex_count, m.vertices);
    io::staged_records<StagedFace>(f.map, m.face_count, m.faces);
    v.count = m.vertex_count, v.record_bytes = layout.vertex_bytes, v.at = layout.vertex_at(first_vertex);
    f.count = m.face_count, f.record_bytes = io::StagedPlyLayout::kFaceBytes, f.at = layout.face_at(first_face);
    f.faces = true, f.first_vertex = numbered_from;
  };
  fill(s[0], s[1], mesh.part, mesh.first_vertex, mesh.first_face, mesh.first_vertex);
  fill(s[2], s[3], mesh.border, mesh.vertices - mesh.border.vertex_count, mesh.faces - mesh.border.face_count, 0);
  return s;
}

/// The file's bytes of `s`'s records [first, first + n).
std::string encode(const Section& s, const io::StagedPlyLayout& layout, std::uint64_t first, std::uint64_t n) {
  std::string out;
  out.reserve(n * s.record_bytes);
  if (s.faces)
    io::append_ply_faces({static_cast<const StagedFace*>(s.map.data()) + first, n}, s.first_vertex, out);
  else
    io::append_ply_vertices(layout, {static_cast<const StagedVertex*>(s.map.data()) + first, n}, out);
  return out;
}

/// The bytes [offset, offset + size) of `s` in the file.
std::string piece(const Section& s, const io::StagedPlyLayout& layout, std::uint64_t offset, std::uint64_t size) {
  const std::uint64_t first = offset / s.record_bytes, end = (offset + size + s.record_bytes - 1) / s.record_bytes;
  return encode(s, layout, first, end - first).substr(offset - first * s.record_bytes, size);
}

/// Whether this rank sees the file rank 0 began at `path` with `header`.
bool sees(const fs::path& path, const std::string& header) {
  if (dist::ranks().rank == 0) return true;
  if (const char* unseen = std::getenv("CRUST_DEBUG_OUTPUT_UNSEEN_BY_RANK"))  // test hook: a node-local directory
    if (std::atoi(unseen) == dist::ranks().rank) return false;
  std::ifstream in(path, std::ios::binary);
  std::string start(header.size(), '\0');
  return in.read(start.data(), static_cast<std::streamsize>(start.size())) && start == header;
}

constexpr std::uint64_t kRecordsPerWrite = std::uint64_t{1} << 16;

}  // namespace

PlyOnRanks write_ply_on_ranks(const fs::path& path, const StagedOnRanks& mesh, const OutputParams& params) {
  const dist::CollectivePhase phase;
  const auto t0 = std::chrono::steady_clock::now();
  const PrivateMemorySampler memory(20);
  const std::uint64_t sent_before = dist::bytes_sent();
  const bool root = dist::ranks().rank == 0;
  const io::StagedPlyLayout layout = io::staged_ply_layout(mesh.vertices, mesh.faces, mesh.wide_index, params);
  std::string where = root ? fs::absolute(path).string() : std::string();  // the others' working directory may differ
  dist::broadcast(where);
  std::array<Section, kSections> sections;
  const bool ready = dist::agree_on_errors([&] {
    sections = sections_of(mesh, layout);
    if (!root) return;
    std::ofstream out(where, std::ios::binary | std::ios::trunc);
    out.write(layout.header.data(), static_cast<std::streamsize>(layout.header.size()));
    out.close();
    if (!out) throw resource_error(where + ": cannot write the mesh");
  });
  if (!ready) return {};
  std::array<std::uint64_t, 1> blind{sees(where, layout.header) ? 0u : 1u};
  dist::sum_over_ranks(blind);
  PlyOnRanks result;
  dist::SharedFile file;
  result.by_ranks = blind[0] == 0 && dist::ranks().size > 1 && file.open(where);
  if (result.by_ranks) {
    const bool ok = dist::agree_on_errors([&] {
      if (const char* fail = std::getenv("CRUST_DEBUG_FAIL_WRITE_ON_RANK"))  // test hook: a failing disk
        if (std::atoi(fail) == dist::ranks().rank) throw resource_error(where + ": writing failed (test hook)");
      for (const Section& s : sections)
        for (std::uint64_t first = 0; first < s.count; first += kRecordsPerWrite) {
          const std::uint64_t n = std::min(kRecordsPerWrite, s.count - first);
          file.write_at(s.at + first * s.record_bytes, encode(s, layout, first, n));
        }
    });
    file.close();
    if (!ok) return {};
  } else {
    const std::string directory = fs::path(where).parent_path().string();
    if (root && blind[0] > 0)
      spdlog::warn("{}: {} of {} ranks do not see this directory (not shared with rank 0): rank 0 writes the output "
                   "from every rank's part", directory, blind[0], dist::ranks().size);
    else if (root && dist::ranks().size > 1)
      spdlog::warn("{}: MPI-IO cannot open the output here on every rank: rank 0 writes it from every rank's part",
                   directory);
    // Every rank's sections' places on rank 0, then their pieces.
    std::array<std::uint64_t, kSections> at{};
    for (std::size_t k = 0; k < kSections; ++k) at[k] = sections[k].at;
    const std::vector<std::array<std::uint64_t, kSections>> places = dist::gather_values_to_root(at);
    std::optional<io::PositionedFile> out;
    const bool ok = dist::agree_on_errors([&] {
      if (root) out.emplace(where, layout.header.size());
    });
    if (!ok) return {};
    for (std::size_t k = 0; k < kSections; ++k) {
      const Section& s = sections[k];
      dist::pieces_to_root(
          s.bytes(), [&](std::uint64_t offset, std::uint64_t size) { return piece(s, layout, offset, size); },
          [&](int rank, std::uint64_t offset, std::string_view bytes) {
            out->write_at(bytes.data(), bytes.size(), places[static_cast<std::size_t>(rank)][k] + offset);
          });
    }
    if (!dist::agree_on_errors([&] {
          if (root) out->close();
        }))
      return {};
  }
  std::uint64_t written = 0;  // this rank's records, whoever wrote them
  for (const Section& s : sections) written += s.bytes();
  const RankFigures mine{written, seconds_since(t0), memory.peak(), dist::bytes_sent() - sent_before};
  result.ranks = dist::gather_values_to_root(mine);
  result.bytes = layout.file_bytes();
  return result;
}

}  // namespace crust

namespace crust {

void write_on_ranks_stage(AtomicOutput& output, const StagedOnRanks& mesh, const Config& config, Report& report) {
  StageTimer stage(report, StageId::write);
  dist::announce_work(kSharedPly);
  const PlyOnRanks ply = write_ply_on_ranks(output.temp_path(), mesh, config.output);
  record_rank_figures(stage, ply.ranks, "write", "bytes");
  stage.count("written_by_ranks", ply.by_ranks ? 1.0 : 0.0);
  stage.count("bytes", static_cast<double>(ply.bytes));
  spdlog::info("{}: {} written {}", output.target().string(), format_byte_size(ply.bytes),
               ply.by_ranks ? "by every rank, its own part (MPI-IO)" : "by rank 0 from every rank's part");
  count_written_mesh(stage, report, mesh.vertices, mesh.faces);
}

void inspect_on_ranks_stage(const AtomicOutput& output, const StagedOnRanks& mesh, PointStream& stream,
                            const Config& config, Report& report) {
  if (!inspection_fits(mesh.vertices, config)) return;
  const io::StagedPlyLayout layout = io::staged_ply_layout(mesh.vertices, mesh.faces, mesh.wide_index, config.output);
  inspect_stage(io::read_staged_ply(output.temp_path(), layout), stream, report);
}

}  // namespace crust
