/*
 * pcl_live_cluster - the depth-normalised 3D distance of Angeli & Davison,
 * BMVC 2010, Eq. 1.
 */
#pragma once

#include <Eigen/Core>

#include <algorithm>

namespace pcl {
namespace live_cluster {
/** \brief Eq. 1 of the paper: dGeom(i, j)^2 = ||xi - xj||^2 / max(||xi - c||^2, ||xj -
 * c||^2), with c the camera centre. Near the camera the ratio grows quickly with the
 * gap between the features, far from it the denominator keeps it small, so
 * the nearby scene is cut into finer clusters than the background.
 * Two points both at the camera centre coincide, and get 0.
 */
inline float
relativeSquaredDistance (const Eigen::Vector3f& xi,
                         const Eigen::Vector3f& xj,
                         const Eigen::Vector3f& c)
{
  const float den = std::max ((xi - c).squaredNorm(), (xj - c).squaredNorm());
  return den > 0.0f ? (xi - xj).squaredNorm() / den : 0.0f;
}

/** \brief Symmetric matrix of Eq. 1's dGeom^2 between all columns of \a points
 * (3 x n, world frame) seen from camera centre \a c; zero diagonal; into
 * \a out (n x n, storage owned by the caller so that it can be reused).
 */
void
relativeSquaredDistanceMatrix (const Eigen::Matrix3Xf& points,
                               const Eigen::Vector3f& c,
                               Eigen::Ref<Eigen::MatrixXf> out);

/** \brief As above, into a new matrix. */
Eigen::MatrixXf
relativeSquaredDistanceMatrix (const Eigen::Matrix3Xf& points,
                               const Eigen::Vector3f& c);

} // namespace live_cluster
} // namespace pcl
