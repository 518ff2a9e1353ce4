// DiskGrid's queries: exact k nearest neighbours with the ring extension of Fig. 7.1, and
// radius search.
#include <algorithm>
#include <cmath>
#include <limits>
#include <array>
#include <utility>
#include <vector>

#include "grid/grid_layout.hpp"

namespace crust {

using grid::Layout;

namespace {

using Candidate = std::pair<double, std::size_t>;  // squared distance, record

/// The k best candidates so far, in increasing order: an insertion into a small array (no
/// allocation for k up to kInline), which beats a heap for the k of the passes (2 to 30).
class KBest {
 public:
  explicit KBest(std::size_t k) : k_(k) {
    if (k > kInline) big_.resize(k);
    data_ = k > kInline ? big_.data() : inline_.data();
  }
  bool full() const { return n_ == k_; }
  double worst() const { return data_[n_ - 1].first; }  // when full
  void offer(const Candidate& c) {
    if (n_ == k_) {
      if (!(c < data_[n_ - 1])) return;
      --n_;
    }
    std::size_t i = n_++;
    for (; i > 0 && c < data_[i - 1]; --i) data_[i] = data_[i - 1];
    data_[i] = c;
  }
  std::vector<std::size_t> indices() const {
    std::vector<std::size_t> out(n_);
    for (std::size_t i = 0; i < n_; ++i) out[i] = data_[i].second;
    return out;
  }

 private:
  static constexpr std::size_t kInline = 32;
  std::array<Candidate, kInline> inline_;
  std::vector<Candidate> big_;
  Candidate* data_ = nullptr;
  std::size_t k_, n_ = 0;
};

std::vector<std::size_t> sorted_indices(std::vector<Candidate> c) {
  std::sort(c.begin(), c.end());
  std::vector<std::size_t> out(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) out[i] = c[i].second;
  return out;
}

}  // namespace

// A query far from every point (an outlier 1e4 away, a sparse point beside a dense cluster)
// would visit rings of empty cells growing with the cube of its distance: past as many cells
// as there are records, every record is offered instead (bounded by the points, not by their
// spread; the same k nearest, ties by record as in the rings).
std::vector<std::size_t> DiskGrid::knn(const Vec3& q, std::size_t k) const {
  const Impl& g = *impl_;
  const Layout& l = g.layout;
  k = std::min(k, size());
  if (k == 0) return {};
  const Vec3 p = q - g.layout.origin;
  const std::array<std::int64_t, 3> c{l.raw(p.x, 0), l.raw(p.y, 1), l.raw(p.z, 2)};
  KBest best(k);
  // Squared distance from p to cell (i, j, m); border cells reach out to infinity, since
  // points beyond the grid are clamped into them.
  const auto cell_distance = [&](std::int64_t i, std::int64_t j, std::int64_t m) {
    const std::int64_t idx[3] = {i, j, m};
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double from = l.lo[a] + static_cast<double>(idx[a]) * l.cell;
      double gap = 0;
      if (idx[a] > 0 && p[a] < from) gap = from - p[a];
      if (idx[a] < l.dims[a] - 1 && p[a] > from + l.cell) gap = p[a] - from - l.cell;
      d2 += gap * gap;
    }
    return d2;
  };
  // Far from every point, past as many cells as there are records, every record instead (below).
  const std::uint64_t cell_budget = std::max<std::uint64_t>(4096, 2 * g.records.size());
  std::uint64_t cells_visited = 0;
  const auto visit = [&](std::int64_t i, std::int64_t j, std::int64_t m) {
    ++cells_visited;
    // A cell farther than the k-th candidate cannot improve the result (ties included).
    if (best.full() && cell_distance(i, j, m) > best.worst()) return;
    const auto cell = g.cell(static_cast<int>(i), static_cast<int>(j), static_cast<int>(m));
    const std::size_t base = static_cast<std::size_t>(cell.data() - g.records.data());
    for (std::size_t r = 0; r < cell.size(); ++r) {
      best.offer({squared_norm(cell[r].position() - q), base + r});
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
    if (best.full() && best.worst() < inner * inner) break;
    if (cells_visited > cell_budget) {
      KBest all(k);
      for (std::size_t r = 0; r < g.records.size(); ++r) all.offer({squared_norm(g.records[r].position() - q), r});
      return all.indices();
    }
  }
  return best.indices();
}

std::vector<std::size_t> DiskGrid::radius_search(const Vec3& q, double r) const {
  const Impl& g = *impl_;
  const Layout& l = g.layout;
  if (!(r >= 0) || size() == 0) return {};
  const Vec3 p = q - g.layout.origin;
  std::array<std::int64_t, 3> from{}, to{};
  for (int a = 0; a < 3; ++a) {
    from[a] = std::max<std::int64_t>(0, l.raw(p[a] - r, a));
    to[a] = std::min<std::int64_t>(l.dims[a] - 1, l.raw(p[a] + r, a));
  }
  std::vector<Candidate> found;
  double box_cells = 1;  // a radius of many cells: every record is cheaper than the empty cells
  for (int a = 0; a < 3; ++a) box_cells *= static_cast<double>(std::max<std::int64_t>(0, to[a] - from[a] + 1));
  if (box_cells > std::max(4096.0, 2.0 * static_cast<double>(g.records.size()))) {
    for (std::size_t e = 0; e < g.records.size(); ++e) {
      const double d2 = squared_norm(g.records[e].position() - q);
      if (d2 <= r * r) found.emplace_back(d2, e);
    }
    return sorted_indices(std::move(found));
  }
  for (std::int64_t i = from[0]; i <= to[0]; ++i) {
    for (std::int64_t j = from[1]; j <= to[1]; ++j) {
      for (std::int64_t m = from[2]; m <= to[2]; ++m) {
        const auto cell = g.cell(static_cast<int>(i), static_cast<int>(j), static_cast<int>(m));
        const std::size_t base = static_cast<std::size_t>(cell.data() - g.records.data());
        for (std::size_t e = 0; e < cell.size(); ++e) {
          const double d2 = squared_norm(cell[e].position() - q);
          if (d2 <= r * r) found.emplace_back(d2, base + e);
        }
      }
    }
  }
  return sorted_indices(std::move(found));
}

}  // namespace crust
