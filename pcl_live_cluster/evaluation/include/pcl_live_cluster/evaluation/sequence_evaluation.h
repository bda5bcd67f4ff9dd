/*
 * pcl_live_cluster - scoring finished sequence runs against per-feature
 * ground truth, over time, and against each other (the paper's consistency
 * experiment of Figure 3: the same scene browsed with different motions).
 */
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief What a run of pcl_live_cluster_sequence left in its output folder. */
struct SequenceRunResult {
  /** Feature id -> persistent cluster id (map_features.csv). */
  std::map<std::uint64_t, std::uint32_t> clusters;
  /** Feature id -> mean world position (map_features.csv). */
  std::map<std::uint64_t, Eigen::Vector3d> positions;
  /** Per keyframe, in name order: feature id -> keyframe cluster (keyframes/NAME.csv).
   */
  std::vector<std::map<std::uint64_t, int>> keyframes;
  /** Stability of every global run after the first (timings.csv). */
  std::vector<double> stability;
};

/** \brief Reads map_features.csv, keyframes/NAME.csv and timings.csv of \a dir
 * (the run output readers of pcl_live_cluster/io/run_output.h; a run without
 * timings.csv has no stability figures).
 * \return false with \a error naming the file (and line) and the problem. */
bool
loadSequenceRun (const std::string& dir,
                 SequenceRunResult& run,
                 std::string* error = nullptr);

/** \brief Scores of one run against ground truth. */
struct SequenceScore {
  std::size_t features = 0;    ///< map features with a ground-truth object
  double ari = 0.0, nmi = 0.0; ///< persistent clusters vs objects
  std::size_t clusters = 0;    ///< persistent clusters among those features
  std::size_t objects = 0;
  double keyframe_ari = 0.0; ///< mean over keyframes of the keyframe clusters' ARI
  double keyframe_nmi = 0.0;
  double mean_stability =
      1.0; ///< mean share of features keeping their id between results
  /** Per object with at least 5 map features, the best IoU of its features
   * with one persistent cluster (|O n C| / |O u C| over the scored
   * features): the mean of these, and how many objects reach 0.8, i.e. are
   * one persistent cluster. */
  double mean_best_iou = 0.0;
  std::size_t objects_scored = 0;
  std::size_t objects_recovered = 0;
};

/** \brief Ground truth of a feature from its world position; values <= 0
 * mean "unknown" (the feature is left out). */
using TruthFunction = std::function<int (const Eigen::Vector3d& position)>;

/** \brief Scores \a run against \a truth. */
SequenceScore
scoreSequenceRun (const SequenceRunResult& run, const TruthFunction& truth);

/** \brief Agreement (ARI) of two runs' persistent clusters on the features
 * they share, matched by position: each feature of \a b is paired with the
 * nearest feature of \a a within \a tolerance metres (one-to-one, greedy by
 * distance). \a shared receives the number of pairs. */
double
crossRunAgreement (const SequenceRunResult& a,
                   const SequenceRunResult& b,
                   double tolerance,
                   std::size_t* shared = nullptr);

} // namespace live_cluster
} // namespace pcl
