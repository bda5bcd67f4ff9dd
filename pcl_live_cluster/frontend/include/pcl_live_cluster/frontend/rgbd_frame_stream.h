/*
 * pcl_live_cluster - a stream of RGB-D frames, whatever gives them: a
 * sequence on disk read in order, a replay of it in real time, a live
 * camera (OpenNI2FrameStream). What RgbdKeyframeSource reads frames from.
 */
#pragma once

#include <pcl_live_cluster/frontend/rgbd_sequence.h>

#include <cstddef>
#include <memory>
#include <string>

namespace pcl {
namespace live_cluster {
/** \brief RGB-D frames one after the other (the front end's input). */
class RgbdFrameStream {
public:
  virtual ~RgbdFrameStream() = default;

  /** \brief The next frame (waiting for it if it comes from a camera).
   * \return false at the end (\a error left as it was) or on a failure
   * (\a error, when given, says which frame or device and why). */
  virtual bool
  next (RgbdFrame& frame, std::string* error = nullptr) = 0;

  /** \brief What the stream is, e.g. "40 RGB-D frames (7-Scenes layout)". */
  virtual std::string
  describe () const = 0;

  /** \brief Whether the frames carry their camera pose (camera_to_world). A
   * live camera's do not: the front end then needs a pose estimator
   * (RgbdKeyframeSource::setPoseEstimator). */
  virtual bool
  hasPoses () const
  {
    return true;
  }

  /** \brief Where the instance mask of a 2D segmenter for the frame last
   * returned by next () would be (MaskKeyframeSegmenter); "" when the
   * stream has no such files. */
  virtual std::string
  maskFile () const
  {
    return "";
  }

  /** \brief Frames the source produced, and those dropped because the
   * consumer was still busy with an earlier one (LatestFrameSlot). A stream
   * read on demand drops none. */
  virtual std::size_t
  framesReceived () const = 0;
  virtual std::size_t
  framesDropped () const
  {
    return 0;
  }

  /** \brief Stops producing frames (a camera, a replay thread); next () then
   * returns the frame waiting, if any, and then false. */
  virtual void
  stop ()
  {}
};

/** \brief Where a 2D segmenter's instance mask of frame \a index of \a sequence
 * is expected: 7-Scenes DIR/frame-XXXXXX.mask.png, TUM the colour image's
 * path with .mask.png for its extension. */
std::string
instanceMaskPath (const RgbdSequence& sequence,
                  std::size_t index,
                  const std::string& frame_name);

/** \brief An RgbdSequence read frame by frame on demand, as fast as the
 * consumer asks (nothing dropped): what a dataset run reads. */
class RgbdSequenceStream : public RgbdFrameStream {
public:
  explicit RgbdSequenceStream (std::unique_ptr<RgbdSequence> sequence);

  bool
  next (RgbdFrame& frame, std::string* error = nullptr) override;
  std::string
  describe () const override;
  std::string
  maskFile () const override
  {
    return mask_file_;
  }
  std::size_t
  framesReceived () const override
  {
    return next_;
  }
  void
  stop () override
  {
    stopped_ = true;
  }

  const RgbdSequence&
  sequence () const
  {
    return *seq_;
  }

private:
  std::unique_ptr<RgbdSequence> seq_;
  std::size_t next_ = 0;
  std::string mask_file_;
  bool stopped_ = false;
};

/** \brief "N RGB-D frames (TUM layout)" or "(7-Scenes layout)". */
std::string
describeSequence (const RgbdSequence& sequence);
} // namespace live_cluster
} // namespace pcl
