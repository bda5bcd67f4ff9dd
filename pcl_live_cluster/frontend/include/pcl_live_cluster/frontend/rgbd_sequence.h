/*
 * pcl_live_cluster - readers for posed RGB-D image sequences (the input of the
 * front end that produces the keyframes of Angeli & Davison, BMVC 2010).
 *
 * Two on-disk layouts are supported:
 *
 *  - Microsoft 7-Scenes: frame-XXXXXX.color.png or .color.jpg (8-bit RGB),
 * frame-XXXXXX.depth.png (16-bit millimetres, 0 and 65535 = invalid),
 * frame-XXXXXX.pose.txt (4x4 camera-to-world, row-major, metres; none at all
 * for a sequence without poses) and camera-intrinsics.txt (3x3 K) in one
 * folder. Frames are taken in the order of their
 * numbers, which need not start at 0 nor be contiguous. Timestamps are frame number /
 * 30 s (the Kinect's rate).
 *
 *  - TUM RGB-D benchmark: rgb.txt, depth.txt ("t path" lines) and
 *    groundtruth.txt ("t tx ty tz qx qy qz qw" lines; absent for a sequence
 *    without poses); '#' lines are comments;
 *    depth PNGs are 16-bit with 5000 units per metre, 0 = invalid. Colour and
 *    depth are associated one-to-one by nearest timestamp (greedy, smallest
 *    difference first, as TUM's associate.py), then each pair gets the pose
 *    with the nearest timestamp; pairs without a partner within
 *    max_time_difference (default 0.02 s) are dropped. The frame timestamp is
 *    the colour image's. Intrinsics: camera-intrinsics.txt (3x3 K) or
 *    calibration.txt ("fx fy cx cy [distortion...]") in the folder if present,
 *    otherwise the published defaults chosen from the folder name
 *    (freiburg1 / fr1: 517.3 516.5 318.6 255.3; freiburg2 / fr2: 520.9 521.0
 *    325.1 249.7; freiburg3 / fr3: 535.4 539.2 320.1 247.6), otherwise TUM's
 *    "ROS default" 525 525 319.5 239.5. Lens distortion is ignored.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/types.h>

#include <Eigen/Geometry>

#include <opencv2/core.hpp>

#include <pcl_live_cluster/keyframe/pinhole_intrinsics.h>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief One posed RGB-D frame. */
struct RgbdFrame {
  /** 8-bit, 3-channel colour image, OpenCV's BGR channel order. */
  cv::Mat bgr;
  /** CV_32F depth in metres, same size as bgr; 0 = invalid. */
  cv::Mat depth_m;
  /** Camera-to-world transform (camera frame: X right, Y down, Z forward). */
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
  /** True when camera_to_world was read from the sequence's files; false for
   * a sequence without poses (camera_to_world is then identity until
   * RgbdOdometry sets it). */
  bool has_pose = false;
  /** Intrinsics of the colour image (depth is assumed registered to it). */
  PinholeIntrinsics K;
  /** Seconds. */
  double timestamp = 0.0;
  /** Human-readable frame name, e.g. "frame-000150" or the colour timestamp. */
  std::string name;
};

/** \brief Reads a 4x4 row-major camera-to-world matrix (16 numbers; 7-Scenes
 * pose.txt). Fails with a message naming \a path on a missing file, fewer
 * than 16 numbers, non-finite values, a last row other than 0 0 0 1, or a
 * rotation block that is not a rotation (|R^T R - I| > 1e-3 or det < 0).
 * The rotation is re-orthonormalised (SVD) on success. */
bool
readPoseMatrixFile (const std::string& path,
                    Eigen::Isometry3d& camera_to_world,
                    std::string* error = nullptr);

/** \brief Checks a 4x4 matrix is a rigid transform (tolerance on R^T R - I)
 * and returns the nearest exact one. \return false with a message otherwise. */
bool
toRigidTransform (const Eigen::Matrix4d& m,
                  Eigen::Isometry3d& rigid,
                  std::string* error = nullptr,
                  double tolerance = 1e-3);

/** \brief Reads intrinsics: either a 3x3 K (9 numbers "fx 0 cx 0 fy cy 0 0 1",
 * 7-Scenes camera-intrinsics.txt) or "fx fy cx cy" possibly followed by up to
 * 5 distortion coefficients, which are ignored (TUM calibration lines). */
bool
readIntrinsicsFile (const std::string& path,
                    PinholeIntrinsics& K,
                    std::string* error = nullptr);

/** \brief Writes K as a 3x3 matrix in the 7-Scenes camera-intrinsics.txt format. */
bool
writeIntrinsicsFile (const std::string& path,
                     const PinholeIntrinsics& K,
                     std::string* error = nullptr);

/** \brief The default TUM intrinsics for a sequence folder name (see file comment). */
PinholeIntrinsics
tumDefaultIntrinsics (const std::string& folder_name);

/** \brief Back-projects a depth image into an organized cloud, width x height
 * points in the world frame: pixel (u, v) with depth z (metres) in
 * [\a min_depth, \a max_depth] becomes camera_to_world * (z (u - cx) / fx,
 * z (v - cy) / fy, z), other pixels NaN; rgb from \a bgr (CV_8UC3), label
 * 0; the viewpoint is the camera pose. The caller checks the images (CV_32F
 * \a depth_m of \a bgr's size) and K. What rgbdFrameToCloud and
 * syntheticFrameToCloud share. */
void
depthImageToOrganizedCloud (const cv::Mat& bgr,
                            const cv::Mat& depth_m,
                            const PinholeIntrinsics& K,
                            const Eigen::Isometry3d& camera_to_world,
                            float min_depth,
                            float max_depth,
                            pcl::PointCloud<pcl::PointXYZRGBL>& cloud);

/** \brief The organized cloud of an RGB-D frame, for dense keyframe stages
 * (DepthEdgeTerm, LccpKeyframeSegmenter): width x height points in the WORLD
 * frame (each pixel back-projected with its depth, then camera_to_world), NaN
 * where the depth is 0 or outside [\a min_depth, \a max_depth]; rgb from the
 * colour image, label 0; sensor_origin_ / sensor_orientation_ = the camera
 * pose (camera-to-world), the viewpoint convention of keyframe clouds.
 * \return false (with a message) when the images are empty, of the wrong
 * type, of different sizes, or K is invalid. */
bool
rgbdFrameToCloud (const RgbdFrame& frame,
                  pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                  float min_depth = 0.1f,
                  float max_depth = 10.0f,
                  std::string* error = nullptr);

/** \brief Puts sparse \a features (e.g. a FeatureTracker keyframe: world
 * points, colour, label = id) into the organized \a cloud of the same frame
 * at their \a pixels, overwriting the point there, so that the organized
 * keyframe keeps exactly the tracker's feature positions. \a indices gets the
 * cloud index of each feature, in order. A pixel already taken by an earlier
 * feature moves the later one to the nearest free pixel within 2 px.
 * \return false (with a message) on a size mismatch, an unorganized cloud, a
 * pixel outside the image or no free pixel. */
bool
placeFeaturesInOrganizedCloud (const pcl::PointCloud<pcl::PointXYZRGBL>& features,
                               const std::vector<cv::Point2f>& pixels,
                               pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                               pcl::Indices& indices,
                               std::string* error = nullptr);

/** \brief A posed RGB-D sequence on disk; frames are read on demand. */
class RgbdSequence {
public:
  enum class Layout { SevenScenes, Tum };

  virtual ~RgbdSequence() = default;

  /** \brief Opens \a dir, detecting the layout: rgb.txt + depth.txt means TUM,
   * frame-*.color.png or .color.jpg means 7-Scenes. \return nullptr with a message
   * (also printed with PCL_ERROR) when the folder is missing, of neither layout, or its
   * index/intrinsics files are missing or malformed. */
  static std::unique_ptr<RgbdSequence>
  open (const std::string& dir, std::string* error = nullptr);

  /** \brief Number of frames (for TUM: associated colour/depth/pose triples). */
  virtual std::size_t
  size () const = 0;

  /** \brief Reads frame \a i. \return false with a message naming the file
   * and the problem (missing, unreadable, wrong type or size, bad pose). */
  virtual bool
  read (std::size_t i, RgbdFrame& frame, std::string* error = nullptr) const = 0;

  virtual Layout
  layout () const = 0;

  /** \brief False when the folder has no poses at all (7-Scenes: no
   * frame-*.pose.txt; TUM: no groundtruth.txt): its frames come with has_pose
   * = false. A 7-Scenes folder with some poses needs one for every frame. */
  bool
  hasPoses () const
  {
    return has_poses_;
  }

  /** \brief Intrinsics used for every frame. */
  const PinholeIntrinsics&
  intrinsics () const
  {
    return K_;
  }

  const std::string&
  directory () const
  {
    return dir_;
  }

protected:
  std::string dir_;
  PinholeIntrinsics K_;
  bool has_poses_ = true;
};

/** \brief 7-Scenes layout (see file comment). */
class SevenScenesSequence : public RgbdSequence {
public:
  static std::unique_ptr<SevenScenesSequence>
  open (const std::string& dir, std::string* error = nullptr);

  std::size_t
  size () const override
  {
    return frames_.size();
  }
  bool
  read (std::size_t i, RgbdFrame& frame, std::string* error = nullptr) const override;
  Layout
  layout () const override
  {
    return Layout::SevenScenes;
  }

  /** Depth PNG units per metre (1000). */
  static constexpr double depth_scale = 1000.0;

private:
  /** Frame stem, its number, and the colour file's extension (".color.png" or
   * ".color.jpg"). */
  struct Entry {
    std::string stem;
    long number;
    std::string color_suffix;
  };
  std::vector<Entry> frames_;
};

/** \brief TUM RGB-D layout (see file comment). */
class TumSequence : public RgbdSequence {
public:
  struct Options {
    /** Maximum |t_rgb - t_depth| and |t_rgb - t_pose| for an association, s. */
    double max_time_difference = 0.02;
    /** When valid, overrides the calibration file / defaults. */
    PinholeIntrinsics K;
  };

  static std::unique_ptr<TumSequence>
  open (const std::string& dir, std::string* error = nullptr);
  static std::unique_ptr<TumSequence>
  open (const std::string& dir, const Options& options, std::string* error = nullptr);

  std::size_t
  size () const override
  {
    return frames_.size();
  }
  bool
  read (std::size_t i, RgbdFrame& frame, std::string* error = nullptr) const override;
  Layout
  layout () const override
  {
    return Layout::Tum;
  }

  /** Depth PNG units per metre (5000). */
  static constexpr double depth_scale = 5000.0;

  /** Timestamps of the associated frame \a i: colour, depth, pose. */
  struct Association {
    double t_rgb, t_depth, t_pose;
    std::string rgb, depth;
    Eigen::Isometry3d pose;
  };
  const Association&
  association (std::size_t i) const
  {
    return frames_[i];
  }

private:
  std::vector<Association> frames_;
};
} // namespace live_cluster
} // namespace pcl
