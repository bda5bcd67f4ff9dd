/*
 * pcl_live_cluster - the keyframe overlays of a run as one video (OpenCV's
 * VideoWriter), to watch the clusters follow the objects over a sequence.
 */
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <string>

namespace pcl {
namespace live_cluster {
/** \brief Writes BGR frames of any size to an MJPG .avi (cv::VideoWriter):
 * the first frame fixes the size, later ones are scaled to it (letterboxed
 * when their aspect differs), so keyframes of several cameras still make one
 * video. */
class OverlayVideo {
public:
  OverlayVideo();
  ~OverlayVideo();
  OverlayVideo (const OverlayVideo&) = delete;
  OverlayVideo&
  operator= (const OverlayVideo&) = delete;

  /** \brief Sets the file (.avi) and the rate (frames per second, default 5:
   * keyframes come a few per second). Nothing is written before addFrame. */
  bool
  open (const std::string& path, double fps = 5.0, std::string* error = nullptr);

  /** \brief Appends \a bgr (8-bit, 3 channels); false when the file cannot be
   * written or the frame is not 8-bit BGR. */
  bool
  addFrame (const cv::Mat& bgr, std::string* error = nullptr);

  /** \brief Finishes the file; also done by the destructor. */
  void
  close ();

  /** \brief Frames written so far. */
  std::size_t
  frames () const
  {
    return frames_;
  }

private:
  struct Writer;
  std::unique_ptr<Writer> writer_;
  std::string path_;
  double fps_ = 5.0;
  cv::Size size_;
  std::size_t frames_ = 0;
};
} // namespace live_cluster
} // namespace pcl
