/*
 * pcl_live_cluster - a folder of RGB-D frames replayed as a camera would
 * give them: in real time, on a thread of its own, through the same
 * latest-frame slot as a live device, so that a run on a replay meets the
 * same frame drops as one on the camera.
 */
#pragma once

#include <pcl_live_cluster/frontend/latest_frame_slot.h>
#include <pcl_live_cluster/frontend/rgbd_frame_stream.h>
#include <pcl_live_cluster/frontend/rgbd_sequence.h>

#include <atomic>
#include <cstddef>
#include <memory>
#include <string>
#include <thread>

namespace pcl {
namespace live_cluster {
/** \brief Replays an RgbdSequence in real time: a thread reads frame i and
 * puts it into a LatestFrameSlot when it is due, t0 + (timestamp_i -
 * timestamp_0) (the folder's own rate: 7-Scenes 30 frames/s, TUM its
 * timestamps) or t0 + i / fps with a rate given. The replay never waits for
 * the consumer: frames it is too slow for are dropped and counted. (For a
 * replay that waits, with no drop, read the sequence with
 * RgbdSequenceStream.) The thread starts with the first next () and stops
 * with stop () or the destructor. */
class ReplayFrameStream : public RgbdFrameStream {
public:
  /** \param[in] sequence the frames
   * \param[in] fps frames per second; <= 0: the sequence's timestamps */
  ReplayFrameStream (std::unique_ptr<RgbdSequence> sequence, double fps);
  ~ReplayFrameStream() override;
  ReplayFrameStream (const ReplayFrameStream&) = delete;
  ReplayFrameStream&
  operator= (const ReplayFrameStream&) = delete;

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
    return slot_.received();
  }
  std::size_t
  framesDropped () const override
  {
    return slot_.dropped();
  }
  void
  stop () override;

private:
  /** A frame and its index in the sequence (for its mask file). */
  struct Item {
    RgbdFrame frame;
    std::size_t index = 0;
  };
  void
  run ();

  std::unique_ptr<RgbdSequence> seq_;
  double fps_;
  LatestFrameSlot<Item> slot_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::string mask_file_;
};
} // namespace live_cluster
} // namespace pcl
