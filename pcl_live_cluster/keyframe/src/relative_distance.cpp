#include <pcl_live_cluster/keyframe/relative_distance.h>

namespace pcl {
namespace live_cluster {
Eigen::MatrixXf
relativeSquaredDistanceMatrix (const Eigen::Matrix3Xf& points, const Eigen::Vector3f& c)
{
  Eigen::MatrixXf d (points.cols(), points.cols());
  relativeSquaredDistanceMatrix (points, c, d);
  return d;
}

void
relativeSquaredDistanceMatrix (const Eigen::Matrix3Xf& points,
                               const Eigen::Vector3f& c,
                               Eigen::Ref<Eigen::MatrixXf> d)
{
  const Eigen::Index n = points.cols();
  // Structure of arrays, so that the loop over i vectorises. The differences
  // are taken directly: |xi|^2 + |xj|^2 - 2 xi.xj loses precision far away.
  const Eigen::VectorXf x = points.row (0).transpose(), y = points.row (1).transpose(),
                        z = points.row (2).transpose();
  const Eigen::VectorXf r2 = (points.colwise() - c).colwise().squaredNorm().transpose();
  d.diagonal().setZero();
  for (Eigen::Index j = 0; j < n; ++j) {
    const float xj = x[j], yj = y[j], zj = z[j], rj = r2[j];
    float* __restrict out = d.col (j).data();
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const float dx = x[i] - xj, dy = y[i] - yj, dz = z[i] - zj;
      const float den = std::max (r2[i], rj);
      out[i] = den > 0.0f ? (dx * dx + dy * dy + dz * dz) / den : 0.0f;
    }
  }
  d.triangularView<Eigen::StrictlyUpper>() = d.transpose();
}
} // namespace live_cluster
} // namespace pcl
