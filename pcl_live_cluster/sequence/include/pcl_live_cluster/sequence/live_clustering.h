/*
 * pcl_live_cluster - the live two-stage pipeline of Angeli & Davison, "Live
 * Feature Clustering in Video Using Appearance and 3D Geometry", BMVC 2010,
 * section 2: per-keyframe clustering on the caller's thread, co-occurrence
 * accumulation, and MCL sequence clustering amortised in the background.
 */
#pragma once

#include <pcl_live_cluster/keyframe/keyframe.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>
#include <pcl_live_cluster/keyframe/keyframe_segmenter.h>
#include <pcl_live_cluster/sequence/cluster_id_tracker.h>
#include <pcl_live_cluster/sequence/cooccurrence_accumulator.h>
#include <pcl_live_cluster/sequence/feature_association.h>
#include <pcl_live_cluster/sequence/incremental_markov_clustering.h>
#include <pcl_live_cluster/sequence/markov_clustering.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <unordered_set>

namespace pcl {
namespace live_cluster {
/** \brief One result of the global stage. */
struct SequenceClusteringResult {
  /** Feature id -> persistent cluster id (features in the global stage only). */
  std::unordered_map<std::uint64_t, std::uint32_t> labels;
  /** Keyframes the result includes (the first \a keyframes added). */
  std::size_t keyframes = 0;
  /** Nodes (features observed in at least minObservations keyframes) and
   * undirected edges (pairs with p > 0) of the graph clustered. */
  std::size_t features = 0;
  std::size_t edges = 0;
  /** Clusters found (singletons included). */
  std::size_t clusters = 0;
  /** Time to take the graph off the accumulator, and of MCL itself, ms. */
  double graph_ms = 0.0;
  double mcl_ms = 0.0;
  /** MCL iterations. */
  int iterations = 0;
  /** Nodes MCL ran on: the whole graph, or the region an incremental update
   * re-clustered (IncrementalMarkovClustering). */
  std::size_t region_nodes = 0;
  /** True when the whole graph was clustered from scratch for this result. */
  bool full = true;
  /** Share of the features labelled in both this and the previous result
   * whose cluster id did not change (ClusterIdTracker::lastStability). */
  double stability = 1.0;
  /** False when MCL refused the graph; \a labels are then the previous ones. */
  bool ok = true;
  /** When the result was published. */
  std::chrono::steady_clock::time_point computed_at;
};

/** \brief What addKeyframe did with one keyframe. */
struct KeyframeReport {
  /** The keyframe clusters (cloud indices, largest first). */
  std::vector<pcl::PointIndices> clusters;
  /** Persistent id of every clustered feature, parallel to \a features. */
  std::vector<std::uint64_t> ids;
  /** Cluster of every feature (-1: skipped), parallel to \a features. */
  std::vector<int> labels;
  /** The keyframe's features (cloud indices). */
  pcl::Indices features;
  /** Timing of the keyframe stage. */
  KeyframeClusteringTimings timings;
  /** What the accumulator counted. */
  AddKeyframeResult accumulated;
  /** Index of this keyframe (0-based) in the sequence. */
  std::size_t index = 0;
};

/** \brief A feature of the map: mean world position, last colour, observations. */
struct MapFeature {
  Eigen::Vector3d position_sum = Eigen::Vector3d::Zero();
  std::uint32_t observations = 0;
  std::uint8_t r = 0, g = 0, b = 0;

  Eigen::Vector3d
  position () const
  {
    return observations ? Eigen::Vector3d (position_sum / observations) : position_sum;
  }
};

/** \brief The live pipeline of the paper: keyframe clustering, co-occurrence
 * accumulation and background MCL with persistent cluster ids.
 *
 * addKeyframe runs the keyframe stage on the caller's thread: by default
 * KeyframeClustering (section 2.1, a few ms for 300 features; configure it
 * through keyframeClustering (), e.g. with setDenseMode for organized RGB-D
 * keyframes), or any KeyframeSegmenter set with setKeyframeSegmenter (e.g.
 * LccpKeyframeSegmenter). It then updates the CooccurrenceAccumulator, and wakes the
 * global stage, which runs MCL on the co-occurrence graph in a background thread. The
 * caller's thread never waits for MCL: it only takes the accumulator's lock for the
 * time of an update, or of copying the graph out. Results get persistent ids
 * (ClusterIdTracker) and are published atomically; clusterLabels() returns the latest
 * one at any time, from any thread.
 *
 * Schedules of the global stage:
 * - Latest (live default): at most one MCL run in flight; when it ends and
 *   keyframes came in meanwhile, the next run takes the graph as it is then,
 *   so the global stage skips intermediate states under load.
 * - EveryKeyframe: the graph after each keyframe is queued and clustered in
 *   order, still in the background. Results (and persistent ids) are then a
 *   deterministic function of the keyframes, whatever the timing: what the
 *   sequence app uses by default so that runs are reproducible.
 *
 * \code
 * pcl::live_cluster::LiveClustering<pcl::PointXYZRGB> live;
 * live.addKeyframe (keyframe);           // local stage now, global in background
 * auto result = live.clusterLabels ();   // feature id -> persistent cluster id
 * live.flush ();                         // wait for a result with every keyframe
 * \endcode
 */
template <typename PointT>
class LiveClustering {
public:
  enum class Schedule { Latest, EveryKeyframe };
  /** \brief Where feature ids come from when a keyframe gives none. */
  enum class IdSource {
    /** The label field for point types that have one, else association. */
    Automatic,
    /** Always by 3D proximity with the map (FeatureAssociation). */
    Association
  };
  /** \brief How a global run clusters the graph. */
  enum class GlobalUpdate {
    /** Incremental with Latest, Full with EveryKeyframe (default). */
    Automatic,
    /** MCL on the whole graph every run (the paper's section 2.2). */
    Full,
    /** Only the region the new keyframes changed (IncrementalMarkovClustering),
     * with the whole graph clustered from scratch every
     * setFullRefreshInterval keyframes: on a thread of its own under Latest,
     * so that no run waits for it, in the run itself under EveryKeyframe. */
    Incremental
  };
  using ResultPtr = std::shared_ptr<const SequenceClusteringResult>;
  using ResultCallback = std::function<void (const SequenceClusteringResult&)>;

  LiveClustering();
  ~LiveClustering();
  LiveClustering (const LiveClustering&) = delete;
  LiveClustering&
  operator= (const LiveClustering&) = delete;

  /** \brief The keyframe stage, to set its parameters (before addKeyframe). */
  KeyframeClustering<PointT>&
  keyframeClustering ()
  {
    return keyframe_stage_;
  }

  /** \brief Replaces the keyframe stage by \a segmenter (nullptr: back to
   * keyframeClustering ()). The accumulator and MCL are the same whatever
   * the keyframe stage; a segmenter that requiresOrganizedCloud () makes
   * addKeyframe refuse keyframes whose cloud is not organized. Set it before
   * addKeyframe, from the thread that adds keyframes. */
  void
  setKeyframeSegmenter (typename KeyframeSegmenter<PointT>::Ptr segmenter)
  {
    segmenter_ = std::move (segmenter);
  }
  typename KeyframeSegmenter<PointT>::Ptr
  getKeyframeSegmenter () const
  {
    return segmenter_;
  }

  /** \brief Minimum number of keyframes a feature must be seen in to enter the
   * global stage (default 2: the paper's section 4 on unreliable features). */
  void
  setMinObservations (unsigned int n);
  /** \brief MCL parameters (inflation 2, mcl's defaults). */
  void
  setMarkovParameters (const MarkovClusteringParameters& params);
  /** \brief Schedule of the global stage (default Latest). */
  void
  setSchedule (Schedule schedule)
  {
    std::lock_guard<std::mutex> lock (mutex_); // the worker reads it in pending ()
    schedule_ = schedule;
  }
  Schedule
  getSchedule () const
  {
    std::lock_guard<std::mutex> lock (mutex_);
    return schedule_;
  }
  /** \brief How global runs cluster the graph (default Automatic). Set it
   * before addKeyframe. */
  void
  setGlobalUpdate (GlobalUpdate update)
  {
    std::lock_guard<std::mutex> lock (mutex_);
    global_update_ = update;
  }
  /** \brief Keyframes between two from-scratch runs of the incremental
   * update (default 20; 0: never after the first). */
  void
  setFullRefreshInterval (std::size_t keyframes)
  {
    std::lock_guard<std::mutex> lock (mutex_);
    refresh_interval_ = keyframes;
  }
  /** \brief Id source for keyframes without ids (default Automatic). */
  void
  setIdSource (IdSource source)
  {
    id_source_ = source;
  }
  /** \brief Tolerance of the association (relative, default 0.02; see
   * AssociationMap). */
  void
  setAssociationTolerance (double tolerance)
  {
    association_.setTolerance (tolerance);
  }
  /** \brief Called on the background thread after each global run. */
  void
  setResultCallback (ResultCallback callback);

  /** \brief Clusters one keyframe and adds it to the sequence statistics.
   * \return false (and adds nothing) when the keyframe has no cloud or its
   * ids do not match its features; \a report (optional) gets the details. */
  bool
  addKeyframe (const Keyframe<PointT>& keyframe, KeyframeReport* report = nullptr);

  /** \brief The latest published result (an empty one before the first). */
  ResultPtr
  clusterLabels () const;
  /** \brief Seconds since the latest result was published (0 before any). */
  double
  labelsAge () const;
  /** \brief Keyframes added so far. */
  std::size_t
  keyframesAdded () const;
  /** \brief Waits until a result includes every keyframe added so far. */
  void
  flush ();

  /** \brief The map: every feature seen, by id (mean position, colour). */
  std::unordered_map<std::uint64_t, MapFeature>
  mapFeatures () const;
  /** \brief A copy of the co-occurrence graph as it is now (for export). */
  CooccurrenceGraph
  graph () const;

  /** \brief Saves accumulator, map, cluster ids and keyframe count atomically
   * (flushes first, so that the ids saved match the keyframes saved). */
  bool
  saveState (const std::string& path, std::string* error = nullptr);
  /** \brief Restores a state written by saveState; refuses corrupt, truncated
   * or other-version files with a message and leaves the current state as it
   * was. Must be called before addKeyframe (or after flush). */
  bool
  loadState (const std::string& path, std::string* error = nullptr);

private:
  struct Snapshot {
    std::shared_ptr<const CooccurrenceGraph> graph;
    std::size_t keyframes = 0;
    double graph_ms = 0.0;
    std::unordered_set<std::uint64_t>
        changed; // features of the keyframes since the last snapshot
  };

  void
  worker ();
  void
  refresher ();
  bool
  incremental () const; // with mutex_ held
  bool
  pending () const; // with mutex_ held
  std::vector<std::uint64_t>
  featureIds (const Keyframe<PointT>& keyframe, const pcl::Indices& features);
  Snapshot
  takeSnapshot (); // with mutex_ held

  KeyframeClustering<PointT> keyframe_stage_;
  typename KeyframeSegmenter<PointT>::Ptr segmenter_;
  FeatureAssociation<PointT> association_;
  Schedule schedule_ = Schedule::Latest;
  IdSource id_source_ = IdSource::Automatic;

  // Shared state, under mutex_.
  mutable std::mutex mutex_;
  std::condition_variable work_cv_, done_cv_;
  CooccurrenceAccumulator accumulator_;
  std::unordered_map<std::uint64_t, MapFeature> map_;
  std::deque<Snapshot> queue_;
  std::unordered_set<std::uint64_t>
      changed_; // features of keyframes not yet in a snapshot
  GlobalUpdate global_update_ = GlobalUpdate::Automatic;
  std::size_t refresh_interval_ = 20;
  // The background from-scratch run of the incremental update (Latest).
  std::condition_variable refresh_cv_;
  std::shared_ptr<const CooccurrenceGraph> refresh_graph_; // to cluster, or null
  std::size_t refresh_keyframes_ = 0; // keyframes of refresh_graph_
  bool refresh_running_ = false;
  bool refresh_ready_ = false;
  bool refresh_outstanding_ = false; // handed to the refresher, not adopted yet
                                     // (worker, or loadState after flush)
  std::size_t state_generation_ =
      0; // loadState increments it: older refreshes are dropped
  std::vector<std::vector<std::uint64_t>> refresh_clusters_;
  std::size_t keyframes_added_ = 0;
  std::size_t keyframes_done_ = 0; // included in the latest published result
  bool running_ = false;           // a global run in flight
  bool stop_ = false;
  MarkovClusteringParameters mcl_params_;
  ResultCallback callback_;
  ResultPtr result_;

  // Touched by the worker only (and by save/load after flush).
  ClusterIdTracker tracker_;
  IncrementalMarkovClustering incremental_;
  std::size_t last_full_keyframes_ = 0; // keyframes of the last from-scratch partition
  std::unordered_set<std::uint64_t>
      changed_since_refresh_; // since the graph the refresh runs on

  std::thread thread_;
  std::thread refresh_thread_;
};
} // namespace live_cluster
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_live_cluster/sequence/impl/live_clustering.hpp>
#endif
