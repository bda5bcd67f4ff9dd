#include <pcl_live_cluster/relative_distance.h>

namespace pcl
{
namespace live_cluster
{
Eigen::MatrixXf
relativeSquaredDistanceMatrix (const Eigen::Matrix3Xf& points, const Eigen::Vector3f& c)
{
  const Eigen::Index n = points.cols ();
  const Eigen::VectorXf r2 = (points.colwise () - c).colwise ().squaredNorm ().transpose ();
  // ||xi - xj||^2 = |xi|^2 + |xj|^2 - 2 xi.xj loses precision for distant
  // clouds; compute the differences directly (n <= a few thousand).
  Eigen::MatrixXf d = Eigen::MatrixXf::Zero (n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 1; i < n; ++i)
    {
      const float den = std::max (r2[i], r2[j]);
      const float v = den > 0.0f ? (points.col (i) - points.col (j)).squaredNorm () / den : 0.0f;
      d (i, j) = v;
      d (j, i) = v;
    }
  return d;
}
} // namespace live_cluster
} // namespace pcl
