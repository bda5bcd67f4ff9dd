/*
 * pcl_live_cluster - the scene around the map's features, for the map render
 * (beyond Angeli & Davison, BMVC 2010, whose Figure 3 shows the features
 * alone): the keyframes' points, voxel-downsampled as they arrive.
 */
#pragma once

#include <pcl/common/point_tests.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>

namespace pcl {
namespace live_cluster {
/** \brief Accumulates the points of the keyframes (world frame) into one
 * voxel-downsampled cloud (pcl::VoxelGrid), for MapRenderOptions::surroundings.
 *
 * Memory stays bounded by the scene's extent over the leaf size, not by the
 * number of keyframes: the accumulated cloud is filtered again whenever it
 * has grown by half since the last filtering.
 */
class MapSurroundings {
public:
  /** \param leaf voxel side, metres (default 0.01: a tabletop in ~10^5 points)
   * \param max_points beyond this the leaf doubles (default 10^6) */
  explicit MapSurroundings (float leaf = 0.01f, std::size_t max_points = 1000000);

  /** \brief Adds the finite points of a keyframe cloud in the world frame
   * (a point type with x, y, z and rgb / rgba). */
  template <typename PointT>
  void
  add (const pcl::PointCloud<PointT>& cloud)
  {
    // One copy, of the finite points only (an RGB-D frame is 3 10^5 points).
    pcl::PointCloud<pcl::PointXYZRGB>::Ptr finite (
        new pcl::PointCloud<pcl::PointXYZRGB>);
    finite->reserve (cloud.size());
    for (const auto& p : cloud)
      if (pcl::isXYZFinite (p)) {
        pcl::PointXYZRGB q;
        q.x = p.x;
        q.y = p.y;
        q.z = p.z;
        q.rgba = p.rgba;
        finite->push_back (q);
      }
    addFinite (finite);
  }

  /** \brief The accumulated points, filtered. */
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr
  cloud ();

  /** \brief The voxel side in use, metres (doubles when max_points is reached). */
  float
  leafSize () const
  {
    return leaf_;
  }

private:
  void
  addFinite (const pcl::PointCloud<pcl::PointXYZRGB>::Ptr& finite);
  void
  filter ();

  float leaf_;
  std::size_t max_points_;
  std::size_t filtered_size_ = 0;
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr points_;
};
} // namespace live_cluster
} // namespace pcl
