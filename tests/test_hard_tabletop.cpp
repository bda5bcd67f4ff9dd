// Tests of the hard synthetic tabletops (the validation set of the keyframe
// stages beside mOSD) and of the mOSD categories read from a scene's labels.
#include <pcl/common/point_tests.h>

#include <gtest/gtest.h>

#include "test_support.h"
#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/evaluation/mosd.h>
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/depth_degradation.h>
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>
#include <pcl_live_cluster/keyframe/min_max_cut_agglomeration.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <string>

namespace plc = pcl::live_cluster;

namespace {
using Cloud = pcl::PointCloud<pcl::PointXYZRGBL>;

bool
sameCloud (const Cloud& a, const Cloud& b)
{
  if (a.size() != b.size() || a.width != b.width)
    return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool fa = pcl::isXYZFinite (a[i]), fb = pcl::isXYZFinite (b[i]);
    if (fa != fb || a[i].label != b[i].label || a[i].rgba != b[i].rgba ||
        (fa && (a[i].x != b[i].x || a[i].y != b[i].y || a[i].z != b[i].z)))
      return false;
  }
  return true;
}
} // namespace

TEST (HardTabletop, EveryKindRendersAnOrganizedMosdSceneOfItsContent)
{
  plc::DepthDegradation degradation;
  ASSERT_TRUE (plc::parseDepthDegradation ("noise:0.0028+blobs:0.05", degradation));
  std::map<std::string, int> stacked, occluded, many;
  for (const auto kind : plc::allHardTabletopKinds())
    for (std::uint32_t seed = 1; seed <= 2; ++seed) {
      const std::string name =
          plc::hardTabletopKindName (kind) + " " + std::to_string (seed);
      Cloud cloud;
      ASSERT_TRUE (plc::renderHardTabletop (kind, seed, cloud, degradation)) << name;
      ASSERT_EQ (cloud.width, 640u);
      ASSERT_EQ (cloud.height, 480u);
      // mOSD's conventions: camera at the origin, label 0 exactly where there is no
      // point.
      EXPECT_EQ (cloud.sensor_origin_.head<3>().norm(), 0.0f);
      std::size_t valid = 0, table = 0;
      for (const auto& p : cloud) {
        EXPECT_EQ (pcl::isXYZFinite (p), p.label != 0);
        valid += pcl::isXYZFinite (p);
        table += p.label == 1;
        if (p.label > 1) {
          ASSERT_EQ (p.label % 10, 0u);
        }
      }
      EXPECT_GT (valid, cloud.size() / 2) << name;
      EXPECT_GT (table, cloud.size() / 10) << name;
      // The objects the generator made.
      Eigen::Isometry3d pose;
      const auto scene = plc::makeHardTabletop (kind, seed, pose);
      const int made = static_cast<int> (scene.objects().size()) - 1;
      EXPECT_GE (made, kind == plc::HardTabletopKind::Cluttered ? 12 : 5) << name;
      EXPECT_LE (made, 20) << name;
      const auto content = plc::mosdSceneContent (cloud);
      std::cout << name << ": " << made << " objects made, " << content.objects
                << " seen, " << plc::mosdContentCategory (content)
                << (content.stacked ? ", stacked" : "")
                << (content.occluded ? ", occluded" : "") << "\n";
      EXPECT_GE (content.objects, 4) << name;
      if (kind == plc::HardTabletopKind::Stacked) {
        EXPECT_TRUE (content.stacked) << name;
      }
      if (kind == plc::HardTabletopKind::Occluded) {
        EXPECT_TRUE (content.occluded) << name;
      }
      // Deterministic: the same seed, the same scene.
      Cloud again;
      ASSERT_TRUE (plc::renderHardTabletop (kind, seed, again, degradation));
      EXPECT_TRUE (sameCloud (cloud, again)) << name;
    }
  // Other seeds, other scenes.
  Cloud a, b;
  ASSERT_TRUE (plc::renderHardTabletop (
      plc::HardTabletopKind::Stacked, 1, a, plc::DepthDegradation()));
  ASSERT_TRUE (plc::renderHardTabletop (
      plc::HardTabletopKind::Stacked, 2, b, plc::DepthDegradation()));
  EXPECT_FALSE (sameCloud (a, b));
}

// Sparse mode on scenes of 5-20 objects it was not tuned on: sigma_Geom from
// the features' neighbourhoods (an option) against sigma_Geom from the range
// of dGeom (the default), which weighs geometry less the wider the features
// spread (docs/experiments.md, 2026-12-17, "sparse sigma_Geom from the
// features' neighbourhoods": 0.616 against 0.485 on the 40 scenes of `eval
// mosd -synthetic 40`).
TEST (HardTabletop, SparseModeSigmaGeomFromNeighbourhoodsHoldsOnManyObjects)
{
  plc::DepthDegradation degradation;
  ASSERT_TRUE (plc::parseDepthDegradation ("noise:0.0028+blobs:0.05", degradation));
  std::map<std::string, double> mean;
  int scenes = 0;
  for (const auto kind : plc::allHardTabletopKinds())
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      Cloud::Ptr cloud (new Cloud);
      ASSERT_TRUE (plc::renderHardTabletop (kind, seed, *cloud, degradation));
      pcl::IndicesPtr features (new pcl::Indices (
          plc::detectOrganizedFeatures (*cloud, plc::FeatureDetectionParameters())));
      ++scenes;
      for (const std::string method : {"neighbours", "range"}) {
        plc::KeyframeClustering<pcl::PointXYZRGBL> kc (
            plc::KeyframeClusteringParameters::sparse());
        if (method == "neighbours")
          kc.setGeometryNeighbourScale (7, 0.6f, 1.75f);
        kc.setInputCloud (cloud);
        kc.setIndices (features);
        std::vector<pcl::PointIndices> clusters;
        ASSERT_TRUE (kc.extract (clusters));
        std::vector<std::int64_t> truth, found;
        for (std::size_t c = 0; c < clusters.size(); ++c)
          for (const auto i : clusters[c].indices) {
            truth.push_back (plc::mosdObjectLabel ((*cloud)[i].label));
            found.push_back (static_cast<std::int64_t> (c));
          }
        mean[method] += plc::adjustedRandIndex (truth, found);
      }
    }
  for (auto& [method, ari] : mean) {
    ari /= scenes;
    std::cout << "sparse mode, sigma_Geom from the " << method << ": mean ARI " << ari
              << " over " << scenes << " hard tabletops\n";
  }
  // Measured 0.729 against 0.552 on these 12.
  EXPECT_GT (mean["neighbours"], 0.68);
  EXPECT_GT (mean["neighbours"], mean["range"] + 0.1);
}

TEST (MosdSceneContent, ReadsTheLearnCategoriesOnMosdScenes)
{
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  // Per learn category, how many scenes the labels put where.
  std::map<std::string, std::map<std::string, int>> found;
  for (int i = 0; i <= 44; ++i) {
    Cloud cloud;
    plc::KeyframeFileInfo info;
    std::string error;
    ASSERT_TRUE (plc::loadKeyframePCD (
        dir + "/learn" + std::to_string (i) + ".pcd", cloud, info, error))
        << error;
    const auto content = plc::mosdSceneContent (cloud);
    EXPECT_GE (content.objects, 1) << i;
    EXPECT_LE (content.objects, 6) << i; // learn33 has five cans
    ++found[plc::mosdLearnCategory (i)][plc::mosdContentCategory (content)];
  }
  for (const auto& [category, contents] : found) {
    std::cout << category << ":";
    for (const auto& [content, n] : contents)
      std::cout << " " << content << " " << n;
    std::cout << "\n";
  }
  // Measured: see the thresholds; the labels alone cannot tell boxes from cylinders.
  EXPECT_GE (found["stacked boxes"]["stacked"], 6);
  EXPECT_GE (found["occluded objects"]["occluded"], 5);
  EXPECT_GE (found["boxes"]["apart"] + found["cylindric objects"]["apart"], 24);
}

TEST (PointCostSelection, StopsBeforeTheFirstMergeCostlyPerPoint)
{
  // Levels: residual after each merge, merged cluster sizes, smaller sides.
  // Merges 1-3 are cheap per point, merge 4 costs 3 per point of a 40-point
  // cluster, merge 5 costs more in total but joins a 2-point cluster.
  std::vector<plc::AgglomerationLevel> levels (7);
  const double residual[] = {0, 5, 10, 20, 140, 150, 600};
  const int merged[] = {0, 10, 20, 30, 40, 42, 100},
            smaller[] = {0, 5, 10, 10, 10, 2, 42};
  for (int l = 0; l < 7; ++l) {
    levels[l].num_clusters = 7 - l;
    levels[l].residual = residual[l];
    levels[l].merged_size = merged[l];
    levels[l].smaller_size = smaller[l];
  }
  plc::LevelSelectionParameters p;
  p.method = plc::LevelSelection::PointCost;
  p.point_cost = 1.0;
  EXPECT_EQ (plc::selectLevel (levels, p), 3u); // 120 / 40 = 3 > 1
  p.point_cost = 3.5;
  EXPECT_EQ (plc::selectLevel (levels, p), 5u); // 450 / 100 = 4.5 > 3.5
  p.point_cost = 10.0;
  EXPECT_EQ (plc::selectLevel (levels, p), 6u); // every merge
  // Merges with a smaller side under the fraction never stop it.
  levels[4].smaller_size = 2;
  p.point_cost = 1.0;
  p.small_cluster_fraction = 0.05; // 5 of 100 points
  EXPECT_EQ (plc::selectLevel (levels, p), 5u);
}
