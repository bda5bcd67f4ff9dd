// The keyframe stage as a plug-in of the live pipeline (KeyframeSegmenter),
// and -method paper|sparse|dense|lccp in the sequence and keyframe apps.
#include <pcl/io/pcd_io.h>

#include "test_support.h"
#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/evaluation/sequence_evaluation.h>
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <pcl_live_cluster/keyframe/extensions/lccp_keyframe_segmenter.h>
#include <pcl_live_cluster/sequence/live_clustering.h>

#include <fstream>
#include <iostream>
#include <map>
#include <tuple>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;
using PointT = pcl::PointXYZRGBL;

namespace {
// A segmenter that groups features by their red channel, counting its calls.
class ColourSegmenter : public plc::KeyframeSegmenter<PointT> {
public:
  bool
  segmentKeyframe (const plc::Keyframe<PointT>& keyframe,
                   const pcl::IndicesPtr& features,
                   std::vector<pcl::PointIndices>& clusters) override
  {
    ++calls;
    std::map<int, pcl::PointIndices> by_red;
    for (const auto i : *features)
      by_red[(*keyframe.cloud)[i].r].indices.push_back (i);
    clusters.clear();
    for (auto& e : by_red)
      clusters.push_back (e.second);
    return true;
  }
  bool
  requiresOrganizedCloud () const override
  {
    return organized;
  }
  double
  lastSegmentationMs () const override
  {
    return 0.5;
  }
  std::string
  segmenterName () const override
  {
    return "colour";
  }

  int calls = 0;
  bool organized = false;
};

// Three objects of distinct colours; each keyframe sees every feature.
pcl::PointCloud<PointT>::Ptr
threeObjectKeyframe (int keyframe)
{
  pcl::PointCloud<PointT>::Ptr cloud (new pcl::PointCloud<PointT>);
  for (int o = 0; o < 3; ++o)
    for (int k = 0; k < 10; ++k) {
      PointT p;
      // Interleaved in space, so that geometry alone would mix them.
      p.x = 0.01f * static_cast<float> (3 * k + o);
      p.y = 0.0f;
      p.z = 1.0f;
      p.r = static_cast<std::uint8_t> (60 + 60 * o);
      p.g = p.b = 90;
      p.label = static_cast<std::uint32_t> (100 + 10 * o + k);
      cloud->push_back (p);
    }
  cloud->sensor_origin_ =
      Eigen::Vector4f (0.02f * static_cast<float> (keyframe), 0.0f, 0.0f, 0.0f);
  return cloud;
}

// A small synthetic sweep at 320 x 240 (a quarter of the pixels: the dense
// stages run four times faster than on the 640 x 480 default).
fs::path
smallSweep (const std::string& name, const plc::SyntheticScene& scene)
{
  const fs::path dir = plc_test::tempDir (name);
  plc::PinholeIntrinsics K = plc::syntheticDefaultIntrinsics();
  K.fx *= 0.5;
  K.fy *= 0.5;
  K.cx = 159.5;
  K.cy = 119.5;
  plc::SyntheticRenderOptions options;
  options.width = 320;
  options.height = 240;
  std::string error;
  EXPECT_TRUE (
      plc::writeSyntheticSequence (scene,
                                   plc::makeCameraPath (plc::CameraPath::Sweep, 12),
                                   K,
                                   (dir / "sweep").string(),
                                   &error,
                                   options))
      << error;
  return dir;
}

plc::SequenceScore
runAndScore (const fs::path& dir,
             const plc::SyntheticScene& scene,
             const std::string& method,
             const std::string& extra = "")
{
  const fs::path out = dir / ("out_" + method), log = dir / (method + ".log");
  const std::string cmd = plc_test::appDir() + "/pcl_live_cluster_sequence " +
                          (dir / "sweep").string() + " -o " + out.string() +
                          " -method " + method + " -max_features 150 " + extra;
  EXPECT_EQ (plc_test::runLogged (cmd, log), 0) << plc_test::readFile (log);
  plc::SequenceRunResult result;
  std::string error;
  EXPECT_TRUE (plc::loadSequenceRun (out.string(), result, &error)) << error;
  const auto s = plc::scoreSequenceRun (
      result, [&] (const Eigen::Vector3d& p) { return scene.objectAt (p, 0.02); });
  std::cout << method << " on a 12-frame 320x240 sweep: " << s.features
            << " features, persistent ARI " << s.ari << " (" << s.clusters
            << " clusters, " << s.objects << " objects), keyframe ARI "
            << s.keyframe_ari << std::endl;
  return s;
}
} // namespace

TEST (LiveClusteringSegmenter, AcceptsAKeyframeSegmenterInPlaceOfThePaperStage)
{
  plc::LiveClustering<PointT> live;
  live.setSchedule (plc::LiveClustering<PointT>::Schedule::EveryKeyframe);
  auto segmenter = std::make_shared<ColourSegmenter>();
  live.setKeyframeSegmenter (segmenter);
  EXPECT_EQ (live.getKeyframeSegmenter(), segmenter);
  for (int f = 0; f < 4; ++f) {
    plc::Keyframe<PointT> kf;
    kf.cloud = threeObjectKeyframe (f);
    plc::KeyframeReport report;
    ASSERT_TRUE (live.addKeyframe (kf, &report));
    EXPECT_EQ (report.clusters.size(), 3u);
    EXPECT_DOUBLE_EQ (report.timings.total_ms, 0.5);
  }
  live.flush();
  EXPECT_EQ (segmenter->calls, 4);
  // The global stage sees the segmenter's clusters: three persistent clusters,
  // one per colour.
  const auto result = live.clusterLabels();
  ASSERT_EQ (result->labels.size(), 30u);
  std::vector<std::int64_t> truth, found;
  for (const auto& e : result->labels) {
    truth.push_back (static_cast<std::int64_t> ((e.first - 100) / 10));
    found.push_back (e.second);
  }
  EXPECT_DOUBLE_EQ (plc::adjustedRandIndex (truth, found), 1.0);

  // A segmenter that needs an organized cloud refuses a sparse keyframe, and
  // nothing is counted.
  segmenter->organized = true;
  plc::Keyframe<PointT> sparse;
  sparse.cloud = threeObjectKeyframe (5);
  EXPECT_FALSE (live.addKeyframe (sparse));
  EXPECT_EQ (live.keyframesAdded(), 4u);
  EXPECT_EQ (segmenter->calls, 4);

  // LCCP too (it segments the organized frame only).
  live.setKeyframeSegmenter (std::make_shared<plc::LccpKeyframeSegmenter<PointT>>());
  EXPECT_FALSE (live.addKeyframe (sparse));
  // Back to the paper's stage.
  live.setKeyframeSegmenter (nullptr);
  EXPECT_TRUE (live.addKeyframe (sparse));
}

TEST (LiveClusteringSegmenter, OrganizedKeyframeKeepsTheTrackerFeatures)
{
  // rgbdFrameToCloud + placeFeaturesInOrganizedCloud: the world-frame grid of
  // the frame, with the features written at their pixels.
  const plc::SyntheticScene scene;
  plc::SyntheticFrame synthetic;
  plc::PinholeIntrinsics K = plc::syntheticDefaultIntrinsics();
  K.fx = K.fy = 131.25;
  K.cx = 79.5;
  K.cy = 59.5;
  plc::SyntheticRenderOptions options;
  options.width = 160;
  options.height = 120;
  ASSERT_TRUE (scene.render (
      plc::makeCameraPath (plc::CameraPath::Orbit, 5)[2], K, synthetic, options));
  plc::RgbdFrame frame;
  frame.bgr = synthetic.bgr;
  frame.depth_m = synthetic.depth;
  frame.K = K;
  frame.camera_to_world = synthetic.camera_to_world;
  pcl::PointCloud<PointT> organized, reference;
  ASSERT_TRUE (plc::rgbdFrameToCloud (frame, organized));
  plc::syntheticFrameToCloud (synthetic, reference);
  ASSERT_EQ (organized.width, 160u);
  ASSERT_EQ (organized.height, 120u);
  EXPECT_EQ (organized.sensor_origin_, reference.sensor_origin_);
  std::size_t finite = 0;
  for (std::size_t i = 0; i < organized.size(); ++i)
    if (std::isfinite (organized[i].x)) {
      ++finite;
      EXPECT_LT ((organized[i].getVector3fMap() - reference[i].getVector3fMap()).norm(),
                 1e-4f);
    }
  EXPECT_GT (finite, organized.size() / 2);

  pcl::PointCloud<PointT> features;
  std::vector<cv::Point2f> pixels = {{10.2f, 20.4f}, {10.4f, 20.4f}, {100.0f, 50.0f}};
  for (int k = 0; k < 3; ++k) {
    PointT p;
    p.x = p.y = p.z = static_cast<float> (k);
    p.label = static_cast<std::uint32_t> (7 + k);
    features.push_back (p);
  }
  pcl::Indices indices;
  ASSERT_TRUE (
      plc::placeFeaturesInOrganizedCloud (features, pixels, organized, indices));
  ASSERT_EQ (indices.size(), 3u);
  EXPECT_EQ (indices[0], 20 * 160 + 10);
  EXPECT_NE (indices[1], indices[0])
      << "a taken pixel moves the feature to a free neighbour";
  EXPECT_EQ (organized[static_cast<std::size_t> (indices[1])].label, 8u);
  EXPECT_EQ (organized[static_cast<std::size_t> (indices[2])].label, 9u);
  pixels[2] = {500.0f, 50.0f};
  EXPECT_FALSE (
      plc::placeFeaturesInOrganizedCloud (features, pixels, organized, indices));
}

TEST (SequenceAppMethods, DenseAndLccpOnASmallSyntheticSweep)
{
  const plc::SyntheticScene scene;
  const fs::path dir = smallSweep ("methods_sweep", scene);
  // Measured on this sequence (150 features per keyframe): dense 0.94
  // persistent ARI (its single keyframes 0.96), lccp 0.98 (single keyframes
  // 0.95); the paper's stage reaches 0.59 here.
  const auto dense =
      runAndScore (dir, scene, "dense", "-write_keyframes " + (dir / "kf").string());
  EXPECT_GT (dense.features, 200u);
  EXPECT_GE (dense.ari, 0.90);
  EXPECT_GE (dense.ari, dense.keyframe_ari - 0.05);
  const auto lccp = runAndScore (dir, scene, "lccp");
  EXPECT_GT (lccp.features, 200u);
  EXPECT_GE (lccp.ari, 0.94);
  EXPECT_GT (lccp.ari, lccp.keyframe_ari);

  // -write_keyframes still writes the sparse feature keyframes.
  pcl::PointCloud<PointT> kf;
  ASSERT_EQ (pcl::io::loadPCDFile ((dir / "kf" / "keyframe-000000.pcd").string(), kf),
             0);
  EXPECT_EQ (kf.height, 1u);
  EXPECT_LE (kf.size(), 150u);

  // ... which -method dense then refuses: not organized, file named.
  const fs::path log = dir / "refused.log";
  EXPECT_NE (plc_test::runLogged (plc_test::appDir() + "/pcl_live_cluster_sequence " +
                                      (dir / "kf").string() + " -o " +
                                      (dir / "out_refused").string() + " -method dense",
                                  log),
             0);
  const std::string text = plc_test::readFile (log);
  EXPECT_NE (text.find ("keyframe-000000.pcd: not organized"), std::string::npos)
      << text;
  EXPECT_NE (plc_test::runLogged (plc_test::appDir() + "/pcl_live_cluster_sequence " +
                                      (dir / "kf").string() + " -o " +
                                      (dir / "out_refused").string() + " -method lccp",
                                  log),
             0);
  EXPECT_NE (plc_test::readFile (log).find ("not organized"), std::string::npos)
      << plc_test::readFile (log);
  EXPECT_NE (plc_test::runLogged (plc_test::appDir() + "/pcl_live_cluster_sequence " +
                                      (dir / "kf").string() + " -o " +
                                      (dir / "out_refused").string() +
                                      " -method nonsense",
                                  log),
             0);
  EXPECT_NE (plc_test::readFile (log).find ("-method must be"), std::string::npos)
      << plc_test::readFile (log);
}

TEST (KeyframeAppMethods, DenseAndLccpOnAnOrganizedKeyframeAndRefusedOnASparseOne)
{
  const fs::path dir = plc_test::tempDir ("keyframe_methods");
  const std::string app = plc_test::appDir() + "/pcl_live_cluster_keyframe ";
  const std::string synthetic = plc_test::appDir() + "/pcl_live_cluster_synthetic ";
  const fs::path organized = dir / "organized.pcd";
  ASSERT_EQ (plc_test::runLogged (synthetic + "keyframe " + organized.string(),
                                  dir / "gen.log"),
             0)
      << plc_test::readFile (dir / "gen.log");
  pcl::PointCloud<PointT> truth_cloud;
  ASSERT_EQ (pcl::io::loadPCDFile (organized.string(), truth_cloud), 0);
  for (const std::string method : {"dense", "lccp"}) {
    const fs::path out = dir / (method + ".pcd"), log = dir / (method + ".log");
    ASSERT_EQ (plc_test::runLogged (app + organized.string() + " " + out.string() +
                                        " -method " + method + " -features_only",
                                    log),
               0)
        << plc_test::readFile (log);
    pcl::PointCloud<PointT> labelled;
    ASSERT_EQ (pcl::io::loadPCDFile (out.string(), labelled), 0);
    // Score against the object ids of the organized cloud, at the features.
    std::map<std::tuple<float, float, float>, int> object_at;
    for (const auto& p : truth_cloud)
      if (std::isfinite (p.x))
        object_at[std::make_tuple (p.x, p.y, p.z)] = static_cast<int> (p.label);
    std::vector<std::int64_t> truth, found;
    for (const auto& p : labelled) {
      const auto it = object_at.find (std::make_tuple (p.x, p.y, p.z));
      ASSERT_NE (it, object_at.end());
      truth.push_back (it->second);
      found.push_back (p.label);
    }
    const double ari = plc::adjustedRandIndex (truth, found);
    std::cout << method << " on the synthetic keyframe: " << labelled.size()
              << " features, ARI " << ari << std::endl;
    // Measured: dense 1.00, lccp 0.98 on 300 features.
    EXPECT_GT (labelled.size(), 250u);
    EXPECT_GE (ari, 0.95) << method;
  }
  // A sparse keyframe (the features of the output above) is refused.
  const fs::path log = dir / "sparse.log";
  EXPECT_NE (plc_test::runLogged (app + (dir / "dense.pcd").string() + " " +
                                      (dir / "x.pcd").string() + " -method lccp",
                                  log),
             0);
  EXPECT_NE (plc_test::readFile (log).find ("dense.pcd: not organized"),
             std::string::npos)
      << plc_test::readFile (log);
}
