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
namespace detail {
/** Lowers the calling thread's scheduling priority (Linux: nice 19 for the
 * thread alone); false where the platform cannot. LiveClustering's
 * from-scratch refresh calls it so that it never delays the region updates
 * that make a keyframe's labels, on the same core. */
bool
yieldToForegroundThreads ();
} // namespace detail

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

/** \brief Schedule of LiveClustering's global stage (LiveClustering::Schedule). */
enum class LiveSchedule {
  /** At most one MCL run in flight, the graph as it is when one ends (the
   * live default; results depend on timing). */
  Latest,
  /** The graph after each keyframe, clustered in order: results are a
   * deterministic function of the keyframes. */
  EveryKeyframe
};
/** \brief Where feature ids come from when a keyframe gives none
 * (LiveClustering::IdSource). */
enum class LiveIdSource {
  /** The label field for point types that have one, else association. */
  Automatic,
  /** Always by 3D proximity with the map (FeatureAssociation). */
  Association
};
/** \brief How a global run clusters the graph (LiveClustering::GlobalUpdate). */
enum class LiveGlobalUpdate {
  /** Incremental with Latest, Full with EveryKeyframe (default). */
  Automatic,
  /** MCL on the whole graph every run (the paper's section 2.2). */
  Full,
  /** Only the region the new keyframes changed (IncrementalMarkovClustering),
   * with the whole graph clustered from scratch every
   * full_refresh_interval keyframes: on a thread of its own under Latest,
   * so that no run waits for it, in the run itself under EveryKeyframe. */
  Incremental
};

/** \brief Parameters of LiveClustering's sequence stage (the keyframe
 * stage has its own: keyframeClustering ().setParameters, or the segmenter's). */
struct LiveClusteringParameters {
  /** Keyframes a feature must be seen in to enter the global stage (paper,
   * section 4 on unreliable features: 2). */
  unsigned int min_observations = 2;
  /** MCL of the global stage (paper: inflation 2, mcl's defaults). */
  MarkovClusteringParameters mcl;
  /** Schedule of the global stage (default Latest; not in the paper, whose
   * MCL runs in the background as it can). */
  LiveSchedule schedule = LiveSchedule::Latest;
  /** How global runs cluster the graph (default Automatic). */
  LiveGlobalUpdate global_update = LiveGlobalUpdate::Automatic;
  /** Keyframes between two from-scratch runs of the incremental update
   * (default 20; 0: never after the first). */
  std::size_t full_refresh_interval = 20;
  /** Id source for keyframes without ids (default Automatic). */
  LiveIdSource id_source = LiveIdSource::Automatic;
  /** Association of keyframes without ids (tolerance 0.02, dimensionless). */
  FeatureAssociationParameters association;

  /** \brief The live default (the default-constructed struct). */
  static LiveClusteringParameters
  live ()
  {
    return {};
  }
  /** \brief Results independent of timing: every keyframe's graph clustered
   * in order with full MCL (what the sequence app runs by default). */
  static LiveClusteringParameters
  reproducible ()
  {
    LiveClusteringParameters p;
    p.schedule = LiveSchedule::EveryKeyframe;
    return p;
  }
};

/** \brief The live pipeline of the paper: keyframe clustering, co-occurrence
 * accumulation and background MCL with persistent cluster ids.
 *
 * addKeyframe runs the keyframe stage on the caller's thread: by default
 * KeyframeClustering (section 2.1, a few ms for 300 features; configure it
 * through keyframeClustering (), e.g. with
 * setParameters (KeyframeClusteringParameters::dense ()) for organized RGB-D
 * keyframes), or any KeyframeSegmenter set with setKeyframeSegmenter (e.g.
 * LccpKeyframeSegmenter). Both run through the one KeyframeSegmenter
 * interface; a keyframe the stage fails on is refused (addKeyframe false). It then
 * updates the CooccurrenceAccumulator, and wakes the global stage, which runs MCL on
 * the co-occurrence graph in a background thread. The caller's thread never waits for
 * MCL: it only takes the accumulator's lock for the time of an update, or of copying
 * the graph out. Results get persistent ids (ClusterIdTracker) and are published
 * atomically; clusterLabels() returns the latest one at any time, from any thread.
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
  using Schedule = LiveSchedule;
  using IdSource = LiveIdSource;
  using GlobalUpdate = LiveGlobalUpdate;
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
    return *keyframe_stage_;
  }

  /** \brief Replaces the keyframe stage by \a segmenter (nullptr: back to
   * keyframeClustering (); getKeyframeSegmenter () is then nullptr). The accumulator
   * and MCL are the same whatever the keyframe stage; a segmenter that
   * requiresOrganizedCloud () makes addKeyframe refuse keyframes whose cloud is not
   * organized. Set it before addKeyframe, from the thread that adds keyframes. */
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

  /** \brief Sets every parameter of the sequence stage at once (before
   * addKeyframe); the setters below change one field each. */
  void
  setParameters (const LiveClusteringParameters& params);
  /** \brief The parameters in use. */
  LiveClusteringParameters
  getParameters () const;

  /** \brief Minimum number of keyframes a feature must be seen in to enter the
   * global stage (default 2: the paper's section 4 on unreliable features). */
  void
  setMinObservations (unsigned int n);
  unsigned int
  getMinObservations () const
  {
    return getParameters().min_observations;
  }
  /** \brief MCL parameters (inflation 2, mcl's defaults). */
  void
  setMarkovParameters (const MarkovClusteringParameters& params);
  MarkovClusteringParameters
  getMarkovParameters () const
  {
    return getParameters().mcl;
  }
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
  GlobalUpdate
  getGlobalUpdate () const
  {
    std::lock_guard<std::mutex> lock (mutex_);
    return global_update_;
  }
  /** \brief Keyframes between two from-scratch runs of the incremental
   * update (default 20; 0: never after the first). */
  void
  setFullRefreshInterval (std::size_t keyframes)
  {
    std::lock_guard<std::mutex> lock (mutex_);
    refresh_interval_ = keyframes;
  }
  std::size_t
  getFullRefreshInterval () const
  {
    std::lock_guard<std::mutex> lock (mutex_);
    return refresh_interval_;
  }
  /** \brief Id source for keyframes without ids (default Automatic). */
  void
  setIdSource (IdSource source)
  {
    id_source_ = source;
  }
  IdSource
  getIdSource () const
  {
    return id_source_;
  }
  /** \brief Tolerance of the association (relative, default 0.02; see
   * AssociationMap). */
  void
  setAssociationTolerance (double tolerance)
  {
    association_.setTolerance (tolerance);
  }
  double
  getAssociationTolerance () const
  {
    return association_.getTolerance();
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

  /** The default keyframe stage, run when segmenter_ is null. */
  std::shared_ptr<KeyframeClustering<PointT>> keyframe_stage_ =
      std::make_shared<KeyframeClustering<PointT>>();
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
