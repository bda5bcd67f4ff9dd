/*
 * pcl_live_cluster - parameters of KeyframeClustering (Angeli & Davison, "Live
 * Feature Clustering in Video Using Appearance and 3D Geometry", BMVC 2010,
 * section 2.1) with the paper's values and the project's two other modes.
 */
#pragma once

#include <pcl_live_cluster/keyframe/appearance.h>
#include <pcl_live_cluster/keyframe/extensions/depth_edge_parameters.h>
#include <pcl_live_cluster/keyframe/feature_similarity.h>
#include <pcl_live_cluster/keyframe/min_max_cut_agglomeration.h>

#include <cstddef>

namespace pcl {
namespace live_cluster {
/** \brief Every parameter of KeyframeClustering. Default-constructed: the
 * paper's method (section 2.1 and 3: 15 px patches of 16 bins per channel,
 * alpha 10, sigma 0.4 of the range, level by the AIC with beta 5), the same
 * as paper (). sparse () and dense () are the project's modes, chosen on the
 * 45 mOSD learn scenes (README, "Sparse mode" and "Dense mode").
 *
 * \code
 * kc.setParameters (pcl::live_cluster::KeyframeClusteringParameters::dense ());
 * \endcode
 */
struct KeyframeClusteringParameters {
  /** Side of the square patch around a feature (paper: 15, pixels). */
  int patch_size = 15;
  /** Histogram bins per colour channel (paper: 16). */
  int bins_per_channel = 16;
  /** Extra weight of geometry, alpha of Eq. 2 (paper: 10, unitless). */
  float alpha = 10.0f;
  /** sigma_RGB and sigma_Geom as a fraction of the range of dRGB and dGeom
   * over the keyframe's pairs (section 3; paper: 0.4). */
  float sigma_fraction = 0.4f;
  /** When positive, sigma_Geom itself, a fraction of depth (dGeom of Eq. 1 is
   * relative), instead of sigma_fraction of dGeom's range (not in the paper;
   * default 0: the range). 0.1 holds sparse mode on whole frames (walls and
   * a floor around the table: 0.76 against 0.61) but splits wide surfaces (an
   * unorganized scan 0.42 -> 0.10 per point, the 7-Scenes kitchen 14 -> 37
   * persistent clusters; docs/experiments.md, 2026-12-17): an option. */
  float sigma_geom = 0.0f;
  /** When positive (and sigma_geom is 0): sigma_Geom from each feature's
   * geom_neighbours-th nearest feature (SimilarityParameters::geom_neighbours;
   * not in the paper; default 0: off). */
  int geom_neighbours = 0;
  /** SimilarityParameters::geom_neighbour_quantile (default 0.5). */
  float geom_neighbour_quantile = 0.5f;
  /** SimilarityParameters::geom_neighbour_factor (default 1.5). */
  float geom_neighbour_factor = 1.5f;
  /** SimilarityParameters::geom_local_scale (default false). */
  bool geom_local_scale = false;
  /** How the level of the merge hierarchy is chosen (paper: the AIC of
   * Eqs. 3, 4; the others are the project's, see LevelSelection). */
  LevelSelection level_selection = LevelSelection::Aic;
  /** Weight of the number of clusters in the AIC, beta of Eq. 3 (paper: 5). */
  double beta = 5.0;
  /** LevelSelection::MergeCost: largest merge cost, fraction of the
   * one-cluster residual (not in the paper; default 0.2). */
  double merge_cost_fraction = 0.2;
  /** LevelSelection::Association and CostliestMerge: smallest normalised
   * association of a merge still made (not in the paper; default 0.1). */
  double min_association = 0.1;
  /** LevelSelection::Association: clusters under this fraction of the
   * features merge whatever their association (not in the paper; default 0). */
  double small_cluster_fraction = 0.0;
  /** LevelSelection::PointCost: largest rise of the residual per point of the
   * merged cluster, units of sigma^2 (not in the paper; default 1). */
  double point_cost = 1.0;
  /** Largest number of features extract accepts (not in the paper; default
   * 5000): memory and time grow with the square. */
  std::size_t max_features = 5000;
  /** Whether a DepthEdgeTerm with depth_edge adds to D after Eq. 2 (not in the
   * paper, which has sparse points only; default false, true in dense ()). */
  bool use_depth_edges = false;
  /** Parameters of that DepthEdgeTerm (its defaults). */
  DepthEdgeTermParameters depth_edge;

  /** \brief The paper's method, section 2.1 (the default-constructed struct). */
  static KeyframeClusteringParameters
  paper ()
  {
    return {};
  }
  /** \brief Sparse mode, for features + image without depth between the
   * features (a monocular SLAM map): alpha 10, sigma 0.175 of the range,
   * level by LevelSelection::CostliestMerge with min_association 1e-5.
   * Chosen on the 45 mOSD learn scenes (300 GFTT features) over alpha
   * {3, 5, 10, 20, 30} x sigma {0.1 ... 0.3} x min_association
   * {1e-9 ... 1e-3}: mean ARI 0.79 with 7.0 clusters per scene, against 0.13
   * for the paper's defaults; cross-validated 0.78 / 0.79 (README, "Sparse
   * mode"). Neighbouring values stay within 0.025 of it. sigma_Geom from the
   * features' neighbourhoods (geom_neighbours 7, quantile 0.6, factor 1.75)
   * holds on whole frames and many-object scenes but splits densely sampled
   * objects: an option (docs/experiments.md, 2026-12-17, "sparse sigma_Geom
   * from the features' neighbourhoods"). */
  static KeyframeClusteringParameters
  sparse ()
  {
    KeyframeClusteringParameters p;
    p.alpha = 10.0f;
    p.sigma_fraction = 0.175f;
    p.level_selection = LevelSelection::CostliestMerge;
    p.min_association = 1e-5;
    return p;
  }
  /** \brief Dense mode, for organized RGB-D keyframes: Eq. 2 with a
   * DepthEdgeTerm (its defaults) and the level chosen by the normalised
   * association of each merge (LevelSelection::Association, 0.5, clusters
   * under 2 % of the features merging regardless) instead of the AIC. The
   * depth-edge term separates objects that touch in 3D, so geometry and
   * colour weigh less than in the paper (alpha 1, sigma 1.5) and only tie
   * the features of one surface. Mean ARI on the learn scenes 0.91 (AIC with
   * beta 40: 0.87); tuned on the even-numbered scenes and scored on the odd
   * ones and vice versa, 0.90 (AIC: 0.83). beta 40 is for
   * LevelSelection::Aic, the previous dense stop. */
  static KeyframeClusteringParameters
  dense ()
  {
    KeyframeClusteringParameters p;
    p.alpha = 1.0f;
    p.sigma_fraction = 1.5f;
    p.level_selection = LevelSelection::Association;
    p.min_association = 0.5;
    p.small_cluster_fraction = 0.02;
    p.beta = 40.0;
    p.use_depth_edges = true;
    return p;
  }

  /** \brief The fields of the histogram step (appearance.h). */
  HistogramParameters
  histogram () const
  {
    HistogramParameters h;
    h.patch_size = patch_size;
    h.bins_per_channel = bins_per_channel;
    return h;
  }
  /** \brief The fields of Eq. 2 (feature_similarity.h). */
  SimilarityParameters
  similarity () const
  {
    SimilarityParameters s;
    s.alpha = alpha;
    s.sigma_fraction = sigma_fraction;
    s.sigma_geom = sigma_geom;
    s.geom_neighbours = geom_neighbours;
    s.geom_neighbour_quantile = geom_neighbour_quantile;
    s.geom_neighbour_factor = geom_neighbour_factor;
    s.geom_local_scale = geom_local_scale;
    return s;
  }
  /** \brief The fields of the level choice (min_max_cut_agglomeration.h). */
  LevelSelectionParameters
  selection () const
  {
    LevelSelectionParameters l;
    l.method = level_selection;
    l.beta = beta;
    l.merge_cost_fraction = merge_cost_fraction;
    l.min_association = min_association;
    l.small_cluster_fraction = small_cluster_fraction;
    l.point_cost = point_cost;
    return l;
  }
};
} // namespace live_cluster
} // namespace pcl
