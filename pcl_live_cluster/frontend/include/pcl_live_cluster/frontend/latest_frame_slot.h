/*
 * pcl_live_cluster - the hand-over between a camera's callback thread and the
 * processing loop of a live run (Angeli & Davison, BMVC 2010, sec. 2: the
 * pipeline runs on live video, so it must keep up with the camera or skip
 * frames, never fall ever further behind).
 */
#pragma once

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

namespace pcl {
namespace live_cluster {
/** \brief One slot holding the newest frame from a producer (a grabber's
 * callback thread, a replay thread) for one consumer (the processing loop).
 *
 * put () never waits for the consumer: a frame the consumer has not taken
 * yet is replaced by the newer one and counted as dropped. So a pipeline
 * slower than the camera skips frames instead of queueing them without
 * bound: at most one frame waits here (plus the one the consumer holds and
 * the one the producer is building). Thread-safe; one producer and one
 * consumer (several producers also work: the newest put wins). */
template <typename FrameT>
class LatestFrameSlot {
public:
  /** \brief Producer: stores \a frame, replacing (and counting as dropped) an
   * unread one; ignored after close (). Never blocks on the consumer. */
  void
  put (FrameT frame)
  {
    {
      std::lock_guard<std::mutex> lock (mutex_);
      if (closed_)
        return;
      ++received_;
      if (frame_)
        ++dropped_;
      frame_ = std::move (frame);
    }
    ready_.notify_one();
  }

  /** \brief Producer (or anyone, to stop a run): no more frames. The
   * consumer still gets the frame waiting, then take () returns false with
   * \a error (empty: a normal end). Only the first close counts. */
  void
  close (const std::string& error = "")
  {
    {
      std::lock_guard<std::mutex> lock (mutex_);
      if (closed_)
        return;
      closed_ = true;
      error_ = error;
    }
    ready_.notify_all();
  }

  /** \brief Consumer: waits for a frame and moves it into \a frame.
   * \return false once the slot is closed and empty; \a error then gets the
   * reason given to close () (empty at a normal end). */
  bool
  take (FrameT& frame, std::string* error = nullptr)
  {
    std::unique_lock<std::mutex> lock (mutex_);
    ready_.wait (lock, [this] { return frame_.has_value() || closed_; });
    if (!frame_) {
      if (error && !error_.empty())
        *error = error_;
      return false;
    }
    frame = std::move (*frame_);
    frame_.reset();
    ++taken_;
    return true;
  }

  /** \brief Frames put (after close: not counted). */
  std::size_t
  received () const
  {
    std::lock_guard<std::mutex> lock (mutex_);
    return received_;
  }
  /** \brief Frames replaced before the consumer took them. */
  std::size_t
  dropped () const
  {
    std::lock_guard<std::mutex> lock (mutex_);
    return dropped_;
  }
  /** \brief Frames the consumer took. received () = taken () + dropped ()
   * (+ 1 while a frame waits). */
  std::size_t
  taken () const
  {
    std::lock_guard<std::mutex> lock (mutex_);
    return taken_;
  }
  bool
  closed () const
  {
    std::lock_guard<std::mutex> lock (mutex_);
    return closed_;
  }

private:
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::optional<FrameT> frame_;
  bool closed_ = false;
  std::string error_;
  std::size_t received_ = 0, dropped_ = 0, taken_ = 0;
};
} // namespace live_cluster
} // namespace pcl
