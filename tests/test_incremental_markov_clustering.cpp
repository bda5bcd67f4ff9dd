// The incremental global stage: it re-clusters only the region a keyframe
// changed, keeps every other cluster, and stays close to a from-scratch MCL
// of the same graph.
#include <gtest/gtest.h>

#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/evaluation/keyframe_stream.h>
#include <pcl_live_cluster/sequence/cooccurrence_accumulator.h>
#include <pcl_live_cluster/sequence/incremental_markov_clustering.h>
#include <pcl_live_cluster/sequence/live_clustering.h>

#include <algorithm>
#include <cerrno>
#include <thread>
#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif
#include <set>

using namespace pcl::live_cluster;

namespace {
/** A graph of cliques (ids from first_id up, p = 0.9 inside, 0.05 between
 * consecutive cliques). */
CooccurrenceGraph
cliques (const std::vector<std::vector<std::uint64_t>>& groups,
         double inner = 0.9,
         double cross = 0.05)
{
  CooccurrenceGraph g;
  for (const auto& grp : groups)
    g.ids.insert (g.ids.end(), grp.begin(), grp.end());
  std::sort (g.ids.begin(), g.ids.end());
  std::unordered_map<std::uint64_t, int> node;
  for (std::size_t k = 0; k < g.ids.size(); ++k)
    node[g.ids[k]] = static_cast<int> (k);
  std::vector<Eigen::Triplet<double>> t;
  auto edge = [&] (std::uint64_t a, std::uint64_t b, double w) {
    t.emplace_back (node[a], node[b], w);
    t.emplace_back (node[b], node[a], w);
  };
  for (std::size_t c = 0; c < groups.size(); ++c) {
    for (std::size_t i = 0; i < groups[c].size(); ++i)
      for (std::size_t j = i + 1; j < groups[c].size(); ++j)
        edge (groups[c][i], groups[c][j], inner);
    if (c + 1 < groups.size())
      edge (groups[c].back(), groups[c + 1].front(), cross);
  }
  g.probabilities.resize (static_cast<Eigen::Index> (g.ids.size()),
                          static_cast<Eigen::Index> (g.ids.size()));
  g.probabilities.setFromTriplets (t.begin(), t.end());
  return g;
}

std::vector<std::uint64_t>
range (std::uint64_t from, std::uint64_t count)
{
  std::vector<std::uint64_t> r (count);
  for (std::uint64_t k = 0; k < count; ++k)
    r[k] = from + k;
  return r;
}

std::set<std::vector<std::uint64_t>>
asSet (const std::vector<std::vector<std::uint64_t>>& clusters)
{
  return {clusters.begin(), clusters.end()};
}

/** The clusters (feature ids) of a result's labels. */
std::vector<std::vector<std::uint64_t>>
clustersOf (const std::unordered_map<std::uint64_t, std::uint32_t>& labels)
{
  std::unordered_map<std::uint32_t, std::vector<std::uint64_t>> by_label;
  for (const auto& e : labels)
    by_label[e.second].push_back (e.first);
  std::vector<std::vector<std::uint64_t>> clusters;
  for (auto& e : by_label)
    clusters.push_back (std::move (e.second));
  return clusters;
}

/** A smaller stream than the benchmark's, for the suites. */
KeyframeStreamParameters
smallStream (int keyframes)
{
  KeyframeStreamParameters p;
  p.keyframes = keyframes;
  p.window = 6;
  p.features_per_keyframe = 200;
  p.min_object_features = 15;
  p.max_object_features = 40;
  return p;
}
} // namespace

TEST (IncrementalMarkovClustering, WithoutAPartitionTheWholeGraphIsClustered)
{
  const auto g = cliques ({range (0, 8), range (8, 8), range (16, 8)});
  IncrementalMarkovClustering inc;
  IncrementalMarkovReport rep;
  ASSERT_TRUE (inc.update (g, {}, &rep));
  EXPECT_TRUE (rep.full);
  EXPECT_EQ (rep.region_nodes, 24u);
  EXPECT_EQ (asSet (inc.clusters()),
             (std::set<std::vector<std::uint64_t>>{
                 range (0, 8), range (8, 8), range (16, 8)}));
}

TEST (IncrementalMarkovClustering, OnlyTheChangedClustersAreReclustered)
{
  IncrementalMarkovClustering inc;
  ASSERT_TRUE (inc.clusterAll (cliques ({range (0, 8),
                                         range (8, 8),
                                         range (16, 8),
                                         range (24, 8),
                                         range (32, 8),
                                         range (40, 8)})));
  // The last two cliques become one (their features co-occur now), and new
  // features 48..55 join the graph as a clique of their own.
  std::vector<std::uint64_t> merged = range (32, 16);
  const auto g = cliques ({range (0, 8),
                           range (8, 8),
                           range (16, 8),
                           range (24, 8),
                           merged,
                           range (48, 8)});
  std::unordered_set<std::uint64_t> changed (merged.begin(), merged.end());
  for (std::uint64_t id = 48; id < 56; ++id)
    changed.insert (id);
  IncrementalMarkovReport rep;
  ASSERT_TRUE (inc.update (g, changed, &rep));
  EXPECT_FALSE (rep.full);
  // The region: the two merged cliques and the new one, not the first four
  // (whose only link to the region is a weak cross edge).
  EXPECT_EQ (rep.region_nodes, 24u);
  const std::set<std::vector<std::uint64_t>> expected{
      range (0, 8), range (8, 8), range (16, 8), range (24, 8), merged, range (48, 8)};
  EXPECT_EQ (asSet (inc.clusters()), expected);
  IncrementalMarkovClustering scratch;
  ASSERT_TRUE (scratch.clusterAll (g));
  EXPECT_EQ (asSet (scratch.clusters()), expected);
}

TEST (IncrementalMarkovClustering, UnreportedChangesLeaveTheClustersAsTheyWere)
{
  // What the region is made of matters: a change not reported is not seen.
  IncrementalMarkovClustering inc;
  ASSERT_TRUE (inc.clusterAll (cliques ({range (0, 8), range (8, 8)})));
  const auto g = cliques ({range (0, 16)});
  IncrementalMarkovReport rep;
  ASSERT_TRUE (inc.update (g, {}, &rep));
  EXPECT_EQ (rep.region_nodes, 0u);
  EXPECT_EQ (asSet (inc.clusters()),
             (std::set<std::vector<std::uint64_t>>{range (0, 8), range (8, 8)}));
  ASSERT_TRUE (inc.update (g, {3}, &rep));
  EXPECT_EQ (rep.region_nodes, 16u);
  EXPECT_EQ (asSet (inc.clusters()),
             (std::set<std::vector<std::uint64_t>>{range (0, 16)}));
}

TEST (IncrementalMarkovClustering, ALargeRegionClustersTheWholeGraph)
{
  IncrementalMarkovParameters params;
  params.max_region_fraction = 0.2;
  IncrementalMarkovClustering inc;
  inc.setParameters (params);
  const auto g = cliques ({range (0, 8), range (8, 8), range (16, 8)});
  ASSERT_TRUE (inc.clusterAll (g));
  IncrementalMarkovReport rep;
  ASSERT_TRUE (inc.update (g, {0}, &rep));
  EXPECT_TRUE (rep.full);
  EXPECT_EQ (rep.region_nodes, 24u);
}

TEST (IncrementalMarkovClustering, AGraphWhoseIdsDoNotMatchItsMatrixIsRefused)
{
  IncrementalMarkovClustering inc;
  const auto g = cliques ({range (0, 8), range (8, 8)});
  ASSERT_TRUE (inc.clusterAll (g));
  auto bad = g;
  bad.ids.pop_back();
  testing::internal::CaptureStderr();
  EXPECT_FALSE (inc.update (bad, {0}));
  EXPECT_FALSE (testing::internal::GetCapturedStderr().empty());
  EXPECT_EQ (asSet (inc.clusters()),
             (std::set<std::vector<std::uint64_t>>{range (0, 8), range (8, 8)}));
}

TEST (IncrementalMarkovClustering, AStreamStaysCloseToFromScratchMclAtEveryCheckpoint)
{
  // 90 keyframes of objects passing by, a from-scratch refresh every 20: at
  // every keyframe that is not a refresh, the incremental partition against a
  // from-scratch MCL of the same graph.
  const auto stream = makeKeyframeStream (smallStream (90));
  CooccurrenceAccumulator acc (2);
  IncrementalMarkovClustering inc, scratch;
  double min_ari = 1.0, sum = 0.0;
  int checks = 0, region_updates = 0;
  std::size_t region_nodes = 0, graph_nodes = 0;
  for (std::size_t k = 0; k < stream.size(); ++k) {
    acc.addKeyframe (stream[k].ids, stream[k].labels);
    const auto g = acc.graph();
    const bool refresh = k % 20 == 0;
    IncrementalMarkovReport rep;
    const std::unordered_set<std::uint64_t> changed (stream[k].ids.begin(),
                                                     stream[k].ids.end());
    ASSERT_TRUE (refresh ? inc.clusterAll (g, &rep) : inc.update (g, changed, &rep));
    if (refresh || k % 3 != 1)
      continue;
    if (!rep.full) {
      ++region_updates;
      region_nodes += rep.region_nodes;
      graph_nodes += rep.graph_nodes;
    }
    ASSERT_TRUE (scratch.clusterAll (g));
    const double a = adjustedRandIndex (inc.clusters(), scratch.clusters(), g.ids);
    min_ari = std::min (min_ari, a);
    sum += a;
    ++checks;
  }
  ASSERT_GE (checks, 20);
  ASSERT_GE (region_updates, 15);
  std::printf ("%d checkpoints: ARI min %.4f, mean %.4f; region %.0f %% of the graph "
               "on average\n",
               checks,
               min_ari,
               sum / checks,
               100.0 * static_cast<double> (region_nodes) /
                   static_cast<double> (graph_nodes));
  EXPECT_GE (min_ari, 0.99);
  // The point of it: the region is a small part of the map.
  EXPECT_LT (static_cast<double> (region_nodes),
             0.5 * static_cast<double> (graph_nodes));
}

namespace {
/** Keyframe stage of the stream: the cluster of a feature is its point's x. */
class StreamSegmenter : public KeyframeSegmenter<pcl::PointXYZRGBL> {
public:
  bool
  segmentKeyframe (const Keyframe<pcl::PointXYZRGBL>& keyframe,
                   const pcl::IndicesPtr& features,
                   std::vector<pcl::PointIndices>& clusters) override
  {
    std::map<int, pcl::PointIndices> by;
    for (const auto i : *features)
      by[static_cast<int> ((*keyframe.cloud)[i].x)].indices.push_back (i);
    clusters.clear();
    for (auto& e : by)
      clusters.push_back (std::move (e.second));
    return true;
  }
  double
  lastSegmentationMs () const override
  {
    return 0.0;
  }
  std::string
  segmenterName () const override
  {
    return "stream";
  }
};

Keyframe<pcl::PointXYZRGBL>
keyframeOf (const StreamKeyframe& s)
{
  pcl::PointCloud<pcl::PointXYZRGBL>::Ptr cloud (
      new pcl::PointCloud<pcl::PointXYZRGBL>);
  for (std::size_t k = 0; k < s.ids.size(); ++k) {
    pcl::PointXYZRGBL p;
    p.x = static_cast<float> (s.labels[k]);
    p.y = 0.0f;
    p.z = 1.0f;
    p.label = static_cast<std::uint32_t> (s.ids[k]);
    cloud->push_back (p);
  }
  Keyframe<pcl::PointXYZRGBL> kf;
  kf.cloud = cloud;
  kf.ids = s.ids;
  return kf;
}
} // namespace

TEST (LiveClusteringIncremental, LiveRunsReclusterRegionsAndEndCloseToFromScratch)
{
  const auto stream = makeKeyframeStream (smallStream (60));
  LiveClustering<pcl::PointXYZRGBL> live;
  live.setKeyframeSegmenter (std::make_shared<StreamSegmenter>());
  live.setSchedule (LiveClustering<pcl::PointXYZRGBL>::Schedule::Latest);
  live.setFullRefreshInterval (10);
  std::mutex m;
  int region_runs = 0, full_runs = 0;
  live.setResultCallback ([&] (const SequenceClusteringResult& r) {
    std::lock_guard<std::mutex> lock (m);
    (r.full ? full_runs : region_runs)++;
  });
  for (const auto& s : stream) {
    ASSERT_TRUE (live.addKeyframe (keyframeOf (s)));
    live.flush(); // every keyframe gets a run of its own
  }
  const auto result = live.clusterLabels();
  EXPECT_EQ (result->keyframes, stream.size());
  EXPECT_GT (region_runs, 15);
  EXPECT_GE (full_runs, 1);

  // Against a from-scratch MCL of the final graph.
  const auto g = live.graph();
  IncrementalMarkovClustering scratch;
  ASSERT_TRUE (scratch.clusterAll (g));
  const auto live_clusters = clustersOf (result->labels);
  EXPECT_EQ (result->labels.size(), g.ids.size());
  EXPECT_GE (adjustedRandIndex (live_clusters, scratch.clusters(), g.ids), 0.99);
}

TEST (LiveClusteringIncremental, FullUpdateGivesTheFromScratchPartition)
{
  const auto stream = makeKeyframeStream (smallStream (20));
  LiveClustering<pcl::PointXYZRGBL> live;
  live.setKeyframeSegmenter (std::make_shared<StreamSegmenter>());
  live.setSchedule (LiveClustering<pcl::PointXYZRGBL>::Schedule::Latest);
  live.setGlobalUpdate (LiveClustering<pcl::PointXYZRGBL>::GlobalUpdate::Full);
  for (const auto& s : stream)
    ASSERT_TRUE (live.addKeyframe (keyframeOf (s)));
  live.flush();
  const auto result = live.clusterLabels();
  EXPECT_TRUE (result->full);
  const auto g = live.graph();
  IncrementalMarkovClustering scratch;
  ASSERT_TRUE (scratch.clusterAll (g));
  const auto live_clusters = clustersOf (result->labels);
  EXPECT_DOUBLE_EQ (adjustedRandIndex (live_clusters, scratch.clusters(), g.ids), 1.0);
}

#if defined(__linux__)
TEST (LiveClusteringIncremental, TheRefreshThreadYieldsToTheUpdatesAndNothingElse)
{
  // The from-scratch refresh lowers its own thread's priority only: the
  // caller's thread (and the worker making a keyframe's labels) keep theirs.
  const auto niceOf = [] {
    errno = 0;
    return getpriority (PRIO_PROCESS, static_cast<id_t> (syscall (SYS_gettid)));
  };
  const int before = niceOf();
  int inside = before;
  bool lowered = false;
  std::thread t ([&] {
    lowered = pcl::live_cluster::detail::yieldToForegroundThreads();
    inside = niceOf();
  });
  t.join();
  EXPECT_TRUE (lowered);
  EXPECT_EQ (inside, 19);
  EXPECT_EQ (niceOf(), before);
}
#endif
