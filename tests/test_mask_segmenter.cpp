// Per-frame instance masks of a 2D segmenter as the keyframe stage
// (MaskKeyframeSegmenter, -method masks), the spoiled synthetic masks it is
// tested on, and the persistent objects MCL makes of them.
#include <pcl/common/point_tests.h>
#include <pcl/io/pcd_io.h>
#include <pcl/search/kdtree.h>
#include <pcl/point_types.h>

#include <opencv2/imgcodecs.hpp>

#include "test_support.h"
#include <pcl_live_cluster/evaluation/frame_views.h>
#include <pcl_live_cluster/evaluation/mosd.h>
#include <pcl_live_cluster/evaluation/sequence_evaluation.h>
#include <pcl_live_cluster/evaluation/synthetic_masks.h>
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/mask_keyframe_segmenter.h>
#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <pcl_live_cluster/sequence/live_clustering.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;
using PointT = pcl::PointXYZRGBL;

namespace {
/** A W x H organized cloud at z = 1 in front of the identity camera. */
pcl::PointCloud<PointT>::Ptr
organizedCloud (int width, int height)
{
  pcl::PointCloud<PointT>::Ptr cloud (new pcl::PointCloud<PointT> (
      static_cast<std::uint32_t> (width), static_cast<std::uint32_t> (height)));
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      PointT& p = cloud->at (u, v);
      p.x = 0.01f * static_cast<float> (u);
      p.y = 0.01f * static_cast<float> (v);
      p.z = 1.0f;
    }
  return cloud;
}

/** 20 x 10: instance 7 on u < 8, 0 on 8 <= u < 12, instance 3 on u >= 12. */
cv::Mat
threeBandMask ()
{
  cv::Mat mask (10, 20, CV_16UC1, cv::Scalar (0));
  mask.colRange (0, 8).setTo (7);
  mask.colRange (12, 20).setTo (3);
  return mask;
}

std::vector<std::set<pcl::index_t>>
asSets (const std::vector<pcl::PointIndices>& clusters)
{
  std::vector<std::set<pcl::index_t>> sets;
  for (const auto& c : clusters)
    sets.emplace_back (c.indices.begin(), c.indices.end());
  return sets;
}

std::string
runSequenceApp (const std::string& args, const fs::path& log, int& rc)
{
  rc = plc_test::runApp ("pcl_live_cluster_sequence", args, log);
  return plc_test::readFile (log);
}
} // namespace

TEST (MaskKeyframeSegmenter,
      FeatureTakesTheInstanceOfItsPixelAndInstanceZeroIsUnassigned)
{
  const auto cloud = organizedCloud (20, 10);
  plc::Keyframe<PointT> kf;
  kf.cloud = cloud;
  // Features at (u, v): two on 7, one on 0, two on 3.
  const std::vector<std::pair<int, int>> pixels = {
      {1, 1}, {5, 8}, {10, 4}, {15, 2}, {19, 9}};
  pcl::IndicesPtr features (new pcl::Indices);
  for (const auto& [u, v] : pixels)
    features->push_back (v * 20 + u);
  plc::MaskKeyframeSegmenter<PointT> seg;
  seg.setBorderRadius (0);
  seg.setMask (threeBandMask(), "bands");
  std::vector<pcl::PointIndices> clusters;
  ASSERT_TRUE (seg.segmentKeyframe (kf, features, clusters));
  ASSERT_EQ (clusters.size(), 2u);
  const auto sets = asSets (clusters);
  EXPECT_EQ (sets[0], (std::set<pcl::index_t>{21, 165}));
  EXPECT_EQ (sets[1], (std::set<pcl::index_t>{55, 199}));
  EXPECT_EQ (seg.getFeatureInstances(), (std::vector<std::uint16_t>{7, 7, 0, 3, 3}));
  EXPECT_EQ (seg.getUnassignedCount(), 1u);
  EXPECT_EQ (seg.segmenterName(), "masks");
  EXPECT_FALSE (seg.requiresOrganizedCloud());
  // The mask is consumed: the next keyframe needs its own.
  EXPECT_FALSE (seg.hasMask());
  testing::internal::CaptureStderr();
  EXPECT_FALSE (seg.segmentKeyframe (kf, features, clusters));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE (err.find ("[pcl::live_cluster::MaskKeyframeSegmenter::segmentKeyframe] No "
                       "instance mask"),
             std::string::npos)
      << err;
}

TEST (MaskKeyframeSegmenter, SparseKeyframeFindsItsFeaturesPixelsByProjection)
{
  // A camera 1 m behind the origin looking along +x (camera z = world x),
  // features at known pixels of a 20 x 10 image.
  plc::PinholeIntrinsics K;
  K.fx = K.fy = 10.0;
  K.cx = 9.5;
  K.cy = 4.5;
  const Eigen::Matrix3f R = (Eigen::Matrix3f() << 0, 0, 1, 1, 0, 0, 0, 1, 0)
                                .finished(); // columns: camera x, y, z in world
  const Eigen::Vector3f c (-1.0f, 0.0f, 0.0f);
  pcl::PointCloud<PointT>::Ptr cloud (new pcl::PointCloud<PointT>);
  cloud->sensor_origin_ = Eigen::Vector4f (c.x(), c.y(), c.z(), 0.0f);
  cloud->sensor_orientation_ = Eigen::Quaternionf (R);
  const std::vector<std::pair<int, int>> pixels = {{2, 3}, {10, 5}, {17, 1}};
  for (const auto& [u, v] : pixels) {
    const float z = 2.0f;
    const Eigen::Vector3f cam ((u - 9.5f) / 10.0f * z, (v - 4.5f) / 10.0f * z, z);
    PointT p;
    p.getVector3fMap() = R * cam + c;
    cloud->push_back (p);
  }
  PointT behind; // behind the camera: no pixel
  behind.getVector3fMap() = c - Eigen::Vector3f (1.0f, 0.0f, 0.0f);
  cloud->push_back (behind);
  plc::Keyframe<PointT> kf;
  kf.cloud = cloud;
  kf.intrinsics = K;
  kf.image = cv::Mat (10, 20, CV_8UC3, cv::Scalar (0, 0, 0));
  plc::MaskKeyframeSegmenter<PointT> seg;
  seg.setBorderRadius (0);
  seg.setMask (threeBandMask());
  std::vector<pcl::PointIndices> clusters;
  pcl::IndicesPtr features (new pcl::Indices{0, 1, 2, 3});
  ASSERT_TRUE (seg.segmentKeyframe (kf, features, clusters));
  EXPECT_EQ (seg.getFeatureInstances(), (std::vector<std::uint16_t>{7, 0, 3, 0}));
  EXPECT_EQ (clusters.size(), 2u);
  // Without intrinsics a sparse keyframe has no pixels.
  kf.intrinsics = plc::PinholeIntrinsics();
  kf.image.release();
  seg.setMask (threeBandMask(), "f.mask.png");
  testing::internal::CaptureStderr();
  EXPECT_FALSE (seg.segmentKeyframe (kf, features, clusters));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE (err.find ("f.mask.png"), std::string::npos) << err;
  EXPECT_NE (err.find ("intrinsics"), std::string::npos) << err;
}

TEST (MaskKeyframeSegmenter, BorderRuleLeavesFeaturesOnMaskBordersUnassigned)
{
  const auto cloud = organizedCloud (20, 10);
  plc::Keyframe<PointT> kf;
  kf.cloud = cloud;
  // (7, 5) is 1 px inside instance 7, (3, 5) deep inside, (13, 5) 2 px inside 3.
  pcl::IndicesPtr features (new pcl::Indices{5 * 20 + 7, 5 * 20 + 3, 5 * 20 + 13});
  plc::MaskKeyframeSegmenter<PointT> seg;
  std::vector<pcl::PointIndices> clusters;
  EXPECT_EQ (seg.getBorderRadius(), 0)
      << "the default, as the README's measurement chose";
  EXPECT_EQ (seg.getMinAgreement(), 1.0f);
  seg.setBorderRadius (1);
  seg.setMask (threeBandMask());
  ASSERT_TRUE (seg.segmentKeyframe (kf, features, clusters));
  EXPECT_EQ (seg.getFeatureInstances(), (std::vector<std::uint16_t>{0, 7, 3}));
  EXPECT_EQ (seg.getBorderSkippedCount(), 1u);
  EXPECT_EQ (asSets (clusters), (std::vector<std::set<pcl::index_t>>{{103}, {113}}));
  seg.setBorderRadius (2);
  seg.setMask (threeBandMask());
  ASSERT_TRUE (seg.segmentKeyframe (kf, features, clusters));
  EXPECT_EQ (seg.getFeatureInstances(), (std::vector<std::uint16_t>{0, 7, 0}));
  // A majority instead of unanimity: 3 of the 5 columns of (7, 5) are 7.
  seg.setMinAgreement (0.6f);
  seg.setMask (threeBandMask());
  ASSERT_TRUE (seg.segmentKeyframe (kf, features, clusters));
  EXPECT_EQ (seg.getFeatureInstances(), (std::vector<std::uint16_t>{7, 7, 3}));
  seg.setMinAgreement (0.0f);
  seg.setMask (threeBandMask());
  testing::internal::CaptureStderr();
  EXPECT_FALSE (seg.segmentKeyframe (kf, features, clusters));
  EXPECT_NE (testing::internal::GetCapturedStderr().find ("Invalid parameters"),
             std::string::npos);
}

TEST (MaskKeyframeSegmenter, MaskOfAnotherSizeOrTypeIsRejectedWithTheReason)
{
  const auto cloud = organizedCloud (20, 10);
  plc::Keyframe<PointT> kf;
  kf.cloud = cloud;
  pcl::IndicesPtr features (new pcl::Indices{0, 1, 2});
  plc::MaskKeyframeSegmenter<PointT> seg;
  std::vector<pcl::PointIndices> clusters;
  const auto rejected = [&] (const cv::Mat& mask, const std::string& expected) {
    seg.setMask (mask, "frame-000001.mask.png");
    testing::internal::CaptureStderr();
    EXPECT_FALSE (seg.segmentKeyframe (kf, features, clusters));
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE (err.find ("[pcl::live_cluster::MaskKeyframeSegmenter::segmentKeyframe] "
                         "frame-000001.mask.png"),
               std::string::npos)
        << err;
    EXPECT_NE (err.find (expected), std::string::npos) << err;
    EXPECT_TRUE (clusters.empty());
  };
  rejected (cv::Mat (20, 40, CV_16UC1, cv::Scalar (1)),
            "the mask is 40x20 but the frame is 20x10");
  rejected (cv::Mat (10, 20, CV_8UC1, cv::Scalar (1)),
            "not a 16-bit single-channel image (8-bit, 1 channel)");
  rejected (cv::Mat (10, 20, CV_8UC3, cv::Scalar (1, 2, 3)), "(8-bit, 3 channels)");
  rejected (cv::Mat (10, 20, CV_16UC3, cv::Scalar (1, 2, 3)), "(16-bit, 3 channels)");

  // The same checks on files, each problem naming the file.
  const fs::path dir = plc_test::tempDir ("mask_files");
  cv::Mat mask;
  std::string problem;
  const auto bad = [&] (const fs::path& file, const std::string& expected) {
    EXPECT_FALSE (plc::readInstanceMask (file.string(), 20, 10, mask, &problem));
    EXPECT_EQ (problem.rfind (file.string(), 0), 0u) << problem;
    EXPECT_NE (problem.find (expected), std::string::npos) << problem;
    EXPECT_TRUE (mask.empty());
  };
  ASSERT_TRUE (cv::imwrite ((dir / "good.mask.png").string(), threeBandMask()));
  EXPECT_TRUE (
      plc::readInstanceMask ((dir / "good.mask.png").string(), 20, 10, mask, &problem))
      << problem;
  EXPECT_EQ (mask.type(), CV_16UC1);
  EXPECT_EQ (cv::countNonZero (mask != threeBandMask()), 0);
  EXPECT_FALSE (
      plc::readInstanceMask ((dir / "good.mask.png").string(), 40, 20, mask, &problem));
  EXPECT_NE (problem.find ("the mask is 20x10 but the frame is 40x20"),
             std::string::npos)
      << problem;
  cv::Mat eight;
  threeBandMask().convertTo (eight, CV_8U);
  ASSERT_TRUE (cv::imwrite ((dir / "eight.mask.png").string(), eight));
  bad (dir / "eight.mask.png", "8-bit, 1 channel");
  cv::Mat colour (10, 20, CV_8UC3, cv::Scalar (0, 50, 100));
  ASSERT_TRUE (cv::imwrite ((dir / "colour.mask.png").string(), colour));
  bad (dir / "colour.mask.png", "8-bit, 3 channels");
  {
    std::ofstream junk (dir / "junk.mask.png");
    junk << "not a png";
  }
  bad (dir / "junk.mask.png", "unreadable");
  bad (dir / "none.mask.png", "missing");
}

TEST (MaskKeyframeSegmenter, LiveClusteringLeavesUnassignedFeaturesOutOfTheGraph)
{
  // Two keyframes of the same 5 features (ids 1..5); feature 3 is on no
  // instance in both, so it never reaches the map; ids differ per frame.
  const auto cloud = organizedCloud (20, 10);
  auto seg = std::make_shared<plc::MaskKeyframeSegmenter<PointT>>();
  seg->setBorderRadius (0);
  plc::LiveClustering<PointT> live;
  live.setKeyframeSegmenter (seg);
  plc::Keyframe<PointT> kf;
  kf.cloud = cloud;
  kf.indices.reset (new pcl::Indices{21, 165, 4 * 20 + 10, 55, 199});
  kf.ids = {1, 2, 3, 4, 5};
  for (int frame = 0; frame < 2; ++frame) {
    cv::Mat mask = threeBandMask();
    if (frame == 1) {
      mask.setTo (900, mask == 7);
      mask.setTo (17, mask == 3);
    }
    seg->setMask (mask, "frame");
    plc::KeyframeReport report;
    ASSERT_TRUE (live.addKeyframe (kf, &report));
    ASSERT_EQ (report.labels.size(), 5u);
    EXPECT_EQ (report.labels[2], -1) << "instance 0: skipped by the keyframe stage";
    EXPECT_EQ (report.labels[0], report.labels[1]);
    EXPECT_EQ (report.labels[3], report.labels[4]);
    EXPECT_NE (report.labels[0], report.labels[3]);
  }
  // No mask: the segmenter fails and the keyframe is refused.
  testing::internal::CaptureStderr();
  EXPECT_FALSE (live.addKeyframe (kf));
  testing::internal::GetCapturedStderr();
  live.flush();
  const auto result = live.clusterLabels();
  EXPECT_EQ (result->labels.size(), 4u);
  EXPECT_EQ (result->labels.count (3), 0u);
  EXPECT_EQ (result->labels.at (1), result->labels.at (2));
  EXPECT_EQ (result->labels.at (4), result->labels.at (5));
  EXPECT_NE (result->labels.at (1), result->labels.at (4));
}

TEST (SyntheticMasks, SpoilingSplitsMergesDropsAndShuffles)
{
  // Three side-by-side objects 1, 2, 3 on a 0 background.
  cv::Mat ids (40, 60, CV_32SC1, cv::Scalar (0));
  ids (cv::Rect (0, 10, 20, 20)).setTo (1);
  ids (cv::Rect (20, 10, 20, 20)).setTo (2);
  ids (cv::Rect (40, 10, 20, 20)).setTo (3);
  const auto instances = [] (const cv::Mat& m) {
    std::set<int> s;
    for (int v = 0; v < m.rows; ++v)
      for (int u = 0; u < m.cols; ++u)
        if (m.at<std::uint16_t> (v, u))
          s.insert (m.at<std::uint16_t> (v, u));
    return s;
  };
  cv::Mat mask;
  plc::MaskSpoiling clean;
  ASSERT_TRUE (plc::makeInstanceMask (ids, clean, 0, mask));
  ASSERT_EQ (mask.type(), CV_16UC1);
  cv::Mat as32;
  mask.convertTo (as32, CV_32S);
  EXPECT_EQ (cv::countNonZero (as32 != ids), 0) << "clean: the true ids";

  plc::MaskSpoiling s;
  std::string error;
  ASSERT_TRUE (plc::parseMaskSpoiling ("split:1", s, &error)) << error;
  ASSERT_TRUE (plc::makeInstanceMask (ids, s, 3, mask));
  EXPECT_EQ (instances (mask).size(), 6u) << "each object split in two";
  EXPECT_EQ (cv::countNonZero (mask), 3 * 400);
  ASSERT_TRUE (plc::parseMaskSpoiling ("merge:1", s, &error));
  ASSERT_TRUE (plc::makeInstanceMask (ids, s, 3, mask));
  EXPECT_EQ (instances (mask).size(), 1u) << "each joins its neighbour: one instance";
  ASSERT_TRUE (plc::parseMaskSpoiling ("drop:1", s, &error));
  ASSERT_TRUE (plc::makeInstanceMask (ids, s, 3, mask));
  EXPECT_EQ (cv::countNonZero (mask), 0);
  ASSERT_TRUE (plc::parseMaskSpoiling ("missing:1", s, &error));
  ASSERT_TRUE (plc::makeInstanceMask (ids, s, 3, mask));
  EXPECT_TRUE (mask.empty());
  ASSERT_TRUE (plc::parseMaskSpoiling ("shuffle+seed:5", s, &error));
  cv::Mat a, b;
  ASSERT_TRUE (plc::makeInstanceMask (ids, s, 1, a));
  ASSERT_TRUE (plc::makeInstanceMask (ids, s, 2, b));
  EXPECT_EQ (instances (a).size(), 3u);
  EXPECT_NE (instances (a), instances (b)) << "other ids every frame";
  EXPECT_NE (instances (a), (std::set<int>{1, 2, 3}));
  ASSERT_TRUE (plc::parseMaskSpoiling ("border:3+seed:2", s, &error));
  ASSERT_TRUE (plc::makeInstanceMask (ids, s, 1, a));
  ASSERT_TRUE (plc::makeInstanceMask (ids, s, 1, b));
  EXPECT_EQ (cv::countNonZero (a != b), 0) << "deterministic";
  EXPECT_NE (cv::countNonZero (a), 3 * 400) << "borders moved";
  for (const std::string spec :
       {"split:2", "merge:x", "border:99", "shuffle:1", "blur:1", ""})
    EXPECT_FALSE (plc::parseMaskSpoiling (spec, s, &error)) << spec;
  EXPECT_NE (error.find ("split:P"), std::string::npos) << error;
}

namespace {
/** Renders a 30-frame sweep with masks spoiled by \a spec, runs -method masks
 * with \a options, and scores the persistent clusters and the per-frame
 * masks (the keyframe clusters) against the scene's objects. */
plc::SequenceScore
runNoisyMasks (const std::string& name,
               const std::string& spec,
               const std::string& options)
{
  const fs::path dir = plc_test::tempDir (name);
  EXPECT_EQ (plc_test::runApp ("pcl_live_cluster_synthetic",
                               "sequence " + (dir / "scenes").string() +
                                   " -path sweep -frames 30 -masks " + spec,
                               dir / "synthetic.log"),
             0)
      << plc_test::readFile (dir / "synthetic.log");
  EXPECT_NE (plc_test::readFile (dir / "synthetic.log").find ("instance masks"),
             std::string::npos);
  int rc = 0;
  const std::string log =
      runSequenceApp ((dir / "scenes" / "sweep").string() + " -o " +
                          (dir / "out").string() + " -method masks " + options,
                      dir / "sequence.log",
                      rc);
  EXPECT_EQ (rc, 0) << log;
  EXPECT_NE (log.find ("keyframe stage: masks"), std::string::npos) << log;
  EXPECT_NE (log.find ("Masks: "), std::string::npos) << log;
  plc::SequenceRunResult run;
  std::string error;
  EXPECT_TRUE (plc::loadSequenceRun ((dir / "out").string(), run, &error)) << error;
  const plc::SyntheticScene scene;
  const auto s = plc::scoreSequenceRun (
      run, [&] (const Eigen::Vector3d& p) { return scene.objectAt (p, 0.02); });
  std::cout << "noisy masks (" << spec << ") " << options << ": " << s.features
            << " features, persistent ARI " << s.ari << " (" << s.clusters
            << " clusters, " << s.objects << " objects), per-frame mask ARI "
            << s.keyframe_ari << std::endl;
  // Unassigned features are written as -1 (skipped) in keyframes/<stem>.csv.
  std::size_t skipped = 0;
  for (const auto& kf : run.keyframes)
    for (const auto& e : kf)
      skipped += e.second < 0 ? 1 : 0;
  EXPECT_GT (skipped, 0u);
  EXPECT_GT (s.features, 250u);
  return s;
}
} // namespace

TEST (MaskSequenceApp, NoisyMasksFuseIntoPersistentObjectsThatBeatThePerFrameMasks)
{
  // Masks made from the true ids, spoiled every frame: objects split in two,
  // masks dropped (all zero or missing), ids shuffled, borders moved by up to
  // 2 px. Default parameters. (Measured: persistent 0.977, per frame 0.856.)
  const auto s = runNoisyMasks (
      "mask_app_noisy", "split:0.3+drop:0.1+missing:0.1+shuffle+border:2", "");
  EXPECT_GT (s.ari, s.keyframe_ari)
      << "the persistent clusters must beat the per-frame masks";
  EXPECT_GE (s.ari, 0.9);
}

TEST (MaskSequenceApp, MergedNeighboursAreSeparatedWithAHigherInflation)
{
  // The same with neighbours merged too (each instance joins its neighbour in
  // 10 % of the frames): MCL at the default inflation 2 keeps some merged
  // pairs together (measured 0.846 against 0.820 per frame), at 4 it
  // separates them (0.979), as the README's table shows.
  const auto s =
      runNoisyMasks ("mask_app_merged",
                     "split:0.3+merge:0.1+drop:0.1+missing:0.1+shuffle+border:2",
                     "-I 4");
  EXPECT_GT (s.ari, s.keyframe_ari)
      << "the persistent clusters must beat the per-frame masks";
  EXPECT_GE (s.ari, 0.9);
}

TEST (MaskSequenceApp, BadOrMissingMasksSkipTheirKeyframeWithAWarningNamingTheFile)
{
  const fs::path dir = plc_test::tempDir ("mask_app_bad");
  const fs::path seq = dir / "scenes" / "sweep";
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_synthetic",
                               "sequence " + (dir / "scenes").string() +
                                   " -path sweep -frames 16 -masks clean",
                               dir / "synthetic.log"),
             0);
  // Which frames are keyframes: the front end's frontend.csv of a clean run.
  int rc = 0;
  std::string log = runSequenceApp (seq.string() + " -o " + (dir / "clean").string() +
                                        " -method masks",
                                    dir / "clean.log",
                                    rc);
  ASSERT_EQ (rc, 0) << log;
  std::vector<std::string> keyframe_frames;
  {
    std::istringstream csv (plc_test::readFile (dir / "clean" / "frontend.csv"));
    std::string line;
    std::getline (csv, line);
    while (std::getline (csv, line))
      keyframe_frames.push_back (
          line.substr (line.find (',') + 1,
                       line.find (',', line.find (',') + 1) - line.find (',') - 1));
  }
  ASSERT_GE (keyframe_frames.size(), 6u);
  const auto mask_of = [&] (std::size_t k) {
    return seq / (keyframe_frames[k] + ".mask.png");
  };
  // Keyframe 1: another size; 2: 8-bit; 3: colour; 4: missing; 5: not a PNG.
  ASSERT_TRUE (
      cv::imwrite (mask_of (1).string(), cv::Mat (240, 320, CV_16UC1, cv::Scalar (2))));
  ASSERT_TRUE (
      cv::imwrite (mask_of (2).string(), cv::Mat (480, 640, CV_8UC1, cv::Scalar (2))));
  ASSERT_TRUE (cv::imwrite (mask_of (3).string(),
                            cv::Mat (480, 640, CV_8UC3, cv::Scalar (2, 3, 4))));
  fs::remove (mask_of (4));
  {
    std::ofstream junk (mask_of (5), std::ios::binary);
    junk << "\x89PNG garbage";
  }
  log =
      runSequenceApp (seq.string() + " -o " + (dir / "bad").string() + " -method masks",
                      dir / "bad.log",
                      rc);
  EXPECT_EQ (rc, 0) << "bad masks skip their keyframes, the run goes on\n" << log;
  const std::vector<std::pair<std::size_t, std::string>> expected = {
      {1, "the mask is 320x240 but the frame is 640x480"},
      {2, "the mask is not a 16-bit single-channel image (8-bit, 1 channel)"},
      {3, "the mask is not a 16-bit single-channel image (8-bit, 3 channels)"},
      {4, "no instance mask for this frame (file missing)"},
      {5, "unreadable instance mask"}};
  for (const auto& [k, why] : expected)
    EXPECT_NE (log.find (mask_of (k).string() + ": " + why), std::string::npos)
        << "keyframe " << k << ": no warning naming " << mask_of (k) << " (" << why
        << ")\n"
        << log;
  EXPECT_NE (log.find ("keyframe skipped"), std::string::npos) << log;
  EXPECT_NE (log.find (" keyframes with a usable mask, 5 skipped"), std::string::npos)
      << log;
  EXPECT_NE (log.find ("Done: "), std::string::npos) << log;
  // The skipped keyframes' features are all unclustered (-1).
  plc::SequenceRunResult run;
  std::string error;
  ASSERT_TRUE (plc::loadSequenceRun ((dir / "bad").string(), run, &error)) << error;
  ASSERT_EQ (run.keyframes.size(), keyframe_frames.size());
  for (std::size_t k = 1; k <= 5; ++k)
    for (const auto& e : run.keyframes[k])
      EXPECT_EQ (e.second, -1) << "keyframe " << k;

  // No keyframe with a usable mask: a clear error and a non-zero exit.
  for (const auto& e : fs::directory_iterator (seq))
    if (e.path().string().find (".mask.png") != std::string::npos)
      fs::remove (e.path());
  log = runSequenceApp (seq.string() + " -o " + (dir / "none").string() +
                            " -method masks",
                        dir / "none.log",
                        rc);
  EXPECT_EQ (rc, 3) << log;
  EXPECT_NE (log.find ("no keyframe has a usable instance mask"), std::string::npos)
      << log;
  // -method masks is this program's; the others refuse it by name.
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_sequence",
                               seq.string() + " -o " + (dir / "x").string() +
                                   " -method masks -mask_border -1",
                               dir / "badopt.log"),
             0);
  EXPECT_NE (plc_test::readFile (dir / "badopt.log").find ("-mask_border"),
             std::string::npos);
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_synthetic",
                               "sequence " + (dir / "s2").string() +
                                   " -path sweep -frames 2 -masks split:7",
                               dir / "badspec.log"),
             0);
  EXPECT_NE (plc_test::readFile (dir / "badspec.log").find ("split:7"),
             std::string::npos);
}

namespace {
/** Per object of the frame, the best IoU of its map features with one
 * persistent cluster, over the map features that lie on a labelled point
 * of the frame (within 2 cm). */
std::map<int, double>
bestIouPerObject (const plc::SequenceRunResult& run,
                  const pcl::PointCloud<PointT>& truth_cloud,
                  std::size_t min_features)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz (new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> object_of_point;
  for (const auto& p : truth_cloud)
    if (pcl::isXYZFinite (p) && p.label != 0) {
      xyz->push_back (pcl::PointXYZ (p.x, p.y, p.z));
      object_of_point.push_back (static_cast<int> (plc::mosdObjectLabel (p.label)));
    }
  pcl::search::KdTree<pcl::PointXYZ> tree;
  tree.setInputCloud (xyz);
  std::map<int, std::set<std::uint64_t>> objects;
  std::map<std::uint32_t, std::set<std::uint64_t>> clusters;
  for (const auto& [id, position] : run.positions) {
    const auto c = run.clusters.find (id);
    if (c == run.clusters.end())
      continue;
    std::vector<int> k (1);
    std::vector<float> d2 (1);
    const pcl::PointXYZ q (static_cast<float> (position.x()),
                           static_cast<float> (position.y()),
                           static_cast<float> (position.z()));
    if (tree.nearestKSearch (q, 1, k, d2) != 1 || d2[0] > 0.02f * 0.02f)
      continue;
    objects[object_of_point[static_cast<std::size_t> (k[0])]].insert (id);
    clusters[c->second].insert (id);
  }
  std::map<int, double> best;
  for (const auto& [object, members] : objects) {
    if (members.size() < min_features)
      continue;
    double top = 0.0;
    for (const auto& [cluster, cmembers] : clusters) {
      std::size_t both = 0;
      for (const auto id : members)
        both += cmembers.count (id);
      std::set<std::uint64_t> scored_cluster;
      for (const auto id : cmembers)
        for (const auto& o : objects)
          if (o.second.count (id))
            scored_cluster.insert (id);
      const double uni =
          static_cast<double> (members.size() + scored_cluster.size() - both);
      top = std::max (top, uni > 0.0 ? static_cast<double> (both) / uni : 0.0);
    }
    best[object] = top;
  }
  return best;
}
} // namespace

TEST (MaskSequenceApp,
      TrueMasksOnRealFramesGiveOnePersistentClusterPerObjectOnMosdScenes)
{
  // Real colour and depth with their true instance masks: each mOSD learn
  // scene seen from 24 poses along a 30 cm arc (re-projected, with the holes
  // of the sensor and of the re-projection), -method masks with the
  // defaults. Each object (the table too) must come out as one persistent
  // cluster: best IoU >= 0.9 for 95 % of the objects with 5 or more map
  // features, and no object below 0.75. Measured on all 45 scenes: 156 of
  // 157 objects at 0.9 or more, mean 0.991; the one miss (learn24, object 4:
  // 0.78) is a small object first seen with 1-3 features whose tracks end
  // before most of its features appear, so only one feature pair links the
  // two groups and MCL at -I 2 keeps them apart (-I 1.6 joins them).
  const std::string mosd = plc_test::sharedData ("mosd-learn");
  if (mosd.empty()) {
    if (plc_test::inCI())
      FAIL() << "../shared/data/mosd-learn is missing in CI";
    GTEST_SKIP() << "../shared/data/mosd-learn is absent";
  }
  const fs::path dir = plc_test::tempDir ("mask_real_frames");
  std::size_t objects = 0, recovered = 0;
  double iou_sum = 0.0, worst = 1.0;
  std::string worst_at;
  for (int scene = 0; scene < 45; scene += 4) {
    const std::string name = "learn" + std::to_string (scene);
    pcl::PointCloud<PointT> frame;
    ASSERT_EQ (pcl::io::loadPCDFile (mosd + "/" + name + ".pcd", frame), 0) << name;
    std::vector<float> z;
    for (const auto& p : frame)
      if (pcl::isXYZFinite (p))
        z.push_back (p.z);
    ASSERT_FALSE (z.empty());
    std::nth_element (z.begin(), z.begin() + z.size() / 2, z.end());
    const fs::path seq = dir / name;
    plc::FrameViewsInfo info;
    std::string error;
    ASSERT_TRUE (plc::writeOrganizedFrameViews (
        frame,
        plc::makeFrameViewPath (24, 0.3, std::abs (z[z.size() / 2])),
        seq.string(),
        &info,
        &error))
        << name << ": " << error;
    EXPECT_GT (info.mean_coverage, 0.3) << name;
    plc::SyntheticMaskCounts counts;
    ASSERT_TRUE (
        plc::writeSyntheticMasks (seq.string(), plc::MaskSpoiling(), &counts, &error))
        << error;
    int rc = 0;
    const std::string log = runSequenceApp (
        seq.string() + " -o " + (dir / (name + "_run")).string() + " -method masks",
        dir / (name + ".log"),
        rc);
    ASSERT_EQ (rc, 0) << name << "\n" << log;
    plc::SequenceRunResult run;
    ASSERT_TRUE (plc::loadSequenceRun ((dir / (name + "_run")).string(), run, &error))
        << error;
    const auto best = bestIouPerObject (run, info.cloud, 5);
    EXPECT_GE (best.size(), 2u) << name << ": the table and at least one object";
    for (const auto& [object, iou] : best) {
      ++objects;
      recovered += iou >= 0.9;
      iou_sum += iou;
      if (iou < worst) {
        worst = iou;
        worst_at = name + " object " + std::to_string (object);
      }
      EXPECT_GE (iou, 0.75) << name << " object " << object;
    }
  }
  EXPECT_GE (static_cast<double> (recovered), 0.95 * static_cast<double> (objects))
      << recovered << " of " << objects << " objects one persistent cluster; worst "
      << worst << " (" << worst_at << ")";
  std::cout << "true masks on real frames: " << recovered << " of " << objects
            << " objects one persistent cluster (IoU >= 0.9), mean best IoU "
            << iou_sum / std::max<std::size_t> (1, objects) << ", worst " << worst
            << " (" << worst_at << ")\n";
}

TEST (SyntheticApp, ViewsOfARealFrameAreAPosedSequenceWithMasksRealData)
{
  const std::string mosd = plc_test::sharedData ("mosd-learn");
  if (mosd.empty()) {
    if (plc_test::inCI())
      FAIL() << "../shared/data/mosd-learn is missing in CI";
    GTEST_SKIP() << "../shared/data/mosd-learn is absent";
  }
  const fs::path dir = plc_test::tempDir ("synthetic_views");
  const fs::path log = dir / "log.txt";
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_synthetic",
                               "views " + mosd + "/learn3.pcd " +
                                   (dir / "seq").string() +
                                   " -frames 6 -extent 0.1 -masks shuffle",
                               log),
             0)
      << plc_test::readFile (log);
  EXPECT_NE (plc_test::readFile (log).find ("6 views of"), std::string::npos)
      << plc_test::readFile (log);
  std::string error;
  const auto seq = plc::RgbdSequence::open ((dir / "seq").string(), &error);
  ASSERT_TRUE (seq) << error;
  ASSERT_EQ (seq->size(), 6u);
  EXPECT_TRUE (seq->hasPoses());
  plc::RgbdFrame f;
  ASSERT_TRUE (seq->read (5, f, &error)) << error;
  EXPECT_GT (cv::countNonZero (f.depth_m > 0.0f), 100000)
      << "most pixels keep their depth";
  const cv::Mat mask = cv::imread ((dir / "seq" / "frame-000005.mask.png").string(),
                                   cv::IMREAD_UNCHANGED);
  ASSERT_EQ (mask.type(), CV_16UC1);
  double top = 0.0;
  cv::minMaxLoc (mask, nullptr, &top);
  EXPECT_GT (top, 0.0);
}

TEST (SyntheticApp, ViewsOfAnUnorganizedCloudAreRefusedWithTheReason)
{
  const fs::path dir = plc_test::tempDir ("synthetic_views_bad");
  pcl::PointCloud<PointT> cloud;
  for (int i = 0; i < 200; ++i) {
    PointT p;
    p.x = 0.01f * static_cast<float> (i);
    p.y = 0.0f;
    p.z = 1.0f;
    cloud.push_back (p);
  }
  ASSERT_EQ (pcl::io::savePCDFileBinary ((dir / "flat.pcd").string(), cloud), 0);
  const fs::path log = dir / "log.txt";
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_synthetic",
                               "views " + (dir / "flat.pcd").string() + " " +
                                   (dir / "seq").string(),
                               log),
             0);
  const std::string text = plc_test::readFile (log);
  EXPECT_NE (text.find ("flat.pcd: the frame is not organized"), std::string::npos)
      << text;
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_synthetic",
                               "views " + (dir / "missing.pcd").string() + " " +
                                   (dir / "seq").string(),
                               log),
             0);
  EXPECT_NE (plc_test::readFile (log).find ("missing.pcd"), std::string::npos)
      << plc_test::readFile (log);
}
