/*
 * pcl_live_cluster - PCL supervoxels + LCCP (Stein et al., CVPR 2014) as a
 * keyframe segmenter for organized RGB-D keyframes: the dense baseline the
 * sparse clustering of Angeli & Davison, BMVC 2010, is compared with.
 */
#pragma once

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/PointIndices.h>

#include <pcl_live_cluster/keyframe/keyframe_segmenter.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Wall time of the steps of the last LccpKeyframeSegmenter::extract, ms. */
struct LccpTimings {
  double supervoxels_ms = 0.0; ///< pcl::SupervoxelClustering (conversion included)
  double lccp_ms = 0.0;        ///< pcl::LCCPSegmentation and relabelling
  double total_ms = 0.0;
};

/** \brief Parameters of LccpKeyframeSegmenter: PCL supervoxels + LCCP (Stein et al.,
 * CVPR 2014), not part of the paper; defaults of PCL's LCCP example
 * (pcl/examples/segmentation/example_lccp_segmentation.cpp). */
struct LccpKeyframeSegmenterParameters {
  /** Supervoxel voxel resolution (default 0.0075, metres; PCL's LCCP example). */
  float voxel_resolution = 0.0075f;
  /** Supervoxel seed resolution (default 0.03, metres). */
  float seed_resolution = 0.03f;
  /** Supervoxel colour importance (default 0). */
  float colour_importance = 0.0f;
  /** Supervoxel spatial importance (default 1). */
  float spatial_importance = 1.0f;
  /** Supervoxel normal importance (default 4). */
  float normal_importance = 4.0f;
  /** SupervoxelClustering::setUseSingleCameraTransform (default true). */
  bool single_camera_transform = true;
  /** LCCP concavity tolerance (default 20, degrees). */
  float concavity_tolerance = 20.0f;
  /** LCCP smoothness threshold (default 0.1; negative: no smoothness check). */
  float smoothness_threshold = 0.1f;
  /** LCCP sanity criterion (default on). */
  bool sanity_check = true;
  /** LCCP k-factor (default 0; 1 = extended convexity). */
  std::uint32_t k_factor = 0;
  /** LCCP minimal segment size (default 3, supervoxels). */
  std::uint32_t min_segment_size = 3;
};

/** \brief Segments an organized keyframe with pcl::SupervoxelClustering and
 * pcl::LCCPSegmentation, and returns the features (setIndices) grouped by the
 * segment of their point.
 *
 * The whole cloud is segmented (the points are converted to PointXYZRGBA, the
 * type PCL instantiates both classes for, and, with the single camera
 * transform, moved into the camera frame given by the cloud's viewpoint,
 * since that transform assumes the camera at the origin looking along +z);
 * each feature then takes its point's
 * LCCP segment. A feature whose point has no segment (non-finite, or a voxel
 * the supervoxels left unlabelled) becomes a cluster of its own. Without
 * indices, every finite point is a "feature".
 *
 * Defaults are those of PCL's LCCP example (pcl/examples/segmentation/
 * example_lccp_segmentation.cpp): voxel 7.5 mm, seed 3 cm, colour importance
 * 0, spatial 1, normal 4, single camera transform (Kinect clouds with the
 * camera at the origin), concavity tolerance 20 degrees, smoothness check 0.1,
 * sanity check on, k-factor 0, minimal segment size 3 supervoxels.
 *
 * It is also a KeyframeSegmenter, so that the live pipeline can use it in
 * place of the paper's keyframe stage (LiveClustering::setKeyframeSegmenter):
 * the keyframe's cloud must then be the organized RGB-D frame, world frame,
 * viewpoint = camera pose, with the features selected by indices.
 *
 * \code
 * pcl::live_cluster::LccpKeyframeSegmenter<pcl::PointXYZRGB> lccp;
 * lccp.setInputCloud (organized);
 * lccp.setIndices (features);
 * std::vector<pcl::PointIndices> clusters;
 * lccp.extract (clusters);   // largest first
 * \endcode
 */
template <typename PointT>
class LccpKeyframeSegmenter : public pcl::PCLBase<PointT>,
                              public KeyframeSegmenter<PointT> {
  using BasePCLBase = pcl::PCLBase<PointT>;

public:
  using PointCloud = pcl::PointCloud<PointT>;
  using BasePCLBase::deinitCompute;
  using BasePCLBase::indices_;
  using BasePCLBase::initCompute;
  using BasePCLBase::input_;

  LccpKeyframeSegmenter() = default;

  /** \brief Sets every parameter at once; the setters below change one
   * field of the same struct. */
  void
  setParameters (const LccpKeyframeSegmenterParameters& params)
  {
    params_ = params;
  }
  const LccpKeyframeSegmenterParameters&
  getParameters () const
  {
    return params_;
  }

  /** \brief Sets the supervoxel voxel resolution, metres (default 0.0075). */
  void
  setVoxelResolution (float metres)
  {
    params_.voxel_resolution = metres;
  }
  float
  getVoxelResolution () const
  {
    return params_.voxel_resolution;
  }
  /** \brief Sets the supervoxel seed resolution, metres (default 0.03). */
  void
  setSeedResolution (float metres)
  {
    params_.seed_resolution = metres;
  }
  float
  getSeedResolution () const
  {
    return params_.seed_resolution;
  }
  /** \brief Sets the supervoxel colour, spatial and normal importances (default 0, 1,
   * 4). */
  void
  setImportances (float colour, float spatial, float normal)
  {
    params_.colour_importance = colour;
    params_.spatial_importance = spatial;
    params_.normal_importance = normal;
  }
  /** \brief Sets SupervoxelClustering::setUseSingleCameraTransform (default true). */
  void
  setUseSingleCameraTransform (bool use)
  {
    params_.single_camera_transform = use;
  }
  /** \brief Sets the LCCP concavity tolerance, degrees (default 20). */
  void
  setConcavityTolerance (float degrees)
  {
    params_.concavity_tolerance = degrees;
  }
  float
  getConcavityTolerance () const
  {
    return params_.concavity_tolerance;
  }
  /** \brief Sets the LCCP smoothness threshold (default 0.1; negative: no smoothness
   * check). */
  void
  setSmoothnessThreshold (float threshold)
  {
    params_.smoothness_threshold = threshold;
  }
  float
  getSmoothnessThreshold () const
  {
    return params_.smoothness_threshold;
  }
  /** \brief Sets the LCCP sanity criterion (default on). */
  void
  setSanityCheck (bool check)
  {
    params_.sanity_check = check;
  }
  /** \brief Sets the LCCP k-factor (default 0; 1 = extended convexity). */
  void
  setKFactor (std::uint32_t k)
  {
    params_.k_factor = k;
  }
  /** \brief Sets the LCCP minimal segment size, supervoxels (default 3). */
  void
  setMinSegmentSize (std::uint32_t supervoxels)
  {
    params_.min_segment_size = supervoxels;
  }
  std::uint32_t
  getMinSegmentSize () const
  {
    return params_.min_segment_size;
  }

  /** \brief Segments the cloud and groups the features by segment; \a clusters
   * sorted largest first (ties: smaller first index first), each sorted.
   * \return false, with a PCL_ERROR and no clusters, without input or with
   * invalid parameters. */
  bool
  extract (std::vector<pcl::PointIndices>& clusters);

  /** \brief KeyframeSegmenter: extract on the keyframe's organized cloud and
   * \a features; the cloud is released afterwards. \return false when the
   * cloud is not organized or the parameters are invalid. */
  bool
  segmentKeyframe (const Keyframe<PointT>& keyframe,
                   const pcl::IndicesPtr& features,
                   std::vector<pcl::PointIndices>& clusters) override;
  bool
  requiresOrganizedCloud () const override
  {
    return true;
  }
  double
  lastSegmentationMs () const override
  {
    return timings_.total_ms;
  }
  std::string
  segmenterName () const override
  {
    return "lccp";
  }

  /** \brief The LCCP segment of every point of the last extract (0: none). */
  const std::vector<std::uint32_t>&
  getPointLabels () const
  {
    return point_labels_;
  }
  /** \brief Number of supervoxels of the last extract. */
  std::size_t
  getSupervoxelCount () const
  {
    return supervoxels_;
  }
  /** \brief Timing of the last extract. */
  const LccpTimings&
  getTimings () const
  {
    return timings_;
  }

protected:
  std::string
  getClassName () const
  {
    return "LccpKeyframeSegmenter";
  }

private:
  LccpKeyframeSegmenterParameters params_;

  std::vector<std::uint32_t> point_labels_;
  std::size_t supervoxels_ = 0;
  LccpTimings timings_;
  bool extracted_ = false; // the last extract ran to the end
};
} // namespace live_cluster
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_live_cluster/keyframe/extensions/impl/lccp_keyframe_segmenter.hpp>
#endif
