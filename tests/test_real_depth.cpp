// Depth as real sensors deliver it: hole grids of depth registered to colour,
// dropout, holes on object borders, noise growing with z^2, quantisation,
// colour and depth misregistered; a run without depth fails with the reason;
// the real RealSense-class sequence gives its objects with the default method.
#include <pcl/common/point_tests.h>
#include <pcl/io/pcd_io.h>

#include <opencv2/imgcodecs.hpp>

#include "test_support.h"
#include <pcl_live_cluster/evaluation/sequence_evaluation.h>
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/depth_degradation.h>
#include <pcl_live_cluster/frontend/feature_tracker.h>
#include <pcl_live_cluster/frontend/organized_projection.h>
#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>
#include <pcl_live_cluster/keyframe/extensions/lccp_keyframe_segmenter.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <numeric>
#include <set>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace {
cv::Mat
constantDepth (float z, int width = 64, int height = 48)
{
  return cv::Mat (height, width, CV_32F, cv::Scalar (z));
}

double
validShare (const cv::Mat& depth)
{
  return cv::countNonZero (depth > 0.0f) / static_cast<double> (depth.total());
}

/** The figures of one sequence run. */
struct RunFigures {
  int exit_code = -1;
  double features_per_keyframe = 0.0;
  std::size_t min_features = 0;
  std::size_t map_features = 0;
  plc::SequenceScore score;
};

RunFigures
runSequence (const fs::path& input,
             const fs::path& out,
             const std::string& extra,
             const plc::TruthFunction& truth = nullptr)
{
  RunFigures f;
  const fs::path log = out.string() + ".log";
  f.exit_code = plc_test::runApp ("pcl_live_cluster_sequence",
                                  input.string() + " -o " + out.string() + " " + extra,
                                  log);
  EXPECT_EQ (f.exit_code, 0) << plc_test::readFile (log);
  plc::SequenceRunResult run;
  std::string error;
  if (!plc::loadSequenceRun (out.string(), run, &error)) {
    ADD_FAILURE() << error;
    return f;
  }
  f.map_features = run.clusters.size();
  f.min_features = run.keyframes.empty() ? 0 : std::numeric_limits<std::size_t>::max();
  for (const auto& kf : run.keyframes) {
    f.features_per_keyframe +=
        static_cast<double> (kf.size()) / static_cast<double> (run.keyframes.size());
    f.min_features = std::min (f.min_features, kf.size());
  }
  if (truth)
    f.score = plc::scoreSequenceRun (run, truth);
  return f;
}

/** A synthetic sweep of \a frames 640x480 frames in the 7-Scenes layout. */
bool
writeSweep (const plc::SyntheticScene& scene, std::size_t frames, const fs::path& dir)
{
  std::string error;
  const bool ok =
      plc::writeSyntheticSequence (scene,
                                   plc::makeCameraPath (plc::CameraPath::Sweep, frames),
                                   plc::syntheticDefaultIntrinsics(),
                                   dir.string(),
                                   &error);
  EXPECT_TRUE (ok) << error;
  return ok;
}

/** The degradations every stage that reads depth is tested on. Blobs come
 * first where combined: sensors lose depth on borders, then warping adds the grid. */
const std::vector<std::string>&
degradations ()
{
  static const std::vector<std::string> all = {"grid:2",
                                               "grid:3",
                                               "dropout:0.5",
                                               "blobs:0.05",
                                               "noise:0.0028",
                                               "quantise:0.001",
                                               "shift:2,0",
                                               "shift:3,2",
                                               "blobs:0.05+grid:3+noise:0.0028"};
  return all;
}
} // namespace

TEST (DepthDegradation, ParsesStepsAndRefusesNonsense)
{
  plc::DepthDegradation d;
  std::string error;
  ASSERT_TRUE (plc::parseDepthDegradation ("grid:3+noise:0.0028+shift:3,-2", d, &error))
      << error;
  ASSERT_EQ (d.steps.size(), 3u);
  EXPECT_EQ (d.steps[0].kind, plc::DepthDegradationStep::Kind::HoleGrid);
  EXPECT_EQ (d.steps[2].dx, 3);
  EXPECT_EQ (d.steps[2].dy, -2);
  EXPECT_EQ (d.describe(), "grid:3+noise:0.0028+shift:3,-2");
  for (const std::string bad : {"",
                                "grid",
                                "grid:1",
                                "grid:2.5",
                                "dropout:1.5",
                                "noise:abc",
                                "shift:3",
                                "shift:1.5,2",
                                "blur:3",
                                "grid:3+",
                                "quantise:0"}) {
    plc::DepthDegradation e;
    EXPECT_FALSE (plc::parseDepthDegradation (bad, e, &error)) << bad;
    EXPECT_FALSE (error.empty()) << bad;
  }
}

TEST (DepthDegradation, EachStepDegradesAsSpecified)
{
  plc::DepthDegradation d;
  ASSERT_TRUE (plc::parseDepthDegradation ("grid:2", d));
  cv::Mat z = constantDepth (1.0f);
  plc::degradeDepth (z, d, 0);
  EXPECT_DOUBLE_EQ (validShare (z), 0.25); // 32 of 64 columns x 24 of 48 rows
  EXPECT_EQ (z.at<float> (0, 0), 1.0f);
  EXPECT_EQ (z.at<float> (1, 0), 0.0f);
  EXPECT_EQ (z.at<float> (0, 1), 0.0f);

  ASSERT_TRUE (plc::parseDepthDegradation ("grid:3", d));
  z = constantDepth (1.0f, 63, 48);
  plc::degradeDepth (z, d, 0);
  EXPECT_NEAR (validShare (z), 4.0 / 9.0, 1e-9);

  ASSERT_TRUE (plc::parseDepthDegradation ("dropout:0.5", d));
  z = constantDepth (1.0f, 640, 480);
  plc::degradeDepth (z, d, 7);
  EXPECT_NEAR (validShare (z), 0.5, 0.01);
  cv::Mat again = constantDepth (1.0f, 640, 480);
  plc::degradeDepth (again, d, 7);
  EXPECT_EQ (cv::countNonZero (z != again), 0)
      << "the same frame index draws the same holes";

  ASSERT_TRUE (plc::parseDepthDegradation ("noise:0.0028", d));
  z = constantDepth (2.0f, 640, 480);
  plc::degradeDepth (z, d, 1);
  cv::Scalar mean, sd;
  cv::meanStdDev (z, mean, sd);
  EXPECT_NEAR (mean[0], 2.0, 0.001);
  EXPECT_NEAR (sd[0], 0.0028 * 4.0, 0.0005); // sigma = c z^2

  ASSERT_TRUE (plc::parseDepthDegradation ("quantise:0.001", d));
  z = constantDepth (1.23456f);
  plc::degradeDepth (z, d, 0);
  EXPECT_NEAR (z.at<float> (5, 5), 1.235f, 1e-6f);

  ASSERT_TRUE (plc::parseDepthDegradation ("shift:3,2", d));
  z = constantDepth (1.0f);
  z.at<float> (10, 10) = 2.0f;
  plc::degradeDepth (z, d, 0);
  EXPECT_EQ (z.at<float> (12, 13), 2.0f);
  EXPECT_EQ (z.at<float> (0, 0), 0.0f)
      << "pixels shifted in from outside have no depth";

  // Blobs only on the border between a near and a far half.
  ASSERT_TRUE (plc::parseDepthDegradation ("blobs:0.2", d));
  z = constantDepth (2.0f, 200, 100);
  z (cv::Rect (0, 0, 100, 100)).setTo (1.0f);
  plc::degradeDepth (z, d, 0);
  int holes = 0;
  for (int y = 0; y < z.rows; ++y)
    for (int x = 0; x < z.cols; ++x)
      if (z.at<float> (y, x) == 0.0f) {
        ++holes;
        EXPECT_LE (std::abs (x - 99.5), 7.0) << x << "," << y;
      }
  EXPECT_GT (holes, 100);
}

TEST (FeatureTrackerRealDepth, HoleGridDepthKeepsFeaturesAtTheirTrueDepth)
{
  const plc::SyntheticScene scene;
  const auto pose = plc::makeCameraPath (plc::CameraPath::Sweep, 1).front();
  plc::SyntheticFrame frame;
  ASSERT_TRUE (scene.render (pose, plc::syntheticDefaultIntrinsics(), frame));
  for (const std::string spec :
       {"grid:2", "grid:3", "dropout:0.5", "blobs:0.05+grid:3+noise:0.0028"}) {
    plc::DepthDegradation d;
    ASSERT_TRUE (plc::parseDepthDegradation (spec, d));
    plc::RgbdFrame f;
    f.bgr = frame.bgr;
    f.depth_m = frame.depth.clone();
    plc::degradeDepth (f.depth_m, d, 0);
    f.K = frame.K;
    f.camera_to_world = frame.camera_to_world;
    plc::FeatureTracker tracker;
    plc::TrackerKeyframe kf;
    std::string error;
    ASSERT_EQ (tracker.processFrame (f, &kf, &error),
               plc::FeatureTracker::FrameStatus::Keyframe)
        << error;
    std::size_t close = 0;
    for (std::size_t k = 0; k < kf.size(); ++k) {
      const float truth =
          frame.depth.at<float> (static_cast<int> (std::lround (kf.pixels[k].y)),
                                 static_cast<int> (std::lround (kf.pixels[k].x)));
      const auto& t = tracker.tracks()[k];
      close += truth > 0.0f && std::abs (t.depth - truth) <= 0.02f * truth ? 1 : 0;
    }
    std::cout << spec << ": " << kf.size() << " features in the first frame, " << close
              << " within 2 % of the true depth; depth "
              << 100.0 * tracker.lastStatistics().depth_valid_fraction << " % valid\n";
    EXPECT_GE (kf.size(), 250u) << spec;
    EXPECT_GE (close, kf.size() * 9 / 10) << spec;
  }
}

TEST (FeatureTrackerRealDepth, NoDepthKeepsNoFeatureAndSaysWhy)
{
  const plc::SyntheticScene scene;
  const auto pose = plc::makeCameraPath (plc::CameraPath::Sweep, 1).front();
  plc::SyntheticFrame frame;
  ASSERT_TRUE (scene.render (pose, plc::syntheticDefaultIntrinsics(), frame));
  plc::RgbdFrame f;
  f.bgr = frame.bgr;
  f.depth_m = cv::Mat::zeros (frame.depth.size(), CV_32F);
  f.K = frame.K;
  plc::FeatureTracker tracker;
  plc::TrackerKeyframe kf;
  ASSERT_EQ (tracker.processFrame (f, &kf), plc::FeatureTracker::FrameStatus::Keyframe);
  EXPECT_EQ (kf.size(), 0u);
  const auto& s = tracker.lastStatistics();
  EXPECT_EQ (s.depth_valid_fraction, 0.0);
  EXPECT_GT (s.corners, 100u);
  EXPECT_EQ (s.corners_no_depth, s.corners);
  const std::string why = s.shortfallReason();
  EXPECT_NE (why.find ("0 of 300 wanted features found"), std::string::npos) << why;
  EXPECT_NE (why.find ("without valid depth around them"), std::string::npos) << why;
  EXPECT_NE (why.find ("depth 0 % valid"), std::string::npos) << why;
}

TEST (DegradedSequences, SyntheticSweepHoldsUnderEachDegradation)
{
  const fs::path dir = plc_test::tempDir ("degraded_sweep");
  const plc::SyntheticScene scene;
  ASSERT_TRUE (writeSweep (scene, 16, dir / "sweep"));
  const plc::TruthFunction truth = [&scene] (const Eigen::Vector3d& p) {
    return scene.objectAt (p, 0.02);
  };
  const RunFigures base = runSequence (dir / "sweep", dir / "out_none", "", truth);
  std::cout << "undegraded: " << base.features_per_keyframe
            << " features per keyframe (min " << base.min_features << "), ARI "
            << base.score.ari << ", " << base.score.objects_recovered << " of "
            << base.score.objects_scored << " objects one cluster (IoU >= 0.8)\n";
  ASSERT_GE (base.score.ari, 0.9);
  for (const auto& spec : degradations()) {
    const RunFigures f =
        runSequence (dir / "sweep",
                     dir / ("out_" + std::to_string (&spec - &degradations()[0])),
                     "-degrade " + spec,
                     truth);
    std::cout << spec << ": " << f.features_per_keyframe
              << " features per keyframe (min " << f.min_features << "), ARI "
              << f.score.ari << ", " << f.score.objects_recovered << " of "
              << f.score.objects_scored << " objects one cluster\n";
    EXPECT_GE (f.min_features, 150u) << spec;
    EXPECT_GE (f.score.ari, std::min (0.9, base.score.ari - 0.05)) << spec;
    EXPECT_GE (f.score.objects_recovered + 1, base.score.objects_recovered) << spec;
  }
}

TEST (DegradedSequences, KitchenKeepsItsFeaturesUnderEachDegradation)
{
  PLC_REQUIRE_SHARED_DATA (kitchen, "7scenes-kitchen");
  // The first 4 keyframes (about 30 frames) of each run keep the test short
  // (also under the sanitizers); the floors do not depend on the length.
  const fs::path dir = plc_test::tempDir ("degraded_kitchen");
  const RunFigures base = runSequence (kitchen, dir / "out_none", "-stop_after 4");
  std::cout << "kitchen: " << base.features_per_keyframe
            << " features per keyframe (min " << base.min_features << "), "
            << base.map_features << " map features\n";
  ASSERT_GE (base.min_features, 200u);
  for (const auto& spec : degradations()) {
    const RunFigures f =
        runSequence (kitchen,
                     dir / ("out_" + std::to_string (&spec - &degradations()[0])),
                     "-stop_after 4 -degrade " + spec);
    std::cout << "kitchen, " << spec << ": " << f.features_per_keyframe
              << " features per keyframe (min " << f.min_features << "), "
              << f.map_features << " map features\n";
    EXPECT_GE (f.min_features, 150u) << spec;
    EXPECT_GE (f.map_features, base.map_features / 2) << spec;
  }
}

TEST (SequenceApp, DepthAllInvalidExitsNonZeroWithTheReason)
{
  const fs::path dir = plc_test::tempDir ("no_depth");
  const plc::SyntheticScene scene;
  ASSERT_TRUE (writeSweep (scene, 6, dir / "sweep"));
  // Every depth PNG zeroed: what a sensor with a broken projector delivers.
  for (const auto& e : fs::directory_iterator (dir / "sweep")) {
    if (e.path().string().find (".depth.png") != std::string::npos) {
      ASSERT_TRUE (cv::imwrite (e.path().string(), cv::Mat::zeros (480, 640, CV_16U)));
    }
  }
  const fs::path log = dir / "log.txt";
  EXPECT_EQ (
      plc_test::runApp ("pcl_live_cluster_sequence",
                        (dir / "sweep").string() + " -o " + (dir / "out").string(),
                        log),
      3);
  const std::string text = plc_test::readFile (log);
  EXPECT_NE (text.find ("no feature reached the global stage"), std::string::npos)
      << text;
  EXPECT_NE (text.find ("no frame has valid depth"), std::string::npos) << text;
  EXPECT_NE (text.find ("without valid depth around them"), std::string::npos) << text;
  EXPECT_EQ (text.find ("Done:"), std::string::npos) << text;
  EXPECT_TRUE (fs::exists (dir / "out" / "frontend.csv"));
}

TEST (RgbdSequence7Scenes, JpegColourAndFrameNumbersWithGaps)
{
  const fs::path dir = plc_test::tempDir ("jpeg_gaps");
  const plc::SyntheticScene scene;
  const auto poses = plc::makeCameraPath (plc::CameraPath::Sweep, 3);
  const plc::PinholeIntrinsics K = plc::syntheticDefaultIntrinsics();
  ASSERT_TRUE (
      plc::writeSyntheticIntrinsics ((dir / "camera-intrinsics.txt").string(), K));
  const std::size_t numbers[] = {
      17, 15, 21}; // not from 0, not contiguous, not in write order
  for (std::size_t i = 0; i < 3; ++i) {
    plc::SyntheticFrame f;
    ASSERT_TRUE (scene.render (poses[i], K, f));
    ASSERT_TRUE (plc::writeSevenScenesFrame (dir.string(), numbers[i], f));
    char stem[64];
    std::snprintf (stem, sizeof (stem), "frame-%06zu", numbers[i]);
    const fs::path png = dir / (std::string (stem) + ".color.png");
    ASSERT_TRUE (cv::imwrite ((dir / (std::string (stem) + ".color.jpg")).string(),
                              cv::imread (png.string()),
                              {cv::IMWRITE_JPEG_QUALITY, 90}));
    fs::remove (png);
  }
  std::string error;
  const auto seq = plc::RgbdSequence::open (dir.string(), &error);
  ASSERT_TRUE (seq) << error;
  ASSERT_EQ (seq->size(), 3u);
  const char* names[] = {"frame-000015", "frame-000017", "frame-000021"};
  for (std::size_t i = 0; i < 3; ++i) {
    plc::RgbdFrame f;
    ASSERT_TRUE (seq->read (i, f, &error)) << error;
    EXPECT_EQ (f.name, names[i]);
    EXPECT_EQ (f.bgr.size(), cv::Size (640, 480));
    EXPECT_GT (validShare (f.depth_m), 0.5);
  }
  plc::RgbdFrame first;
  ASSERT_TRUE (seq->read (0, first, &error));
  EXPECT_DOUBLE_EQ (first.timestamp, 15.0 / 30.0);
  // The real 300-frame kitchen run is stored with JPEG colour.
  const std::string long_kitchen = plc_test::sharedData ("7scenes-kitchen-long");
  if (long_kitchen.empty()) {
    if (plc_test::inCI())
      FAIL() << "../shared/data/7scenes-kitchen-long is missing in CI";
    return;
  }
  const auto real = plc::RgbdSequence::open (long_kitchen, &error);
  ASSERT_TRUE (real) << error;
  EXPECT_EQ (real->size(), 300u);
  plc::RgbdFrame f;
  ASSERT_TRUE (real->read (299, f, &error)) << error;
  EXPECT_EQ (f.name, "frame-000299");
}

namespace {
/** Four objects of realsense-box, each mostly in one persistent cluster of
 * the run in \a out and no two in one cluster. */
void
expectRealSenseObjectsInTheirOwnClusters (const std::string& box, const fs::path& out)
{
  // Four objects marked by hand in the first frame (camera = world there):
  // pixel boxes inside each, features whose projection falls in the box at
  // the depth the first frame has there.
  plc::SequenceRunResult run;
  std::string error;
  ASSERT_TRUE (plc::loadSequenceRun (out.string(), run, &error)) << error;
  plc::PinholeIntrinsics K;
  ASSERT_TRUE (plc::readIntrinsicsFile (box + "/camera-intrinsics.txt", K, &error))
      << error;
  const cv::Mat depth =
      cv::imread (box + "/frame-000015.depth.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ (depth.type(), CV_16UC1);
  // Floors: the share of the region's features in its most common cluster.
  // The book splits along its yellow border band (dense mode: 50-57 % in
  // one cluster, LCCP 98 %), and the pipe-cleaner box also holds the red
  // box under them: their floors are lower.
  struct Region {
    const char* name;
    cv::Rect box;
    double floor;
  };
  const Region regions[] = {{"glue bottle", cv::Rect (285, 130, 40, 170), 0.8},
                            {"book", cv::Rect (345, 110, 125, 150), 0.45},
                            {"pipe cleaners", cv::Rect (150, 275, 90, 80), 0.5},
                            {"cracker box", cv::Rect (505, 160, 130, 70), 0.8}};
  std::vector<std::uint32_t> dominant;
  for (const auto& r : regions) {
    std::map<std::uint32_t, std::size_t> count;
    std::size_t n = 0;
    for (const auto& e : run.positions) {
      const Eigen::Vector3d& p = e.second;
      if (!(p.z() > 0.0))
        continue;
      const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
      if (!(u >= r.box.x && u < r.box.x + r.box.width && v >= r.box.y &&
            v < r.box.y + r.box.height))
        continue; // (the boxes lie 2 px or more inside the image: the 5x5 window below
                  // stays in it)
      std::vector<float> around;
      for (int y = static_cast<int> (v) - 2; y <= static_cast<int> (v) + 2; ++y)
        for (int x = static_cast<int> (u) - 2; x <= static_cast<int> (u) + 2; ++x)
          if (depth.at<std::uint16_t> (y, x) > 0)
            around.push_back (depth.at<std::uint16_t> (y, x) / 1000.0f);
      if (around.empty())
        continue;
      std::nth_element (
          around.begin(), around.begin() + around.size() / 2, around.end());
      if (std::abs (around[around.size() / 2] - p.z()) > 0.03)
        continue; // another surface seen through the box from elsewhere
      ++count[run.clusters.at (e.first)];
      ++n;
    }
    ASSERT_GE (n, 10u) << r.name;
    const auto best = std::max_element (
        count.begin(), count.end(), [] (const auto& a, const auto& b) {
          return a.second < b.second;
        });
    const double share = static_cast<double> (best->second) / static_cast<double> (n);
    std::cout << r.name << ": " << n << " features, " << 100.0 * share
              << " % in persistent cluster " << best->first << " (" << count.size()
              << " clusters)\n";
    EXPECT_GE (share, r.floor) << r.name;
    dominant.push_back (best->first);
  }
  std::sort (dominant.begin(), dominant.end());
  EXPECT_EQ (std::unique (dominant.begin(), dominant.end()), dominant.end())
      << "two objects share a cluster";
}
} // namespace

TEST (RealSenseBox, DefaultMethodGivesTheObjectsTheirOwnClusters)
{
  PLC_REQUIRE_SHARED_DATA (box, "realsense-box");
  const fs::path dir = plc_test::tempDir ("realsense_box");
  const RunFigures f = runSequence (box, dir / "out", "");
  std::cout << "realsense-box: " << f.features_per_keyframe
            << " features per keyframe (min " << f.min_features << "), "
            << f.map_features << " map features\n";
  EXPECT_GE (f.min_features, 200u);
  EXPECT_GE (f.map_features, 400u);
  EXPECT_TRUE (fs::exists (dir / "out" / "frontend.csv"));
  expectRealSenseObjectsInTheirOwnClusters (box, dir / "out");
}

// Depth already aligned to colour with holes, and a hole grid on top (only a
// quarter of the pixels keep depth): tracks live through the frames without
// depth at their pixel (FeatureTracker::Parameters::max_frames_without_depth),
// so features are still seen in several keyframes. Dropped at once, 205
// features reached the global stage (52 persistent clusters) instead of 744
// (23). The objects themselves split more at this depth density (the book
// 32 % in one cluster, the pipe cleaners 48 %): a keyframe-stage limit.
TEST (RealSenseBox, AHoleGridOnTopKeepsTheTracks)
{
  PLC_REQUIRE_SHARED_DATA (box, "realsense-box");
  const fs::path dir = plc_test::tempDir ("realsense_box_grid");
  const RunFigures f = runSequence (box, dir / "out", "-degrade grid:2");
  std::cout << "realsense-box, grid:2: " << f.features_per_keyframe
            << " features per keyframe (min " << f.min_features << "), "
            << f.map_features << " map features\n";
  EXPECT_GE (f.min_features, 200u);
  EXPECT_GE (f.map_features, 500u);
  plc::SequenceRunResult run;
  std::string error;
  ASSERT_TRUE (plc::loadSequenceRun ((dir / "out").string(), run, &error)) << error;
  std::set<std::uint32_t> clusters;
  for (const auto& e : run.clusters)
    clusters.insert (e.second);
  std::cout << clusters.size() << " persistent clusters\n";
  EXPECT_LE (clusters.size(), 35u);
}

TEST (OrganizedProjection, AViewWithoutItsNanPointsReturnsToItsGrid)
{
  const plc::SyntheticScene scene;
  const auto pose = plc::makeCameraPath (plc::CameraPath::Orbit, 3)[1];
  plc::SyntheticFrame frame;
  ASSERT_TRUE (scene.render (pose, plc::syntheticDefaultIntrinsics(), frame));
  pcl::PointCloud<pcl::PointXYZRGBL> organized, sparse, back;
  plc::syntheticFrameToCloud (frame, organized);
  for (const auto& p : organized)
    if (pcl::isXYZFinite (p))
      sparse.push_back (p);
  sparse.sensor_origin_ = organized.sensor_origin_;
  sparse.sensor_orientation_ = organized.sensor_orientation_;
  std::string error;
  const long placed =
      plc::reprojectToOrganized (sparse, frame.K, 640, 480, back, &error);
  ASSERT_GT (placed, 0) << error;
  ASSERT_EQ (back.width, 640u);
  ASSERT_EQ (back.height, 480u);
  EXPECT_EQ (back.sensor_origin_, organized.sensor_origin_);
  std::size_t same = 0, finite = 0;
  for (std::size_t i = 0; i < organized.size(); ++i) {
    if (!pcl::isXYZFinite (organized[i])) {
      EXPECT_FALSE (pcl::isXYZFinite (back[i]))
          << "a point where the view had none, pixel " << i;
      continue;
    }
    ++finite;
    same += back[i].getVector3fMap() == organized[i].getVector3fMap() &&
                    back[i].label == organized[i].label
                ? 1
                : 0;
  }
  // Each point returns to its own pixel (rounding can move one by a pixel at most where
  // it lies on a half pixel).
  EXPECT_GE (same, finite * 999 / 1000) << same << " of " << finite;
  EXPECT_EQ (static_cast<std::size_t> (placed), finite);

  pcl::PointCloud<pcl::PointXYZRGBL> none;
  EXPECT_LT (plc::reprojectToOrganized (none, frame.K, 640, 480, back, &error), 0);
  EXPECT_NE (error.find ("no point"), std::string::npos) << error;
  EXPECT_LT (plc::reprojectToOrganized (
                 sparse, plc::PinholeIntrinsics(), 640, 480, back, &error),
             0);
}

TEST (KeyframeApp,
      UnorganizedViewIsReprojectedWithIntrinsicsAndClusteredAsTheOrganizedOne)
{
  const fs::path dir = plc_test::tempDir ("reproject_app");
  const fs::path organized_pcd = dir / "organized.pcd", sparse_pcd = dir / "sparse.pcd",
                 log = dir / "log.txt";
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_synthetic",
                               "keyframe " + organized_pcd.string(),
                               log),
             0)
      << plc_test::readFile (log);
  pcl::PointCloud<pcl::PointXYZRGBL> organized, sparse;
  ASSERT_EQ (pcl::io::loadPCDFile (organized_pcd.string(), organized), 0);
  for (const auto& p : organized)
    if (pcl::isXYZFinite (p))
      sparse.push_back (p);
  sparse.sensor_origin_ = organized.sensor_origin_;
  sparse.sensor_orientation_ = organized.sensor_orientation_;
  ASSERT_EQ (pcl::io::savePCDFileBinary (sparse_pcd.string(), sparse), 0);
  const plc::PinholeIntrinsics K = plc::syntheticDefaultIntrinsics();
  const std::string k = std::to_string (K.fx) + "," + std::to_string (K.fy) + "," +
                        std::to_string (K.cx) + "," + std::to_string (K.cy);
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_keyframe",
                               organized_pcd.string() + " " + (dir / "a.pcd").string(),
                               log),
             0)
      << plc_test::readFile (log);
  const std::string first = plc_test::readFile (log);
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_keyframe",
                               sparse_pcd.string() + " " + (dir / "b.pcd").string() +
                                   " -intrinsics " + k,
                               log),
             0)
      << plc_test::readFile (log);
  const std::string second = plc_test::readFile (log);
  EXPECT_NE (second.find ("Re-projected"), std::string::npos) << second;
  EXPECT_NE (second.find ("Keyframe stage: dense (organized cloud)"), std::string::npos)
      << second;
  auto clustersLine = [] (const std::string& text) {
    const auto at = text.find ("Final clusters:");
    return at == std::string::npos ? std::string()
                                   : text.substr (at, text.find ('\n', at) - at);
  };
  EXPECT_FALSE (clustersLine (first).empty()) << first;
  EXPECT_EQ (clustersLine (first), clustersLine (second)) << first << second;
  // Without -intrinsics the same file is an unorganized cloud of 10^5 points:
  // features chosen by uniform sampling (at most -max_features, 300), clustered
  // by sparse mode and written.
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_keyframe",
                               sparse_pcd.string() + " " + (dir / "c.pcd").string(),
                               log),
             0)
      << plc_test::readFile (log);
  EXPECT_NE (plc_test::readFile (log).find ("by uniform sampling"), std::string::npos)
      << plc_test::readFile (log);
  pcl::PointCloud<pcl::PointXYZRGBL> sampled;
  ASSERT_EQ (pcl::io::loadPCDFile ((dir / "c.pcd").string(), sampled), 0);
  EXPECT_GT (sampled.size(), 150u);
  EXPECT_LE (sampled.size(), 300u);
}

TEST (RealSenseBox, DenseStagesOnAFrameWithAHoleGrid)
{
  PLC_REQUIRE_SHARED_DATA (box, "realsense-box");
  std::string error;
  const auto seq = plc::RgbdSequence::open (box, &error);
  ASSERT_TRUE (seq) << error;
  plc::RgbdFrame frame;
  ASSERT_TRUE (seq->read (0, frame, &error)) << error;
  plc::FeatureTracker tracker;
  plc::TrackerKeyframe kf;
  ASSERT_EQ (tracker.processFrame (frame, &kf, &error),
             plc::FeatureTracker::FrameStatus::Keyframe)
      << error;
  ASSERT_GE (kf.size(), 250u);
  EXPECT_LT (tracker.lastStatistics().depth_valid_fraction, 0.5)
      << "the frame has its hole grid";
  pcl::PointCloud<pcl::PointXYZRGBL>::Ptr organized (
      new pcl::PointCloud<pcl::PointXYZRGBL>);
  pcl::IndicesPtr features (new pcl::Indices);
  ASSERT_TRUE (plc::rgbdFrameToCloud (frame, *organized, 0.1f, 10.0f, &error)) << error;
  ASSERT_TRUE (plc::placeFeaturesInOrganizedCloud (
      *kf.cloud, kf.pixels, *organized, *features, &error))
      << error;

  // DepthEdgeTerm: pairs of features on the front of the cracker box (one
  // plane, marked by hand) are not cut with the holes bridged; read as
  // missing samples, the holes cut most of them.
  pcl::Indices face;
  for (std::size_t k = 0; k < kf.size(); ++k)
    if (cv::Rect (505, 160, 130, 70)
            .contains (cv::Point (static_cast<int> (kf.pixels[k].x),
                                  static_cast<int> (kf.pixels[k].y))))
      face.push_back ((*features)[k]);
  ASSERT_GE (face.size(), 10u);
  auto cutShare = [&] (bool fill) {
    plc::DepthEdgeTerm<pcl::PointXYZRGBL> term;
    term.setFillHoles (fill);
    Eigen::MatrixXf d = Eigen::MatrixXf::Zero (static_cast<Eigen::Index> (face.size()),
                                               static_cast<Eigen::Index> (face.size()));
    term.apply (*organized, face, d);
    return static_cast<double> (term.getStatistics().cut) /
           static_cast<double> (term.getStatistics().pairs);
  };
  const double with_fill = cutShare (true), without = cutShare (false);
  std::cout << "cracker box front: " << face.size() << " features, "
            << 100.0 * with_fill << " % of pairs cut (" << 100.0 * without
            << " % with holes as missing samples)\n";
  EXPECT_LE (with_fill, 0.1); // 4.9 % on this frame
  EXPECT_GE (without, 0.2);   // 29 %
  EXPECT_GE (without, 3.0 * with_fill);

  // LCCP: supervoxels of the points with depth give every feature a segment.
  plc::LccpKeyframeSegmenter<pcl::PointXYZRGBL> lccp;
  plc::Keyframe<pcl::PointXYZRGBL> keyframe;
  keyframe.cloud = organized;
  std::vector<pcl::PointIndices> clusters;
  ASSERT_TRUE (lccp.segmentKeyframe (keyframe, features, clusters));
  std::size_t singletons = 0;
  for (const auto& c : clusters)
    singletons += c.indices.size() == 1 ? 1 : 0;
  std::cout << "lccp: " << clusters.size() << " clusters of " << features->size()
            << " features, " << singletons << " singletons\n";
  EXPECT_GE (clusters.size(), 3u);
  EXPECT_LE (singletons, features->size() / 10);
}

TEST (SequenceApp, FolderOfViewsWithoutTheirNanPointsIsReprojectedWithIntrinsics)
{
  const fs::path dir = plc_test::tempDir ("views_reprojected");
  const plc::SyntheticScene scene;
  const auto poses = plc::makeCameraPath (plc::CameraPath::Sweep, 8);
  fs::create_directories (dir / "views");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    plc::SyntheticFrame frame;
    ASSERT_TRUE (scene.render (poses[i], plc::syntheticDefaultIntrinsics(), frame));
    pcl::PointCloud<pcl::PointXYZRGBL> organized, view;
    plc::syntheticFrameToCloud (frame, organized);
    for (const auto& p : organized)
      if (pcl::isXYZFinite (p)) {
        view.push_back (p);
        view.back().label = 0; // object ids are not feature ids
      }
    view.sensor_origin_ = organized.sensor_origin_;
    view.sensor_orientation_ = organized.sensor_orientation_;
    char name[32];
    std::snprintf (name, sizeof (name), "view-%02zu.pcd", i);
    ASSERT_EQ (
        pcl::io::savePCDFileBinaryCompressed ((dir / "views" / name).string(), view),
        0);
  }
  const plc::PinholeIntrinsics K = plc::syntheticDefaultIntrinsics();
  const std::string k = std::to_string (K.fx) + "," + std::to_string (K.fy) + "," +
                        std::to_string (K.cx) + "," + std::to_string (K.cy);
  const plc::TruthFunction truth = [&scene] (const Eigen::Vector3d& p) {
    return scene.objectAt (p, 0.02);
  };
  const RunFigures f =
      runSequence (dir / "views", dir / "out", "-intrinsics " + k, truth);
  const std::string log = plc_test::readFile (dir.string() + "/out.log");
  EXPECT_NE (log.find ("keyframe stage: dense"), std::string::npos) << log;
  EXPECT_NE (log.find ("features detected on its image"), std::string::npos) << log;
  std::cout << "8 views re-projected: " << f.features_per_keyframe
            << " features per keyframe, " << f.map_features << " map features, ARI "
            << f.score.ari << ", " << f.score.objects_recovered << " of "
            << f.score.objects_scored << " objects one cluster\n";
  EXPECT_GE (f.min_features, 200u);
  EXPECT_GE (f.map_features, 150u);
  EXPECT_GE (f.score.ari, 0.8);
}
