/*
 * pcl_live_cluster - medoid-shift (Sheikh, Khan & Kanade, "Mode-seeking by
 * Medoidshifts", ICCV 2007), the divisive step of Angeli & Davison, BMVC 2010,
 * section 2.1.1.
 */
#pragma once

#include <Eigen/Core>

#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Modes and basins found by medoid-shift. */
struct MedoidShiftResult {
  /** For each point, the index (into \a modes) of the mode its successors lead to. */
  std::vector<int> labels;
  /** The fixed points (modes), ascending point index; cluster c is the basin of
   * modes[c]. */
  std::vector<int> modes;
  /** For each point, its successor argmin_j sum_k D(j, k) S(k, i). */
  std::vector<int> successors;
};

/** \brief Medoid-shift on the pairwise distances \a D and similarities \a S
 * (both n x n, symmetric). Each point i moves to the point j minimising
 * sum_k D(j, k) S(k, i): one matrix product D * S, computed once. Following
 * successors reaches a fixed point (a mode); its basin is a cluster. Ties
 * go to the smaller index and a cycle of successors (possible only through
 * rounding) takes its smallest member as mode, so the result is
 * deterministic.
 */
MedoidShiftResult
medoidShift (const Eigen::Ref<const Eigen::MatrixXf>& D,
             const Eigen::Ref<const Eigen::MatrixXf>& S);

/** \brief As above, with the n x n product stored in \a workspace (caller's
 * storage, reused across calls). */
MedoidShiftResult
medoidShift (const Eigen::Ref<const Eigen::MatrixXf>& D,
             const Eigen::Ref<const Eigen::MatrixXf>& S,
             Eigen::Ref<Eigen::MatrixXf> workspace);

/** \brief The modes reached from given \a successors (as medoidShift does). */
MedoidShiftResult
medoidShiftFromSuccessors (const std::vector<int>& successors);

} // namespace live_cluster
} // namespace pcl
