/*
 * pcl_live_cluster - implementation of DepthEdgeTerm.
 */
#pragma once

#include <pcl_live_cluster/depth_edge_term.h>

#include <pcl/common/point_tests.h>
#include <pcl/common/time.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl
{
namespace live_cluster
{
template <typename PointT> bool
DepthEdgeTerm<PointT>::computeDepth (const PointCloud& cloud)
{
  if (cloud.height <= 1 || cloud.width * cloud.height != cloud.size ())
  {
    PCL_ERROR ("[pcl::live_cluster::DepthEdgeTerm::apply] The cloud is not organized: no depth image!\n");
    return false;
  }
  width_ = static_cast<int> (cloud.width);
  height_ = static_cast<int> (cloud.height);
  // Depth along the optical axis: the third row of world-to-camera.
  const Eigen::Vector3f axis = cloud.sensor_orientation_.toRotationMatrix ().col (2);
  const Eigen::Vector3f centre = cloud.sensor_origin_.template head<3> ();
  const float offset = axis.dot (centre);
  depth_.resize (cloud.size ());
  for (std::size_t i = 0; i < cloud.size (); ++i)
  {
    const PointT& p = cloud[i];
    const float z = pcl::isXYZFinite (p) ? axis.dot (p.getVector3fMap ()) - offset : 0.0f;
    depth_[i] = z > 0.0f ? z : std::numeric_limits<float>::quiet_NaN ();
  }
  return true;
}

template <typename PointT> bool
DepthEdgeTerm<PointT>::cutsSegment (int ua, int va, float za, int ub, int vb, float zb) const
{
  const float du = static_cast<float> (ub - ua), dv = static_cast<float> (vb - va);
  const float length = std::max (std::abs (du), std::abs (dv));
  if (length < 2.0f)
    return false; // neighbouring pixels: nothing between them
  const int intervals = std::min (std::max (static_cast<int> (std::ceil (length / sample_step_)), 2), max_samples_);
  const float inv_a = 1.0f / za, inv_b = 1.0f / zb;
  const bool along_u = std::abs (du) >= std::abs (dv);
  const float inv_du = along_u ? 1.0f / du : 0.0f, inv_dv = along_u ? 0.0f : 1.0f / dv;
  const float jump_margin = jump_chord_tolerance_;
  int invalid = 0;
  float previous = za, previous_inv_chord = inv_a;
  for (int k = 1; k < intervals; ++k)
  {
    const float t = static_cast<float> (k) / static_cast<float> (intervals);
    const int u = static_cast<int> (std::lround (static_cast<float> (ua) + t * du));
    const int v = static_cast<int> (std::lround (static_cast<float> (va) + t * dv));
    const float z = depth_[static_cast<std::size_t> (v) * width_ + u];
    if (!std::isfinite (z))
    {
      if (++invalid > max_invalid_samples_)
        return true;
      continue;
    }
    // The chord's depth at this pixel (1/z is linear along a projected line),
    // with t taken from the rounded pixel so that the comparison is exact.
    const float tu = along_u ? static_cast<float> (u - ua) * inv_du : static_cast<float> (v - va) * inv_dv;
    const float inv_chord = inv_a + tu * (inv_b - inv_a);
    if (z * inv_chord > 1.0f + fold_tolerance_) // z - chord > tolerance x chord, without a division
      return true;
    // A jump whose far side lies (even slightly) behind the chord: the segment
    // leaves the features' surface. A jump whose far side stays on the chord
    // is an occluder in front of one object, which must not split it.
    if (depth_jump_ratio_ > 0.0f && std::abs (z - previous) > depth_jump_ratio_ * std::min (z, previous) &&
        (z > previous ? z * inv_chord : previous * previous_inv_chord) > 1.0f + jump_margin)
      return true;
    previous = z;
    previous_inv_chord = inv_chord;
  }
  // The last step, to b (which lies on the chord).
  return depth_jump_ratio_ > 0.0f && std::abs (zb - previous) > depth_jump_ratio_ * std::min (zb, previous) &&
         (zb > previous ? 1.0f : previous * previous_inv_chord) > 1.0f + jump_margin;
}

template <typename PointT> void
DepthEdgeTerm<PointT>::apply (const PointCloud& cloud, const pcl::Indices& features,
                              Eigen::Ref<Eigen::MatrixXf> distance)
{
  stats_ = DepthEdgeStatistics ();
  pcl::StopWatch sw;
  const auto n = static_cast<Eigen::Index> (features.size ());
  if (distance.rows () != n || distance.cols () != n)
  {
    PCL_ERROR ("[pcl::live_cluster::DepthEdgeTerm::apply] %zu features for a %ld x %ld distance matrix!\n",
               features.size (), static_cast<long> (distance.rows ()), static_cast<long> (distance.cols ()));
    return;
  }
  if (!(sample_step_ > 0.0f) || max_samples_ < 2 || !(fold_tolerance_ >= 0.0f) || !(penalty_ >= 0.0f) ||
      !std::isfinite (penalty_))
  {
    PCL_ERROR ("[pcl::live_cluster::DepthEdgeTerm::apply] Invalid parameters (step %g, samples %d, fold %g, "
               "penalty %g)!\n", sample_step_, max_samples_, fold_tolerance_, penalty_);
    return;
  }
  if (!computeDepth (cloud))
    return;
  std::vector<int> us (features.size ()), vs (features.size ());
  std::vector<float> zs (features.size ());
  for (std::size_t i = 0; i < features.size (); ++i)
  {
    us[i] = static_cast<int> (features[i]) % width_;
    vs[i] = static_cast<int> (features[i]) / width_;
    zs[i] = depth_[static_cast<std::size_t> (features[i])];
  }
  const float max_sq = max_pixel_distance_ > 0.0f ? max_pixel_distance_ * max_pixel_distance_
                                                  : std::numeric_limits<float>::infinity ();
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j)
    {
      ++stats_.pairs;
      if (!std::isfinite (zs[i]) || !std::isfinite (zs[j]))
        continue; // a feature behind the camera: nothing to test against
      const float du = static_cast<float> (us[j] - us[i]), dv = static_cast<float> (vs[j] - vs[i]);
      if (du * du + dv * dv > max_sq)
        continue;
      ++stats_.sampled;
      if (cutsSegment (us[i], vs[i], zs[i], us[j], vs[j], zs[j]))
      {
        ++stats_.cut;
        distance (i, j) += penalty_;
        distance (j, i) += penalty_;
      }
    }
  stats_.ms = sw.getTime ();
}

template <typename PointT> bool
DepthEdgeTerm<PointT>::separates (const PointCloud& cloud, pcl::index_t a, pcl::index_t b)
{
  if (!computeDepth (cloud))
    return false;
  if (a < 0 || b < 0 || static_cast<std::size_t> (a) >= cloud.size () || static_cast<std::size_t> (b) >= cloud.size ())
  {
    PCL_ERROR ("[pcl::live_cluster::DepthEdgeTerm::separates] Index outside the cloud!\n");
    return false;
  }
  const float za = depth_[static_cast<std::size_t> (a)], zb = depth_[static_cast<std::size_t> (b)];
  if (!std::isfinite (za) || !std::isfinite (zb))
    return false;
  return cutsSegment (static_cast<int> (a) % width_, static_cast<int> (a) / width_, za,
                      static_cast<int> (b) % width_, static_cast<int> (b) / width_, zb);
}
} // namespace live_cluster
} // namespace pcl

#define PCL_INSTANTIATE_DepthEdgeTerm(T) template class pcl::live_cluster::DepthEdgeTerm<T>;
