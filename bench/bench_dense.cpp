// pcl_live_cluster_bench_dense: time of the whole dense keyframe stage
// (issue 6 target: at most a tenth of LCCP's time, <= 20 ms per keyframe,
// features included), against supervoxels + LCCP on the same frames in the
// same run, so that the ratio holds on a loaded machine.
//
// Frames: the organized labelled mOSD learn scenes (../shared/data/mosd-learn,
// or PLC_MOSD_DIR) when present, else one synthetic 640x480 tabletop frame;
// the label says which. One iteration processes every frame once; the
// counters give the mean per frame and per step.
#include <pcl/common/time.h>

#include <benchmark/benchmark.h>
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>
#include <pcl_live_cluster/keyframe/extensions/lccp_keyframe_segmenter.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace plc = pcl::live_cluster;
using PointT = pcl::PointXYZRGBL;
using Cloud = pcl::PointCloud<PointT>;

namespace {
struct Frames {
  std::vector<Cloud::Ptr> clouds;
  std::string source;
};

const Frames&
frames ()
{
  static Frames f;
  if (!f.clouds.empty())
    return f;
  const char* env = std::getenv ("PLC_MOSD_DIR");
  const std::filesystem::path dir = env ? std::filesystem::path (env)
                                        : std::filesystem::path (PLC_BENCH_SOURCE_DIR) /
                                              ".." / "shared" / "data" / "mosd-learn";
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory (dir))
    for (const auto& e : std::filesystem::directory_iterator (dir))
      if (e.path().extension() == ".pcd")
        files.push_back (e.path());
  std::sort (files.begin(), files.end());
  for (const auto& file : files) {
    Cloud::Ptr c (new Cloud);
    plc::KeyframeFileInfo info;
    std::string error;
    if (plc::loadKeyframePCD (file.string(), *c, info, error) && c->height > 1)
      f.clouds.push_back (c);
  }
  if (!f.clouds.empty()) {
    f.source = "mOSD " + std::to_string (f.clouds.size()) + " scenes";
    return f;
  }
  // No real data: the first keyframe of the generated tabletop orbit.
  const plc::SyntheticScene scene;
  plc::SyntheticFrame frame;
  scene.render (plc::makeCameraPath (plc::CameraPath::Orbit, 2).front(),
                plc::syntheticDefaultIntrinsics(),
                frame);
  Cloud::Ptr c (new Cloud);
  plc::syntheticFrameToCloud (frame, *c);
  f.clouds.push_back (c);
  f.source = "synthetic 640x480 frame";
  return f;
}

void
BM_DenseKeyframeStage (benchmark::State& state)
{
  const Frames& f = frames();
  plc::KeyframeClustering<PointT> kc;
  kc.setParameters (plc::KeyframeClusteringParameters::dense());
  plc::FeatureDetectionParameters detection;
  double detect = 0, hist = 0, dist = 0, ms = 0, agg = 0;
  std::size_t clusters_found = 0;
  for (auto _ : state)
    for (const auto& cloud : f.clouds) {
      pcl::StopWatch sw;
      pcl::IndicesPtr features (
          new pcl::Indices (plc::detectOrganizedFeatures (*cloud, detection)));
      detect += sw.getTime();
      kc.setInputCloud (cloud);
      kc.setIndices (features);
      std::vector<pcl::PointIndices> clusters;
      kc.extract (clusters);
      benchmark::DoNotOptimize (clusters.data());
      const auto& t = kc.getTimings();
      hist += t.histograms_ms;
      dist += t.distances_ms;
      ms += t.medoid_shift_ms;
      agg += t.agglomeration_ms;
      clusters_found += clusters.size();
    }
  const double n =
      static_cast<double> (state.iterations()) * static_cast<double> (f.clouds.size());
  state.counters["frame_ms"] = (detect + hist + dist + ms + agg) / n;
  state.counters["detect_ms"] = detect / n;
  state.counters["hist_ms"] = hist / n;
  state.counters["dist_edge_ms"] = dist / n;
  state.counters["medoid_ms"] = ms / n;
  state.counters["agg_ms"] = agg / n;
  state.counters["clusters"] = static_cast<double> (clusters_found) / n;
  state.SetLabel (f.source);
}

void
BM_LccpKeyframeStage (benchmark::State& state)
{
  const Frames& f = frames();
  plc::LccpKeyframeSegmenter<PointT> lccp;
  plc::FeatureDetectionParameters detection;
  double total = 0;
  for (auto _ : state)
    for (const auto& cloud : f.clouds) {
      pcl::StopWatch sw;
      pcl::IndicesPtr features (
          new pcl::Indices (plc::detectOrganizedFeatures (*cloud, detection)));
      lccp.setInputCloud (cloud);
      lccp.setIndices (features);
      std::vector<pcl::PointIndices> clusters;
      lccp.extract (clusters);
      benchmark::DoNotOptimize (clusters.data());
      total += sw.getTime();
    }
  state.counters["frame_ms"] = total / (static_cast<double> (state.iterations()) *
                                        static_cast<double> (f.clouds.size()));
  state.SetLabel (f.source);
}
} // namespace

BENCHMARK (BM_DenseKeyframeStage)->Unit (benchmark::kMillisecond)->MinTime (2.0);
BENCHMARK (BM_LccpKeyframeStage)->Unit (benchmark::kMillisecond)->Iterations (1);

BENCHMARK_MAIN();
