// Pictures: the cluster palette, keyframe overlays, timing plots, trajectory
// readers, the headless display and pcl_live_cluster_render run as a user runs it.
#include <pcl/common/colors.h>
#include <pcl/io/pcd_io.h>

#include <opencv2/imgcodecs.hpp>

#include "test_support.h"
#include <pcl_live_cluster/visualization/cluster_palette.h>
#include <pcl_live_cluster/visualization/headless_display.h>
#include <pcl_live_cluster/visualization/keyframe_overlay.h>
#include <pcl_live_cluster/visualization/map_render.h>
#include <pcl_live_cluster/visualization/map_surroundings.h>

#include <cstdlib>
#include <fstream>
#include <set>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace {
const std::string kApp = "pcl_live_cluster_render";

bool
near (const cv::Vec3b& bgr, const plc::PaletteColour& c, int tol)
{
  return std::abs (bgr[2] - c.r) <= tol && std::abs (bgr[1] - c.g) <= tol &&
         std::abs (bgr[0] - c.b) <= tol;
}

/** Pixels of \a img within \a tol of \a c, in the column range [x0, x1). */
int
countColour (
    const cv::Mat& img, const plc::PaletteColour& c, int x0, int x1, int tol = 12)
{
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = x0; x < x1; ++x)
      n += near (img.at<cv::Vec3b> (y, x), c, tol) ? 1 : 0;
  return n;
}

/** An X display to render on: Xvfb to start one, or a working DISPLAY. */
bool
canRender ()
{
  const char* display = std::getenv ("DISPLAY");
  return !plc::HeadlessDisplay::findXvfb().empty() ||
         (display && plc::HeadlessDisplay::canOpen (display));
}

// Two clusters, label 0 at x = -1 and label 1 at x = +1, 3 m in front of
// cameras that look along +Z (image right = world +X).
fs::path
writeTwoClusterMap (const fs::path& dir)
{
  pcl::PointCloud<pcl::PointXYZRGBL> map;
  for (int c = 0; c < 2; ++c)
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 20; ++j) {
        pcl::PointXYZRGBL p;
        p.x = (c == 0 ? -1.0f : 1.0f) + 0.02f * (i - 10);
        p.y = 0.02f * (j - 10);
        p.z = 3.0f + 0.01f * ((i + j) % 5);
        p.r = p.g = p.b = 200;
        p.label = static_cast<std::uint32_t> (c);
        map.push_back (p);
      }
  const fs::path path = dir / "map.pcd";
  pcl::io::savePCDFileBinary (path.string(), map);
  std::ofstream t (dir / "trajectory.csv");
  t << "keyframe,tx,ty,tz,qw,qx,qy,qz\n";
  for (int k = 0; k < 5; ++k)
    t << k << "," << (-0.4 + 0.2 * k) << ",0,0,1,0,0,0\n";
  return path;
}

void
checkTwoClusterRender (const fs::path& png, int width, int height)
{
  const cv::Mat img = cv::imread (png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE (img.empty()) << png;
  EXPECT_EQ (img.cols, width);
  EXPECT_EQ (img.rows, height);
  const plc::PaletteColour c0 = plc::clusterColour (0), c1 = plc::clusterColour (1);
  const int half = img.cols / 2;
  const int left0 = countColour (img, c0, 0, half),
            right0 = countColour (img, c0, half, img.cols);
  const int left1 = countColour (img, c1, 0, half),
            right1 = countColour (img, c1, half, img.cols);
  EXPECT_GT (left0, 200) << "cluster 0 should be drawn on the left";
  EXPECT_GT (right1, 200) << "cluster 1 should be drawn on the right";
  EXPECT_LT (right0, left0 / 20);
  EXPECT_LT (left1, right1 / 20);
}
} // namespace

// ------------------------------------------------------------------ palette

TEST (ClusterPalette, IsAFixedFunctionOfTheId)
{
  // PCL's Glasbey LUT in its order, the illegible entries left out: its first
  // two colours, then (index 8, grey) skipped.
  EXPECT_EQ (plc::clusterColour (0), (plc::PaletteColour{77, 175, 74}));
  EXPECT_EQ (plc::clusterColour (1), (plc::PaletteColour{228, 26, 28}));
  EXPECT_EQ (plc::clusterColour (7), (plc::PaletteColour{247, 129, 191}));
  EXPECT_EQ (plc::clusterColour (8), (plc::PaletteColour{0, 0, 255}));
  std::size_t legible = 0;
  for (std::size_t i = 0; i < pcl::GlasbeyLUT::size(); ++i) {
    const pcl::RGB c = pcl::GlasbeyLUT::at (i);
    const int high = std::max ({c.r, c.g, c.b}), low = std::min ({c.r, c.g, c.b});
    legible += high >= 150 && low <= 200 && high - low >= 60;
  }
  EXPECT_EQ (plc::clusterPaletteTableSize(), legible);
  EXPECT_GT (plc::clusterPaletteTableSize(), 100u);
  // Ids beyond the table wrap around it.
  const auto n = static_cast<std::uint32_t> (plc::clusterPaletteTableSize());
  EXPECT_EQ (plc::clusterColour (n + 3), plc::clusterColour (3));
  EXPECT_EQ (plc::clusterColour (4000000000u), plc::clusterColour (4000000000u % n));
  EXPECT_EQ (plc::unlabelledColour(), (plc::PaletteColour{128, 128, 128}));
  EXPECT_EQ (plc::clusterColour (plc::kUnlabelled), plc::unlabelledColour());
}

TEST (ClusterPalette, ColoursAreLegibleAndTheFirstOnesWellSeparated)
{
  // The low ids are the long-lived, large clusters: the first 20 colours are
  // more than 40 apart in RGB.
  for (std::uint32_t a = 0; a < 20; ++a)
    for (std::uint32_t b = a + 1; b < 20; ++b) {
      const auto ca = plc::clusterColour (a), cb = plc::clusterColour (b);
      const double d =
          std::sqrt (std::pow (ca.r - cb.r, 2) + std::pow (ca.g - cb.g, 2) +
                     std::pow (ca.b - cb.b, 2));
      EXPECT_GT (d, 40.0) << a << " vs " << b;
    }
  // Every colour: consecutive ids differ, none dark, none grey like the
  // unlabelled features.
  for (std::uint32_t id = 0; id < 500; ++id) {
    const auto c = plc::clusterColour (id), next = plc::clusterColour (id + 1);
    EXPECT_NE (c, next) << id;
    EXPECT_GE (std::max ({c.r, c.g, c.b}), 150) << id;
    EXPECT_GE (std::max ({c.r, c.g, c.b}) - std::min ({c.r, c.g, c.b}), 60) << id;
  }
}

// ------------------------------------------------------------------ overlays

TEST (KeyframeOverlay, FeaturePixelsHaveTheirClusterColour)
{
  const cv::Mat image (120, 240, CV_8UC3, cv::Scalar (90, 90, 90));
  const std::vector<cv::Point2f> px = {
      {40.0f, 60.0f}, {200.0f, 60.0f}, {120.0f, 30.0f}, {-5.0f, 10.0f}};
  const std::vector<std::uint32_t> labels = {0, 3, 57, 1};
  plc::FeatureOverlayStyle style;
  style.radius = 5;
  const cv::Mat out = plc::drawClusteredFeatures (image, px, labels, style);
  ASSERT_EQ (out.size(), image.size());
  EXPECT_TRUE (near (out.at<cv::Vec3b> (60, 40), plc::clusterColour (0), 0));
  EXPECT_TRUE (near (out.at<cv::Vec3b> (60, 200), plc::clusterColour (3), 0));
  EXPECT_TRUE (near (out.at<cv::Vec3b> (30, 120), plc::clusterColour (57), 0));
  // The outline is dark, and the photo away from the features is dimmed, not painted.
  const cv::Vec3b rim = out.at<cv::Vec3b> (60, 40 + 6);
  EXPECT_LT (rim[0] + rim[1] + rim[2], 3 * 60);
  const cv::Vec3b bg = out.at<cv::Vec3b> (100, 5);
  EXPECT_EQ (bg[0], bg[2]);
  EXPECT_LT (bg[0], 90);
  // Mismatched sizes: an error and an empty image.
  EXPECT_TRUE (plc::drawClusteredFeatures (image, px, {0}).empty());
}

TEST (KeyframeOverlay, ProjectsWithTheViewpoint)
{
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  pcl::PointXYZRGBL p;
  p.x = 1.0f;
  p.y = 0.0f;
  p.z = 2.0f; // 2 m in front of a camera at x = 1
  cloud.push_back (p);
  p.z = -1.0f; // behind it
  cloud.push_back (p);
  cloud.sensor_origin_ = Eigen::Vector4f (1.0f, 0.0f, 0.0f, 1.0f);
  plc::PinholeIntrinsics k;
  k.fx = k.fy = 100.0;
  k.cx = 120.0;
  k.cy = 60.0;
  const auto px = plc::projectFeatures (cloud, k);
  ASSERT_EQ (px.size(), 2u);
  EXPECT_NEAR (px[0].x, 120.0f, 1e-4f);
  EXPECT_NEAR (px[0].y, 60.0f, 1e-4f);
  EXPECT_EQ (px[1], cv::Point2f (-1.0f, -1.0f));
}

TEST (KeyframeOverlay, StagesSideBySideWithTitles)
{
  const cv::Mat image (100, 160, CV_8UC3, cv::Scalar (200, 200, 200));
  const std::vector<cv::Point2f> px = {{40.0f, 50.0f}, {120.0f, 50.0f}};
  std::vector<pcl::PointIndices> modes (2), merged (1);
  modes[0].indices = {0};
  modes[1].indices = {1};
  merged[0].indices = {0, 1};
  const auto ml = plc::labelsFromClusters (modes, 2),
             gl = plc::labelsFromClusters (merged, 2);
  EXPECT_EQ (ml, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ (gl, (std::vector<std::uint32_t>{0, 0}));
  const cv::Mat out = plc::drawClusteringStages (image, px, ml, gl);
  ASSERT_FALSE (out.empty());
  ASSERT_GT (out.cols, 2 * image.cols);
  const int title = out.rows - image.rows, right = out.cols - image.cols;
  ASSERT_GT (title, 0);
  EXPECT_TRUE (near (out.at<cv::Vec3b> (title + 50, 120),
                     plc::clusterColour (1),
                     0)); // left: two modes
  EXPECT_TRUE (near (out.at<cv::Vec3b> (title + 50, right + 120),
                     plc::clusterColour (0),
                     0)); // right: merged
  int ink = 0;            // the titles
  for (int y = 0; y < title; ++y)
    for (int x = 0; x < out.cols; ++x)
      ink += out.at<cv::Vec3b> (y, x)[0] < 128 ? 1 : 0;
  EXPECT_GT (ink, 50);
}

TEST (TimingPlot, DrawsBothPanelsAtTheRequestedSize)
{
  const fs::path dir = plc_test::tempDir ("timing_plot");
  {
    std::ofstream csv (dir / "timings.csv");
    csv << "type,index,keyframes,features,edges,clusters,ms,graph_ms,stability\n";
    for (int i = 0; i < 20; ++i) {
      csv << "keyframe," << i << ",1," << (100 + 10 * i) << ",," << 5 << ","
          << (20.0 + 3.0 * i) << ",,\n";
      csv << "global," << i << "," << (i + 1) << "," << (150 * (i + 1)) << ","
          << (900 * (i + 1)) << ",9," << (10.0 * i * i) << "," << (2.0 * i) << ",0.9\n";
    }
  }
  plc::TimingSamples s;
  ASSERT_TRUE (plc::readTimingsCsv ((dir / "timings.csv").string(), s));
  EXPECT_EQ (s.keyframe.size(), 20u);
  EXPECT_EQ (s.mcl.size(), 20u);
  EXPECT_EQ (s.graph.size(), 20u);
  EXPECT_DOUBLE_EQ (s.keyframe[3].x, 130.0);
  EXPECT_DOUBLE_EQ (s.mcl[2].y, 40.0);

  const fs::path png = dir / "timings.png";
  ASSERT_TRUE (plc::writeTimingPlot (
      (dir / "timings.csv").string(), png.string(), cv::Size (900, 400)));
  const cv::Mat img = cv::imread (png.string(), cv::IMREAD_COLOR);
  ASSERT_EQ (img.cols, 900);
  ASSERT_EQ (img.rows, 400);
  // Both halves carry drawing (axes, ticks, markers), in the series colours.
  for (int half = 0; half < 2; ++half) {
    int ink = 0, coloured = 0;
    for (int y = 0; y < img.rows; ++y)
      for (int x = half * 450; x < (half + 1) * 450; ++x) {
        const cv::Vec3b v = img.at<cv::Vec3b> (y, x);
        ink += (v[0] < 200 || v[1] < 200 || v[2] < 200) ? 1 : 0;
        coloured += (std::max ({v[0], v[1], v[2]}) - std::min ({v[0], v[1], v[2]}) > 80)
                        ? 1
                        : 0;
      }
    EXPECT_GT (ink, 2000) << "panel " << half;
    EXPECT_GT (coloured, 100) << "panel " << half;
  }

  // A malformed row is refused, naming the line.
  {
    std::ofstream bad (dir / "bad.csv");
    bad << "type,index,keyframes,features,edges,clusters,ms,graph_ms,"
           "stability\nkeyframe,0,1,abc,,3,1.0,,\n";
  }
  std::string error;
  EXPECT_FALSE (plc::readTimingsCsv ((dir / "bad.csv").string(), s, &error));
  EXPECT_NE (error.find ("bad.csv:2"), std::string::npos) << error;
  EXPECT_FALSE (
      plc::writeTimingPlot ((dir / "missing.csv").string(), (dir / "x.png").string()));
}

// ------------------------------------------------------------------ readers

TEST (MapRender, ReadsTrajectoryCsvAndKeyframeViewpoints)
{
  const fs::path dir = plc_test::tempDir ("trajectory");
  {
    std::ofstream t (dir / "trajectory.csv");
    t << "keyframe,tx,ty,tz,qw,qx,qy,qz\n2,1,2,3,1,0,0,0\n0,0.5,0,0,0,0,0,2\n";
  }
  std::vector<plc::KeyframePose> poses;
  ASSERT_TRUE (plc::readTrajectory (dir.string(), poses));
  ASSERT_EQ (poses.size(), 2u);
  EXPECT_EQ (poses[0].keyframe, 0);                    // sorted by keyframe
  EXPECT_NEAR (poses[0].orientation.z(), 1.0f, 1e-6f); // normalised
  EXPECT_NEAR (poses[1].centre.z(), 3.0f, 1e-6f);
  ASSERT_TRUE (plc::readTrajectory ((dir / "trajectory.csv").string(),
                                    poses)); // the file itself
  EXPECT_EQ (poses.size(), 2u);

  {
    std::ofstream t (dir / "bad.csv");
    t << "keyframe,tx,ty,tz,qw,qx,qy,qz\n0,1,2,3,0,0,0,0\n";
  }
  std::string error;
  EXPECT_FALSE (plc::readTrajectoryCsv ((dir / "bad.csv").string(), poses, &error));
  EXPECT_NE (error.find ("zero quaternion"), std::string::npos) << error;

  // A folder of keyframe PCDs: the VIEWPOINT headers.
  const fs::path kf = plc_test::tempDir ("trajectory_pcd");
  for (int k = 0; k < 3; ++k) {
    pcl::PointCloud<pcl::PointXYZRGBL> c;
    c.push_back (pcl::PointXYZRGBL());
    c.sensor_origin_ = Eigen::Vector4f (0.1f * k, 0.0f, 1.0f, 1.0f);
    c.sensor_orientation_ =
        Eigen::Quaternionf (Eigen::AngleAxisf (0.2f * k, Eigen::Vector3f::UnitY()));
    char name[64];
    std::snprintf (name, sizeof (name), "keyframe-%06d.pcd", 10 + k);
    pcl::io::savePCDFileBinary ((kf / name).string(), c);
  }
  ASSERT_TRUE (plc::readTrajectory (kf.string(), poses, &error)) << error;
  ASSERT_EQ (poses.size(), 3u);
  EXPECT_EQ (poses[2].keyframe, 12);
  EXPECT_NEAR (poses[2].centre.x(), 0.2f, 1e-6f);
  EXPECT_NEAR (poses[2].orientation.angularDistance (Eigen::Quaternionf (
                   Eigen::AngleAxisf (0.4f, Eigen::Vector3f::UnitY()))),
               0.0f,
               1e-5f);
  EXPECT_FALSE (plc::readTrajectory ((kf / "nope").string(), poses));

  int w = 0, h = 0;
  EXPECT_TRUE (plc::parseImageSize ("640x480", w, h));
  EXPECT_EQ (w, 640);
  EXPECT_EQ (h, 480);
  for (const char* bad :
       {"640", "x480", "640x", "0x10", "-5x10", "10x10x", "99999x10", "axb"})
    EXPECT_FALSE (plc::parseImageSize (bad, w, h)) << bad;
}

// ------------------------------------------------------------------ rendering

TEST (MapRender, InProcessWithAPrivateDisplay)
{
  if (!canRender()) {
    if (plc_test::inCI())
      FAIL()
          << "CI=true but there is no X display and no Xvfb (setup.sh installs xvfb)";
    GTEST_SKIP() << "no X display and no Xvfb";
  }
  const fs::path dir = plc_test::tempDir ("render_lib");
  const fs::path map_path = writeTwoClusterMap (dir);
  pcl::PointCloud<pcl::PointXYZRGBL> map;
  ASSERT_EQ (pcl::io::loadPCDFile (map_path.string(), map), 0);
  std::vector<plc::KeyframePose> trajectory;
  ASSERT_TRUE (plc::readTrajectory (dir.string(), trajectory));

  // Without a display renderMap refuses instead of letting VTK abort.
  {
    const char* d = std::getenv ("DISPLAY");
    const std::string saved = d ? d : "";
    ::setenv ("DISPLAY", ":4711", 1);
    std::string error;
    EXPECT_FALSE (
        plc::renderMap (map, trajectory, {}, (dir / "none.png").string(), &error));
    EXPECT_NE (error.find ("install xvfb"), std::string::npos) << error;
    if (d)
      ::setenv ("DISPLAY", saved.c_str(), 1);
    else
      ::unsetenv ("DISPLAY");
  }

  const char* before = std::getenv ("DISPLAY");
  const std::string before_value = before ? before : "";
  {
    plc::HeadlessDisplay display;
    std::string error;
    ASSERT_TRUE (display.ensure (&error)) << error;
    plc::MapRenderOptions o;
    o.width = 500;
    o.height = 300;
    o.titles = false;
    ASSERT_TRUE (
        plc::renderMap (map, trajectory, o, (dir / "lib.png").string(), &error))
        << error;
    checkTwoClusterRender (dir / "lib.png", 500, 300);

    // Side by side with the original colours (grey here): the clusters are in
    // the left viewport only.
    o.width = 800;
    o.show_original = true;
    o.background[0] = o.background[1] = o.background[2] = 1.0;
    ASSERT_TRUE (
        plc::renderMap (map, trajectory, o, (dir / "both.png").string(), &error))
        << error;
    const cv::Mat img = cv::imread ((dir / "both.png").string(), cv::IMREAD_COLOR);
    ASSERT_EQ (img.cols, 800);
    EXPECT_GT (countColour (img, plc::clusterColour (0), 0, 400) +
                   countColour (img, plc::clusterColour (1), 0, 400),
               200);
    EXPECT_EQ (countColour (img, plc::clusterColour (0), 400, 800), 0);
    EXPECT_GT (countColour (img, plc::PaletteColour{200, 200, 200}, 400, 800, 25), 200);
    EXPECT_TRUE (near (img.at<cv::Vec3b> (2, 2),
                       plc::PaletteColour{255, 255, 255},
                       0)); // white background

    EXPECT_FALSE (plc::renderMap (
        map, trajectory, o, (dir / "no/such/dir/x.png").string(), &error));
  }
  // The private server is gone and DISPLAY is as before.
  const char* after = std::getenv ("DISPLAY");
  EXPECT_EQ (after ? std::string (after) : std::string(), before_value);
}

TEST (MapRender, SurroundingsAndOutlinesShowTheClustersInTheirScene)
{
  if (!canRender()) {
    if (plc_test::inCI())
      FAIL()
          << "CI=true but there is no X display and no Xvfb (setup.sh installs xvfb)";
    GTEST_SKIP() << "no X display and no Xvfb";
  }
  const fs::path dir = plc_test::tempDir ("render_scene");
  const fs::path map_path = writeTwoClusterMap (dir);
  pcl::PointCloud<pcl::PointXYZRGBL> map;
  ASSERT_EQ (pcl::io::loadPCDFile (map_path.string(), map), 0);
  std::vector<plc::KeyframePose> trajectory;
  ASSERT_TRUE (plc::readTrajectory (dir.string(), trajectory));

  // The scene: a red wall behind the two clusters, given as three overlapping
  // "keyframes" of 1 cm points that MapSurroundings reduces to 2 cm voxels.
  plc::MapSurroundings surroundings (0.02f);
  for (int k = 0; k < 3; ++k) {
    pcl::PointCloud<pcl::PointXYZRGB> frame;
    for (int i = 0; i < 300; ++i)
      for (int j = 0; j < 150; ++j) {
        pcl::PointXYZRGB p;
        p.x = -1.5f + 0.01f * static_cast<float> (i) + 0.1f * static_cast<float> (k);
        p.y = -0.75f + 0.01f * static_cast<float> (j);
        p.z = 3.5f;
        p.r = 200;
        p.g = p.b = 60;
        frame.push_back (p);
      }
    surroundings.add (frame);
  }
  const auto wall = surroundings.cloud();
  EXPECT_GT (wall->size(), 10000u);
  EXPECT_LT (wall->size(), 20000u) << "2 cm voxels of a 3.2 x 1.5 m wall";

  plc::HeadlessDisplay display;
  std::string error;
  ASSERT_TRUE (display.ensure (&error)) << error;
  plc::MapRenderOptions o;
  o.width = 500;
  o.height = 300;
  o.titles = false;
  o.outlines = false;
  ASSERT_TRUE (plc::renderMap (map, trajectory, o, (dir / "bare.png").string(), &error))
      << error;
  o.surroundings = wall;
  ASSERT_TRUE (plc::renderMap (map, trajectory, o, (dir / "wall.png").string(), &error))
      << error;
  o.outlines = true;
  ASSERT_TRUE (
      plc::renderMap (map, trajectory, o, (dir / "outlined.png").string(), &error))
      << error;
  const cv::Mat bare = cv::imread ((dir / "bare.png").string()),
                with_wall = cv::imread ((dir / "wall.png").string()),
                outlined = cv::imread ((dir / "outlined.png").string());
  ASSERT_FALSE (bare.empty() || with_wall.empty() || outlined.empty());
  // The wall, faint: 60 % of its red, the rest a grey just above the dark
  // background (255 * (0.085 + 0.25) = 85): about (154, 70, 70).
  const plc::PaletteColour faint{154, 70, 70};
  EXPECT_EQ (countColour (bare, faint, 0, 500), 0);
  EXPECT_GT (countColour (with_wall, faint, 0, 500), 500);
  // The clusters stay in front of it, each on its side.
  checkTwoClusterRender (dir / "wall.png", 500, 300);
  checkTwoClusterRender (dir / "outlined.png", 500, 300);
  // The boxes and ids add pixels of each cluster's colour, on its side only.
  for (std::uint32_t c = 0; c < 2; ++c) {
    const int x0 = c == 0 ? 0 : 250, x1 = c == 0 ? 250 : 500;
    const int before = countColour (with_wall, plc::clusterColour (c), x0, x1),
              after = countColour (outlined, plc::clusterColour (c), x0, x1);
    EXPECT_GT (after, before + 40) << "cluster " << c;
  }
  o.outline_min_features = 0;
  EXPECT_FALSE (plc::renderMap (map, trajectory, o, (dir / "x.png").string(), &error));
}

TEST (RenderApp, RendersTwoClustersLeftAndRightWithoutADisplay)
{
  if (plc::HeadlessDisplay::findXvfb().empty()) {
    if (plc_test::inCI())
      FAIL() << "CI=true but Xvfb is not installed (setup.sh installs xvfb)";
    GTEST_SKIP() << "Xvfb is not installed";
  }
  const fs::path dir = plc_test::tempDir ("render_app");
  const fs::path map = writeTwoClusterMap (dir);
  const fs::path png = dir / "map.png";
  const int rc =
      plc_test::runApp (kApp,
                        map.string() + " -o " + png.string() + " -trajectory " +
                            dir.string() + " -size 640x480 -view 0,-10",
                        dir / "log.txt",
                        "env -u DISPLAY");
  ASSERT_EQ (rc, 0) << plc_test::readFile (dir / "log.txt");
  checkTwoClusterRender (png, 640, 480);
}

TEST (RenderApp, NoDisplayAndNoXvfbGivesTheAdvice)
{
  const fs::path dir = plc_test::tempDir ("render_nodisplay");
  const fs::path map = writeTwoClusterMap (dir);
  const std::string args = map.string() + " -o " + (dir / "x.png").string();
  for (const std::string env :
       {"env -u DISPLAY PATH=/nonexistent", "env DISPLAY=:4711 PATH=/nonexistent"}) {
    const int rc = plc_test::runApp (kApp, args, dir / "log.txt", env);
    const std::string log = plc_test::readFile (dir / "log.txt");
    EXPECT_GT (rc, 0) << env << "\n" << log; // an exit code, not a signal
    EXPECT_NE (log.find ("install xvfb (apt-get install xvfb xauth) or set DISPLAY"),
               std::string::npos)
        << log;
    EXPECT_FALSE (fs::exists (dir / "x.png"));
  }
}

TEST (RenderApp, RefusesBadInputsWithAMessage)
{
  const fs::path dir = plc_test::tempDir ("render_bad");
  const fs::path map = writeTwoClusterMap (dir);
  {
    std::ofstream junk (dir / "junk.pcd");
    junk << "this is not a point cloud\n\x01\x02\x03";
  }
  const struct {
    std::string args, expect;
  } cases[] = {
      {(dir / "missing.pcd").string() + " -o " + (dir / "a.png").string(),
       "missing.pcd"},
      {(dir / "junk.pcd").string() + " -o " + (dir / "a.png").string(), "junk.pcd"},
      {map.string() + " -o " + (dir / "a.png").string() + " -size 640by480", "-size"},
      {map.string() + " -o " + (dir / "a.png").string() + " -size 0x480", "-size"},
      {map.string() + " -o " + (dir / "a.png").string() + " -view 10", "-view"},
      {map.string() + " -o " + (dir / "a.png").string() + " -trajectory " +
           (dir / "nowhere").string(),
       "nowhere"},
      {map.string(), "-o"},
      {map.string() + " -o " + (dir / "a.jpg").string(), ".png"},
      {(dir / "missing.csv").string() + " -o " + (dir / "a.png").string(),
       "missing.csv"},
  };
  for (const auto& c : cases) {
    const int rc = plc_test::runApp (
        kApp, c.args, dir / "log.txt", "env -u DISPLAY PATH=/nonexistent");
    const std::string log = plc_test::readFile (dir / "log.txt");
    EXPECT_GT (rc, 0) << c.args << "\n" << log;
    EXPECT_NE (log.find (c.expect), std::string::npos) << c.args << "\n" << log;
  }
  EXPECT_FALSE (fs::exists (dir / "a.png"));
}

TEST (RenderApp, TimingPlotAndKeyframeOverlayNeedNoDisplay)
{
  const fs::path dir = plc_test::tempDir ("render_2d");
  {
    std::ofstream csv (dir / "timings.csv");
    csv << "type,index,keyframes,features,edges,clusters,ms,graph_ms,stability\n"
           "keyframe,0,1,120,,4,30.5,,\nglobal,0,1,120,400,4,12.5,1.5,1\nkeyframe,1,1,"
           "150,,5,41,,\n";
  }
  int rc = plc_test::runApp (kApp,
                             (dir / "timings.csv").string() + " -o " +
                                 (dir / "t.png").string() + " -size 700x300",
                             dir / "log.txt",
                             "env -u DISPLAY PATH=/nonexistent");
  ASSERT_EQ (rc, 0) << plc_test::readFile (dir / "log.txt");
  const cv::Mat plot = cv::imread ((dir / "t.png").string(), cv::IMREAD_COLOR);
  EXPECT_EQ (plot.cols, 700);
  EXPECT_EQ (plot.rows, 300);

  // A labelled keyframe (label = cluster) with its image and intrinsics.
  pcl::PointCloud<pcl::PointXYZRGBL> kf;
  for (int i = 0; i < 2; ++i) {
    pcl::PointXYZRGBL p;
    p.x = i == 0 ? -0.5f : 0.5f;
    p.y = 0.0f;
    p.z = 1.0f;
    p.label = static_cast<std::uint32_t> (i == 0 ? 2 : 5);
    kf.push_back (p);
  }
  pcl::io::savePCDFileBinary ((dir / "kf.pcd").string(), kf);
  cv::imwrite ((dir / "kf.png").string(),
               cv::Mat (120, 160, CV_8UC3, cv::Scalar (128, 128, 128)));
  rc = plc_test::runApp (kApp,
                         (dir / "kf.pcd").string() +
                             " -overlay -intrinsics 100,100,80,60 -radius 4 -o " +
                             (dir / "o.png").string(),
                         dir / "log.txt",
                         "env -u DISPLAY PATH=/nonexistent");
  ASSERT_EQ (rc, 0) << plc_test::readFile (dir / "log.txt");
  const cv::Mat o = cv::imread ((dir / "o.png").string(), cv::IMREAD_COLOR);
  ASSERT_EQ (o.cols, 160);
  EXPECT_TRUE (near (
      o.at<cv::Vec3b> (60, 30), plc::clusterColour (2), 0)); // u = 100 * -0.5 + 80
  EXPECT_TRUE (near (
      o.at<cv::Vec3b> (60, 130), plc::clusterColour (5), 0)); // u = 100 * 0.5 + 80
}
