/*
 * pcl_live_cluster - a pairwise term for dense (organized RGB-D) keyframes:
 * cuts feature pairs whose image segment crosses a depth discontinuity or a
 * concave fold. An extension of Angeli & Davison, BMVC 2010, section 2.1,
 * which only has sparse 3D points and so cannot see the surface between them.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/types.h>

#include <Eigen/Core>

#include <pcl_live_cluster/keyframe/extensions/depth_edge_parameters.h>
#include <pcl_live_cluster/keyframe/extensions/large_planes.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>

#include <cstddef>
#include <functional>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Statistics of the last DepthEdgeTerm::apply. */
struct DepthEdgeStatistics {
  std::size_t pairs = 0;   ///< pairs of features considered
  std::size_t sampled = 0; ///< pairs whose segment was walked (within the pixel limit)
  std::size_t cut = 0;     ///< pairs that received the penalty
  std::size_t bridged =
      0; ///< pairs not cut because the occluder bridging exempted their jumps
  std::size_t concave =
      0; ///< of those, pairs cut by the concavity test (getConcavityAngle()) alone
  std::size_t coplanar = 0; ///< pairs not tested: both on one large plane
  std::size_t planes = 0;   ///< large planes found (getPlaneJoinFraction())
  std::size_t on_plane = 0; ///< features on a large plane
  /** Depth noise of the frame, sigma = noise_coefficient x z^2 (1/m), estimated
   * from the features' windows when getFoldNoiseFactor() > 0 (else 0). */
  float noise_coefficient = 0.0f;
  double ms = 0.0; ///< wall time of apply, depth image included
};

/** \brief Adds a large distance to feature pairs that do not lie on one smooth
 * convex surface of an organized cloud; for KeyframeClustering::setPairwiseTerm.
 *
 * For each pair (i, j) the image segment between their pixels is sampled in
 * the organized cloud (every getSampleStep() pixels, at most
 * getMaxSamples() samples). Along the segment, the depth the straight 3D chord
 * X_i X_j would have at that pixel is known in closed form: for a pinhole
 * camera 1/z is linear in the image position along the projection of a 3D
 * line. The pair is cut when
 *  - a sample lies behind the chord by more than getFoldTolerance() x depth:
 *    the surface bends away from the camera between the features, as at the
 *    concave junction of an object and its table, or the segment passes onto
 *    something farther away (a depth discontinuity seen from the near side).
 *    A convex surface (box edge, cylinder) bulges towards the camera and is
 *    never behind its chords; a plane stays on them;
 *  - two consecutive samples (the features included) differ in depth by more
 *    than getDepthJumpRatio() x depth, a discontinuity in either direction,
 *    and the far side is behind the chord by more than
 *    getJumpChordTolerance() x depth (by default every jump counts);
 *  - more than getMaxInvalidSamples() samples have no depth (NaN): Kinect
 *    shadows sit on occlusion boundaries.
 * Cut pairs get getPenalty() added to D, so S = exp(-D) becomes negligible;
 * the others keep their Eq. 2 distance. The tests stop at the first violation.
 *
 * The camera is the cloud's viewpoint (sensor_origin_, sensor_orientation_,
 * camera-to-world) and the grid is assumed to be its pinhole image, as for
 * Kinect clouds; on an unorganized cloud the term leaves D unchanged.
 *
 * KeyframeClustering applies it itself in dense mode
 * (KeyframeClusteringParameters::dense (), whose depth_edge field holds
 * these parameters); as a stand-alone term:
 * \code
 * pcl::live_cluster::DepthEdgeTerm<pcl::PointXYZRGB> edges;
 * kc.setPairwiseTerm (edges.asPairwiseTerm ());
 * \endcode
 */
template <typename PointT>
class DepthEdgeTerm {
public:
  using PointCloud = pcl::PointCloud<PointT>;
  /** \brief KeyframeClustering<PointT>::PairwiseTerm (the same type, spelled
   * out so that KeyframeClustering can hold a DepthEdgeTerm). */
  using PairwiseTerm = std::function<void (const PointCloud& cloud,
                                           const pcl::Indices& features,
                                           Eigen::Ref<Eigen::MatrixXf> distance)>;

  DepthEdgeTerm() = default;
  explicit DepthEdgeTerm (const DepthEdgeTermParameters& params) : params_ (params) {}

  /** \brief Sets every parameter at once (the setters below set one each). */
  void
  setParameters (const DepthEdgeTermParameters& params)
  {
    params_ = params;
  }
  const DepthEdgeTermParameters&
  getParameters () const
  {
    return params_;
  }

  /** \brief Sets the distance added to D of a cut pair (default 10: S shrinks
   * by e^-10; larger values, e.g. 30, make the AIC of Eq. 3 keep more clusters). */
  void
  setPenalty (float penalty)
  {
    params_.penalty = penalty;
  }
  float
  getPenalty () const
  {
    return params_.penalty;
  }

  /** \brief Sets the spacing of the samples along a segment, pixels (default 5). */
  void
  setSampleStep (float pixels)
  {
    params_.sample_step = pixels;
  }
  float
  getSampleStep () const
  {
    return params_.sample_step;
  }

  /** \brief Sets the largest number of samples per segment (default 48): long
   * segments are sampled more sparsely, which keeps the cost per pair bounded. */
  void
  setMaxSamples (int samples)
  {
    params_.max_samples = samples;
  }
  int
  getMaxSamples () const
  {
    return params_.max_samples;
  }

  /** \brief Sets how far behind the chord a sample may lie, as a fraction of its
   * depth (default 0.005, i.e. 5 mm at 1 m, above Kinect depth noise there;
   * chosen on the mOSD learn scenes, 0.01 and 0.015 lost 0.02-0.05 ARI). */
  void
  setFoldTolerance (float fraction)
  {
    params_.fold_tolerance = fraction;
  }
  float
  getFoldTolerance () const
  {
    return params_.fold_tolerance;
  }

  /** \brief Sets the largest depth change between consecutive samples, as a
   * fraction of depth (default 0.04; 0: off). A face seen at a grazing angle
   * (about 20 degrees or less) changes depth by that much between samples and
   * is cut too; lower the sample step or raise the ratio for such views. The fold test
   * alone sees a discontinuity only from its near side and misses many: GFTT features
   * sit on silhouettes, where the feature's own depth may be either side's. */
  void
  setDepthJumpRatio (float ratio)
  {
    params_.depth_jump_ratio = ratio;
  }
  float
  getDepthJumpRatio () const
  {
    return params_.depth_jump_ratio;
  }

  /** \brief Sets where the far side of a depth jump must lie for the jump to
   * cut: behind the chord by more than this fraction of depth (default 0.002;
   * negative values also cut jumps whose far side is slightly in front). A
   * jump whose far side is on the chord is an occluder in front of one
   * surface, which need not split it (default -1: every jump cuts; exempting
   * occluders, 0.002, lost 0.06 of the best-level ARI on the mOSD learn
   * scenes, as most such jumps there are between objects). */
  void
  setJumpChordTolerance (float fraction)
  {
    params_.jump_chord_tolerance = fraction;
  }
  float
  getJumpChordTolerance () const
  {
    return params_.jump_chord_tolerance;
  }

  /** \brief Sets how many samples of a segment may lack depth before the pair is
   * cut (default 5: holes on dark or shiny objects are tolerated; 0 cut 9 %
   * of the same-object pairs of the mOSD learn scenes, 5 cut 2 %). */
  void
  setMaxInvalidSamples (int samples)
  {
    params_.max_invalid_samples = samples;
  }
  int
  getMaxInvalidSamples () const
  {
    return params_.max_invalid_samples;
  }

  /** \brief Sets whether a pixel without depth between two samples of one
   * surface takes their mean before the tests (default true): of its four
   * pairs of opposite neighbours (horizontal, vertical, the diagonals), the
   * pair that agrees best, if within getFillAgreement() x depth. Depth
   * registered to the colour image by forward warping (RealSense-class
   * cameras, many datasets) leaves a grid of one-pixel holes over about two
   * thirds of the pixels; read as missing samples they would cut nearly
   * every pair. A hole between two surfaces, and wider holes (Kinect
   * shadows, black or shiny surfaces), stay missing samples, counted
   * against getMaxInvalidSamples(); a depth jump across a hole is still a
   * jump, from the last sample with depth. */
  void
  setFillHoles (bool fill)
  {
    params_.fill_holes = fill;
  }
  bool
  getFillHoles () const
  {
    return params_.fill_holes;
  }
  /** \brief Sets how far two opposite neighbours of a hole may differ, as a
   * fraction of depth, for the hole to be filled (default 0.02). */
  void
  setFillAgreement (float fraction)
  {
    params_.fill_agreement = fraction;
  }
  float
  getFillAgreement () const
  {
    return params_.fill_agreement;
  }

  /** \brief Sets whether a pixel with depth takes the median of the valid
   * depths of its 3x3 window (itself included) before the tests (default
   * false): removes single-sample noise, keeps depth edges. */
  void
  setSmoothDepth (bool smooth)
  {
    params_.smooth_depth = smooth;
  }
  bool
  getSmoothDepth () const
  {
    return params_.smooth_depth;
  }

  /** \brief Sets the longest segment that is tested, pixels (default 0: all
   * pairs). Longer pairs keep their Eq. 2 distance, which alpha already makes
   * large for far-apart features. */
  void
  setMaxPixelDistance (float pixels)
  {
    params_.max_pixel_distance = pixels;
  }
  float
  getMaxPixelDistance () const
  {
    return params_.max_pixel_distance;
  }

  /** \brief Sets the concavity test between the two features of a pair, degrees
   * (default 0: off). Each feature gets the normal of its surface (the plane
   * fitted, with pcl::computeMeanAndCovarianceMatrix and pcl::eigen33, to the
   * points of its (2 getNormalRadius() + 1)^2 pixel window whose depth is within
   * getDepthJumpRatio() x depth of its own, turned towards the camera). A pair
   * (i, j) not cut by the walk is cut when j lies in front of the tangent plane
   * of i and i in front of that of j, each by more than this angle seen from
   * the other feature: n_i . (x_j - x_i) > sin (angle) |x_j - x_i| and
   * n_j . (x_i - x_j) > sin (angle) |x_j - x_i|. Two points of one convex
   * surface lie behind each other's tangent planes; a box standing on a box or
   * on a table does not. This is the convexity criterion of LCCP (Stein et
   * al., CVPR 2014), applied between features instead of adjacent
   * supervoxels, an extension of the pairwise distances of Angeli & Davison,
   * BMVC 2010, Eq. 2. A feature with fewer than 6 such points has no normal
   * and is not tested. On the mOSD learn scenes 20 degrees gave 0.922 against
   * 0.916 (stacked boxes and occluded objects up, cylindric objects down) and
   * nothing with the occluder bridging (docs/experiments.md): off by default. */
  void
  setConcavityAngle (float degrees)
  {
    params_.concavity_angle = degrees;
  }
  float
  getConcavityAngle () const
  {
    return params_.concavity_angle;
  }

  /** \brief Sets the tolerance of the occluder bridging, degrees (default 10; 0:
   * off). A pair cut by the walk whose two features lie on one plane (normals,
   * as for setConcavityAngle(), within this angle of each other, and each
   * feature within this angle of the other's tangent plane) is walked again
   * with the jumps whose far side is within getOccluderChordTolerance() of the
   * chord exempt: the segment crosses something in front of one surface, an
   * occluder, and the surface continues behind it. The fold test and the
   * missing-sample test still apply. Chosen on the mOSD learn scenes (5, 10,
   * 15 degrees; 10 on either half of the scenes): best level of the
   * hierarchy 0.948 -> 0.966, chosen level 0.916 -> 0.921, occluded objects
   * 0.79 -> 0.82. */
  void
  setOccluderBridgeAngle (float degrees)
  {
    params_.occluder_bridge_angle = degrees;
  }
  float
  getOccluderBridgeAngle () const
  {
    return params_.occluder_bridge_angle;
  }

  /** \brief Extends the occluder bridging to pairs on one convex surface,
   * degrees (default 0: off): a pair cut by the walk whose normals are within
   * this angle of each other and that is convex (each feature behind the
   * other's tangent plane, up to getOccluderBridgeAngle()) is walked again as
   * for the bridging: a can or a ball split by an occluder, whose two sides
   * are not coplanar. On the mOSD learn scenes and the 40 synthetic hard
   * tabletops (docs/experiments.md, 2026-12-17): 20 degrees gave 0.925 /
   * 0.840 against 0.922 / 0.830 (occluded objects up 0.02, stacked boxes of
   * learn down 0.03), but the halves of learn disagree (cross-validated
   * 0.918): off by default. */
  void
  setConvexBridgeAngle (float degrees)
  {
    params_.convex_bridge_angle = degrees;
  }
  float
  getConvexBridgeAngle () const
  {
    return params_.convex_bridge_angle;
  }

  /** \brief Sets how far behind the chord the far side of a jump may lie for the
   * occluder bridging to exempt it, as a fraction of depth (default 0.002, as
   * for setJumpChordTolerance()). */
  void
  setOccluderChordTolerance (float fraction)
  {
    params_.occluder_chord_tolerance = fraction;
  }
  float
  getOccluderChordTolerance () const
  {
    return params_.occluder_chord_tolerance;
  }

  /** \brief Sets how the fold tolerance follows the depth noise of the frame
   * (default 4; 0: off). The noise is estimated per frame: each feature's window
   * (as for setConcavityAngle()) gets the RMS distance of its points to their
   * fitted plane, sigma_i, and the frame's noise coefficient c (sigma = c z^2,
   * the axial noise model of structured light and stereo) is the lower
   * quartile of sigma_i / z_i^2 over the features (windows on corners and
   * edges fit worse, so a low quantile reads the flat surfaces). A pair at
   * depth z (the larger of its two features') is then tested with the fold
   * tolerance max (getFoldTolerance(), factor x c x z): the samples' depth
   * noise, as a fraction of depth, is c z. Chosen (3, 4, 5, 6 with normal
   * radius 5) on the mOSD learn scenes and 40 synthetic hard tabletops with
   * noise 0.0028 z^2 (makeHardTabletop): 4 and 6 tie on both together (mean
   * ARI 0.879 against 0.866 off, docs/experiments.md); 4 is the better on
   * the synthetic scenes. On the Kinect scenes of mOSD it rarely exceeds the
   * fixed tolerance. */
  void
  setFoldNoiseFactor (float factor)
  {
    params_.fold_noise_factor = factor;
  }
  float
  getFoldNoiseFactor () const
  {
    return params_.fold_noise_factor;
  }

  /** \brief Sets the test that keeps the features of one large plane together
   * (default 0.9; 0: off). The large planes of the frame (findLargePlanes:
   * a table, a floor, a wall; inliers within 1 % of their distance to the
   * camera, at least 10 % of the frame) are found first; a feature is on a
   * plane when its pixel is, and so are at least this fraction of the pixels
   * of its window (as for setConcavityAngle()) whose depth is within
   * getDepthJumpRatio() of its own, i.e. the surface it sits on is the plane,
   * not an object standing on it. Pairs of features on one plane are never
   * cut. Without it, a table seen whole (its far edge against a floor or a
   * wall metres behind) fell into pieces: the features along that edge sit
   * on a depth jump, and every segment between them crossed one. On mOSD
   * learn with walls and a floor at 2-4 m (docs/experiments.md, 2026-12-17),
   * chosen (0, 0.5, 0.7, 0.8, 0.9, 1) on the even scenes; on the odd ones
   * 0.912 -> 0.920 cropped, 0.839 -> 0.909 with walls, 0.833 -> 0.909 with
   * walls and stereo-like noise. */
  void
  setPlaneJoinFraction (float fraction)
  {
    params_.plane_join_fraction = fraction;
  }
  float
  getPlaneJoinFraction () const
  {
    return params_.plane_join_fraction;
  }

  /** \brief Sets the half-size of the pixel window of a feature's normal for
   * the concavity test, the occluder bridging and the noise estimate of
   * setFoldNoiseFactor(), pixels (default 5: an 11 x 11 window; 3 gave the
   * same ARI on the mOSD learn scenes, 0.015 less on the synthetic hard
   * tabletops with z^2 depth noise, whose normals it blurs). */
  void
  setNormalRadius (int pixels)
  {
    params_.normal_radius = pixels;
  }
  int
  getNormalRadius () const
  {
    return params_.normal_radius;
  }

  /** \brief Adds the penalty to \a distance for the cut pairs of \a features
   * (cloud indices in the row order of \a distance); the PairwiseTerm signature. */
  void
  apply (const PointCloud& cloud,
         const pcl::Indices& features,
         Eigen::Ref<Eigen::MatrixXf> distance);

  /** \brief True when the segment between cloud points \a a and \a b of the
   * organized \a cloud crosses a depth discontinuity or a concave fold (the
   * test apply() makes for one pair; no depth is kept between calls). */
  bool
  separates (const PointCloud& cloud, pcl::index_t a, pcl::index_t b);

  /** \brief This term as a KeyframeClustering::PairwiseTerm (a copy of the
   * parameters; statistics are not reported back through it). */
  PairwiseTerm
  asPairwiseTerm () const
  {
    DepthEdgeTerm copy = *this;
    return [copy] (const PointCloud& cloud,
                   const pcl::Indices& features,
                   Eigen::Ref<Eigen::MatrixXf> distance) mutable {
      copy.apply (cloud, features, distance);
    };
  }

  /** \brief Statistics of the last apply(). */
  const DepthEdgeStatistics&
  getStatistics () const
  {
    return stats_;
  }

private:
  /** A feature of a pair: pixel, depth and its inverse. */
  struct Endpoint {
    int u, v;
    float z, inv_z;
  };

  bool
  prepare (const PointCloud& cloud, const char* caller);
  float
  depthAt (int index);
  void
  fillDepthBlock (int index);
  /** Camera-frame depth of a point, NaN when it has none. */
  float
  pointDepth (const PointT& p) const;
  int
  fractionRow (int intervals);
  bool
  cutsSegment (const Endpoint& a, const Endpoint& b);
  /** Normal of the surface at cloud point \a index (camera-facing), false when
   * its window has too few points of its depth. */
  bool
  featureNormal (int index, Eigen::Vector3f& normal, float* rms = nullptr);

  DepthEdgeTermParameters params_;
  /** Per feature of the last apply: index of its large plane, -1 for none. */
  std::vector<int> feature_plane_;
  /** Per feature of the last apply: camera-facing unit normal and point (world
   * frame), and whether the normal is known. */
  std::vector<Eigen::Vector3f> normals_, positions_;
  std::vector<char> has_normal_;
  pcl::Indices window_;

  /** Camera-frame z per pixel of the cloud being processed, NaN where
   * invalid. The segments reach a few percent of the pixels, so the depth is
   * computed a block of pixels at a time when first needed; the other
   * entries hold a marker, and the blocks listed in filled_ are reset to it
   * when the next cloud is prepared. */
  std::vector<float> depth_;
  std::vector<int> filled_;
  const PointCloud* cloud_ =
      nullptr; // the cloud of depth_ (during apply / separates only)
  Eigen::Vector3f axis_ = Eigen::Vector3f::UnitZ();
  float offset_ = 0.0f;
  bool axis_is_z_ = true;
  int width_ = 0, height_ = 0;
  /** Per segment length in pixels (the larger of |du|, |dv|): its number of
   * intervals and the offset of their fractions k / intervals in fractions_
   * (-1: too many to table); and 1 / d for d in (-extent, extent), at
   * reciprocal_[d + extent - 1]. Exactly the values each pair and sample
   * would compute, without their divisions; valid for the extent, step and
   * number of samples below. */
  std::vector<int> intervals_, fraction_row_;
  std::vector<float> reciprocal_;
  int table_extent_ = 0;
  float table_step_ = 0.0f;
  int table_max_samples_ = 0;
  /** Rows of fractions, padded to whole chunks of samples, from
   * fraction_offset_[intervals] (-1 until first needed); a scratch row. */
  std::vector<float> fractions_, fraction_scratch_;
  std::vector<int> fraction_offset_;
  DepthEdgeStatistics stats_;
};

} // namespace live_cluster
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_live_cluster/keyframe/extensions/impl/depth_edge_term.hpp>
#endif
