/*
 * pcl_live_cluster - a generated stream of keyframe clusterings over a long
 * camera path, for the global stage at scale (no rendering: the co-occurrence
 * graph, MCL and ids only see which features share a keyframe cluster).
 */
#pragma once

#include <cstdint>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Parameters of makeKeyframeStream. */
struct KeyframeStreamParameters {
  /** Keyframes (a 3000-frame sequence at the kitchen's 7.7 frames per
   * keyframe is about 400). */
  int keyframes = 400;
  /** The camera moves this many objects per keyframe along a row of objects
   * (0.5: each object stays in view for about 2 * window keyframes). */
  double objects_per_keyframe = 0.5;
  /** Objects in view at once. */
  int window = 8;
  /** Features per object (uniform in [min, max]). */
  int min_object_features = 25;
  int max_object_features = 60;
  /** Features observed per keyframe (at most). */
  int features_per_keyframe = 300;
  /** Per keyframe and feature: tracking lost, the feature comes back with a
   * new id (the map then grows as a tracker's does). */
  double new_id_probability = 0.05;
  /** Keyframe-stage noise: an object split in two clusters, two neighbouring
   * objects merged, a feature in a random cluster of the keyframe. */
  double split_probability = 0.15;
  double merge_probability = 0.1;
  double stray_probability = 0.03;
  /** Random seed. */
  unsigned int seed = 1;
};

/** \brief One keyframe of the stream. */
struct StreamKeyframe {
  std::vector<std::uint64_t> ids;    ///< feature ids
  std::vector<int> labels;           ///< keyframe cluster of each feature
  std::vector<std::int64_t> objects; ///< true object of each feature
};

/** \brief The stream: keyframe clusterings of objects along a camera path,
 * deterministic for a seed. */
std::vector<StreamKeyframe>
makeKeyframeStream (const KeyframeStreamParameters& params);
} // namespace live_cluster
} // namespace pcl
