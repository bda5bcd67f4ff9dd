/*
 * The global stage as the map grows: per keyframe, the from-scratch MCL of
 * the whole co-occurrence graph against IncrementalMarkovClustering (the
 * region the keyframe changed, a whole-graph refresh every R keyframes), with
 * the ARI between the two at checkpoints.
 *
 *   pcl_live_cluster_bench_global --replay OUTDIR [--refresh R] [--check M]
 *       replays the keyframes/NAME.csv files of a pcl_live_cluster_sequence run
 *   pcl_live_cluster_bench_global --stream K [--seed S] [--refresh R] [--check M]
 *       a generated stream of K keyframes (makeKeyframeStream)
 *
 * Without those options it is a Google Benchmark program: BM_FullMcl and
 * BM_IncrementalUpdate on the last keyframe of a 400-keyframe stream.
 */
#include <pcl/common/time.h>

#include "../apps/keep_freed_memory.h"
#include <benchmark/benchmark.h>
#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/evaluation/keyframe_stream.h>
#include <pcl_live_cluster/io/run_output.h>
#include <pcl_live_cluster/sequence/cooccurrence_accumulator.h>
#include <pcl_live_cluster/sequence/incremental_markov_clustering.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace pcl::live_cluster;

namespace {
/** The keyframes/NAME.csv files of a pcl_live_cluster_sequence run, in order. */
bool
readRun (const std::string& dir, std::vector<StreamKeyframe>& run, std::string* error)
{
  std::vector<KeyframeLabels> keyframes;
  if (!readKeyframeLabelsFolder (dir, keyframes, error))
    return false;
  if (keyframes.empty()) {
    *error = dir + "/keyframes: no keyframe CSV file (not a pcl_live_cluster_sequence "
                   "output folder?)";
    return false;
  }
  run.clear();
  for (auto& kf : keyframes) {
    StreamKeyframe s;
    s.ids = std::move (kf.ids);
    s.labels = std::move (kf.labels);
    run.push_back (std::move (s));
  }
  return true;
}

IncrementalMarkovParameters g_params;

int
runStream (const std::vector<StreamKeyframe>& stream, int refresh, int check)
{
  CooccurrenceAccumulator acc (2);
  IncrementalMarkovClustering inc;
  inc.setParameters (g_params);
  IncrementalMarkovClustering full;
  std::printf (
      "keyframe,features,edges,update,region_nodes,graph_ms,update_ms,full_ms,ari\n");
  double sum_update = 0.0, max_update = 0.0, sum_full = 0.0, min_ari = 1.0;
  // What the caller waits for after a keyframe: the graph, then the update
  // (a region, or the whole graph when the region is too large); the
  // scheduled refresh runs on a thread of its own in LiveClustering.
  double sum_latency = 0.0, max_latency = 0.0, sum_graph = 0.0, max_graph = 0.0;
  int latencies = 0, fallbacks = 0;
  int full_runs = 0, updates = 0, checks = 0;
  std::vector<std::vector<std::uint64_t>> previous_full;
  std::vector<std::uint64_t> previous_ids;
  double min_consecutive = 1.0;
  for (std::size_t k = 0; k < stream.size(); ++k) {
    acc.addKeyframe (stream[k].ids, stream[k].labels);
    pcl::StopWatch graph_watch;
    const CooccurrenceGraph g = acc.graph();
    const double graph_ms = graph_watch.getTime();
    std::unordered_set<std::uint64_t> changed (stream[k].ids.begin(),
                                               stream[k].ids.end());
    IncrementalMarkovReport rep;
    const bool refresh_now =
        refresh > 0 && k > 0 && k % static_cast<std::size_t> (refresh) == 0;
    const bool ok =
        refresh_now ? inc.clusterAll (g, &rep) : inc.update (g, changed, &rep);
    if (!ok) {
      std::fprintf (stderr, "keyframe %zu: MCL failed (see the error above)\n", k);
      return 1;
    }
    if (!rep.full) {
      sum_update += rep.ms;
      max_update = std::max (max_update, rep.ms);
      ++updates;
    }
    if (!refresh_now && k > 0) {
      const double latency = graph_ms + rep.ms;
      sum_latency += latency;
      max_latency = std::max (max_latency, latency);
      sum_graph += graph_ms;
      max_graph = std::max (max_graph, graph_ms);
      ++latencies;
      if (rep.full)
        ++fallbacks;
    }
    double full_ms = -1.0, a = -2.0;
    if (check > 0 &&
        (k % static_cast<std::size_t> (check) == 0 || k + 1 == stream.size())) {
      IncrementalMarkovReport frep;
      full.clusterAll (g, &frep);
      full_ms = frep.ms;
      sum_full += frep.ms;
      ++full_runs;
      a = adjustedRandIndex (inc.clusters(), full.clusters(), g.ids);
      if (!previous_full.empty())
        min_consecutive =
            std::min (min_consecutive,
                      adjustedRandIndex (previous_full, full.clusters(), previous_ids));
      previous_full = full.clusters();
      previous_ids = g.ids;
      min_ari = std::min (min_ari, a);
      ++checks;
    }
    std::printf ("%zu,%zu,%zu,%s,%zu,%.1f,%.1f,%.1f,%.4f\n",
                 k,
                 g.ids.size(),
                 static_cast<std::size_t> (g.probabilities.nonZeros()) / 2,
                 refresh_now ? "refresh"
                 : rep.full  ? "full"
                             : "region",
                 rep.region_nodes,
                 graph_ms,
                 rep.ms,
                 full_ms,
                 a);
  }
  std::printf ("# %zu keyframes: region updates %d, mean %.1f ms, max %.1f ms; "
               "from-scratch MCL at %d checkpoints, "
               "mean %.1f ms; min ARI (incremental vs from scratch) %.4f over %d "
               "checkpoints; min ARI of consecutive "
               "from-scratch runs on their common features %.4f\n",
               stream.size(),
               updates,
               updates ? sum_update / updates : 0.0,
               max_update,
               full_runs,
               full_runs ? sum_full / full_runs : 0.0,
               min_ari,
               checks,
               min_consecutive);
  std::printf ("# latency after a keyframe (graph + update, %d keyframes, %d of them "
               "whole-graph fallbacks): mean %.1f ms, max %.1f ms; graph alone mean "
               "%.1f ms, max %.1f ms\n",
               latencies,
               fallbacks,
               latencies ? sum_latency / latencies : 0.0,
               max_latency,
               latencies ? sum_graph / latencies : 0.0,
               max_graph);
  return 0;
}

CooccurrenceAccumulator&
streamAccumulator (std::vector<StreamKeyframe>& stream)
{
  static std::vector<StreamKeyframe> s =
      makeKeyframeStream (KeyframeStreamParameters());
  static CooccurrenceAccumulator acc (2);
  static bool built = false;
  if (!built) {
    for (std::size_t k = 0; k + 1 < s.size(); ++k)
      acc.addKeyframe (s[k].ids, s[k].labels);
    built = true;
  }
  stream = s;
  return acc;
}

void
BM_FullMcl (benchmark::State& state)
{
  std::vector<StreamKeyframe> s;
  CooccurrenceAccumulator acc = streamAccumulator (s);
  acc.addKeyframe (s.back().ids, s.back().labels);
  const CooccurrenceGraph g = acc.graph();
  for (auto _ : state) {
    IncrementalMarkovClustering inc;
    inc.clusterAll (g);
    benchmark::DoNotOptimize (inc.clusters().size());
  }
  state.counters["features"] = static_cast<double> (g.ids.size());
}
BENCHMARK (BM_FullMcl)->Unit (benchmark::kMillisecond)->Iterations (3);

void
BM_IncrementalUpdate (benchmark::State& state)
{
  std::vector<StreamKeyframe> s;
  CooccurrenceAccumulator acc = streamAccumulator (s);
  IncrementalMarkovClustering base;
  base.clusterAll (acc.graph());
  acc.addKeyframe (s.back().ids, s.back().labels);
  const CooccurrenceGraph g = acc.graph();
  const std::unordered_set<std::uint64_t> changed (s.back().ids.begin(),
                                                   s.back().ids.end());
  IncrementalMarkovReport rep;
  for (auto _ : state) {
    IncrementalMarkovClustering inc = base;
    inc.update (g, changed, &rep);
    benchmark::DoNotOptimize (inc.clusters().size());
  }
  state.counters["features"] = static_cast<double> (g.ids.size());
  state.counters["region"] = static_cast<double> (rep.region_nodes);
}
BENCHMARK (BM_IncrementalUpdate)->Unit (benchmark::kMillisecond);
} // namespace

int
main (int argc, char** argv)
{
  // As pcl_live_cluster_sequence and _live: freed pages kept for reuse.
  pcl_live_cluster_apps::keepFreedMemory();
  std::string replay;
  int stream_keyframes = 0, refresh = 20, check = 10;
  unsigned int seed = 1;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp (argv[i], "--replay"))
      replay = argv[++i];
    else if (!std::strcmp (argv[i], "--stream"))
      stream_keyframes = std::atoi (argv[++i]);
    else if (!std::strcmp (argv[i], "--refresh"))
      refresh = std::atoi (argv[++i]);
    else if (!std::strcmp (argv[i], "--check"))
      check = std::atoi (argv[++i]);
    else if (!std::strcmp (argv[i], "--neighbour"))
      g_params.neighbour_fraction = std::atof (argv[++i]);
    else if (!std::strcmp (argv[i], "--association"))
      g_params.cluster_association = std::atof (argv[++i]);
    else if (!std::strcmp (argv[i], "--max_region"))
      g_params.max_region_fraction = std::atof (argv[++i]);
    else if (!std::strcmp (argv[i], "--seed"))
      seed = static_cast<unsigned int> (std::atoi (argv[++i]));
  }
  if (!replay.empty()) {
    std::vector<StreamKeyframe> run;
    std::string error;
    if (!readRun (replay, run, &error)) {
      std::fprintf (stderr, "%s\n", error.c_str());
      return 1;
    }
    return runStream (run, refresh, check);
  }
  if (stream_keyframes > 0) {
    KeyframeStreamParameters p;
    p.keyframes = stream_keyframes;
    p.seed = seed;
    return runStream (makeKeyframeStream (p), refresh, check);
  }
  benchmark::Initialize (&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
