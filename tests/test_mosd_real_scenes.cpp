// Keyframe clustering on real organized Kinect scenes (mOSD learn split).
#include "test_support.h"
#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/evaluation/mosd.h>
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>

#include <map>

namespace plc = pcl::live_cluster;

namespace {
struct SceneRun {
  pcl::PointCloud<pcl::PointXYZRGBL>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZRGBL>};
  pcl::IndicesPtr features{new pcl::Indices};
  std::vector<pcl::PointIndices> clusters;
  std::vector<std::int64_t> truth;     // per-object label per feature
  std::vector<std::int64_t> predicted; // cluster per feature
  std::size_t levels = 0;
  plc::KeyframeClustering<pcl::PointXYZRGBL> kc;
};

void
run (const std::string& file, SceneRun& r, bool dense = false)
{
  if (dense)
    r.kc.setParameters (plc::KeyframeClusteringParameters::dense());
  plc::KeyframeFileInfo info;
  std::string error;
  ASSERT_TRUE (plc::loadKeyframePCD (file, *r.cloud, info, error)) << error;
  ASSERT_TRUE (info.has_label);
  *r.features =
      plc::detectOrganizedFeatures (*r.cloud, plc::FeatureDetectionParameters());
  ASSERT_GT (r.features->size(), 20u) << file;
  r.kc.setInputCloud (r.cloud);
  r.kc.setIndices (r.features);
  r.kc.extract (r.clusters);
  std::map<pcl::index_t, std::int64_t> label;
  for (std::size_t c = 0; c < r.clusters.size(); ++c)
    for (const auto i : r.clusters[c].indices)
      label[i] = static_cast<std::int64_t> (c);
  for (const auto i : *r.features) {
    r.truth.push_back (plc::mosdObjectLabel ((*r.cloud)[i].label));
    r.predicted.push_back (label.at (i));
  }
  r.levels = r.kc.getAgglomeration().levels.size();
}

// The best ARI over the levels of the run's hierarchy.
double
bestLevelAri (const SceneRun& r)
{
  double b = -1.0;
  for (std::size_t l = 0; l < r.levels; ++l) {
    std::map<pcl::index_t, std::int64_t> label;
    const auto cl = r.kc.getClustersAtLevel (l);
    for (std::size_t c = 0; c < cl.size(); ++c)
      for (const auto k : cl[c].indices)
        label[k] = static_cast<std::int64_t> (c);
    std::vector<std::int64_t> p;
    for (const auto k : *r.features)
      p.push_back (label.at (k));
    b = std::max (b, plc::adjustedRandIndex (r.truth, p));
  }
  return b;
}

// Share of features whose cluster's majority (table or object) is their own.
double
tableObjectPurity (const SceneRun& r)
{
  std::map<std::int64_t, std::pair<int, int>> counts; // cluster -> (table, object)
  for (std::size_t i = 0; i < r.truth.size(); ++i)
    (r.truth[i] == 1 ? counts[r.predicted[i]].first : counts[r.predicted[i]].second)++;
  int agree = 0;
  for (const auto& c : counts)
    agree += std::max (c.second.first, c.second.second);
  return static_cast<double> (agree) / static_cast<double> (r.truth.size());
}
} // namespace

TEST (MosdRealScenes, ClustersSeparateTheTableFromTheObjects)
{
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  // Every scene with at least 10 features on the table and 10 on objects.
  int tested = 0;
  for (int i = 0; i < 45; ++i) {
    const std::string scene = "learn" + std::to_string (i) + ".pcd";
    SceneRun r;
    run (dir + "/" + scene, r);
    int table = 0;
    for (const auto t : r.truth)
      table += t == 1;
    if (table < 10 || table > static_cast<int> (r.truth.size()) - 10)
      continue;
    ++tested;
    EXPECT_GE (tableObjectPurity (r), 0.9)
        << scene << ": clusters mix table and objects";
    EXPECT_GT (r.clusters.size(), 1u);
    // Not trivially pure: clusters hold several features each on average.
    EXPECT_GE (r.truth.size(), 4 * r.clusters.size()) << scene;
    EXPECT_EQ (r.kc.getAppearanceSource(), plc::AppearanceSource::OrganizedCloud);
  }
  EXPECT_GE (tested, 10);
}

TEST (MosdRealScenes, PaperDefaultsReproduceTheIndependentImplementation)
{
  // The independent implementation of section 2.1 gives on the 45 learn
  // scenes 18.7 clusters per scene (3.5 objects), mean ARI 0.13, and 0.85 for
  // the best level of the same hierarchy: the defaults over-segment, the tree
  // is good. Ours must land near those figures.
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  double clusters = 0.0, ari = 0.0, best = 0.0;
  int scenes = 0;
  for (int i = 0; i < 45; ++i) {
    SceneRun r;
    run (dir + "/learn" + std::to_string (i) + ".pcd", r);
    clusters += static_cast<double> (r.clusters.size());
    ari += plc::adjustedRandIndex (r.truth, r.predicted);
    best += bestLevelAri (r);
    ++scenes;
  }
  clusters /= scenes;
  ari /= scenes;
  best /= scenes;
  RecordProperty ("mean_clusters", std::to_string (clusters));
  RecordProperty ("mean_ari", std::to_string (ari));
  RecordProperty ("mean_best_level_ari", std::to_string (best));
  std::cout << "mOSD learn, paper defaults: " << clusters << " clusters, ARI " << ari
            << ", best level ARI " << best << std::endl;
  EXPECT_NEAR (clusters, 18.7, 2.5);
  EXPECT_NEAR (ari, 0.13, 0.05);
  EXPECT_NEAR (best, 0.85, 0.06);
}

TEST (MosdRealScenes, DenseModeChoosesNearlyTheBestLevel)
{
  // Dense mode (DepthEdgeTerm, level by the association of the merges): on
  // the 45 learn scenes measured mean ARI 0.914 with 4.0 clusters per scene
  // (3.5 objects) against 0.94 for the best level of its hierarchy; the
  // previous AIC level choice (beta 40) gave 0.87 (README, mOSD table).
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  double clusters = 0.0, ari = 0.0, best = 0.0;
  int scenes = 0, far_off = 0;
  for (int i = 0; i < 45; ++i) {
    SceneRun r;
    run (dir + "/learn" + std::to_string (i) + ".pcd", r, true);
    EXPECT_EQ (r.kc.getLevelSelection(), plc::LevelSelection::Association);
    clusters += static_cast<double> (r.clusters.size());
    const double a = plc::adjustedRandIndex (r.truth, r.predicted),
                 b = bestLevelAri (r);
    EXPECT_LE (a, b + 1e-12) << "learn" << i
                             << ": the chosen level is one of the hierarchy's";
    far_off += a < b - 0.2;
    ari += a;
    best += b;
    ++scenes;
  }
  clusters /= scenes;
  ari /= scenes;
  best /= scenes;
  RecordProperty ("dense_mean_clusters", std::to_string (clusters));
  RecordProperty ("dense_mean_ari", std::to_string (ari));
  RecordProperty ("dense_mean_best_level_ari", std::to_string (best));
  std::cout << "mOSD learn, dense mode: " << clusters << " clusters, ARI " << ari
            << ", best level ARI " << best << ", " << far_off
            << " scenes more than 0.2 below their best level" << std::endl;
  EXPECT_GE (ari, 0.905);
  // Nearly the best level: within 0.05 of the per-scene best on average
  // (measured 0.922 against 0.964 since the occluder bridging raised the best
  // level more than the chosen one; 0.916 against 0.948 before), and far from
  // it (0.2 of ARI) on few scenes (measured 3 of 45).
  EXPECT_GE (ari, best - 0.05);
  EXPECT_LE (far_off, 5);
  EXPECT_NEAR (clusters, 4.0, 0.5);
}

TEST (MosdRealScenes, CostliestMergeStopsBeforeTheLargestRiseOrAWeakMerge)
{
  // The level choice of the sparse mode on a hand-made hierarchy (no data
  // needed): residual rises 1, 1, 8, 1, 1; the costliest merge leads to level 3.
  std::vector<plc::AgglomerationLevel> levels (6);
  const double residual[] = {0.0, 1.0, 2.0, 10.0, 11.0, 12.0};
  for (std::size_t l = 0; l < levels.size(); ++l) {
    levels[l].num_clusters = static_cast<int> (levels.size() - l);
    levels[l].residual = residual[l];
    levels[l].association = l > 0 ? 0.5 : 0.0;
  }
  plc::LevelSelectionParameters selection;
  selection.method = plc::LevelSelection::CostliestMerge;
  selection.min_association = 1e-5;
  EXPECT_EQ (plc::selectLevel (levels, selection), 2u);
  // Scaling the residual (sigma's units) changes nothing.
  for (auto& level : levels)
    level.residual *= 100.0;
  EXPECT_EQ (plc::selectLevel (levels, selection), 2u);
  // An earlier merge of clusters that share almost no similarity stops first.
  levels[2].association = 1e-7;
  EXPECT_EQ (plc::selectLevel (levels, selection), 1u);
  // Cheap merges after the costliest one are not made (no run-on to one cluster).
  levels[2].association = 0.5;
  levels[4].residual = levels[3].residual;
  EXPECT_EQ (plc::selectLevel (levels, selection), 2u);
  // No merge: the input level.
  levels.resize (1);
  EXPECT_EQ (plc::selectLevel (levels, selection), 0u);
}

TEST (MosdRealScenes, SparseModeBeatsTheFeatureOnlyBaselines)
{
  // Sparse mode (features + image, no depth between features; level before
  // the costliest merge or a merge of association < 1e-5): on the 45 learn
  // scenes measured mean ARI 0.794 with 7.0 clusters per scene (3.5 objects);
  // the feature-only baselines give 0.70 (3D single linkage at 5 cm) and 0.69
  // (position + patch-mean colour), the former merge-cost stop 0.745.
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  double clusters = 0.0, ari = 0.0;
  int scenes = 0;
  for (int i = 0; i < 45; ++i) {
    SceneRun r;
    r.kc.setParameters (plc::KeyframeClusteringParameters::sparse());
    run (dir + "/learn" + std::to_string (i) + ".pcd", r);
    EXPECT_EQ (r.kc.getLevelSelection(), plc::LevelSelection::CostliestMerge);
    // The stop is never past the costliest merge: at least two clusters
    // whenever medoid-shift gave two or more.
    if (r.kc.getMedoidShiftClusters().size() > 1) {
      EXPECT_GE (r.clusters.size(), 2u) << i;
    }
    clusters += static_cast<double> (r.clusters.size());
    ari += plc::adjustedRandIndex (r.truth, r.predicted);
    ++scenes;
  }
  clusters /= scenes;
  ari /= scenes;
  RecordProperty ("sparse_mean_clusters", std::to_string (clusters));
  RecordProperty ("sparse_mean_ari", std::to_string (ari));
  std::cout << "mOSD learn, sparse mode: " << clusters << " clusters, ARI " << ari
            << std::endl;
  EXPECT_GE (ari, 0.78);
  EXPECT_NEAR (clusters, 7.0, 0.7);
}
