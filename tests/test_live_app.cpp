// The live sources: the latest-frame slot between a camera's thread and the
// pipeline, the front end over a stream of frames, and pcl_live_cluster_live
// on a replayed synthetic sequence (tier app) and without a device.
#include <opencv2/imgcodecs.hpp>

#include "test_support.h"
#include <pcl_live_cluster/evaluation/sequence_evaluation.h>
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/latest_frame_slot.h>
#include <pcl_live_cluster/frontend/openni2_frame_stream.h>
#include <pcl_live_cluster/frontend/replay_frame_stream.h>
#include <pcl_live_cluster/frontend/rgbd_frame_stream.h>
#include <pcl_live_cluster/frontend/rgbd_keyframe_source.h>
#include <pcl_live_cluster/io/run_output.h>
#include <pcl_live_cluster/visualization/headless_display.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <regex>
#include <thread>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace {
// Payloads alive at once (a frame's buffers), and the most ever alive.
std::atomic<int> g_alive{0}, g_max_alive{0};

struct Buffer {
  Buffer()
  {
    const int now = ++g_alive;
    int seen = g_max_alive.load();
    while (now > seen && !g_max_alive.compare_exchange_weak (seen, now)) {
    }
  }
  ~Buffer() { --g_alive; }
  std::vector<char> bytes = std::vector<char> (1 << 16);
};

// A frame whose buffer is counted (moves hand the buffer over).
struct CountedFrame {
  std::unique_ptr<Buffer> buffer;
  int index = -1;
};
} // namespace

TEST (LatestFrameSlot, KeepsTheNewestFrameAndCountsTheOthersAsDropped)
{
  plc::LatestFrameSlot<int> slot;
  for (int i = 1; i <= 3; ++i)
    slot.put (i);
  int v = 0;
  ASSERT_TRUE (slot.take (v));
  EXPECT_EQ (v, 3);
  EXPECT_EQ (slot.received(), 3u);
  EXPECT_EQ (slot.dropped(), 2u);
  EXPECT_EQ (slot.taken(), 1u);
  slot.put (4);
  ASSERT_TRUE (slot.take (v));
  EXPECT_EQ (v, 4);
  EXPECT_EQ (slot.dropped(), 2u) << "a frame taken in time is not dropped";
}

TEST (LatestFrameSlot, CloseHandsOverTheWaitingFrameThenEndsWithTheReason)
{
  plc::LatestFrameSlot<int> slot;
  slot.put (7);
  slot.close ("camera unplugged");
  slot.put (8); // ignored after close
  int v = 0;
  std::string error;
  ASSERT_TRUE (slot.take (v, &error));
  EXPECT_EQ (v, 7);
  EXPECT_FALSE (slot.take (v, &error));
  EXPECT_EQ (error, "camera unplugged");
  EXPECT_EQ (slot.received(), 1u);
}

TEST (LatestFrameSlot, ATakeWaitsForTheProducerAndACloseWakesIt)
{
  plc::LatestFrameSlot<int> slot;
  std::thread producer ([&slot] {
    std::this_thread::sleep_for (std::chrono::milliseconds (30));
    slot.put (1);
    std::this_thread::sleep_for (std::chrono::milliseconds (30));
    slot.close();
  });
  int v = 0;
  std::string error;
  EXPECT_TRUE (slot.take (v, &error));
  EXPECT_EQ (v, 1);
  EXPECT_FALSE (slot.take (v, &error));
  EXPECT_TRUE (error.empty()) << "a normal end has no reason";
  producer.join();
}

// A producer far faster than its consumer: it never waits, the consumer
// gets the newest frames in order, every frame is either taken or dropped,
// and no more than three frames' buffers are ever alive (the one in the
// slot, the one the consumer holds, the one the producer builds).
TEST (LatestFrameSlot, AFastProducerNeverWaitsAndMemoryStaysBounded)
{
  g_alive = 0;
  g_max_alive = 0;
  constexpr int kFrames = 3000;
  plc::LatestFrameSlot<CountedFrame> slot;
  std::atomic<bool> producer_done{false};
  std::thread producer ([&] {
    for (int i = 0; i < kFrames; ++i) {
      CountedFrame f;
      f.buffer = std::make_unique<Buffer>();
      f.index = i;
      slot.put (std::move (f));
    }
    producer_done = true;
    slot.close();
  });
  std::vector<int> seen;
  CountedFrame f;
  while (slot.take (f)) {
    seen.push_back (f.index);
    f.buffer.reset();
    std::this_thread::sleep_for (std::chrono::microseconds (500));
  }
  producer.join();
  EXPECT_TRUE (producer_done);
  EXPECT_EQ (slot.received(), static_cast<std::size_t> (kFrames));
  EXPECT_EQ (slot.taken() + slot.dropped(), slot.received());
  EXPECT_EQ (slot.taken(), seen.size());
  EXPECT_GT (slot.dropped(), 0u) << "the slow consumer must have missed frames";
  EXPECT_TRUE (std::is_sorted (seen.begin(), seen.end()));
  EXPECT_EQ (seen.back(), kFrames - 1) << "the last frame is never lost";
  EXPECT_LE (g_max_alive.load(), 3) << "frames queued instead of replaced";
  EXPECT_EQ (g_alive.load(), 0);
}

namespace {
// A 12-frame synthetic sweep at 320 x 240 in the 7-Scenes layout, written
// once for the whole file.
const fs::path&
sweep ()
{
  static const fs::path dir = [] {
    const fs::path d = plc_test::tempDir ("live_sweep");
    plc::PinholeIntrinsics K = plc::syntheticDefaultIntrinsics();
    K.fx *= 0.5;
    K.fy *= 0.5;
    K.cx = 159.5;
    K.cy = 119.5;
    plc::SyntheticRenderOptions options;
    options.width = 320;
    options.height = 240;
    std::string error;
    EXPECT_TRUE (
        plc::writeSyntheticSequence (plc::SyntheticScene(),
                                     plc::makeCameraPath (plc::CameraPath::Sweep, 12),
                                     K,
                                     (d / "sweep").string(),
                                     &error,
                                     options))
        << error;
    return d;
  }();
  return dir;
}

// A stream of the sweep's frames with their poses withheld.
class PoselessStream : public plc::RgbdFrameStream {
public:
  explicit PoselessStream (std::unique_ptr<plc::RgbdSequence> seq)
  : inner_ (std::move (seq))
  {}
  bool
  next (plc::RgbdFrame& frame, std::string* error) override
  {
    if (!inner_.next (frame, error))
      return false;
    poses.push_back (frame.camera_to_world);
    frame.camera_to_world = Eigen::Isometry3d::Identity();
    return true;
  }
  std::string
  describe () const override
  {
    return "a camera";
  }
  bool
  hasPoses () const override
  {
    return false;
  }
  std::size_t
  framesReceived () const override
  {
    return inner_.framesReceived();
  }
  std::vector<Eigen::Isometry3d> poses; ///< the withheld ones, in order

private:
  plc::RgbdSequenceStream inner_;
};

std::size_t
countKeyframes (plc::RgbdKeyframeSource& source, std::string& error)
{
  std::size_t n = 0;
  plc::Keyframe<pcl::PointXYZRGBL> kf;
  std::string stem;
  while (source.next (kf, stem, &error))
    ++n;
  return n;
}
} // namespace

TEST (RgbdKeyframeSourceStream, GivesTheKeyframesOfTheSequenceConstructor)
{
  std::string error;
  const std::string dir = (sweep() / "sweep").string();
  plc::FeatureTrackerParameters params;
  params.max_features = 150;
  plc::RgbdKeyframeSource a (plc::RgbdSequence::open (dir, &error), params);
  plc::RgbdKeyframeSource b (
      std::make_unique<plc::RgbdSequenceStream> (plc::RgbdSequence::open (dir, &error)),
      params);
  EXPECT_EQ (a.describe(), b.describe());
  plc::Keyframe<pcl::PointXYZRGBL> ka, kb;
  std::string sa, sb;
  std::size_t n = 0;
  while (a.next (ka, sa, &error)) {
    ASSERT_TRUE (b.next (kb, sb, &error)) << error;
    EXPECT_EQ (sa, sb);
    EXPECT_EQ (ka.ids, kb.ids);
    EXPECT_EQ (a.keyframeMaskFile(), b.keyframeMaskFile());
    ASSERT_EQ (ka.cloud->size(), kb.cloud->size());
    ++n;
  }
  EXPECT_FALSE (b.next (kb, sb, &error));
  EXPECT_TRUE (error.empty()) << error;
  EXPECT_GE (n, 3u);
  EXPECT_EQ (a.framesRead(), b.framesRead());
}

TEST (RgbdKeyframeSourceStream, FramesWithoutAPoseAreRefusedUnlessAnEstimatorGivesOne)
{
  std::string error;
  const std::string dir = (sweep() / "sweep").string();
  plc::FeatureTrackerParameters params;
  params.max_features = 150;
  {
    plc::RgbdKeyframeSource source (
        std::make_unique<PoselessStream> (plc::RgbdSequence::open (dir, &error)),
        params);
    source.setOdometry (plc::RgbdKeyframeSource::OdometryMode::Off);
    EXPECT_EQ (countKeyframes (source, error), 0u);
    EXPECT_NE (error.find ("no camera pose"), std::string::npos) << error;
    EXPECT_NE (error.find ("frame-000000"), std::string::npos) << error;
    EXPECT_EQ (source.framesRead(), 1u) << "stops at the first frame";
  }
  // An estimator (here: the withheld ground truth) plugged in where the
  // source gets its frames gives the posed run's keyframes.
  auto stream =
      std::make_unique<PoselessStream> (plc::RgbdSequence::open (dir, &error));
  PoselessStream* raw = stream.get();
  plc::RgbdKeyframeSource source (std::move (stream), params);
  std::size_t refused = 0;
  source.setPoseEstimator ([raw, &refused] (plc::RgbdFrame& frame, std::string* why) {
    if (raw->poses.size() == 5) { // one failure: skipped and counted, not made up
      ++refused;
      *why = "test failure";
      return false;
    }
    frame.camera_to_world = raw->poses.back();
    return true;
  });
  error.clear();
  EXPECT_GE (countKeyframes (source, error), 3u);
  EXPECT_TRUE (error.empty()) << error;
  EXPECT_EQ (refused, 1u);
  EXPECT_EQ (source.framesRefused(), 1u);
  EXPECT_NE (source.lastRefusal().find ("test failure"), std::string::npos);
}

TEST (ReplayFrameStream, ReplaysEveryFrameInOrderWhenTheConsumerKeepsUp)
{
  std::string error;
  plc::ReplayFrameStream replay (
      plc::RgbdSequence::open ((sweep() / "sweep").string(), &error), 20.0);
  plc::RgbdFrame frame;
  std::vector<std::string> names;
  const auto start = std::chrono::steady_clock::now();
  while (replay.next (frame, &error))
    names.push_back (frame.name);
  const double s =
      std::chrono::duration<double> (std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE (error.empty()) << error;
  ASSERT_EQ (names.size(), 12u);
  EXPECT_EQ (names.front(), "frame-000000");
  EXPECT_EQ (names.back(), "frame-000011");
  EXPECT_EQ (replay.framesDropped(), 0u);
  EXPECT_EQ (replay.framesReceived(), 12u);
  EXPECT_GE (s, 0.5) << "11 frame intervals at 20 frames/s";
  EXPECT_NE (replay.maskFile().find ("frame-000011.mask.png"), std::string::npos);
}

namespace {
std::string
liveApp ()
{
  return plc_test::appDir() + "/pcl_live_cluster_live";
}

// The numbers of the summary line "frames R received, P processed, D dropped".
bool
frameCounts (const std::string& log, long& received, long& processed, long& dropped)
{
  std::smatch m;
  const std::regex re (
      "frames ([0-9]+) received, ([0-9]+) processed, ([0-9]+) dropped");
  if (!std::regex_search (log, m, re))
    return false;
  received = std::stol (m[1]);
  processed = std::stol (m[2]);
  dropped = std::stol (m[3]);
  return true;
}

std::size_t
countFiles (const fs::path& dir, const std::string& prefix)
{
  std::size_t n = 0;
  if (fs::is_directory (dir))
    for (const auto& e : fs::directory_iterator (dir))
      n += e.path().filename().string().rfind (prefix, 0) == 0;
  return n;
}
} // namespace

// -fps 0: the replay waits for the pipeline, nothing is dropped, and the run
// is the sequence app's on the same folder: same map, same keyframe clusters.
TEST (LiveApp, ReplayWithoutDropsWritesTheSequenceAppsRunOutput)
{
  const fs::path in = sweep() / "sweep", base = sweep();
  const fs::path seq = base / "seq", live = base / "live";
  const fs::path seq_log = base / "seq.log", live_log = base / "live.log";
  ASSERT_EQ (
      plc_test::runApp ("pcl_live_cluster_sequence",
                        in.string() + " -o " + seq.string() + " -max_features 150",
                        seq_log),
      0)
      << plc_test::readFile (seq_log);
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_live",
                               in.string() + " -o " + live.string() +
                                   " -fps 0 -schedule ordered -max_features 150 "
                                   "-png_every 2",
                               live_log,
                               "env -u DISPLAY"),
             0)
      << plc_test::readFile (live_log);
  const std::string log = plc_test::readFile (live_log);
  long received = -1, processed = -1, dropped = -1;
  ASSERT_TRUE (frameCounts (log, received, processed, dropped)) << log;
  EXPECT_EQ (received, 12);
  EXPECT_EQ (processed, 12);
  EXPECT_EQ (dropped, 0);
  EXPECT_NE (log.find ("ms/frame"), std::string::npos) << log;
  EXPECT_NE (log.find ("no window"), std::string::npos) << log;
  for (const char* file :
       {"map.pcd", "map_features.csv", "timings.csv", "trajectory.csv", "frontend.csv"})
    EXPECT_TRUE (fs::exists (live / file)) << file;
  EXPECT_EQ (plc_test::readFile (live / "map_features.csv"),
             plc_test::readFile (seq / "map_features.csv"));
  EXPECT_EQ (plc_test::readFile (live / "trajectory.csv"),
             plc_test::readFile (seq / "trajectory.csv"));
  plc::SequenceRunResult a, b;
  std::string error;
  ASSERT_TRUE (plc::loadSequenceRun (seq.string(), a, &error)) << error;
  ASSERT_TRUE (plc::loadSequenceRun (live.string(), b, &error)) << error;
  EXPECT_EQ (a.clusters, b.clusters);
  EXPECT_EQ (a.keyframes, b.keyframes);
  EXPECT_GE (a.keyframes.size(), 3u);
  std::set<std::uint32_t> clusters;
  for (const auto& e : b.clusters)
    clusters.insert (e.second);
  EXPECT_GE (clusters.size(), 2u);
  std::vector<plc::FrontendRow> rows;
  EXPECT_TRUE (plc::readFrontend ((live / "frontend.csv").string(), rows, &error))
      << error;
  EXPECT_EQ (rows.size(), b.keyframes.size());
  // One overlay every second keyframe: keyframes 0, 2, 4, ...
  EXPECT_EQ (countFiles (live / "render", "overlay-"), (b.keyframes.size() + 1) / 2);
  const cv::Mat png = cv::imread (
      (live / "render" / ("overlay-" + plc::keyframeStem (0) + ".png")).string());
  EXPECT_EQ (png.cols, 320);
  EXPECT_EQ (png.rows, 240);
}

// Where a display exists (here: a private Xvfb), the overlay goes to an
// OpenCV window and no PNG is written unless asked for.
TEST (LiveApp, ShowsTheOverlayInAWindowWhereADisplayExists)
{
  plc::HeadlessDisplay display;
  std::string why;
  if (!display.ensure (&why)) {
    if (plc_test::inCI())
      FAIL() << why;
    GTEST_SKIP() << "no display and no Xvfb: " << why;
  }
  const fs::path in = sweep() / "sweep", out = sweep() / "window",
                 log_file = sweep() / "window.log";
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_live",
                               in.string() + " -o " + out.string() +
                                   " -fps 0 -max_frames 4 -max_features 150",
                               log_file),
             0)
      << plc_test::readFile (log_file);
  const std::string log = plc_test::readFile (log_file);
  EXPECT_NE (log.find ("overlay in a window"), std::string::npos) << log;
  EXPECT_EQ (countFiles (out / "render", "overlay-"), 0u);
  EXPECT_TRUE (fs::exists (out / "map_features.csv"));
}

// A pipeline slower than the camera: frames are dropped, counted, and the
// run still ends with its map.
TEST (LiveApp, ASlowPipelineDropsFramesAndCountsThem)
{
  const fs::path in = sweep() / "sweep", out = sweep() / "slow",
                 log_file = sweep() / "slow.log";
  const int rc = plc_test::runApp ("pcl_live_cluster_live",
                                   in.string() + " -o " + out.string() +
                                       " -fps 30 -delay_ms 100 -max_features 150",
                                   log_file,
                                   "env -u DISPLAY");
  const std::string log = plc_test::readFile (log_file);
  EXPECT_TRUE (rc == 0 || rc == 3) << log; // 3: too few keyframes for a map
  long received = -1, processed = -1, dropped = -1;
  ASSERT_TRUE (frameCounts (log, received, processed, dropped)) << log;
  EXPECT_EQ (received, 12);
  EXPECT_GT (dropped, 0) << log;
  EXPECT_EQ (processed + dropped, received) << log;
  EXPECT_LT (processed, 12);
  EXPECT_TRUE (fs::exists (out / "map_features.csv"));
  EXPECT_TRUE (fs::exists (out / "timings.csv"));
}

TEST (LiveApp, MaxFramesStopsTheRun)
{
  const fs::path in = sweep() / "sweep", out = sweep() / "max",
                 log_file = sweep() / "max.log";
  EXPECT_EQ (plc_test::runApp ("pcl_live_cluster_live",
                               in.string() + " -o " + out.string() +
                                   " -fps 0 -max_frames 5 -max_features 150",
                               log_file,
                               "env -u DISPLAY"),
             0)
      << plc_test::readFile (log_file);
  long received = -1, processed = -1, dropped = -1;
  ASSERT_TRUE (
      frameCounts (plc_test::readFile (log_file), received, processed, dropped));
  EXPECT_EQ (processed, 5);
  EXPECT_EQ (dropped, 0);
}

// A camera gives no pose: the front end's odometry estimates them. Here a
// replayed folder without its pose files stands in for the camera: 24 frames
// over the sweep (the 12 of sweep () move 10 cm a frame, at the odometry's
// limit).
TEST (LiveApp, FramesWithoutPosesAreTrackedByTheOdometry)
{
  const fs::path poseless = sweep() / "poseless", out = sweep() / "poseless_out",
                 log_file = sweep() / "poseless.log";
  plc::PinholeIntrinsics K = plc::syntheticDefaultIntrinsics();
  K.fx *= 0.5;
  K.fy *= 0.5;
  K.cx = 159.5;
  K.cy = 119.5;
  plc::SyntheticRenderOptions options;
  options.width = 320;
  options.height = 240;
  std::string error;
  ASSERT_TRUE (
      plc::writeSyntheticSequence (plc::SyntheticScene(),
                                   plc::makeCameraPath (plc::CameraPath::Sweep, 24),
                                   K,
                                   poseless.string(),
                                   &error,
                                   options))
      << error;
  std::size_t poses = 0;
  for (const auto& e : fs::directory_iterator (poseless))
    if (e.path().filename().string().find (".pose.txt") != std::string::npos) {
      fs::remove (e.path());
      ++poses;
    }
  ASSERT_EQ (poses, 24u);
  EXPECT_EQ (plc_test::runApp ("pcl_live_cluster_live",
                               poseless.string() + " -o " + out.string() +
                                   " -fps 0 -max_features 150",
                               log_file,
                               "env -u DISPLAY"),
             0)
      << plc_test::readFile (log_file);
  const std::string log = plc_test::readFile (log_file);
  EXPECT_NE (log.find ("Odometry: "), std::string::npos) << log;
  EXPECT_NE (log.find (" 0 refused"), std::string::npos) << log;
  long received = -1, processed = -1, dropped = -1;
  ASSERT_TRUE (frameCounts (log, received, processed, dropped));
  EXPECT_EQ (processed, received);
  // trajectory.csv names each keyframe's source frame.
  const std::string trajectory = plc_test::readFile (out / "trajectory.csv");
  EXPECT_EQ (trajectory.rfind ("keyframe,frame,", 0), 0u) << trajectory;
  EXPECT_NE (trajectory.find ("frame-000000"), std::string::npos) << trajectory;
}

// Ctrl-C (SIGINT) ends a run at the next frame, with its whole run output.
TEST (LiveApp, AnInterruptedRunStillWritesItsMap)
{
  const fs::path in = sweep() / "sweep", out = sweep() / "interrupted",
                 log_file = sweep() / "interrupted.log";
  // 12 frames at 1 frame/s take 11 s; interrupted after 4 s (room for a
  // slow start under the sanitizers).
  EXPECT_EQ (plc_test::runApp ("pcl_live_cluster_live",
                               in.string() + " -o " + out.string() +
                                   " -fps 1 -max_features 150",
                               log_file,
                               "timeout --preserve-status -s INT 4 env -u DISPLAY"),
             0)
      << plc_test::readFile (log_file);
  long received = -1, processed = -1, dropped = -1;
  const std::string log = plc_test::readFile (log_file);
  ASSERT_TRUE (frameCounts (log, received, processed, dropped)) << log;
  EXPECT_GE (processed, 2);
  EXPECT_LT (processed, 12);
  EXPECT_TRUE (fs::exists (out / "map.pcd"));
  EXPECT_TRUE (fs::exists (out / "map_features.csv"));
}

// No OpenNI2 device (this machine, CI): one line on stderr saying so, and a
// non-zero exit.
TEST (LiveApp, NoDeviceIsOneLineAndANonZeroExit)
{
  const fs::path dir = plc_test::tempDir ("live_nodevice");
  const fs::path err = dir / "stderr.txt", out = dir / "stdout.txt";
  const int rc =
      std::system ((liveApp() + " -device openni2 -o " + (dir / "o").string() + " > " +
                    out.string() + " 2> " + err.string())
                       .c_str());
  ASSERT_TRUE (WIFEXITED (rc));
  EXPECT_NE (WEXITSTATUS (rc), 0);
  const std::string text = plc_test::readFile (err);
  if (text.find ("no camera pose") != std::string::npos)
    GTEST_SKIP() << "an OpenNI2 device is connected: " << text;
  EXPECT_EQ (std::count (text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_NE (text.find ("OpenNI2"), std::string::npos) << text;
  EXPECT_NE (text.find (plc::OpenNI2FrameStream::available() ? "No devices connected"
                                                             : "no OpenNI2 support"),
             std::string::npos)
      << text;
}

TEST (LiveApp, BadInputIsNamedWithANonZeroExit)
{
  const fs::path dir = plc_test::tempDir ("live_bad");
  const fs::path log = dir / "log.txt", missing = dir / "no_such_folder";
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_live",
                               missing.string() + " -o " + (dir / "o").string(),
                               log),
             0);
  EXPECT_NE (plc_test::readFile (log).find (missing.string()), std::string::npos)
      << plc_test::readFile (log);
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_live", (dir).string(), log), 0);
  EXPECT_NE (plc_test::readFile (log).find ("-o"), std::string::npos);
  EXPECT_NE (plc_test::runApp (
                 "pcl_live_cluster_live", "-device kinect -o " + dir.string(), log),
             0);
  EXPECT_NE (plc_test::readFile (log).find ("openni2"), std::string::npos);
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_live",
                               (sweep() / "sweep").string() + " -o " +
                                   (dir / "o").string() + " -fps -3",
                               log),
             0);
}
