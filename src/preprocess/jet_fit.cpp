// The local 2-jet fit (jet_fit.hpp): PCA frame, least squares on 6 monomials.
#include "preprocess/jet_fit.hpp"

#include <cmath>
#include <vector>

#include <Eigen/Dense>

namespace crust::neighbourhood {

JetFit fit_jet(const DiskGrid& grid, std::size_t r, std::size_t k) {
  JetFit fit;
  const Vec3 p = grid.position(grid.record(r));
  fit.projected = p;
  const std::vector<std::size_t> nn = grid.knn(p, k + 1);  // includes r
  if (nn.size() < 10) return fit;
  const auto m = static_cast<Eigen::Index>(nn.size());
  Eigen::Matrix<double, Eigen::Dynamic, 3> d(m, 3);  // neighbours relative to p: no cancellation
  double spacing = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const Vec3 q = grid.position(grid.record(nn[static_cast<std::size_t>(i)])) - p;
    d.row(i) << q.x, q.y, q.z;
    spacing += norm(q);
  }
  spacing /= static_cast<double>(m - 1);
  if (!(spacing > 0)) return fit;
  const Eigen::RowVector3d centroid = d.colwise().mean();
  const Eigen::Matrix3d cov = (d.rowwise() - centroid).transpose() * (d.rowwise() - centroid);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(cov);  // eigenvalues ascend
  const Eigen::Matrix3d frame = pca.eigenvectors();               // columns: normal, t2, t1
  const Eigen::Matrix<double, Eigen::Dynamic, 3> local = (d * frame) / spacing;  // unit spacing
  Eigen::Matrix<double, Eigen::Dynamic, 6> a(m, 6);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double u = local(i, 2), v = local(i, 1);
    a.row(i) << u * u, u * v, v * v, u, v, 1.0;
  }
  const Eigen::VectorXd w = local.col(0);
  const Eigen::Matrix<double, 6, 1> coef = a.colPivHouseholderQr().solve(w);
  if (!coef.allFinite()) return fit;
  const Eigen::VectorXd residual = w - a * coef;
  fit.residual = std::sqrt(residual.squaredNorm() / static_cast<double>(m));
  fit.spacing = spacing;
  const Eigen::Vector3d normal = frame.col(0);
  const double offset = coef(5) * spacing;  // the quadric's height over the point
  fit.projected = p + Vec3{normal.x(), normal.y(), normal.z()} * offset;
  fit.valid = true;
  return fit;
}

}  // namespace crust::neighbourhood
