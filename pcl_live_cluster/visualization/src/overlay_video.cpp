/*
 * pcl_live_cluster - keyframe overlays as an MJPG video.
 */
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <pcl_live_cluster/visualization/overlay_video.h>

#include <algorithm>

namespace pcl {
namespace live_cluster {
struct OverlayVideo::Writer {
  cv::VideoWriter video;
};

OverlayVideo::OverlayVideo() = default;

OverlayVideo::~OverlayVideo() { close(); }

namespace {
bool
fail (std::string* error, const std::string& message)
{
  if (error)
    *error = message;
  return false;
}
} // namespace

bool
OverlayVideo::open (const std::string& path, double fps, std::string* error)
{
  close();
  if (path.empty())
    return fail (error, "no video file given");
  if (!(fps > 0.0 && fps <= 1000.0))
    return fail (error, path + ": the frame rate must be in (0, 1000]");
  path_ = path;
  fps_ = fps;
  size_ = cv::Size();
  frames_ = 0;
  return true;
}

bool
OverlayVideo::addFrame (const cv::Mat& bgr, std::string* error)
{
  if (path_.empty())
    return fail (error, "the video is not open");
  if (bgr.empty() || bgr.type() != CV_8UC3)
    return fail (error, path_ + ": a video frame must be 8-bit BGR");
  cv::Mat frame = bgr;
  if (!writer_) {
    // MJPG wants even sides.
    size_ = cv::Size (bgr.cols & ~1, bgr.rows & ~1);
    if (size_.width < 2 || size_.height < 2)
      return fail (error, path_ + ": the first frame is too small for a video");
    writer_ = std::make_unique<Writer>();
    try {
      writer_->video.open (
          path_, cv::VideoWriter::fourcc ('M', 'J', 'P', 'G'), fps_, size_, true);
    }
    catch (const cv::Exception& e) {
      writer_.reset();
      return fail (error, path_ + ": cannot write the video (" + e.what() + ")");
    }
    if (!writer_->video.isOpened()) {
      writer_.reset();
      return fail (error, path_ + ": cannot write the video");
    }
  }
  if (frame.size() != size_) {
    // Scaled to fit, centred on black.
    const double s = std::min (static_cast<double> (size_.width) / frame.cols,
                               static_cast<double> (size_.height) / frame.rows);
    cv::Mat scaled;
    cv::resize (frame,
                scaled,
                cv::Size (std::max (1, static_cast<int> (frame.cols * s)),
                          std::max (1, static_cast<int> (frame.rows * s))),
                0,
                0,
                cv::INTER_AREA);
    cv::Mat boxed (size_, CV_8UC3, cv::Scalar::all (0));
    scaled.copyTo (boxed (cv::Rect ((size_.width - scaled.cols) / 2,
                                    (size_.height - scaled.rows) / 2,
                                    scaled.cols,
                                    scaled.rows)));
    frame = boxed;
  }
  try {
    writer_->video.write (frame);
  }
  catch (const cv::Exception& e) {
    return fail (error, path_ + ": cannot write a video frame (" + e.what() + ")");
  }
  ++frames_;
  return true;
}

void
OverlayVideo::close()
{
  if (writer_)
    writer_->video.release();
  writer_.reset();
}
} // namespace live_cluster
} // namespace pcl
