/*
 * pcl_live_cluster - a live OpenNI2 camera through pcl::io::OpenNI2Grabber.
 */
#include <pcl/console/print.h>
#include <pcl/pcl_config.h>

#include <opencv2/imgproc.hpp>

#include <pcl_live_cluster/frontend/latest_frame_slot.h>
#include <pcl_live_cluster/frontend/openni2_frame_stream.h>

#if defined(HAVE_OPENNI2) && defined(PLC_WITH_OPENNI2)
#include <pcl/io/openni2_grabber.h>
#include <pcl/exceptions.h>
#define PLC_OPENNI2 1
#endif

#include <cmath>
#include <cstdio>
#include <functional>
#include <utility>

namespace pcl {
namespace live_cluster {
namespace {
/** PCL's exception text is "function in file @ line : what"; the what. */
std::string
shortMessage (const std::string& what)
{
  const auto at = what.rfind (" : ");
  return at == std::string::npos ? what : what.substr (at + 3);
}
} // namespace

struct OpenNI2FrameStream::Impl {
  LatestFrameSlot<RgbdFrame> slot;
  std::string name;
  std::size_t count = 0; ///< frames converted (callback thread only)
#ifdef PLC_OPENNI2
  std::unique_ptr<pcl::io::OpenNI2Grabber> grabber;
  PinholeIntrinsics K;
  bool warned_k = false;

  /** The grabber's thread: converts and hands over, never waits. */
  void
  onFrames (const pcl::io::Image::Ptr& image, const pcl::io::DepthImage::Ptr& depth)
  {
    if (!image || !depth)
      return;
    const unsigned w = depth->getWidth(), h = depth->getHeight();
    RgbdFrame frame;
    // Colour at the depth image's size (the grabber down-samples when the
    // colour mode is larger), then OpenCV's BGR order.
    cv::Mat rgb (static_cast<int> (h), static_cast<int> (w), CV_8UC3);
    image->fillRGB (w, h, rgb.data, static_cast<unsigned> (rgb.step));
    cv::cvtColor (rgb, frame.bgr, cv::COLOR_RGB2BGR);
    cv::Mat raw (static_cast<int> (h), static_cast<int> (w), CV_16UC1);
    depth->fillDepthImageRaw (w,
                              h,
                              reinterpret_cast<unsigned short*> (raw.data),
                              static_cast<unsigned> (raw.step));
    // Millimetres to metres; 0 (no measurement) stays 0.
    raw.convertTo (frame.depth_m, CV_32F, 1e-3);
    frame.K = intrinsicsFor (w, h);
    frame.timestamp = static_cast<double> (depth->getTimestamp()) * 1e-6;
    char stem[32];
    std::snprintf (stem, sizeof (stem), "frame-%06zu", count++);
    frame.name = stem;
    slot.put (std::move (frame));
  }

  /** The grabber's colour intrinsics when set, else the device's nominal
   * focal length at the centre, for a w x h image. */
  PinholeIntrinsics
  intrinsicsFor (unsigned w, unsigned h)
  {
    if (K.valid())
      return K;
    double fx, fy, cx, cy;
    grabber->getRGBCameraIntrinsics (fx, fy, cx, cy);
    const PinholeIntrinsics set{fx, fy, cx, cy};
    if (set.valid()) {
      K = set;
      return K;
    }
    const auto device = grabber->getDevice();
    const double colour_width = device->getColorVideoMode().x_resolution_;
    double f = device->getColorFocalLength();
    if (colour_width > 0.0)
      f *= static_cast<double> (w) / colour_width;
    K = PinholeIntrinsics{f, f, (w - 1) / 2.0, (h - 1) / 2.0};
    if (!warned_k)
      pcl::console::print_warn (
          "%s: no colour calibration set: nominal intrinsics fx = fy = %.1f (the "
          "device's field of view), principal point at the centre (%.1f, %.1f)\n",
          name.c_str(),
          f,
          K.cx,
          K.cy);
    warned_k = true;
    return K;
  }
#endif
};

OpenNI2FrameStream::OpenNI2FrameStream() : impl_ (std::make_unique<Impl>()) {}

OpenNI2FrameStream::~OpenNI2FrameStream() { stop(); }

bool
OpenNI2FrameStream::available()
{
#ifdef PLC_OPENNI2
  return true;
#else
  return false;
#endif
}

std::unique_ptr<OpenNI2FrameStream>
OpenNI2FrameStream::open (const std::string& device_id, std::string* error)
{
#ifdef PLC_OPENNI2
  std::unique_ptr<OpenNI2FrameStream> stream (new OpenNI2FrameStream);
  Impl& impl = *stream->impl_;
  try {
    impl.grabber = std::make_unique<pcl::io::OpenNI2Grabber> (device_id);
    const auto device = impl.grabber->getDevice();
    impl.name = "OpenNI2 device " + device->getVendor() + " " + device->getName() +
                " (" + device->getUri() + ")";
    if (!device->hasColorSensor()) {
      if (error)
        *error =
            impl.name + ": no colour sensor (the front end needs colour and depth)";
      return nullptr;
    }
    std::function<pcl::io::OpenNI2Grabber::sig_cb_openni_image_depth_image> callback =
        [&impl] (const pcl::io::Image::Ptr& image,
                 const pcl::io::DepthImage::Ptr& depth,
                 float) { impl.onFrames (image, depth); };
    impl.grabber->registerCallback (callback);
    // start () turns on the device's depth-to-colour registration where it
    // has one; without it the depth pixels do not match the colour ones.
    impl.grabber->start();
    if (!device->isImageRegistrationModeSupported())
      pcl::console::print_warn (
          "%s: no depth-to-colour registration: depth and colour "
          "pixels are offset by the baseline between the sensors\n",
          impl.name.c_str());
  }
  catch (const pcl::PCLException& e) {
    if (error)
      *error = "OpenNI2 device" +
               (device_id.empty() ? std::string() : " '" + device_id + "'") + ": " +
               shortMessage (e.what());
    return nullptr;
  }
  catch (const std::exception& e) {
    if (error)
      *error = "OpenNI2 device: " + std::string (e.what());
    return nullptr;
  }
  return stream;
#else
  (void)device_id;
  if (error)
    *error = "OpenNI2: this build of pcl_live_cluster has no OpenNI2 support (PCL "
             "without HAVE_OPENNI2, or OpenNI.h not found)";
  return nullptr;
#endif
}

bool
OpenNI2FrameStream::next (RgbdFrame& frame, std::string* error)
{
  return impl_->slot.take (frame, error);
}

std::string
OpenNI2FrameStream::describe() const
{
  return impl_->name;
}

std::size_t
OpenNI2FrameStream::framesReceived() const
{
  return impl_->slot.received();
}

std::size_t
OpenNI2FrameStream::framesDropped() const
{
  return impl_->slot.dropped();
}

void
OpenNI2FrameStream::stop()
{
#ifdef PLC_OPENNI2
  if (impl_->grabber && impl_->grabber->isRunning()) {
    try {
      impl_->grabber->stop();
    }
    catch (const pcl::PCLException& e) {
      pcl::console::print_warn (
          "%s: stopping: %s\n", impl_->name.c_str(), shortMessage (e.what()).c_str());
    }
  }
#endif
  impl_->slot.close();
}
} // namespace live_cluster
} // namespace pcl
