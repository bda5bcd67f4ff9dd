/*
 * pcl_live_cluster - the combined appearance + geometry similarity of
 * Angeli & Davison, BMVC 2010, Eq. 2, and the distance medoid-shift uses.
 */
#pragma once

#include <Eigen/Core>

namespace pcl {
namespace live_cluster {
/** \brief Parameters of Eq. 2 (paper, sections 2.1 and 3). */
struct SimilarityParameters {
  /** Extra weight of the geometry cue, alpha in Eq. 2 (paper: 10). */
  float alpha = 10.0f;
  /** sigma_RGB and sigma_Geom as a fraction of the range (max - min over the
   * keyframe's pairs) of dRGB and of dGeom respectively (paper: 0.4). */
  float sigma_fraction = 0.4f;
  /** When positive, sigma_Geom itself (dGeom of Eq. 1 is already relative to
   * the features' distance from the camera, so this is a fraction of depth)
   * instead of sigma_fraction x the range of dGeom (default 0: the range, as
   * the paper). The range grows with the angular extent of the features in
   * the image: a frame cropped to a table and the same frame with walls and
   * a floor around it get different sigmas for the same objects. */
  float sigma_geom = 0.0f;
  /** When positive (and sigma_geom is 0), sigma_Geom comes from the features'
   * neighbourhoods instead of the range: geom_neighbour_factor x the
   * geom_neighbour_quantile quantile over features of the dGeom to each
   * feature's k-th nearest feature, k = geom_neighbours (not in the paper;
   * default 0: off). It follows how densely the features sample the surfaces,
   * not how far the frame extends: walls and a floor around a table add far
   * pairs to the range but leave the objects' neighbourhoods as they were. */
  int geom_neighbours = 0;
  /** Quantile of the k-th neighbour distances (0: the smallest, 1: the
   * largest; default 0.5, the median). */
  float geom_neighbour_quantile = 0.5f;
  /** sigma_Geom in units of that quantile (default 1.5). */
  float geom_neighbour_factor = 1.5f;
  /** With geom_neighbours > 0: a sigma per feature, sigma_i =
   * geom_neighbour_factor x the dGeom to its own k-th nearest feature, and
   * alpha dGeom^2 / (sigma_i sigma_j) in D (the local scaling of Zelnik-Manor
   * and Perona, "Self-tuning spectral clustering", NIPS 2004), instead of one
   * sigma for the keyframe (default false). */
  bool geom_local_scale = false;
};

/** \brief The pairwise matrices of one keyframe, computed once. */
struct PairwiseSimilarity {
  /** s(i, j) of Eq. 2, 1 on the diagonal. */
  Eigen::MatrixXf similarity;
  /** D(i, j) = dRGB^2 / sigma_RGB^2 + alpha dGeom^2 / sigma_Geom^2 = -ln s(i, j).
   * The paper writes D = dRGB^2 + alpha dGeom^2 and S = exp(-D / sigma) with
   * sigma "the radius"; scaling each cue by its sigma as Eq. 2 does keeps D
   * and S consistent (S = exp(-D)), so the medoid-shift cost and the AIC
   * residual of Eq. 4 use the same units. */
  Eigen::MatrixXf distance;
  /** sigma_RGB and sigma_Geom actually used; 0 when the cue's range is 0 (all
   * features alike in that cue), in which case the cue is left out of S and D
   * rather than dividing by zero. */
  float sigma_rgb = 0.0f;
  float sigma_geom = 0.0f;
};

/** \brief sigma_RGB and sigma_Geom as computed for one keyframe (with
 * SimilarityParameters::geom_local_scale, sigma_Geom is the median of the
 * features' own sigmas). */
struct SimilarityScales {
  float sigma_rgb = 0.0f;
  float sigma_geom = 0.0f;
};

/** \brief S = exp(-D) (Eq. 2), with the similarities below 1e-30 (D > 69)
 * set to 0. Such pairs weigh nothing in medoid-shift or MinMaxCut, but
 * subnormal floats (below 1.2e-38, reached at D > 87) make every multiply
 * that touches them 10-100x slower on x86: with the sparse mode's small
 * sigma most of S was subnormal and the medoid-shift product took 360 ms
 * instead of 1 ms for 300 features. */
void
similarityFromDistance (const Eigen::Ref<const Eigen::MatrixXf>& distance,
                        Eigen::Ref<Eigen::MatrixXf> similarity);

/** \brief Builds D and S of Eq. 2 (see PairwiseSimilarity) into \a distance and
 * \a similarity (n x n, storage owned by the caller so it can be reused).
 * \a distance may alias \a d_geom2. */
SimilarityScales
computePairwiseSimilarity (const Eigen::Ref<const Eigen::MatrixXf>& d_rgb,
                           const Eigen::Ref<const Eigen::MatrixXf>& d_geom2,
                           const SimilarityParameters& params,
                           Eigen::Ref<Eigen::MatrixXf> distance,
                           Eigen::Ref<Eigen::MatrixXf> similarity);

/** \brief Builds S and D of Eq. 2 from the chi-squared distances \a d_rgb and
 * Eq. 1's squared relative distances \a d_geom2 (both symmetric n x n).
 */
PairwiseSimilarity
computePairwiseSimilarity (const Eigen::MatrixXf& d_rgb,
                           const Eigen::MatrixXf& d_geom2,
                           const SimilarityParameters& params);

} // namespace live_cluster
} // namespace pcl
