// Tests of the RGB-D front end: detection, tracking with persistent ids,
// geometric checks, keyframe selection, keyframe output and files.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "test_support.h"
#include <pcl_live_cluster/frontend/feature_tracker.h>
#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <random>
#include <set>

namespace fs = std::filesystem;
using namespace pcl::live_cluster;

namespace {
/** A fresh, empty folder per test, removed when the program ends. */
fs::path
scratch (const std::string& name)
{
  return plc_test::scratchDir ("plc_ft", name);
}

/** A textured plane z = plane_z (world) rendered by ray casting + cv::remap. */
struct PlaneScene {
  cv::Mat texture;             // CV_8UC3
  double texels_per_m = 200.0; // 5 mm texels
  double x0 = -2.5, y0 = -2.5; // world position of texel (0, 0)
  double plane_z = 2.0;
  PinholeIntrinsics K{525.0, 525.0, 319.5, 239.5};
  int W = 640, H = 480;

  explicit PlaneScene (unsigned seed = 7)
  {
    cv::Mat small (200, 200, CV_8UC3);
    cv::RNG rng (seed);
    rng.fill (small, cv::RNG::UNIFORM, 0, 256);
    cv::resize (small, texture, cv::Size (1000, 1000), 0, 0, cv::INTER_CUBIC);
  }

  /** True world point seen at pixel (u, v) from camera_to_world T. */
  Eigen::Vector3d
  surface (const Eigen::Isometry3d& T,
           double u,
           double v,
           double* depth = nullptr) const
  {
    const Eigen::Vector3d dc ((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
    const Eigen::Vector3d dw = T.linear() * dc;
    const double s = (plane_z - T.translation().z()) / dw.z();
    if (depth)
      *depth = s;
    return T.translation() + s * dw;
  }

  RgbdFrame
  render (const Eigen::Isometry3d& T, std::size_t index) const
  {
    cv::Mat mapx (H, W, CV_32F), mapy (H, W, CV_32F);
    RgbdFrame f;
    f.depth_m.create (H, W, CV_32F);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        double d;
        const Eigen::Vector3d p = surface (T, u, v, &d);
        mapx.at<float> (v, u) = static_cast<float> ((p.x() - x0) * texels_per_m);
        mapy.at<float> (v, u) = static_cast<float> ((p.y() - y0) * texels_per_m);
        f.depth_m.at<float> (v, u) = static_cast<float> (d);
      }
    cv::remap (texture,
               f.bgr,
               mapx,
               mapy,
               cv::INTER_LINEAR,
               cv::BORDER_CONSTANT,
               cv::Scalar (0, 0, 0));
    f.camera_to_world = T;
    f.K = K;
    f.timestamp = index / 30.0;
    f.name = "synthetic-" + std::to_string (index);
    return f;
  }
};

Eigen::Isometry3d
syntheticPose (int k)
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd (0.2 * k * M_PI / 180.0, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd (0.1 * k * M_PI / 180.0, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d (0.008 * k, 0.003 * k, 0.002 * k);
  return T;
}

double
median (std::vector<double> v)
{
  if (v.empty())
    return std::nan ("");
  std::nth_element (v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}
} // namespace

// ------------------------------------------------------------------ synthetic

TEST (FeatureTracker, SyntheticPlaneKeepsIdsAndWorldPositions)
{
  const PlaneScene scene;
  FeatureTracker tracker;
  const int frames = 40;
  std::map<std::uint64_t, std::vector<Eigen::Vector3d>> kf_positions;
  std::map<std::uint64_t, Eigen::Vector3d> first_truth;
  std::set<std::uint64_t> first_ids;
  std::size_t keyframes = 0, expected_keyframes = 0;
  Eigen::Isometry3d last_kf = syntheticPose (0);
  double max_world_error = 0.0;
  std::vector<double> pixel_errors;
  for (int k = 0; k < frames; ++k) {
    const RgbdFrame f = scene.render (syntheticPose (k), static_cast<std::size_t> (k));
    // The selection rule, replicated: first frame, or > 5 cm / 5 deg.
    const Eigen::Isometry3d rel = last_kf.inverse() * f.camera_to_world;
    const bool expect_kf =
        k == 0 || rel.translation().norm() > 0.05 ||
        Eigen::AngleAxisd (rel.rotation()).angle() > 5.0 * M_PI / 180.0;
    if (expect_kf) {
      ++expected_keyframes;
      last_kf = f.camera_to_world;
    }
    TrackerKeyframe kf;
    std::string error;
    const auto status = tracker.processFrame (f, &kf, &error);
    ASSERT_NE (status, FeatureTracker::FrameStatus::Invalid) << error;
    EXPECT_EQ (status == FeatureTracker::FrameStatus::Keyframe, expect_kf)
        << "frame " << k;
    EXPECT_LE (tracker.tracks().size(), 300u);
    if (k == 0) {
      EXPECT_GE (tracker.tracks().size(), 250u); // the texture is rich
      for (const auto& t : tracker.tracks())
        first_ids.insert (t.id);
    }
    // Every live track: its pixel is where the true surface point projects.
    for (const auto& t : tracker.tracks()) {
      if (!first_truth.count (t.id)) {
        // Truth of the feature: the surface point under its first pixel.
        first_truth[t.id] = scene.surface (f.camera_to_world, t.pixel.x, t.pixel.y);
        continue;
      }
      double u, v;
      ASSERT_TRUE (projectPoint (
          scene.K, f.camera_to_world.inverse() * first_truth[t.id], u, v));
      pixel_errors.push_back (std::hypot (u - t.pixel.x, v - t.pixel.y));
      max_world_error =
          std::max (max_world_error, (t.world - first_truth[t.id]).norm());
    }
    if (status == FeatureTracker::FrameStatus::Keyframe) {
      ++keyframes;
      ASSERT_TRUE (kf.cloud);
      ASSERT_EQ (kf.cloud->size(), kf.ids.size());
      ASSERT_EQ (kf.pixels.size(), kf.ids.size());
      ASSERT_EQ (kf.keyframe_counts.size(), kf.ids.size());
      EXPECT_EQ (kf.frame_index, static_cast<std::size_t> (k));
      EXPECT_EQ (kf.keyframe_index, keyframes - 1);
      EXPECT_EQ (kf.bgr.size(), f.bgr.size());
      EXPECT_DOUBLE_EQ (kf.K.fx, scene.K.fx);
      EXPECT_LT ((kf.cloud->sensor_origin_.head<3>().cast<double>() -
                  f.camera_to_world.translation())
                     .norm(),
                 1e-6);
      EXPECT_LT ((kf.cloud->sensor_orientation_.toRotationMatrix().cast<double>() -
                  f.camera_to_world.linear())
                     .norm(),
                 1e-6);
      std::set<std::uint64_t> unique (kf.ids.begin(), kf.ids.end());
      EXPECT_EQ (unique.size(), kf.ids.size());
      for (std::size_t i = 0; i < kf.ids.size(); ++i) {
        const auto& p = (*kf.cloud)[i];
        EXPECT_EQ (p.label, static_cast<std::uint32_t> (kf.ids[i]));
        EXPECT_NEAR (p.z, scene.plane_z, 0.01);
        // Colour of the pixel, BGR -> RGB.
        const cv::Vec3b c =
            f.bgr.at<cv::Vec3b> (static_cast<int> (std::lround (kf.pixels[i].y)),
                                 static_cast<int> (std::lround (kf.pixels[i].x)));
        EXPECT_EQ (p.r, c[2]);
        EXPECT_EQ (p.b, c[0]);
        EXPECT_EQ (kf.keyframe_counts[i], tracker.keyframeObservations (kf.ids[i]));
        EXPECT_GE (kf.pixels[i].x, 7.0f - 0.5f);
        EXPECT_LE (kf.pixels[i].x, scene.W - 8 + 0.5f);
        kf_positions[kf.ids[i]].push_back (p.getVector3fMap().cast<double>());
      }
    }
  }
  EXPECT_EQ (keyframes, expected_keyframes);
  EXPECT_GE (keyframes, 5u);
  // Tracked pixel vs the true projection of the feature's surface point
  // (frame-to-frame LK drifts a little over 40 frames).
  std::sort (pixel_errors.begin(), pixel_errors.end());
  ASSERT_FALSE (pixel_errors.empty());
  const double p50 = pixel_errors[pixel_errors.size() / 2],
               p95 = pixel_errors[pixel_errors.size() * 95 / 100];
  std::cout << "synthetic: pixel error vs truth p50 " << p50 << " p95 " << p95
            << " max " << pixel_errors.back() << " px; world error max "
            << max_world_error * 100 << " cm\n";
  EXPECT_LT (p50, 0.15);
  EXPECT_LT (p95, 0.5);
  EXPECT_LT (pixel_errors.back(), 1.5);
  EXPECT_LT (max_world_error, 0.01) << "back-projected world point vs truth";

  // Many features of the first frame survive to the end under their first id.
  std::size_t survivors = 0;
  for (const auto& t : tracker.tracks())
    survivors += first_ids.count (t.id);
  EXPECT_GE (survivors, first_ids.size() / 3) << "of " << first_ids.size();
  // World positions of one id across keyframes: < 1 cm apart.
  double worst = 0.0;
  std::size_t multi = 0, long_tracks = 0;
  for (const auto& [id, pos] : kf_positions) {
    if (pos.size() < 2)
      continue;
    ++multi;
    long_tracks += pos.size() >= 4;
    for (const auto& p : pos)
      worst = std::max (worst, (p - pos.front()).norm());
  }
  EXPECT_GT (multi, 200u);
  EXPECT_GT (long_tracks, 100u);
  EXPECT_LT (worst, 0.01);
  // Every created feature got one id.
  EXPECT_EQ (tracker.nextId(), first_truth.size());
}

TEST (FeatureTracker, RejectsTracksThatContradictThePose)
{
  const PlaneScene scene;
  const RgbdFrame f0 = scene.render (syntheticPose (0), 0);
  RgbdFrame f1 = scene.render (syntheticPose (1), 1);
  {
    // Correct pose: almost everything survives.
    FeatureTracker tracker;
    tracker.processFrame (f0);
    tracker.processFrame (f1);
    const auto& s = tracker.lastStatistics();
    EXPECT_GT (s.tracks_in, 250u);
    EXPECT_LT (s.lost_reprojection + s.lost_3d, s.tracks_in / 50);
  }
  {
    // Pose off by 5 cm sideways (~13 px at 2 m): the prediction check fires.
    FeatureTracker tracker;
    tracker.processFrame (f0);
    RgbdFrame bad = f1;
    bad.camera_to_world.translation().x() += 0.05;
    tracker.processFrame (bad);
    const auto& s = tracker.lastStatistics();
    EXPECT_GT (s.lost_reprojection, s.tracks_in * 9 / 10);
  }
  {
    // Depth 10 % too far, pose right: the pixel matches the prediction but
    // the back-projected point moved by ~20 cm: the 3D check fires.
    FeatureTracker tracker;
    tracker.processFrame (f0);
    RgbdFrame bad = f1;
    bad.depth_m = f1.depth_m * 1.1;
    tracker.processFrame (bad);
    const auto& s = tracker.lastStatistics();
    EXPECT_GT (s.lost_3d, s.tracks_in * 9 / 10);
    EXPECT_LT (s.lost_reprojection, s.tracks_in / 50);
  }
  {
    // No depth, no frame without depth allowed: tracks are dropped, nothing
    // new can be detected.
    FeatureTracker::Parameters p;
    p.max_frames_without_depth = 0;
    FeatureTracker tracker (p);
    tracker.processFrame (f0);
    RgbdFrame bad = f1;
    // A new buffer: assigning a MatExpr would write into f1's shared one.
    bad.depth_m = cv::Mat (f1.depth_m.size(), CV_32F, cv::Scalar (0.0));
    tracker.processFrame (bad);
    const auto& s = tracker.lastStatistics();
    EXPECT_EQ (s.lost_depth + s.lost_flow + s.lost_border, s.tracks_in);
    EXPECT_EQ (s.kept_without_depth, 0u);
    EXPECT_EQ (s.detected, 0u);
    EXPECT_TRUE (tracker.tracks().empty());
  }
  {
    // By default a track lives through max_frames_without_depth frames
    // without depth on its 2D match, keeping its id and its last measured
    // point (a keyframe takes that point), and is dropped after them.
    FeatureTracker tracker;
    const int allowed = tracker.getParameters().max_frames_without_depth;
    ASSERT_GT (allowed, 0);
    tracker.processFrame (f0);
    std::map<std::uint64_t, Eigen::Vector3d> measured;
    for (const auto& t : tracker.tracks())
      measured[t.id] = t.world;
    const std::size_t before = tracker.tracks().size();
    RgbdFrame bad = f1;
    // A new buffer: assigning a MatExpr would write into f1's shared one.
    bad.depth_m = cv::Mat (f1.depth_m.size(), CV_32F, cv::Scalar (0.0));
    for (int k = 1; k <= allowed; ++k) {
      tracker.processFrame (bad);
      const auto& s = tracker.lastStatistics();
      EXPECT_EQ (s.lost_depth, 0u) << k;
      EXPECT_GT (s.kept_without_depth, before * 9 / 10) << k;
      for (const auto& t : tracker.tracks()) {
        ASSERT_TRUE (measured.count (t.id)) << "a new feature without depth";
        EXPECT_EQ (t.world, measured[t.id]);
        EXPECT_EQ (t.frames_without_depth, static_cast<std::uint32_t> (k));
      }
    }
    tracker.processFrame (bad);
    EXPECT_GT (tracker.lastStatistics().lost_depth, before * 9 / 10);
    EXPECT_TRUE (tracker.tracks().empty());
    // Depth back within the allowance: the count starts again.
    FeatureTracker again;
    again.processFrame (f0);
    again.processFrame (bad);
    again.processFrame (f1);
    ASSERT_FALSE (again.tracks().empty());
    for (const auto& t : again.tracks())
      EXPECT_EQ (t.frames_without_depth, 0u);
  }
}

TEST (FeatureTracker, DetectsOnlyWhereDepthIsValidAndPatchFits)
{
  const PlaneScene scene;
  RgbdFrame f = scene.render (syntheticPose (0), 0);
  // Left half without depth.
  f.depth_m (cv::Rect (0, 0, f.depth_m.cols / 2, f.depth_m.rows)).setTo (0.0f);
  FeatureTracker::Parameters p;
  p.max_features = 120;
  FeatureTracker tracker (p);
  ASSERT_EQ (tracker.processFrame (f), FeatureTracker::FrameStatus::Keyframe);
  EXPECT_EQ (tracker.tracks().size(), 120u);
  for (const auto& t : tracker.tracks()) {
    EXPECT_GE (t.pixel.x, f.depth_m.cols / 2 - 0.5f);
    EXPECT_GE (std::lround (t.pixel.y), 7);
    EXPECT_LE (std::lround (t.pixel.x), f.bgr.cols - 8);
    EXPECT_LE (std::lround (t.pixel.y), f.bgr.rows - 8);
    EXPECT_GT (t.depth, 0.0f);
  }
  for (std::size_t i = 0; i < tracker.tracks().size(); ++i)
    for (std::size_t j = i + 1; j < tracker.tracks().size(); ++j)
      EXPECT_GE (cv::norm (tracker.tracks()[i].pixel - tracker.tracks()[j].pixel),
                 7.0 - 1.0);
}

TEST (FeatureTracker, RefillsWithIdsOfTheirBirthFrameAndPixel)
{
  const PlaneScene scene;
  FeatureTracker tracker;
  // Large sideways motion: features leave the image, new ones replace them.
  std::uint64_t prev_created = 0;
  std::set<std::uint64_t> ids;
  for (int k = 0; k < 12; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = 0.06 * k; // ~16 px per frame, every frame a keyframe
    TrackerKeyframe kf;
    const RgbdFrame f = scene.render (T, k);
    ASSERT_EQ (tracker.processFrame (f, &kf), FeatureTracker::FrameStatus::Keyframe);
    EXPECT_GE (kf.size(), 250u);
    EXPECT_LE (kf.size(), 300u);
    const std::uint64_t frame_pixels =
        static_cast<std::uint64_t> (f.bgr.cols) * f.bgr.rows;
    std::size_t born_here = 0;
    for (std::size_t i = 0; i < kf.size(); ++i) {
      ids.insert (kf.ids[i]);
      // The id is the birth frame and pixel: features created at this frame
      // are in their first keyframe, at the pixel their id names.
      EXPECT_LE (kf.ids[i] / frame_pixels, static_cast<std::uint64_t> (k));
      if (kf.ids[i] / frame_pixels == static_cast<std::uint64_t> (k)) {
        ++born_here;
        EXPECT_EQ (kf.keyframe_counts[i], 1u);
        EXPECT_EQ (kf.ids[i], featureIdAt (k, kf.pixels[i], f.bgr.cols, f.bgr.rows));
      }
      else
        EXPECT_GE (kf.keyframe_counts[i], 2u);
    }
    EXPECT_EQ (born_here, tracker.nextId() - prev_created);
    prev_created = tracker.nextId();
  }
  EXPECT_EQ (ids.size(), tracker.nextId()) << "one id per feature created";
  EXPECT_GT (tracker.nextId(), 350u); // ~8 features leave per frame
  EXPECT_LT (tracker.nextId(), 600u); // but the others keep their ids
  EXPECT_EQ (tracker.keyframeCount(), 12u);
}

TEST (FeatureTracker, InvalidFramesLeaveStateUnchanged)
{
  const PlaneScene scene;
  FeatureTracker tracker;
  ASSERT_EQ (tracker.processFrame (scene.render (syntheticPose (0), 0)),
             FeatureTracker::FrameStatus::Keyframe);
  const std::size_t n = tracker.tracks().size();
  std::string error;
  RgbdFrame bad = scene.render (syntheticPose (1), 1);
  RgbdFrame empty = bad;
  empty.bgr = cv::Mat();
  EXPECT_EQ (tracker.processFrame (empty, nullptr, &error),
             FeatureTracker::FrameStatus::Invalid);
  EXPECT_NE (error.find ("colour"), std::string::npos) << error;
  RgbdFrame small = bad;
  small.depth_m = cv::Mat (10, 10, CV_32F, cv::Scalar (1.0f));
  EXPECT_EQ (tracker.processFrame (small, nullptr, &error),
             FeatureTracker::FrameStatus::Invalid);
  EXPECT_NE (error.find ("depth"), std::string::npos) << error;
  RgbdFrame noK = bad;
  noK.K = PinholeIntrinsics();
  EXPECT_EQ (tracker.processFrame (noK, nullptr, &error),
             FeatureTracker::FrameStatus::Invalid);
  RgbdFrame nanPose = bad;
  nanPose.camera_to_world.translation().x() = std::nan ("");
  EXPECT_EQ (tracker.processFrame (nanPose, nullptr, &error),
             FeatureTracker::FrameStatus::Invalid);
  EXPECT_NE (error.find ("pose"), std::string::npos) << error;
  EXPECT_EQ (tracker.frameCount(), 1u);
  EXPECT_EQ (tracker.tracks().size(), n);
  EXPECT_NE (tracker.processFrame (bad), FeatureTracker::FrameStatus::Invalid);
  EXPECT_EQ (tracker.frameCount(), 2u);
  tracker.reset();
  EXPECT_EQ (tracker.nextId(), 0u);
  EXPECT_TRUE (tracker.tracks().empty());
}

TEST (FeatureTracker, KeyframeFilesRoundTrip)
{
  const PlaneScene scene;
  FeatureTracker tracker;
  TrackerKeyframe kf0, kf1;
  ASSERT_EQ (tracker.processFrame (scene.render (syntheticPose (0), 0), &kf0),
             FeatureTracker::FrameStatus::Keyframe);
  int k = 1;
  while (tracker.processFrame (scene.render (syntheticPose (k), k), &kf1) !=
         FeatureTracker::FrameStatus::Keyframe)
    ASSERT_LT (++k, 30);
  const fs::path dir = scratch ("kf");
  std::string error;
  ASSERT_TRUE (saveKeyframe (kf1, dir.string(), "", &error)) << error;
  const fs::path pcd = dir / (keyframeStem (1) + ".pcd");
  EXPECT_TRUE (fs::exists (pcd));
  EXPECT_TRUE (fs::exists (dir / "keyframe-000001.png"));
  EXPECT_TRUE (fs::exists (dir / "keyframe-000001.intrinsics.txt"));
  EXPECT_TRUE (fs::exists (dir / "keyframe-000001.features.txt"));

  TrackerKeyframe r;
  ASSERT_TRUE (loadKeyframe (pcd.string(), r, &error)) << error;
  ASSERT_EQ (r.size(), kf1.size());
  EXPECT_EQ (r.ids, kf1.ids);
  EXPECT_EQ (r.keyframe_counts, kf1.keyframe_counts);
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_NEAR (r.pixels[i].x, kf1.pixels[i].x, 1e-4);
    EXPECT_EQ ((*r.cloud)[i].label, (*kf1.cloud)[i].label);
    EXPECT_EQ ((*r.cloud)[i].rgba, (*kf1.cloud)[i].rgba);
    EXPECT_LT (
        ((*r.cloud)[i].getVector3fMap() - (*kf1.cloud)[i].getVector3fMap()).norm(),
        1e-6);
  }
  EXPECT_LT (
      (r.camera_to_world.matrix() - kf1.camera_to_world.matrix()).cwiseAbs().maxCoeff(),
      1e-6);
  EXPECT_DOUBLE_EQ (r.K.fx, kf1.K.fx);
  EXPECT_DOUBLE_EQ (r.K.cy, kf1.K.cy);
  EXPECT_EQ (cv::norm (r.bgr, kf1.bgr, cv::NORM_INF), 0.0);

  // Without the side files: ids from the labels, pixels projected with K.
  fs::remove (dir / "keyframe-000001.features.txt");
  ASSERT_TRUE (loadKeyframe (pcd.string(), r, &error)) << error;
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_EQ (r.ids[i], kf1.ids[i]);
    EXPECT_NEAR (r.pixels[i].x, kf1.pixels[i].x, 0.05);
    EXPECT_NEAR (r.pixels[i].y, kf1.pixels[i].y, 0.05);
  }
  EXPECT_FALSE (loadKeyframe ((dir / "missing.pcd").string(), r, &error));
  EXPECT_NE (error.find ("missing.pcd"), std::string::npos);
}

// ------------------------------------------------------------------ real data

TEST (FeatureTracker, KitchenTracksAcrossKeyframes)
{
  PLC_REQUIRE_SHARED_DATA (dir, "7scenes-kitchen");
  std::string error;
  auto seq = RgbdSequence::open (dir, &error);
  ASSERT_TRUE (seq) << error;
  FeatureTracker tracker;
  std::vector<TrackerKeyframe> keyframes;
  std::size_t lost[5] = {0, 0, 0, 0, 0}, tracked_in = 0;
  for (std::size_t i = 0; i < seq->size(); ++i) {
    RgbdFrame f;
    ASSERT_TRUE (seq->read (i, f, &error)) << error;
    TrackerKeyframe kf;
    const auto status = tracker.processFrame (f, &kf, &error);
    ASSERT_NE (status, FeatureTracker::FrameStatus::Invalid) << error;
    const auto& s = tracker.lastStatistics();
    tracked_in += s.tracks_in;
    lost[0] += s.lost_flow;
    lost[1] += s.lost_border;
    lost[2] += s.lost_depth;
    lost[3] += s.lost_reprojection;
    lost[4] += s.lost_3d;
    if (status == FeatureTracker::FrameStatus::Keyframe) {
      EXPECT_GE (kf.size(), 150u) << f.name;
      EXPECT_LE (kf.size(), 300u) << f.name;
      // Each feature measured in this frame has depth within one pixel (its
      // depth is the median of the valid depths of its 5x5 window; the pixel
      // itself may be a hole); the others keep their last measured point.
      ASSERT_EQ (tracker.tracks().size(), kf.size());
      for (std::size_t k = 0; k < kf.size(); ++k) {
        if (tracker.tracks()[k].frames_without_depth > 0)
          continue;
        const int x = static_cast<int> (std::lround (kf.pixels[k].x)),
                  y = static_cast<int> (std::lround (kf.pixels[k].y));
        double best = 0.0;
        cv::minMaxLoc (f.depth_m (cv::Rect (x - 1, y - 1, 3, 3)), nullptr, &best);
        EXPECT_GT (best, 0.0) << f.name << " feature " << k;
      }
      keyframes.push_back (std::move (kf));
    }
  }
  std::cout << "kitchen: " << keyframes.size() << " keyframes, " << tracker.nextId()
            << " features; per tracked"
            << " feature-frame lost: flow " << lost[0] << " border " << lost[1]
            << " depth " << lost[2] << " reprojection " << lost[3] << " 3d " << lost[4]
            << " of " << tracked_in << "\n";
  ASSERT_GE (keyframes.size(), 5u);

  std::map<std::uint64_t, std::vector<Eigen::Vector3d>> pos;
  std::map<std::uint64_t, Eigen::Vector3d>
      first_centre; // camera centre at the first keyframe of each id
  for (const auto& kf : keyframes)
    for (std::size_t k = 0; k < kf.size(); ++k) {
      pos[kf.ids[k]].push_back ((*kf.cloud)[k].getVector3fMap().cast<double>());
      first_centre.emplace (kf.ids[k],
                            kf.cloud->sensor_origin_.head<3>().cast<double>());
    }
  // Track length in keyframes of the features of the first half of the keyframes
  // (those of the last keyframes had no chance to be seen again).
  std::set<std::uint64_t> early;
  for (std::size_t j = 0; j < keyframes.size() / 2; ++j)
    early.insert (keyframes[j].ids.begin(), keyframes[j].ids.end());
  std::vector<double> lengths, spreads, relative, steps;
  std::size_t gross = 0;
  for (std::uint64_t id : early)
    lengths.push_back (static_cast<double> (pos[id].size()));
  for (const auto& [id, p] : pos) {
    if (p.size() < 2)
      continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& x : p)
      mean += x;
    mean /= static_cast<double> (p.size());
    double sq = 0.0, worst = 0.0;
    for (const auto& x : p) {
      sq += (x - mean).squaredNorm();
      worst = std::max (worst, (x - mean).norm());
    }
    for (std::size_t k = 1; k < p.size(); ++k)
      steps.push_back ((p[k] - p[k - 1]).norm());
    // Spread: RMS distance of the keyframe positions to their centroid.
    spreads.push_back (std::sqrt (sq / static_cast<double> (p.size())));
    relative.push_back (spreads.back() / (mean - first_centre.at (id)).norm());
    gross += worst > 0.10;
  }
  const double med_len = median (lengths), med_spread = median (spreads),
               med_rel = median (relative);
  std::sort (steps.begin(), steps.end());
  std::cout << "kitchen: median track length " << med_len
            << " keyframes (features of the first " << keyframes.size() / 2
            << " keyframes), median RMS spread " << med_spread * 100 << " cm ("
            << med_rel * 100 << " % of the range) over " << spreads.size()
            << " multi-keyframe features; keyframe-to-keyframe step median "
            << steps[steps.size() / 2] * 100 << " cm, p90 "
            << steps[steps.size() * 9 / 10] * 100 << " cm; " << gross
            << " features off by > 10 cm\n";
  // The kitchen's colour and depth are not registered and share one K: the
  // world position of a tracked feature wanders by ~1-3 cm from keyframe to
  // keyframe at ~2.4 m (Kinect depth noise is ~1.5 cm there).
  EXPECT_GE (med_len, 3.0);
  EXPECT_LT (med_spread, 0.025);
  EXPECT_LT (med_rel, 0.015);
  EXPECT_LT (gross, spreads.size() / 20);
  EXPECT_GT (spreads.size(), 300u);
}
