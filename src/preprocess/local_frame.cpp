// Neighbourhood principal axes (local_frame.hpp), Eigen's 3x3 self-adjoint solver.
#include "preprocess/local_frame.hpp"

#include <Eigen/Eigenvalues>

namespace crust::neighbourhood {

LocalFrame local_frame(const DiskGrid& g, const Vec3& p, const std::vector<std::size_t>& nn) {
  LocalFrame f;
  f.centroid = {0, 0, 0};
  for (const std::size_t s : nn) f.centroid += g.position(g.record(s)) - p;
  if (!nn.empty()) f.centroid = f.centroid / static_cast<double>(nn.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const std::size_t s : nn) {
    const Vec3 d = g.position(g.record(s)) - p - f.centroid;
    const Eigen::Vector3d e(d.x, d.y, d.z);
    scatter += e * e.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  f.eigenvalues = solver.eigenvalues();
  f.eigenvectors = solver.eigenvectors();
  return f;
}

}  // namespace crust::neighbourhood
