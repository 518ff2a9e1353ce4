#include "crust/decimate/merge_graph.hpp"

#include <array>
#include <algorithm>
#include <cstring>
#include <optional>
#include <string>

#include "crust/util/error.hpp"
#include "io/mapped_file.hpp"
#include "io/positioned_file.hpp"

namespace crust {

namespace {

constexpr char kMagic[8] = {'C', 'R', 'U', 'S', 'T', 'M', 'R', 'G'};
constexpr char kIter[4] = {'I', 'T', 'E', 'R'};
constexpr std::size_t kHeader = 24;
constexpr std::size_t kIterHeader = 16;

static_assert(sizeof(Merge) == 24 && sizeof(GraphNode) == 32);

/// The file's header (kHeader bytes at `d`) and an iteration's (kIterHeader bytes at `h`).
void put_header(char* d, std::uint64_t leaves) {
  const std::uint32_t version = kMergeGraphVersion, zero = 0;
  std::memcpy(d, kMagic, 8);
  std::memcpy(d + 8, &version, 4);
  std::memcpy(d + 12, &zero, 4);
  std::memcpy(d + 16, &leaves, 8);
}
void put_iteration_header(char* h, std::uint32_t iteration, std::uint64_t count) {
  std::memcpy(h, kIter, 4);
  std::memcpy(h + 4, &iteration, 4);
  std::memcpy(h + 8, &count, 8);
}

}  // namespace

struct MergeGraphWriter::Impl {
  io::PositionedFile file;
  std::uint64_t offset = 0;        // end of the data written
  std::uint64_t iteration_at = 0;  // header of the open iteration
  std::uint64_t count = 0;         // its merges so far
  explicit Impl(const std::filesystem::path& p) : file(p) {}
  Impl(const std::filesystem::path& p, std::uint64_t keep) : file(p, keep), offset(keep) {}
};

MergeGraphWriter::MergeGraphWriter(const std::filesystem::path& path, std::uint64_t leaves)
    : impl_(std::make_unique<Impl>(path)) {
  std::array<char, kHeader> h{};
  put_header(h.data(), leaves);
  impl_->file.write_at(h.data(), h.size(), 0);
  impl_->offset = kHeader;
}

MergeGraphWriter::MergeGraphWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MergeGraphWriter::MergeGraphWriter(MergeGraphWriter&&) noexcept = default;
MergeGraphWriter::~MergeGraphWriter() = default;

MergeGraphWriter MergeGraphWriter::resume(const std::filesystem::path& path, std::uint64_t bytes) {
  if (bytes < kHeader) throw input_error(path.string(), "a merge graph to continue holds its header at least");
  return MergeGraphWriter(std::make_unique<Impl>(path, bytes));
}

std::uint64_t MergeGraphWriter::bytes() const { return impl_->offset; }

void MergeGraphWriter::begin_iteration(std::uint32_t iteration) {
  std::array<char, kIterHeader> h{};
  put_iteration_header(h.data(), iteration, 0);  // the count comes at end_iteration
  impl_->file.write_at(h.data(), h.size(), impl_->offset);
  impl_->iteration_at = impl_->offset;
  impl_->offset += kIterHeader;
  impl_->count = 0;
}

void MergeGraphWriter::append(std::span<const Merge> merges) {
  impl_->file.write_at(merges.data(), merges.size_bytes(), impl_->offset);
  impl_->offset += merges.size_bytes();
  impl_->count += merges.size();
}

void MergeGraphWriter::end_iteration() {  // the count, now known, into the header
  impl_->file.write_at(&impl_->count, sizeof impl_->count, impl_->iteration_at + 8);
}

void MergeGraphWriter::close() { impl_->file.close(); }

struct MergeGraphReader::Impl {
  std::filesystem::path path;
  io::MappedFile map;
  std::uint64_t leaves = 0;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> table;  // offset of the merges, count
  std::vector<std::uint64_t> merges_before;                      // per iteration
};

MergeGraphReader::MergeGraphReader(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  const std::string file = path.string();
  try {
    impl_->map = io::MappedFile(path);
  } catch (const Error& e) {
    throw input_error(file, std::string("cannot read the merge graph: ") + e.what());
  }
  const char* d = static_cast<const char*>(impl_->map.data());
  const std::size_t size = impl_->map.size();
  if (size < kHeader || std::memcmp(d, kMagic, 8) != 0) throw input_error(file, "not a crust merge graph");
  std::uint32_t version = 0;
  std::memcpy(&version, d + 8, 4);
  if (version != kMergeGraphVersion) {
    throw input_error(file, "merge graph version " + std::to_string(version) + ", this crust reads version " +
                                std::to_string(kMergeGraphVersion));
  }
  std::memcpy(&impl_->leaves, d + 16, 8);
  std::uint64_t at = kHeader;
  while (at < size) {
    if (size - at < kIterHeader || std::memcmp(d + at, kIter, 4) != 0) {
      throw input_error(file, "bad iteration header at byte offset " + std::to_string(at));
    }
    std::uint64_t count = 0;
    std::memcpy(&count, d + at + 8, 8);
    if (count > (size - at - kIterHeader) / sizeof(Merge)) {
      throw input_error(file, "truncated: iteration " + std::to_string(impl_->table.size()) + " announces " +
                                  std::to_string(count) + " merges at byte offset " + std::to_string(at));
    }
    impl_->merges_before.push_back(impl_->table.empty() ? 0 : impl_->merges_before.back() + impl_->table.back().second);
    impl_->table.emplace_back(at + kIterHeader, count);
    at += kIterHeader + count * sizeof(Merge);
  }
}

std::optional<std::size_t> MergeGraphReader::iteration_of(std::uint64_t parent) const {
  if (parent < impl_->leaves) return std::nullopt;
  const std::uint64_t k = parent - impl_->leaves;
  const auto& before = impl_->merges_before;
  // The last iteration starting at or before k (empty iterations start where the next does).
  const auto it = std::upper_bound(before.begin(), before.end(), k);
  if (it == before.begin()) return std::nullopt;
  const auto i = static_cast<std::size_t>(it - before.begin()) - 1;
  if (k - before[i] >= impl_->table[i].second) return std::nullopt;  // beyond the last merge
  return i;
}

std::optional<Merge> MergeGraphReader::merge_of(std::uint64_t parent) const {
  const std::optional<std::size_t> iteration = iteration_of(parent);
  if (!iteration) return std::nullopt;
  const std::size_t i = *iteration;
  const std::uint64_t k = parent - impl_->leaves;
  const auto& before = impl_->merges_before;
  Merge m{};
  std::memcpy(&m, static_cast<const char*>(impl_->map.data()) + impl_->table[i].first + (k - before[i]) * sizeof(Merge),
              sizeof(Merge));
  if (m.parent != parent)
    throw input_error(impl_->path.string(), "merge of node " + std::to_string(parent) + " is out of order");
  return m;
}

MergeGraphReader::~MergeGraphReader() = default;
MergeGraphReader::MergeGraphReader(MergeGraphReader&&) noexcept = default;
MergeGraphReader& MergeGraphReader::operator=(MergeGraphReader&&) noexcept = default;

std::uint64_t MergeGraphReader::leaves() const { return impl_->leaves; }
std::size_t MergeGraphReader::iterations() const { return impl_->table.size(); }
std::uint64_t MergeGraphReader::merges(std::size_t i) const { return impl_->table.at(i).second; }

std::vector<Merge> MergeGraphReader::read(std::size_t i) const {
  const auto [offset, count] = impl_->table.at(i);
  std::vector<Merge> out(count);
  std::memcpy(out.data(), static_cast<const char*>(impl_->map.data()) + offset, count * sizeof(Merge));
  return out;
}

MergeGraphCheck check_merge_graph(const std::filesystem::path& merges, const std::filesystem::path& nodes) {
  MergeGraphCheck c;
  const MergeGraphReader graph(merges);
  c.leaves = graph.leaves();
  std::vector<bool> used;  // node was a child
  std::uint64_t next = c.leaves;
  const auto fail = [&](const std::string& what) {
    c.problem = what;
    return c;
  };
  for (std::size_t it = 0; it < graph.iterations(); ++it) {
    for (const Merge& m : graph.read(it)) {
      if (m.parent != next) {
        return fail("iteration " + std::to_string(it) + ": parent " + std::to_string(m.parent) + ", expected " +
                    std::to_string(next));
      }
      for (const std::uint64_t child : {m.a, m.b}) {
        if (child >= m.parent) return fail("node " + std::to_string(m.parent) + " has a later child " + std::to_string(child));
        if (used.size() <= child) used.resize(child + 1, false);
        if (used[child]) return fail("node " + std::to_string(child) + " is merged twice");
        used[child] = true;
      }
      ++next;
      ++c.merges;
    }
  }
  c.roots = next;
  for (std::uint64_t id = 0; id < next && id < used.size(); ++id) c.roots -= used[id] ? 1 : 0;
  if (!nodes.empty()) {
    const io::MappedFile map(nodes);
    if (map.size() < next * sizeof(GraphNode)) {
      return fail(nodes.string() + " holds " + std::to_string(map.size() / sizeof(GraphNode)) + " nodes of " +
                  std::to_string(next));
    }
    const auto* node = static_cast<const GraphNode*>(map.data());
    for (std::uint64_t id = 0; id < c.leaves; ++id) {
      if (node[id].weight != 1) return fail("leaf " + std::to_string(id) + " has weight " + std::to_string(node[id].weight));
    }
    std::uint64_t root_weight = 0;
    for (std::size_t it = 0; it < graph.iterations(); ++it) {
      for (const Merge& m : graph.read(it)) {
        if (node[m.parent].weight != node[m.a].weight + node[m.b].weight) {
          return fail("weight of node " + std::to_string(m.parent) + " is not the sum of its children's");
        }
      }
    }
    for (std::uint64_t id = 0; id < next; ++id) {
      if (id >= used.size() || !used[id]) root_weight += node[id].weight;
    }
    if (root_weight != c.leaves) {
      return fail("the roots' weights add up to " + std::to_string(root_weight) + ", not " + std::to_string(c.leaves));
    }
  }
  c.ok = true;
  return c;
}

struct SparseMergeGraph::Impl {
  std::filesystem::path path;
  io::MappedFile map;
  std::uint64_t leaves = 0;
  std::vector<std::uint64_t> merges_before, offset;  // per iteration: merges before it, byte offset of its merges
};

SparseMergeGraph::SparseMergeGraph(const std::filesystem::path& path, std::uint64_t leaves,
                                   const std::vector<std::uint64_t>& counts)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->leaves = leaves;
  std::uint64_t size = kHeader, before = 0;
  for (const std::uint64_t count : counts) {
    impl_->merges_before.push_back(before);
    impl_->offset.push_back(size + kIterHeader);
    size += kIterHeader + count * sizeof(Merge);
    before += count;
  }
  impl_->merges_before.push_back(before);
  impl_->map = io::MappedFile::writable(path, size);
  char* d = static_cast<char*>(impl_->map.data());
  put_header(d, leaves);
  for (std::size_t i = 0; i < counts.size(); ++i)
    put_iteration_header(d + impl_->offset[i] - kIterHeader, static_cast<std::uint32_t>(i), counts[i]);
}

SparseMergeGraph::~SparseMergeGraph() = default;

void SparseMergeGraph::set(const Merge& m) {
  const Impl& g = *impl_;
  const std::uint64_t k = m.parent - g.leaves;
  if (m.parent < g.leaves || k >= g.merges_before.back())
    throw input_error(g.path.string(), "merge of node " + std::to_string(m.parent) + " beyond the graph");
  const auto i = static_cast<std::size_t>(std::upper_bound(g.merges_before.begin(), g.merges_before.end(), k) -
                                          g.merges_before.begin()) - 1;
  std::memcpy(static_cast<char*>(g.map.data()) + g.offset[i] + (k - g.merges_before[i]) * sizeof(Merge), &m, sizeof m);
}

}  // namespace crust
