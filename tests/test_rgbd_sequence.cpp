// Tests of the RGB-D sequence readers (7-Scenes and TUM layouts).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "test_support.h"
#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using namespace pcl::live_cluster;

namespace {
/** A fresh, empty folder per test, removed when the program ends. */
fs::path
scratch (const std::string& name)
{
  return plc_test::scratchDir ("plc_rgbd", name);
}

void
writeText (const fs::path& p, const std::string& text)
{
  std::ofstream f (p);
  f << text;
}

Eigen::Isometry3d
knownPose (int k)
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::AngleAxisd (0.1 * (k + 1), Eigen::Vector3d (0.2, 1.0, -0.3).normalized())
          .toRotationMatrix();
  T.translation() = Eigen::Vector3d (0.5 * k, -0.25 + k, 1.0 + 0.125 * k);
  return T;
}

std::string
poseText (const Eigen::Matrix4d& m)
{
  std::ostringstream s;
  s.precision (17);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c)
      s << " " << m (r, c);
    s << "\n";
  }
  return s.str();
}

cv::Mat
colourImage (int k, int w = 8, int h = 6)
{
  cv::Mat bgr (h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      bgr.at<cv::Vec3b> (y, x) = cv::Vec3b (static_cast<uchar> (10 * x + k),
                                            static_cast<uchar> (20 * y),
                                            static_cast<uchar> (200 - k));
  return bgr;
}

cv::Mat
depthImage (std::uint16_t base, int w = 8, int h = 6)
{
  cv::Mat d (h, w, CV_16UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      d.at<std::uint16_t> (y, x) = static_cast<std::uint16_t> (base + x + 10 * y);
  d.at<std::uint16_t> (0, 0) = 0;
  d.at<std::uint16_t> (0, 1) = 65535;
  return d;
}

/** 7-Scenes folder with frames 7, 8, 10 (written out of order). */
fs::path
makeSevenScenes (const std::string& name)
{
  const fs::path dir = scratch (name);
  writeText (dir / "camera-intrinsics.txt", "5.85e+02 0 3.2e+02\n0 586 241\n0 0 1\n");
  const int numbers[3] = {10, 7, 8};
  for (int n : numbers) {
    char stem[32];
    std::snprintf (stem, sizeof (stem), "frame-%06d", n);
    cv::imwrite ((dir / (std::string (stem) + ".color.png")).string(), colourImage (n));
    cv::imwrite ((dir / (std::string (stem) + ".depth.png")).string(),
                 depthImage (static_cast<std::uint16_t> (1000 * n)));
    writeText (dir / (std::string (stem) + ".pose.txt"),
               poseText (knownPose (n).matrix()));
  }
  return dir;
}

void
expectPoseNear (const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol)
{
  EXPECT_LT ((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), tol)
      << a.matrix() << "\nvs\n"
      << b.matrix();
}
} // namespace

// ------------------------------------------------------------------ 7-Scenes

TEST (RgbdSequence7Scenes, ReadsHandMadeFolder)
{
  const fs::path dir = makeSevenScenes ("7s");
  std::string error;
  auto seq = RgbdSequence::open (dir.string(), &error);
  ASSERT_TRUE (seq) << error;
  EXPECT_EQ (seq->layout(), RgbdSequence::Layout::SevenScenes);
  ASSERT_EQ (seq->size(), 3u);
  EXPECT_DOUBLE_EQ (seq->intrinsics().fx, 585.0);
  EXPECT_DOUBLE_EQ (seq->intrinsics().fy, 586.0);
  EXPECT_DOUBLE_EQ (seq->intrinsics().cx, 320.0);
  EXPECT_DOUBLE_EQ (seq->intrinsics().cy, 241.0);
  const int expected[3] = {7, 8, 10}; // numeric order
  for (std::size_t i = 0; i < 3; ++i) {
    RgbdFrame f;
    ASSERT_TRUE (seq->read (i, f, &error)) << error;
    const int n = expected[i];
    char stem[32];
    std::snprintf (stem, sizeof (stem), "frame-%06d", n);
    EXPECT_EQ (f.name, stem);
    EXPECT_DOUBLE_EQ (f.timestamp, n / 30.0);
    EXPECT_DOUBLE_EQ (f.K.fx, 585.0);
    ASSERT_EQ (f.bgr.type(), CV_8UC3);
    ASSERT_EQ (f.depth_m.type(), CV_32FC1);
    EXPECT_EQ (cv::norm (f.bgr, colourImage (n), cv::NORM_INF), 0.0);
    EXPECT_FLOAT_EQ (f.depth_m.at<float> (0, 0), 0.0f); // 0 = invalid
    EXPECT_FLOAT_EQ (f.depth_m.at<float> (0, 1), 0.0f); // 65535 = invalid in 7-Scenes
    EXPECT_NEAR (f.depth_m.at<float> (2, 3), (1000 * n + 3 + 20) / 1000.0f, 1e-6);
    expectPoseNear (f.camera_to_world, knownPose (n), 1e-9);
  }
  RgbdFrame f;
  EXPECT_FALSE (seq->read (3, f, &error));
  EXPECT_NE (error.find ("out of range"), std::string::npos);
}

TEST (RgbdSequence7Scenes, MissingFolderAndUnknownLayout)
{
  std::string error;
  EXPECT_FALSE (RgbdSequence::open ("/nonexistent/plc/folder", &error));
  EXPECT_NE (error.find ("/nonexistent/plc/folder"), std::string::npos);
  EXPECT_NE (error.find ("does not exist"), std::string::npos);

  const fs::path dir = scratch ("empty");
  writeText (dir / "readme.txt", "nothing here");
  EXPECT_FALSE (RgbdSequence::open (dir.string(), &error));
  EXPECT_NE (error.find ("neither"), std::string::npos) << error;

  writeText (dir / "file", "x");
  EXPECT_FALSE (RgbdSequence::open ((dir / "file").string(), &error));
  EXPECT_NE (error.find ("not a folder"), std::string::npos) << error;
}

TEST (RgbdSequence7Scenes, MissingOrBadIntrinsics)
{
  const fs::path dir = makeSevenScenes ("noK");
  fs::remove (dir / "camera-intrinsics.txt");
  std::string error;
  EXPECT_FALSE (RgbdSequence::open (dir.string(), &error));
  EXPECT_NE (error.find ("camera-intrinsics.txt"), std::string::npos) << error;
  EXPECT_NE (error.find ("does not exist"), std::string::npos) << error;

  writeText (dir / "camera-intrinsics.txt", "585 0 320\n0 585\n");
  EXPECT_FALSE (RgbdSequence::open (dir.string(), &error));
  EXPECT_NE (error.find ("camera-intrinsics.txt"), std::string::npos) << error;

  writeText (dir / "camera-intrinsics.txt", "585 0 320\n0 abc 240\n0 0 1\n");
  EXPECT_FALSE (RgbdSequence::open (dir.string(), &error));
  EXPECT_NE (error.find ("not a number"), std::string::npos) << error;

  writeText (dir / "camera-intrinsics.txt", "-585 0 320\n0 585 240\n0 0 1\n");
  EXPECT_FALSE (RgbdSequence::open (dir.string(), &error));
  EXPECT_NE (error.find ("positive"), std::string::npos) << error;
}

namespace {
/** Opens the folder, expects frame \a i to fail with a message containing
 * both \a file and \a phrase. */
void
expectReadFails (const fs::path& dir,
                 std::size_t i,
                 const std::string& file,
                 const std::string& phrase)
{
  std::string error;
  auto seq = RgbdSequence::open (dir.string(), &error);
  ASSERT_TRUE (seq) << error;
  RgbdFrame f;
  error.clear();
  EXPECT_FALSE (seq->read (i, f, &error));
  EXPECT_NE (error.find (file), std::string::npos) << error;
  EXPECT_NE (error.find (phrase), std::string::npos) << error;
}
} // namespace

TEST (RgbdSequence7Scenes, BadPoseFiles)
{
  const fs::path dir = makeSevenScenes ("pose");
  const std::string pose = (dir / "frame-000007.pose.txt").string();

  writeText (pose, "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0\n");
  expectReadFails (dir, 0, "frame-000007.pose.txt", "found 15");

  writeText (pose, "1 0 0 0\n0 1 0 0\n0 0 1 nan\n0 0 0 1\n");
  expectReadFails (dir, 0, "frame-000007.pose.txt", "non-finite");

  writeText (pose, "1 0 0 0\n0 1 0 0\n0 0 1 inf\n0 0 0 1\n");
  expectReadFails (dir, 0, "frame-000007.pose.txt", "non-finite");

  writeText (pose, "2 0 0 0\n0 2 0 0\n0 0 2 0\n0 0 0 1\n");
  expectReadFails (dir, 0, "frame-000007.pose.txt", "not a rigid transform");

  writeText (pose, "-1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"); // reflection
  expectReadFails (dir, 0, "frame-000007.pose.txt", "not a rigid transform");

  writeText (pose, "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n");
  expectReadFails (dir, 0, "frame-000007.pose.txt", "last row");

  writeText (pose, "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 x\n");
  expectReadFails (dir, 0, "frame-000007.pose.txt", "not a number");

  fs::remove (pose);
  expectReadFails (dir, 0, "frame-000007.pose.txt", "does not exist");

  // Other frames stay readable.
  std::string error;
  auto seq = RgbdSequence::open (dir.string(), &error);
  RgbdFrame f;
  EXPECT_TRUE (seq->read (1, f, &error)) << error;
}

TEST (RgbdSequence7Scenes, BadImages)
{
  const fs::path dir = makeSevenScenes ("img");
  // Missing depth.
  fs::remove (dir / "frame-000008.depth.png");
  expectReadFails (dir, 1, "frame-000008.depth.png", "does not exist");
  // Corrupt colour.
  writeText (dir / "frame-000007.color.png", "this is not a png");
  expectReadFails (dir, 0, "frame-000007.color.png", "cannot decode");
  // Depth of the wrong size.
  cv::imwrite ((dir / "frame-000010.depth.png").string(), depthImage (100, 7, 6));
  expectReadFails (dir, 2, "frame-000010.depth.png", "7x6");
  // Depth of the wrong type (8-bit).
  cv::imwrite ((dir / "frame-000010.depth.png").string(),
               cv::Mat (6, 8, CV_8UC1, cv::Scalar (3)));
  expectReadFails (dir, 2, "frame-000010.depth.png", "16-bit");
}

TEST (RgbdSequenceHelpers, RigidTransformAndIntrinsicsFiles)
{
  Eigen::Matrix4d m = knownPose (3).matrix();
  m (0, 0) += 5e-4; // slightly off: accepted and re-orthonormalised
  Eigen::Isometry3d T;
  std::string why;
  ASSERT_TRUE (toRigidTransform (m, T, &why)) << why;
  EXPECT_LT ((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(),
             1e-12);
  EXPECT_NEAR (T.linear().determinant(), 1.0, 1e-12);
  m (0, 0) += 0.1;
  EXPECT_FALSE (toRigidTransform (m, T, &why));

  const fs::path dir = scratch ("K");
  PinholeIntrinsics K{500.5, 501.25, 300.125, 200.0}, R;
  ASSERT_TRUE (writeIntrinsicsFile ((dir / "k.txt").string(), K));
  ASSERT_TRUE (readIntrinsicsFile ((dir / "k.txt").string(), R));
  EXPECT_DOUBLE_EQ (R.fx, K.fx);
  EXPECT_DOUBLE_EQ (R.fy, K.fy);
  EXPECT_DOUBLE_EQ (R.cx, K.cx);
  EXPECT_DOUBLE_EQ (R.cy, K.cy);
  writeText (dir / "calib.txt",
             "517.3 516.5 318.6 255.3 0.2624 -0.9531 -0.0054 0.0026 1.1633\n");
  ASSERT_TRUE (readIntrinsicsFile ((dir / "calib.txt").string(), R));
  EXPECT_DOUBLE_EQ (R.fx, 517.3);
  EXPECT_DOUBLE_EQ (R.cy, 255.3);

  EXPECT_DOUBLE_EQ (tumDefaultIntrinsics ("rgbd_dataset_freiburg1_xyz").fx, 517.3);
  EXPECT_DOUBLE_EQ (tumDefaultIntrinsics ("rgbd_dataset_freiburg2_desk").fx, 520.9);
  EXPECT_DOUBLE_EQ (tumDefaultIntrinsics ("rgbd_dataset_freiburg3_office").fx, 535.4);
  EXPECT_DOUBLE_EQ (tumDefaultIntrinsics ("my_sequence").fx, 525.0);
  EXPECT_DOUBLE_EQ (tumDefaultIntrinsics ("my_sequence").cx, 319.5);
}

// ------------------------------------------------------------------ TUM

namespace {
/** TUM folder: colour at 1.000, 1.0333, 1.0667 and 1.2 (no depth near),
 * depth at 1.004, 1.030, 1.071, 1.5; ground truth every 10 ms from 0.99 to
 * 1.08 with translation (t, 2t, 3t) and a rotation of 10*t rad about z. */
fs::path
makeTum (const std::string& name)
{
  const fs::path dir = scratch (name);
  fs::create_directories (dir / "rgb");
  fs::create_directories (dir / "depth");
  const double trgb[4] = {1.000, 1.0333, 1.0667, 1.2};
  const double tdep[4] = {1.004, 1.030, 1.071, 1.5};
  std::ostringstream rgb, dep, gt;
  rgb << "# color images\n# file: 'x.bag'\n# timestamp filename\n";
  dep << "# depth maps\n# file: 'x.bag'\n# timestamp filename\n";
  gt << "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  rgb.setf (std::ios::fixed);
  dep.setf (std::ios::fixed);
  gt.setf (std::ios::fixed);
  rgb.precision (6);
  dep.precision (6);
  gt.precision (9);
  for (int k = 0; k < 4; ++k) {
    const std::string c = "rgb/" + std::to_string (k) + ".png",
                      d = "depth/" + std::to_string (k) + ".png";
    cv::imwrite ((dir / c).string(), colourImage (k));
    cv::imwrite ((dir / d).string(),
                 depthImage (static_cast<std::uint16_t> (5000 * (k + 1))));
    rgb << trgb[k] << " " << c << "\n";
    dep << tdep[k] << " " << d << "\n";
  }
  for (int k = 0; k <= 9; ++k) {
    const double t = 0.99 + 0.01 * k;
    const Eigen::Quaterniond q (Eigen::AngleAxisd (10.0 * t, Eigen::Vector3d::UnitZ()));
    gt << t << " " << t << " " << 2 * t << " " << 3 * t << " " << q.x() << " " << q.y()
       << " " << q.z() << " " << q.w() << "\n";
  }
  writeText (dir / "rgb.txt", rgb.str());
  writeText (dir / "depth.txt", dep.str());
  writeText (dir / "groundtruth.txt", gt.str());
  return dir;
}
} // namespace

TEST (RgbdSequenceTum, AssociatesByNearestTimestamp)
{
  const fs::path dir = makeTum ("tum");
  std::string error;
  auto seq = RgbdSequence::open (dir.string(), &error);
  ASSERT_TRUE (seq) << error;
  EXPECT_EQ (seq->layout(), RgbdSequence::Layout::Tum);
  ASSERT_EQ (seq->size(), 3u); // colour at 1.2 has no depth within 0.02 s
  // No calibration file and a neutral folder name: TUM's ROS defaults.
  EXPECT_DOUBLE_EQ (seq->intrinsics().fx, 525.0);
  EXPECT_DOUBLE_EQ (seq->intrinsics().fy, 525.0);
  EXPECT_DOUBLE_EQ (seq->intrinsics().cx, 319.5);
  EXPECT_DOUBLE_EQ (seq->intrinsics().cy, 239.5);
  const double trgb[3] = {1.000, 1.0333, 1.0667};
  const double tgt[3] = {1.00, 1.03, 1.07}; // nearest ground truth
  for (std::size_t i = 0; i < 3; ++i) {
    RgbdFrame f;
    ASSERT_TRUE (seq->read (i, f, &error)) << error;
    EXPECT_DOUBLE_EQ (f.timestamp, trgb[i]);
    EXPECT_EQ (cv::norm (f.bgr, colourImage (static_cast<int> (i)), cv::NORM_INF), 0.0);
    // Depth scale 5000 per metre: 5000*(k+1) + x + 10y units.
    EXPECT_NEAR (f.depth_m.at<float> (2, 3), (5000.0 * (i + 1) + 23) / 5000.0, 1e-6);
    EXPECT_FLOAT_EQ (f.depth_m.at<float> (0, 0), 0.0f);
    // 65535 is a valid (13.1 m) reading in TUM's scale.
    EXPECT_NEAR (f.depth_m.at<float> (0, 1), 65535 / 5000.0f, 1e-5);
    const auto* tum = dynamic_cast<const TumSequence*> (seq.get());
    ASSERT_TRUE (tum);
    EXPECT_NEAR (tum->association (i).t_pose, tgt[i], 1e-9);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() =
        Eigen::AngleAxisd (10.0 * tgt[i], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d (tgt[i], 2 * tgt[i], 3 * tgt[i]);
    expectPoseNear (f.camera_to_world, T, 1e-8);
  }
}

TEST (RgbdSequenceTum, OneToOneDepthAssociationAndWindow)
{
  const fs::path dir = makeTum ("tum11");
  // Two colour images compete for the depth at 1.004: 1.005 is nearer.
  writeText (dir / "rgb.txt", "1.000 rgb/0.png\n1.005 rgb/1.png\n1.0333 rgb/2.png\n");
  writeText (dir / "depth.txt", "1.004 depth/0.png\n1.025 depth/1.png\n");
  std::string error;
  auto seq = TumSequence::open (dir.string(), &error);
  ASSERT_TRUE (seq) << error;
  ASSERT_EQ (seq->size(), 2u);
  EXPECT_DOUBLE_EQ (seq->association (0).t_rgb, 1.005);
  EXPECT_DOUBLE_EQ (seq->association (0).t_depth, 1.004);
  EXPECT_DOUBLE_EQ (seq->association (1).t_rgb, 1.0333);
  EXPECT_DOUBLE_EQ (seq->association (1).t_depth, 1.025);

  // A tighter window drops the pair 8.3 ms apart (poses are 5 ms away).
  TumSequence::Options o;
  o.max_time_difference = 0.006;
  seq = TumSequence::open (dir.string(), o, &error);
  ASSERT_TRUE (seq) << error;
  ASSERT_EQ (seq->size(), 1u);
  EXPECT_DOUBLE_EQ (seq->association (0).t_rgb, 1.005);

  // Colour far from any ground truth: no frames at all is an error.
  writeText (dir / "rgb.txt", "5.0 rgb/0.png\n");
  writeText (dir / "depth.txt", "5.0 depth/0.png\n");
  EXPECT_FALSE (TumSequence::open (dir.string(), &error));
  EXPECT_NE (error.find ("no colour image"), std::string::npos) << error;
}

TEST (RgbdSequenceTum, IntrinsicsFromCalibrationAndFolderName)
{
  fs::path dir = makeTum ("calib");
  writeText (dir / "calibration.txt",
             "500 510 300 200 0.2624 -0.9531 -0.0054 0.0026 1.1633\n");
  std::string error;
  auto seq = RgbdSequence::open (dir.string(), &error);
  ASSERT_TRUE (seq) << error;
  EXPECT_DOUBLE_EQ (seq->intrinsics().fx, 500.0);
  EXPECT_DOUBLE_EQ (seq->intrinsics().fy, 510.0);
  RgbdFrame f;
  ASSERT_TRUE (seq->read (0, f, &error));
  EXPECT_DOUBLE_EQ (f.K.cy, 200.0);

  const fs::path fr1 =
      dir.parent_path() / (dir.filename().string() + "_rgbd_dataset_freiburg1_xyz");
  fs::remove_all (fr1);
  fs::rename (dir, fr1);
  fs::remove (fr1 / "calibration.txt");
  seq = RgbdSequence::open (fr1.string(), &error);
  ASSERT_TRUE (seq) << error;
  EXPECT_DOUBLE_EQ (seq->intrinsics().fx, 517.3);
  EXPECT_DOUBLE_EQ (seq->intrinsics().cy, 255.3);
  fs::remove_all (fr1);
}

TEST (RgbdSequenceTum, BadInput)
{
  const fs::path dir = makeTum ("bad");
  std::string error;

  const std::string gt = (dir / "groundtruth.txt").string();
  writeText (gt, "# c\n1.0 1 2 3 0 0 0\n");
  EXPECT_FALSE (RgbdSequence::open (dir.string(), &error));
  EXPECT_NE (error.find ("groundtruth.txt:2"), std::string::npos) << error;
  EXPECT_NE (error.find ("at least 8"), std::string::npos) << error;

  writeText (gt, "1.0 1 2 3 0 0 0 nan\n");
  EXPECT_FALSE (RgbdSequence::open (dir.string(), &error));
  EXPECT_NE (error.find ("not a finite number"), std::string::npos) << error;

  writeText (gt, "1.0 1 2 3 0 0 0 2\n");
  EXPECT_FALSE (RgbdSequence::open (dir.string(), &error));
  EXPECT_NE (error.find ("quaternion"), std::string::npos) << error;

  // No groundtruth.txt: a sequence without poses (RgbdOdometry estimates them).
  fs::remove (gt);
  const auto unposed = RgbdSequence::open (dir.string(), &error);
  ASSERT_TRUE (unposed) << error;
  EXPECT_FALSE (unposed->hasPoses());

  writeText (gt, "1.0 1 2 3 0 0 0 1\n");
  writeText (dir / "rgb.txt", "abc rgb/0.png\n");
  EXPECT_FALSE (RgbdSequence::open (dir.string(), &error));
  EXPECT_NE (error.find ("rgb.txt:1"), std::string::npos) << error;
  EXPECT_NE (error.find ("bad timestamp"), std::string::npos) << error;

  // Missing image referenced by rgb.txt: open succeeds, read names the file.
  writeText (dir / "rgb.txt", "1.0 rgb/missing.png\n");
  writeText (dir / "depth.txt", "1.0 depth/0.png\n");
  expectReadFails (dir, 0, "rgb/missing.png", "does not exist");
}

// ------------------------------------------------------------------ real data

TEST (RgbdSequenceKitchen, ReadsAllFrames)
{
  PLC_REQUIRE_SHARED_DATA (dir, "7scenes-kitchen");
  std::string error;
  auto seq = RgbdSequence::open (dir, &error);
  ASSERT_TRUE (seq) << error;
  EXPECT_EQ (seq->layout(), RgbdSequence::Layout::SevenScenes);
  ASSERT_EQ (seq->size(), 50u);
  EXPECT_DOUBLE_EQ (seq->intrinsics().fx, 585.0);
  EXPECT_DOUBLE_EQ (seq->intrinsics().fy, 585.0);
  EXPECT_DOUBLE_EQ (seq->intrinsics().cx, 320.0);
  EXPECT_DOUBLE_EQ (seq->intrinsics().cy, 240.0);
  Eigen::Isometry3d prev = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < seq->size(); ++i) {
    RgbdFrame f;
    ASSERT_TRUE (seq->read (i, f, &error)) << error;
    EXPECT_EQ (f.bgr.cols, 640);
    EXPECT_EQ (f.bgr.rows, 480);
    EXPECT_EQ (f.name,
               "frame-" + std::string (6 - std::to_string (150 + i).size(), '0') +
                   std::to_string (150 + i));
    const Eigen::Matrix3d R = f.camera_to_world.linear();
    EXPECT_LT ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
               1e-9);
    EXPECT_NEAR (R.determinant(), 1.0, 1e-9);
    const double valid =
        cv::countNonZero (f.depth_m > 0.0f) / static_cast<double> (f.depth_m.total());
    EXPECT_GT (valid, 0.5) << f.name;
    double mn, mx;
    cv::minMaxLoc (f.depth_m, &mn, &mx);
    EXPECT_LT (mx, 10.0) << f.name; // metres, not millimetres
    if (i > 0)                      // 30 Hz hand-held: consecutive poses are close
    {
      EXPECT_LT ((f.camera_to_world.translation() - prev.translation()).norm(), 0.1)
          << f.name;
    }
    prev = f.camera_to_world;
  }
}
