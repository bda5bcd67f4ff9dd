/*
 * pcl_live_cluster - implementation of LiveClustering (Angeli & Davison,
 * BMVC 2010, section 2).
 */
#pragma once

#include <pcl/common/time.h>
#include <pcl/console/print.h>
#include <pcl/type_traits.h>

#include <pcl_live_cluster/sequence/impl/little_endian.h>
#include <pcl_live_cluster/sequence/live_clustering.h>

#include <cstring>
#include <numeric>

namespace pcl {
namespace live_cluster {
namespace detail {
/** Opening of the live pipeline's part of a checkpoint's user blob. */
constexpr char kLiveStateMagic[8] = {'P', 'L', 'C', 'L', 'I', 'V', 'E', '\0'};
constexpr std::uint32_t kLiveStateVersion = 1;
} // namespace detail

template <typename PointT>
LiveClustering<PointT>::LiveClustering()
{
  result_ = std::make_shared<SequenceClusteringResult>();
  thread_ = std::thread ([this] { worker(); });
  refresh_thread_ = std::thread ([this] { refresher(); });
}

template <typename PointT>
LiveClustering<PointT>::~LiveClustering()
{
  {
    std::lock_guard<std::mutex> lock (mutex_);
    stop_ = true;
  }
  work_cv_.notify_all();
  refresh_cv_.notify_all();
  thread_.join();
  refresh_thread_.join();
}

template <typename PointT>
void
LiveClustering<PointT>::setParameters (const LiveClusteringParameters& params)
{
  setMinObservations (params.min_observations);
  setMarkovParameters (params.mcl);
  setSchedule (params.schedule);
  setGlobalUpdate (params.global_update);
  setFullRefreshInterval (params.full_refresh_interval);
  setIdSource (params.id_source);
  association_.setParameters (params.association);
}

template <typename PointT>
LiveClusteringParameters
LiveClustering<PointT>::getParameters() const
{
  LiveClusteringParameters p;
  {
    std::lock_guard<std::mutex> lock (mutex_);
    p.min_observations = accumulator_.getMinObservations();
    p.mcl = mcl_params_;
    p.schedule = schedule_;
    p.global_update = global_update_;
    p.full_refresh_interval = refresh_interval_;
  }
  p.id_source = id_source_;
  p.association = association_.getParameters();
  return p;
}

template <typename PointT>
void
LiveClustering<PointT>::setMinObservations (unsigned int n)
{
  std::lock_guard<std::mutex> lock (mutex_);
  accumulator_.setMinObservations (n);
}

template <typename PointT>
void
LiveClustering<PointT>::setMarkovParameters (const MarkovClusteringParameters& params)
{
  std::lock_guard<std::mutex> lock (mutex_);
  mcl_params_ = params;
}

template <typename PointT>
void
LiveClustering<PointT>::setResultCallback (ResultCallback callback)
{
  std::lock_guard<std::mutex> lock (mutex_);
  callback_ = std::move (callback);
}

template <typename PointT>
std::vector<std::uint64_t>
LiveClustering<PointT>::featureIds (const Keyframe<PointT>& keyframe,
                                    const pcl::Indices& features)
{
  if (!keyframe.ids.empty())
    return keyframe.ids;
  if constexpr (pcl::traits::has_label<PointT>::value) {
    if (id_source_ == IdSource::Automatic) {
      std::vector<std::uint64_t> ids;
      ids.reserve (features.size());
      for (const auto i : features)
        ids.push_back ((*keyframe.cloud)[i].label);
      return ids;
    }
  }
  return association_.associate (*keyframe.cloud, features);
}

template <typename PointT>
bool
LiveClustering<PointT>::addKeyframe (const Keyframe<PointT>& keyframe,
                                     KeyframeReport* report)
{
  if (!keyframe.cloud) {
    PCL_ERROR ("[pcl::live_cluster::LiveClustering::addKeyframe] The keyframe has no "
               "cloud!\n");
    return false;
  }
  pcl::IndicesPtr features (new pcl::Indices);
  if (keyframe.indices)
    *features = *keyframe.indices;
  else {
    features->resize (keyframe.cloud->size());
    std::iota (features->begin(), features->end(), 0);
  }
  for (const auto i : *features)
    if (i < 0 || static_cast<std::size_t> (i) >= keyframe.cloud->size()) {
      PCL_ERROR ("[pcl::live_cluster::LiveClustering::addKeyframe] Feature index %d "
                 "outside the cloud of %zu "
                 "points!\n",
                 static_cast<int> (i),
                 keyframe.cloud->size());
      return false;
    }
  if (!keyframe.ids.empty() && keyframe.ids.size() != features->size()) {
    PCL_ERROR (
        "[pcl::live_cluster::LiveClustering::addKeyframe] %zu ids for %zu features!\n",
        keyframe.ids.size(),
        features->size());
    return false;
  }

  std::string image_problem;
  if (!checkKeyframeImage (
          *keyframe.cloud, keyframe.image, keyframe.intrinsics, &image_problem)) {
    PCL_ERROR ("[pcl::live_cluster::LiveClustering::addKeyframe] Unusable keyframe "
               "image: %s!\n",
               image_problem.c_str());
    return false;
  }

  // One code path for every keyframe stage: KeyframeClustering (the
  // paper's, by default) is a KeyframeSegmenter like the others.
  KeyframeSegmenter<PointT>& stage =
      segmenter_ ? *segmenter_
                 : static_cast<KeyframeSegmenter<PointT>&> (*keyframe_stage_);
  if (stage.requiresOrganizedCloud() && !isOrganizedKeyframeCloud (*keyframe.cloud)) {
    PCL_ERROR ("[pcl::live_cluster::LiveClustering::addKeyframe] The keyframe "
               "segmenter %s needs an organized "
               "cloud, not %u x %u points!\n",
               stage.segmenterName().c_str(),
               keyframe.cloud->width,
               keyframe.cloud->height);
    return false;
  }
  std::vector<pcl::PointIndices> clusters;
  if (!stage.segmentKeyframe (keyframe, features, clusters)) {
    PCL_ERROR ("[pcl::live_cluster::LiveClustering::addKeyframe] The keyframe "
               "segmenter %s failed!\n",
               stage.segmenterName().c_str());
    return false;
  }
  const KeyframeClusteringTimings timings = stage.lastTimings();

  const std::vector<std::uint64_t> ids = featureIds (keyframe, *features);
  std::unordered_map<pcl::index_t, int> cluster_of;
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto i : clusters[c].indices)
      cluster_of[i] = static_cast<int> (c);
  std::vector<int> labels (features->size(), -1);
  for (std::size_t k = 0; k < features->size(); ++k) {
    const auto it = cluster_of.find ((*features)[k]);
    if (it != cluster_of.end())
      labels[k] = it->second;
  }

  AddKeyframeResult accumulated;
  std::size_t index = 0;
  {
    std::lock_guard<std::mutex> lock (mutex_);
    accumulated = accumulator_.addKeyframe (ids, labels);
    for (std::size_t k = 0; k < features->size(); ++k) {
      if (labels[k] < 0 || ids[k] == INVALID_FEATURE_ID)
        continue;
      const PointT& p = (*keyframe.cloud)[(*features)[k]];
      MapFeature& m = map_[ids[k]];
      m.position_sum += p.getVector3fMap().template cast<double>();
      ++m.observations;
      m.r = p.r;
      m.g = p.g;
      m.b = p.b;
    }
    for (std::size_t k = 0; k < features->size(); ++k)
      if (labels[k] >= 0 && ids[k] != INVALID_FEATURE_ID)
        changed_.insert (ids[k]);
    index = keyframes_added_++;
    if (schedule_ == Schedule::EveryKeyframe)
      queue_.push_back (takeSnapshot());
  }
  work_cv_.notify_one();

  if (report) {
    report->clusters = std::move (clusters);
    report->ids = ids;
    report->labels = std::move (labels);
    report->features = *features;
    report->timings = timings;
    report->accumulated = accumulated;
    report->index = index;
  }
  return true;
}

template <typename PointT>
typename LiveClustering<PointT>::Snapshot
LiveClustering<PointT>::takeSnapshot()
{
  Snapshot s;
  pcl::StopWatch sw;
  s.graph = std::make_shared<const CooccurrenceGraph> (accumulator_.graph());
  s.keyframes = keyframes_added_;
  s.graph_ms = sw.getTime();
  s.changed.swap (changed_);
  return s;
}

template <typename PointT>
bool
LiveClustering<PointT>::pending() const
{
  if (schedule_ == Schedule::EveryKeyframe)
    return !queue_.empty();
  return keyframes_added_ > keyframes_done_;
}

template <typename PointT>
bool
LiveClustering<PointT>::incremental() const
{
  if (global_update_ == GlobalUpdate::Automatic)
    return schedule_ == Schedule::Latest;
  return global_update_ == GlobalUpdate::Incremental;
}

template <typename PointT>
void
LiveClustering<PointT>::refresher()
{
  detail::yieldToForegroundThreads();
  for (;;) {
    std::shared_ptr<const CooccurrenceGraph> graph;
    IncrementalMarkovParameters params;
    std::size_t generation = 0;
    {
      std::unique_lock<std::mutex> lock (mutex_);
      refresh_cv_.wait (lock, [this] { return stop_ || refresh_graph_; });
      if (stop_)
        return;
      graph = std::move (refresh_graph_);
      refresh_graph_.reset();
      params.mcl = mcl_params_;
      generation = state_generation_;
    }
    IncrementalMarkovClustering full;
    full.setParameters (params);
    const bool ok = full.clusterAll (*graph);
    std::lock_guard<std::mutex> lock (mutex_);
    if (generation != state_generation_)
      ; // a state was loaded meanwhile: this partition is of another map
    else if (ok) {
      refresh_clusters_ = full.clusters();
      refresh_ready_ = true;
    }
    else
      PCL_ERROR ("[pcl::live_cluster::LiveClustering::refresher] MCL refused the graph "
                 "of %zu keyframes (see the error above)\n",
                 refresh_keyframes_);
    refresh_running_ = false;
  }
}

template <typename PointT>
void
LiveClustering<PointT>::worker()
{
  for (;;) {
    Snapshot snap;
    MarkovClusteringParameters params;
    ResultCallback callback;
    ResultPtr previous;
    bool use_incremental = false;
    bool background_refresh = false;
    std::size_t refresh_interval = 0;
    bool adopt = false;
    std::size_t adopted_keyframes = 0;
    std::vector<std::vector<std::uint64_t>> adopted;
    {
      std::unique_lock<std::mutex> lock (mutex_);
      work_cv_.wait (lock, [this] { return stop_ || pending(); });
      if (stop_)
        return;
      running_ = true;
      if (!queue_.empty()) {
        snap = std::move (queue_.front());
        queue_.pop_front();
      }
      else
        snap = takeSnapshot();
      params = mcl_params_;
      callback = callback_;
      previous = result_;
      use_incremental = incremental();
      background_refresh = schedule_ == Schedule::Latest;
      refresh_interval = refresh_interval_;
      if (refresh_outstanding_ && refresh_ready_) {
        adopted.swap (refresh_clusters_);
        adopted_keyframes = refresh_keyframes_;
        refresh_ready_ = false;
        refresh_outstanding_ = false;
        adopt = true;
      }
      else if (refresh_outstanding_ && !refresh_running_ && !refresh_graph_)
        refresh_outstanding_ = false; // the refresh failed: a later one is tried
    }

    auto result = std::make_shared<SequenceClusteringResult>();
    const CooccurrenceGraph& graph = *snap.graph;
    result->keyframes = snap.keyframes;
    result->features = graph.ids.size();
    result->edges = static_cast<std::size_t> (graph.probabilities.nonZeros()) / 2;
    result->graph_ms = snap.graph_ms;
    IncrementalMarkovParameters inc_params = incremental_.getParameters();
    inc_params.mcl = params;
    incremental_.setParameters (inc_params);
    IncrementalMarkovReport report;
    pcl::StopWatch sw;
    if (!use_incremental)
      result->ok = incremental_.clusterAll (graph, &report);
    else {
      // Changes since the graph of an outstanding refresh are applied again
      // on top of its partition once it is adopted.
      if (refresh_outstanding_ || adopt)
        changed_since_refresh_.insert (snap.changed.begin(), snap.changed.end());
      const std::unordered_set<std::uint64_t>* changed = &snap.changed;
      if (adopt) {
        incremental_.adopt (std::move (adopted));
        last_full_keyframes_ = adopted_keyframes;
        changed = &changed_since_refresh_;
      }
      const bool due = refresh_interval > 0 &&
                       snap.keyframes >= last_full_keyframes_ + refresh_interval;
      if (due && !background_refresh)
        result->ok = incremental_.clusterAll (graph, &report);
      else
        result->ok = incremental_.update (graph, *changed, &report);
      if (adopt)
        changed_since_refresh_.clear();
      if (result->ok && report.full)
        last_full_keyframes_ = snap.keyframes;
      else if (result->ok && due && background_refresh && !refresh_outstanding_) {
        std::lock_guard<std::mutex> lock (mutex_);
        refresh_graph_ = snap.graph;
        refresh_keyframes_ = snap.keyframes;
        refresh_running_ = true;
        refresh_outstanding_ = true;
        changed_since_refresh_.clear();
        refresh_cv_.notify_one();
      }
    }
    result->mcl_ms = sw.getTime();
    result->iterations = report.iterations;
    result->region_nodes = report.region_nodes;
    result->full = report.full;
    if (result->ok) {
      tracker_.update (incremental_.clusters());
      result->labels = tracker_.labels();
      result->clusters = incremental_.clusters().size();
      result->stability = tracker_.lastStability();
    }
    else {
      PCL_ERROR ("[pcl::live_cluster::LiveClustering::worker] MCL refused the "
                 "co-occurrence graph of %zu "
                 "keyframes; keeping the previous labels.\n",
                 snap.keyframes);
      result->labels = previous->labels;
      result->clusters = previous->clusters;
    }
    result->computed_at = std::chrono::steady_clock::now();
    // The callback runs before the result is published, so that flush()
    // returns only after it.
    if (callback)
      callback (*result);
    {
      std::lock_guard<std::mutex> lock (mutex_);
      result_ = result;
      keyframes_done_ = snap.keyframes;
      running_ = false;
    }
    done_cv_.notify_all();
  }
}

template <typename PointT>
typename LiveClustering<PointT>::ResultPtr
LiveClustering<PointT>::clusterLabels() const
{
  std::lock_guard<std::mutex> lock (mutex_);
  return result_;
}

template <typename PointT>
double
LiveClustering<PointT>::labelsAge() const
{
  std::lock_guard<std::mutex> lock (mutex_);
  if (result_->keyframes == 0 && result_->labels.empty())
    return 0.0;
  return std::chrono::duration<double> (std::chrono::steady_clock::now() -
                                        result_->computed_at)
      .count();
}

template <typename PointT>
std::size_t
LiveClustering<PointT>::keyframesAdded() const
{
  std::lock_guard<std::mutex> lock (mutex_);
  return keyframes_added_;
}

template <typename PointT>
void
LiveClustering<PointT>::flush()
{
  std::unique_lock<std::mutex> lock (mutex_);
  done_cv_.wait (lock, [this] {
    return keyframes_done_ >= keyframes_added_ && !running_ && queue_.empty();
  });
}

template <typename PointT>
std::unordered_map<std::uint64_t, MapFeature>
LiveClustering<PointT>::mapFeatures() const
{
  std::lock_guard<std::mutex> lock (mutex_);
  return map_;
}

template <typename PointT>
CooccurrenceGraph
LiveClustering<PointT>::graph() const
{
  std::lock_guard<std::mutex> lock (mutex_);
  return accumulator_.graph();
}

template <typename PointT>
bool
LiveClustering<PointT>::saveState (const std::string& path, std::string* error)
{
  flush();
  std::lock_guard<std::mutex> lock (mutex_);
  std::vector<std::uint8_t> blob (detail::kLiveStateMagic, detail::kLiveStateMagic + 8);
  detail::putLE (blob, detail::kLiveStateVersion);
  detail::putLE (blob, static_cast<std::uint64_t> (keyframes_added_));
  tracker_.serialize (blob);
  // The map, sorted by id so that the same state gives the same bytes.
  std::vector<std::uint64_t> ids;
  ids.reserve (map_.size());
  for (const auto& e : map_)
    ids.push_back (e.first);
  std::sort (ids.begin(), ids.end());
  detail::putLE (blob, static_cast<std::uint64_t> (ids.size()));
  for (const auto id : ids) {
    const MapFeature& m = map_.at (id);
    detail::putLE (blob, id);
    detail::putLE (blob, m.observations);
    for (int k = 0; k < 3; ++k)
      detail::putLE (blob, m.position_sum[k]);
    detail::putLE (blob, m.r);
    detail::putLE (blob, m.g);
    detail::putLE (blob, m.b);
  }
  association_.map().serialize (blob);
  accumulator_.setUserBlob (std::move (blob));
  return accumulator_.save (path, error);
}

template <typename PointT>
bool
LiveClustering<PointT>::loadState (const std::string& path, std::string* error)
{
  flush();
  CooccurrenceAccumulator accumulator;
  if (!accumulator.load (path, error))
    return false;
  auto fail = [&] (const std::string& what) {
    if (error)
      *error = path + ": " + what;
    PCL_ERROR ("[pcl::live_cluster::LiveClustering::loadState] %s: %s\n",
               path.c_str(),
               what.c_str());
    return false;
  };
  const std::vector<std::uint8_t>& blob = accumulator.getUserBlob();
  const std::uint8_t* data = blob.data();
  const std::size_t size = blob.size();
  std::size_t pos = 0;
  if (size < 8 || std::memcmp (data, detail::kLiveStateMagic, 8) != 0)
    return fail ("not a checkpoint of the live pipeline (no PLCLIVE state)");
  pos = 8;
  std::uint32_t version = 0;
  std::uint64_t keyframes = 0;
  if (!detail::getLE (data, size, pos, version) || version != detail::kLiveStateVersion)
    return fail ("live pipeline state of unsupported version " +
                 std::to_string (version));
  if (!detail::getLE (data, size, pos, keyframes))
    return fail ("truncated live pipeline state");
  ClusterIdTracker tracker;
  std::size_t used = 0;
  std::string why;
  if (!tracker.deserialize (data + pos, size - pos, &why, &used))
    return fail (why);
  pos += used;
  std::uint64_t count = 0;
  if (!detail::getLE (data, size, pos, count) || count > (size - pos) / 39)
    return fail ("truncated map");
  std::unordered_map<std::uint64_t, MapFeature> map;
  map.reserve (static_cast<std::size_t> (count));
  for (std::uint64_t i = 0; i < count; ++i) {
    std::uint64_t id = 0;
    MapFeature m;
    bool ok = detail::getLE (data, size, pos, id) &&
              detail::getLE (data, size, pos, m.observations);
    for (int k = 0; k < 3; ++k)
      ok = ok && detail::getLE (data, size, pos, m.position_sum[k]);
    ok = ok && detail::getLE (data, size, pos, m.r) &&
         detail::getLE (data, size, pos, m.g) && detail::getLE (data, size, pos, m.b);
    if (!ok)
      return fail ("truncated map");
    map[id] = m;
  }
  FeatureAssociation<PointT> association;
  association.setTolerance (association_.getTolerance());
  if (!association.map().deserialize (blob, pos, &used, &why))
    return fail (why);

  std::lock_guard<std::mutex> lock (mutex_);
  accumulator_.swapState (accumulator);
  map_.swap (map);
  tracker_ = tracker;
  association_.map() = association.map();
  keyframes_added_ = keyframes_done_ = static_cast<std::size_t> (keyframes);
  queue_.clear();
  changed_.clear();
  // The partition of the incremental update is not saved: the first run after
  // a restore clusters the whole graph.
  incremental_.clear();
  last_full_keyframes_ = keyframes_added_;
  ++state_generation_;
  refresh_graph_.reset();
  refresh_ready_ = false;
  refresh_outstanding_ = false;
  changed_since_refresh_.clear();
  auto result = std::make_shared<SequenceClusteringResult>();
  result->labels = tracker_.labels();
  result->keyframes = keyframes_added_;
  result->computed_at = std::chrono::steady_clock::now();
  result_ = result;
  return true;
}
} // namespace live_cluster
} // namespace pcl

#define PCL_INSTANTIATE_LiveClustering(T)                                              \
  template class pcl::live_cluster::LiveClustering<T>;
