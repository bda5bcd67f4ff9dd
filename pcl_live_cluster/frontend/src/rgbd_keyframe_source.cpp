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
    if (stream_ && !stream_->hasPoses()) {
      // Poses are never made up: without an estimator the run stops here.
      if (!pose_estimator_) {
        if (error)
          *error = frame.name + ": no camera pose (" + stream_->describe() +
                   " gives none) and no pose estimator is set: the front end needs "
                   "each frame's pose";
        return false;
      }
      std::string why;
      if (!pose_estimator_ (frame, &why)) {
        pcl::console::print_warn (
            "%s: frame skipped (no pose: %s)\n", frame.name.c_str(), why.c_str());
        ++refused_;
        last_refusal_ = frame.name + ": no pose: " + why;
        continue;
      }
    }
    if (!degradation_.empty())
      degradeDepth (frame.depth_m, degradation_, frame_ - 1);
    TrackerKeyframe tkf;
    std::string why;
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
