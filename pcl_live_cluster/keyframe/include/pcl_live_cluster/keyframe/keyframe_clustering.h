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
#include <pcl_live_cluster/keyframe/medoid_shift.h>
#include <pcl_live_cluster/keyframe/min_max_cut_agglomeration.h>
#include <pcl_live_cluster/keyframe/pinhole_intrinsics.h>

#include <functional>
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

/** \brief Wall time of each step of the last extract(), in milliseconds. */
struct KeyframeClusteringTimings {
  double histograms_ms = 0.0;
  double distances_ms = 0.0; ///< chi-squared, Eq. 1 and Eq. 2
  double medoid_shift_ms = 0.0;
  double agglomeration_ms = 0.0;
  double total_ms = 0.0;
};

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
 * \code
 * pcl::live_cluster::KeyframeClustering<pcl::PointXYZRGB> kc;
 * kc.setInputCloud (cloud);          // viewpoint = camera pose
 * kc.setIndices (features);          // optional
 * kc.setImage (bgr, intrinsics);     // optional
 * std::vector<pcl::PointIndices> clusters;
 * kc.extract (clusters);             // largest first
 * \endcode
 */
template <typename PointT>
class KeyframeClustering : public pcl::PCLBase<PointT> {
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

  /** \brief Sets alpha, the extra weight of geometry in Eq. 2 (paper: 10). */
  void
  setAlpha (float alpha)
  {
    similarity_.alpha = alpha;
  }
  float
  getAlpha () const
  {
    return similarity_.alpha;
  }

  /** \brief Sets beta, the weight of the number of clusters in the AIC
   * (section 2.1.3; paper: 5). Larger values give fewer clusters. */
  void
  setBeta (double beta)
  {
    selection_.beta = beta;
  }
  double
  getBeta () const
  {
    return selection_.beta;
  }

  /** \brief Sets how the level of the merge hierarchy is chosen (default:
   * the paper's AIC; see LevelSelection). */
  void
  setLevelSelection (LevelSelection method)
  {
    selection_.method = method;
  }
  LevelSelection
  getLevelSelection () const
  {
    return selection_.method;
  }
  /** \brief For LevelSelection::MergeCost: largest merge cost accepted, as a
   * fraction of the one-cluster residual (default 0.2). */
  void
  setMergeCostFraction (double fraction)
  {
    selection_.merge_cost_fraction = fraction;
  }
  double
  getMergeCostFraction () const
  {
    return selection_.merge_cost_fraction;
  }
  /** \brief For LevelSelection::Association and CostliestMerge: smallest
   * normalised association sc(A, B) / sqrt (sc(A, A) sc(B, B)) of a merge
   * that is still made (default 0.1; sparse mode: 1e-5; see LevelSelection). */
  void
  setMinAssociation (double association)
  {
    selection_.min_association = association;
  }
  double
  getMinAssociation () const
  {
    return selection_.min_association;
  }
  /** \brief For LevelSelection::Association: clusters of fewer than this
   * fraction of the features merge whatever their association (default 0). */
  void
  setSmallClusterFraction (double fraction)
  {
    selection_.small_cluster_fraction = fraction;
  }
  double
  getSmallClusterFraction () const
  {
    return selection_.small_cluster_fraction;
  }
  /** \brief For LevelSelection::PointCost: largest rise of the residual per
   * point of the merged cluster that is still merged (default 1). */
  void
  setPointCost (double cost)
  {
    selection_.point_cost = cost;
  }
  double
  getPointCost () const
  {
    return selection_.point_cost;
  }

  /** \brief Switches to the project's sparse mode, for features + image
   * without depth between the features (a monocular SLAM map): alpha 10,
   * sigma 0.175 of the range, level chosen by LevelSelection::CostliestMerge
   * with min_association 1e-5 (merge up to the costliest merge of the
   * hierarchy, or an earlier merge of association < 1e-5).
   *
   * Chosen on the 45 mOSD learn scenes (300 GFTT features) over alpha
   * {3, 5, 10, 20, 30} x sigma {0.1 ... 0.3} x min_association
   * {1e-9 ... 1e-3}: mean ARI 0.79 with 7.0 clusters per scene (3.5
   * objects), against 0.13 for the paper's defaults and 0.745 for the
   * former merge-cost stop (sigma 0.15, 0.2 of the one-cluster residual).
   * Cross-validated (the grid's best on some scenes, scored on the others):
   * 0.78 on the odd scenes chosen on the even ones, 0.79 the other way
   * round, 0.79 over the scenes of each category chosen on the three others;
   * the former stop gives 0.72 and 0.70 there (README, "Sparse mode").
   * Neighbouring values (alpha 7 or 14, sigma 0.16 or 0.19, min_association
   * 5e-6 or 2e-5) stay within 0.025 of it.
   *
   * sigma_Geom stays 0.175 of the range of dGeom. On whole frames (walls
   * and a floor around the table) the range grows with the features'
   * angular extent and merges the objects (mean ARI on the scene's objects
   * 0.79 -> 0.61); setGeometrySigma (0.1) holds there (0.76) and on the
   * synthetic hard tabletops (0.58 against 0.49), but splits wide surfaces:
   * a uniformly sampled unorganized scan of the synthetic keyframe 0.42 ->
   * 0.10 per point, the 7-Scenes kitchen 14 -> 37 persistent clusters
   * (docs/experiments.md, 2026-12-17): an option, not the default. */
  void
  useSparseMode ()
  {
    similarity_.alpha = 10.0f;
    similarity_.sigma_fraction = 0.175f;
    similarity_.sigma_geom = 0.0f;
    selection_.method = LevelSelection::CostliestMerge;
    selection_.min_association = 1e-5;
  }
  /** \brief Back to the paper's defaults (alpha 10, sigma 0.4, AIC with beta 5). */
  void
  usePaperMode ()
  {
    similarity_ = SimilarityParameters();
    selection_ = LevelSelectionParameters();
  }

  /** \brief Sets sigma_RGB and sigma_Geom as a fraction of the range of dRGB and
   * dGeom over the keyframe's pairs (section 3; paper: 0.4). */
  void
  setSigmaFraction (float fraction)
  {
    similarity_.sigma_fraction = fraction;
  }
  float
  getSigmaFraction () const
  {
    return similarity_.sigma_fraction;
  }

  /** \brief Sets sigma_Geom itself, a fraction of depth (dGeom of Eq. 1 is
   * relative), instead of a fraction of the range of dGeom (0, the default
   * and the paper's: from the range; see SimilarityParameters::sigma_geom). */
  void
  setGeometrySigma (float sigma)
  {
    similarity_.sigma_geom = sigma;
  }
  float
  getGeometrySigma () const
  {
    return similarity_.sigma_geom;
  }

  /** \brief Sets the side of the square patch in pixels (paper: 15). */
  void
  setPatchSize (int pixels)
  {
    histogram_.patch_size = pixels;
  }
  int
  getPatchSize () const
  {
    return histogram_.patch_size;
  }

  /** \brief Sets the histogram bins per colour channel (paper: 16). */
  void
  setBinsPerChannel (int bins)
  {
    histogram_.bins_per_channel = bins;
  }
  int
  getBinsPerChannel () const
  {
    return histogram_.bins_per_channel;
  }

  /** \brief Sets the largest number of features extract accepts (default
   * 5000): memory and time grow with the square (5000 features: about 0.5 GB,
   * seconds); above it extract fails at once with an error. */
  void
  setMaxFeatures (std::size_t max_features)
  {
    max_features_ = max_features;
  }
  std::size_t
  getMaxFeatures () const
  {
    return max_features_;
  }

  /** \brief Sets an extra pairwise cue added to D after Eq. 2 (none by default). */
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
   * No input: an error and no clusters. No valid feature: no clusters.
   * One feature: one cluster. */
  void
  extract (std::vector<pcl::PointIndices>& clusters);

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
  computeHistograms (HistogramMatrix& hists);
  std::vector<pcl::PointIndices>
  toPointIndices (const std::vector<int>& labels) const;

  SimilarityParameters similarity_;
  HistogramParameters histogram_;
  LevelSelectionParameters selection_;
  std::size_t max_features_ = 5000;
  PairwiseTerm pairwise_term_;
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
