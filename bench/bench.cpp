// pcl_live_cluster_bench: time of the single keyframe stage (paper section
// 2.1, Figure 6 left) at 100, 300 and 1000 features, whole and step by step.
//
// Features come from a real organized Kinect scene (mOSD learn0, GFTT on its
// image) when ../shared/data is there, else from a synthetic tabletop-like
// keyframe (clumps of features with colours and depths), said in the output.
#include <benchmark/benchmark.h>
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/appearance.h>
#include <pcl_live_cluster/keyframe/feature_similarity.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>
#include <pcl_live_cluster/keyframe/medoid_shift.h>
#include <pcl_live_cluster/keyframe/min_max_cut_agglomeration.h>
#include <pcl_live_cluster/keyframe/relative_distance.h>

#include <filesystem>
#include <map>
#include <random>

namespace plc = pcl::live_cluster;
using Cloud = pcl::PointCloud<pcl::PointXYZRGBL>;

namespace {
struct Keyframe {
  Cloud::Ptr cloud{new Cloud};
  pcl::IndicesPtr features{new pcl::Indices};
  std::string source;
};

// A synthetic organized 640x480 frame: a table plane and 6 boxes at
// different depths, each with its own textured colour.
Cloud::Ptr
syntheticFrame ()
{
  Cloud::Ptr c (new Cloud (640, 480));
  std::mt19937 rng (1);
  std::uniform_int_distribution<int> noise (-40, 40);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      auto& p = (*c) (u, v);
      const int obj = (u / 160) + 4 * (v > 300 ? 1 : 0);
      const float z =
          1.0f + 0.25f * static_cast<float> (obj % 4) + (v > 300 ? 0.6f : 0.0f);
      p.z = z;
      p.x = (static_cast<float> (u) - 320.0f) / 525.0f * z;
      p.y = (static_cast<float> (v) - 240.0f) / 525.0f * z;
      const bool stripe = ((u / 6) + (v / 9)) % 2 == 0;
      auto ch = [&] (int base) {
        return static_cast<std::uint8_t> (
            std::clamp (base + noise (rng) + (stripe ? 50 : -50), 0, 255));
      };
      p.r = ch (40 + 30 * obj);
      p.g = ch (200 - 25 * obj);
      p.b = ch (obj % 2 ? 200 : 60);
      p.label = static_cast<std::uint32_t> (obj);
    }
  return c;
}

const Keyframe&
keyframe (int n)
{
  static std::map<int, Keyframe> cache;
  auto it = cache.find (n);
  if (it != cache.end())
    return it->second;
  Keyframe k;
  const std::filesystem::path real = std::filesystem::path (PLC_BENCH_SOURCE_DIR) /
                                     ".." / "shared" / "data" / "mosd-learn" /
                                     "learn33.pcd";
  plc::KeyframeFileInfo info;
  std::string error;
  if (std::filesystem::exists (real) &&
      plc::loadKeyframePCD (real.string(), *k.cloud, info, error))
    k.source = "mOSD learn33";
  else {
    k.cloud = syntheticFrame();
    k.source = "synthetic 640x480 frame";
  }
  plc::FeatureDetectionParameters d;
  d.max_features = n;
  d.min_distance = 3.0;
  d.quality_level = 0.001;
  *k.features = plc::detectOrganizedFeatures (*k.cloud, d);
  return cache.emplace (n, k).first->second;
}

void
setCounters (benchmark::State& state, const Keyframe& k)
{
  state.counters["features"] = static_cast<double> (k.features->size());
  state.SetLabel (k.source);
}

void
BM_KeyframeClustering (benchmark::State& state)
{
  const Keyframe& k = keyframe (static_cast<int> (state.range (0)));
  plc::KeyframeClustering<pcl::PointXYZRGBL> kc;
  kc.setInputCloud (k.cloud);
  kc.setIndices (k.features);
  std::vector<pcl::PointIndices> clusters;
  plc::KeyframeClusteringTimings sum;
  for (auto _ : state) {
    kc.extract (clusters);
    benchmark::DoNotOptimize (clusters.data());
    const auto& t = kc.getTimings();
    sum.histograms_ms += t.histograms_ms;
    sum.distances_ms += t.distances_ms;
    sum.medoid_shift_ms += t.medoid_shift_ms;
    sum.agglomeration_ms += t.agglomeration_ms;
  }
  const double runs = static_cast<double> (state.iterations());
  state.counters["hist_ms"] = sum.histograms_ms / runs;
  state.counters["dist_ms"] = sum.distances_ms / runs;
  state.counters["ms_ms"] = sum.medoid_shift_ms / runs;
  state.counters["agg_ms"] = sum.agglomeration_ms / runs;
  setCounters (state, k);
  state.counters["clusters"] = static_cast<double> (clusters.size());
  state.counters["modes"] = static_cast<double> (kc.getMedoidShiftClusters().size());
}

// The steps, on the matrices of the same keyframe.
struct Prepared {
  plc::HistogramMatrix hists;
  Eigen::Matrix3Xf points;
  Eigen::Vector3f centre;
  Eigen::MatrixXf distance, similarity;
  plc::MedoidShiftResult ms;
};

const Prepared&
prepared (int n)
{
  static std::map<int, Prepared> cache;
  auto it = cache.find (n);
  if (it != cache.end())
    return it->second;
  const Keyframe& k = keyframe (n);
  plc::KeyframeClustering<pcl::PointXYZRGBL> kc;
  kc.setInputCloud (k.cloud);
  kc.setIndices (k.features);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  Prepared p;
  const auto& f = kc.getFeatureIndices();
  p.hists = plc::HistogramMatrix::Zero (static_cast<Eigen::Index> (f.size()), 48);
  p.points.resize (3, static_cast<Eigen::Index> (f.size()));
  for (std::size_t i = 0; i < f.size(); ++i)
    p.points.col (static_cast<Eigen::Index> (i)) = (*k.cloud)[f[i]].getVector3fMap();
  p.centre = k.cloud->sensor_origin_.head<3>();
  p.distance = kc.getDistanceMatrix();
  p.similarity = kc.getSimilarityMatrix();
  p.ms = kc.getMedoidShift();
  return cache.emplace (n, p).first->second;
}

void
BM_Histograms (benchmark::State& state)
{
  const Keyframe& k = keyframe (static_cast<int> (state.range (0)));
  plc::HistogramParameters params;
  const int width = static_cast<int> (k.cloud->width);
  plc::HistogramMatrix h (static_cast<Eigen::Index> (k.features->size()), 48);
  for (auto _ : state) {
    h.setZero();
    for (std::size_t i = 0; i < k.features->size(); ++i) {
      const int idx = (*k.features)[i];
      plc::accumulatePatch (
          idx % width,
          idx / width,
          width,
          static_cast<int> (k.cloud->height),
          params,
          [&] (int x, int y, std::uint8_t& r, std::uint8_t& g, std::uint8_t& b) {
            const auto& q = (*k.cloud) (x, y);
            r = q.r;
            g = q.g;
            b = q.b;
          },
          h.row (static_cast<Eigen::Index> (i)).data());
    }
    plc::normalizeHistograms (h);
    benchmark::DoNotOptimize (h.data());
  }
  setCounters (state, k);
}

void
BM_ChiSquaredMatrix (benchmark::State& state)
{
  const Prepared& p = prepared (static_cast<int> (state.range (0)));
  plc::HistogramMatrix h =
      plc::HistogramMatrix::Random (p.points.cols(), 48).cwiseAbs();
  plc::normalizeHistograms (h);
  Eigen::MatrixXf d (h.rows(), h.rows());
  for (auto _ : state) {
    plc::chiSquaredDistanceMatrix (h, d);
    benchmark::DoNotOptimize (d.data());
  }
  setCounters (state, keyframe (static_cast<int> (state.range (0))));
}

void
BM_RelativeDistanceAndSimilarity (benchmark::State& state)
{
  const Prepared& p = prepared (static_cast<int> (state.range (0)));
  const Eigen::MatrixXf d_rgb = p.distance.cwiseSqrt() * 0.1f;
  const auto n = p.points.cols();
  Eigen::MatrixXf d (n, n), s (n, n);
  for (auto _ : state) {
    plc::relativeSquaredDistanceMatrix (p.points, p.centre, d);
    plc::computePairwiseSimilarity (d_rgb, d, plc::SimilarityParameters(), d, s);
    benchmark::DoNotOptimize (s.data());
  }
  setCounters (state, keyframe (static_cast<int> (state.range (0))));
}

void
BM_MedoidShift (benchmark::State& state)
{
  const Prepared& p = prepared (static_cast<int> (state.range (0)));
  Eigen::MatrixXf work (p.distance.rows(), p.distance.rows());
  for (auto _ : state)
    benchmark::DoNotOptimize (
        plc::medoidShift (p.distance, p.similarity, work).labels.data());
  setCounters (state, keyframe (static_cast<int> (state.range (0))));
}

void
BM_Agglomeration (benchmark::State& state)
{
  const Prepared& p = prepared (static_cast<int> (state.range (0)));
  for (auto _ : state)
    benchmark::DoNotOptimize (
        plc::agglomerateMinMaxCut (p.similarity,
                                   p.distance,
                                   p.ms.labels,
                                   static_cast<int> (p.ms.modes.size()),
                                   5.0)
            .labels.data());
  setCounters (state, keyframe (static_cast<int> (state.range (0))));
  state.counters["modes"] = static_cast<double> (p.ms.modes.size());
}
} // namespace

BENCHMARK (BM_KeyframeClustering)
    ->Arg (100)
    ->Arg (300)
    ->Arg (1000)
    ->Unit (benchmark::kMillisecond);
BENCHMARK (BM_Histograms)
    ->Arg (100)
    ->Arg (300)
    ->Arg (1000)
    ->Unit (benchmark::kMillisecond);
BENCHMARK (BM_ChiSquaredMatrix)
    ->Arg (100)
    ->Arg (300)
    ->Arg (1000)
    ->Unit (benchmark::kMillisecond);
BENCHMARK (BM_RelativeDistanceAndSimilarity)
    ->Arg (100)
    ->Arg (300)
    ->Arg (1000)
    ->Unit (benchmark::kMillisecond);
BENCHMARK (BM_MedoidShift)
    ->Arg (100)
    ->Arg (300)
    ->Arg (1000)
    ->Unit (benchmark::kMillisecond);
BENCHMARK (BM_Agglomeration)
    ->Arg (100)
    ->Arg (300)
    ->Arg (1000)
    ->Unit (benchmark::kMillisecond);

BENCHMARK_MAIN();
