/*
 * pcl_live_cluster - the agglomerative step of Angeli & Davison, BMVC 2010,
 * sections 2.1.2 and 2.1.3: MinMaxCut linkage (Ding et al., ICDM 2001)
 * merging of the medoid-shift clusters, with the level chosen by the Akaike
 * Information Criterion (Eqs. 3 and 4).
 */
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <utility>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief One level of the merge hierarchy. */
struct AgglomerationLevel {
  /** k_n: number of clusters at this level. */
  int num_clusters = 0;
  /** -ln(L_n) of Eq. 4: sum over clusters C and members i of -ln s(i, medoid(C)). */
  double residual = 0.0;
  /** AIC_n = 2 beta k_n - 2 ln(L_n) (Eq. 3 with the paper's scaling beta). */
  double aic = 0.0;
  /** MinMaxCut linkage l(A, B) = sc(A, B) / (sc(A, A) sc(B, B)) of the merge
   * that led to this level (0 at level 0). */
  double linkage = 0.0;
  /** Normalised association of the two clusters merged into this level,
   * sc(A, B) / sqrt (sc(A, A) sc(B, B)) (0 at level 0): the mean similarity
   * between A and B relative to the geometric mean of their mean internal
   * similarities. It does not change when S is scaled or the clusters are
   * replicated, and lies in [0, 1] for a positive semi-definite S; two
   * clusters that only share pairs cut by a DepthEdgeTerm get about e^-penalty. */
  double association = 0.0;
  /** Points of the cluster the merge into this level made, and of the
   * smaller of the two clusters merged (0 at level 0). */
  int merged_size = 0, smaller_size = 0;
};

/** \brief The merge hierarchy and the level the AIC picked. */
struct AgglomerationResult {
  /** Labels of the points (0 .. k-1) at the chosen level; clusters numbered in
   * order of their smallest member. */
  std::vector<int> labels;
  /** Medoid (point index) of each cluster of the chosen level. */
  std::vector<int> medoids;
  /** levels[l]: the hierarchy after l merges; levels[0] is the input. */
  std::vector<AgglomerationLevel> levels;
  /** Index into \a levels of the level returned in \a labels. */
  std::size_t chosen_level = 0;
  /** merges[l] = (a, b): the merge leading from level l to l + 1, as initial
   * cluster ids; the merged cluster keeps the smaller id a. */
  std::vector<std::pair<int, int>> merges;
  /** The initial labels (medoid-shift basins). */
  std::vector<int> initial_labels;

  /** \brief Labels of the points at any level of the hierarchy (same
   * numbering rule as \a labels). */
  std::vector<int>
  labelsAtLevel (std::size_t level) const;
};

/** \brief How the level of the merge hierarchy is chosen. */
enum class LevelSelection {
  /** The paper's AIC (Eqs. 3, 4): lowest 2 beta k_n + 2 residual_n. Its
   * penalty does not scale with the residual's units, so the level it picks
   * depends on the number of features and on sigma. */
  Aic,
  /** Scale-free stop: merge until the next merge would raise the residual by
   * more than merge_cost_fraction of the one-cluster residual. Both sides are
   * in the residual's units, so rescaling D or doubling the features leaves
   * the choice unchanged. */
  MergeCost,
  /** Scale-free stop on the merge itself (an extension of section 2.1.3 for
   * dense keyframes): merge, in MinMaxCut order, only pairs of clusters whose
   * normalised association (AgglomerationLevel::association) is at least
   * min_association, and stop when none is left (see agglomerateMinMaxCut;
   * the plain MinMaxCut order favours small clusters, so stopping at its
   * first weak merge stops too early). The association is a ratio of mean
   * similarities, so it does not depend on sigma's units, on the number of
   * features or on cluster sizes. With a DepthEdgeTerm, clusters joined only
   * through cut pairs have an association of about e^-penalty, orders of
   * magnitude below the pairs of one surface: the natural place to stop. */
  Association,
  /** Scale-free stop for sparse keyframes (features and image, no depth
   * between them; an extension of section 2.1.3): merge, in the paper's
   * MinMaxCut order, up to the costliest merge of the hierarchy (the largest
   * rise of the residual of Eq. 4, which is not made), or up to an earlier
   * merge of two clusters whose normalised association
   * (AgglomerationLevel::association) is below min_association, i.e. that
   * share almost no similarity. The largest rise is relative to the other
   * merges of the same keyframe, so the choice does not depend on the
   * residual's units, and unlike MergeCost it never runs on to one cluster
   * when all merges are cheap against the one-cluster residual. At least
   * two clusters are kept when medoid-shift gives two or more. */
  CostliestMerge,
  /** Scale-free stop for sparse keyframes on many objects (an extension of
   * section 2.1.3): merge, in the paper's MinMaxCut order, up to the first
   * merge whose rise of the residual of Eq. 4 per point of the merged cluster
   * exceeds point_cost, not counting merges whose smaller cluster has fewer
   * than small_cluster_fraction of the points. The rise per point is the mean
   * distance D (in units of sigma^2, so independent of the residual's units)
   * the merge adds: small within an object, large between two objects, and
   * unlike the costliest merge of CostliestMerge it does not depend on how
   * many objects the keyframe holds. */
  PointCost
};

/** \brief Parameters of the level choice. */
struct LevelSelectionParameters {
  LevelSelection method = LevelSelection::Aic;
  /** beta of the AIC (paper: 5). */
  double beta = 5.0;
  /** For MergeCost: largest accepted merge cost as a fraction of the
   * residual of the single cluster (default 0.2, chosen on the mOSD learn
   * scenes). */
  double merge_cost_fraction = 0.2;
  /** For Association and CostliestMerge: smallest normalised association of
   * a merge that is still made (see LevelSelection::Association and
   * LevelSelection::CostliestMerge). */
  double min_association = 0.1;
  /** For Association: clusters of fewer than this fraction of the points may
   * merge whatever their association (default 0: none). A few features cut
   * from all others (on a silhouette, in a depth hole) are no evidence of an
   * object; MinMaxCut then joins them to the cluster they are most linked to. */
  double small_cluster_fraction = 0.0;
  /** For PointCost: largest rise of the residual per point of the merged
   * cluster that is still merged (see LevelSelection::PointCost). */
  double point_cost = 1.0;
};

/** \brief The level of \a levels that \a params choose. For Association: the
 * level before the first merge of association below min_association, which is
 * the level agglomerateMinMaxCut chooses when small_cluster_fraction is 0.
 * For CostliestMerge: the level before the first merge of association below
 * min_association or before the costliest merge (its first occurrence),
 * whichever comes first. */
std::size_t
selectLevel (const std::vector<AgglomerationLevel>& levels,
             const LevelSelectionParameters& params);

/** \brief As below, with the level chosen by \a selection. With
 * LevelSelection::Association the merges follow the MinMaxCut linkage among
 * the pairs of association >= min_association (or with a cluster under
 * small_cluster_fraction of the points); the level where none is left is
 * chosen, and the hierarchy goes on to one cluster in plain MinMaxCut order.
 * The other selections leave the merge order of the paper unchanged. */
AgglomerationResult
agglomerateMinMaxCut (const Eigen::Ref<const Eigen::MatrixXf>& S,
                      const Eigen::Ref<const Eigen::MatrixXf>& D,
                      const std::vector<int>& initial_labels,
                      int num_initial,
                      const LevelSelectionParameters& selection);

/** \brief Agglomerates the clusters \a initial_labels (0 .. num_initial-1)
 * by repeatedly merging the pair with the highest MinMaxCut linkage
 * l(A, B) = sc(A, B) / (sc(A, A) sc(B, B)), sc(A, B) = sum_{i in A, j in B} s(i, j),
 * until one cluster is left, and returns the level with the lowest
 * AIC_n = 2 beta k_n + 2 sum_C sum_{i in C} D(i, medoid(C)), where
 * D = -ln S and medoid(C) is the member with the smallest sum of D to the
 * others. Ties (linkage, medoid, AIC) go to the smaller index / earlier level.
 * \param[in] S similarity matrix (Eq. 2), n x n
 * \param[in] D distance matrix, -ln S
 * \param[in] beta weight of the number of clusters in the AIC (paper: 5)
 */
AgglomerationResult
agglomerateMinMaxCut (const Eigen::Ref<const Eigen::MatrixXf>& S,
                      const Eigen::Ref<const Eigen::MatrixXf>& D,
                      const std::vector<int>& initial_labels,
                      int num_initial,
                      double beta);

} // namespace live_cluster
} // namespace pcl
