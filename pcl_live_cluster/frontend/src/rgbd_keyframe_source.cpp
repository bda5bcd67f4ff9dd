/*
 * pcl_live_cluster - the RGB-D -> keyframe source.
 */
#include <pcl/common/time.h>
#include <pcl/console/print.h>

#include <pcl_live_cluster/frontend/rgbd_keyframe_source.h>

#include <utility>

namespace pcl {
namespace live_cluster {
RgbdKeyframeSource::RgbdKeyframeSource (std::unique_ptr<RgbdSequence> sequence,
                                        const FeatureTrackerParameters& params,
                                        const std::string& keyframe_dir,
                                        bool organized,
                                        const DepthDegradation& degradation)
: seq_ (std::move (sequence))
, tracker_ (params)
, write_dir_ (keyframe_dir)
, organized_ (organized)
, degradation_ (degradation)
{}

RgbdKeyframeSource::RgbdKeyframeSource (std::unique_ptr<RgbdFrameStream> stream,
                                        const FeatureTrackerParameters& params,
                                        const std::string& keyframe_dir,
                                        bool organized,
                                        const DepthDegradation& degradation)
: stream_ (std::move (stream))
, tracker_ (params)
, write_dir_ (keyframe_dir)
, organized_ (organized)
, degradation_ (degradation)
{}
void
RgbdKeyframeSource::setOdometry (OdometryMode mode,
                                 const RgbdOdometryParameters& params)
{
  odometry_mode_ = mode;
  odometry_params_ = params;
  odometry_.reset();
}

bool
RgbdKeyframeSource::poseFrame (RgbdFrame& frame, std::string& why)
{
  TrajectoryEntry entry;
  entry.frame = frame.name;
  entry.has_truth = frame.has_pose;
  entry.truth = frame.camera_to_world;
  const bool estimate = odometry_mode_ == OdometryMode::On ||
                        (odometry_mode_ == OdometryMode::Auto && !frame.has_pose);
  if (estimate) {
    if (!odometry_)
      odometry_.reset (new RgbdOdometry (odometry_params_));
    Eigen::Isometry3d pose;
    if (!odometry_->track (frame.bgr, frame.depth_m, frame.K, pose, &why))
      return false;
    frame.camera_to_world = pose;
  }
  else if (!frame.has_pose) {
    why = seq_ ? seq_->directory() +
                     ": the sequence has no poses (no frame-*.pose.txt / "
                     "groundtruth.txt) and the odometry is off"
               : frame.name + ": no camera pose (" + stream_->describe() +
                     " gives none), the odometry is off and no pose estimator is set";
    return false;
  }
  entry.pose = frame.camera_to_world;
  trajectory_.push_back (entry);
  return true;
}

std::string
RgbdKeyframeSource::describe() const
{
  return stream_ ? stream_->describe() : describeSequence (*seq_);
}

bool
RgbdKeyframeSource::readFrame (RgbdFrame& frame, std::string* error)
{
  if (!stream_) {
    if (frame_ >= seq_->size())
      return false;
    return seq_->read (frame_++, frame, error);
  }
  if (!stream_->next (frame, error))
    return false;
  ++frame_;
  return true;
}

bool
RgbdKeyframeSource::next (Keyframe<PointT>& kf, std::string& stem, std::string* error)
{
  for (;;) {
    RgbdFrame frame;
    if (!readFrame (frame, error))
      return false;
    if (stream_ && !stream_->hasPoses())
      frame.has_pose = false; // a camera: whatever the frame carries is no pose
    if (!degradation_.empty())
      degradeDepth (frame.depth_m, degradation_, frame_ - 1);
    TrackerKeyframe tkf;
    std::string why;
    if (!frame.has_pose && pose_estimator_) {
      // The caller's estimator instead of the odometry. Poses are never made
      // up: a frame it fails on is skipped.
      if (!pose_estimator_ (frame, &why)) {
        pcl::console::print_warn (
            "%s: frame skipped (no pose: %s)\n", frame.name.c_str(), why.c_str());
        ++refused_;
        last_refusal_ = frame.name + ": no pose: " + why;
        continue;
      }
      TrajectoryEntry entry;
      entry.frame = frame.name;
      entry.pose = frame.camera_to_world;
      trajectory_.push_back (entry);
    }
    else if (!poseFrame (frame, why)) {
      if (odometry_mode_ == OdometryMode::Off) {
        if (error)
          *error = why;
        return false;
      }
      pcl::console::print_warn (
          "%s: frame skipped (%s)\n", frame.name.c_str(), why.c_str());
      ++refused_;
      last_refusal_ = frame.name + ": " + why;
      continue;
    }
    const auto status = tracker_.processFrame (frame, &tkf, &why);
    if (status == FeatureTracker::FrameStatus::Invalid) {
      pcl::console::print_warn (
          "%s: frame skipped (%s)\n", frame.name.c_str(), why.c_str());
      ++refused_;
      last_refusal_ = frame.name + ": " + why;
      continue;
    }
    if (tracker_.lastStatistics().depth_valid_fraction == 0.0)
      ++without_depth_;
    if (status != FeatureTracker::FrameStatus::Keyframe)
      continue;
    keyframe_stats_ = tracker_.lastStatistics();
    keyframe_frame_ = frame.name;
    // A 2D segmenter's instance mask is expected beside the colour image.
    keyframe_mask_ = stream_ ? stream_->maskFile()
                             : instanceMaskPath (*seq_, frame_ - 1, frame.name);
    stem = keyframeStem (tkf.keyframe_index);
    kf = Keyframe<PointT>();
    kf.cloud = tkf.cloud;
    kf.ids = tkf.ids;
    kf.image = tkf.bgr;
    kf.intrinsics = tkf.K;
    organized_ms_ = 0.0;
    if (organized_) {
      // The dense stages see the whole frame: world-frame organized cloud
      // with the viewpoint = pose, the tracker's features written at their
      // pixels (so that the map gets the same positions as with the sparse
      // keyframe). It lives only as long as this keyframe.
      pcl::StopWatch sw;
      pcl::PointCloud<PointT>::Ptr organized (new pcl::PointCloud<PointT>);
      pcl::IndicesPtr indices (new pcl::Indices);
      const auto& p = tracker_.getParameters();
      if (!rgbdFrameToCloud (frame, *organized, p.min_depth, p.max_depth, &why) ||
          !placeFeaturesInOrganizedCloud (
              *tkf.cloud, tkf.pixels, *organized, *indices, &why)) {
        if (error)
          *error = frame.name + ": cannot build the organized keyframe (" + why + ")";
        return false;
      }
      kf.cloud = organized;
      kf.indices = indices;
      organized_ms_ = sw.getTime();
    }
    // The sparse feature keyframe, whatever the keyframe stage.
    if (!write_dir_.empty() && !saveKeyframe (tkf, write_dir_, stem, error))
      return false;
    return true;
  }
}
} // namespace live_cluster
} // namespace pcl
