/*
 * pcl_live_cluster - implementation of FeatureAssociation (3D association of
 * features without ids, tolerance relative to depth as in Angeli & Davison,
 * BMVC 2010, Eq. 1).
 */
#pragma once

#include <pcl/console/print.h>

#include <pcl_live_cluster/sequence/feature_association.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace pcl {
namespace live_cluster {
template <typename PointT>
std::vector<std::uint64_t>
FeatureAssociation<PointT>::associate (const PointCloud& keyframe_cloud,
                                       const pcl::Indices& feature_indices)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> points (feature_indices.size(),
                                       Eigen::Vector3d (nan, nan, nan));
  std::size_t out_of_range = 0;
  for (std::size_t k = 0; k < feature_indices.size(); ++k) {
    const auto i = feature_indices[k];
    if (i < 0 || static_cast<std::size_t> (i) >= keyframe_cloud.size()) {
      ++out_of_range;
      continue;
    }
    const PointT& p = keyframe_cloud[static_cast<std::size_t> (i)];
    points[k] = Eigen::Vector3d (p.x, p.y, p.z); // non-finite stays non-finite
  }
  if (out_of_range > 0)
    PCL_WARN ("[pcl::live_cluster::FeatureAssociation::associate] %zu feature indices "
              "outside "
              "the cloud of %zu points get no id.\n",
              out_of_range,
              keyframe_cloud.size());

  // a cloud index listed twice is one feature: associate the first listing only
  std::vector<std::size_t> first (feature_indices.size());
  std::vector<Eigen::Vector3d> unique_points;
  std::vector<std::size_t> unique_of (feature_indices.size());
  {
    std::vector<std::pair<pcl::index_t, std::size_t>> order;
    order.reserve (feature_indices.size());
    for (std::size_t k = 0; k < feature_indices.size(); ++k)
      order.emplace_back (feature_indices[k], k);
    std::sort (order.begin(), order.end());
    for (std::size_t r = 0; r < order.size(); ++r)
      first[order[r].second] = (r > 0 && order[r - 1].first == order[r].first)
                                   ? first[order[r - 1].second]
                                   : order[r].second;
  }
  std::size_t repeated = 0;
  for (std::size_t k = 0; k < feature_indices.size(); ++k) {
    if (first[k] != k) {
      ++repeated;
      unique_of[k] = unique_of[first[k]];
      continue;
    }
    unique_of[k] = unique_points.size();
    unique_points.push_back (points[k]);
  }

  const Eigen::Vector3d centre =
      keyframe_cloud.sensor_origin_.template head<3>().template cast<double>();
  const std::vector<std::uint64_t> unique_ids = map_.associate (unique_points, centre);
  std::vector<std::uint64_t> ids (feature_indices.size());
  for (std::size_t k = 0; k < feature_indices.size(); ++k)
    ids[k] = unique_ids[unique_of[k]];
  stats_ = map_.stats();
  stats_.repeated = repeated;
  return ids;
}

template <typename PointT>
std::vector<std::uint64_t>
FeatureAssociation<PointT>::associate (const PointCloud& keyframe_cloud)
{
  pcl::Indices all (keyframe_cloud.size());
  for (std::size_t i = 0; i < all.size(); ++i)
    all[i] = static_cast<pcl::index_t> (i);
  return associate (keyframe_cloud, all);
}

template <typename PointT>
bool
FeatureAssociation<PointT>::associate (std::vector<std::uint64_t>& ids)
{
  ids.clear();
  if (!initCompute()) {
    PCL_ERROR ("[pcl::live_cluster::FeatureAssociation::associate] no input cloud.\n");
    return false;
  }
  ids = associate (*input_, *indices_);
  deinitCompute();
  return true;
}
} // namespace live_cluster
} // namespace pcl

#define PCL_INSTANTIATE_FeatureAssociation(T)                                          \
  template class pcl::live_cluster::FeatureAssociation<T>;
