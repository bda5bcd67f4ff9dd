/*
 * pcl_live_cluster - implementation of LccpKeyframeSegmenter.
 */
#pragma once

#include <pcl/common/io.h>
#include <pcl/common/point_tests.h>
#include <pcl/common/time.h>
#include <pcl/common/transforms.h>
#include <pcl/console/print.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include <pcl_live_cluster/keyframe/extensions/lccp_keyframe_segmenter.h>

#include <algorithm>
#include <map>

namespace pcl {
namespace live_cluster {
template <typename PointT>
bool
LccpKeyframeSegmenter<PointT>::extract (std::vector<pcl::PointIndices>& clusters)
{
  clusters.clear();
  extracted_ = false;
  point_labels_.clear();
  supervoxels_ = 0;
  timings_ = LccpTimings();
  if (!initCompute()) {
    PCL_ERROR ("[pcl::live_cluster::%s::extract] No input cloud given!\n",
               getClassName().c_str());
    return false;
  }
  if (!(params_.voxel_resolution > 0.0f) ||
      !(params_.seed_resolution > params_.voxel_resolution) ||
      !(params_.concavity_tolerance >= 0.0f)) {
    PCL_ERROR ("[pcl::live_cluster::%s::extract] Invalid parameters (voxel %g, seed "
               "%g, concavity %g)!\n",
               getClassName().c_str(),
               params_.voxel_resolution,
               params_.seed_resolution,
               params_.concavity_tolerance);
    deinitCompute();
    return false;
  }
  pcl::StopWatch total, step;
  // Both PCL classes are precompiled for PointXYZRGBA; the copy keeps the
  // organized layout and the viewpoint.
  pcl::PointCloud<pcl::PointXYZRGBA>::Ptr rgba (new pcl::PointCloud<pcl::PointXYZRGBA>);
  pcl::copyPointCloud (*input_, *rgba);
  // The single camera transform assumes the camera at the origin looking along
  // +z: segment in the camera frame (the labels do not depend on the frame).
  const Eigen::Affine3f camera_to_world =
      Eigen::Translation3f (input_->sensor_origin_.template head<3>()) *
      input_->sensor_orientation_;
  if (params_.single_camera_transform && !camera_to_world.matrix().isIdentity (1e-6f))
    pcl::transformPointCloud (*rgba, *rgba, camera_to_world.inverse());
  pcl::SupervoxelClustering<pcl::PointXYZRGBA> super (params_.voxel_resolution,
                                                      params_.seed_resolution);
  super.setUseSingleCameraTransform (params_.single_camera_transform);
  super.setInputCloud (rgba);
  super.setColorImportance (params_.colour_importance);
  super.setSpatialImportance (params_.spatial_importance);
  super.setNormalImportance (params_.normal_importance);
  std::map<std::uint32_t, pcl::Supervoxel<pcl::PointXYZRGBA>::Ptr> supervoxel_clusters;
  super.extract (supervoxel_clusters);
  supervoxels_ = supervoxel_clusters.size();
  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  super.getSupervoxelAdjacency (adjacency);
  timings_.supervoxels_ms = step.getTime();

  step.reset();
  pcl::PointCloud<pcl::PointXYZL>::Ptr labelled = super.getLabeledCloud();
  if (!supervoxel_clusters.empty()) {
    pcl::LCCPSegmentation<pcl::PointXYZRGBA> lccp;
    lccp.setConcavityToleranceThreshold (params_.concavity_tolerance);
    lccp.setSanityCheck (params_.sanity_check);
    lccp.setSmoothnessCheck (params_.smoothness_threshold >= 0.0f,
                             params_.voxel_resolution,
                             params_.seed_resolution,
                             std::max (params_.smoothness_threshold, 0.0f));
    lccp.setKFactor (params_.k_factor);
    lccp.setInputSupervoxels (supervoxel_clusters, adjacency);
    lccp.setMinSegmentSize (params_.min_segment_size);
    lccp.segment();
    lccp.relabelCloud (*labelled);
  }
  // getLabeledCloud holds the input points in input order (label 0 = none).
  point_labels_.assign (input_->size(), 0u);
  if (labelled->size() == input_->size())
    for (std::size_t i = 0; i < labelled->size(); ++i)
      point_labels_[i] = (*labelled)[i].label;
  else
    PCL_ERROR ("[pcl::live_cluster::%s::extract] Labelled cloud has %zu points for %zu "
               "inputs!\n",
               getClassName().c_str(),
               labelled->size(),
               input_->size());

  std::map<std::uint32_t, pcl::PointIndices> by_segment;
  for (const auto idx : *indices_) {
    if (!pcl::isXYZFinite ((*input_)[idx]) ||
        point_labels_[static_cast<std::size_t> (idx)] == 0) {
      clusters.emplace_back();
      clusters.back().indices.push_back (idx);
    }
    else
      by_segment[point_labels_[static_cast<std::size_t> (idx)]].indices.push_back (idx);
  }
  for (auto& kv : by_segment)
    clusters.push_back (std::move (kv.second));
  for (auto& c : clusters) {
    std::sort (c.indices.begin(), c.indices.end());
    c.indices.erase (std::unique (c.indices.begin(), c.indices.end()), c.indices.end());
    c.header = input_->header;
  }
  std::sort (clusters.begin(),
             clusters.end(),
             [] (const pcl::PointIndices& a, const pcl::PointIndices& b) {
               if (a.indices.size() != b.indices.size())
                 return a.indices.size() > b.indices.size();
               return a.indices.front() < b.indices.front();
             });
  timings_.lccp_ms = step.getTime();
  timings_.total_ms = total.getTime();
  extracted_ = true;
  deinitCompute();
  return true;
}

template <typename PointT>
bool
LccpKeyframeSegmenter<PointT>::segmentKeyframe (
    const Keyframe<PointT>& keyframe,
    const pcl::IndicesPtr& features,
    std::vector<pcl::PointIndices>& clusters)
{
  clusters.clear();
  if (!keyframe.cloud || !isOrganizedKeyframeCloud (*keyframe.cloud)) {
    PCL_ERROR ("[pcl::live_cluster::%s::segmentKeyframe] The keyframe cloud is not "
               "organized (%u x %u): "
               "LCCP needs the organized RGB-D frame!\n",
               getClassName().c_str(),
               keyframe.cloud ? keyframe.cloud->width : 0u,
               keyframe.cloud ? keyframe.cloud->height : 0u);
    return false;
  }
  this->setInputCloud (keyframe.cloud);
  this->setIndices (features);
  extract (clusters);
  // Do not keep the dense cloud until the next keyframe.
  input_.reset();
  indices_.reset();
  return extracted_;
}
} // namespace live_cluster
} // namespace pcl

#define PCL_INSTANTIATE_LccpKeyframeSegmenter(T)                                       \
  template class pcl::live_cluster::LccpKeyframeSegmenter<T>;
