// Frames per second of the live front end on RGB-D input without poses:
// RgbdOdometry + FeatureTracker + the keyframe stage (LiveClustering, its
// global stage on its own thread), against the same with the sequence's
// poses, on the first 100 frames of the 7-Scenes kitchen-long sequence
// ($PLC_SHARED_DATA/7scenes-kitchen-long, default ../shared/data beside the
// project), decoded beforehand. OpenCV runs on one thread.
//
//  BM_Posed      tracking + keyframe stage, the sequence's poses;
//  BM_Unposed    odometry + tracking + keyframe stage (poses withheld);
//  BM_Odometry   the odometry alone.
// Counters: "fps" frames per second (wall), "cpu_ms_per_frame" the CPU time
// of the benchmark thread per frame; BM_Unposed's "vs_posed" is its fps over
// BM_Posed's of the same run (the posed one runs first).
#include <pcl/console/print.h>

#include <opencv2/core.hpp>

#include <benchmark/benchmark.h>
#include <pcl_live_cluster/frontend/feature_tracker.h>
#include <pcl_live_cluster/frontend/rgbd_odometry.h>
#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <pcl_live_cluster/sequence/live_clustering.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <vector>

using namespace pcl::live_cluster;

namespace {
constexpr std::size_t kFrames = 100;

std::string
kitchenDir ()
{
  const char* env = std::getenv ("PLC_SHARED_DATA");
  const std::filesystem::path data =
      env && *env
          ? std::filesystem::path (env)
          : std::filesystem::path (PLC_BENCH_SOURCE_DIR) / ".." / "shared" / "data";
  return (data / "7scenes-kitchen-long").lexically_normal().string();
}

double
threadCpuSeconds ()
{
  timespec ts;
  clock_gettime (CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double> (ts.tv_sec) + 1e-9 * static_cast<double> (ts.tv_nsec);
}

std::vector<RgbdFrame> g_frames;
double g_posed_fps = 0.0;

/** Runs the front end over the frames; \a odometry withholds the poses. */
void
run (benchmark::State& state, bool odometry, bool track)
{
  std::size_t frames = 0, keyframes = 0;
  double seconds = 0.0, cpu = 0.0;
  for (auto _ : state) {
    FeatureTracker tracker;
    RgbdOdometry estimator;
    LiveClustering<pcl::PointXYZRGBL> live;
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpuSeconds();
    for (const auto& source : g_frames) {
      RgbdFrame f = source; // shares the images
      if (odometry) {
        Eigen::Isometry3d pose;
        if (!estimator.track (f.bgr, f.depth_m, f.K, pose))
          continue;
        f.camera_to_world = pose;
      }
      ++frames;
      if (!track)
        continue;
      TrackerKeyframe tkf;
      if (tracker.processFrame (f, &tkf) != FeatureTracker::FrameStatus::Keyframe)
        continue;
      Keyframe<pcl::PointXYZRGBL> kf;
      kf.cloud = tkf.cloud;
      kf.ids = tkf.ids;
      kf.image = tkf.bgr;
      kf.intrinsics = tkf.K;
      live.addKeyframe (kf);
      ++keyframes;
    }
    seconds +=
        std::chrono::duration<double> (std::chrono::steady_clock::now() - t0).count();
    cpu += threadCpuSeconds() - c0;
    live.flush();
  }
  const double fps = static_cast<double> (frames) / seconds;
  state.counters["fps"] = fps;
  state.counters["cpu_ms_per_frame"] = 1e3 * cpu / static_cast<double> (frames);
  state.counters["keyframes"] =
      static_cast<double> (keyframes) / static_cast<double> (state.iterations());
  if (track && !odometry)
    g_posed_fps = fps;
  if (track && odometry && g_posed_fps > 0.0)
    state.counters["vs_posed"] = fps / g_posed_fps;
}

void
BM_Posed (benchmark::State& state)
{
  run (state, false, true);
}
void
BM_Unposed (benchmark::State& state)
{
  run (state, true, true);
}
void
BM_Odometry (benchmark::State& state)
{
  run (state, true, false);
}
} // namespace

int
main (int argc, char** argv)
{
  benchmark::Initialize (&argc, argv);
  const std::string dir = kitchenDir();
  if (!std::filesystem::exists (dir)) {
    std::printf ("bench_odometry: %s not found; skipping (the benchmark needs the "
                 "real kitchen frames)\n",
                 dir.c_str());
    return 0;
  }
  std::string error;
  auto seq = RgbdSequence::open (dir, &error);
  if (!seq) {
    std::printf ("bench_odometry: cannot open %s: %s\n", dir.c_str(), error.c_str());
    return 1;
  }
  for (std::size_t i = 0; i < seq->size() && i < kFrames; ++i) {
    RgbdFrame f;
    if (!seq->read (i, f, &error)) {
      std::printf ("bench_odometry: %s\n", error.c_str());
      return 1;
    }
    g_frames.push_back (std::move (f));
  }
  cv::setNumThreads (1);
  pcl::console::setVerbosityLevel (pcl::console::L_ERROR);
  std::printf ("bench_odometry: %zu frames of %s\n", g_frames.size(), dir.c_str());
  for (const auto& [name, fn] :
       {std::pair<const char*, void (*) (benchmark::State&)> ("BM_Posed", BM_Posed),
        {"BM_Unposed", BM_Unposed},
        {"BM_Odometry", BM_Odometry}})
    benchmark::RegisterBenchmark (name, fn)
        ->Unit (benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations (3);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
