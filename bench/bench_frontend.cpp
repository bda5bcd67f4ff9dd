// Time per frame of the RGB-D front end (FeatureTracker) on the real 7-Scenes
// kitchen frames ($PLC_SHARED_DATA/7scenes-kitchen, default ../shared/data
// beside the project). OpenCV runs on one thread
// (cv::setNumThreads (1)): the front end must keep up with a 30 Hz 640x480
// stream (33 ms per frame) on one core.
//
//  BM_TrackInMemory   processFrame only (frames decoded beforehand);
//  BM_ReadAndTrack    PNG decoding + depth conversion + processFrame;
//  BM_ReadOnly        the reader alone.
// Counters: "ms_per_frame" is the mean wall time per frame, "cpu_ms_per_frame"
// the mean CPU time of the benchmark thread per frame (the honest figure when
// other processes share the cores).
#include <pcl/console/print.h>

#include <opencv2/core.hpp>

#include <benchmark/benchmark.h>
#include <pcl_live_cluster/frontend/feature_tracker.h>
#include <pcl_live_cluster/frontend/rgbd_sequence.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <vector>

using namespace pcl::live_cluster;

namespace {
std::string
kitchenDir ()
{
  // PLC_SHARED_DATA when set, else ../shared/data beside the project.
  const char* env = std::getenv ("PLC_SHARED_DATA");
  const std::filesystem::path data =
      env && *env
          ? std::filesystem::path (env)
          : std::filesystem::path (PLC_BENCH_SOURCE_DIR) / ".." / "shared" / "data";
  return (data / "7scenes-kitchen").lexically_normal().string();
}

double
threadCpuSeconds ()
{
  timespec ts;
  clock_gettime (CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double> (ts.tv_sec) + 1e-9 * static_cast<double> (ts.tv_nsec);
}

std::unique_ptr<RgbdSequence> g_seq;
std::vector<RgbdFrame> g_frames;

void
setCounters (benchmark::State& state,
             std::size_t frames,
             double seconds,
             double cpu_seconds)
{
  state.counters["ms_per_frame"] =
      benchmark::Counter (1e3 * seconds / static_cast<double> (frames));
  state.counters["cpu_ms_per_frame"] =
      benchmark::Counter (1e3 * cpu_seconds / static_cast<double> (frames));
  state.counters["frames"] = static_cast<double> (frames);
}

void
BM_TrackInMemory (benchmark::State& state)
{
  std::size_t frames = 0, keyframes = 0, features = 0;
  double seconds = 0.0, cpu = 0.0;
  for (auto _ : state) {
    FeatureTracker tracker;
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpuSeconds();
    for (const auto& f : g_frames) {
      TrackerKeyframe kf;
      if (tracker.processFrame (f, &kf) == FeatureTracker::FrameStatus::Keyframe) {
        ++keyframes;
        features += kf.size();
      }
      ++frames;
    }
    seconds +=
        std::chrono::duration<double> (std::chrono::steady_clock::now() - t0).count();
    cpu += threadCpuSeconds() - c0;
  }
  setCounters (state, frames, seconds, cpu);
  state.counters["keyframes_per_run"] =
      static_cast<double> (keyframes) / static_cast<double> (state.iterations());
  state.counters["features_per_keyframe"] =
      keyframes ? static_cast<double> (features) / keyframes : 0.0;
}

void
BM_ReadAndTrack (benchmark::State& state)
{
  std::size_t frames = 0;
  double seconds = 0.0, cpu = 0.0;
  for (auto _ : state) {
    FeatureTracker tracker;
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpuSeconds();
    for (std::size_t i = 0; i < g_seq->size(); ++i) {
      RgbdFrame f;
      if (!g_seq->read (i, f)) {
        state.SkipWithError ("read failed");
        return;
      }
      TrackerKeyframe kf;
      tracker.processFrame (f, &kf);
      ++frames;
    }
    seconds +=
        std::chrono::duration<double> (std::chrono::steady_clock::now() - t0).count();
    cpu += threadCpuSeconds() - c0;
  }
  setCounters (state, frames, seconds, cpu);
}

void
BM_ReadOnly (benchmark::State& state)
{
  std::size_t frames = 0;
  double seconds = 0.0, cpu = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpuSeconds();
    for (std::size_t i = 0; i < g_seq->size(); ++i) {
      RgbdFrame f;
      g_seq->read (i, f);
      benchmark::DoNotOptimize (f.depth_m.data);
      ++frames;
    }
    seconds +=
        std::chrono::duration<double> (std::chrono::steady_clock::now() - t0).count();
    cpu += threadCpuSeconds() - c0;
  }
  setCounters (state, frames, seconds, cpu);
}
} // namespace

int
main (int argc, char** argv)
{
  benchmark::Initialize (&argc, argv);
  const std::string dir = kitchenDir();
  if (!std::filesystem::exists (dir)) {
    std::printf ("bench_frontend: %s not found; skipping (the benchmark needs the real "
                 "kitchen frames)\n",
                 dir.c_str());
    return 0;
  }
  std::string error;
  g_seq = RgbdSequence::open (dir, &error);
  if (!g_seq) {
    std::printf ("bench_frontend: cannot open %s: %s\n", dir.c_str(), error.c_str());
    return 1;
  }
  for (std::size_t i = 0; i < g_seq->size(); ++i) {
    RgbdFrame f;
    if (!g_seq->read (i, f, &error)) {
      std::printf ("bench_frontend: %s\n", error.c_str());
      return 1;
    }
    g_frames.push_back (std::move (f));
  }
  cv::setNumThreads (1);
  std::printf ("bench_frontend: %zu frames of %s, OpenCV threads: %d\n",
               g_frames.size(),
               dir.c_str(),
               cv::getNumThreads());
  benchmark::RegisterBenchmark ("BM_TrackInMemory", BM_TrackInMemory)
      ->Unit (benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark ("BM_ReadAndTrack", BM_ReadAndTrack)
      ->Unit (benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark ("BM_ReadOnly", BM_ReadOnly)
      ->Unit (benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
