/*
 * pcl_live_cluster - single keyframe clustering of Angeli & Davison, "Live
 * Feature Clustering in Video Using Appearance and 3D Geometry", BMVC 2010,
 * section 2.1, as a PCL segmentation stage.
 */
#pragma once

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/PointIndices.h>

#include <opencv2/core.hpp>

#include <pcl_live_cluster/keyframe/appearance.h>
#include <pcl_live_cluster/keyframe/feature_similarity.h>
#include <pcl_live_cluster/keyframe/keyframe.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering_parameters.h>
#include <pcl_live_cluster/keyframe/keyframe_segmenter.h>
#include <pcl_live_cluster/keyframe/medoid_shift.h>
#include <pcl_live_cluster/keyframe/min_max_cut_agglomeration.h>
#include <pcl_live_cluster/keyframe/pinhole_intrinsics.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Where the 15x15 patch of each feature was read from. */
enum class AppearanceSource {
  /** A keyframe image with pinhole intrinsics (setImage): each feature is
   * projected with the cloud's viewpoint and its patch read around it. */
  Image,
  /** The organized cloud itself (height > 1): the feature's index gives its
   * pixel, and the patch is read from the colours of the grid. */
  OrganizedCloud,
  /** Neither: a sparse cloud without image. Each feature's "histogram" is its
   * own colour, one count per channel, so dRGB compares quantised point
   * colours (0 when all three channels fall in the same bins, 1/3 per channel
   * that differs). */
  PointColour
};

template <typename PointT>
class DepthEdgeTerm;

/** \brief Clusters the features of one keyframe by appearance and 3D geometry
 * (Angeli & Davison, BMVC 2010, section 2.1).
 *
 * The input cloud holds the features (or, organized, the whole RGB-D frame
 * with the features selected by setIndices) in the world frame; the camera
 * pose is the cloud's viewpoint (sensor_origin_, sensor_orientation_ as
 * camera-to-world, PCD field VIEWPOINT). Each feature is described by an RGB
 * histogram of its patch (see AppearanceSource), compared with chi-squared;
 * geometry by the relative distance of Eq. 1; both are combined by Eq. 2 into
 * S, with D = -ln S. Medoid-shift on (D, S) gives small consistent clusters,
 * which MinMaxCut linkage merges pairwise; the level of the hierarchy with the
 * lowest AIC (Eqs. 3, 4) is returned.
 *
 * Features with non-finite coordinates are skipped (getSkippedIndices()).
 * The result is deterministic: the features are processed in a canonical
 * order (by coordinates, colour, then index), so the same input gives the
 * same clusters bit for bit, also when the points come in another order.
 * The stage runs on the caller's thread only.
 *
 * Parameters: one KeyframeClusteringParameters (setParameters, with the
 * presets paper (), the default, sparse () and dense ()), which the
 * setters below read and write one field at a time. Errors: extract returns
 * false with a PCL_ERROR and no clusters. As a KeyframeSegmenter it is the
 * keyframe stage LiveClustering runs by default.
 *
 * \code
 * pcl::live_cluster::KeyframeClustering<pcl::PointXYZRGB> kc;
 * kc.setInputCloud (cloud);          // viewpoint = camera pose
 * kc.setIndices (features);          // optional
 * kc.setImage (bgr, intrinsics);     // optional
 * kc.setParameters (pcl::live_cluster::KeyframeClusteringParameters::sparse ());
 * std::vector<pcl::PointIndices> clusters;
 * kc.extract (clusters);             // largest first
 * \endcode
 */
template <typename PointT>
class KeyframeClustering : public pcl::PCLBase<PointT>,
                           public KeyframeSegmenter<PointT> {
public:
  /** \brief An extra pairwise cue: adds to D (so S = exp(-D) shrinks) for the
   * features \a features (cloud indices, in the order of the rows of
   * \a distance). Used by dense keyframes, e.g. to cut pairs whose segment
   * crosses a depth discontinuity of the organized cloud. Must keep D
   * symmetric, non-negative and finite (use a large value, not infinity). */
  using PairwiseTerm = std::function<void (const pcl::PointCloud<PointT>& cloud,
                                           const pcl::Indices& features,
                                           Eigen::Ref<Eigen::MatrixXf> distance)>;

private:
  using BasePCLBase = pcl::PCLBase<PointT>;

public:
  using PointCloud = pcl::PointCloud<PointT>;
  using PointCloudPtr = typename PointCloud::Ptr;
  using PointCloudConstPtr = typename PointCloud::ConstPtr;
  using BasePCLBase::deinitCompute;
  using BasePCLBase::indices_;
  using BasePCLBase::initCompute;
  using BasePCLBase::input_;

  KeyframeClustering() = default;
  explicit KeyframeClustering (const KeyframeClusteringParameters& params)
  : params_ (params)
  {}

  /** \brief Sets every parameter at once, e.g. to a preset
   * (KeyframeClusteringParameters::paper (), sparse (), dense ()); the
   * setters below change one field of the same struct. */
  void
  setParameters (const KeyframeClusteringParameters& params)
  {
    params_ = params;
  }
  const KeyframeClusteringParameters&
  getParameters () const
  {
    return params_;
  }

  /** \brief Sets alpha, the extra weight of geometry in Eq. 2 (paper: 10). */
  void
  setAlpha (float alpha)
  {
    params_.alpha = alpha;
  }
  float
  getAlpha () const
  {
    return params_.alpha;
  }

  /** \brief Sets beta, the weight of the number of clusters in the AIC
   * (section 2.1.3; paper: 5). Larger values give fewer clusters. */
  void
  setBeta (double beta)
  {
    params_.beta = beta;
  }
  double
  getBeta () const
  {
    return params_.beta;
  }

  /** \brief Sets how the level of the merge hierarchy is chosen (default:
   * the paper's AIC; see LevelSelection). */
  void
  setLevelSelection (LevelSelection method)
  {
    params_.level_selection = method;
  }
  LevelSelection
  getLevelSelection () const
  {
    return params_.level_selection;
  }
  /** \brief For LevelSelection::MergeCost: largest merge cost accepted, as a
   * fraction of the one-cluster residual (default 0.2). */
  void
  setMergeCostFraction (double fraction)
  {
    params_.merge_cost_fraction = fraction;
  }
  double
  getMergeCostFraction () const
  {
    return params_.merge_cost_fraction;
  }
  /** \brief For LevelSelection::Association and CostliestMerge: smallest
   * normalised association sc(A, B) / sqrt (sc(A, A) sc(B, B)) of a merge
   * that is still made (default 0.1; sparse (): 1e-5; see LevelSelection). */
  void
  setMinAssociation (double association)
  {
    params_.min_association = association;
  }
  double
  getMinAssociation () const
  {
    return params_.min_association;
  }
  /** \brief For LevelSelection::Association: clusters of fewer than this
   * fraction of the features merge whatever their association (default 0). */
  void
  setSmallClusterFraction (double fraction)
  {
    params_.small_cluster_fraction = fraction;
  }
  double
  getSmallClusterFraction () const
  {
    return params_.small_cluster_fraction;
  }
  /** \brief For LevelSelection::PointCost: largest rise of the residual per
   * point of the merged cluster that is still merged (default 1). */
  void
  setPointCost (double cost)
  {
    params_.point_cost = cost;
  }
  double
  getPointCost () const
  {
    return params_.point_cost;
  }

  /** \brief Sets sigma_RGB and sigma_Geom as a fraction of the range of dRGB and
   * dGeom over the keyframe's pairs (section 3; paper: 0.4). */
  void
  setSigmaFraction (float fraction)
  {
    params_.sigma_fraction = fraction;
  }
  float
  getSigmaFraction () const
  {
    return params_.sigma_fraction;
  }

  /** \brief Sets sigma_Geom itself, a fraction of depth (dGeom of Eq. 1 is
   * relative), instead of a fraction of the range of dGeom (0, the default
   * and the paper's: from the range; see SimilarityParameters::sigma_geom). */
  void
  setGeometrySigma (float sigma)
  {
    params_.sigma_geom = sigma;
  }
  float
  getGeometrySigma () const
  {
    return params_.sigma_geom;
  }

  /** \brief Sets sigma_Geom from the features' neighbourhoods: \a factor x the
   * \a quantile of each feature's dGeom to its \a k-th nearest feature, or
   * with \a local one such sigma per feature (k 0, the default: off; used
   * only while setGeometrySigma is 0; see SimilarityParameters::geom_neighbours). */
  void
  setGeometryNeighbourScale (int k, float quantile, float factor, bool local = false)
  {
    params_.geom_neighbours = k;
    params_.geom_neighbour_quantile = quantile;
    params_.geom_neighbour_factor = factor;
    params_.geom_local_scale = local;
  }
  int
  getGeometryNeighbours () const
  {
    return params_.geom_neighbours;
  }

  /** \brief Sets the side of the square patch in pixels (paper: 15). */
  void
  setPatchSize (int pixels)
  {
    params_.patch_size = pixels;
  }
  int
  getPatchSize () const
  {
    return params_.patch_size;
  }

  /** \brief Sets the histogram bins per colour channel (paper: 16). */
  void
  setBinsPerChannel (int bins)
  {
    params_.bins_per_channel = bins;
  }
  int
  getBinsPerChannel () const
  {
    return params_.bins_per_channel;
  }

  /** \brief Sets the largest number of features extract accepts (default
   * 5000): memory and time grow with the square (5000 features: about 0.5 GB,
   * seconds); above it extract fails at once with an error. */
  void
  setMaxFeatures (std::size_t max_features)
  {
    params_.max_features = max_features;
  }
  std::size_t
  getMaxFeatures () const
  {
    return params_.max_features;
  }

  /** \brief Sets an extra pairwise cue added to D after Eq. 2 (none by
   * default), after the DepthEdgeTerm of dense mode when that is on. */
  void
  setPairwiseTerm (PairwiseTerm term)
  {
    pairwise_term_ = std::move (term);
  }

  /** \brief Sets the keyframe image (8-bit BGR) and its intrinsics: patches are
   * then read from it, each feature projected with the cloud's viewpoint. */
  void
  setImage (const cv::Mat& bgr, const PinholeIntrinsics& intrinsics)
  {
    image_ = bgr;
    intrinsics_ = intrinsics;
  }
  /** \brief Forgets the image: patches come from the organized cloud or the point
   * colours. */
  void
  clearImage ()
  {
    image_.release();
  }

  /** \brief Clusters the features; \a clusters sorted largest first (ties: the
   * cluster with the smaller first index first), each sorted by index.
   * Repeated indices count once.
   * No valid feature: no clusters. One feature: one cluster.
   * \return false, with a PCL_ERROR and no clusters, when there is no input,
   * a parameter is invalid, an index is outside the cloud, the image is
   * unusable or there are more than max_features features. */
  bool
  extract (std::vector<pcl::PointIndices>& clusters);

  /** \brief KeyframeSegmenter: extract on \a keyframe's cloud (its image
   * too, when it has one) with \a features as indices. */
  bool
  segmentKeyframe (const Keyframe<PointT>& keyframe,
                   const pcl::IndicesPtr& features,
                   std::vector<pcl::PointIndices>& clusters) override;
  /** \brief Organized clouds are accepted, not required. */
  bool
  requiresOrganizedCloud () const override
  {
    return false;
  }
  double
  lastSegmentationMs () const override
  {
    return timings_.total_ms;
  }
  KeyframeClusteringTimings
  lastTimings () const override
  {
    return timings_;
  }
  std::string
  segmenterName () const override
  {
    return "keyframe clustering";
  }

  /** \brief The medoid-shift clusters of the last extract, before merging
   * (same ordering rule as extract's). */
  const std::vector<pcl::PointIndices>&
  getMedoidShiftClusters () const
  {
    return medoid_shift_clusters_;
  }

  /** \brief The merge hierarchy of the last extract (levels with k, residual
   * and AIC; levels[chosen_level] was returned). Point numbers in it are
   * positions in getFeatureIndices(). */
  const AgglomerationResult&
  getAgglomeration () const
  {
    return agglomeration_;
  }

  /** \brief The clusters of any level of the last hierarchy, as extract gives them. */
  std::vector<pcl::PointIndices>
  getClustersAtLevel (std::size_t level) const;

  /** \brief Features of the last extract that were clustered (cloud indices,
   * in the canonical order the matrices use). */
  const pcl::Indices&
  getFeatureIndices () const
  {
    return features_;
  }
  /** \brief Features skipped by the last extract (non-finite coordinates). */
  const pcl::Indices&
  getSkippedIndices () const
  {
    return skipped_;
  }
  /** \brief Where the patches of the last extract came from. */
  AppearanceSource
  getAppearanceSource () const
  {
    return source_;
  }
  /** \brief Features of the last extract (Image source) whose patch missed
   * the image or that lie behind the camera: they fell back to their point colour. */
  std::size_t
  getPatchFallbackCount () const
  {
    return patch_fallbacks_;
  }
  /** \brief S of Eq. 2 from the last extract (canonical order, n x n). */
  Eigen::Map<const Eigen::MatrixXf>
  getSimilarityMatrix () const
  {
    return {similarity_buf_.data(),
            static_cast<Eigen::Index> (features_.size()),
            static_cast<Eigen::Index> (features_.size())};
  }
  /** \brief D = -ln S from the last extract (canonical order, n x n). */
  Eigen::Map<const Eigen::MatrixXf>
  getDistanceMatrix () const
  {
    return {distance_buf_.data(),
            static_cast<Eigen::Index> (features_.size()),
            static_cast<Eigen::Index> (features_.size())};
  }
  /** \brief sigma_RGB and sigma_Geom of the last extract. */
  const SimilarityScales&
  getSimilarityScales () const
  {
    return scales_;
  }
  /** \brief Medoid-shift output of the last extract (canonical order). */
  const MedoidShiftResult&
  getMedoidShift () const
  {
    return medoid_shift_;
  }
  /** \brief Timing of each step of the last extract. */
  const KeyframeClusteringTimings&
  getTimings () const
  {
    return timings_;
  }

protected:
  /** \brief Class name, for error messages. */
  std::string
  getClassName () const
  {
    return "KeyframeClustering";
  }

private:
  static Eigen::Map<Eigen::MatrixXf>
  squareView (std::vector<float>& buf, std::size_t n)
  {
    if (buf.size() < n * n)
      buf.resize (n * n);
    return {buf.data(), static_cast<Eigen::Index> (n), static_cast<Eigen::Index> (n)};
  }
  void
  computeHistograms (HistogramMatrix& hists, const HistogramParameters& histogram);
  std::vector<pcl::PointIndices>
  toPointIndices (const std::vector<int>& labels) const;

  KeyframeClusteringParameters params_;
  PairwiseTerm pairwise_term_;
  /** The term of params_.use_depth_edges, made at the first extract that
   * needs it and kept for its grow-only buffers. */
  std::shared_ptr<DepthEdgeTerm<PointT>> depth_edge_term_;
  cv::Mat image_;
  PinholeIntrinsics intrinsics_;

  pcl::Indices features_;
  pcl::Indices skipped_;
  AppearanceSource source_ = AppearanceSource::PointColour;
  std::size_t patch_fallbacks_ = 0;
  // Grow-only storage of the n x n matrices, kept across keyframes: fresh
  // multi-megabyte allocations cost more in page faults than the arithmetic.
  std::vector<float> scratch_buf_;    // dRGB, then the medoid-shift product
  std::vector<float> distance_buf_;   // dGeom^2, then D
  std::vector<float> similarity_buf_; // S
  SimilarityScales scales_;
  MedoidShiftResult medoid_shift_;
  AgglomerationResult agglomeration_;
  std::vector<pcl::PointIndices> medoid_shift_clusters_;
  KeyframeClusteringTimings timings_;
};
} // namespace live_cluster
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_live_cluster/keyframe/impl/keyframe_clustering.hpp>
#endif
