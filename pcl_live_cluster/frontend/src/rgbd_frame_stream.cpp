/*
 * pcl_live_cluster - RGB-D frame streams: a sequence read on demand, and its
 * real-time replay through a latest-frame slot.
 */
#include <pcl_live_cluster/frontend/replay_frame_stream.h>
#include <pcl_live_cluster/frontend/rgbd_frame_stream.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <sstream>
#include <utility>

namespace pcl {
namespace live_cluster {
std::string
instanceMaskPath (const RgbdSequence& sequence,
                  std::size_t index,
                  const std::string& frame_name)
{
  namespace fs = std::filesystem;
  if (const auto* tum = dynamic_cast<const TumSequence*> (&sequence))
    return (fs::path (sequence.directory()) /
            fs::path (tum->association (index).rgb).replace_extension (".mask.png"))
        .string();
  return (fs::path (sequence.directory()) / (frame_name + ".mask.png")).string();
}

std::string
describeSequence (const RgbdSequence& sequence)
{
  return std::to_string (sequence.size()) + " RGB-D frames (" +
         (sequence.layout() == RgbdSequence::Layout::Tum ? "TUM" : "7-Scenes") +
         " layout)";
}

RgbdSequenceStream::RgbdSequenceStream (std::unique_ptr<RgbdSequence> sequence)
: seq_ (std::move (sequence))
{}

bool
RgbdSequenceStream::next (RgbdFrame& frame, std::string* error)
{
  if (stopped_ || next_ >= seq_->size())
    return false;
  const std::size_t i = next_++;
  if (!seq_->read (i, frame, error))
    return false;
  mask_file_ = instanceMaskPath (*seq_, i, frame.name);
  return true;
}

std::string
RgbdSequenceStream::describe() const
{
  return describeSequence (*seq_);
}

ReplayFrameStream::ReplayFrameStream (std::unique_ptr<RgbdSequence> sequence,
                                      double fps)
: seq_ (std::move (sequence)), fps_ (fps)
{}

ReplayFrameStream::~ReplayFrameStream() { stop(); }

std::string
ReplayFrameStream::describe() const
{
  std::ostringstream rate;
  if (fps_ > 0.0)
    rate << fps_ << " frames/s";
  else
    rate << "the folder's rate";
  return describeSequence (*seq_) + " replayed at " + rate.str();
}

void
ReplayFrameStream::stop()
{
  stop_ = true;
  slot_.close();
  if (thread_.joinable())
    thread_.join();
}

bool
ReplayFrameStream::next (RgbdFrame& frame, std::string* error)
{
  if (!thread_.joinable() && !stop_)
    thread_ = std::thread ([this] { run(); });
  Item item;
  if (!slot_.take (item, error))
    return false;
  frame = std::move (item.frame);
  mask_file_ = instanceMaskPath (*seq_, item.index, frame.name);
  return true;
}

void
ReplayFrameStream::run()
{
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  double t0 = 0.0;
  for (std::size_t i = 0; i < seq_->size() && !stop_; ++i) {
    Item item;
    item.index = i;
    std::string why;
    if (!seq_->read (i, item.frame, &why)) {
      slot_.close (why);
      return;
    }
    if (i == 0)
      t0 = item.frame.timestamp;
    // Due when the camera would have given it; a frame read late goes at once.
    const double due_s = fps_ > 0.0 ? static_cast<double> (i) / fps_
                                    : std::max (0.0, item.frame.timestamp - t0);
    const Clock::time_point due = start + std::chrono::duration_cast<Clock::duration> (
                                              std::chrono::duration<double> (due_s));
    // Short sleeps, so that stop () does not wait for a slow rate.
    while (!stop_ && Clock::now() < due)
      std::this_thread::sleep_until (
          std::min (due, Clock::now() + std::chrono::milliseconds (20)));
    if (stop_)
      break;
    slot_.put (std::move (item));
  }
  slot_.close();
}
} // namespace live_cluster
} // namespace pcl
