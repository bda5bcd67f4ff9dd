/*
 * pcl_live_cluster - pinhole camera intrinsics shared by the keyframe model
 * and the RGB-D front end.
 */
#pragma once

#include <cmath>

namespace pcl {
namespace live_cluster {
/** \brief Pinhole intrinsics in pixels: u = fx * X / Z + cx, v = fy * Y / Z + cy,
 * camera frame X right, Y down, Z forward (OpenCV's convention). */
struct PinholeIntrinsics {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;

  /** \brief True when the focal lengths are positive and all values finite. */
  bool
  valid () const
  {
    return fx > 0.0 && fy > 0.0 && std::isfinite (fx) && std::isfinite (fy) &&
           std::isfinite (cx) && std::isfinite (cy);
  }
};
} // namespace live_cluster
} // namespace pcl
