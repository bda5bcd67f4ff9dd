/*
 * pcl_live_cluster - RGB-D front end: detects point features, tracks them with
 * persistent ids through a posed RGB-D sequence, and emits keyframes (the
 * input of the keyframe clustering of Angeli & Davison, "Live Feature
 * Clustering in Video Using Appearance and 3D Geometry", BMVC 2010, section 2:
 * "features from each single keyframe", "around 300", with 3D positions and a
 * camera pose). The paper takes these from monocular SLAM (PTAM-like); here
 * the pose comes with the sequence and the depth from the RGB-D sensor.
 *
 * Per frame:
 *  1. grey image + LK pyramid (built once, reused for forward and backward flow);
 *  2. pyramidal Lucas-Kanade from the previous frame, forward-backward check;
 *  3. geometric checks against the pose: the feature's world point from its
 *     FIRST observation (depth there; Parameters::reference selects another
 *     anchor) is projected with the new pose; a track is dropped when its
 *     tracked pixel is further than max_reprojection_error +
 *     max_reprojection_error_ratio x (predicted image motion since the
 *     anchor) from that prediction, or when the world point back-projected
 *     with this frame's depth is further than max_relative_3d_error x depth
 *     from the anchor's; also when its patch leaves the image or it has had
 *     no valid depth for more than max_frames_without_depth frames. The
 * motion-proportional part tolerates calibration errors that grow with the motion: on
 * the 7-Scenes kitchen frames (colour and depth unregistered, one K for both) a fixed
 * 5-8 px bound ends most tracks within 2 keyframes;
 *  4. keyframe when the camera moved more than keyframe_translation (m) or
 *     keyframe_rotation_deg since the last keyframe (the first frame is one);
 *  5. refill: at every keyframe, and at any frame where fewer than
 *     refill_ratio x max_features tracks remain, new features are detected
 *     (cv::goodFeaturesToTrack) up to max_features, only where the depth
 *     window has enough valid depths without a depth edge, the patch fits in
 *     the image and no track lies within min_distance.
 *
 * Missing depth (0, NaN or outside [min_depth, max_depth]) is never read as a
 * value: a feature's depth is the median of the valid depths of its window
 * (at least min_valid_depths of them), the depth-edge test at detection looks
 * at the valid ones only, and a frame without depth keeps no feature and says
 * why (FrameStatistics::shortfallReason).
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <opencv2/core.hpp>

#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <pcl_live_cluster/keyframe/pinhole_intrinsics.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Parameters of FeatureTracker (nanoflann-style struct). */
struct FeatureTrackerParameters {
  // --- detection (cv::goodFeaturesToTrack)
  /** Maximum number of live features (paper: "around 300" per keyframe). */
  int max_features = 300;
  /** Minimum corner quality relative to the best corner of the image. */
  double quality_level = 0.01;
  /** Minimum distance between features, px (also to existing tracks). */
  double min_distance = 7.0;
  /** Structure-tensor window of the corner detector, px. */
  int block_size = 3;
  /** Refine detections with cv::cornerSubPix (5x5 window). */
  bool subpixel = true;
  /** Features must keep a patch_size x patch_size patch inside the image
   * (the appearance descriptor's 15x15 patch). */
  int patch_size = 15;
  /** Detect new features when fewer than refill_ratio x max_features remain
   * (besides at every keyframe). */
  double refill_ratio = 0.6;

  // --- depth
  /** Depth below this is treated as invalid (default 0.1, metres). */
  float min_depth = 0.1f;
  /** Depth above this is treated as invalid (default 10, metres). */
  float max_depth = 10.0f;
  /** Side of the depth window, px (odd, <= 15). A feature's depth is the
   * median of the valid depths in it; the pixel itself need not have depth.
   * Real sensors give depth with holes: depth registered to the colour
   * camera by forward warping leaves about a third of the pixels valid,
   * in a grid of one-pixel rows and columns, so a fully valid window is rare. */
  int depth_window = 5;
  /** Valid depths a depth window needs (at least 1), one of them within one
   * pixel of the feature: with fewer, the feature has no depth. 3 of 25
   * keeps features on grid-hole depth (every 2nd row and column missing
   * leaves 4-9 of 25) and still refuses isolated samples; the 3x3 condition
   * bridges one-pixel holes but not the inside of wider ones (shadows
   * beside occluding edges, where the valid depth belongs to another surface). */
  int min_valid_depths = 3;
  /** At detection the spread (max - min) of the valid depths of the window
   * must stay below this fraction of the depth plus the sensor noise
   * allowance below (avoids corners on depth edges, whose back-projection is
   * unstable). <= 0 disables the test. */
  double max_detection_depth_step = 0.05;
  /** Depth noise allowance of the spread test: 3 sigma with sigma =
   * detection_depth_noise x z^2 (m; 0.0028 z^2 is a Kinect-class sensor's
   * axial noise, Khoshelham & Elberink 2012), so that noisy far depth (room
   * scale, 2-4 m) is not taken for an edge. */
  double detection_depth_noise = 0.0028;

  // --- tracking (cv::calcOpticalFlowPyrLK; not in the paper, whose tracks
  // come from the SLAM system)
  /** Side of the LK search window (default 21, pixels). */
  int lk_window = 21;
  /** Pyramid levels above the image (default 3). */
  int lk_levels = 3;
  /** Iterations per level (default 30). */
  int lk_max_iterations = 30;
  /** Convergence threshold of an iteration (default 0.01, pixels). */
  double lk_epsilon = 0.01;
  /** Forward-backward error limit (default 1, pixels). */
  double max_forward_backward_error = 1.0;
  /** Which observation anchors the geometric checks. */
  enum class Reference {
    /** The feature's first observation (the world point never moves). */
    FirstObservation,
    /** Its observation in the last keyframe it appeared in (first
     * observation until then): bounds the inconsistency between consecutive
     * keyframes instead of accumulating it over the whole track. */
    LastKeyframe,
    /** The previous frame (frame-to-frame consistency only). */
    PreviousFrame
  };
  /** Anchor of the geometric checks (default FirstObservation). */
  Reference reference = Reference::FirstObservation;
  /** Limit on |tracked pixel - projection of the reference world point|
   * (default 5, pixels). */
  double max_reprojection_error = 5.0;
  /** Adds this fraction of the predicted image motion since the reference
   * observation to max_reprojection_error (tolerates errors proportional to
   * the motion: slightly wrong focal length, unregistered colour/depth). */
  double max_reprojection_error_ratio = 0.15;
  /** Limit on |world point now - reference world point| as a fraction of
   * the depth now. */
  double max_relative_3d_error = 0.05;
  /** Consecutive frames a track may go without valid depth at its pixel
   * and still live (default 5; 0: dropped at once). Real sensors lose
   * depth for a few frames on dark, shiny or grazing surfaces and in the
   * holes of depth registered to colour; such a track keeps its id and its
   * last measured world point (what a keyframe then takes) while its pixel
   * still matches the projection of its reference world point. Dropping it
   * instead ended most tracks of the realsense-box sequence with a hole grid
   * (grid:2): 205 features in the global stage instead of 744. */
  int max_frames_without_depth = 5;

  // --- keyframes
  /** Translation since the last keyframe that triggers a keyframe, m. */
  double keyframe_translation = 0.05;
  /** Rotation since the last keyframe that triggers a keyframe, degrees. */
  double keyframe_rotation_deg = 5.0;
};

/** \brief Id of a feature born in frame \a frame (processFrame call, 0-based)
 * at pixel \a pixel of a \a width x \a height image: frame x width x height +
 * row x width + column, the pixel rounded. Two runs over one sequence give a
 * corner the same id whenever both detect it in the same frame, whatever
 * happened to other tracks before: with a running count, one track kept in
 * one run and dropped in the other (a pose a millimetre apart) renumbers every
 * later feature, and ids stop naming the same corners (docs/experiments.md,
 * "persistent clusters under millimetres of pose"). Ids are unique because
 * new corners are at least min_distance (>= 1 px) apart; they exceed 32 bits
 * after 2^32 / (width x height) frames (about 14000 at 640 x 480), so the
 * label field of a keyframe cloud (low 32 bits) is unique only below that:
 * TrackerKeyframe::ids and .features.txt hold the full id. */
inline std::uint64_t
featureIdAt (std::size_t frame, const cv::Point2f& pixel, int width, int height)
{
  const long x = std::lround (pixel.x), y = std::lround (pixel.y);
  return static_cast<std::uint64_t> (frame) * static_cast<std::uint64_t> (width) *
             static_cast<std::uint64_t> (height) +
         static_cast<std::uint64_t> (y) * static_cast<std::uint64_t> (width) +
         static_cast<std::uint64_t> (x);
}

/** \brief One live feature track. */
struct FeatureTrack {
  /** featureIdAt (first_frame, first pixel, image size). */
  std::uint64_t id = 0;
  /** Pixel in the current frame. */
  cv::Point2f pixel;
  /** Depth in the current frame, m. */
  float depth = 0.0f;
  /** World point back-projected at the first observation (reference of the
   * geometric checks). */
  Eigen::Vector3d world_first = Eigen::Vector3d::Zero();
  /** World point and pixel of the reference observation (Parameters::reference). */
  Eigen::Vector3d world_reference = Eigen::Vector3d::Zero();
  cv::Point2f pixel_reference;
  /** World point back-projected with the current frame's depth. */
  Eigen::Vector3d world = Eigen::Vector3d::Zero();
  /** Frame (processFrame call) of the first observation. */
  std::size_t first_frame = 0;
  /** Frames this track has been seen in (including the first). */
  std::size_t frames_tracked = 1;
  /** Keyframes this track has appeared in so far. */
  std::uint32_t keyframe_count = 0;
  /** Consecutive frames, up to this one, without valid depth at its pixel
   * (Parameters::max_frames_without_depth); 0 when this frame measured it. */
  std::uint32_t frames_without_depth = 0;
};

/** \brief What the front end hands to the clustering pipeline per keyframe. */
struct TrackerKeyframe {
  /** 0, 1, 2, ... over the tracker's lifetime. */
  std::size_t keyframe_index = 0;
  /** processFrame call that produced it (0-based). */
  std::size_t frame_index = 0;
  double timestamp = 0.0;
  /** Source frame name (RgbdFrame::name). */
  std::string name;
  /** Features in WORLD coordinates (back-projected with this frame's depth),
   * colour of the feature's pixel, label = feature id (low 32 bits);
   * sensor_origin_ = camera centre in world, sensor_orientation_ =
   * camera-to-world rotation. width = size, height = 1, dense. */
  pcl::PointCloud<pcl::PointXYZRGBL>::Ptr cloud;
  /** Full 64-bit ids, same order as the cloud. */
  std::vector<std::uint64_t> ids;
  /** Pixel of each feature in this keyframe's image. */
  std::vector<cv::Point2f> pixels;
  /** Number of keyframes each feature has appeared in so far, this one included. */
  std::vector<std::uint32_t> keyframe_counts;
  /** The keyframe image (8-bit BGR) and its intrinsics. */
  cv::Mat bgr;
  PinholeIntrinsics K;
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();

  std::size_t
  size () const
  {
    return ids.size();
  }
};

/** \brief Counters of the last processFrame call. */
struct FrameStatistics {
  std::size_t tracks_in = 0;   ///< tracks before this frame
  std::size_t lost_flow = 0;   ///< LK failed or forward-backward error too large
  std::size_t lost_border = 0; ///< patch left the image
  std::size_t lost_depth = 0;  ///< no valid depth at the tracked pixel
  std::size_t kept_without_depth =
      0; ///< no valid depth, kept (max_frames_without_depth), not in a keyframe
  std::size_t lost_reprojection = 0; ///< too far from the pose prediction
  std::size_t lost_3d = 0;           ///< back-projected point moved too much
  std::size_t detected = 0;          ///< new features
  std::size_t tracks_out = 0;        ///< tracks after this frame
  bool keyframe = false;
  /** Share of the pixels with depth in [min_depth, max_depth], 0..1. */
  double depth_valid_fraction = 0.0;
  /** Detection ran in this frame. */
  bool detection_ran = false;
  /** Features detection was asked for (max_features - live tracks). */
  std::size_t detection_wanted = 0;
  /** Corners the detector returned where the depth conditions hold; some may
   * still fail the patch border or the depth after sub-pixel refinement. */
  std::size_t detection_candidates = 0;
  /** The diagnostic pass below ran. */
  bool diagnosed = false;
  /** When detection found fewer features than wanted: corners the detector
   * finds without the depth conditions, and how many of them fail each
   * (a diagnostic pass, run only then, so that a keyframe with few features
   * can say why). */
  std::size_t corners = 0;
  std::size_t corners_no_depth =
      0; ///< fewer than min_valid_depths valid depths around them
  std::size_t corners_depth_step = 0;  ///< on a depth edge (spread test)
  std::size_t corners_near_tracks = 0; ///< within min_distance of a live track

  /** One line on why detection fell short, e.g. "0 of 1874 corners kept: 1874
   * without valid depth around them (depth 3 % valid)"; empty when it did not. */
  std::string
  shortfallReason () const;
};

/** \brief Detection, tracking, back-projection and keyframe selection. */
class FeatureTracker {
public:
  using Parameters = FeatureTrackerParameters;

  enum class FrameStatus { Invalid, Tracked, Keyframe };

  explicit FeatureTracker (const Parameters& params = Parameters());

  void
  setParameters (const Parameters& params)
  {
    params_ = params;
  }
  const Parameters&
  getParameters () const
  {
    return params_;
  }

  /** \brief Keyframe thresholds: translation (m) and rotation (degrees). */
  void
  setKeyframeMotion (double translation_m, double rotation_deg)
  {
    params_.keyframe_translation = translation_m;
    params_.keyframe_rotation_deg = rotation_deg;
  }
  void
  setMaxFeatures (int n)
  {
    params_.max_features = n;
  }

  /** \brief Forgets all tracks and keyframes; ids restart at 0. */
  void
  reset ();

  /** \brief Processes the next frame of the stream.
   * \param[out] keyframe filled when the frame becomes a keyframe (may be null).
   * \return Invalid (with a message, state unchanged) when the frame is
   *         unusable: empty or non-8-bit-BGR image, depth not CV_32F of the
   *         same size, invalid intrinsics, non-finite pose. */
  FrameStatus
  processFrame (const RgbdFrame& frame,
                TrackerKeyframe* keyframe = nullptr,
                std::string* error = nullptr);

  /** \brief Live tracks after the last frame. */
  const std::vector<FeatureTrack>&
  tracks () const
  {
    return tracks_;
  }
  /** \brief Counters of the last processFrame call. */
  const FrameStatistics&
  lastStatistics () const
  {
    return stats_;
  }
  /** \brief Frames processed (valid ones). */
  std::size_t
  frameCount () const
  {
    return frame_count_;
  }
  /** \brief Keyframes emitted. */
  std::size_t
  keyframeCount () const
  {
    return keyframe_count_;
  }
  /** \brief Number of features created (ids are featureIdAt, not a count). */
  std::uint64_t
  nextId () const
  {
    return next_id_;
  }
  /** \brief Keyframes feature \a id appeared in (also after its track ended). */
  std::uint32_t
  keyframeObservations (std::uint64_t id) const;

private:
  void
  detect (const cv::Mat& gray,
          const RgbdFrame& frame,
          const cv::Mat& valid_count,
          const cv::Mat& depth_min,
          const cv::Mat& depth_max,
          const cv::Mat& valid_near);
  /** Per pixel, from the mask \a valid of the depths in range: valid depths
   * in the depth window, their min and max (CV_32F), and whether the 3x3
   * neighbourhood has one (CV_8U). */
  void
  depthWindowStatistics (const cv::Mat& depth_m,
                         const cv::Mat& valid,
                         cv::Mat& valid_count,
                         cv::Mat& depth_min,
                         cv::Mat& depth_max,
                         cv::Mat& valid_near) const;
  float
  depthAt (const cv::Mat& depth_m, const cv::Point2f& p) const;
  bool
  insidePatchBorder (const cv::Point2f& p, int width, int height) const;

  Parameters params_;
  std::vector<FeatureTrack> tracks_;
  std::vector<cv::Mat> prev_pyramid_;
  cv::Size prev_size_;
  bool have_prev_ = false;
  bool have_keyframe_ = false;
  Eigen::Isometry3d last_keyframe_pose_ = Eigen::Isometry3d::Identity();
  std::size_t frame_count_ = 0;
  std::size_t keyframe_count_ = 0;
  std::uint64_t next_id_ = 0;
  std::unordered_map<std::uint64_t, std::uint32_t> keyframe_counts_;
  FrameStatistics stats_;
};

/** \brief Back-projects pixel (u, v) with depth z (m) into the camera frame. */
inline Eigen::Vector3d
backProjectPixel (const PinholeIntrinsics& K, double u, double v, double z)
{
  return Eigen::Vector3d ((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
}

/** \brief Projects a camera-frame point; \return false when z <= 0. */
inline bool
projectPoint (const PinholeIntrinsics& K,
              const Eigen::Vector3d& p,
              double& u,
              double& v)
{
  if (!(p.z() > 0.0))
    return false;
  u = K.fx * p.x() / p.z() + K.cx;
  v = K.fy * p.y() / p.z() + K.cy;
  return true;
}

/** \brief File stem of keyframe \a index: "keyframe-000042". */
std::string
keyframeStem (std::size_t index);

/** \brief Writes \a kf into \a dir as
 *  - <stem>.pcd: binary_compressed PointXYZRGBL cloud, VIEWPOINT = camera pose;
 *  - <stem>.png: the keyframe image (if any);
 *  - <stem>.intrinsics.txt: 3x3 K, same format as 7-Scenes camera-intrinsics.txt (if
 * valid);
 *  - <stem>.features.txt: "# id u v keyframe_count" then one line per feature
 *    (full 64-bit ids, in cloud order).
 * The folder is created if needed. An empty stem means keyframeStem
 * (kf.keyframe_index). */
bool
saveKeyframe (const TrackerKeyframe& kf,
              const std::string& dir,
              const std::string& stem = "",
              std::string* error = nullptr);

/** \brief Reads a keyframe written by saveKeyframe from its .pcd path; the
 * .png, .intrinsics.txt and .features.txt beside it are optional (missing:
 * empty image / invalid K / ids from the labels, pixels projected with K or
 * empty, counts 0). camera_to_world comes from the VIEWPOINT. */
bool
loadKeyframe (const std::string& pcd_path,
              TrackerKeyframe& kf,
              std::string* error = nullptr);
} // namespace live_cluster
} // namespace pcl
