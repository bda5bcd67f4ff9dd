// The live pipeline: persistent cluster ids, background global stage,
// flush, checkpoints, and the sequence app.
#include <pcl/io/pcd_io.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "test_support.h"
#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/sequence/cluster_id_tracker.h>
#include <pcl_live_cluster/sequence/live_clustering.h>
#include <pcl_live_cluster/visualization/cluster_palette.h>

#include <atomic>
#include <fstream>
#include <future>
#include <map>
#include <random>
#include <set>
#include <sstream>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace {
// A static scene of three objects (40 features each, distinct colours, 0.4 m
// apart at 2 m) seen by a camera moving sideways; each keyframe sees 70 % of
// the features with 2 mm of noise. truth[id] = object.
struct SparseSequence {
  std::vector<pcl::PointCloud<pcl::PointXYZRGBL>::Ptr> keyframes;
  std::map<std::uint64_t, int> truth;
};

SparseSequence
makeSequence (int keyframes, unsigned seed)
{
  SparseSequence s;
  std::mt19937 rng (seed);
  std::normal_distribution<float> blob (0.0f, 0.03f), noise (0.0f, 0.002f);
  std::uniform_real_distribution<float> u (0.0f, 1.0f);
  const std::uint8_t colours[3][3] = {{200, 40, 40}, {40, 180, 60}, {50, 60, 210}};
  std::vector<Eigen::Vector3f> positions;
  for (int o = 0; o < 3; ++o)
    for (int k = 0; k < 40; ++k) {
      positions.emplace_back (
          -0.4f + 0.4f * o + blob (rng), blob (rng), 2.0f + blob (rng));
      s.truth[static_cast<std::uint64_t> (1000 + 40 * o + k)] = o;
    }
  for (int f = 0; f < keyframes; ++f) {
    pcl::PointCloud<pcl::PointXYZRGBL>::Ptr cloud (
        new pcl::PointCloud<pcl::PointXYZRGBL>);
    for (std::size_t i = 0; i < positions.size(); ++i) {
      if (u (rng) > 0.7f)
        continue;
      const int o = static_cast<int> (i / 40);
      pcl::PointXYZRGBL p;
      p.getVector3fMap() =
          positions[i] + Eigen::Vector3f (noise (rng), noise (rng), noise (rng));
      p.r = colours[o][0];
      p.g = colours[o][1];
      p.b = colours[o][2];
      p.label = static_cast<std::uint32_t> (1000 + i);
      cloud->push_back (p);
    }
    cloud->sensor_origin_ = Eigen::Vector4f (-0.3f + 0.05f * f, 0.0f, 0.0f, 1.0f);
    s.keyframes.push_back (cloud);
  }
  return s;
}

plc::Keyframe<pcl::PointXYZRGBL>
keyframeOf (const pcl::PointCloud<pcl::PointXYZRGBL>::Ptr& cloud)
{
  plc::Keyframe<pcl::PointXYZRGBL> kf;
  kf.cloud = cloud;
  return kf;
}

double
ariAgainstTruth (const std::unordered_map<std::uint64_t, std::uint32_t>& labels,
                 const std::map<std::uint64_t, int>& truth)
{
  std::vector<std::int64_t> a, b;
  for (const auto& e : labels) {
    a.push_back (truth.at (e.first));
    b.push_back (e.second);
  }
  return plc::adjustedRandIndex (a, b);
}

// The partition of labels, as a set of sets of feature ids.
std::set<std::set<std::uint64_t>>
partition (const std::unordered_map<std::uint64_t, std::uint32_t>& labels)
{
  std::map<std::uint32_t, std::set<std::uint64_t>> groups;
  for (const auto& e : labels)
    groups[e.second].insert (e.first);
  std::set<std::set<std::uint64_t>> out;
  for (auto& g : groups)
    out.insert (g.second);
  return out;
}
} // namespace

TEST (ClusterIdTracker, IdsPersistByOverlapAndNewClustersGetFreshIds)
{
  plc::ClusterIdTracker t;
  EXPECT_EQ (t.update ({{1, 2, 3}, {4, 5}}), (std::vector<std::uint32_t>{0, 1}));
  // Cluster order changes, one feature moves, a new cluster appears.
  EXPECT_EQ (t.update ({{4, 5, 3}, {1, 2}, {9}}),
             (std::vector<std::uint32_t>{1, 0, 2}));
  EXPECT_EQ (t.labels().at (3), 1u);
  EXPECT_EQ (t.lastSharedFeatures(), 5u);
  EXPECT_DOUBLE_EQ (t.lastStability(), 4.0 / 5.0);
  // Two clusters merge: the one with the larger overlap keeps its id; a split
  // part with no free id gets a fresh one; ids never come back.
  EXPECT_EQ (t.update ({{1, 2, 4, 5, 3}}), (std::vector<std::uint32_t>{1}));
  EXPECT_EQ (t.update ({{1, 2}, {3, 4, 5}}), (std::vector<std::uint32_t>{3, 1}));
  EXPECT_EQ (t.nextId(), 4u);
  EXPECT_TRUE (t.labels().count (9) == 0);
}

TEST (ClusterIdTracker, SerializeRoundTripAndRefusals)
{
  plc::ClusterIdTracker t;
  t.update ({{10, 11}, {12}});
  t.update ({{10, 11, 12}, {13}});
  std::vector<std::uint8_t> bytes;
  t.serialize (bytes);
  plc::ClusterIdTracker u;
  std::size_t used = 0;
  std::string error;
  ASSERT_TRUE (u.deserialize (bytes.data(), bytes.size(), &error, &used)) << error;
  EXPECT_EQ (used, bytes.size());
  EXPECT_EQ (u.labels(), t.labels());
  EXPECT_EQ (u.nextId(), t.nextId());
  for (std::size_t cut = 0; cut < bytes.size(); ++cut)
    EXPECT_FALSE (u.deserialize (bytes.data(), cut, &error))
        << "accepted " << cut << " bytes";
  EXPECT_EQ (u.labels(), t.labels())
      << "a refused state must leave the tracker as it was";
}

TEST (LiveClustering, FindsTheObjectsOfASequence)
{
  const SparseSequence s = makeSequence (12, 1);
  plc::LiveClustering<pcl::PointXYZRGBL> live;
  for (const auto& kf : s.keyframes)
    ASSERT_TRUE (live.addKeyframe (keyframeOf (kf)));
  live.flush();
  const auto r = live.clusterLabels();
  EXPECT_EQ (r->keyframes, 12u);
  EXPECT_EQ (r->labels.size(), s.truth.size());
  EXPECT_DOUBLE_EQ (ariAgainstTruth (r->labels, s.truth), 1.0);
  EXPECT_TRUE (r->ok);
  EXPECT_GT (r->edges, 0u);
}

TEST (LiveClustering, OneOffFeaturesStayOutOfTheGlobalStage)
{
  SparseSequence s = makeSequence (6, 2);
  pcl::PointXYZRGBL stray;
  stray.getVector3fMap() = Eigen::Vector3f (0.0f, 0.3f, 2.0f);
  stray.label = 99999;
  s.keyframes[3]->push_back (stray);
  plc::LiveClustering<pcl::PointXYZRGBL> live;
  for (const auto& kf : s.keyframes)
    live.addKeyframe (keyframeOf (kf));
  live.flush();
  EXPECT_EQ (live.clusterLabels()->labels.count (99999), 0u);
  EXPECT_EQ (live.mapFeatures().count (99999), 1u);
}

TEST (LiveClustering, TheCallerIsNeverBlockedByTheGlobalStage)
{
  const SparseSequence s = makeSequence (8, 3);
  plc::LiveClustering<pcl::PointXYZRGBL> live;
  std::promise<void> started, release;
  std::future<void> run_started = started.get_future();
  std::shared_future<void> released = release.get_future().share();
  std::atomic<int> runs{0};
  // The first global run blocks until released: addKeyframe must go on.
  live.setResultCallback ([&] (const plc::SequenceClusteringResult&) {
    if (runs++ == 0) {
      started.set_value();
      released.wait();
    }
  });
  // The keyframes go in on another thread, so that a blocking addKeyframe
  // fails the test instead of hanging it: the first one, then, once its
  // global run has started (and is held), the other seven.
  std::shared_future<void> run_started_shared = run_started.share();
  auto adding = std::async (std::launch::async, [&] {
    bool all = live.addKeyframe (keyframeOf (s.keyframes[0]));
    if (run_started_shared.wait_for (std::chrono::seconds (60)) !=
        std::future_status::ready)
      return false;
    for (std::size_t k = 1; k < s.keyframes.size(); ++k)
      all = live.addKeyframe (keyframeOf (s.keyframes[k])) && all;
    return all;
  });
  const bool started_run = run_started_shared.wait_for (std::chrono::seconds (60)) ==
                           std::future_status::ready;
  const bool returned =
      adding.wait_for (std::chrono::seconds (60)) == std::future_status::ready;
  const std::size_t published_while_held = live.clusterLabels()->keyframes;
  release.set_value(); // also lets a blocked addKeyframe finish, so the test ends
  ASSERT_TRUE (started_run) << "the first global run never started";
  EXPECT_TRUE (returned) << "addKeyframe waited for the held global run";
  EXPECT_TRUE (adding.get());
  EXPECT_EQ (live.keyframesAdded(), 8u);
  EXPECT_EQ (published_while_held, 0u)
      << "no result may be published while the run is held";
  live.flush();
  EXPECT_EQ (live.clusterLabels()->keyframes, 8u);
  // Latest schedule: the runs after the held one skipped intermediate states.
  EXPECT_LT (runs.load(), 8);
}

TEST (LiveClustering, ConcurrentReadersSeeConsistentResults)
{
  const SparseSequence s = makeSequence (15, 4);
  // The ids of the global stage after k keyframes: those seen in at least
  // two of them (the default minimum number of observations).
  std::vector<std::set<std::uint64_t>> graph_ids (s.keyframes.size() + 1);
  {
    std::map<std::uint64_t, int> seen;
    for (std::size_t k = 0; k < s.keyframes.size(); ++k) {
      for (const auto& p : *s.keyframes[k])
        ++seen[p.label];
      for (const auto& e : seen)
        if (e.second >= 2)
          graph_ids[k + 1].insert (e.first);
    }
  }
  plc::LiveClustering<pcl::PointXYZRGBL> live;
  std::atomic<bool> done{false};
  std::atomic<std::size_t> reads{0}, bad{0}, distinct{0};
  std::string first_bad;
  std::thread reader ([&] {
    std::size_t last = 0;
    const plc::SequenceClusteringResult* previous = nullptr;
    while (!done) {
      const auto r = live.clusterLabels();
      ++reads;
      if (r.get() == previous)
        continue;
      previous = r.get();
      ++distinct;
      // Each snapshot in itself: the labels are those of
      // the graph of its keyframes, and its counts agree.
      std::set<std::uint64_t> ids;
      std::set<std::uint32_t> clusters;
      for (const auto& e : r->labels) {
        ids.insert (e.first);
        clusters.insert (e.second);
      }
      std::string why;
      if (r->keyframes < last)
        why = "results went back"; // results only move forward
      else if (r->keyframes > s.keyframes.size())
        why = "more keyframes than added";
      else if (r->keyframes > 0 && !r->ok)
        why = "MCL refused the graph";
      else if (r->keyframes > 0 && ids != graph_ids[r->keyframes])
        why = "labels are not the ids of its graph";
      else if (r->keyframes > 0 && r->labels.size() != r->features)
        why = "labels and features disagree";
      else if (clusters.size() != r->clusters)
        why = "labels and cluster count disagree";
      last = r->keyframes;
      if (!why.empty() && bad++ == 0)
        first_bad = why + " at " + std::to_string (r->keyframes) +
                    " keyframes: " + std::to_string (ids.size()) + " labels, " +
                    std::to_string (r->features) + " features, " +
                    std::to_string (clusters.size()) + " label values, " +
                    std::to_string (r->clusters) + " clusters";
    }
  });
  for (std::size_t k = 0; k < s.keyframes.size(); ++k) {
    live.addKeyframe (keyframeOf (s.keyframes[k]));
    if (k % 5 == 4) {
      // Every fifth keyframe the reader surely reads a published result.
      live.flush();
      const std::size_t n = reads.load();
      while (reads.load() < n + 2)
        std::this_thread::yield();
    }
  }
  done = true;
  reader.join();
  EXPECT_EQ (bad.load(), 0u) << first_bad;
  EXPECT_GE (distinct.load(), 3u)
      << "the reader saw the results at 5, 10 and 15 keyframes at least";
  EXPECT_EQ (live.clusterLabels()->keyframes, 15u);
  EXPECT_EQ (live.clusterLabels()->labels.size(), graph_ids.back().size());
}

TEST (LiveClustering, SchedulesAgreeOnTheFinalPartition)
{
  const SparseSequence s = makeSequence (10, 5);
  plc::LiveClustering<pcl::PointXYZRGBL> latest, ordered;
  ordered.setSchedule (plc::LiveClustering<pcl::PointXYZRGBL>::Schedule::EveryKeyframe);
  std::atomic<int> ordered_runs{0};
  ordered.setResultCallback (
      [&] (const plc::SequenceClusteringResult&) { ++ordered_runs; });
  for (const auto& kf : s.keyframes) {
    latest.addKeyframe (keyframeOf (kf));
    ordered.addKeyframe (keyframeOf (kf));
  }
  latest.flush();
  ordered.flush();
  EXPECT_EQ (ordered_runs.load(), 10)
      << "the ordered schedule clusters every keyframe's graph";
  EXPECT_EQ (partition (latest.clusterLabels()->labels),
             partition (ordered.clusterLabels()->labels));
}

TEST (LiveClustering, ResumingFromACheckpointGivesTheUninterruptedResult)
{
  const SparseSequence s = makeSequence (12, 6);
  using Live = plc::LiveClustering<pcl::PointXYZRGBL>;
  Live whole;
  whole.setSchedule (Live::Schedule::EveryKeyframe);
  for (const auto& kf : s.keyframes)
    whole.addKeyframe (keyframeOf (kf));
  whole.flush();

  const fs::path dir = plc_test::tempDir ("live_resume");
  const std::string ckpt = (dir / "state.ckpt").string();
  {
    Live first;
    first.setSchedule (Live::Schedule::EveryKeyframe);
    for (int i = 0; i < 5; ++i)
      first.addKeyframe (keyframeOf (s.keyframes[static_cast<std::size_t> (i)]));
    std::string error;
    ASSERT_TRUE (first.saveState (ckpt, &error)) << error;
  }
  Live second;
  second.setSchedule (Live::Schedule::EveryKeyframe);
  std::string error;
  ASSERT_TRUE (second.loadState (ckpt, &error)) << error;
  EXPECT_EQ (second.keyframesAdded(), 5u);
  for (std::size_t i = 5; i < s.keyframes.size(); ++i)
    second.addKeyframe (keyframeOf (s.keyframes[i]));
  second.flush();
  EXPECT_EQ (second.clusterLabels()->labels, whole.clusterLabels()->labels)
      << "ids too, not only the partition";
  const auto ma = whole.mapFeatures(), mb = second.mapFeatures();
  ASSERT_EQ (ma.size(), mb.size());
  for (const auto& e : ma)
    EXPECT_TRUE (e.second.position().isApprox (mb.at (e.first).position()));

  // A corrupt checkpoint is refused and the state stays.
  {
    std::fstream f (ckpt, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp (40);
    f.put ('\x5a');
  }
  EXPECT_FALSE (second.loadState (ckpt, &error));
  EXPECT_FALSE (error.empty());
  EXPECT_EQ (second.clusterLabels()->labels, whole.clusterLabels()->labels);
}

TEST (LiveClustering, WithheldIdsAreRecoveredByAssociation)
{
  // The same sequence as PointXYZRGB (no id field): features are associated
  // with the map by 3D proximity and the persistent clusters still find the
  // three objects.
  const SparseSequence s = makeSequence (10, 7);
  plc::LiveClustering<pcl::PointXYZRGB> live;
  std::map<std::uint64_t, int> recovered_truth;
  for (const auto& kf : s.keyframes) {
    pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud (
        new pcl::PointCloud<pcl::PointXYZRGB>);
    pcl::copyPointCloud (*kf, *cloud);
    cloud->sensor_origin_ = kf->sensor_origin_;
    plc::Keyframe<pcl::PointXYZRGB> k;
    k.cloud = cloud;
    plc::KeyframeReport report;
    ASSERT_TRUE (live.addKeyframe (k, &report));
    for (std::size_t i = 0; i < report.ids.size(); ++i) {
      const int truth =
          s.truth.at ((*kf)[static_cast<std::size_t> (report.features[i])].label);
      const auto it = recovered_truth.emplace (report.ids[i], truth).first;
      EXPECT_EQ (it->second, truth) << "an associated id mixes two objects";
    }
  }
  live.flush();
  const auto r = live.clusterLabels();
  EXPECT_GE (r->labels.size(), 110u);
  EXPECT_GE (ariAgainstTruth (r->labels, recovered_truth), 0.99);
  EXPECT_LE (recovered_truth.size(), 130u)
      << "most observations must find their map feature";
}

TEST (LiveClustering, DefaultKeyframeStageEqualsAnExplicitKeyframeClusteringSegmenter)
{
  // One code path: the default stage and the same KeyframeClustering given
  // as a KeyframeSegmenter give the same keyframe clusters, timings fields
  // and persistent clusters, keyframe by keyframe.
  const SparseSequence s = makeSequence (8, 11);
  using Live = plc::LiveClustering<pcl::PointXYZRGBL>;
  Live by_default, explicit_stage;
  by_default.setSchedule (Live::Schedule::EveryKeyframe);
  explicit_stage.setSchedule (Live::Schedule::EveryKeyframe);
  by_default.keyframeClustering().setParameters (
      plc::KeyframeClusteringParameters::sparse());
  const auto segmenter = std::make_shared<plc::KeyframeClustering<pcl::PointXYZRGBL>> (
      plc::KeyframeClusteringParameters::sparse());
  explicit_stage.setKeyframeSegmenter (segmenter);
  EXPECT_EQ (by_default.getKeyframeSegmenter(), nullptr);
  EXPECT_EQ (explicit_stage.getKeyframeSegmenter(), segmenter);
  for (const auto& kf : s.keyframes) {
    plc::KeyframeReport a, b;
    ASSERT_TRUE (by_default.addKeyframe (keyframeOf (kf), &a));
    ASSERT_TRUE (explicit_stage.addKeyframe (keyframeOf (kf), &b));
    ASSERT_EQ (a.clusters.size(), b.clusters.size());
    for (std::size_t c = 0; c < a.clusters.size(); ++c)
      EXPECT_EQ (a.clusters[c].indices, b.clusters[c].indices);
    EXPECT_EQ (a.labels, b.labels);
    EXPECT_EQ (a.ids, b.ids);
    EXPECT_GT (b.timings.histograms_ms + b.timings.distances_ms, 0.0)
        << "the explicit KeyframeClustering reports every step";
  }
  by_default.flush();
  explicit_stage.flush();
  EXPECT_EQ (by_default.clusterLabels()->labels,
             explicit_stage.clusterLabels()->labels);
  EXPECT_EQ (by_default.keyframeClustering().getMedoidShiftClusters().size(),
             segmenter->getMedoidShiftClusters().size());
}

TEST (LiveClustering, RefusesBadKeyframes)
{
  plc::LiveClustering<pcl::PointXYZRGBL> live;
  plc::Keyframe<pcl::PointXYZRGBL> none;
  EXPECT_FALSE (live.addKeyframe (none));
  const SparseSequence s = makeSequence (1, 8);
  plc::Keyframe<pcl::PointXYZRGBL> wrong_ids = keyframeOf (s.keyframes[0]);
  wrong_ids.ids = {1, 2, 3};
  EXPECT_FALSE (live.addKeyframe (wrong_ids));
  plc::Keyframe<pcl::PointXYZRGBL> bad_index = keyframeOf (s.keyframes[0]);
  bad_index.indices.reset (new pcl::Indices{0, 100000});
  EXPECT_FALSE (live.addKeyframe (bad_index));
  plc::Keyframe<pcl::PointXYZRGBL> grey_image = keyframeOf (s.keyframes[0]);
  grey_image.image = cv::Mat (48, 64, CV_8UC1, cv::Scalar (7));
  grey_image.intrinsics = plc::PinholeIntrinsics{60.0, 60.0, 32.0, 24.0};
  EXPECT_FALSE (live.addKeyframe (grey_image)) << "checkKeyframeImage";
  EXPECT_EQ (live.keyframesAdded(), 0u);
  live.flush(); // nothing to wait for
}

// ---- the sequence app

namespace {
fs::path
writeKeyframeFolder (const SparseSequence& s, const std::string& name)
{
  const fs::path dir = plc_test::tempDir (name) / "keyframes_in";
  fs::create_directories (dir);
  for (std::size_t i = 0; i < s.keyframes.size(); ++i) {
    char stem[32];
    std::snprintf (stem, sizeof (stem), "kf-%04zu.pcd", i);
    pcl::io::savePCDFileBinary ((dir / stem).string(), *s.keyframes[i]);
  }
  return dir;
}
} // namespace

TEST (SequenceApp, RunsAFolderOfKeyframesAndWritesTheMap)
{
  const SparseSequence s = makeSequence (10, 9);
  const fs::path in = writeKeyframeFolder (s, "seqapp"), out = in.parent_path() / "out",
                 log = out.string() + ".log";
  ASSERT_EQ (plc_test::runApp (
                 "pcl_live_cluster_sequence", in.string() + " -o " + out.string(), log),
             0)
      << plc_test::readFile (log);
  pcl::PointCloud<pcl::PointXYZRGBL> map;
  ASSERT_EQ (pcl::io::loadPCDFile ((out / "map.pcd").string(), map), 0);
  EXPECT_EQ (map.size(), s.truth.size());
  // Each object one persistent cluster: map points of an object share a label.
  std::map<int, std::set<std::uint32_t>> labels_of_object;
  std::set<std::uint32_t> all;
  for (const auto& p : map) {
    // Find the object by position (x around -0.4, 0, 0.4).
    const int object = p.x < -0.2f ? 0 : (p.x < 0.2f ? 1 : 2);
    labels_of_object[object].insert (p.label);
    all.insert (p.label);
  }
  EXPECT_EQ (all.size(), 3u);
  for (const auto& e : labels_of_object)
    EXPECT_EQ (e.second.size(), 1u);
  EXPECT_TRUE (fs::exists (out / "keyframes" / "kf-0009.csv"));
  const std::string timings = plc_test::readFile (out / "timings.csv");
  EXPECT_NE (timings.find ("keyframe,9,"), std::string::npos);
  EXPECT_NE (timings.find ("global,9,10,"), std::string::npos) << timings;

  // -video on keyframes without images: nothing to draw on, said, exit 3.
  const fs::path video = out.string() + ".avi";
  EXPECT_EQ (plc_test::runApp ("pcl_live_cluster_sequence",
                               in.string() + " -o " + out.string() + "2 -video " +
                                   video.string(),
                               log),
             3)
      << plc_test::readFile (log);
  EXPECT_NE (plc_test::readFile (log).find (video.string() + ": -video: no keyframe"),
             std::string::npos)
      << plc_test::readFile (log);
}

TEST (SequenceApp, ResumeFromStateEqualsAnUninterruptedRun)
{
  const SparseSequence s = makeSequence (10, 10);
  const fs::path in = writeKeyframeFolder (s, "seqapp_resume"), base = in.parent_path();
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_sequence",
                               in.string() + " -o " + (base / "whole").string(),
                               base / "whole.log"),
             0);
  const std::string ckpt = (base / "state.ckpt").string();
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_sequence",
                               in.string() + " -o " + (base / "parts").string() +
                                   " -state " + ckpt + " -stop_after 4",
                               base / "p1.log"),
             0)
      << plc_test::readFile (base / "p1.log");
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_sequence",
                               in.string() + " -o " + (base / "parts").string() +
                                   " -state " + ckpt + " -stop_after 3",
                               base / "p2.log"),
             0);
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_sequence",
                               in.string() + " -o " + (base / "parts").string() +
                                   " -state " + ckpt,
                               base / "p3.log"),
             0)
      << plc_test::readFile (base / "p3.log");
  EXPECT_NE (plc_test::readFile (base / "p3.log").find ("7 keyframes already done"),
             std::string::npos)
      << plc_test::readFile (base / "p3.log");
  {
    // The global rows of the three runs number on as if the run had never stopped.
    std::istringstream timings (plc_test::readFile (base / "parts" / "timings.csv"));
    std::size_t expected = 0;
    for (std::string line; std::getline (timings, line);)
      if (line.rfind ("global,", 0) == 0) {
        EXPECT_EQ (line.substr (7, line.find (',', 7) - 7), std::to_string (expected++))
            << line;
      }
    EXPECT_GE (expected, 3u) << "each of the three runs writes global rows";
  }
  EXPECT_EQ (plc_test::readFile (base / "whole" / "map.pcd"),
             plc_test::readFile (base / "parts" / "map.pcd"))
      << "byte-identical maps";
  // A corrupt state is refused with a message and a non-zero exit.
  {
    std::ofstream f (ckpt, std::ios::binary | std::ios::trunc);
    f << "garbage";
  }
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_sequence",
                               in.string() + " -o " + (base / "x").string() +
                                   " -state " + ckpt,
                               base / "bad.log"),
             0);
  EXPECT_NE (plc_test::readFile (base / "bad.log").find ("state.ckpt"),
             std::string::npos)
      << plc_test::readFile (base / "bad.log");
}

TEST (SequenceApp, BadInputGivesAClearError)
{
  const fs::path dir = plc_test::tempDir ("seqapp_bad");
  EXPECT_NE (
      plc_test::runApp ("pcl_live_cluster_sequence",
                        (dir / "nowhere").string() + " -o " + (dir / "o").string(),
                        dir / "a.log"),
      0);
  EXPECT_NE (plc_test::readFile (dir / "a.log").find ("nowhere"), std::string::npos);
  fs::create_directories (dir / "empty");
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_sequence",
                               (dir / "empty").string() + " -o " + (dir / "o").string(),
                               dir / "b.log"),
             0);
  EXPECT_NE (plc_test::runApp (
                 "pcl_live_cluster_sequence", (dir / "empty").string(), dir / "c.log"),
             0); // no -o
  {
    std::ofstream f (dir / "empty" / "broken.pcd");
    f << "VERSION 0.7\nFIELDS x y\n";
  }
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_sequence",
                               (dir / "empty").string() + " -o " + (dir / "o").string(),
                               dir / "d.log"),
             0);
  EXPECT_NE (plc_test::readFile (dir / "d.log").find ("broken.pcd"), std::string::npos)
      << plc_test::readFile (dir / "d.log");
}

namespace {
// feature_id -> cluster of a map_features.csv.
std::map<std::uint64_t, std::int64_t>
mapClusters (const fs::path& csv)
{
  std::map<std::uint64_t, std::int64_t> clusters;
  std::istringstream in (plc_test::readFile (csv));
  std::string line;
  std::getline (in, line); // header
  while (std::getline (in, line))
    clusters[std::stoull (line.substr (0, line.find (',')))] =
        std::stoll (line.substr (line.rfind (',') + 1));
  return clusters;
}

// The partition of a feature_id -> cluster map: its clusters as sets of ids.
std::set<std::set<std::uint64_t>>
partition (const std::map<std::uint64_t, std::int64_t>& clusters)
{
  std::map<std::int64_t, std::set<std::uint64_t>> by_cluster;
  for (const auto& [id, c] : clusters)
    by_cluster[c].insert (id);
  std::set<std::set<std::uint64_t>> result;
  for (auto& e : by_cluster)
    result.insert (std::move (e.second));
  return result;
}
} // namespace

TEST (SequenceApp, RealKitchenSequenceEndToEnd)
{
  PLC_REQUIRE_SHARED_DATA (kitchen, "7scenes-kitchen");
  const fs::path dir = plc_test::tempDir ("seqapp_kitchen");
  const fs::path out = dir / "out";
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_sequence",
                               kitchen + " -o " + out.string() +
                                   " -schedule latest -write_keyframes " +
                                   (dir / "kf").string() + " -export_abc " +
                                   (dir / "graph.abc").string(),
                               dir / "log"),
             0)
      << plc_test::readFile (dir / "log");
  pcl::PointCloud<pcl::PointXYZRGBL> map;
  ASSERT_EQ (pcl::io::loadPCDFile ((out / "map.pcd").string(), map), 0);
  std::set<std::uint32_t> clusters;
  for (const auto& p : map) {
    clusters.insert (p.label);
    EXPECT_TRUE (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z));
  }
  // The figures of the README's real-sequence table (default method, dense):
  // 7 keyframes, 608 map features, 27 persistent clusters (29 before the
  // dense fold tolerance followed the frame's depth noise; 580 and 24 before
  // tracks lived through frames without depth).
  const std::string log = plc_test::readFile (dir / "log");
  EXPECT_NE (log.find ("Done: 7 keyframes this run"), std::string::npos) << log;
  EXPECT_NEAR (static_cast<double> (map.size()), 608.0, 20.0);
  EXPECT_NEAR (static_cast<double> (clusters.size()), 27.0, 1.0)
      << "-I 1.6 gives 23, -I 2.6 gives 30";
  const auto dense = mapClusters (out / "map_features.csv");
  EXPECT_EQ (dense.size(), map.size());
  EXPECT_GT (fs::file_size (dir / "graph.abc"), 1000u);
  // The co-occurrence graph of this real run: our MCL and the reference mcl
  // give the same set of clusters.
  plc_test::expectSameClustersAsMcl ((dir / "graph.abc").string());
  // The keyframes written out re-run as a folder of keyframe PCDs. They are
  // sparse, so the folder runs the sparse stage: the same partition, id for
  // id, as the RGB-D sequence with -method sparse (measured 14 clusters).
  ASSERT_EQ (
      plc_test::runApp ("pcl_live_cluster_sequence",
                        (dir / "kf").string() + " -o " + (dir / "again").string(),
                        dir / "log2"),
      0)
      << plc_test::readFile (dir / "log2");
  ASSERT_EQ (plc_test::runApp ("pcl_live_cluster_sequence",
                               kitchen + " -o " + (dir / "sparse").string() +
                                   " -method sparse",
                               dir / "log4"),
             0)
      << plc_test::readFile (dir / "log4");
  const auto again = mapClusters (dir / "again" / "map_features.csv"),
             sparse = mapClusters (dir / "sparse" / "map_features.csv");
  EXPECT_EQ (again.size(), map.size());
  EXPECT_EQ (partition (again), partition (sparse))
      << "the written keyframes do not re-run as the sequence did";
  EXPECT_EQ (plc_test::readFile (dir / "again" / "map_features.csv"),
             plc_test::readFile (dir / "sparse" / "map_features.csv"));
  EXPECT_NEAR (static_cast<double> (partition (sparse).size()), 14.0, 3.0);

  // Pictures on a machine without a display: the app starts a private Xvfb
  // (or says what to install) and leaves the map render, overlays and plot.
  const std::string no_display = "env -u DISPLAY ";
  const int rc =
      std::system ((no_display + plc_test::appDir() + "/pcl_live_cluster_sequence " +
                    kitchen + " -o " + (dir / "pictures").string() +
                    " -render -video " + (dir / "pictures" / "overlays.avi").string() +
                    " > " + (dir / "log3").string() + " 2>&1")
                       .c_str());
  if (std::system ("command -v Xvfb > /dev/null 2>&1") == 0) {
    ASSERT_EQ (rc, 0) << plc_test::readFile (dir / "log3");
    const fs::path render = dir / "pictures" / "render";
    for (const char* f : {"map.png",
                          "timings.png",
                          "overlay-keyframe-000000.png",
                          "stages-keyframe-000000.png"})
      EXPECT_GT (fs::file_size (render / f), 1000u) << f;
    // The scene around the map, and the overlays as one video of 7 frames.
    pcl::PointCloud<pcl::PointXYZRGB> around;
    ASSERT_EQ (pcl::io::loadPCDFile ((render / "surroundings.pcd").string(), around),
               0);
    EXPECT_GT (around.size(), 10000u);
    cv::VideoCapture video ((dir / "pictures" / "overlays.avi").string());
    ASSERT_TRUE (video.isOpened());
    int frames = 0;
    for (cv::Mat f; video.read (f); ++frames)
      EXPECT_EQ (f.cols, 640);
    EXPECT_EQ (frames, 7);
    for (int k = 0; k < 7; ++k) {
      char name[48];
      std::snprintf (name, sizeof (name), "overlay-keyframe-%06d.png", k);
      const cv::Mat overlay = cv::imread ((render / name).string(), cv::IMREAD_COLOR);
      EXPECT_EQ (overlay.cols, 640) << name;
      EXPECT_EQ (overlay.rows, 480) << name;
    }
    // The map render shows the persistent clusters in their palette colours:
    // most of the 29 with a few pixels each (points are drawn flat).
    const cv::Mat img = cv::imread ((render / "map.png").string(), cv::IMREAD_COLOR);
    ASSERT_FALSE (img.empty());
    std::size_t shown = 0;
    for (const std::uint32_t label : clusters) {
      const plc::PaletteColour c = plc::clusterColour (label);
      int pixels = 0;
      for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) {
          const cv::Vec3b& v = img.at<cv::Vec3b> (y, x);
          pixels += std::abs (v[2] - c.r) <= 8 && std::abs (v[1] - c.g) <= 8 &&
                    std::abs (v[0] - c.b) <= 8;
        }
      shown += pixels >= 9;
    }
    std::cout << shown << " of " << clusters.size()
              << " persistent clusters drawn in map.png" << std::endl;
    EXPECT_GE (shown, clusters.size() * 3 / 4)
        << "of " << clusters.size() << " clusters in map.png";
  }
  else {
    EXPECT_NE (rc, 0);
    EXPECT_NE (plc_test::readFile (dir / "log3").find ("install xvfb"),
               std::string::npos)
        << plc_test::readFile (dir / "log3");
    EXPECT_FALSE (plc_test::inCI()) << "CI installs xvfb";
  }
}
