// The corner detector of feature_detection.h against OpenCV's
// cv::goodFeaturesToTrack, which it replaces for speed: the same corners up to
// near-ties, on generated frames and on the real mOSD scenes.
#include <opencv2/imgproc.hpp>

#include "test_support.h"
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/io/keyframe_io.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <set>

namespace plc = pcl::live_cluster;
using Cloud = pcl::PointCloud<pcl::PointXYZRGBL>;

namespace {
std::vector<cv::Point>
reference (const cv::Mat& gray,
           const cv::Mat& mask,
           int max_corners,
           double quality,
           double min_distance)
{
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack (gray, corners, max_corners, quality, min_distance, mask);
  std::vector<cv::Point> out;
  for (const auto& c : corners)
    out.emplace_back (cvRound (c.x), cvRound (c.y));
  return out;
}

std::vector<cv::Point>
ours (const cv::Mat& gray,
      const cv::Mat& mask,
      int max_corners,
      double quality,
      double min_distance)
{
  std::vector<cv::Point> out;
  for (const auto& c :
       plc::shiTomasiCorners (gray, mask, max_corners, quality, min_distance)) {
    EXPECT_EQ (c.x, std::round (c.x));
    out.emplace_back (cvRound (c.x), cvRound (c.y));
  }
  return out;
}

// Share of the reference corners that we also find.
double
overlap (const std::vector<cv::Point>& ref, const std::vector<cv::Point>& got)
{
  std::set<std::pair<int, int>> r;
  for (const auto& p : ref)
    r.emplace (p.x, p.y);
  std::size_t same = 0;
  for (const auto& p : got)
    same += r.count ({p.x, p.y});
  return ref.empty() ? (got.empty() ? 1.0 : 0.0)
                     : static_cast<double> (same) / static_cast<double> (ref.size());
}
} // namespace

TEST (FeatureDetection, SameCornersAsGoodFeaturesToTrackOnGeneratedFrames)
{
  const plc::SyntheticScene scene;
  std::size_t total = 0, same = 0;
  for (plc::CameraPath path : plc::allCameraPaths()) {
    plc::SyntheticFrame f;
    ASSERT_TRUE (scene.render (
        plc::makeCameraPath (path, 5)[2], plc::syntheticDefaultIntrinsics(), f));
    cv::Mat gray;
    cv::cvtColor (f.bgr, gray, cv::COLOR_BGR2GRAY);
    cv::Mat mask (gray.size(), CV_8U, cv::Scalar (255));
    mask (cv::Rect (0, 0, gray.cols / 3, gray.rows / 2)).setTo (0);
    for (const bool masked : {false, true}) {
      const cv::Mat m = masked ? mask : cv::Mat();
      const auto ref = reference (gray, m, 300, 0.01, 7.0);
      const auto got = ours (gray, m, 300, 0.01, 7.0);
      ASSERT_GT (ref.size(), 100u) << plc::cameraPathName (path);
      EXPECT_EQ (got.size(), ref.size()) << plc::cameraPathName (path);
      EXPECT_GE (overlap (ref, got), 0.97)
          << plc::cameraPathName (path) << (masked ? " masked" : "");
      // The strongest corners come first, in the same order.
      for (std::size_t i = 0; i < 10; ++i)
        EXPECT_EQ (got[i], ref[i]) << plc::cameraPathName (path) << " corner " << i;
      if (masked) {
        for (const auto& p : got)
          EXPECT_NE (mask.at<std::uint8_t> (p), 0);
      }
      total += ref.size();
      same += static_cast<std::size_t> (
          std::lround (overlap (ref, got) * static_cast<double> (ref.size())));
    }
  }
  EXPECT_GE (static_cast<double> (same) / static_cast<double> (total), 0.99);
}

TEST (FeatureDetection, ParametersAsGoodFeaturesToTrack)
{
  const plc::SyntheticScene scene;
  plc::SyntheticFrame f;
  ASSERT_TRUE (scene.render (plc::makeCameraPath (plc::CameraPath::Orbit, 5)[1],
                             plc::syntheticDefaultIntrinsics(),
                             f));
  cv::Mat gray;
  cv::cvtColor (f.bgr, gray, cv::COLOR_BGR2GRAY);
  // No limit, no distance, a higher quality: each as OpenCV has it.
  for (const auto& [n, q, d] : {std::make_tuple (0, 0.05, 7.0),
                                std::make_tuple (50, 0.01, 0.0),
                                std::make_tuple (1000, 0.001, 3.0),
                                std::make_tuple (20, 0.2, 15.0)}) {
    const auto ref = reference (gray, cv::Mat(), n, q, d);
    const auto got = ours (gray, cv::Mat(), n, q, d);
    EXPECT_EQ (got.size(), ref.size()) << n << " " << q << " " << d;
    EXPECT_GE (overlap (ref, got), 0.97) << n << " " << q << " " << d;
  }
}

TEST (FeatureDetection, DegenerateImages)
{
  EXPECT_TRUE (plc::shiTomasiCorners (cv::Mat(), cv::Mat(), 10, 0.01, 7.0).empty());
  EXPECT_TRUE (plc::shiTomasiCorners (
                   cv::Mat (1, 1, CV_8U, cv::Scalar (7)), cv::Mat(), 10, 0.01, 7.0)
                   .empty());
  EXPECT_TRUE (plc::shiTomasiCorners (
                   cv::Mat (2, 3, CV_8U, cv::Scalar (7)), cv::Mat(), 10, 0.01, 7.0)
                   .empty());
  // Flat: no structure, no corner (OpenCV's threshold is 0 and 0 is not above it).
  EXPECT_TRUE (plc::shiTomasiCorners (
                   cv::Mat (40, 40, CV_8U, cv::Scalar (90)), cv::Mat(), 10, 0.01, 7.0)
                   .empty());
  cv::Mat checker (40, 40, CV_8U);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x)
      checker.at<std::uint8_t> (y, x) = ((x / 10) + (y / 10)) % 2 ? 200 : 30;
  EXPECT_EQ (ours (checker, cv::Mat(), 0, 0.01, 5.0),
             reference (checker, cv::Mat(), 0, 0.01, 5.0));
  // Refused, not guessed: other types, or a mask of another size.
  EXPECT_TRUE (plc::shiTomasiCorners (
                   cv::Mat (40, 40, CV_32F, cv::Scalar (1)), cv::Mat(), 10, 0.01, 7.0)
                   .empty());
  EXPECT_TRUE (
      plc::shiTomasiCorners (
          cv::Mat (40, 40, CV_8UC3, cv::Scalar (1, 2, 3)), cv::Mat(), 10, 0.01, 7.0)
          .empty());
  EXPECT_TRUE (plc::shiTomasiCorners (
                   checker, cv::Mat (20, 20, CV_8U, cv::Scalar (255)), 10, 0.01, 7.0)
                   .empty());
  // An all-zero mask: nothing allowed.
  EXPECT_TRUE (plc::shiTomasiCorners (
                   checker, cv::Mat (40, 40, CV_8U, cv::Scalar (0)), 10, 0.01, 7.0)
                   .empty());
}

TEST (FeatureDetection, OrganizedCloudGreyAndMask)
{
  // detectOrganizedFeatures makes its grey image and mask itself, in one pass:
  // the features must be those found on cv::cvtColor's grey with the mask of
  // the finite points; non-finite points and the patch border get none.
  Cloud::Ptr cloud (new Cloud (96, 72));
  std::mt19937 rng (3);
  std::uniform_int_distribution<int> c (0, 255);
  for (int v = 0; v < 72; ++v)
    for (int u = 0; u < 96; ++u) {
      auto& p = (*cloud) (u, v);
      p.x = static_cast<float> (u) * 0.01f;
      p.y = static_cast<float> (v) * 0.01f;
      p.z = (u / 12 + v / 12) % 3 == 0 ? std::numeric_limits<float>::quiet_NaN() : 1.0f;
      p.r = static_cast<std::uint8_t> (c (rng));
      p.g = static_cast<std::uint8_t> (c (rng));
      p.b = static_cast<std::uint8_t> (c (rng));
    }
  const cv::Mat bgr = plc::organizedCloudToImage (*cloud);
  cv::Mat gray;
  cv::cvtColor (bgr, gray, cv::COLOR_BGR2GRAY);
  plc::FeatureDetectionParameters params;
  params.max_features = 2000; // all of them
  params.min_distance = 2.0;
  const pcl::Indices found = plc::detectOrganizedFeatures (*cloud, params);
  ASSERT_GT (found.size(), 20u);
  for (const auto idx : found) {
    const int u = idx % 96, v = idx / 96;
    EXPECT_TRUE (pcl::isXYZFinite ((*cloud)[idx])) << u << "," << v;
    EXPECT_GE (u, params.border);
    EXPECT_GE (v, params.border);
    EXPECT_LT (u, 96 - params.border);
    EXPECT_LT (v, 72 - params.border);
  }
  // The same features as detecting on cv::cvtColor's grey with the same mask.
  cv::Mat mask (72, 96, CV_8U);
  for (int v = 0; v < 72; ++v)
    for (int u = 0; u < 96; ++u)
      mask.at<std::uint8_t> (v, u) = pcl::isXYZFinite ((*cloud) (u, v)) ? 255 : 0;
  std::set<pcl::index_t> from_cvt;
  for (const auto& p : plc::detectImageFeatures (gray, mask, params))
    from_cvt.insert (p.y * 96 + p.x);
  std::size_t same = 0;
  for (const auto idx : found)
    same += from_cvt.count (idx);
  EXPECT_GE (static_cast<double> (same), 0.97 * static_cast<double> (from_cvt.size()));
  EXPECT_EQ (plc::detectOrganizedFeatures (Cloud (50, 1), params).size(), 0u);
}

TEST (FeatureDetection, SameFeaturesAsGoodFeaturesToTrackOnMosdScenes)
{
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  std::size_t total = 0, same = 0, scenes = 0;
  for (int i = 0; i < 45; i += 4) {
    Cloud cloud;
    plc::KeyframeFileInfo info;
    std::string error;
    const std::string file = dir + "/learn" + std::to_string (i) + ".pcd";
    ASSERT_TRUE (plc::loadKeyframePCD (file, cloud, info, error)) << error;
    // What the evaluation detected before: cv::cvtColor and cv::goodFeaturesToTrack.
    const cv::Mat bgr = plc::organizedCloudToImage (cloud);
    cv::Mat gray, mask (bgr.rows, bgr.cols, CV_8U, cv::Scalar (0));
    cv::cvtColor (bgr, gray, cv::COLOR_BGR2GRAY);
    const plc::FeatureDetectionParameters params;
    const int b = params.border;
    for (int v = b; v < bgr.rows - b; ++v)
      for (int u = b; u < bgr.cols - b; ++u)
        mask.at<std::uint8_t> (v, u) = pcl::isXYZFinite (cloud (u, v)) ? 255 : 0;
    const auto ref = reference (
        gray, mask, params.max_features, params.quality_level, params.min_distance);
    std::vector<cv::Point> got;
    for (const auto idx : plc::detectOrganizedFeatures (cloud, params))
      got.emplace_back (idx % static_cast<int> (cloud.width),
                        idx / static_cast<int> (cloud.width));
    EXPECT_NEAR (
        static_cast<double> (got.size()), static_cast<double> (ref.size()), 2.0)
        << file;
    EXPECT_GE (overlap (ref, got), 0.97) << file;
    total += ref.size();
    same += static_cast<std::size_t> (
        std::lround (overlap (ref, got) * static_cast<double> (ref.size())));
    ++scenes;
  }
  std::cout << same << " of " << total << " features of " << scenes
            << " mOSD scenes as goodFeaturesToTrack's\n";
  EXPECT_GE (static_cast<double> (same) / static_cast<double> (total), 0.99);
}
