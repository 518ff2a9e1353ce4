#include "crust/disk_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <string>
#include <unordered_set>
#include <utility>

#include "crust/atomic_file.hpp"
#include "crust/error.hpp"
#include "crust/morton.hpp"
#include "grid/cell_directory.hpp"
#include "grid/mapped_file.hpp"

namespace crust {

namespace {

namespace fs = std::filesystem;
using grid::CellRange;
using grid::MappedFile;

constexpr int kMaxDim = 1 << 21;  // Morton codes interleave 21 bits per axis

std::uint32_t compact(std::uint64_t v) {  // inverse of morton_code's spread
  v &= 0x1249249249249249ULL;
  v = (v | v >> 2) & 0x10c30c30c30c30c3ULL;
  v = (v | v >> 4) & 0x100f00f00f00f00fULL;
  v = (v | v >> 8) & 0x1f0000ff0000ffULL;
  v = (v | v >> 16) & 0x1f00000000ffffULL;
  v = (v | v >> 32) & 0x1fffffULL;
  return static_cast<std::uint32_t>(v);
}

/// Cell geometry shared by the build and the queries (all in origin-relative doubles).
struct Layout {
  Vec3 lo;  // corner of cell (0, 0, 0) relative to the origin
  double cell = 1;
  std::array<int, 3> dims{1, 1, 1};

  std::int64_t raw(double v, int axis) const {
    return static_cast<std::int64_t>(std::floor((v - lo[axis]) / cell));
  }
  int clamped(double v, int axis) const {
    return static_cast<int>(std::clamp<std::int64_t>(raw(v, axis), 0, dims[axis] - 1));
  }
  std::array<int, 3> of(const Vec3& rel) const {
    return {clamped(rel.x, 0), clamped(rel.y, 1), clamped(rel.z, 2)};
  }
};

Layout make_layout(const Bounds& b, const Vec3& origin, double cell) {
  Layout l;
  l.lo = b.min - origin;
  const Vec3 size = b.max - b.min;
  const double extent = std::fmax(size.x, std::fmax(size.y, size.z));
  l.cell = extent > 0 ? std::fmax(cell, extent / (kMaxDim - 2)) : 1.0;
  for (int a = 0; a < 3; ++a) {
    l.dims[a] = static_cast<int>(std::min<double>(std::floor(size[a] / l.cell) + 1, kMaxDim));
  }
  return l;
}

Vec3 relative(const Vec3& p, const Vec3& origin) {
  const Vec3 d = p - origin;  // rounded to float as stored, so cells match the records
  return {static_cast<float>(d.x), static_cast<float>(d.y), static_cast<float>(d.z)};
}

std::uint64_t code_of(const Layout& l, const Vec3& rel) {
  const auto c = l.of(rel);
  return morton_code(static_cast<std::uint32_t>(c[0]), static_cast<std::uint32_t>(c[1]),
                     static_cast<std::uint32_t>(c[2]));
}

double choose_cell_size(const PointCloud& cloud, const Bounds& b, const Vec3& origin,
                        const GridParams& params) {
  const Vec3 size = b.max - b.min;
  const double extent = std::fmax(size.x, std::fmax(size.y, size.z));
  const double n = static_cast<double>(cloud.positions.size());
  if (!(extent > 0)) return 1.0;
  if (params.points_per_cell == 0) {
    const double d = params.density > 0 ? params.density : GridParams{}.density;
    return extent / (std::cbrt(n) / d);
  }
  // Target occupancy: adjust the cell size from the measured mean of non-empty cells.
  const double target = static_cast<double>(params.points_per_cell);
  double cell = extent / std::cbrt(std::fmax(n / target, 1.0));
  for (int pass = 0; pass < 6; ++pass) {
    const Layout l = make_layout(b, origin, cell);
    std::unordered_set<std::uint64_t> occupied;
    for (const Vec3& p : cloud.positions) occupied.insert(code_of(l, relative(p, origin)));
    const double mean = n / static_cast<double>(occupied.size());
    if (std::fabs(mean / target - 1) < 0.15) break;
    cell = l.cell * std::cbrt(target / mean);
  }
  return cell;
}

void check_workdir(const fs::path& workdir) {
  std::error_code ec;
  if (!fs::is_directory(workdir, ec)) {
    throw resource_error(workdir.string() + ": the grid's work directory does not exist");
  }
}

}  // namespace

struct DiskGrid::Impl {
  Vec3 origin;
  Layout layout;
  fs::path point_file;
  MappedFile map;
  std::span<const GridRecord> records;
  grid::CellDirectory directory;

  Vec3 rel(const GridRecord& r) const { return {r.x, r.y, r.z}; }
  std::span<const GridRecord> cell(int i, int j, int k) const {
    const CellRange c = directory.find(i, j, k);
    return records.subspan(c.first, c.count);
  }
};

DiskGrid::DiskGrid(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DiskGrid::DiskGrid(DiskGrid&&) noexcept = default;
DiskGrid& DiskGrid::operator=(DiskGrid&&) noexcept = default;
DiskGrid::~DiskGrid() = default;

DiskGrid DiskGrid::build(const PointCloud& cloud, const fs::path& workdir,
                         const GridParams& params) {
  check_workdir(workdir);
  auto impl = std::make_unique<Impl>();
  // Pass 1: count and bounding box.
  Bounds bounds;
  for (const Vec3& p : cloud.positions) bounds.extend(p);
  const std::size_t n = cloud.positions.size();
  if (n == 0) bounds = Bounds{{0, 0, 0}, {0, 0, 0}};
  impl->origin = bounds.centre();
  impl->layout = make_layout(bounds, impl->origin,
                             choose_cell_size(cloud, bounds, impl->origin, params));
  const Layout& layout = impl->layout;

  // Pass 2: counting sort into cells ordered by the Morton code of their coordinates.
  std::vector<std::uint64_t> slot(n);  // first the point's cell code, then its record slot
  for (std::size_t i = 0; i < n; ++i) slot[i] = code_of(layout, relative(cloud.positions[i], impl->origin));
  std::vector<std::uint64_t> codes = slot;
  std::sort(codes.begin(), codes.end());
  codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
  std::vector<std::uint64_t> next(codes.size() + 1, 0);
  for (std::uint64_t& s : slot) {
    s = static_cast<std::uint64_t>(std::lower_bound(codes.begin(), codes.end(), s) - codes.begin());
    ++next[s + 1];
  }
  for (std::size_t c = 0; c < codes.size(); ++c) {
    next[c + 1] += next[c];
    impl->directory.insert(static_cast<int>(compact(codes[c])), static_cast<int>(compact(codes[c] >> 1)),
                           static_cast<int>(compact(codes[c] >> 2)),
                           CellRange{next[c], next[c + 1] - next[c]});
  }

  impl->point_file = workdir / "points.bin";
  try {
    AtomicOutput output(impl->point_file);
    {
      MappedFile out(output.temp_path(), MappedFile::Mode::create, n * sizeof(GridRecord));
      auto* records = static_cast<GridRecord*>(out.data());
      for (std::size_t i = 0; i < n; ++i) {
        const Vec3 r = relative(cloud.positions[i], impl->origin);
        const std::uint64_t index = i;
        records[next[slot[i]]++] = GridRecord{static_cast<float>(r.x), static_cast<float>(r.y),
                                              static_cast<float>(r.z), index};
      }
      out.close();
    }
    output.commit();
    impl->map = MappedFile(impl->point_file, MappedFile::Mode::read);
    impl->map.advise(MappedFile::Advice::random);
    impl->records = {static_cast<const GridRecord*>(impl->map.data()), n};
    impl->directory.save(workdir / "cells.vdb");
  } catch (const Error& e) {
    throw resource_error(workdir.string() + ": cannot write the grid (" + e.what() + ")");
  }
  return DiskGrid(std::move(impl));
}

std::size_t DiskGrid::size() const { return impl_->records.size(); }
double DiskGrid::cell_size() const { return impl_->layout.cell; }
Vec3 DiskGrid::origin() const { return impl_->origin; }
Vec3 DiskGrid::min_corner() const { return impl_->origin + impl_->layout.lo; }
std::array<int, 3> DiskGrid::dims() const { return impl_->layout.dims; }
std::size_t DiskGrid::cell_count() const { return impl_->directory.cell_count(); }
std::span<const GridRecord> DiskGrid::records() const { return impl_->records; }
const GridRecord& DiskGrid::record(std::size_t i) const { return impl_->records[i]; }
const fs::path& DiskGrid::point_file() const { return impl_->point_file; }
Vec3 DiskGrid::position(const GridRecord& r) const { return impl_->origin + impl_->rel(r); }

std::span<const GridRecord> DiskGrid::cell(int i, int j, int k) const {
  const auto& d = impl_->layout.dims;
  if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2]) return {};
  return impl_->cell(i, j, k);
}

namespace {

using Candidate = std::pair<double, std::size_t>;  // squared distance, record

std::vector<std::size_t> sorted_indices(std::vector<Candidate> c) {
  std::sort(c.begin(), c.end());
  std::vector<std::size_t> out(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) out[i] = c[i].second;
  return out;
}

}  // namespace

std::vector<std::size_t> DiskGrid::knn(const Vec3& q, std::size_t k) const {
  const Impl& g = *impl_;
  const Layout& l = g.layout;
  k = std::min(k, size());
  if (k == 0) return {};
  const Vec3 p = q - g.origin;
  const std::array<std::int64_t, 3> c{l.raw(p.x, 0), l.raw(p.y, 1), l.raw(p.z, 2)};
  std::priority_queue<Candidate> heap;  // the k best so far, worst on top
  const auto visit = [&](std::int64_t i, std::int64_t j, std::int64_t m) {
    const auto cell = g.cell(static_cast<int>(i), static_cast<int>(j), static_cast<int>(m));
    const std::size_t base = static_cast<std::size_t>(cell.data() - g.records.data());
    for (std::size_t r = 0; r < cell.size(); ++r) {
      const Candidate cand{squared_norm(g.rel(cell[r]) - p), base + r};
      if (heap.size() < k) {
        heap.push(cand);
      } else if (cand < heap.top()) {
        heap.pop();
        heap.push(cand);
      }
    }
  };
  const auto lo = [&](int a, std::int64_t r) { return std::max<std::int64_t>(0, c[a] - r); };
  const auto hi = [&](int a, std::int64_t r) {
    return std::min<std::int64_t>(l.dims[a] - 1, c[a] + r);
  };
  // Rings before `start` lie wholly outside the grid.
  std::int64_t start = 0;
  for (int a = 0; a < 3; ++a) start = std::max({start, -c[a], c[a] - (l.dims[a] - 1)});
  for (std::int64_t R = start;; ++R) {
    for (std::int64_t i = lo(0, R); i <= hi(0, R); ++i) {
      for (std::int64_t j = lo(1, R); j <= hi(1, R); ++j) {
        if (std::abs(i - c[0]) == R || std::abs(j - c[1]) == R) {
          for (std::int64_t m = lo(2, R); m <= hi(2, R); ++m) visit(i, j, m);
        } else {
          if (c[2] - R >= 0 && c[2] - R < l.dims[2]) visit(i, j, c[2] - R);
          if (R > 0 && c[2] + R >= 0 && c[2] + R < l.dims[2]) visit(i, j, c[2] + R);
        }
      }
    }
    // Fig. 7.1's extension: unvisited cells lie outside the block of rings 0..R; stop once
    // the k-th candidate is closer than that block's nearest face (faces past the grid's
    // end do not count, nothing lies beyond them).
    bool covered = true;
    double inner = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (c[a] - R > 0) {
        inner = std::fmin(inner, p[a] - (l.lo[a] + static_cast<double>(c[a] - R) * l.cell));
        covered = false;
      }
      if (c[a] + R < l.dims[a] - 1) {
        inner = std::fmin(inner, l.lo[a] + static_cast<double>(c[a] + R + 1) * l.cell - p[a]);
        covered = false;
      }
    }
    if (covered) break;
    if (heap.size() == k && heap.top().first < inner * inner) break;
  }
  std::vector<Candidate> best;
  best.reserve(heap.size());
  for (; !heap.empty(); heap.pop()) best.push_back(heap.top());
  return sorted_indices(std::move(best));
}

std::vector<std::size_t> DiskGrid::radius_search(const Vec3& q, double r) const {
  const Impl& g = *impl_;
  const Layout& l = g.layout;
  if (!(r >= 0) || size() == 0) return {};
  const Vec3 p = q - g.origin;
  std::array<std::int64_t, 3> from{}, to{};
  for (int a = 0; a < 3; ++a) {
    from[a] = std::max<std::int64_t>(0, l.raw(p[a] - r, a));
    to[a] = std::min<std::int64_t>(l.dims[a] - 1, l.raw(p[a] + r, a));
  }
  std::vector<Candidate> found;
  for (std::int64_t i = from[0]; i <= to[0]; ++i) {
    for (std::int64_t j = from[1]; j <= to[1]; ++j) {
      for (std::int64_t m = from[2]; m <= to[2]; ++m) {
        const auto cell = g.cell(static_cast<int>(i), static_cast<int>(j), static_cast<int>(m));
        const std::size_t base = static_cast<std::size_t>(cell.data() - g.records.data());
        for (std::size_t e = 0; e < cell.size(); ++e) {
          const double d2 = squared_norm(g.rel(cell[e]) - p);
          if (d2 <= r * r) found.emplace_back(d2, base + e);
        }
      }
    }
  }
  return sorted_indices(std::move(found));
}

}  // namespace crust
