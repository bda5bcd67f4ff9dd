/*
 * pcl_live_cluster - the RGB-D -> keyframe source: a posed RGB-D sequence read
 * frame by frame, its features tracked, and each keyframe handed over as the
 * Keyframe the clustering stages take (what pcl_live_cluster_sequence runs on
 * an RGB-D folder).
 */
#pragma once

#include <pcl/point_types.h>

#include <pcl_live_cluster/frontend/depth_degradation.h>
#include <pcl_live_cluster/frontend/feature_tracker.h>
#include <pcl_live_cluster/frontend/rgbd_frame_stream.h>
#include <pcl_live_cluster/frontend/rgbd_odometry.h>
#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <pcl_live_cluster/keyframe/keyframe.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Turns an RgbdSequence into keyframes: reads each frame, degrades
 * its depth (DepthDegradation, for experiments; none by default), runs the
 * FeatureTracker and yields every keyframe it selects.
 *
 * The keyframe's cloud is the tracker's features in world coordinates (label
 * = feature id, viewpoint = camera pose), with their 64-bit ids, the image
 * and its intrinsics. With \a organized, the cloud is instead the whole
 * organized RGB-D frame in world coordinates (viewpoint = pose) and the
 * indices are the features' points (written at their pixels), what the dense
 * and LCCP keyframe stages need; it lives only as long as the keyframe.
 * Frames the tracker refuses are skipped with a warning (pcl::console).
 *
 * Frames without a pose (RgbdFrame::has_pose false: a sequence without pose
 * files) get one from RgbdOdometry before tracking (setOdometry); a frame the
 * odometry refuses is skipped with a warning and counted, never given a
 * pose made up. */
class RgbdKeyframeSource {
public:
  using PointT = pcl::PointXYZRGBL;

  /** \brief When the front end estimates the poses. */
  enum class OdometryMode {
    /** For the frames without a pose (default). */
    Auto,
    /** For every frame; a pose read from the sequence is kept as ground
     * truth (trajectory ()). */
    On,
    /** Never: a frame without a pose is an error. */
    Off
  };

  /** \brief One frame the odometry or the sequence gave a pose: its name, the
   * pose tracked with, and the sequence's pose when it has one. */
  struct TrajectoryEntry {
    std::string frame;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    bool has_truth = false;
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  };

  /** \param[in] sequence the frames (opened, e.g. with RgbdSequence::open)
   * \param[in] params the front end's parameters
   * \param[in] keyframe_dir where each sparse feature keyframe is also
   *            written (saveKeyframe); empty: nowhere
   * \param[in] organized yield the organized RGB-D frame as the cloud
   * \param[in] degradation applied to each frame's depth before tracking */
  RgbdKeyframeSource (std::unique_ptr<RgbdSequence> sequence,
                      const FeatureTrackerParameters& params,
                      const std::string& keyframe_dir = "",
                      bool organized = false,
                      const DepthDegradation& degradation = DepthDegradation());

  /** \brief The same over any stream of frames (a replay, a live camera:
   * RgbdFrameStream); the other parameters as above. The frames of a stream
   * without poses (RgbdFrameStream::hasPoses false) get theirs as those of a
   * sequence without pose files: from the odometry (setOdometry) or from a
   * pose estimator of the caller's (setPoseEstimator). */
  RgbdKeyframeSource (std::unique_ptr<RgbdFrameStream> stream,
                      const FeatureTrackerParameters& params,
                      const std::string& keyframe_dir = "",
                      bool organized = false,
                      const DepthDegradation& degradation = DepthDegradation());

  /** \brief Sets a frame's camera_to_world from its images (odometry), for
   * streams without poses; false, with why, refuses the frame (skipped with
   * a warning and counted in framesRefused, as a frame the tracker refuses). */
  using PoseEstimator = std::function<bool (RgbdFrame& frame, std::string* why)>;

  /** \brief Plugs in a pose estimator of the caller's, used instead of the
   * odometry on every frame without a pose (before tracking). */
  void
  setPoseEstimator (PoseEstimator estimator)
  {
    pose_estimator_ = std::move (estimator);
  }

  /** \brief The stream of the second constructor (nullptr with the first):
   * its counters of frames received and dropped. */
  const RgbdFrameStream*
  stream () const
  {
    return stream_.get();
  }

  /** \brief The next keyframe and its stem (keyframeStem of its index);
   * false at the end of the sequence, or on an error (then \a error, when
   * given, says which frame and why; it is left as it was at the end). */
  bool
  next (Keyframe<PointT>& kf, std::string& stem, std::string* error = nullptr);

  /** \brief When and with which parameters the poses are estimated; before
   * the first next (). */
  void
  setOdometry (OdometryMode mode,
               const RgbdOdometryParameters& params = RgbdOdometryParameters());

  /** \brief The odometry (its counters), nullptr when it has not run. */
  const RgbdOdometry*
  odometry () const
  {
    return odometry_.get();
  }
  /** \brief Every frame tracked so far, in order (refused ones left out). */
  const std::vector<TrajectoryEntry>&
  trajectory () const
  {
    return trajectory_;
  }

  /** \brief "N RGB-D frames (TUM layout)" or "(7-Scenes layout)". */
  std::string
  describe () const;

  /** \brief Time to build the last keyframe's organized cloud, ms (0 without). */
  double
  organizedMs () const
  {
    return organized_ms_;
  }
  /** \brief The front end's counters of the last keyframe's frame. */
  const FrameStatistics&
  keyframeStatistics () const
  {
    return keyframe_stats_;
  }
  /** \brief Frames read so far. */
  std::size_t
  framesRead () const
  {
    return frame_;
  }
  /** \brief Frames the front end refused (the odometry's refusals
   * included), and the last reason. */
  std::size_t
  framesRefused () const
  {
    return refused_;
  }
  const std::string&
  lastRefusal () const
  {
    return last_refusal_;
  }
  /** \brief Frames with no valid depth at all. */
  std::size_t
  framesWithoutDepth () const
  {
    return without_depth_;
  }
  /** \brief The source frame name of the last keyframe. */
  const std::string&
  keyframeFrameName () const
  {
    return keyframe_frame_;
  }
  /** \brief Where the last keyframe's instance mask of a 2D segmenter would be
   * (MaskKeyframeSegmenter): 7-Scenes DIR/frame-XXXXXX.mask.png, TUM the
   * colour image's path with .mask.png for its extension. */
  const std::string&
  keyframeMaskFile () const
  {
    return keyframe_mask_;
  }

private:
  /** The next frame of the sequence or the stream; false at the end or on an
   * error (\a error set). */
  bool
  readFrame (RgbdFrame& frame, std::string* error);

  std::unique_ptr<RgbdSequence> seq_;
  std::unique_ptr<RgbdFrameStream> stream_;
  PoseEstimator pose_estimator_;
  FeatureTracker tracker_;
  std::string write_dir_;
  bool organized_ = false;
  DepthDegradation degradation_;
  std::size_t frame_ = 0;
  double organized_ms_ = 0.0;
  FrameStatistics keyframe_stats_;
  std::string keyframe_frame_, last_refusal_, keyframe_mask_;
  std::size_t refused_ = 0, without_depth_ = 0;
  OdometryMode odometry_mode_ = OdometryMode::Auto;
  RgbdOdometryParameters odometry_params_;
  std::unique_ptr<RgbdOdometry> odometry_;
  std::vector<TrajectoryEntry> trajectory_;

  /** Gives \a frame its pose (the odometry's, or the sequence's); false
   * with \a why when the frame has none. */
  bool
  poseFrame (RgbdFrame& frame, std::string& why);
};
} // namespace live_cluster
} // namespace pcl
