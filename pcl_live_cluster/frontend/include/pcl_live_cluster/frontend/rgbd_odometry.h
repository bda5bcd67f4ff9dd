/*
 * pcl_live_cluster - camera poses for RGB-D input that has none: frame-to-
 * keyframe RGB-D odometry on OpenCV contrib's rgbd module, so that the front
 * end of Angeli & Davison, BMVC 2010 (sec. 3: keyframes with known camera
 * poses) runs on a camera or a recording without ground-truth poses.
 */
#pragma once

#include <Eigen/Geometry>

#include <opencv2/core.hpp>

#include <pcl_live_cluster/keyframe/pinhole_intrinsics.h>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Parameters of RgbdOdometry (not in the paper, which takes its poses
 * from a SLAM system). One set for every sequence; the defaults and the
 * measurements behind them are in docs/experiments.md ("RGB-D without poses"). */
struct RgbdOdometryParameters {
  /** The cv::rgbd estimator: geometric only (FastIcp, KinectFusion's
   * point-to-plane ICP, default; Icp), photometric + geometric (RgbdIcp),
   * photometric only (Rgbd). The photometric terms need colour registered to
   * depth, which 7-Scenes does not have. */
  enum class Method { RgbdIcp, Icp, FastIcp, Rgbd };
  Method method = Method::FastIcp;
  /** Image scale of the estimate (0.25: 160 x 120 for VGA input; each pixel
   * the nearest valid depth of its block). */
  double scale = 0.25;
  /** Depth range used, metres. */
  float min_depth = 0.3f;
  float max_depth = 8.0f;
  /** Largest depth difference of a correspondence, metres (OpenCV: 0.07). */
  float max_depth_diff = 0.07f;
  /** Share of the points the geometric term of Icp / RgbdIcp samples
   * (OpenCV: 0.07). */
  double max_points_part = 0.07;
  /** FastIcp: the bilateral filter's kernel, pixels (odd; 1: none; OpenCV:
   * 7, for full resolution). */
  int smoothing_kernel = 1;
  /** A new odometry keyframe (the reference of the following frames) when the
   * camera is this far from the current one (metres, degrees) or fewer than
   * \a keyframe_overlap of its points still align with it: frame-to-keyframe
   * odometry drifts less than frame-to-frame. These are not the clustering's
   * keyframes (FeatureTrackerParameters). */
  double keyframe_translation = 0.3;
  double keyframe_rotation_deg = 20.0;
  double keyframe_overlap = 0.5;
  /** The check of an estimate. Refused when OpenCV does not converge or its
   * transform from the reference exceeds \a max_translation / \a
   * max_rotation_deg; when the camera would have moved more than \a
   * max_frame_translation / \a max_frame_rotation_deg per frame since the last
   * pose (a held camera at 30 Hz: 3 m/s, 300 deg/s); or when fewer than \a
   * min_inlier_fraction of the frame's points land within \a inlier_distance
   * (metres) of the reference's surface. */
  double max_translation = 0.5;
  double max_rotation_deg = 45.0;
  double max_frame_translation = 0.1;
  double max_frame_rotation_deg = 10.0;
  double inlier_distance = 0.03;
  double min_inlier_fraction = 0.5;
  /** Odometry keyframes kept for re-anchoring after a refusal (tried nearest
   * to the last pose first, after the previous frame). */
  std::size_t anchors = 16;
};

/** \brief Frame-to-keyframe RGB-D odometry.
 *
 * Each frame's pose is estimated against the current odometry keyframe
 * (cv::rgbd, initialised at the last pose; FastIcp, whose OpenCV
 * implementation ignores the initial transform, at the keyframe's), checked (see
 * RgbdOdometryParameters), and the keyframe replaced when the camera has
 * moved far enough from it. An estimate the check refuses is retried against
 * the previous frame and then the earlier keyframes nearest to the last pose
 * (re-anchoring); when all refuse, the frame gets no pose: track () returns
 * false and says why, and the caller skips the frame. Poses are never made
 * up. The first frame is the origin (setInitialPose ()). */
class RgbdOdometry {
public:
  explicit RgbdOdometry (
      const RgbdOdometryParameters& params = RgbdOdometryParameters());
  ~RgbdOdometry();
  RgbdOdometry (const RgbdOdometry&) = delete;
  RgbdOdometry&
  operator= (const RgbdOdometry&) = delete;

  void
  setParameters (const RgbdOdometryParameters& params);
  const RgbdOdometryParameters&
  getParameters () const
  {
    return params_;
  }

  /** \brief Pose of the first frame (default identity). */
  void
  setInitialPose (const Eigen::Isometry3d& camera_to_world)
  {
    initial_pose_ = camera_to_world;
  }

  /** \brief Estimates the camera-to-world pose of the next frame: \a bgr
   * (CV_8UC3) and \a depth_m (CV_32F metres, 0 = invalid) of the same size, \a
   * K the intrinsics of that size. \return false (\a camera_to_world
   * unchanged, \a why says the reason) when the frame is unusable or every
   * estimate was refused. */
  bool
  track (const cv::Mat& bgr,
         const cv::Mat& depth_m,
         const PinholeIntrinsics& K,
         Eigen::Isometry3d& camera_to_world,
         std::string* why = nullptr);

  /** \brief Frames given to track (), frames refused, frames whose pose came
   * from another reference than the current keyframe (re-anchored), and
   * odometry keyframes made. */
  std::size_t
  framesTracked () const
  {
    return frames_;
  }
  std::size_t
  framesRefused () const
  {
    return refused_;
  }
  std::size_t
  framesReanchored () const
  {
    return reanchored_;
  }
  std::size_t
  keyframes () const
  {
    return keyframes_;
  }
  /** \brief Fraction of the last accepted frame's points that align with its
   * reference (the check's inlier fraction). */
  double
  lastInlierFraction () const
  {
    return last_inliers_;
  }

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RgbdOdometryParameters params_;
  Eigen::Isometry3d initial_pose_ = Eigen::Isometry3d::Identity();
  std::size_t frames_ = 0, refused_ = 0, reanchored_ = 0, keyframes_ = 0;
  double last_inliers_ = 0.0;
};

/** \brief Absolute trajectory error (Sturm et al., TUM RGB-D benchmark): RMSE
 * of the camera positions \a estimated after the rigid transform (Umeyama, no
 * scale) that best aligns them to \a truth, metres; the largest error in \a
 * max_error. NaN with fewer than 3 pairs or differing sizes. */
double
absoluteTrajectoryError (const std::vector<Eigen::Isometry3d>& estimated,
                         const std::vector<Eigen::Isometry3d>& truth,
                         double* max_error = nullptr);
} // namespace live_cluster
} // namespace pcl
