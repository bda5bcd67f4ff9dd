// The pcl_live_cluster_keyframe program, run as a user runs it.
#include <pcl/io/pcd_io.h>

#include <opencv2/imgcodecs.hpp>

#include "test_support.h"
#include <pcl_live_cluster/io/keyframe_io.h>

#include <fstream>
#include <set>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace {
// A sparse keyframe: three coloured groups, camera at (0.1, 0.2, -1) rotated.
fs::path
writeSparseKeyframe (const fs::path& dir)
{
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  const std::uint8_t colours[3][3] = {{220, 30, 30}, {30, 200, 40}, {40, 40, 230}};
  for (int g = 0; g < 3; ++g)
    for (int k = 0; k < 12; ++k) {
      pcl::PointXYZRGBL p;
      p.x = -0.6f + 0.6f * g + 0.002f * k;
      p.y = 0.001f * k;
      p.z = 1.0f;
      p.r = colours[g][0];
      p.g = colours[g][1];
      p.b = colours[g][2];
      p.label = static_cast<std::uint32_t> (100 + 12 * g + k); // feature ids
      cloud.push_back (p);
    }
  cloud.sensor_origin_ = Eigen::Vector4f (0.1f, 0.2f, -1.0f, 1.0f);
  cloud.sensor_orientation_ =
      Eigen::Quaternionf (Eigen::AngleAxisf (0.1f, Eigen::Vector3f::UnitY()));
  const fs::path p = dir / "sparse.pcd";
  pcl::io::savePCDFileBinary (p.string(), cloud);
  return p;
}
} // namespace

TEST (KeyframeApp, ClustersASparseKeyframeAndKeepsTheViewpoint)
{
  const fs::path dir = plc_test::tempDir ("kfapp");
  const fs::path in = writeSparseKeyframe (dir), out = dir / "out.pcd",
                 log = dir / "log.txt";
  ASSERT_EQ (plc_test::runApp (
                 "pcl_live_cluster_keyframe", in.string() + " " + out.string(), log),
             0)
      << plc_test::readFile (log);
  const std::string text = plc_test::readFile (log);
  EXPECT_NE (text.find ("Features: 36"), std::string::npos) << text;
  EXPECT_NE (text.find ("Medoid-shift modes:"), std::string::npos) << text;
  EXPECT_NE (text.find ("Final clusters: 3"), std::string::npos) << text;
  EXPECT_NE (text.find ("medoid-shift"), std::string::npos) << text;

  pcl::PointCloud<pcl::PointXYZRGBL> result;
  ASSERT_EQ (pcl::io::loadPCDFile (out.string(), result), 0);
  ASSERT_EQ (result.size(), 36u);
  EXPECT_TRUE (
      result.sensor_origin_.head<3>().isApprox (Eigen::Vector3f (0.1f, 0.2f, -1.0f)));
  EXPECT_NEAR (result.sensor_orientation_.angularDistance (Eigen::Quaternionf (
                   Eigen::AngleAxisf (0.1f, Eigen::Vector3f::UnitY()))),
               0.0f,
               1e-5f);
  std::set<std::uint32_t> labels;
  for (const auto& p : result) {
    labels.insert (p.label);
    // Same colour, same cluster.
    for (const auto& q : result) {
      if (p.rgba == q.rgba) {
        EXPECT_EQ (p.label, q.label);
      }
    }
  }
  EXPECT_EQ (labels, (std::set<std::uint32_t>{0, 1, 2}));
}

TEST (KeyframeApp, ParametersAndImageOptions)
{
  const fs::path dir = plc_test::tempDir ("kfapp_opts");
  const fs::path in = writeSparseKeyframe (dir), out = dir / "out.pcd",
                 log = dir / "log.txt";
  // A huge beta merges everything (beta weighs the AIC of the paper's stage).
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_keyframe",
                               in.string() + " " + out.string() +
                                   " -method paper -beta 100000",
                               log),
             0)
      << plc_test::readFile (log);
  EXPECT_NE (plc_test::readFile (log).find ("Final clusters: 1"), std::string::npos)
      << plc_test::readFile (log);
  // A readable image without intrinsics is refused for that reason: -image
  // and -intrinsics go together.
  const fs::path png = dir / "x.png";
  ASSERT_TRUE (cv::imwrite (png.string(),
                            cv::Mat (480, 640, CV_8UC3, cv::Scalar (90, 120, 150))));
  EXPECT_NE (
      plc_test::runApp ("pcl_live_cluster_keyframe",
                        in.string() + " " + out.string() + " -image " + png.string(),
                        log),
      0);
  EXPECT_NE (plc_test::readFile (log).find ("-image needs -intrinsics"),
             std::string::npos)
      << plc_test::readFile (log);
  // With its intrinsics the same image is accepted and the patches come from it.
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_keyframe",
                               in.string() + " " + out.string() + " -image " +
                                   png.string() + " -intrinsics 500,500,320,240",
                               log),
             0)
      << plc_test::readFile (log);
  EXPECT_NE (plc_test::readFile (log).find ("patches from image"), std::string::npos)
      << plc_test::readFile (log);
  // Malformed intrinsics are refused with the same message.
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_keyframe",
                               in.string() + " " + out.string() + " -image " +
                                   png.string() + " -intrinsics 500,-500,320,240",
                               log),
             0);
  EXPECT_NE (plc_test::readFile (log).find ("-image needs -intrinsics"),
             std::string::npos)
      << plc_test::readFile (log);
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_keyframe",
                               in.string() + " " + out.string() + " -sigma 0",
                               log),
             0);
  EXPECT_NE (plc_test::readFile (log).find ("Invalid keyframe parameters"),
             std::string::npos)
      << plc_test::readFile (log);
}

TEST (KeyframeApp, RealOrganizedSceneOpensAsPcd)
{
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  const fs::path tmp = plc_test::tempDir ("kfapp_real");
  const fs::path out = tmp / "learn20_clusters.pcd", log = tmp / "log.txt";
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_keyframe",
                               dir + "/learn20.pcd " + out.string() + " -features_only",
                               log),
             0)
      << plc_test::readFile (log);
  EXPECT_NE (plc_test::readFile (log).find ("Detected "), std::string::npos);
  pcl::PointCloud<pcl::PointXYZRGBL> result;
  ASSERT_EQ (pcl::io::loadPCDFile (out.string(), result), 0);
  EXPECT_GT (result.size(), 50u);
  EXPECT_LE (result.size(), 300u);
  for (const auto& p : result)
    EXPECT_TRUE (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z));
}

TEST (KeyframeApp, BadInputGivesAClearErrorAndNonZeroExit)
{
  const fs::path dir = plc_test::tempDir ("kfapp_bad");
  const fs::path out = dir / "out.pcd", log = dir / "log.txt";
  // Missing file.
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_keyframe",
                               (dir / "missing.pcd").string() + " " + out.string(),
                               log),
             0);
  EXPECT_NE (plc_test::readFile (log).find ("missing.pcd: no such file"),
             std::string::npos)
      << plc_test::readFile (log);
  // Not a PCD.
  {
    std::ofstream f (dir / "garbage.pcd");
    f << "this is not a point cloud\n";
  }
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_keyframe",
                               (dir / "garbage.pcd").string() + " " + out.string(),
                               log),
             0);
  EXPECT_NE (plc_test::readFile (log).find ("garbage.pcd"), std::string::npos)
      << plc_test::readFile (log);
  // Truncated binary data.
  const fs::path good = writeSparseKeyframe (dir);
  const auto size = fs::file_size (good);
  fs::copy_file (good, dir / "cut.pcd");
  fs::resize_file (dir / "cut.pcd", size - 200);
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_keyframe",
                               (dir / "cut.pcd").string() + " " + out.string(),
                               log),
             0);
  EXPECT_NE (plc_test::readFile (log).find ("cut.pcd"), std::string::npos)
      << plc_test::readFile (log);
  // Missing arguments.
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_keyframe", "", log), 0);
}

TEST (KeyframeFiles, DegenerateViewpointAndMissingColourAreWarnedAbout)
{
  const fs::path dir = plc_test::tempDir ("kf_viewpoint");
  pcl::PointCloud<pcl::PointXYZ> cloud; // no rgb, no label
  for (int i = 0; i < 10; ++i)
    cloud.push_back (pcl::PointXYZ (0.1f * i, 0.0f, 1.0f));
  cloud.sensor_orientation_.coeffs().setZero(); // VIEWPOINT 0 0 0 0 0 0 0
  const fs::path file = dir / "zero_viewpoint.pcd";
  pcl::io::savePCDFileASCII (file.string(), cloud);
  pcl::PointCloud<pcl::PointXYZRGBL> loaded;
  plc::KeyframeFileInfo info;
  std::string error;
  ASSERT_TRUE (plc::loadKeyframePCD (file.string(), loaded, info, error)) << error;
  EXPECT_FALSE (info.has_colour);
  EXPECT_FALSE (info.has_label);
  ASSERT_EQ (info.warnings.size(), 1u);
  EXPECT_NE (info.warnings[0].find ("degenerate VIEWPOINT"), std::string::npos)
      << info.warnings[0];
  EXPECT_TRUE (loaded.sensor_orientation_.coeffs().isApprox (
      Eigen::Quaternionf::Identity().coeffs()));
  // The app still clusters it (colours are black, geometry decides) and says what it
  // used.
  const fs::path out = dir / "out.pcd", log = dir / "log.txt";
  ASSERT_EQ (plc_test::runApp (
                 "pcl_live_cluster_keyframe", file.string() + " " + out.string(), log),
             0)
      << plc_test::readFile (log);
  EXPECT_NE (plc_test::readFile (log).find ("identity pose"), std::string::npos)
      << plc_test::readFile (log);
  EXPECT_NE (plc_test::readFile (log).find ("no rgb field"), std::string::npos)
      << plc_test::readFile (log);
}
