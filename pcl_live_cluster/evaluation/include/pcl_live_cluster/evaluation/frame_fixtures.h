/*
 * pcl_live_cluster - rewrites an organized RGB-D frame as the clouds PCL
 * users have: another viewpoint convention, walls and a floor 2-4 m behind a
 * frame cropped to its table, stereo-like depth noise, no colour, no grid.
 * The fixtures of the whole-frame tests and experiments (README, "Kinds of
 * input"); pcl_live_cluster_synthetic rewrite runs them on a file.
 */
#pragma once

#include <pcl/common/point_tests.h>
#include <pcl/point_cloud.h>

#include <Eigen/Geometry>

#include <pcl_live_cluster/frontend/whole_frame.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief How the points and the VIEWPOINT of a rewritten frame are written. */
enum class FixtureConvention {
  Keep,           ///< as read
  Identity,       ///< camera frame (z forward, y down), VIEWPOINT identity
  ViewpointX180,  ///< camera-frame points with VIEWPOINT 0 0 0 0 1 0 0 (PCL viewer /
                  ///< OpenNI-era files)
  NegativeZ,      ///< points turned 180 deg about x (y up, at negative z), VIEWPOINT
                  ///< identity
  NegativeZMirror ///< points turned 180 deg about y (x mirrored, at negative z),
                  ///< VIEWPOINT identity
};

/** \brief What rewriteFrame does; everything off by default. */
struct FrameFixtureOptions {
  FixtureConvention convention = FixtureConvention::Keep;
  /** Fill the large regions without depth (a frame cropped to its table)
   * with a back wall at this distance (m, camera frame z; 0: off), a left
   * wall at x = -wall_distance / 2 and a floor 0.9 m below the camera, each
   * textured (a poster, a door, floor boards) and labelled 100, 110, 120
   * (mOSD objects 10, 11, 12). Holes of less than 1 % of the image (sensor
   * shadows) stay holes. */
  float wall_distance = 0.0f;
  /** Stereo-like depth noise: sigma_z = stereo_noise x z^2 (m; 0.004 is a
   * 12 cm baseline at 525 px with a quarter-pixel disparity error),
   * correlated over about 5 x 5 pixels, each point moved along its ray. */
  float stereo_noise = 0.0f;
  /** Colour set to black on every point (the caller writes FIELDS x y z for
   * "no rgb field"). */
  bool black = false;
  /** Non-finite points removed, height 1 (an unorganized, dense cloud). */
  bool unorganize = false;
  unsigned seed = 1;
};

/** \brief Rewrites the organized \a in (any viewpoint that
 * resolveOrganizedViewpoint accepts) by \a options into \a out.
 * \return false, with \a why, when \a in is not an organized pinhole frame. */
template <typename PointT>
bool
rewriteFrame (const pcl::PointCloud<PointT>& in,
              const FrameFixtureOptions& options,
              pcl::PointCloud<PointT>& out,
              std::string* why = nullptr)
{
  const auto fail = [why] (const std::string& text) {
    if (why)
      *why = text;
    return false;
  };
  if (in.height <= 1 || in.width * in.height != in.size())
    return fail ("not an organized cloud");
  pcl::PointCloud<PointT> resolved = in;
  const ViewpointResolution viewpoint = resolveOrganizedViewpoint (in);
  if (!viewpoint.found)
    return fail ("no camera convention explains the grid: " + viewpoint.message);
  resolved.sensor_origin_ = viewpoint.origin;
  resolved.sensor_orientation_ = viewpoint.orientation;
  pcl::PointCloud<PointT> cam;
  toCameraFrame (resolved, cam);
  const ViewpointFit K =
      fitOrganizedViewpoint (cam, cam.sensor_origin_, cam.sensor_orientation_);
  const int width = static_cast<int> (cam.width),
            height = static_cast<int> (cam.height);
  std::mt19937 rng (options.seed);

  if (options.wall_distance > 0.0f) {
    // Regions without depth of at least 1 % of the image: the crop.
    std::vector<int> component (cam.size(), -1);
    std::vector<char> fill (cam.size(), 0);
    std::vector<std::size_t> stack, members;
    int next = 0;
    for (std::size_t s = 0; s < cam.size(); ++s) {
      if (pcl::isXYZFinite (cam[s]) || component[s] >= 0)
        continue;
      members.clear();
      stack.assign (1, s);
      component[s] = next;
      while (!stack.empty()) {
        const std::size_t i = stack.back();
        stack.pop_back();
        members.push_back (i);
        const int u = static_cast<int> (i % width), v = static_cast<int> (i / width);
        const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
        for (int k = 0; k < 4; ++k) {
          const int x = u + du[k], y = v + dv[k];
          if (x < 0 || y < 0 || x >= width || y >= height)
            continue;
          const std::size_t j = static_cast<std::size_t> (y) * width + x;
          if (component[j] < 0 && !pcl::isXYZFinite (cam[j])) {
            component[j] = next;
            stack.push_back (j);
          }
        }
      }
      if (members.size() * 100 >= cam.size())
        for (const auto i : members)
          fill[i] = 1;
      ++next;
    }
    const float W = options.wall_distance, left = -0.5f * W, floor_y = 0.9f;
    std::uniform_int_distribution<int> grain (-6, 6);
    for (std::size_t i = 0; i < cam.size(); ++i) {
      if (!fill[i])
        continue;
      const double u = static_cast<double> (i % width),
                   v = static_cast<double> (i / width);
      const Eigen::Vector3d d ((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      // Nearest of back wall (z = W), left wall (x = left), floor (y = floor_y).
      double t = W;
      int surface = 0;
      if (d.x() < 0.0 && left / d.x() < t) {
        t = left / d.x();
        surface = 1;
      }
      if (d.y() > 0.0 && floor_y / d.y() < t) {
        t = floor_y / d.y();
        surface = 2;
      }
      const Eigen::Vector3d p = t * d;
      int r = 205, g = 195, b = 175; // painted wall
      if (surface == 0) {
        // A poster and a door on the back wall.
        if (p.x() > -0.2 && p.x() < 0.5 && p.y() > -0.9 && p.y() < -0.2) {
          const bool cell = (static_cast<int> (std::floor (p.x() * 10)) +
                             static_cast<int> (std::floor (p.y() * 10))) %
                            2;
          r = cell ? 40 : 180, g = cell ? 60 : 40, b = cell ? 150 : 40;
        }
        else if (p.x() > 0.9 && p.x() < 1.7 && p.y() > -1.2)
          r = 120, g = 80, b = 50;
      }
      else if (surface == 1)
        r = 180, g = 190, b = 200;
      else {
        const bool board = static_cast<int> (std::floor (p.x() / 0.15)) % 2 != 0;
        r = board ? 150 : 120, g = board ? 105 : 85, b = board ? 60 : 45;
      }
      // Low-frequency shading and sensor grain.
      const double shade = 0.85 + 0.15 * std::cos (0.7 * p.x() + 0.4 * p.y());
      PointT& q = cam[i];
      q.x = static_cast<float> (p.x());
      q.y = static_cast<float> (p.y());
      q.z = static_cast<float> (p.z());
      const auto clamp = [] (double c) {
        return static_cast<std::uint8_t> (std::min (255.0, std::max (0.0, c)));
      };
      q.r = clamp (r * shade + grain (rng));
      q.g = clamp (g * shade + grain (rng));
      q.b = clamp (b * shade + grain (rng));
      q.label = static_cast<std::uint32_t> (100 + 10 * surface);
    }
  }

  if (options.stereo_noise > 0.0f) {
    // White noise, box-blurred twice over 5 x 5 (about a 5 px correlation),
    // rescaled to unit variance.
    std::normal_distribution<float> normal (0.0f, 1.0f);
    std::vector<float> n (cam.size()), tmp (cam.size());
    for (auto& x : n)
      x = normal (rng);
    for (int pass = 0; pass < 2; ++pass) {
      for (int v = 0; v < height; ++v)
        for (int u = 0; u < width; ++u) {
          float s = 0.0f;
          for (int k = -2; k <= 2; ++k)
            s += n[static_cast<std::size_t> (v) * width +
                   std::min (width - 1, std::max (0, u + k))];
          tmp[static_cast<std::size_t> (v) * width + u] = s / 5.0f;
        }
      for (int v = 0; v < height; ++v)
        for (int u = 0; u < width; ++u) {
          float s = 0.0f;
          for (int k = -2; k <= 2; ++k)
            s += tmp[static_cast<std::size_t> (
                         std::min (height - 1, std::max (0, v + k))) *
                         width +
                     u];
          n[static_cast<std::size_t> (v) * width + u] = s / 5.0f;
        }
    }
    double var = 0.0;
    for (const auto x : n)
      var += static_cast<double> (x) * x;
    const float scale =
        static_cast<float> (1.0 / std::sqrt (var / static_cast<double> (n.size())));
    for (std::size_t i = 0; i < cam.size(); ++i) {
      PointT& p = cam[i];
      if (!pcl::isXYZFinite (p) || !(p.z > 0.0f))
        continue;
      const float z = p.z, dz = options.stereo_noise * z * z * n[i] * scale;
      p.getVector3fMap() *= (z + dz) / z;
    }
  }

  if (options.black)
    for (auto& p : cam)
      p.r = p.g = p.b = 0;

  const Eigen::Quaternionf x180 (0, 1, 0, 0), y180 (0, 0, 1, 0);
  FixtureConvention convention = options.convention;
  if (convention == FixtureConvention::Keep) {
    // Back to the coordinates and viewpoint as read.
    const Eigen::Matrix3f R = resolved.sensor_orientation_.toRotationMatrix();
    const Eigen::Vector3f t = resolved.sensor_origin_.template head<3>();
    for (auto& p : cam)
      if (pcl::isXYZFinite (p))
        p.getVector3fMap() = R * p.getVector3fMap() + t;
    cam.sensor_origin_ = in.sensor_origin_;
    cam.sensor_orientation_ = in.sensor_orientation_;
  }
  else if (convention == FixtureConvention::ViewpointX180)
    cam.sensor_orientation_ = x180;
  else if (convention == FixtureConvention::NegativeZ ||
           convention == FixtureConvention::NegativeZMirror) {
    const Eigen::Matrix3f R =
        (convention == FixtureConvention::NegativeZ ? x180 : y180).toRotationMatrix();
    for (auto& p : cam)
      if (pcl::isXYZFinite (p))
        p.getVector3fMap() = R * p.getVector3fMap();
  }
  if (options.unorganize) {
    pcl::PointCloud<PointT> dense;
    dense.header = cam.header;
    dense.sensor_origin_ = cam.sensor_origin_;
    dense.sensor_orientation_ = cam.sensor_orientation_;
    for (const auto& p : cam)
      if (pcl::isXYZFinite (p))
        dense.push_back (p);
    dense.is_dense = true;
    cam.swap (dense);
  }
  out.swap (cam);
  return true;
}
} // namespace live_cluster
} // namespace pcl
