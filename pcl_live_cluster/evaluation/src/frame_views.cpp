#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>

#include <opencv2/core.hpp>

#include <pcl_live_cluster/evaluation/frame_views.h>
#include <pcl_live_cluster/evaluation/mosd.h>
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/organized_projection.h>
#include <pcl_live_cluster/frontend/whole_frame.h>

#include <cmath>
#include <filesystem>
#include <system_error>

namespace pcl {
namespace live_cluster {
namespace {
bool
fail (std::string* error, const std::string& message)
{
  PCL_ERROR ("[pcl::live_cluster::writeOrganizedFrameViews] %s\n", message.c_str());
  if (error)
    *error = message;
  return false;
}

/** Fills the cracks of a forward-projected view: a pixel without depth whose
 * 8 neighbours mostly (5 or more) have depth takes the nearest of them (the surface in
 * front), so that re-sampling leaves no one-pixel pattern for the corner
 * detector; wider gaps are real (disocclusions, the sensor's holes). */
void
fillCracks (SyntheticFrame& f)
{
  const SyntheticFrame in{f.bgr.clone(), f.depth.clone(), f.labels.clone(), {}, {}};
  for (int v = 1; v + 1 < in.depth.rows; ++v)
    for (int u = 1; u + 1 < in.depth.cols; ++u) {
      if (in.depth.at<float> (v, u) > 0.0f)
        continue;
      int reached = 0, bu = -1, bv = -1;
      float nearest = 0.0f;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const float z = in.depth.at<float> (v + dv, u + du);
          if (!(z > 0.0f))
            continue;
          ++reached;
          if (bu < 0 || z < nearest) {
            nearest = z;
            bu = u + du;
            bv = v + dv;
          }
        }
      if (reached < 5)
        continue;
      f.depth.at<float> (v, u) = nearest;
      f.bgr.at<cv::Vec3b> (v, u) = in.bgr.at<cv::Vec3b> (bv, bu);
      f.labels.at<std::int32_t> (v, u) = in.labels.at<std::int32_t> (bv, bu);
    }
}
} // namespace

std::vector<Eigen::Isometry3d>
makeFrameViewPath (std::size_t count, double extent, double distance)
{
  std::vector<Eigen::Isometry3d> poses;
  const Eigen::Vector3d target (0.0, 0.0, distance);
  for (std::size_t i = 0; i < count; ++i) {
    const double s = count == 1
                         ? 0.0
                         : static_cast<double> (i) / static_cast<double> (count - 1) -
                               0.5; // -0.5 .. 0.5
    const Eigen::Vector3d centre (
        extent * s, 0.25 * extent * std::sin (2.0 * M_PI * s), 0.0);
    // Camera axes: z towards the target, y as close to the frame's "down" as
    // z allows, x = y x z (x right, y down, z forward).
    const Eigen::Vector3d z = (target - centre).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross (z).normalized();
    const Eigen::Vector3d y = z.cross (x);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear().col (0) = x;
    pose.linear().col (1) = y;
    pose.linear().col (2) = z;
    pose.translation() = centre;
    poses.push_back (pose);
  }
  return poses;
}

bool
writeOrganizedFrameViews (const pcl::PointCloud<pcl::PointXYZRGBL>& frame,
                          const std::vector<Eigen::Isometry3d>& views,
                          const std::string& dir,
                          FrameViewsInfo* info,
                          std::string* error)
{
  if (frame.height <= 1 || frame.width * frame.height != frame.size())
    return fail (error,
                 "the frame is not organized (height " + std::to_string (frame.height) +
                     ")");
  const ViewpointResolution r = resolveOrganizedViewpoint (frame);
  if (!r.found)
    return fail (error,
                 "no pinhole camera explains the frame's grid" +
                     (r.message.empty() ? std::string() : ": " + r.message));
  pcl::PointCloud<pcl::PointXYZRGBL> placed = frame, cam;
  placed.sensor_origin_ = r.origin;
  placed.sensor_orientation_ = r.orientation;
  toCameraFrame (placed, cam);
  PinholeIntrinsics K;
  K.fx = r.used.fx;
  K.fy = r.used.fy;
  K.cx = r.used.cx;
  K.cy = r.used.cy;
  std::error_code ec;
  std::filesystem::create_directories (dir, ec);
  if (ec || !std::filesystem::is_directory (dir))
    return fail (error, dir + ": cannot create the folder");
  if (!writeSyntheticIntrinsics (
          (std::filesystem::path (dir) / "camera-intrinsics.txt").string(), K, error))
    return false;
  const int width = static_cast<int> (frame.width),
            height = static_cast<int> (frame.height);
  double coverage = 0.0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Eigen::Isometry3f view = views[i].cast<float>();
    cam.sensor_origin_ = Eigen::Vector4f (0, 0, 0, 1);
    cam.sensor_origin_.head<3>() = view.translation();
    cam.sensor_orientation_ = Eigen::Quaternionf (view.linear());
    pcl::PointCloud<pcl::PointXYZRGBL> organized;
    std::string why;
    if (reprojectToOrganized (cam, K, width, height, organized, &why) < 0)
      return fail (error, "view " + std::to_string (i) + ": " + why);
    const Eigen::Isometry3f world_to_view = view.inverse();
    SyntheticFrame f;
    f.bgr = cv::Mat (height, width, CV_8UC3, cv::Scalar::all (0));
    f.depth = cv::Mat (height, width, CV_32F, cv::Scalar (0.0f));
    f.labels = cv::Mat (height, width, CV_32S, cv::Scalar (0));
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        const auto& p = organized.at (u, v);
        if (!pcl::isXYZFinite (p))
          continue;
        f.depth.at<float> (v, u) = (world_to_view * p.getVector3fMap()).z();
        f.bgr.at<cv::Vec3b> (v, u) = cv::Vec3b (p.b, p.g, p.r);
        f.labels.at<std::int32_t> (v, u) =
            static_cast<std::int32_t> (mosdObjectLabel (p.label));
      }
    fillCracks (f); // twice: cracks of two pixels where the surface stretches most
    fillCracks (f);
    coverage += static_cast<double> (cv::countNonZero (f.depth > 0.0f)) /
                static_cast<double> (f.depth.total());
    f.camera_to_world = views[i];
    f.K = K;
    if (!writeSevenScenesFrame (dir, i, f, error))
      return false;
  }
  if (info) {
    info->K = K;
    info->frames = views.size();
    info->mean_coverage =
        views.empty() ? 0.0 : coverage / static_cast<double> (views.size());
    info->cloud = cam;
    info->cloud.sensor_origin_ = Eigen::Vector4f (0, 0, 0, 1);
    info->cloud.sensor_orientation_ = Eigen::Quaternionf::Identity();
  }
  return true;
}
} // namespace live_cluster
} // namespace pcl
