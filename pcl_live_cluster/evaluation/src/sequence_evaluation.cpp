#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/evaluation/sequence_evaluation.h>
#include <pcl_live_cluster/io/run_output.h>

#include <algorithm>
#include <filesystem>
#include <set>

namespace pcl {
namespace live_cluster {
namespace fs = std::filesystem;

bool
loadSequenceRun (const std::string& dir, SequenceRunResult& run, std::string* error)
{
  run = SequenceRunResult();
  const std::string map_csv = (fs::path (dir) / "map_features.csv").string();
  std::error_code ec;
  if (!fs::exists (map_csv, ec)) {
    if (error)
      *error =
          map_csv + ": cannot open (not a pcl_live_cluster_sequence output folder?)";
    return false;
  }
  std::vector<MapFeatureRow> map;
  std::vector<KeyframeLabels> keyframes;
  if (!readMapFeatures (map_csv, map, error) ||
      !readKeyframeLabelsFolder (dir, keyframes, error))
    return false;
  for (const auto& r : map) {
    run.clusters[r.id] = r.cluster;
    run.positions[r.id] = r.position;
  }
  for (const auto& kf : keyframes) {
    std::map<std::uint64_t, int> labels;
    for (std::size_t k = 0; k < kf.ids.size(); ++k)
      labels[kf.ids[k]] = kf.labels[k];
    run.keyframes.push_back (labels);
  }
  // Without timings.csv the run has no stability figures (as before the
  // reader was shared); a timings.csv that is there must be whole.
  const std::string timings_csv = (fs::path (dir) / "timings.csv").string();
  if (!fs::exists (timings_csv, ec))
    return true;
  std::vector<TimingRow> timings;
  if (!readTimings (timings_csv, timings, error))
    return false;
  bool first = true;
  for (const auto& t : timings)
    if (t.type == TimingRow::Type::Global) {
      if (!first)
        run.stability.push_back (t.stability);
      first = false;
    }
  return true;
}

SequenceScore
scoreSequenceRun (const SequenceRunResult& run, const TruthFunction& truth)
{
  SequenceScore s;
  std::map<std::uint64_t, int> object;
  for (const auto& e : run.positions) {
    const int o = truth (e.second);
    if (o > 0)
      object[e.first] = o;
  }
  std::vector<std::int64_t> a, b;
  std::set<std::int64_t> objects, clusters;
  for (const auto& e : run.clusters) {
    const auto it = object.find (e.first);
    if (it == object.end())
      continue;
    a.push_back (it->second);
    b.push_back (e.second);
    objects.insert (it->second);
    clusters.insert (e.second);
  }
  s.features = a.size();
  s.objects = objects.size();
  s.clusters = clusters.size();
  if (!a.empty()) {
    s.ari = adjustedRandIndex (a, b);
    s.nmi = normalizedMutualInformation (a, b);
  }
  {
    // Best IoU per object: the cluster sharing most of its features, scored
    // by intersection over union of the two feature sets.
    // A cluster's size counts all its features, those on no object too, so
    // that a cluster which also takes the table or the background is not
    // an object's cluster.
    std::map<std::int64_t, std::size_t> object_size, cluster_size;
    std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> both;
    for (const auto& e : run.clusters)
      ++cluster_size[e.second];
    for (std::size_t k = 0; k < a.size(); ++k) {
      ++object_size[a[k]];
      ++both[{a[k], b[k]}];
    }
    std::map<std::int64_t, double> best;
    for (const auto& e : both) {
      const auto o = e.first.first, c = e.first.second;
      const double iou =
          static_cast<double> (e.second) /
          static_cast<double> (object_size[o] + cluster_size[c] - e.second);
      best[o] = std::max (best[o], iou);
    }
    for (const auto& e : object_size) {
      if (e.second < 5)
        continue;
      ++s.objects_scored;
      s.mean_best_iou += best[e.first];
      s.objects_recovered += best[e.first] >= 0.8 ? 1 : 0;
    }
    if (s.objects_scored)
      s.mean_best_iou /= static_cast<double> (s.objects_scored);
  }
  std::size_t scored = 0;
  for (const auto& kf : run.keyframes) {
    std::vector<std::int64_t> ka, kb;
    for (const auto& e : kf) {
      const auto it = object.find (e.first);
      if (e.second < 0 || it == object.end())
        continue;
      ka.push_back (it->second);
      kb.push_back (e.second);
    }
    if (ka.size() < 2)
      continue;
    s.keyframe_ari += adjustedRandIndex (ka, kb);
    s.keyframe_nmi += normalizedMutualInformation (ka, kb);
    ++scored;
  }
  if (scored) {
    s.keyframe_ari /= static_cast<double> (scored);
    s.keyframe_nmi /= static_cast<double> (scored);
  }
  if (!run.stability.empty()) {
    s.mean_stability = 0.0;
    for (const double v : run.stability)
      s.mean_stability += v / static_cast<double> (run.stability.size());
  }
  return s;
}

double
crossRunAgreement (const SequenceRunResult& a,
                   const SequenceRunResult& b,
                   double tolerance,
                   std::size_t* shared)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<std::uint32_t> labels_a;
  for (const auto& e : a.clusters) {
    const auto& p = a.positions.at (e.first);
    cloud->push_back (pcl::PointXYZ (static_cast<float> (p.x()),
                                     static_cast<float> (p.y()),
                                     static_cast<float> (p.z())));
    labels_a.push_back (e.second);
  }
  if (shared)
    *shared = 0;
  if (cloud->empty())
    return 0.0;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (cloud);
  // Candidate pairs (distance, b feature, a index), taken greedily one-to-one.
  std::vector<std::tuple<float, std::uint64_t, int>> candidates;
  for (const auto& e : b.clusters) {
    const auto& p = b.positions.at (e.first);
    pcl::Indices idx;
    std::vector<float> d2;
    if (tree.nearestKSearch (pcl::PointXYZ (static_cast<float> (p.x()),
                                            static_cast<float> (p.y()),
                                            static_cast<float> (p.z())),
                             1,
                             idx,
                             d2) > 0 &&
        d2[0] <= tolerance * tolerance)
      candidates.emplace_back (d2[0], e.first, idx[0]);
  }
  std::sort (candidates.begin(), candidates.end());
  std::set<int> used;
  std::vector<std::int64_t> la, lb;
  for (const auto& [d2, id_b, ia] : candidates) {
    if (!used.insert (ia).second)
      continue;
    la.push_back (labels_a[static_cast<std::size_t> (ia)]);
    lb.push_back (b.clusters.at (id_b));
  }
  if (shared)
    *shared = la.size();
  return la.size() < 2 ? 0.0 : adjustedRandIndex (la, lb);
}
} // namespace live_cluster
} // namespace pcl
