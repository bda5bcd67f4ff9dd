/*
 * pcl_live_cluster - the keyframe stage of the live pipeline as an interface
 * (Angeli & Davison, "Live Feature Clustering in Video Using Appearance and 3D
 * Geometry", BMVC 2010, section 2): whatever groups the features of one
 * keyframe, the co-occurrence accumulation of section 2.2 and MCL only see
 * "these features fell in the same cluster of this keyframe".
 */
#pragma once

#include <pcl/pcl_base.h>
#include <pcl/PointIndices.h>
#include <pcl/types.h>

#include <pcl_live_cluster/keyframe/keyframe.h>

#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Wall time of each step of the last keyframe stage, in milliseconds
 * (KeyframeClustering fills every field; other segmenters total_ms only). */
struct KeyframeClusteringTimings {
  double histograms_ms = 0.0;
  double distances_ms = 0.0; ///< chi-squared, Eq. 1 and Eq. 2
  double medoid_shift_ms = 0.0;
  double agglomeration_ms = 0.0;
  double total_ms = 0.0;
};

/** \brief A keyframe stage for LiveClustering::setKeyframeSegmenter: groups
 * the features of one keyframe.
 *
 * The paper's stage (KeyframeClustering, section 2.1) implements it and is
 * what LiveClustering runs when no segmenter is set; any other one can take
 * its place, e.g. LccpKeyframeSegmenter (PCL supervoxels + LCCP on the organized
 * RGB-D frame, each feature taking its point's segment). The global stage
 * does not depend on where the clusters come from: it counts, per pair of
 * features of the keyframe, a co-observation and, when they share a cluster,
 * a co-occurrence (section 2.2).
 *
 * Implementations are called on the caller's thread of
 * LiveClustering::addKeyframe, one keyframe at a time, and must not keep the
 * keyframe's cloud beyond the next call (a dense organized cloud per
 * keyframe would make memory grow with the sequence).
 */
template <typename PointT>
class KeyframeSegmenter {
public:
  using Ptr = std::shared_ptr<KeyframeSegmenter<PointT>>;

  virtual ~KeyframeSegmenter() = default;

  /** \brief Groups \a features (indices into keyframe.cloud, validated by the
   * caller) into \a clusters of cloud indices, largest first. A feature in no
   * cluster counts as skipped for this keyframe.
   * \return false (with a PCL_ERROR) when the keyframe cannot be segmented. */
  virtual bool
  segmentKeyframe (const Keyframe<PointT>& keyframe,
                   const pcl::IndicesPtr& features,
                   std::vector<pcl::PointIndices>& clusters) = 0;

  /** \brief True when the keyframe's cloud must be organized (width x height
   * with height > 1: the RGB-D frame, features selected by indices). */
  virtual bool
  requiresOrganizedCloud () const
  {
    return false;
  }

  /** \brief Wall time of the last segmentKeyframe, ms. */
  virtual double
  lastSegmentationMs () const = 0;

  /** \brief Steps of the last segmentKeyframe (default: total_ms only). */
  virtual KeyframeClusteringTimings
  lastTimings () const
  {
    KeyframeClusteringTimings t;
    t.total_ms = lastSegmentationMs();
    return t;
  }

  /** \brief Short name for messages, e.g. "lccp". */
  virtual std::string
  segmenterName () const = 0;
};

/** \brief True when \a cloud is an organized grid (height > 1, width x height points).
 */
template <typename PointT>
inline bool
isOrganizedKeyframeCloud (const pcl::PointCloud<PointT>& cloud)
{
  return cloud.height > 1 &&
         static_cast<std::size_t> (cloud.width) * cloud.height == cloud.size();
}
} // namespace live_cluster
} // namespace pcl
