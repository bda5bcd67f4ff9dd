// The conventions of issue 15: one parameter struct per stage with named
// presets and setters that forward to it; errors as PCL_ERROR + false (or
// false + std::string* for file readers), never an exception.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "test_support.h"
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/frontend/feature_tracker.h>
#include <pcl_live_cluster/frontend/mask_keyframe_segmenter.h>
#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>
#include <pcl_live_cluster/keyframe/extensions/lccp_keyframe_segmenter.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>
#include <pcl_live_cluster/sequence/feature_association.h>
#include <pcl_live_cluster/sequence/incremental_markov_clustering.h>
#include <pcl_live_cluster/sequence/live_clustering.h>
#include <pcl_live_cluster/sequence/markov_clustering.h>

#include <fstream>
#include <string>
#include <vector>

namespace plc = pcl::live_cluster;
using PointT = pcl::PointXYZRGBL;
using Cloud = pcl::PointCloud<PointT>;

namespace {
/** The first frame of the generated tabletop orbit with its GFTT features. */
struct Frame {
  Cloud::Ptr cloud{new Cloud};
  pcl::IndicesPtr features{new pcl::Indices};
};

const Frame&
syntheticFrame ()
{
  static const Frame f = [] {
    Frame r;
    const plc::SyntheticScene scene;
    plc::SyntheticFrame frame;
    scene.render (plc::makeCameraPath (plc::CameraPath::Orbit, 2).front(),
                  plc::syntheticDefaultIntrinsics(),
                  frame);
    plc::syntheticFrameToCloud (frame, *r.cloud);
    *r.features =
        plc::detectOrganizedFeatures (*r.cloud, plc::FeatureDetectionParameters());
    return r;
  }();
  return f;
}

std::vector<pcl::PointIndices>
clustersOf (plc::KeyframeClustering<PointT>& kc, const Frame& f)
{
  kc.setInputCloud (f.cloud);
  kc.setIndices (f.features);
  std::vector<pcl::PointIndices> clusters;
  EXPECT_TRUE (kc.extract (clusters));
  return clusters;
}

void
expectSameClusters (const std::vector<pcl::PointIndices>& a,
                    const std::vector<pcl::PointIndices>& b)
{
  ASSERT_EQ (a.size(), b.size());
  for (std::size_t c = 0; c < a.size(); ++c)
    EXPECT_EQ (a[c].indices, b[c].indices) << "cluster " << c;
}

/** Runs \a call with stderr captured; \return what it printed. */
template <typename F>
std::string
stderrOf (F&& call)
{
  testing::internal::CaptureStderr();
  EXPECT_NO_THROW (call());
  return testing::internal::GetCapturedStderr();
}
} // namespace

TEST (KeyframeClusteringParameters, PresetsHoldTheDocumentedValues)
{
  const plc::KeyframeClusteringParameters d,
      paper = plc::KeyframeClusteringParameters::paper();
  // The paper's section 2.1 and 3: 15 px patches, 16 bins, alpha 10, sigma
  // 0.4 of the range, AIC with beta 5.
  for (const auto& p : {d, paper}) {
    EXPECT_EQ (p.patch_size, 15);
    EXPECT_EQ (p.bins_per_channel, 16);
    EXPECT_EQ (p.alpha, 10.0f);
    EXPECT_EQ (p.sigma_fraction, 0.4f);
    EXPECT_EQ (p.level_selection, plc::LevelSelection::Aic);
    EXPECT_EQ (p.beta, 5.0);
    EXPECT_EQ (p.merge_cost_fraction, 0.2);
    EXPECT_EQ (p.min_association, 0.1);
    EXPECT_EQ (p.small_cluster_fraction, 0.0);
    EXPECT_EQ (p.point_cost, 1.0);
    EXPECT_EQ (p.sigma_geom, 0.0f);
    EXPECT_EQ (p.geom_neighbours, 0);
    EXPECT_FALSE (p.geom_local_scale);
    EXPECT_EQ (p.max_features, 5000u);
    EXPECT_FALSE (p.use_depth_edges);
  }
  const auto sparse = plc::KeyframeClusteringParameters::sparse();
  EXPECT_EQ (sparse.alpha, 10.0f);
  EXPECT_EQ (sparse.sigma_fraction, 0.175f);
  EXPECT_EQ (sparse.sigma_geom, 0.0f);
  EXPECT_EQ (sparse.geom_neighbours, 0);
  EXPECT_EQ (sparse.level_selection, plc::LevelSelection::CostliestMerge);
  EXPECT_EQ (sparse.min_association, 1e-5);
  EXPECT_EQ (sparse.beta, 5.0);
  EXPECT_FALSE (sparse.use_depth_edges);
  const auto dense = plc::KeyframeClusteringParameters::dense();
  EXPECT_EQ (dense.alpha, 1.0f);
  EXPECT_EQ (dense.sigma_fraction, 1.5f);
  EXPECT_EQ (dense.level_selection, plc::LevelSelection::Association);
  EXPECT_EQ (dense.min_association, 0.5);
  EXPECT_EQ (dense.small_cluster_fraction, 0.02);
  EXPECT_EQ (dense.beta, 40.0);
  EXPECT_TRUE (dense.use_depth_edges);
  EXPECT_EQ (dense.patch_size, 15);
  EXPECT_EQ (dense.bins_per_channel, 16);

  // A default KeyframeClustering holds the default struct; its getters read it.
  const plc::KeyframeClustering<PointT> kc;
  EXPECT_EQ (kc.getAlpha(), d.alpha);
  EXPECT_EQ (kc.getBeta(), d.beta);
  EXPECT_EQ (kc.getSigmaFraction(), d.sigma_fraction);
  EXPECT_EQ (kc.getLevelSelection(), d.level_selection);
  EXPECT_EQ (kc.getPatchSize(), d.patch_size);
  EXPECT_EQ (kc.getMaxFeatures(), d.max_features);
}

TEST (KeyframeClusteringParameters, SettersForwardToTheStruct)
{
  plc::KeyframeClustering<PointT> kc;
  kc.setAlpha (3.0f);
  kc.setBeta (7.0);
  kc.setSigmaFraction (0.25f);
  kc.setLevelSelection (plc::LevelSelection::PointCost);
  kc.setMergeCostFraction (0.3);
  kc.setMinAssociation (0.01);
  kc.setSmallClusterFraction (0.05);
  kc.setPointCost (2.0);
  kc.setPatchSize (9);
  kc.setBinsPerChannel (8);
  kc.setMaxFeatures (100);
  const auto& p = kc.getParameters();
  EXPECT_EQ (p.alpha, 3.0f);
  EXPECT_EQ (p.beta, 7.0);
  EXPECT_EQ (p.sigma_fraction, 0.25f);
  EXPECT_EQ (p.level_selection, plc::LevelSelection::PointCost);
  EXPECT_EQ (p.merge_cost_fraction, 0.3);
  EXPECT_EQ (p.min_association, 0.01);
  EXPECT_EQ (p.small_cluster_fraction, 0.05);
  EXPECT_EQ (p.point_cost, 2.0);
  EXPECT_EQ (p.patch_size, 9);
  EXPECT_EQ (p.bins_per_channel, 8);
  EXPECT_EQ (p.max_features, 100u);
  kc.setParameters (plc::KeyframeClusteringParameters::sparse());
  EXPECT_EQ (kc.getSigmaFraction(), 0.175f);
  EXPECT_EQ (kc.getLevelSelection(), plc::LevelSelection::CostliestMerge);
  EXPECT_EQ (kc.getPatchSize(), 15);

  plc::DepthEdgeTerm<PointT> edges;
  const plc::DepthEdgeTermParameters e;
  EXPECT_EQ (edges.getPenalty(), e.penalty);
  EXPECT_EQ (edges.getOccluderBridgeAngle(), e.occluder_bridge_angle);
  EXPECT_EQ (edges.getFoldNoiseFactor(), e.fold_noise_factor);
  EXPECT_EQ (e.penalty, 10.0f);
  EXPECT_EQ (e.fold_tolerance, 0.005f);
  EXPECT_EQ (e.depth_jump_ratio, 0.04f);
  EXPECT_EQ (e.max_samples, 48);
  edges.setPenalty (30.0f);
  edges.setNormalRadius (3);
  EXPECT_EQ (edges.getParameters().penalty, 30.0f);
  EXPECT_EQ (edges.getParameters().normal_radius, 3);

  plc::LccpKeyframeSegmenter<PointT> lccp;
  lccp.setConcavityTolerance (15.0f);
  EXPECT_EQ (lccp.getParameters().concavity_tolerance, 15.0f);
  EXPECT_EQ (lccp.getParameters().voxel_resolution, 0.0075f);
  plc::MaskKeyframeSegmenter<PointT> masks;
  masks.setBorderRadius (2);
  EXPECT_EQ (masks.getParameters().border_radius, 2);
  EXPECT_EQ (masks.getParameters().min_agreement, 1.0f);
  plc::FeatureAssociation<PointT> association;
  association.setTolerance (0.05);
  EXPECT_EQ (association.getParameters().tolerance, 0.05);
  EXPECT_EQ (plc::FeatureAssociationParameters().tolerance, 0.02);
}

TEST (KeyframeClusteringParameters, DensePresetGivesTheClustersOfTheFormerSetDenseMode)
{
  const Frame& f = syntheticFrame();
  ASSERT_GT (f.features->size(), 50u);
  // The former free setDenseMode (kc, DepthEdgeTerm<PointT> ()), field by field.
  plc::KeyframeClustering<PointT> former;
  former.setAlpha (1.0f);
  former.setSigmaFraction (1.5f);
  former.setBeta (40.0);
  former.setLevelSelection (plc::LevelSelection::Association);
  former.setMinAssociation (0.5);
  former.setSmallClusterFraction (0.02);
  former.setPairwiseTerm (plc::DepthEdgeTerm<PointT>().asPairwiseTerm());
  plc::KeyframeClustering<PointT> preset;
  preset.setParameters (plc::KeyframeClusteringParameters::dense());
  const auto a = clustersOf (former, f), b = clustersOf (preset, f);
  ASSERT_GT (a.size(), 1u);
  expectSameClusters (a, b);
  EXPECT_EQ (former.getAgglomeration().chosen_level,
             preset.getAgglomeration().chosen_level);
  // Twice on the same object (the term keeps buffers across keyframes).
  expectSameClusters (a, clustersOf (preset, f));
  // The depth edges matter here: without them the clusters differ.
  auto no_edges = plc::KeyframeClusteringParameters::dense();
  no_edges.use_depth_edges = false;
  plc::KeyframeClustering<PointT> plain (no_edges);
  const auto c = clustersOf (plain, f);
  bool differ = c.size() != a.size();
  for (std::size_t k = 0; !differ && k < c.size(); ++k)
    differ = c[k].indices != a[k].indices;
  EXPECT_TRUE (differ);
}

TEST (KeyframeClusteringParameters,
      SparsePresetGivesTheClustersOfTheFormerUseSparseMode)
{
  const Frame& f = syntheticFrame();
  plc::KeyframeClustering<PointT> former;
  former.setAlpha (10.0f);
  former.setSigmaFraction (0.175f);
  former.setLevelSelection (plc::LevelSelection::CostliestMerge);
  former.setMinAssociation (1e-5);
  plc::KeyframeClustering<PointT> preset;
  preset.setParameters (plc::KeyframeClusteringParameters::sparse());
  expectSameClusters (clustersOf (former, f), clustersOf (preset, f));
}

TEST (KeyframeClusteringParameters, KeyframeClusteringIsAKeyframeSegmenter)
{
  const Frame& f = syntheticFrame();
  plc::KeyframeClustering<PointT> kc;
  const auto direct = clustersOf (kc, f);
  plc::Keyframe<PointT> keyframe;
  keyframe.cloud = f.cloud;
  keyframe.indices = f.features;
  plc::KeyframeClustering<PointT> other;
  plc::KeyframeSegmenter<PointT>& segmenter = other;
  std::vector<pcl::PointIndices> clusters;
  ASSERT_TRUE (segmenter.segmentKeyframe (keyframe, f.features, clusters));
  expectSameClusters (direct, clusters);
  EXPECT_FALSE (segmenter.requiresOrganizedCloud());
  EXPECT_EQ (segmenter.lastTimings().total_ms, other.getTimings().total_ms);
  EXPECT_EQ (segmenter.lastSegmentationMs(), other.getTimings().total_ms);
}

TEST (LiveClusteringParameters, PresetsAndSettersAgree)
{
  const plc::LiveClusteringParameters d;
  EXPECT_EQ (d.min_observations, 2u);
  EXPECT_EQ (d.mcl.inflation, 2.0);
  EXPECT_EQ (d.schedule, plc::LiveSchedule::Latest);
  EXPECT_EQ (d.global_update, plc::LiveGlobalUpdate::Automatic);
  EXPECT_EQ (d.full_refresh_interval, 20u);
  EXPECT_EQ (d.id_source, plc::LiveIdSource::Automatic);
  EXPECT_EQ (d.association.tolerance, 0.02);
  EXPECT_EQ (plc::LiveClusteringParameters::live().schedule, plc::LiveSchedule::Latest);
  EXPECT_EQ (plc::LiveClusteringParameters::reproducible().schedule,
             plc::LiveSchedule::EveryKeyframe);

  plc::LiveClustering<PointT> live;
  const auto p0 = live.getParameters();
  EXPECT_EQ (p0.min_observations, d.min_observations);
  EXPECT_EQ (p0.schedule, d.schedule);
  EXPECT_EQ (p0.full_refresh_interval, d.full_refresh_interval);
  live.setSchedule (plc::LiveClustering<PointT>::Schedule::EveryKeyframe);
  live.setMinObservations (3);
  live.setFullRefreshInterval (5);
  live.setAssociationTolerance (0.04);
  plc::MarkovClusteringParameters mcl;
  mcl.inflation = 1.5;
  live.setMarkovParameters (mcl);
  auto p = live.getParameters();
  EXPECT_EQ (p.schedule, plc::LiveSchedule::EveryKeyframe);
  EXPECT_EQ (p.min_observations, 3u);
  EXPECT_EQ (p.full_refresh_interval, 5u);
  EXPECT_EQ (p.association.tolerance, 0.04);
  EXPECT_EQ (p.mcl.inflation, 1.5);
  live.setParameters (plc::LiveClusteringParameters());
  EXPECT_EQ (live.getSchedule(), plc::LiveClustering<PointT>::Schedule::Latest);
  EXPECT_EQ (live.getMinObservations(), 2u);
  EXPECT_EQ (live.getAssociationTolerance(), 0.02);
  EXPECT_EQ (live.getMarkovParameters().inflation, 2.0);
}

// Every converted API: false with a PCL_ERROR naming the class and method,
// no exception.
TEST (ErrorConvention, KeyframeStagesReturnFalseWithAPclError)
{
  plc::KeyframeClustering<PointT> kc;
  std::vector<pcl::PointIndices> clusters;
  bool ok = true;
  std::string err = stderrOf ([&] { ok = kc.extract (clusters); });
  EXPECT_FALSE (ok);
  EXPECT_NE (err.find ("[pcl::live_cluster::KeyframeClustering::extract]"),
             std::string::npos)
      << err;
  const Frame& f = syntheticFrame();
  kc.setInputCloud (f.cloud);
  kc.setIndices (f.features);
  kc.setMaxFeatures (3);
  err = stderrOf ([&] { ok = kc.extract (clusters); });
  EXPECT_FALSE (ok);
  EXPECT_TRUE (clusters.empty());
  EXPECT_NE (err.find ("exceed the limit"), std::string::npos) << err;

  plc::LccpKeyframeSegmenter<PointT> lccp;
  lccp.setInputCloud (f.cloud);
  lccp.setVoxelResolution (-1.0f);
  err = stderrOf ([&] { ok = lccp.extract (clusters); });
  EXPECT_FALSE (ok);
  EXPECT_NE (err.find ("[pcl::live_cluster::LccpKeyframeSegmenter::extract] Invalid"),
             std::string::npos)
      << err;

  plc::MaskKeyframeSegmenter<PointT> masks;
  plc::Keyframe<PointT> keyframe;
  keyframe.cloud = f.cloud;
  err = stderrOf ([&] { ok = masks.segmentKeyframe (keyframe, f.features, clusters); });
  EXPECT_FALSE (ok);
  EXPECT_NE (err.find ("[pcl::live_cluster::MaskKeyframeSegmenter::segmentKeyframe]"),
             std::string::npos)
      << err;

  // The live pipeline refuses a keyframe its KeyframeClustering fails on.
  plc::LiveClustering<PointT> live;
  live.keyframeClustering().setMaxFeatures (3);
  keyframe.indices = f.features;
  err = stderrOf ([&] { ok = live.addKeyframe (keyframe); });
  EXPECT_FALSE (ok);
  EXPECT_NE (err.find ("segmenter keyframe clustering failed"), std::string::npos)
      << err;
  EXPECT_EQ (live.keyframesAdded(), 0u);
}

TEST (ErrorConvention, MclReturnsFalseWithAPclError)
{
  plc::MarkovClustering mcl;
  std::vector<std::vector<int>> clusters;
  bool ok = true;
  std::string err = stderrOf (
      [&] { ok = mcl.cluster (Eigen::SparseMatrix<double> (3, 4), clusters); });
  EXPECT_FALSE (ok);
  EXPECT_NE (err.find ("[pcl::live_cluster::MarkovClustering::cluster] adjacency "
                       "matrix must be square"),
             std::string::npos)
      << err;
  plc::MarkovClusteringParameters bad;
  bad.inflation = -1.0;
  mcl.setParameters (bad);
  Eigen::SparseMatrix<double> two (2, 2);
  two.insert (0, 1) = 1.0;
  two.insert (1, 0) = 1.0;
  err = stderrOf ([&] { ok = mcl.cluster (two, clusters); });
  EXPECT_FALSE (ok);
  EXPECT_NE (err.find ("inflation must be a positive finite number"), std::string::npos)
      << err;

  plc::IncrementalMarkovClustering inc;
  plc::IncrementalMarkovParameters ip;
  ip.mcl = bad;
  inc.setParameters (ip);
  plc::CooccurrenceGraph g;
  g.ids = {1, 2};
  g.probabilities = two;
  err = stderrOf ([&] { ok = inc.clusterAll (g); });
  EXPECT_FALSE (ok);
  EXPECT_TRUE (inc.empty());
  EXPECT_NE (err.find ("[pcl::live_cluster::MarkovClustering::cluster]"),
             std::string::npos)
      << err;
}

TEST (ErrorConvention, ReadersAndChecksReturnFalseWithTheReasonAndNeverThrow)
{
  const auto dir = plc_test::tempDir ("conventions");
  cv::Mat mask;
  std::string error;
  bool ok = true;
  EXPECT_NO_THROW (ok = plc::readInstanceMask (
                       (dir / "missing.mask.png").string(), 4, 4, mask, &error));
  EXPECT_FALSE (ok);
  EXPECT_NE (error.find ("file missing"), std::string::npos) << error;
  // The error is optional.
  EXPECT_NO_THROW (
      ok = plc::readInstanceMask ((dir / "missing.mask.png").string(), 4, 4, mask));
  EXPECT_FALSE (ok);
  {
    std::ofstream garbage (dir / "garbage.mask.png", std::ios::binary);
    garbage << "\x89PNG\r\n\x1a\n not really a png";
  }
  error.clear();
  EXPECT_NO_THROW (ok = plc::readInstanceMask (
                       (dir / "garbage.mask.png").string(), 4, 4, mask, &error));
  EXPECT_FALSE (ok);
  EXPECT_NE (error.find ("unreadable instance mask"), std::string::npos) << error;
  EXPECT_TRUE (mask.empty());

  std::string problem;
  EXPECT_FALSE (plc::checkInstanceMask (cv::Mat (4, 4, CV_8UC1), 4, 4, &problem));
  EXPECT_NE (problem.find ("16-bit"), std::string::npos) << problem;
  EXPECT_FALSE (plc::checkInstanceMask (cv::Mat (4, 4, CV_8UC1), 4, 4));
  const Frame& f = syntheticFrame();
  EXPECT_FALSE (plc::checkKeyframeImage (
      *f.cloud, cv::Mat (4, 4, CV_8UC1), plc::syntheticDefaultIntrinsics(), &problem));
  EXPECT_NE (problem.find ("8-bit BGR"), std::string::npos) << problem;
  EXPECT_FALSE (plc::checkKeyframeImage (
      *f.cloud, cv::Mat (4, 4, CV_8UC1), plc::syntheticDefaultIntrinsics()));
}

TEST (ErrorConvention, KeyframeFilesWithACorruptImageAreRefusedWithoutThrowing)
{
  const auto dir = plc_test::tempDir ("conventions_keyframe");
  plc::TrackerKeyframe kf;
  kf.cloud.reset (new Cloud);
  PointT p;
  p.x = p.y = 0.0f;
  p.z = 1.0f;
  p.label = 7;
  kf.cloud->push_back (p);
  kf.ids = {7};
  kf.pixels = {cv::Point2f (1.0f, 1.0f)};
  kf.bgr = cv::Mat (4, 4, CV_8UC3, cv::Scalar::all (100));
  std::string error;
  ASSERT_TRUE (plc::saveKeyframe (kf, dir.string(), "kf", &error)) << error;
  plc::TrackerKeyframe back;
  ASSERT_TRUE (plc::loadKeyframe ((dir / "kf.pcd").string(), back, &error)) << error;
  {
    std::ofstream garbage (dir / "kf.png", std::ios::binary | std::ios::trunc);
    garbage << "\x89PNG\r\n\x1a\n not really a png";
  }
  bool ok = true;
  const std::string err = stderrOf (
      [&] { ok = plc::loadKeyframe ((dir / "kf.pcd").string(), back, &error); });
  EXPECT_FALSE (ok);
  EXPECT_NE (error.find ("kf.png: cannot decode image"), std::string::npos) << error;
  EXPECT_NE (err.find ("[pcl::live_cluster::loadKeyframe]"), std::string::npos) << err;
  // A PCD that is not one: refused, no pcl::IOException escapes.
  {
    std::ofstream garbage (dir / "bad.pcd", std::ios::binary);
    garbage << "VERSION .7\nFIELDS x y z\nSIZE 4 4\nDATA binary\n";
  }
  stderrOf ([&] { ok = plc::loadKeyframe ((dir / "bad.pcd").string(), back, &error); });
  EXPECT_FALSE (ok);
  EXPECT_NE (error.find ("cannot read PCD"), std::string::npos) << error;
}
