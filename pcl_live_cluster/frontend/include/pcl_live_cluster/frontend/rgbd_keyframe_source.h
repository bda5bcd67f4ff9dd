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
#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <pcl_live_cluster/keyframe/keyframe.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <utility>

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
 * Frames the tracker refuses are skipped with a warning (pcl::console). */
class RgbdKeyframeSource {
public:
  using PointT = pcl::PointXYZRGBL;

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
   * RgbdFrameStream); the other parameters as above. A stream whose frames
   * have no pose (RgbdFrameStream::hasPoses) needs a pose estimator
   * (setPoseEstimator): without one, next () refuses the first frame and
   * says so. */
  RgbdKeyframeSource (std::unique_ptr<RgbdFrameStream> stream,
                      const FeatureTrackerParameters& params,
                      const std::string& keyframe_dir = "",
                      bool organized = false,
                      const DepthDegradation& degradation = DepthDegradation());

  /** \brief Sets a frame's camera_to_world from its images (odometry), for
   * streams without poses; false, with why, refuses the frame (skipped with
   * a warning and counted in framesRefused, as a frame the tracker refuses). */
  using PoseEstimator = std::function<bool (RgbdFrame& frame, std::string* why)>;

  /** \brief Plugs in the pose estimator for a stream without poses (called on
   * every frame of such a stream before tracking; unused otherwise). */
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
  /** \brief Frames the front end refused, and the last reason. */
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
};
} // namespace live_cluster
} // namespace pcl
