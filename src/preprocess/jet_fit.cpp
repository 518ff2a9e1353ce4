// The local 2-jet fit (jet_fit.hpp): PCA frame, least squares on 6 monomials.
#include "preprocess/jet_fit.hpp"

#include <cmath>
#include <vector>

#include <Eigen/Dense>

namespace crust::neighbourhood {

namespace {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3>;

struct Fit {
  double residual = 0;        // RMS, in the units of the points
  double plane_residual = 0;  // RMS of the best plane (the least-squares one through the frame)
  double offset = 0;          // the quadric's height over the point (the origin of `d`)
  Eigen::Vector3d normal;
  bool valid = false;
};

/// The quadric and the plane of the neighbourhood `d` (relative to the point), scaled by
/// `spacing` for the conditioning of the least squares.
Fit fit(const Points& d, double spacing) {
  Fit f;
  const Eigen::Index m = d.rows();
  const Eigen::RowVector3d centroid = d.colwise().mean();
  const Eigen::Matrix3d cov = (d.rowwise() - centroid).transpose() * (d.rowwise() - centroid);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(cov);  // eigenvalues ascend
  const Eigen::Matrix3d frame = pca.eigenvectors();               // columns: normal, t2, t1
  const Points local = (d * frame) / spacing;                     // unit spacing
  Eigen::Matrix<double, Eigen::Dynamic, 6> a(m, 6);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double u = local(i, 2), v = local(i, 1);
    a.row(i) << u * u, u * v, v * v, u, v, 1.0;
  }
  const Eigen::VectorXd w = local.col(0);
  const Eigen::Matrix<double, 6, 1> coef = a.colPivHouseholderQr().solve(w);
  if (!coef.allFinite()) return f;
  f.residual = std::sqrt((w - a * coef).squaredNorm() / static_cast<double>(m)) * spacing;
  // The plane through the centroid normal to the frame's w: w's spread about its mean.
  f.plane_residual = std::sqrt((w.array() - w.mean()).square().sum() / static_cast<double>(m)) * spacing;
  f.offset = coef(5) * spacing;
  f.normal = frame.col(0);
  f.valid = true;
  return f;
}

/// Record r's position and its neighbours (the first `count` of `nn`) relative to it, with
/// their mean distance; false when the distance is 0.
bool neighbourhood(const DiskGrid& grid, const Vec3& p, const std::vector<std::size_t>& nn, std::size_t count,
                   Points& d, double& spacing) {
  const auto m = static_cast<Eigen::Index>(count);
  d.resize(m, 3);
  spacing = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const Vec3 q = grid.position(grid.record(nn[static_cast<std::size_t>(i)])) - p;  // no cancellation
    d.row(i) << q.x, q.y, q.z;
    spacing += norm(q);
  }
  spacing /= static_cast<double>(m - 1);
  return spacing > 0;
}

JetFit jet_of(const Vec3& p, const Fit& f, double spacing) {
  JetFit j;
  j.projected = p;
  if (!f.valid) return j;
  j.residual = f.residual / spacing;
  j.spacing = spacing;
  j.projected = p + Vec3{f.normal.x(), f.normal.y(), f.normal.z()} * f.offset;
  j.valid = true;
  return j;
}

}  // namespace

JetFit fit_jet(const DiskGrid& grid, std::size_t r, std::size_t k) {
  const Vec3 p = grid.position(grid.record(r));
  const std::vector<std::size_t> nn = grid.knn(p, k + 1);  // includes r
  Points d;
  double spacing = 0;
  if (nn.size() < 10 || !neighbourhood(grid, p, nn, nn.size(), d, spacing)) return jet_of(p, Fit{}, 1);
  return jet_of(p, fit(d, spacing), spacing);
}

NoiseProbe probe_noise(const DiskGrid& grid, std::size_t r, std::size_t k) {
  NoiseProbe probe;
  const Vec3 p = grid.position(grid.record(r));
  const std::vector<std::size_t> nn = grid.knn(p, 2 * k + 1);  // includes r, nearest first
  probe.fit.projected = p;
  const std::size_t near = std::min(nn.size(), k + 1);
  Points d;
  double spacing = 0;
  if (near < 10 || !neighbourhood(grid, p, nn, near, d, spacing)) return probe;
  const Fit small = fit(d, spacing);
  probe.fit = jet_of(p, small, spacing);
  double wide_spacing = 0;
  if (!small.valid || nn.size() < 2 * k + 1 || !neighbourhood(grid, p, nn, nn.size(), d, wide_spacing)) return probe;
  const Fit wide = fit(d, wide_spacing);
  // Below 1e-9 of the spacing a plane fits: the ratios would be those of rounding.
  if (!wide.valid || !(small.plane_residual > 1e-9 * spacing) || !(small.residual > 1e-12 * spacing)) return probe;
  probe.plane_ratio = small.residual / small.plane_residual;
  probe.scale_ratio = wide.residual / small.residual;
  probe.valid = true;
  return probe;
}

double noise_plane_ratio(std::size_t k) {
  const double m = static_cast<double>(k + 1);
  return std::sqrt((m - 6) / (m - 3));
}

double noise_scale_ratio(std::size_t k) {
  const double m = static_cast<double>(k + 1), wide = static_cast<double>(2 * k + 1);
  return std::sqrt((wide - 6) / wide * m / (m - 6));
}

}  // namespace crust::neighbourhood
