// RgbdKeyframeSource (frontend): the RGB-D -> keyframe source gives the
// keyframes the FeatureTracker selects, as the keyframe stage takes them.
#include <gtest/gtest.h>

#include "test_support.h"
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/rgbd_keyframe_source.h>

#include <filesystem>

namespace fs = std::filesystem;
namespace plc = pcl::live_cluster;

namespace {
// A small synthetic sweep at 320 x 240 in the 7-Scenes layout.
fs::path
smallSweep (const std::string& name)
{
  const fs::path dir = plc_test::tempDir (name) / "sweep";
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
      plc::writeSyntheticSequence (plc::SyntheticScene(),
                                   plc::makeCameraPath (plc::CameraPath::Sweep, 10),
                                   K,
                                   dir.string(),
                                   &error,
                                   options))
      << error;
  return dir;
}

std::unique_ptr<plc::RgbdSequence>
openSequence (const fs::path& dir)
{
  std::string error;
  auto seq = plc::RgbdSequence::open (dir.string(), &error);
  EXPECT_TRUE (seq) << error;
  return seq;
}
} // namespace

TEST (RgbdKeyframeSource, GivesTheTrackersKeyframes)
{
  const fs::path dir = smallSweep ("rgbd_source");
  // What the tracker selects, run by hand.
  auto seq = openSequence (dir);
  ASSERT_TRUE (seq);
  plc::FeatureTracker tracker;
  std::vector<plc::TrackerKeyframe> expected;
  for (std::size_t i = 0; i < seq->size(); ++i) {
    plc::RgbdFrame frame;
    std::string error;
    ASSERT_TRUE (seq->read (i, frame, &error)) << error;
    plc::TrackerKeyframe tkf;
    if (tracker.processFrame (frame, &tkf, &error) ==
        plc::FeatureTracker::FrameStatus::Keyframe)
      expected.push_back (tkf);
  }
  ASSERT_GE (expected.size(), 2u);

  plc::RgbdKeyframeSource source (openSequence (dir), plc::FeatureTrackerParameters());
  EXPECT_NE (source.describe().find ("7-Scenes"), std::string::npos)
      << source.describe();
  std::size_t k = 0;
  plc::Keyframe<pcl::PointXYZRGBL> kf;
  std::string stem, error;
  while (source.next (kf, stem, &error)) {
    ASSERT_LT (k, expected.size());
    EXPECT_EQ (stem, plc::keyframeStem (expected[k].keyframe_index));
    EXPECT_EQ (kf.ids, expected[k].ids);
    ASSERT_TRUE (kf.cloud);
    ASSERT_EQ (kf.cloud->size(), expected[k].cloud->size());
    EXPECT_EQ (kf.cloud->sensor_origin_, expected[k].cloud->sensor_origin_);
    EXPECT_FALSE (kf.image.empty());
    EXPECT_TRUE (kf.intrinsics.valid());
    EXPECT_EQ (source.organizedMs(), 0.0);
    ++k;
  }
  EXPECT_TRUE (error.empty()) << error;
  EXPECT_EQ (k, expected.size());
  EXPECT_EQ (source.framesRead(), seq->size());
  EXPECT_EQ (source.framesRefused(), 0u);
  fs::remove_all (dir.parent_path());
}

TEST (RgbdKeyframeSource, OrganizedFrameForTheDenseStages)
{
  const fs::path dir = smallSweep ("rgbd_source_organized");
  plc::RgbdKeyframeSource source (
      openSequence (dir), plc::FeatureTrackerParameters(), "", true);
  plc::Keyframe<pcl::PointXYZRGBL> kf;
  std::string stem, error;
  ASSERT_TRUE (source.next (kf, stem, &error)) << error;
  ASSERT_TRUE (kf.cloud);
  EXPECT_EQ (kf.cloud->width, 320u);
  EXPECT_EQ (kf.cloud->height, 240u);
  ASSERT_TRUE (kf.indices);
  EXPECT_EQ (kf.indices->size(), kf.ids.size());
  for (const auto i : *kf.indices)
    ASSERT_LT (static_cast<std::size_t> (i), kf.cloud->size());
  fs::remove_all (dir.parent_path());
}
