/*
 * pcl_live_cluster - a live OpenNI2 RGB-D camera (Kinect, Xtion, ...)
 * through PCL's grabber interface (pcl::io::OpenNI2Grabber), as a stream of
 * RgbdFrame for the front end.
 */
#pragma once

#include <pcl_live_cluster/frontend/rgbd_frame_stream.h>

#include <cstddef>
#include <memory>
#include <string>

namespace pcl {
namespace live_cluster {
/** \brief Frames of an OpenNI2 device: colour and depth synchronised by the
 * grabber (its image + depth callback), depth registered to the colour image
 * (the grabber turns on the device's registration where it has one),
 * depth in millimetres turned into metres (0 = none), intrinsics of the
 * colour camera from the grabber when set, else fx = fy = the device's
 * colour focal length (from its field of view) with the principal point at
 * the image centre (a warning says so: nominal values, not a calibration).
 *
 * The grabber's callback thread puts each frame into a LatestFrameSlot and
 * returns at once: a consumer slower than the camera gets the newest frame,
 * the others are dropped and counted. The frames have no pose
 * (hasPoses () is false). */
class OpenNI2FrameStream : public RgbdFrameStream {
public:
  ~OpenNI2FrameStream() override;

  /** \brief Opens device \a device_id ("" = the first one, "#N" = the Nth,
   * or an .oni file) and starts its streams. \return nullptr with a one-line
   * \a error when there is no device (PCL's exception caught), it cannot
   * stream, or the library was built without OpenNI2. */
  static std::unique_ptr<OpenNI2FrameStream>
  open (const std::string& device_id, std::string* error = nullptr);

  /** \brief Whether this build can open OpenNI2 devices at all. */
  static bool
  available ();

  bool
  next (RgbdFrame& frame, std::string* error = nullptr) override;
  std::string
  describe () const override;
  bool
  hasPoses () const override
  {
    return false;
  }
  std::size_t
  framesReceived () const override;
  std::size_t
  framesDropped () const override;
  void
  stop () override;

private:
  OpenNI2FrameStream();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
} // namespace live_cluster
} // namespace pcl
