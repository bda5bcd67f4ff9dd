// Any PCD a PCL user has (issue 17): organized frames written in another
// viewpoint convention, frames without colour, big unorganized clouds, every
// point labelled, whole frames with walls and floor behind the objects.
// The fixtures are the synthetic keyframe and mOSD scenes rewritten by
// frame_fixtures.h (pcl_live_cluster_synthetic rewrite).
#include <pcl/common/io.h>
#include <pcl/io/pcd_io.h>

#include "test_support.h"
#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/evaluation/frame_fixtures.h>
#include <pcl_live_cluster/evaluation/mosd.h>
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/frontend/whole_frame.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>

#include <iostream>
#include <map>
#include <regex>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;
using PointT = pcl::PointXYZRGBL;
using Cloud = pcl::PointCloud<PointT>;

namespace {
/** The synthetic organized keyframe (world frame, label = object id). */
Cloud
syntheticFrame (const fs::path& dir)
{
  Cloud cloud;
  const fs::path file = dir / "synthetic.pcd";
  if (!fs::exists (file)) {
    const int rc = plc_test::runApp (
        "pcl_live_cluster_synthetic", "keyframe " + file.string(), dir / "gen.log");
    EXPECT_EQ (rc, 0) << plc_test::readFile (dir / "gen.log");
  }
  EXPECT_EQ (pcl::io::loadPCDFile (file.string(), cloud), 0);
  return cloud;
}

Cloud
rewritten (const Cloud& in,
           plc::FixtureConvention convention,
           float walls = 0.0f,
           float stereo = 0.0f)
{
  plc::FrameFixtureOptions options;
  options.convention = convention;
  options.wall_distance = walls;
  options.stereo_noise = stereo;
  Cloud out;
  std::string why;
  EXPECT_TRUE (plc::rewriteFrame (in, options, out, &why)) << why;
  return out;
}

/** Runs the keyframe app on \a in with \a args; the output cloud (empty on failure). */
Cloud
runKeyframe (const fs::path& in,
             const std::string& args,
             const fs::path& dir,
             const std::string& name,
             std::string* log_text = nullptr,
             int* rc_out = nullptr)
{
  const fs::path out = dir / (name + ".out.pcd"), log = dir / (name + ".log");
  const int rc = plc_test::runApp (
      "pcl_live_cluster_keyframe", in.string() + " " + out.string() + " " + args, log);
  if (log_text)
    *log_text = plc_test::readFile (log);
  if (rc_out)
    *rc_out = rc;
  else
    EXPECT_EQ (rc, 0) << plc_test::readFile (log);
  Cloud cloud;
  if (rc == 0) {
    EXPECT_EQ (pcl::io::loadPCDFile (out.string(), cloud), 0);
  }
  return cloud;
}

/** K of "Final clusters: K (sizes ...); largest P % of the features". */
int
finalClusters (const std::string& log, double* largest_percent = nullptr)
{
  std::smatch m;
  static const std::regex re (
      "Final clusters: ([0-9]+) \\(sizes[0-9 ]*\\)(; largest ([0-9]+) %)?");
  if (!std::regex_search (log, m, re))
    return -1;
  if (largest_percent)
    *largest_percent = m[3].matched ? std::stod (m[3]) : 100.0;
  return std::stoi (m[1]);
}

/** ARI of the labels of \a labelled against the object ids of \a truth (same
 * grid), over the points both label (truth 0 and output 0 left out);
 * \a truth_of maps a truth label to its object. */
template <typename F>
double
perPointAri (const Cloud& labelled,
             const Cloud& truth,
             F truth_of,
             std::size_t* points = nullptr)
{
  std::vector<std::int64_t> a, b;
  for (std::size_t i = 0; i < labelled.size() && i < truth.size(); ++i)
    if (labelled[i].label != 0 && truth[i].label != 0 && pcl::isXYZFinite (truth[i])) {
      a.push_back (truth_of (truth[i].label));
      b.push_back (labelled[i].label);
    }
  if (points)
    *points = a.size();
  return a.empty() ? 0.0 : plc::adjustedRandIndex (a, b);
}

void
expectEveryValidPointLabelled (const Cloud& out, const Cloud& in)
{
  ASSERT_EQ (out.width, in.width);
  ASSERT_EQ (out.height, in.height);
  std::size_t valid = 0, labelled = 0, wrong = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const bool finite = pcl::isXYZFinite (in[i]);
    valid += finite;
    labelled += finite && out[i].label != 0;
    wrong += !finite && out[i].label != 0;
  }
  EXPECT_GT (valid, 0u);
  EXPECT_EQ (labelled, valid);
  EXPECT_EQ (wrong, 0u);
}

std::vector<std::uint32_t>
labelsOf (const Cloud& cloud)
{
  std::vector<std::uint32_t> out;
  for (const auto& p : cloud)
    out.push_back (p.label);
  return out;
}

const plc::FixtureConvention kConventions[] = {plc::FixtureConvention::ViewpointX180,
                                               plc::FixtureConvention::NegativeZ,
                                               plc::FixtureConvention::NegativeZMirror};
const char* const kConventionNames[] = {"viewpoint-x180", "negz", "negz-mirror"};

/** Writes \a frame in the identity convention and in each other one, runs the
 * keyframe app on each with \a args and expects the same label on every
 * point as the identity run, and a one-line notice naming the file. */
void
expectSameResultInEveryConvention (const Cloud& frame,
                                   const fs::path& dir,
                                   const std::string& stem,
                                   const std::string& args = "")
{
  const Cloud identity = rewritten (frame, plc::FixtureConvention::Identity);
  const fs::path identity_file = dir / (stem + "_identity.pcd");
  ASSERT_EQ (pcl::io::savePCDFileBinaryCompressed (identity_file.string(), identity),
             0);
  std::string log;
  const Cloud reference =
      runKeyframe (identity_file, args, dir, stem + "_identity", &log);
  EXPECT_EQ (log.find ("VIEWPOINT"), std::string::npos) << log;
  const int clusters = finalClusters (log);
  EXPECT_GE (clusters, 2) << log;
  for (std::size_t c = 0; c < 3; ++c) {
    const Cloud other = rewritten (frame, kConventions[c]);
    const fs::path file = dir / (stem + "_" + kConventionNames[c] + ".pcd");
    ASSERT_EQ (pcl::io::savePCDFileBinaryCompressed (file.string(), other), 0);
    // The library sees it as the issue describes: behind the camera or off the grid.
    const auto resolution = plc::resolveOrganizedViewpoint (other);
    EXPECT_TRUE (resolution.found && resolution.changed) << kConventionNames[c];
    EXPECT_LT (resolution.written.in_front * resolution.written.on_grid, 0.5)
        << kConventionNames[c];
    const Cloud out =
        runKeyframe (file, args, dir, stem + "_" + kConventionNames[c], &log);
    EXPECT_NE (log.find (file.string() + ": VIEWPOINT"), std::string::npos) << log;
    EXPECT_EQ (finalClusters (log), clusters) << log;
    EXPECT_EQ (labelsOf (out), labelsOf (reference)) << kConventionNames[c];
    // The output keeps the points as written, with the viewpoint that explains them.
    ASSERT_EQ (out.size(), other.size());
    for (std::size_t i = 0; i < out.size(); i += 997)
      if (pcl::isXYZFinite (other[i])) {
        EXPECT_EQ (out[i].getVector3fMap(), other[i].getVector3fMap());
      }
    const auto again = plc::resolveOrganizedViewpoint (out);
    EXPECT_TRUE (again.found && !again.changed) << kConventionNames[c];
  }
}
} // namespace

TEST (WholeFrame, ViewpointConventionIsFoundFromTheGrid)
{
  const fs::path dir = plc_test::tempDir ("wf_conventions");
  const Cloud world = syntheticFrame (dir);
  // The synthetic keyframe: world frame with its camera pose, which fits.
  auto r = plc::resolveOrganizedViewpoint (world);
  EXPECT_TRUE (r.found);
  EXPECT_FALSE (r.changed);
  EXPECT_TRUE (r.message.empty()) << r.message;
  EXPECT_GT (r.written.on_grid, 0.95);
  const Cloud identity = rewritten (world, plc::FixtureConvention::Identity);
  r = plc::resolveOrganizedViewpoint (identity);
  EXPECT_TRUE (r.found && !r.changed);
  const std::pair<plc::FixtureConvention, plc::ViewpointConvention> expected[] = {
      {plc::FixtureConvention::ViewpointX180, plc::ViewpointConvention::Identity},
      {plc::FixtureConvention::NegativeZ, plc::ViewpointConvention::TurnX180},
      {plc::FixtureConvention::NegativeZMirror, plc::ViewpointConvention::TurnY180}};
  for (const auto& [written, found] : expected) {
    r = plc::resolveOrganizedViewpoint (rewritten (world, written));
    EXPECT_TRUE (r.found && r.changed);
    EXPECT_EQ (static_cast<int> (r.convention), static_cast<int> (found));
    EXPECT_GT (r.used.on_grid, 0.95);
    EXPECT_FALSE (r.message.empty());
  }
  // Points at negative z under VIEWPOINT 0 0 0 0 1 0 0 are consistent: kept.
  Cloud negz = rewritten (world, plc::FixtureConvention::NegativeZ);
  negz.sensor_orientation_ = Eigen::Quaternionf (0, 1, 0, 0);
  r = plc::resolveOrganizedViewpoint (negz);
  EXPECT_TRUE (r.found && !r.changed);
  // A grid that is no pinhole image: said so, the VIEWPOINT kept.
  Cloud shuffled = identity;
  std::reverse (shuffled.points.begin(), shuffled.points.begin() + shuffled.size() / 2);
  r = plc::resolveOrganizedViewpoint (shuffled);
  EXPECT_FALSE (r.found);
  EXPECT_FALSE (r.changed);
  EXPECT_NE (r.message.find ("no camera convention"), std::string::npos) << r.message;
  // Unorganized: nothing to check.
  Cloud sparse;
  sparse.push_back (identity[identity.size() / 2]);
  r = plc::resolveOrganizedViewpoint (sparse);
  EXPECT_FALSE (r.found || r.changed);
}

TEST (KeyframeApp, ViewpointConventionsGiveTheIdentityResult)
{
  const fs::path dir = plc_test::tempDir ("kf_conventions");
  expectSameResultInEveryConvention (syntheticFrame (dir), dir, "synthetic");
}

TEST (KeyframeApp, EveryValidPointOfAnOrganizedFrameIsLabelled)
{
  const fs::path dir = plc_test::tempDir ("kf_label_all");
  const Cloud frame = syntheticFrame (dir);
  std::string log;
  const Cloud out = runKeyframe (dir / "synthetic.pcd", "", dir, "all", &log);
  expectEveryValidPointLabelled (out, frame);
  EXPECT_NE (log.find ("over the image grid"), std::string::npos) << log;
  std::size_t points = 0;
  const double ari = perPointAri (
      out,
      frame,
      [] (std::uint32_t l) { return static_cast<std::int64_t> (l); },
      &points);
  std::cout << "synthetic keyframe, every point: ARI " << ari << " on " << points
            << " points" << std::endl;
  EXPECT_GT (ari, 0.8); // measured 0.90 (0.40 before the large planes became segments)
  // -features_only: the features alone, label = cluster index.
  const Cloud features =
      runKeyframe (dir / "synthetic.pcd", "-features_only", dir, "features");
  EXPECT_GT (features.size(), 100u);
  EXPECT_LE (features.size(), 300u);
  EXPECT_EQ (features.height, 1u);
  int rc = 0;
  runKeyframe (
      dir / "synthetic.pcd", "-features_only -label_all", dir, "both", &log, &rc);
  EXPECT_NE (rc, 0);
}

TEST (KeyframeApp, ColourlessOrganizedFrameIsClusteredByGeometry)
{
  const fs::path dir = plc_test::tempDir ("kf_colourless");
  const Cloud frame = syntheticFrame (dir);
  // FIELDS x y z, and rgb all black.
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud (frame, xyz);
  ASSERT_EQ (pcl::io::savePCDFileBinaryCompressed ((dir / "xyz.pcd").string(), xyz), 0);
  Cloud black = frame;
  for (auto& p : black)
    p.r = p.g = p.b = 0;
  ASSERT_EQ (pcl::io::savePCDFileBinaryCompressed ((dir / "black.pcd").string(), black),
             0);
  for (const std::string name : {"xyz", "black"}) {
    std::string log;
    const Cloud out = runKeyframe (dir / (name + ".pcd"), "", dir, name, &log);
    EXPECT_NE (log.find ("surface normals"), std::string::npos) << log;
    EXPECT_NE (log.find (name == "xyz" ? "no rgb field" : "rgb is black"),
               std::string::npos)
        << log;
    EXPECT_GE (finalClusters (log), 2) << log;
    expectEveryValidPointLabelled (out, frame);
    const double ari = perPointAri (
        out, frame, [] (std::uint32_t l) { return static_cast<std::int64_t> (l); });
    std::cout << name << ": per-point ARI " << ari << std::endl;
    EXPECT_GT (ari, 0.8) << log; // measured 0.89
  }
}

TEST (KeyframeApp, BigUnorganizedCloudIsSubsampledAndClustered)
{
  const fs::path dir = plc_test::tempDir ("kf_unorganized");
  const Cloud frame = syntheticFrame (dir);
  plc::FrameFixtureOptions options;
  options.unorganize = true;
  Cloud scan;
  std::string why;
  ASSERT_TRUE (plc::rewriteFrame (frame, options, scan, &why)) << why;
  ASSERT_GT (scan.size(), 50000u);
  ASSERT_EQ (scan.height, 1u);
  ASSERT_EQ (pcl::io::savePCDFileBinaryCompressed ((dir / "scan.pcd").string(), scan),
             0);
  std::string log;
  const Cloud features = runKeyframe (dir / "scan.pcd", "", dir, "scan", &log);
  EXPECT_NE (log.find ("by uniform sampling"), std::string::npos) << log;
  EXPECT_GT (features.size(), 150u);
  EXPECT_LE (features.size(), 300u);
  EXPECT_GE (finalClusters (log), 2) << log;
  // -max_features bounds the sample.
  const Cloud fewer =
      runKeyframe (dir / "scan.pcd", "-max_features 100", dir, "fewer", &log);
  EXPECT_LE (fewer.size(), 100u);
  EXPECT_GT (fewer.size(), 50u);
  // -label_all: every point, by its nearest feature in 3D.
  const Cloud all = runKeyframe (dir / "scan.pcd", "-label_all", dir, "all", &log);
  ASSERT_EQ (all.size(), scan.size());
  std::size_t unlabelled = 0;
  for (const auto& p : all)
    unlabelled += p.label == 0;
  EXPECT_EQ (unlabelled, 0u);
  const double ari = perPointAri (
      all, scan, [] (std::uint32_t l) { return static_cast<std::int64_t> (l); });
  std::cout << "unorganized scan, every point: ARI " << ari << std::endl;
  EXPECT_GT (ari, 0.3);
  // sigma_Geom from the features' neighbourhoods follows the sample's
  // spacing: measured 0.477 (the default, from the range of dGeom, 0.417;
  // -sigma_geom 0.1 0.099: a fixed sigma splits the sparsely sampled surfaces).
  const Cloud by_neighbours =
      runKeyframe (dir / "scan.pcd",
                   "-label_all -geom_knn 7 -geom_quantile 0.6 -geom_factor 1.75",
                   dir,
                   "neighbours",
                   &log);
  const double ari_neighbours = perPointAri (by_neighbours, scan, [] (std::uint32_t l) {
    return static_cast<std::int64_t> (l);
  });
  std::cout << "unorganized scan, sigma_Geom from neighbours: ARI " << ari_neighbours
            << std::endl;
  EXPECT_GT (ari_neighbours, 0.42);
  // Without colour (FIELDS x y z) too.
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud (scan, xyz);
  ASSERT_EQ (pcl::io::savePCDFileBinaryCompressed ((dir / "xyz.pcd").string(), xyz), 0);
  const Cloud geometric = runKeyframe (dir / "xyz.pcd", "", dir, "xyz", &log);
  EXPECT_NE (log.find ("no rgb field"), std::string::npos) << log;
  EXPECT_GE (finalClusters (log), 2) << log;
  // Nothing written, nothing claimed: a cloud without a finite point exits non-zero
  // naming the file.
  Cloud empty = scan;
  for (auto& p : empty)
    p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  empty.is_dense = false;
  ASSERT_EQ (pcl::io::savePCDFileBinary ((dir / "nan.pcd").string(), empty), 0);
  int rc = 0;
  runKeyframe (dir / "nan.pcd", "", dir, "nan", &log, &rc);
  EXPECT_NE (rc, 0);
  EXPECT_NE (log.find ("nan.pcd"), std::string::npos) << log;
}

// PCL's own tutorial frame: organized Kinect, VIEWPOINT 0 0 0 0 1 0 0, not cropped.
TEST (KeyframeApp, RealOrganizedSceneTutorialWholeFrame)
{
  PLC_REQUIRE_SHARED_DATA (dir, "pcl-tutorial");
  const fs::path tmp = plc_test::tempDir ("kf_tutorial");
  const fs::path in = fs::path (dir) / "region_growing_rgb_tutorial.pcd";
  Cloud frame;
  ASSERT_EQ (pcl::io::loadPCDFile (in.string(), frame), 0);
  std::string log;
  const Cloud out = runKeyframe (in, "", tmp, "tutorial", &log);
  EXPECT_NE (
      log.find ("VIEWPOINT 0 0 0 0 1 0 0 puts 100 % of the points behind the camera"),
      std::string::npos)
      << log;
  double largest = 100.0;
  const int clusters = finalClusters (log, &largest);
  std::cout << "tutorial frame: " << clusters << " clusters, largest " << largest
            << " %" << std::endl;
  EXPECT_GE (clusters, 3) << log;
  EXPECT_LE (clusters, 40) << log;
  EXPECT_LE (largest, 60.0) << log;
  expectEveryValidPointLabelled (out, frame);
  // The written viewpoint is the one that explains the grid.
  EXPECT_TRUE (out.sensor_orientation_.coeffs().isApprox (
      Eigen::Quaternionf::Identity().coeffs()));
  // Without colour: clustered by geometry, never 0 clusters with exit 0.
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud (frame, xyz);
  xyz.sensor_orientation_ = frame.sensor_orientation_;
  ASSERT_EQ (pcl::io::savePCDFileBinaryCompressed ((tmp / "xyz.pcd").string(), xyz), 0);
  int rc = 0;
  const Cloud geometric = runKeyframe (tmp / "xyz.pcd", "", tmp, "xyz", &log, &rc);
  if (rc == 0) {
    EXPECT_GE (finalClusters (log), 2) << log;
    expectEveryValidPointLabelled (geometric, frame);
  }
  else
    EXPECT_NE (log.find ("xyz.pcd"), std::string::npos) << log;
}

TEST (WholeFrame, ViewpointConventionsOnMosdScenes)
{
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  const fs::path tmp = plc_test::tempDir ("wf_mosd_conventions");
  for (const std::string scene : {"learn0", "learn33"}) {
    Cloud frame;
    ASSERT_EQ (pcl::io::loadPCDFile (dir + "/" + scene + ".pcd", frame), 0);
    expectSameResultInEveryConvention (frame, tmp, scene);
  }
}

// Whole frames: mOSD learn scenes with the crop filled by walls and a floor at
// 2-4 m (frame_fixtures.h), and with stereo-like depth noise. Scored on the
// features of the scene's own objects (table and objects), as without the
// background: the question is whether the objects stay separated. Every 5th
// scene (PLC_ALL_SCENES=1: all 45, for docs/experiments.md).
TEST (WholeFrame, BackgroundAndStereoNoiseOnMosdScenes)
{
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  const bool all = std::getenv ("PLC_ALL_SCENES") != nullptr;
  plc::FeatureDetectionParameters detection;
  const char* const variants[] = {"cropped", "walls", "walls+stereo"};
  std::map<std::string, std::vector<double>> ari; // "method variant" -> per scene
  int scenes = 0;
  for (int n = 0; n < 45; n += all ? 1 : 5) {
    Cloud cropped;
    if (pcl::io::loadPCDFile (dir + "/learn" + std::to_string (n) + ".pcd", cropped) !=
        0)
      continue;
    ++scenes;
    for (int v = 0; v < 3; ++v) {
      pcl::PointCloud<PointT>::Ptr cloud (new Cloud);
      if (v == 0)
        *cloud = cropped;
      else
        *cloud = rewritten (
            cropped, plc::FixtureConvention::Keep, 3.5f, v == 2 ? 0.004f : 0.0f);
      pcl::IndicesPtr features (
          new pcl::Indices (plc::detectOrganizedFeatures (*cloud, detection)));
      for (const std::string method : {"dense",
                                       "sparse",
                                       "dense, no plane join",
                                       "sparse, sigma_Geom from neighbours",
                                       "sparse, sigma_Geom 0.1"}) {
        if (method == "dense, no plane join" && v == 2)
          continue;
        plc::KeyframeClustering<PointT> kc;
        if (method.rfind ("sparse", 0) == 0)
          kc.setParameters (plc::KeyframeClusteringParameters::sparse());
        else {
          plc::KeyframeClusteringParameters dense =
              plc::KeyframeClusteringParameters::dense();
          if (method == "dense, no plane join")
            dense.depth_edge.plane_join_fraction = 0.0f;
          kc.setParameters (dense);
        }
        if (method == "sparse, sigma_Geom 0.1")
          kc.setGeometrySigma (0.1f);
        if (method == "sparse, sigma_Geom from neighbours")
          kc.setGeometryNeighbourScale (7, 0.6f, 1.75f);
        kc.setInputCloud (cloud);
        kc.setIndices (features);
        std::vector<pcl::PointIndices> clusters;
        kc.extract (clusters);
        std::map<pcl::index_t, std::int64_t> found;
        for (std::size_t c = 0; c < clusters.size(); ++c)
          for (const auto i : clusters[c].indices)
            found[i] = static_cast<std::int64_t> (c);
        std::vector<std::int64_t> a, b;
        for (const auto i : *features) {
          const std::uint32_t l = (*cloud)[i].label;
          if (l == 0 || l >= 100 || !found.count (i))
            continue; // background features are clustered, not scored
          a.push_back (plc::mosdObjectLabel (l));
          b.push_back (found[i]);
        }
        ari[method + " " + variants[v]].push_back (plc::adjustedRandIndex (a, b));
        // Clusters holding 3 or more of the table's features: the table in pieces.
        std::map<std::int64_t, int> table;
        for (std::size_t k = 0; k < a.size(); ++k)
          table[b[k]] += a[k] == 1 ? 1 : 0;
        double pieces = 0.0;
        for (const auto& [c, count] : table)
          pieces += count >= 3 ? 1.0 : 0.0;
        ari["table pieces (count), " + method + " " + variants[v]].push_back (pieces);
        if (method == "dense")
          ari[std::string ("scored features (count), ") + variants[v]].push_back (
              static_cast<double> (a.size()));
      }
    }
  }
  ASSERT_GT (scenes, 0);
  std::map<std::string, double> mean;
  for (const auto& [key, values] : ari) {
    for (const double x : values)
      mean[key] += x / static_cast<double> (values.size());
    std::cout << key << ": mean ARI on the scene's objects " << mean[key] << " over "
              << values.size() << " scenes" << std::endl;
  }
  // Issue 17's target, within 0.02 of cropped (all 45 scenes in
  // docs/experiments.md, 2026-12-17, "whole frames: the table's plane ..."
  // and "sparse sigma_Geom from the features' neighbourhoods"): met by dense
  // mode (0.931 / 0.932 / 0.916), not by sparse mode (0.794 / 0.605 / 0.610);
  // met by two options of sparse mode: sigma_Geom from the features' 7th
  // neighbours (setGeometryNeighbourScale (7, 0.6, 1.75)) 0.796 / 0.776 /
  // 0.786, and nearly by sigma_Geom 0.1 0.796 / 0.757 / 0.747. Measured on
  // every 5th scene: dense 0.937 / 0.932 / 0.947 (before the plane test 0.88
  // / 0.84 / 0.86), sparse 0.814 / 0.620 / 0.619, from neighbours 0.796 /
  // 0.705 / 0.717, sigma_Geom 0.1 0.823 / 0.706 / 0.711: on these 9 scenes
  // sparse mode's level choice (the costliest merge) falls between the
  // background and the objects more often than on the 45.
  EXPECT_GT (mean["dense walls"], mean["dense cropped"] - 0.03);
  EXPECT_GT (mean["dense walls+stereo"], mean["dense cropped"] - 0.03);
  EXPECT_GT (mean["dense walls"], 0.9);
  EXPECT_GT (mean["dense walls+stereo"], 0.9);
  EXPECT_GT (mean["sparse walls"], mean["sparse cropped"] - 0.25);
  EXPECT_GT (mean["sparse walls+stereo"], mean["sparse cropped"] - 0.25);
  const std::string neighbours = "sparse, sigma_Geom from neighbours ";
  const double margin = all ? 0.03 : 0.12;
  EXPECT_GT (mean[neighbours + "walls"], mean[neighbours + "cropped"] - margin);
  EXPECT_GT (mean[neighbours + "walls+stereo"], mean[neighbours + "cropped"] - margin);
  EXPECT_GT (mean[neighbours + "cropped"], mean["sparse cropped"] - 0.03);
  EXPECT_GT (mean[neighbours + "walls"], mean["sparse walls"] + 0.05);
  EXPECT_GT (mean[neighbours + "walls+stereo"], mean["sparse walls+stereo"] + 0.05);
  const std::string fixed = "sparse, sigma_Geom 0.1 ";
  EXPECT_GT (mean[fixed + "walls"], mean[fixed + "cropped"] - 0.15);
  EXPECT_GT (mean[fixed + "walls+stereo"], mean[fixed + "cropped"] - 0.15);
  EXPECT_GT (mean[fixed + "walls"], mean["sparse walls"] + 0.05);
  EXPECT_GT (mean[fixed + "walls+stereo"], mean["sparse walls+stereo"] + 0.05);
  // Why dense mode lost: the whole table fell into pieces (its far edge is a
  // depth jump to the floor and walls); the large-plane test keeps it whole.
  EXPECT_LT (mean["table pieces (count), dense walls"], 1.6);
  EXPECT_GT (mean["table pieces (count), dense, no plane join walls"],
             mean["table pieces (count), dense walls"] + 1.0);
  EXPECT_GT (mean["dense walls"], mean["dense, no plane join walls"] + 0.03);
}

// -label_all on mOSD learn: every point with a label scored against the
// objects, next to the same clusters scored at their features (issue 17:
// within 0.03). Every 5th scene (PLC_ALL_SCENES=1: all 45).
TEST (DenseMode, EveryPointLabelledOnRealScenes)
{
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  const bool all = std::getenv ("PLC_ALL_SCENES") != nullptr;
  plc::FeatureDetectionParameters detection;
  double per_point = 0.0, per_feature = 0.0;
  int scenes = 0;
  for (int n = 0; n < 45; n += all ? 1 : 5) {
    pcl::PointCloud<PointT>::Ptr cloud (new Cloud);
    if (pcl::io::loadPCDFile (dir + "/learn" + std::to_string (n) + ".pcd", *cloud) !=
        0)
      continue;
    pcl::IndicesPtr features (
        new pcl::Indices (plc::detectOrganizedFeatures (*cloud, detection)));
    plc::KeyframeClustering<PointT> kc;
    kc.setParameters (plc::KeyframeClusteringParameters::dense());
    kc.setInputCloud (cloud);
    kc.setIndices (features);
    std::vector<pcl::PointIndices> clusters;
    kc.extract (clusters);
    std::vector<std::int64_t> a, b;
    for (std::size_t c = 0; c < clusters.size(); ++c)
      for (const auto i : clusters[c].indices) {
        a.push_back (plc::mosdObjectLabel ((*cloud)[i].label));
        b.push_back (static_cast<std::int64_t> (c));
      }
    per_feature += plc::adjustedRandIndex (a, b);
    const std::vector<int> labels = plc::labelEveryPoint (*cloud, clusters);
    Cloud labelled = *cloud;
    for (std::size_t i = 0; i < labelled.size(); ++i)
      labelled[i].label =
          labels[i] < 0 ? 0u : static_cast<std::uint32_t> (labels[i]) + 1u;
    per_point += perPointAri (labelled, *cloud, [] (std::uint32_t l) {
      return static_cast<std::int64_t> (plc::mosdObjectLabel (l));
    });
    ++scenes;
  }
  ASSERT_GT (scenes, 0);
  per_point /= scenes;
  per_feature /= scenes;
  std::cout << "mOSD learn, dense: per-point ARI " << per_point << ", per-feature "
            << per_feature << " over " << scenes << " scenes" << std::endl;
  EXPECT_GT (per_point, per_feature - 0.03);
}

// The sequence app's keyframe reader checks organized PCDs the same way.
TEST (SequenceApp, OrganizedKeyframePcdsInAnotherViewpointConvention)
{
  const fs::path dir = plc_test::tempDir ("seq_conventions");
  const Cloud frame = syntheticFrame (dir);
  std::string summary[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path in = dir / (k == 0 ? "identity" : "x180");
    fs::create_directories (in);
    const Cloud written = rewritten (frame,
                                     k == 0 ? plc::FixtureConvention::Identity
                                            : plc::FixtureConvention::ViewpointX180);
    for (const std::string name : {"kf0.pcd", "kf1.pcd"})
      ASSERT_EQ (pcl::io::savePCDFileBinaryCompressed ((in / name).string(), written),
                 0);
    const fs::path log = dir / (in.filename().string() + ".log");
    ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_sequence",
                                 in.string() + " -o " +
                                     (dir / ("out" + std::to_string (k))).string(),
                                 log),
               0)
        << plc_test::readFile (log);
    const std::string text = plc_test::readFile (log);
    EXPECT_EQ (text.find ((in / "kf0.pcd").string() + ": VIEWPOINT") !=
                   std::string::npos,
               k == 1)
        << text;
    const auto at = text.find ("Done:");
    ASSERT_NE (at, std::string::npos) << text;
    // "Done: 2 keyframes ... N persistent clusters" without the timings.
    const auto clusters = text.find ("persistent clusters", at);
    ASSERT_NE (clusters, std::string::npos) << text;
    summary[k] =
        text.substr (text.rfind (',', clusters), clusters - text.rfind (',', clusters));
  }
  EXPECT_EQ (summary[0], summary[1]);
}
