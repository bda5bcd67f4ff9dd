// Tests of the synthetic tabletop scene: the ground truth of the quick-start
// demo and of the consistency-across-camera-motions evaluation.
#include <pcl/io/pcd_io.h>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <string>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace {
// Independent of the library's signedDistance on purpose: the test must not
// agree with the renderer just because both share a bug.
double
surfaceDistance (const plc::SyntheticObject& o, const Eigen::Vector3d& world)
{
  const Eigen::Vector3d p =
      Eigen::AngleAxisd (-o.yaw, Eigen::Vector3d::UnitZ()) * (world - o.centre);
  const Eigen::Vector3d h = 0.5 * o.size;
  switch (o.shape) {
  case plc::SyntheticShape::Box: {
    // On the surface: inside or on the box, and on at least one face plane.
    const Eigen::Vector3d out = (p.cwiseAbs() - h).cwiseMax (0.0);
    const double outside = out.norm();
    const double to_face = (h - p.cwiseAbs()).minCoeff();
    return outside > 0.0 ? outside : std::abs (to_face);
  }
  case plc::SyntheticShape::Cylinder: {
    const double radial = std::sqrt (p.x() * p.x() + p.y() * p.y());
    const double dr = radial - h.x(), dz = std::abs (p.z()) - h.z();
    if (dr > 0.0 || dz > 0.0)
      return std::sqrt (std::max (dr, 0.0) * std::max (dr, 0.0) +
                        std::max (dz, 0.0) * std::max (dz, 0.0));
    return std::min (-dr, -dz);
  }
  case plc::SyntheticShape::Sphere:
    return std::abs (p.norm() - h.x());
  }
  return 1e9;
}

plc::PinholeIntrinsics
centredIntrinsics ()
{
  // Principal point on a pixel centre, so pixel (320, 240) is the optical axis.
  plc::PinholeIntrinsics K;
  K.fx = K.fy = 525.0;
  K.cx = 320.0;
  K.cy = 240.0;
  return K;
}

Eigen::Vector3d
backProject (const plc::SyntheticFrame& f, int u, int v)
{
  const double z = f.depth.at<float> (v, u);
  return f.camera_to_world *
         Eigen::Vector3d ((u - f.K.cx) / f.K.fx * z, (v - f.K.cy) / f.K.fy * z, z);
}

fs::path
scratchDir (const std::string& name)
{
  const fs::path dir = fs::path (PLC_BINARY_DIR) / "test_synthetic_scene_out" / name;
  std::error_code ec;
  fs::remove_all (dir, ec);
  fs::create_directories (dir);
  return dir;
}

std::string
appPath ()
{
  const char* dir = std::getenv ("PLC_APP_DIR");
  const fs::path d = dir ? fs::path (dir) : fs::path (PLC_BINARY_DIR) / "apps";
  return (d / "pcl_live_cluster_synthetic").string();
}

int
run (const std::string& args)
{
  const std::string cmd = "\"" + appPath() + "\" " + args + " > /dev/null 2>&1";
  const int status = std::system (cmd.c_str());
  if (status == -1 || !WIFEXITED (status))
    return -1000;
  return WEXITSTATUS (status);
}

/** Intrinsics of the default camera at half resolution (320 x 240): the
 * path tests render many frames, and each ctest case is its own process. */
plc::PinholeIntrinsics
halfIntrinsics ()
{
  plc::PinholeIntrinsics K = plc::syntheticDefaultIntrinsics();
  K.fx *= 0.5;
  K.fy *= 0.5;
  K.cx = (K.cx + 0.5) * 0.5 - 0.5;
  K.cy = (K.cy + 0.5) * 0.5 - 0.5;
  return K;
}

constexpr std::size_t kPathFrames = 16;

/** Frames of \a path at half resolution, rendered once per process. */
const std::vector<plc::SyntheticFrame>&
pathFrames (plc::CameraPath path)
{
  static std::map<plc::CameraPath, std::vector<plc::SyntheticFrame>> cache;
  auto it = cache.find (path);
  if (it != cache.end())
    return it->second;
  std::vector<plc::SyntheticFrame>& frames = cache[path];
  const plc::SyntheticScene scene;
  plc::SyntheticRenderOptions half;
  half.width = 320;
  half.height = 240;
  for (const auto& pose : plc::makeCameraPath (path, kPathFrames)) {
    plc::SyntheticFrame f;
    if (scene.render (pose, halfIntrinsics(), f, half))
      frames.push_back (f);
  }
  return frames;
}
} // namespace

TEST (SyntheticScene, SceneHasTheDocumentedObjects)
{
  const plc::SyntheticScene scene;
  ASSERT_EQ (scene.objects().size(), 9u);
  for (std::size_t i = 0; i < scene.objects().size(); ++i)
    EXPECT_EQ (scene.objects()[i].id, static_cast<int> (i + 1));
  EXPECT_EQ (scene.object (1)->name, "table");
  EXPECT_EQ (scene.object (8)->name, "wall");
  EXPECT_EQ (scene.object (9)->name, "floor");
  EXPECT_EQ (scene.object (0), nullptr);
  EXPECT_EQ (scene.object (10), nullptr);
  for (int id : scene.tabletopObjectIds()) {
    const plc::SyntheticObject* o = scene.object (id);
    ASSERT_NE (o, nullptr);
    // Standing on the table top (z = 0) and inside its outline.
    EXPECT_NEAR (o->centre.z() - 0.5 * o->size.z(), 0.0, 1e-12) << o->name;
    EXPECT_LT (std::abs (o->centre.x()) + 0.5 * o->size.norm(), 0.8) << o->name;
    EXPECT_LT (std::abs (o->centre.y()) + 0.5 * o->size.norm(), 0.5) << o->name;
  }
  // Ground truth for arbitrary points: on a surface -> its id, in the air -> 0.
  const plc::SyntheticObject& ball = *scene.object (6);
  EXPECT_EQ (
      scene.objectAt (ball.centre + Eigen::Vector3d (0.0, -0.5 * ball.size.x(), 0.0)),
      6);
  EXPECT_EQ (scene.objectAt (Eigen::Vector3d (0.6, -0.4, 0.0)), 1);
  EXPECT_EQ (scene.objectAt (Eigen::Vector3d (0.0, -0.4, 0.5)), 0);
  EXPECT_NEAR (plc::SyntheticScene::signedDistance (ball, ball.centre),
               -0.5 * ball.size.x(),
               1e-12);
}

TEST (SyntheticScene, RenderingIsDeterministicAndTheSeedOnlyChangesTextures)
{
  const auto pose = plc::makeCameraPath (plc::CameraPath::Orbit, 9)[2];
  const plc::PinholeIntrinsics K = plc::syntheticDefaultIntrinsics();
  plc::SyntheticFrame a, b, c;
  ASSERT_TRUE (plc::SyntheticScene (42).render (pose, K, a));
  ASSERT_TRUE (plc::SyntheticScene (42).render (pose, K, b));
  ASSERT_TRUE (plc::SyntheticScene (7).render (pose, K, c));
  ASSERT_EQ (a.bgr.type(), CV_8UC3);
  ASSERT_EQ (a.depth.type(), CV_32F);
  ASSERT_EQ (a.labels.type(), CV_32S);
  ASSERT_EQ (a.bgr.cols, 640);
  ASSERT_EQ (a.bgr.rows, 480);
  EXPECT_EQ (cv::norm (a.bgr, b.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ (cv::norm (a.depth, b.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ (cv::norm (a.labels, b.labels, cv::NORM_INF), 0.0);
  EXPECT_EQ (cv::norm (a.depth, c.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ (cv::norm (a.labels, c.labels, cv::NORM_INF), 0.0);
  EXPECT_GT (cv::norm (a.bgr, c.bgr, cv::NORM_L1), 0.0);

  // Textured objects, so corner detectors find features: the image must not be flat.
  cv::Scalar mean, stddev;
  cv::meanStdDev (a.bgr, mean, stddev);
  EXPECT_GT (stddev[0] + stddev[1] + stddev[2], 60.0);

  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE (plc::SyntheticScene (42).render (pose, K, b));
  const double ms =
      std::chrono::duration<double, std::milli> (std::chrono::steady_clock::now() - t0)
          .count();
  std::cout << "render 640x480: " << ms << " ms" << std::endl;
  RecordProperty ("render_ms", std::to_string (ms));
}

TEST (SyntheticScene, PixelOnTheOpticalAxisHitsTheObjectAtTheAnalyticDepth)
{
  const plc::SyntheticScene scene;
  const plc::PinholeIntrinsics K = centredIntrinsics();
  const double height = 0.5; // camera above the top of each object, metres
  for (int id : scene.tabletopObjectIds()) {
    const plc::SyntheticObject& o = *scene.object (id);
    const double top = o.centre.z() + 0.5 * o.size.z();
    const Eigen::Vector3d eye (o.centre.x(), o.centre.y(), top + height);
    // Looking straight down: nothing is above the objects, so nothing occludes.
    const Eigen::Isometry3d pose =
        plc::lookAt (eye,
                     Eigen::Vector3d (o.centre.x(), o.centre.y(), 0.0),
                     Eigen::Vector3d::UnitY());
    plc::SyntheticFrame f;
    ASSERT_TRUE (scene.render (pose, K, f));
    EXPECT_EQ (f.labels.at<std::int32_t> (240, 320), id) << o.name;
    EXPECT_NEAR (f.depth.at<float> (240, 320), height, 1e-5) << o.name;
    // Lambertian shading of the unshadowed top: albedo * (ambient + (1 - ambient) n.l),
    // n = +Z.
    const plc::SyntheticRenderOptions lighting;
    const double shade =
        lighting.ambient +
        (1.0 - lighting.ambient) * lighting.light_direction.normalized().z();
    const Eigen::Vector3d albedo =
        scene.albedo (o, eye - Eigen::Vector3d (0.0, 0.0, height));
    const cv::Vec3b c = f.bgr.at<cv::Vec3b> (240, 320);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR (c[2 - k], 255.0 * albedo[k] * shade, 0.51)
          << o.name << " channel " << k;
    // Off-axis pixels: a flat top (box, cylinder cap) keeps the depth, the
    // sphere's depth follows from the ray-sphere equation in the camera frame.
    for (int off : {-15, -7, 7, 15})
      for (const auto& uv : {cv::Point (320 + off, 240), cv::Point (320, 240 + off)}) {
        const Eigen::Vector3d d ((uv.x - K.cx) / K.fx, (uv.y - K.cy) / K.fy, 1.0);
        double expected = height;
        if (o.shape == plc::SyntheticShape::Sphere) {
          const double r = 0.5 * o.size.x();
          const Eigen::Vector3d c (0.0, 0.0, height + r);
          const double b = d.dot (c);
          expected =
              (b - std::sqrt (b * b - d.squaredNorm() * (c.squaredNorm() - r * r))) /
              d.squaredNorm();
        }
        EXPECT_EQ (f.labels.at<std::int32_t> (uv), id) << o.name << " pixel " << uv;
        EXPECT_NEAR (f.depth.at<float> (uv), expected, 1e-5)
            << o.name << " pixel " << uv;
      }
  }
  // A bare spot of the table, and the sky above the scene (no surface).
  plc::SyntheticFrame f;
  ASSERT_TRUE (scene.render (plc::lookAt (Eigen::Vector3d (0.6, -0.4, 0.8),
                                          Eigen::Vector3d (0.6, -0.4, 0.0),
                                          Eigen::Vector3d::UnitY()),
                             K,
                             f));
  EXPECT_EQ (f.labels.at<std::int32_t> (240, 320), 1);
  EXPECT_NEAR (f.depth.at<float> (240, 320), 0.8, 1e-5);
  ASSERT_TRUE (scene.render (plc::lookAt (Eigen::Vector3d (0.0, 0.0, 3.0),
                                          Eigen::Vector3d (0.0, 0.0, 4.0),
                                          Eigen::Vector3d::UnitY()),
                             K,
                             f));
  EXPECT_EQ (cv::countNonZero (f.labels), 0);
  EXPECT_EQ (cv::countNonZero (f.depth), 0);
}

TEST (SyntheticScene, BackProjectedDepthLiesOnTheLabelledSurfaceOnEveryPath)
{
  const plc::SyntheticScene scene;
  for (plc::CameraPath path : plc::allCameraPaths()) {
    const auto& frames = pathFrames (path);
    ASSERT_EQ (frames.size(), kPathFrames) << plc::cameraPathName (path);
    std::size_t checked = 0;
    double worst = 0.0;
    for (const auto& f : frames)
      for (int v = 0; v < f.depth.rows; v += 2)
        for (int u = 0; u < f.depth.cols; u += 2) {
          const int id = f.labels.at<std::int32_t> (v, u);
          const float z = f.depth.at<float> (v, u);
          ASSERT_EQ (id == 0, z == 0.0f)
              << "label and depth disagree at " << u << "," << v;
          if (id == 0)
            continue;
          const plc::SyntheticObject* o = scene.object (id);
          ASSERT_NE (o, nullptr);
          worst = std::max (worst, surfaceDistance (*o, backProject (f, u, v)));
          ++checked;
        }
    EXPECT_LT (worst, 1e-3) << plc::cameraPathName (path);
    EXPECT_GT (checked, kPathFrames * 15000u) << plc::cameraPathName (path);
  }
}

TEST (SyntheticScene, EveryObjectIsVisibleInMostFramesOfEveryPath)
{
  const plc::SyntheticScene scene;
  for (plc::CameraPath path : plc::allCameraPaths())
    for (int id : scene.tabletopObjectIds()) {
      const auto& frames = pathFrames (path);
      std::size_t visible = 0;
      int fewest = std::numeric_limits<int>::max();
      for (const auto& f : frames) {
        cv::Mat mask = f.labels == id;
        fewest = std::min (fewest, cv::countNonZero (mask));
        // 100 pixels at half resolution = 400 at full resolution.
        visible += cv::countNonZero (mask) >= 100 ? 1 : 0;
      }
      EXPECT_GE (visible, frames.size() * 9 / 10)
          << scene.object (id)->name << " on path " << plc::cameraPathName (path);
      std::cout << plc::cameraPathName (path) << " " << scene.object (id)->name
                << ": visible in " << visible << "/" << frames.size()
                << " frames, fewest pixels " << fewest << std::endl;
    }
}

TEST (SyntheticScene, PathsAreDistinctAndLookAtTheTable)
{
  std::vector<std::vector<Eigen::Isometry3d>> all;
  for (plc::CameraPath p : plc::allCameraPaths()) {
    plc::CameraPath parsed;
    ASSERT_TRUE (plc::parseCameraPath (plc::cameraPathName (p), parsed));
    EXPECT_EQ (parsed, p);
    const auto poses = plc::makeCameraPath (p, 30);
    ASSERT_EQ (poses.size(), 30u);
    for (const auto& T : poses) {
      EXPECT_NEAR (
          (T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(),
          0.0,
          1e-9);
      EXPECT_NEAR (T.linear().determinant(), 1.0, 1e-9);
      // The optical axis passes within 0.3 m of the table centre.
      const Eigen::Vector3d c = T.translation(), z = T.linear().col (2);
      const Eigen::Vector3d to = plc::SyntheticScene::lookAtTarget() - c;
      EXPECT_LT ((to - to.dot (z) * z).norm(), 0.3) << plc::cameraPathName (p);
      // Image "down" points down in the world: the camera is not rolled over.
      EXPECT_LT (T.linear().col (1).z(), 0.0);
    }
    all.push_back (poses);
  }
  for (std::size_t a = 0; a < all.size(); ++a)
    for (std::size_t b = a + 1; b < all.size(); ++b) {
      double diff = 0.0;
      for (std::size_t i = 0; i < 30; ++i)
        diff += (all[a][i].translation() - all[b][i].translation()).norm();
      EXPECT_GT (diff / 30.0, 0.1) << a << " vs " << b;
    }
  plc::CameraPath p;
  EXPECT_FALSE (plc::parseCameraPath ("spiral", p));
  EXPECT_EQ (plc::makeCameraPath (plc::CameraPath::Sweep, 1).size(), 1u);
  EXPECT_TRUE (plc::makeCameraPath (plc::CameraPath::Sweep, 0).empty());
}

TEST (SyntheticScene, ApproachPathMeanDepthDecreases)
{
  const auto& frames = pathFrames (plc::CameraPath::Approach);
  double previous = std::numeric_limits<double>::infinity(), first = 0.0, last = 0.0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const cv::Mat valid = frames[i].depth > 0.0f;
    const double mean = cv::mean (frames[i].depth, valid)[0];
    EXPECT_LT (mean, previous) << "frame " << i;
    previous = mean;
    (i == 0 ? first : last) = mean;
  }
  EXPECT_LT (last, 0.6 * first);
}

TEST (SyntheticScene, OrganizedCloudCarriesLabelsNanAndTheViewpoint)
{
  const plc::SyntheticScene scene;
  // The orbit's end looks past the wall, so some pixels have no surface.
  const auto pose = plc::makeCameraPath (plc::CameraPath::Orbit, 10).front();
  plc::SyntheticFrame f;
  ASSERT_TRUE (scene.render (pose, plc::syntheticDefaultIntrinsics(), f));
  ASSERT_GT (cv::countNonZero (f.depth == 0.0f), 0);
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  plc::syntheticFrameToCloud (f, cloud);
  ASSERT_EQ (cloud.width, 640u);
  ASSERT_EQ (cloud.height, 480u);
  EXPECT_FALSE (cloud.is_dense);
  for (int v = 0; v < 480; v += 3)
    for (int u = 0; u < 640; u += 3) {
      const auto& p = cloud (u, v);
      ASSERT_EQ (p.label,
                 static_cast<std::uint32_t> (f.labels.at<std::int32_t> (v, u)));
      const cv::Vec3b c = f.bgr.at<cv::Vec3b> (v, u);
      ASSERT_EQ (p.r, c[2]);
      ASSERT_EQ (p.b, c[0]);
      if (f.depth.at<float> (v, u) == 0.0f) {
        ASSERT_TRUE (std::isnan (p.x) && std::isnan (p.y) && std::isnan (p.z));
        continue;
      }
      const Eigen::Vector3d w = backProject (f, u, v);
      ASSERT_NEAR (p.x, w.x(), 1e-5);
      ASSERT_NEAR (p.y, w.y(), 1e-5);
      ASSERT_NEAR (p.z, w.z(), 1e-5);
    }
  EXPECT_NEAR (
      (cloud.sensor_origin_.head<3>().cast<double>() - pose.translation()).norm(),
      0.0,
      1e-6);
  EXPECT_NEAR (
      (cloud.sensor_orientation_.toRotationMatrix().cast<double>() - pose.linear())
          .norm(),
      0.0,
      1e-6);
}

TEST (SyntheticScene, SevenScenesFilesRoundTrip)
{
  const plc::SyntheticScene scene;
  const fs::path dir = scratchDir ("sequence");
  const auto poses = plc::makeCameraPath (plc::CameraPath::Dolly, 3);
  const plc::PinholeIntrinsics K = plc::syntheticDefaultIntrinsics();
  std::string error;
  ASSERT_TRUE (plc::writeSyntheticSequence (scene, poses, K, dir.string(), &error))
      << error;

  for (std::size_t i = 0; i < poses.size(); ++i) {
    plc::SyntheticFrame f;
    ASSERT_TRUE (scene.render (poses[i], K, f));
    char stem[32];
    std::snprintf (stem, sizeof (stem), "frame-%06zu", i);
    const std::string base = (dir / stem).string();
    const cv::Mat depth = cv::imread (base + ".depth.png", cv::IMREAD_UNCHANGED);
    const cv::Mat labels = cv::imread (base + ".label.png", cv::IMREAD_UNCHANGED);
    const cv::Mat colour = cv::imread (base + ".color.png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ (depth.type(), CV_16UC1);
    ASSERT_EQ (labels.type(), CV_16UC1);
    ASSERT_EQ (colour.type(), CV_8UC3);
    EXPECT_EQ (cv::norm (colour, f.bgr, cv::NORM_INF), 0.0);
    cv::Mat labels32;
    labels.convertTo (labels32, CV_32S);
    EXPECT_EQ (cv::norm (labels32, f.labels, cv::NORM_INF), 0.0);
    int mismatches = 0;
    for (int v = 0; v < depth.rows; ++v)
      for (int u = 0; u < depth.cols; ++u) {
        const float z = f.depth.at<float> (v, u);
        const int expected = z > 0.0f ? static_cast<int> (std::lround (z * 1000.0)) : 0;
        mismatches += depth.at<std::uint16_t> (v, u) != expected ? 1 : 0;
      }
    EXPECT_EQ (mismatches, 0);
    Eigen::Isometry3d T;
    ASSERT_TRUE (plc::readPoseMatrixFile (base + ".pose.txt", T, &error)) << error;
    EXPECT_LT ((T.matrix() - poses[i].matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }

  // The project's reader takes the folder as it is.
  const auto seq = plc::RgbdSequence::open (dir.string(), &error);
  ASSERT_NE (seq, nullptr) << error;
  EXPECT_EQ (seq->layout(), plc::RgbdSequence::Layout::SevenScenes);
  ASSERT_EQ (seq->size(), 3u);
  EXPECT_DOUBLE_EQ (seq->intrinsics().fx, K.fx);
  EXPECT_DOUBLE_EQ (seq->intrinsics().fy, K.fy);
  EXPECT_DOUBLE_EQ (seq->intrinsics().cx, K.cx);
  EXPECT_DOUBLE_EQ (seq->intrinsics().cy, K.cy);
  plc::RgbdFrame rf;
  ASSERT_TRUE (seq->read (1, rf, &error)) << error;
  plc::SyntheticFrame f;
  ASSERT_TRUE (scene.render (poses[1], K, f));
  EXPECT_LE (cv::norm (rf.depth_m, f.depth, cv::NORM_INF), 0.0005 + 1e-6);
  EXPECT_EQ (cv::norm (rf.bgr, f.bgr, cv::NORM_INF), 0.0);
  EXPECT_LT ((rf.camera_to_world.matrix() - poses[1].matrix()).cwiseAbs().maxCoeff(),
             1e-9);

  // scene.txt: one line per object, id and shape first.
  std::ifstream in (dir / "scene.txt");
  std::string line;
  int objects = 0;
  while (std::getline (in, line)) {
    if (line.empty() || line[0] == '#')
      continue;
    std::istringstream s (line);
    int id;
    std::string shape, name;
    ASSERT_TRUE (static_cast<bool> (s >> id >> shape >> name)) << line;
    ASSERT_NE (scene.object (id), nullptr);
    EXPECT_EQ (name, scene.object (id)->name);
    ++objects;
  }
  EXPECT_EQ (objects, 9);

  // A folder that cannot be created is an error, not a crash.
  std::ofstream (dir / "a_file") << "x";
  EXPECT_FALSE (plc::writeSyntheticSequence (
      scene, poses, K, (dir / "a_file" / "sub").string(), &error));
  EXPECT_FALSE (error.empty());
}

TEST (SyntheticApp, KeyframeModeWritesALabelledPcdWithTheViewpoint)
{
  ASSERT_TRUE (fs::exists (appPath())) << appPath() << " is not built";
  const fs::path dir = scratchDir ("app");
  const std::string pcd = (dir / "kf.pcd").string();
  ASSERT_EQ (run ("keyframe \"" + pcd + "\" -path orbit -frames 10 -frame 3"), 0);
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  ASSERT_EQ (pcl::io::loadPCDFile (pcd, cloud), 0);
  ASSERT_EQ (cloud.width, 640u);
  ASSERT_EQ (cloud.height, 480u);
  const auto pose = plc::makeCameraPath (plc::CameraPath::Orbit, 10)[3];
  EXPECT_NEAR (
      (cloud.sensor_origin_.head<3>().cast<double>() - pose.translation()).norm(),
      0.0,
      1e-5);
  EXPECT_NEAR (
      (cloud.sensor_orientation_.toRotationMatrix().cast<double>() - pose.linear())
          .norm(),
      0.0,
      1e-5);
  plc::SyntheticFrame f;
  ASSERT_TRUE (
      plc::SyntheticScene().render (pose, plc::syntheticDefaultIntrinsics(), f));
  pcl::PointCloud<pcl::PointXYZRGBL> expected;
  plc::syntheticFrameToCloud (f, expected);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto &a = cloud[i], &b = expected[i];
    const bool same_xyz = (std::isnan (a.z) && std::isnan (b.z)) ||
                          (a.x == b.x && a.y == b.y && a.z == b.z);
    differ += (!same_xyz || a.label != b.label || a.rgba != b.rgba) ? 1 : 0;
  }
  EXPECT_EQ (differ, 0u);

  // Sequence mode with one path writes OUTDIR/PATH, as with -path all.
  ASSERT_EQ (
      run ("sequence \"" + (dir / "seq").string() + "\" -path approach -frames 2"), 0);
  const fs::path seq = dir / "seq" / "approach";
  EXPECT_FALSE (fs::exists (dir / "seq" / "scene.txt"))
      << "the frames go to OUTDIR/PATH, not OUTDIR";
  EXPECT_TRUE (fs::exists (seq / "camera-intrinsics.txt"));
  EXPECT_TRUE (fs::exists (seq / "scene.txt"));
  EXPECT_TRUE (fs::exists (seq / "frame-000001.color.png"));
  EXPECT_TRUE (fs::exists (seq / "frame-000001.label.png"));
  EXPECT_FALSE (fs::exists (seq / "frame-000002.color.png"));
}

TEST (SyntheticApp, BadArgumentsFail)
{
  ASSERT_TRUE (fs::exists (appPath())) << appPath() << " is not built";
  const fs::path dir = scratchDir ("bad");
  const std::string pcd = "\"" + (dir / "kf.pcd").string() + "\"";
  EXPECT_NE (run (""), 0);
  EXPECT_NE (run ("render " + pcd), 0);
  EXPECT_NE (run ("keyframe " + pcd + " -path spiral"), 0);
  EXPECT_NE (run ("keyframe " + pcd + " -path all"), 0);
  EXPECT_NE (run ("keyframe \"" + (dir / "kf.txt").string() + "\""), 0);
  EXPECT_NE (run ("keyframe " + pcd + " -frames 10 -frame 10"), 0);
  EXPECT_NE (run ("keyframe " + pcd + " -frames 0"), 0);
  EXPECT_NE (run ("keyframe \"" + (dir / "missing" / "kf.pcd").string() + "\""), 0);
  std::ofstream (dir / "a_file") << "x";
  EXPECT_NE (run ("sequence \"" + (dir / "a_file" / "sub").string() +
                  "\" -path sweep -frames 1"),
             0);
  EXPECT_NE (run ("sequence \"" + (dir / "s").string() + "\" -path spiral"), 0);
  EXPECT_FALSE (fs::exists (dir / "kf.pcd"));
}

TEST (SyntheticScene, CornerDetectorFindsFeaturesOnEveryObject)
{
  // The demo detects ~300 Shi-Tomasi corners per keyframe (the paper's
  // typical keyframe); each object must get its share, not just the bricks.
  const plc::SyntheticScene scene;
  for (plc::CameraPath path : plc::allCameraPaths()) {
    plc::SyntheticFrame f;
    ASSERT_TRUE (scene.render (
        plc::makeCameraPath (path, 9)[4], plc::syntheticDefaultIntrinsics(), f));
    cv::Mat gray;
    cv::cvtColor (f.bgr, gray, cv::COLOR_BGR2GRAY);
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack (gray, corners, 300, 0.01, 7.0);
    std::map<int, int> per_object;
    for (const auto& c : corners)
      ++per_object[f.labels.at<std::int32_t> (cvRound (c.y), cvRound (c.x))];
    std::ostringstream summary;
    for (const auto& [id, n] : per_object)
      summary << " " << id << ":" << n;
    std::cout << plc::cameraPathName (path) << " corners per id:" << summary.str()
              << std::endl;
    for (int id : scene.tabletopObjectIds())
      EXPECT_GE (per_object[id], 8)
          << scene.object (id)->name << " on path " << plc::cameraPathName (path);
  }
}
