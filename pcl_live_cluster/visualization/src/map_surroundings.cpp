/*
 * pcl_live_cluster - the keyframes' points around the map, voxel-downsampled.
 */
#include <pcl/filters/voxel_grid.h>

#include <pcl_live_cluster/visualization/map_surroundings.h>

#include <cmath>

namespace pcl {
namespace live_cluster {
MapSurroundings::MapSurroundings (float leaf, std::size_t max_points)
: leaf_ (leaf > 0.0f && std::isfinite (leaf) ? leaf : 0.01f)
, max_points_ (max_points > 0 ? max_points : 1000000)
, points_ (new pcl::PointCloud<pcl::PointXYZRGB>)
{}

void
MapSurroundings::addFinite (const pcl::PointCloud<pcl::PointXYZRGB>::Ptr& finite)
{
  if (finite->empty())
    return;
  pcl::VoxelGrid<pcl::PointXYZRGB> grid;
  grid.setLeafSize (leaf_, leaf_, leaf_);
  grid.setInputCloud (finite);
  pcl::PointCloud<pcl::PointXYZRGB> reduced;
  grid.filter (reduced);
  *points_ += reduced;
  if (points_->size() > filtered_size_ + filtered_size_ / 2 + 1000)
    filter();
}

void
MapSurroundings::filter()
{
  for (;;) {
    pcl::VoxelGrid<pcl::PointXYZRGB> grid;
    grid.setLeafSize (leaf_, leaf_, leaf_);
    grid.setInputCloud (points_);
    pcl::PointCloud<pcl::PointXYZRGB>::Ptr out (new pcl::PointCloud<pcl::PointXYZRGB>);
    grid.filter (*out);
    points_ = out;
    if (points_->size() <= max_points_)
      break;
    leaf_ *= 2.0f;
  }
  filtered_size_ = points_->size();
}

pcl::PointCloud<pcl::PointXYZRGB>::Ptr
MapSurroundings::cloud()
{
  if (points_->size() != filtered_size_)
    filter();
  return points_;
}
} // namespace live_cluster
} // namespace pcl
