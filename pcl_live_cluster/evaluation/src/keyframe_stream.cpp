/*
 * pcl_live_cluster - makeKeyframeStream.
 */
#include <pcl_live_cluster/evaluation/keyframe_stream.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace pcl {
namespace live_cluster {
std::vector<StreamKeyframe>
makeKeyframeStream (const KeyframeStreamParameters& params)
{
  std::mt19937 rng (params.seed);
  std::uniform_real_distribution<double> uni (0.0, 1.0);
  const int objects =
      static_cast<int> (std::ceil (params.keyframes * params.objects_per_keyframe)) +
      params.window + 1;
  // Current id of every feature of every object; a lost track gets a new id.
  std::vector<std::vector<std::uint64_t>> current (static_cast<std::size_t> (objects));
  std::uint64_t next_id = 0;
  std::uniform_int_distribution<int> size_of (
      params.min_object_features,
      std::max (params.min_object_features, params.max_object_features));
  for (auto& o : current) {
    o.resize (static_cast<std::size_t> (size_of (rng)));
    for (auto& id : o)
      id = next_id++;
  }

  std::vector<StreamKeyframe> stream;
  stream.reserve (static_cast<std::size_t> (params.keyframes));
  for (int k = 0; k < params.keyframes; ++k) {
    const int first = static_cast<int> (std::floor (k * params.objects_per_keyframe));
    std::vector<std::pair<int, int>> visible; // (object, feature)
    for (int o = first; o < std::min (objects, first + params.window); ++o)
      for (int f = 0;
           f < static_cast<int> (current[static_cast<std::size_t> (o)].size());
           ++f)
        visible.emplace_back (o, f);
    std::shuffle (visible.begin(), visible.end(), rng);
    if (static_cast<int> (visible.size()) > params.features_per_keyframe)
      visible.resize (static_cast<std::size_t> (params.features_per_keyframe));
    std::sort (visible.begin(), visible.end());

    // Keyframe clusters: one per object, split or merged with a neighbour.
    std::vector<int> cluster_of_object (static_cast<std::size_t> (params.window), -1);
    std::vector<int> split_of_object (static_cast<std::size_t> (params.window), -1);
    int clusters = 0;
    for (int w = 0; w < params.window; ++w) {
      if (w > 0 && uni (rng) < params.merge_probability)
        cluster_of_object[static_cast<std::size_t> (w)] =
            cluster_of_object[static_cast<std::size_t> (w - 1)];
      else
        cluster_of_object[static_cast<std::size_t> (w)] = clusters++;
      if (uni (rng) < params.split_probability)
        split_of_object[static_cast<std::size_t> (w)] = clusters++;
    }

    StreamKeyframe kf;
    for (const auto& [o, f] : visible) {
      auto& id = current[static_cast<std::size_t> (o)][static_cast<std::size_t> (f)];
      if (uni (rng) < params.new_id_probability)
        id = next_id++;
      const int w = o - first;
      int label = cluster_of_object[static_cast<std::size_t> (w)];
      const int split = split_of_object[static_cast<std::size_t> (w)];
      if (split >= 0 && (f % 2) == 1)
        label = split;
      if (uni (rng) < params.stray_probability)
        label = static_cast<int> (uni (rng) * clusters) % std::max (1, clusters);
      kf.ids.push_back (id);
      kf.labels.push_back (label);
      kf.objects.push_back (o);
    }
    stream.push_back (std::move (kf));
  }
  return stream;
}
} // namespace live_cluster
} // namespace pcl
