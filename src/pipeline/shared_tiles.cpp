// A staged tileset's tiles encoded over the ranks of a shared job (run_stages.hpp): in every
// batch, rank 0 sends rank r the meshes of the batch's tiles r, r + K, ... (one rank's message
// at a time: rank 0 holds its own tiles and one message), encodes its own, and takes every
// rank's encoded files back in rank order (stream_to_root); it writes every file itself, so
// that the tileset, its checkpoints and its bytes are the single process's and the other
// ranks need no path rank 0 can see. An empty message ends the step.
#include <chrono>
#include <memory>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "crust/util/clock.hpp"
#include "crust/util/memory.hpp"
#include "pipeline/run_stages.hpp"

namespace crust {

namespace {

struct Writer {
  std::string out;
  template <typename T>
  void pod(const T& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <typename T>
  void items(const std::vector<T>& v) {
    pod<std::uint64_t>(v.size());
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void text(const std::string& s) {
    pod<std::uint64_t>(s.size());
    out += s;
  }
};

struct Reader {
  std::string_view in;
  std::size_t at = 0;
  void take(void* to, std::size_t n) {
    if (in.size() - at < n) throw std::runtime_error("a tile message from another rank is truncated");
    if (n == 0) return;  // `to` may be an empty vector's null data
    std::memcpy(to, in.data() + at, n);
    at += n;
  }
  template <typename T>
  T pod() {
    T v;
    take(&v, sizeof v);
    return v;
  }
  template <typename T>
  std::vector<T> items() {
    std::vector<T> v(pod<std::uint64_t>());
    take(v.data(), v.size() * sizeof(T));
    return v;
  }
  std::string text() {
    std::string s(pod<std::uint64_t>(), '\0');
    take(s.data(), s.size());
    return s;
  }
};

void put(Writer& w, const EncodedTile& t) {
  w.text(t.entry.glb);
  w.text(t.entry.drc);
  w.pod(t.entry.corner);
  w.pod(t.entry.high);
  w.pod<std::uint64_t>(t.entry.vertices);
  w.pod<std::uint64_t>(t.entry.faces);
  w.text(t.drc);
  w.text(t.glb);
}

EncodedTile take_tile(Reader& r) {
  EncodedTile t;
  t.entry.glb = r.text();
  t.entry.drc = r.text();
  t.entry.corner = r.pod<Vec3>();
  t.entry.high = r.pod<std::array<double, 3>>();
  t.entry.vertices = r.pod<std::uint64_t>();
  t.entry.faces = r.pod<std::uint64_t>();
  t.drc = r.text();
  t.glb = r.text();
  return t;
}

}  // namespace

TileEncoder tiles_on_ranks(const OutputParams& params, RankTiles& figures) {
  const int ranks = dist::ranks().size;
  figures.tiles.assign(static_cast<std::size_t>(ranks), 0);
  figures.seconds.assign(static_cast<std::size_t>(ranks), 0.0);
  figures.peak_private_bytes.assign(static_cast<std::size_t>(ranks), 0);
  figures.bytes_sent.assign(static_cast<std::size_t>(ranks), 0);
  TileEncoder encoder;
  encoder.workers = static_cast<std::size_t>(ranks);
  const auto memory = std::make_shared<PrivateMemorySampler>(20);  // over the step: as long as the encoder
  const std::uint64_t sent_before = dist::bytes_sent();
  encoder.encode = [params, ranks, &figures, memory, sent_before](std::span<const std::size_t> tiles,
                                                                  const std::function<Mesh(std::size_t)>& mesh_of,
                                                                  double step) {
    const auto k = static_cast<std::size_t>(ranks);
    for (std::size_t r = 1; r < k; ++r) {  // batch position j goes to rank j % K
      const std::size_t count = tiles.size() > r ? (tiles.size() - r + k - 1) / k : 0;
      std::vector<Mesh> meshes(count);  // built in parallel: rank 0 builds every rank's
      tbb::parallel_for(std::size_t{0}, count, [&](std::size_t m) { meshes[m] = mesh_of(tiles[r + m * k]); });
      Writer w;
      w.pod(step);
      w.pod<std::uint64_t>(count);
      for (std::size_t m = 0; m < count; ++m) {
        w.pod<std::uint64_t>(r + m * k);
        w.pod<std::uint64_t>(tiles[r + m * k]);
        w.items(meshes[m].vertices);
        w.items(meshes[m].triangles);
        meshes[m] = {};
      }
      dist::send_to(static_cast<int>(r), w.out);
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<EncodedTile> out(tiles.size());
    const std::size_t own = (tiles.size() + k - 1) / k;
    tbb::parallel_for(std::size_t{0}, own, [&](std::size_t m) {
      const std::size_t j = m * k;
      out[j] = encode_tile(tiles[j], mesh_of(tiles[j]), step, params);
    });
    figures.tiles[0] += own;
    figures.seconds[0] += seconds_since(t0);
    figures.peak_private_bytes[0] = memory->peak();
    figures.bytes_sent[0] = dist::bytes_sent() - sent_before;
    dist::stream_to_root({}, [&](int rank, std::string_view bytes) {
      if (rank == 0) return;
      Reader r{bytes};
      const auto at = static_cast<std::size_t>(rank);
      figures.seconds[at] += r.pod<double>();
      figures.peak_private_bytes[at] = r.pod<std::uint64_t>();  // so far in the step
      figures.bytes_sent[at] = r.pod<std::uint64_t>();
      const auto count = r.pod<std::uint64_t>();
      for (std::uint64_t n = 0; n < count; ++n) {
        const auto j = r.pod<std::uint64_t>();
        if (j >= out.size()) throw std::runtime_error("a tile from another rank that was not sent to it");
        out[j] = take_tile(r);
      }
      figures.tiles[static_cast<std::size_t>(rank)] += count;
    });
    return out;
  };
  return encoder;
}

void end_tiles_on_ranks() {
  for (int r = 1; r < dist::ranks().size; ++r) dist::send_to(r, {});
}

void serve_tiles(const OutputParams& params) {
  const PrivateMemorySampler memory(20);
  const std::uint64_t sent_before = dist::bytes_sent();
  for (;;) {
    const std::string message = dist::receive_from_root();
    if (message.empty()) return;
    const auto t0 = std::chrono::steady_clock::now();
    Reader r{message};
    const auto step = r.pod<double>();
    const auto count = r.pod<std::uint64_t>();
    std::vector<std::uint64_t> slot(count), index(count);
    std::vector<Mesh> meshes(count);
    for (std::uint64_t n = 0; n < count; ++n) {
      slot[n] = r.pod<std::uint64_t>();
      index[n] = r.pod<std::uint64_t>();
      meshes[n].vertices = r.items<Vec3>();
      meshes[n].triangles = r.items<Triangle>();
    }
    std::vector<EncodedTile> encoded(count);
    tbb::parallel_for(std::uint64_t{0}, count, [&](std::uint64_t n) {
      encoded[n] = encode_tile(index[n], meshes[n], step, params);
      meshes[n] = {};
    });
    Writer w;
    w.pod(seconds_since(t0));
    w.pod<std::uint64_t>(memory.peak());
    w.pod<std::uint64_t>(dist::bytes_sent() - sent_before);  // before this message: it is in flight
    w.pod(count);
    for (std::uint64_t n = 0; n < count; ++n) {
      w.pod(slot[n]);
      put(w, encoded[n]);
    }
    encoded.clear();
    dist::stream_to_root(w.out, [](int, std::string_view) {});
  }
}

TilesetStats write_tiles_on_ranks(const OutputParams& params, RankTiles& figures,
                                  const std::function<TilesetStats(const TileEncoder&)>& write) {
  if (!dist::shared_job()) return write({});
  dist::announce_work(kSharedTiles);  // every rank encodes tiles
  const dist::CollectivePhase phase;  // a failure here leaves the others waiting for a batch
  TilesetStats stats = write(tiles_on_ranks(params, figures));
  end_tiles_on_ranks();
  return stats;
}

void record_tile_ranks(StageTimer& stage, const RankTiles& ranks) {
  if (ranks.tiles.empty()) return;
  stage.count("ranks", static_cast<double>(ranks.tiles.size()));
  for (std::size_t r = 0; r < ranks.tiles.size(); ++r) {
    const std::string rank = "rank" + std::to_string(r) + "_";
    stage.count(rank + "tiles", static_cast<double>(ranks.tiles[r]));
    stage.count(rank + "encode_seconds", ranks.seconds[r]);
    stage.count(rank + "peak_private_bytes", static_cast<double>(ranks.peak_private_bytes[r]));
    stage.count(rank + "bytes_sent", static_cast<double>(ranks.bytes_sent[r]));
    spdlog::info("tiles, rank {}: {} encoded in {:.2f} s, peak private {}, sent {}", r, ranks.tiles[r], ranks.seconds[r],
                 format_byte_size(ranks.peak_private_bytes[r]), format_byte_size(ranks.bytes_sent[r]));
  }
}

}  // namespace crust
