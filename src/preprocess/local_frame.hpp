// Internal: the principal axes of a point's neighbourhood (eq. 17's covariance), shared by
// normal denoising (the plane) and the outlier rule (surface or volume).
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "crust/grid/disk_grid.hpp"

namespace crust::neighbourhood {

struct LocalFrame {
  Vec3 centroid;                 // of the neighbourhood, relative to the point
  Eigen::Vector3d eigenvalues;   // of the scatter about the centroid, ascending
  Eigen::Matrix3d eigenvectors;  // columns, in the same order: column 0 is the normal
};

/// The frame of records `nn` around the absolute point p (coordinates relative to p: no
/// cancellation far from the origin).
LocalFrame local_frame(const DiskGrid& g, const Vec3& p, const std::vector<std::size_t>& nn);

}  // namespace crust::neighbourhood
