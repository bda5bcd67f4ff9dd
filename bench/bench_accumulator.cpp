/*
 * Cost of the sequence-stage bookkeeping as the map grows: adding one
 * 300-feature keyframe to a CooccurrenceAccumulator holding 2 000, 20 000 and
 * 200 000 features (the per-keyframe cost must not grow with the map), the
 * memory per stored pair, graph () / save () / load () of the whole map, and
 * FeatureAssociation's per-keyframe kd-tree rebuild + search.
 *
 * The maps are built once per size (sliding window of 300 consecutive ids,
 * stride 100: every feature is seen in 3 keyframes, ~400 neighbours each).
 */
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <pcl_live_cluster/sequence/cooccurrence_accumulator.h>
#include <pcl_live_cluster/sequence/feature_association.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <string>

using pcl::live_cluster::AssociationMap;
using pcl::live_cluster::CooccurrenceAccumulator;

namespace {
constexpr int KEYFRAME = 300;
constexpr int STRIDE = 100;

std::size_t
heapBytes ()
{
  const struct mallinfo2 mi = ::mallinfo2();
  return mi.uordblks + mi.hblkhd;
}

int
labelOf (std::uint64_t id, std::mt19937& rng)
{
  // clusters of ~25 consecutive features, 10 % of the labels perturbed
  return std::uniform_int_distribution<int> (0, 9) (rng) == 0
             ? 1000 + static_cast<int> (rng() % 7)
             : static_cast<int> (id / 25);
}

struct BuiltMap {
  CooccurrenceAccumulator acc;
  std::uint64_t next_id = 0; // first id not in the map
  double heap_bytes = 0.0;   // heap growth while building (mallinfo2)
  double built_pairs = 0.0;  // pairs when the map was built
};

BuiltMap&
mapOfSize (std::uint64_t features)
{
  static std::map<std::uint64_t, std::unique_ptr<BuiltMap>> cache;
  auto& slot = cache[features];
  if (slot)
    return *slot;
  slot.reset (new BuiltMap);
  std::mt19937 rng (42);
  const std::size_t before = heapBytes();
  std::vector<std::uint64_t> ids (KEYFRAME);
  std::vector<int> labels (KEYFRAME);
  for (std::uint64_t start = 0; start + KEYFRAME <= features; start += STRIDE) {
    for (int i = 0; i < KEYFRAME; ++i) {
      ids[i] = start + static_cast<std::uint64_t> (i);
      labels[i] = labelOf (ids[i], rng);
    }
    slot->acc.addKeyframe (ids, labels);
  }
  slot->heap_bytes = static_cast<double> (heapBytes() - before);
  slot->built_pairs = static_cast<double> (slot->acc.numPairs());
  slot->next_id = features;
  return *slot;
}

void
mapCounters (benchmark::State& state, const BuiltMap& m)
{
  const double pairs = static_cast<double> (m.acc.numPairs());
  state.counters["features"] = static_cast<double> (m.acc.numFeatures());
  state.counters["pairs"] = pairs;
  state.counters["table_B/pair"] = static_cast<double> (m.acc.pairTableBytes()) / pairs;
  state.counters["est_B/pair"] = static_cast<double> (m.acc.memoryBytes()) / pairs;
  // measured once, on the freshly built map (all heap of the accumulator)
  state.counters["heap_B/pair"] = m.heap_bytes / m.built_pairs;
}

/** A 300-feature keyframe revisiting a random window of existing features
 * (every pair already stored or close to it: lookups and increments). */
void
BM_AddKeyframe_Revisit (benchmark::State& state)
{
  BuiltMap& m = mapOfSize (static_cast<std::uint64_t> (state.range (0)));
  std::mt19937 rng (7);
  std::vector<std::uint64_t> ids (KEYFRAME);
  std::vector<int> labels (KEYFRAME);
  for (auto _ : state) {
    state.PauseTiming();
    const std::uint64_t start = rng() % (m.next_id - KEYFRAME);
    for (int i = 0; i < KEYFRAME; ++i) {
      ids[i] = start + static_cast<std::uint64_t> (i);
      labels[i] = labelOf (ids[i], rng);
    }
    state.ResumeTiming();
    benchmark::DoNotOptimize (m.acc.addKeyframe (ids, labels));
  }
  mapCounters (state, m);
}

/** A 300-feature keyframe with 270 revisited and 30 new features (the map
 * grows by 30 features per iteration; fixed 200 iterations). */
void
BM_AddKeyframe_30New (benchmark::State& state)
{
  BuiltMap& m = mapOfSize (static_cast<std::uint64_t> (state.range (0)));
  std::mt19937 rng (8);
  std::vector<std::uint64_t> ids (KEYFRAME);
  std::vector<int> labels (KEYFRAME);
  for (auto _ : state) {
    state.PauseTiming();
    const std::uint64_t start = rng() % (state.range (0) - KEYFRAME);
    for (int i = 0; i < KEYFRAME; ++i) {
      ids[i] = i < 270 ? start + static_cast<std::uint64_t> (i) : m.next_id++;
      labels[i] = labelOf (ids[i], rng);
    }
    state.ResumeTiming();
    benchmark::DoNotOptimize (m.acc.addKeyframe (ids, labels));
  }
  mapCounters (state, m);
}

/** graph () of the whole map (the input of the background MCL stage). */
void
BM_Graph (benchmark::State& state)
{
  BuiltMap& m = mapOfSize (static_cast<std::uint64_t> (state.range (0)));
  std::size_t edges = 0;
  for (auto _ : state) {
    const auto g = m.acc.graph();
    edges = static_cast<std::size_t> (g.probabilities.nonZeros()) / 2;
    benchmark::DoNotOptimize (g.ids.data());
  }
  state.counters["edges"] = static_cast<double> (edges);
  mapCounters (state, m);
}

/** Atomic checkpoint (write .tmp, fsync, rename, fsync dir) and load. */
void
BM_SaveLoad (benchmark::State& state)
{
  BuiltMap& m = mapOfSize (static_cast<std::uint64_t> (state.range (0)));
  const std::string path =
      "/tmp/bench_accumulator_" + std::to_string (::getpid()) + ".plcc";
  double save_s = 0, load_s = 0, bytes = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!m.acc.save (path))
      state.SkipWithError ("save failed");
    const auto t1 = std::chrono::steady_clock::now();
    CooccurrenceAccumulator loaded;
    if (!loaded.load (path))
      state.SkipWithError ("load failed");
    const auto t2 = std::chrono::steady_clock::now();
    save_s += std::chrono::duration<double> (t1 - t0).count();
    load_s += std::chrono::duration<double> (t2 - t1).count();
    FILE* f = std::fopen (path.c_str(), "rb");
    if (f) {
      std::fseek (f, 0, SEEK_END);
      bytes = static_cast<double> (std::ftell (f));
      std::fclose (f);
    }
  }
  std::remove (path.c_str());
  const double n = static_cast<double> (state.iterations());
  state.counters["save_ms"] = 1e3 * save_s / n;
  state.counters["load_ms"] = 1e3 * load_s / n;
  state.counters["file_MB"] = bytes / 1e6;
  mapCounters (state, m);
}

/** FeatureAssociation on a map of M features: local pre-selection, kd-tree
 * rebuild and 300 radius searches (the map is restored from a synthetic
 * serialize () blob; the keyframe revisits 270 features and adds 30). */
void
BM_Associate (benchmark::State& state)
{
  const std::uint64_t M = static_cast<std::uint64_t> (state.range (0));
  // features on a jittered 3D grid, 10 cm apart, in front of the camera
  std::vector<std::uint8_t> blob;
  const auto put = [&blob] (std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i)
      blob.push_back (static_cast<std::uint8_t> (v >> (8 * i)));
  };
  const auto putd = [&put] (double d) {
    std::uint64_t v;
    std::memcpy (&v, &d, 8);
    put (v, 8);
  };
  const char magic[8] = {'P', 'L', 'C', 'F', 'A', 'M', 'A', 'P'};
  blob.assign (magic, magic + 8);
  put (1, 4);
  put (M, 8);
  put (M, 8);
  const std::uint64_t side = 100;
  std::vector<Eigen::Vector3d> grid (M);
  for (std::uint64_t k = 0; k < M; ++k) {
    grid[k] = Eigen::Vector3d (0.1 * static_cast<double> (k % side) - 5.0,
                               0.1 * static_cast<double> ((k / side) % side) - 5.0,
                               2.0 + 0.1 * static_cast<double> (k / (side * side)));
    put (k, 8);
    put (1, 4);
    for (int c = 0; c < 3; ++c)
      putd (grid[k][c]);
  }
  AssociationMap base;
  if (!base.deserialize (blob, 0, nullptr, nullptr)) {
    state.SkipWithError ("deserialize failed");
    return;
  }
  std::mt19937 rng (3);
  std::normal_distribution<double> noise (0.0, 0.002);
  double tree_ms = 0.0, local = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    AssociationMap map = base;
    std::vector<Eigen::Vector3d> points;
    const std::uint64_t start = rng() % (M - 270);
    for (int i = 0; i < 270; ++i)
      points.push_back (grid[start + static_cast<std::uint64_t> (i)] +
                        Eigen::Vector3d (noise (rng), noise (rng), noise (rng)));
    // 30 more features: far away (the keyframe's bounding box then covers
    // the whole map: worst case of the local pre-selection) or next to the
    // revisited ones (a compact keyframe)
    for (int i = 0; i < 30; ++i)
      points.push_back (state.range (1) ? Eigen::Vector3d (20.0 + i, 0.0, 3.0)
                                        : grid[start + static_cast<std::uint64_t> (i)] +
                                              Eigen::Vector3d (0.05, 0.05, 0.0));
    state.ResumeTiming();
    benchmark::DoNotOptimize (map.associate (points, Eigen::Vector3d (0, 0, 0)));
    tree_ms += map.stats().tree_build_ms;
    local += static_cast<double> (map.stats().local_map);
  }
  state.counters["local_map"] = local / static_cast<double> (state.iterations());
  state.counters["tree_build_ms"] = tree_ms / static_cast<double> (state.iterations());
  state.counters["map_features"] = static_cast<double> (M);
}
} // namespace

BENCHMARK (BM_AddKeyframe_Revisit)
    ->Arg (2000)
    ->Arg (20000)
    ->Arg (200000)
    ->Unit (benchmark::kMillisecond);
BENCHMARK (BM_AddKeyframe_30New)
    ->Arg (2000)
    ->Arg (20000)
    ->Arg (200000)
    ->Iterations (200)
    ->Unit (benchmark::kMillisecond);
BENCHMARK (BM_Graph)->Arg (2000)->Arg (20000)->Arg (200000)->Iterations (2)->Unit (
    benchmark::kMillisecond);
BENCHMARK (BM_SaveLoad)
    ->Arg (2000)
    ->Arg (20000)
    ->Arg (200000)
    ->Iterations (2)
    ->Unit (benchmark::kMillisecond);
BENCHMARK (BM_Associate)
    ->ArgNames ({"map", "spread"})
    ->Args ({2000, 0})
    ->Args ({20000, 0})
    ->Args ({200000, 0})
    ->Args ({2000, 1})
    ->Args ({20000, 1})
    ->Args ({200000, 1})
    ->Unit (benchmark::kMillisecond);

BENCHMARK_MAIN();
