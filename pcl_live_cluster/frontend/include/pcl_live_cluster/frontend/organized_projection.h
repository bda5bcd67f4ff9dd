/*
 * pcl_live_cluster - an unorganized cloud of one camera view (an RGB-D frame
 * stored with its NaN points removed) put back into the organized grid of its
 * pinhole camera, so that the stages that need the image and the surface
 * between features (feature detection, dense mode, LCCP) can run on it.
 */
#pragma once

#include <pcl/common/point_tests.h>
#include <pcl/point_cloud.h>

#include <Eigen/Geometry>

#include <pcl_live_cluster/keyframe/pinhole_intrinsics.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Projects every finite point of \a cloud with the camera of its
 * viewpoint (sensor_origin_ / sensor_orientation_ = camera-to-world, the
 * keyframe convention) and \a K into a \a width x \a height grid; where
 * several points fall on one pixel the nearest wins (a z-buffer), pixels no
 * point reaches are NaN. Points, colours and labels are copied, not moved:
 * the organized cloud holds the input's own coordinates, with its viewpoint.
 * \return the number of points placed, or -1 (with \a error) when K or the
 * size is invalid or no point lands in the grid. */
template <typename PointT>
long
reprojectToOrganized (const pcl::PointCloud<PointT>& cloud,
                      const PinholeIntrinsics& K,
                      int width,
                      int height,
                      pcl::PointCloud<PointT>& organized,
                      std::string* error = nullptr)
{
  if (!K.valid() || width < 2 || height < 2 ||
      static_cast<long> (width) * height > (1L << 26)) {
    if (error)
      *error = "invalid intrinsics or grid size for the re-projection";
    return -1;
  }
  const Eigen::Isometry3f camera_to_world =
      Eigen::Translation3f (cloud.sensor_origin_.template head<3>()) *
      cloud.sensor_orientation_.normalized();
  const Eigen::Isometry3f world_to_camera = camera_to_world.inverse();
  std::vector<float> nearest (static_cast<std::size_t> (width) * height,
                              std::numeric_limits<float>::infinity());
  std::vector<long> source (nearest.size(), -1);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!pcl::isXYZFinite (cloud[i]))
      continue;
    const Eigen::Vector3f p = world_to_camera * cloud[i].getVector3fMap();
    if (!(p.z() > 0.0f))
      continue;
    const long u = std::lround (K.fx * p.x() / p.z() + K.cx),
               v = std::lround (K.fy * p.y() / p.z() + K.cy);
    if (u < 0 || v < 0 || u >= width || v >= height)
      continue;
    const std::size_t k =
        static_cast<std::size_t> (v) * width + static_cast<std::size_t> (u);
    if (p.z() < nearest[k]) {
      nearest[k] = p.z();
      source[k] = static_cast<long> (i);
    }
  }
  PointT empty;
  empty.x = empty.y = empty.z = std::numeric_limits<float>::quiet_NaN();
  pcl::PointCloud<PointT> out;
  out.points.assign (nearest.size(), empty);
  out.width = static_cast<std::uint32_t> (width);
  out.height = static_cast<std::uint32_t> (height);
  out.is_dense = false;
  out.header = cloud.header;
  out.sensor_origin_ = cloud.sensor_origin_;
  out.sensor_orientation_ = cloud.sensor_orientation_;
  long placed = 0;
  for (std::size_t k = 0; k < source.size(); ++k)
    if (source[k] >= 0) {
      out[k] = cloud[static_cast<std::size_t> (source[k])];
      ++placed;
    }
  if (placed == 0) {
    if (error)
      *error = "no point projects into the " + std::to_string (width) + "x" +
               std::to_string (height) + " image of the intrinsics";
    return -1;
  }
  organized.swap (out);
  return placed;
}

/** \brief Parses "WxH" (e.g. "640x480"). \return false on anything else. */
inline bool
parseImageSize (const std::string& text, int& width, int& height)
{
  char x = 0, rest = 0;
  int w = 0, h = 0;
  if (std::sscanf (text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 ||
      (x != 'x' && x != 'X') || w < 2 || h < 2 || w > 16384 || h > 16384)
    return false;
  width = w;
  height = h;
  return true;
}
} // namespace live_cluster
} // namespace pcl
