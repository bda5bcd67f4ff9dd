/*
 * pcl_live_cluster - implementation of MaskKeyframeSegmenter.
 */
#pragma once

#include <pcl/common/point_tests.h>
#include <pcl/common/time.h>
#include <pcl/console/print.h>

#include <pcl_live_cluster/frontend/mask_keyframe_segmenter.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace pcl {
namespace live_cluster {
template <typename PointT>
bool
MaskKeyframeSegmenter<PointT>::segmentKeyframe (
    const Keyframe<PointT>& keyframe,
    const pcl::IndicesPtr& features,
    std::vector<pcl::PointIndices>& clusters)
{
  pcl::StopWatch sw;
  clusters.clear();
  feature_instances_.clear();
  unassigned_ = border_skipped_ = 0;
  last_ms_ = 0.0;
  // The mask belongs to this keyframe only.
  const cv::Mat mask = mask_;
  const std::string source = mask_source_;
  mask_.release();
  if (mask.empty()) {
    PCL_ERROR ("[pcl::live_cluster::%s::segmentKeyframe] No instance mask given for "
               "this keyframe (setMask)!\n",
               getClassName().c_str());
    return false;
  }
  if (!keyframe.cloud) {
    PCL_ERROR ("[pcl::live_cluster::%s::segmentKeyframe] The keyframe has no cloud!\n",
               getClassName().c_str());
    return false;
  }
  if (params_.border_radius < 0 || !(params_.min_agreement > 0.0f) ||
      params_.min_agreement > 1.0f) {
    PCL_ERROR ("[pcl::live_cluster::%s::segmentKeyframe] Invalid parameters (border "
               "radius %d >= 0, agreement %g "
               "in (0, 1])!\n",
               getClassName().c_str(),
               params_.border_radius,
               params_.min_agreement);
    return false;
  }
  const pcl::PointCloud<PointT>& cloud = *keyframe.cloud;
  // Where the features' pixels come from, and the size the mask must have.
  const bool by_index = isOrganizedKeyframeCloud (cloud) &&
                        static_cast<int> (cloud.width) == mask.cols &&
                        static_cast<int> (cloud.height) == mask.rows;
  int width = -1, height = -1;
  if (isOrganizedKeyframeCloud (cloud)) {
    width = static_cast<int> (cloud.width);
    height = static_cast<int> (cloud.height);
  }
  else if (!keyframe.image.empty()) {
    width = keyframe.image.cols;
    height = keyframe.image.rows;
  }
  std::string problem;
  if (!checkInstanceMask (mask, width, height, &problem)) {
    PCL_ERROR ("[pcl::live_cluster::%s::segmentKeyframe] %s: %s!\n",
               getClassName().c_str(),
               source.c_str(),
               problem.c_str());
    return false;
  }
  if (!by_index && !keyframe.intrinsics.valid()) {
    PCL_ERROR ("[pcl::live_cluster::%s::segmentKeyframe] %s: a sparse keyframe (%zu "
               "points) needs valid intrinsics "
               "to find its features' pixels!\n",
               getClassName().c_str(),
               source.c_str(),
               cloud.size());
    return false;
  }
  // World to camera: the viewpoint is camera-to-world.
  const Eigen::Matrix3f R = cloud.sensor_orientation_.toRotationMatrix();
  const Eigen::Vector3f c = cloud.sensor_origin_.template head<3>();
  const PinholeIntrinsics& K = keyframe.intrinsics;

  const int r = params_.border_radius;
  std::map<std::uint16_t, pcl::PointIndices> by_instance;
  feature_instances_.assign (features ? features->size() : 0u, 0u);
  for (std::size_t k = 0; features && k < features->size(); ++k) {
    const pcl::index_t idx = (*features)[k];
    int u = -1, v = -1;
    if (by_index) {
      u = static_cast<int> (idx % static_cast<pcl::index_t> (cloud.width));
      v = static_cast<int> (idx / static_cast<pcl::index_t> (cloud.width));
    }
    else if (pcl::isXYZFinite (cloud[idx])) {
      const Eigen::Vector3f p = R.transpose() * (cloud[idx].getVector3fMap() - c);
      if (p.z() > 0.0f) {
        const double x = K.fx * p.x() / p.z() + K.cx, y = K.fy * p.y() / p.z() + K.cy;
        if (std::isfinite (x) && std::isfinite (y) && std::abs (x) < 1e6 &&
            std::abs (y) < 1e6) {
          u = static_cast<int> (std::lround (x));
          v = static_cast<int> (std::lround (y));
        }
      }
    }
    if (u < 0 || v < 0 || u >= mask.cols || v >= mask.rows ||
        !pcl::isXYZFinite (cloud[idx])) {
      ++unassigned_;
      continue;
    }
    const std::uint16_t instance = mask.at<std::uint16_t> (v, u);
    if (instance == 0) {
      ++unassigned_;
      continue;
    }
    if (r > 0) {
      std::size_t same = 0, window = 0;
      for (int y = std::max (0, v - r); y <= std::min (mask.rows - 1, v + r); ++y) {
        const std::uint16_t* row = mask.ptr<std::uint16_t> (y);
        for (int x = std::max (0, u - r); x <= std::min (mask.cols - 1, u + r); ++x) {
          ++window;
          same += row[x] == instance ? 1u : 0u;
        }
      }
      // (the tolerance: 0.6f * 25 is a hair above 15)
      if (static_cast<double> (same) < static_cast<double> (params_.min_agreement) *
                                           static_cast<double> (window) *
                                           (1.0 - 1e-6)) {
        ++border_skipped_;
        continue;
      }
    }
    feature_instances_[k] = instance;
    by_instance[instance].indices.push_back (idx);
  }
  for (auto& kv : by_instance) {
    auto& c_indices = kv.second.indices;
    std::sort (c_indices.begin(), c_indices.end());
    c_indices.erase (std::unique (c_indices.begin(), c_indices.end()), c_indices.end());
    kv.second.header = cloud.header;
    clusters.push_back (std::move (kv.second));
  }
  std::sort (clusters.begin(),
             clusters.end(),
             [] (const pcl::PointIndices& a, const pcl::PointIndices& b) {
               if (a.indices.size() != b.indices.size())
                 return a.indices.size() > b.indices.size();
               return a.indices.front() < b.indices.front();
             });
  last_ms_ = sw.getTime();
  return true;
}
} // namespace live_cluster
} // namespace pcl

#define PCL_INSTANTIATE_MaskKeyframeSegmenter(T)                                       \
  template class pcl::live_cluster::MaskKeyframeSegmenter<T>;
