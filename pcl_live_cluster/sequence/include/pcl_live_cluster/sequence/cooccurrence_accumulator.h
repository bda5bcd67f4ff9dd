/*
 * pcl_live_cluster - live feature clustering with appearance and 3D geometry.
 *
 * Persistent sparse co-occurrence statistics of the sequence stage of Angeli &
 * Davison, "Live Feature Clustering in Video Using Appearance and 3D
 * Geometry", BMVC 2010, section 2.2.
 */
#pragma once

#include <Eigen/SparseCore>

#include <pcl_live_cluster/sequence/feature_id.h>

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace pcl {
namespace live_cluster {

/** \brief The co-occurrence graph handed to the global (MCL) stage.
 *
 * Node k is the feature ids[k]; ids are sorted ascending, so the graph is a
 * deterministic function of the accumulated counts. \a probabilities is
 * symmetric (ids.size () x ids.size ()), has a zero diagonal and holds an
 * entry p(i,j) = co-occurrences / co-observations only for pairs with p > 0.
 * Features meeting the minimum number of observations but without any edge
 * are still nodes (isolated: MCL makes them singletons).
 */
struct CooccurrenceGraph {
  std::vector<std::uint64_t> ids;
  Eigen::SparseMatrix<double> probabilities;
};

/** \brief Writes \a graph in mcl's label format (`mcl FILE --abc`, also read
 * by HipMCL): one line "id_a<TAB>id_b<TAB>p" per undirected edge (id_a <
 * id_b, p with 17 significant digits; mcl mirrors edges itself).
 * \param[in] include_isolated also write "id id 1" for nodes without any
 * edge, so that mcl knows them and lists them as singletons (mcl drops the
 * given loop and adds its own); default true.
 * \return false if the stream failed. */
bool
writeAbc (const CooccurrenceGraph& graph,
          std::ostream& os,
          bool include_isolated = true);

/** \brief Counts of one pair of features. */
struct PairCounts {
  /** Keyframes in which both features were observed (not skipped). */
  std::uint32_t co_observations = 0;
  /** Keyframes in which both fell in the same keyframe cluster. */
  std::uint32_t co_occurrences = 0;
};

/** \brief What CooccurrenceAccumulator::addKeyframe did with its input. */
struct AddKeyframeResult {
  /** False when the input was refused as a whole (ids and labels of different
   * sizes); nothing was counted, not even the keyframe. */
  bool accepted = false;
  /** Features counted (each one observation more). */
  std::size_t added = 0;
  /** Features ignored because their label was < 0 or their id was
   * INVALID_FEATURE_ID. */
  std::size_t skipped = 0;
  /** Features ignored because their id already appeared (not skipped) earlier
   * in the same keyframe. */
  std::size_t duplicates = 0;
  /** Features seen for the first time. */
  std::size_t new_features = 0;
  /** Pairs seen for the first time. */
  std::size_t new_pairs = 0;

  /** \brief Number of input features that were not counted. */
  std::size_t
  ignored () const
  {
    return skipped + duplicates;
  }
};

/** \brief Persistent, sparse accumulator of pairwise feature co-occurrences
 * over a video sequence (Angeli & Davison, BMVC 2010, section 2.2).
 *
 * After each keyframe has been clustered by the local stage, every pair of
 * its features gains one co-observation, and one co-occurrence if both fell
 * in the same keyframe cluster. The global stage clusters the graph of
 * p(i,j) = co-occurrences / co-observations with MCL. As remarked in the
 * paper's section 4, features seen in a single keyframe are unreliable: those
 * observed in fewer than \a min_observations keyframes (default 2) are left
 * out of graph ().
 *
 * Storage. Features are keyed by their persistent 64-bit id and mapped to a
 * dense 32-bit internal index (in order of first appearance). Each pair
 * {a, b} (a < b in dense index) is stored once, in the neighbour table of a:
 * an open-addressing hash table of 12-byte slots (neighbour index,
 * co-observations, co-occurrences as 32-bit counters) kept between 7/16 and
 * 7/8 full. Memory grows with the pairs actually seen (13.7 to 27.4 bytes
 * of table per pair, plus about 90 bytes per feature; bench_accumulator
 * measured 20-22 bytes of heap per pair on maps of 0.55 to 51 million
 * pairs), never with features^2. Adding a keyframe of n features costs
 * n(n-1)/2 expected O(1) look-ups in small per-feature tables, whatever the
 * map size (measured: about 0.3-1.1 ms for n = 300; the time rises somewhat
 * from 2 000 to 200 000 features only through cache misses).
 *
 * Counters are 32-bit: a pair would overflow after 4 294 967 295 keyframes.
 *
 * Checkpoint (save / load): a single versioned binary file, written
 * atomically (path.tmp, fsync, rename, fsync of the directory), with a
 * CRC-32 over the whole file; see save () for the layout. An opaque user
 * blob (setUserBlob) is stored in the same file, so other stages (the
 * cluster-id tracker, the keyframe counter of the live pipeline, the map of
 * FeatureAssociation) can persist their state atomically with the counts.
 *
 * Thread safety: none internally. Concurrent const calls are safe; a
 * mutating call (addKeyframe, load, clear, set*) needs exclusive access.
 * A background global stage should take graph () (or a copy of the
 * accumulator) under the caller's lock: graph () scans every stored pair
 * (about 1.4 s for 52 million pairs in bench_accumulator).
 */
class CooccurrenceAccumulator {
public:
  /** Magic bytes opening a checkpoint file: "PLCCOOC" and a NUL. */
  static constexpr char CHECKPOINT_MAGIC[8] = {'P', 'L', 'C', 'C', 'O', 'O', 'C', '\0'};
  /** Version of the checkpoint format written by save () and read by load (). */
  static constexpr std::uint32_t CHECKPOINT_VERSION = 1;

  CooccurrenceAccumulator() = default;
  explicit CooccurrenceAccumulator (unsigned int min_observations)
  : min_observations_ (min_observations)
  {}

  /** \brief Counts one clustered keyframe.
   * \param[in] ids persistent id of each feature of the keyframe
   * \param[in] cluster_labels keyframe-cluster label of each feature
   * (parallel to \a ids). Two features co-occur when their labels are equal.
   * A label < 0 means the keyframe stage skipped the feature (e.g. NaN): it
   * is ignored entirely, as is a feature whose id is INVALID_FEATURE_ID.
   *
   * Duplicate ids: among the features not skipped, only the first occurrence
   * of an id (lowest position in \a ids) is counted, with its label; later
   * occurrences are ignored, counted in AddKeyframeResult::duplicates and in
   * numDuplicatesIgnored (), and reported with PCL_WARN the first time
   * (PCL_DEBUG afterwards). Nothing is ever counted twice.
   *
   * Each counted feature gains one observation; the keyframe counter grows by
   * one even when no feature is counted. If the two vectors differ in size the
   * keyframe is refused (PCL_ERROR, accepted = false) and nothing changes.
   */
  AddKeyframeResult
  addKeyframe (const std::vector<std::uint64_t>& ids,
               const std::vector<int>& cluster_labels);

  /** \brief The graph of co-occurrence probabilities over the features
   * observed in at least getMinObservations () keyframes (see
   * CooccurrenceGraph). Cost: O(pairs + F log F). */
  CooccurrenceGraph
  graph () const;

  /** \brief Writes graph () in mcl's --abc format: see the free function
   * writeAbc (const CooccurrenceGraph&, std::ostream&, bool). */
  bool
  writeAbc (std::ostream& os, bool include_isolated = true) const;

  /** \brief writeAbc into the file \a path (replaced). \return false with
   * \a error set (if non-null) on failure. */
  bool
  writeAbc (const std::string& path,
            std::string* error,
            bool include_isolated = true) const;

  /** \brief Writes a checkpoint of the whole state to \a path, atomically: the
   * bytes go to `path.tmp`, which is fsync'ed, renamed over \a path, and the
   * directory is fsync'ed. A crash at any moment leaves either the previous
   * complete file or the new complete file at \a path (a stale `path.tmp`
   * may remain and is ignored by load and overwritten by the next save).
   *
   * Format version 1; all integers little-endian, whatever the host:
   * \code
   *  offset size
   *  0      8    magic "PLCCOOC\0"
   *  8      4    u32 version (1)
   *  12     4    u32 flags (0; any other value is refused)
   *  16     8    u64 payload size P in bytes
   *  24     P    payload:
   *               u64 keyframe count
   *               u64 F = number of features, u64 N = number of pairs
   *               F x { u64 id, u32 observations }   (dense-index order)
   *               F x { u32 degree d, d x { u32 neighbour, u32 co_obs, u32 co_occ } }
   *                   (pairs stored once, under their lower dense index;
   *                    neighbours strictly increasing; sum of d = N)
   *               u64 B = user blob size, B bytes of user blob
   *  24+P   4    u32 CRC-32 (IEEE 802.3 / zlib polynomial) of bytes [0, 24+P)
   * \endcode
   * The CRC detects any corruption confined to 32 consecutive bits (any
   * single-byte change, every bit flip), and other corruption with
   * probability 1 - 2^-32; the structure is also validated on load.
   * The user blob is the documented slot for other stages' state; it is
   * opaque here and restored byte for byte. The file is a function of the
   * counts and of the order in which features were first seen.
   * Parameters (min observations) are not state and are not saved.
   * \return false, with \a error (if non-null) naming the file and the cause. */
  bool
  save (const std::string& path, std::string* error = nullptr) const;

  /** \brief Restores the state saved by save (). A missing, truncated or
   * corrupted file (checksum mismatch: any single-byte change is detected),
   * a wrong magic, another version, non-zero flags or inconsistent counts
   * are refused (the file is read once, parsed while its CRC is computed): the function
   * returns false, sets \a error (if non-null), prints PCL_ERROR naming the file and
   * the problem, and the accumulator is left exactly as it was (the file is read into a
   * temporary that is swapped in only on success). The parameters are kept. */
  bool
  load (const std::string& path, std::string* error = nullptr);

  /** \brief Forgets all features, pairs, keyframes and the user blob. */
  void
  clear ();

  /** \brief Swaps the whole state (not the parameters) with \a other. */
  void
  swapState (CooccurrenceAccumulator& other) noexcept;

  /** \brief Features observed in fewer keyframes than this are left out of
   * graph () (paper, section 4: features seen once are unreliable).
   * \param[in] n minimum number of observations (default 2; 0 and 1 keep all). */
  void
  setMinObservations (unsigned int n)
  {
    min_observations_ = n;
  }
  /** \brief See setMinObservations (). */
  unsigned int
  getMinObservations () const
  {
    return min_observations_;
  }

  /** \brief Opaque bytes saved and loaded with the checkpoint (state of other
   * stages, e.g. the cluster-id tracker and keyframe count of the live
   * pipeline). Default empty. */
  void
  setUserBlob (std::vector<std::uint8_t> blob)
  {
    user_blob_ = std::move (blob);
  }
  /** \brief See setUserBlob (). */
  const std::vector<std::uint8_t>&
  getUserBlob () const
  {
    return user_blob_;
  }

  /** \brief Number of distinct features ever counted. */
  std::size_t
  numFeatures () const
  {
    return ids_.size();
  }
  /** \brief Number of distinct pairs ever co-observed (stored pairs). */
  std::size_t
  numPairs () const
  {
    return num_pairs_;
  }
  /** \brief Number of keyframes accepted by addKeyframe. */
  std::uint64_t
  numKeyframes () const
  {
    return num_keyframes_;
  }
  /** \brief Duplicate ids ignored by addKeyframe since construction (a
   * diagnostic: not part of the state, not checkpointed, kept by clear ()). */
  std::size_t
  numDuplicatesIgnored () const
  {
    return duplicates_ignored_;
  }
  /** \brief Number of features with at least getMinObservations () observations. */
  std::size_t
  numReliableFeatures () const;

  /** \brief True if \a id was ever counted. */
  bool
  hasFeature (std::uint64_t id) const
  {
    return index_.count (id) != 0;
  }
  /** \brief Keyframes in which \a id was counted (0 if unknown). */
  std::uint32_t
  observations (std::uint64_t id) const;
  /** \brief Counts of the pair {a, b} (order irrelevant; zeros if never
   * co-observed or a == b). */
  PairCounts
  pairCounts (std::uint64_t a, std::uint64_t b) const;
  /** \brief p(a, b) = co-occurrences / co-observations; 0 if never co-observed. */
  double
  probability (std::uint64_t a, std::uint64_t b) const;
  /** \brief Ids of all counted features, in order of first appearance. */
  const std::vector<std::uint64_t>&
  featureIds () const
  {
    return ids_;
  }

  /** \brief Bytes held by the pair tables (slots allocated, used or not,
   * and the lists of pairs that co-occurred). */
  std::size_t
  pairTableBytes () const;
  /** \brief Estimate of all heap bytes held by the state: pair tables,
   * per-feature arrays, the id hash map (node-based estimate) and the blob. */
  std::size_t
  memoryBytes () const;

  /** \brief True if both accumulators hold the same counts, keyframe count
   * and user blob (independent of insertion order; parameters ignored). */
  bool
  sameState (const CooccurrenceAccumulator& other) const;

private:
  struct Slot {
    std::uint32_t neighbour; // dense index; EMPTY_SLOT when unused
    std::uint32_t co_observations;
    std::uint32_t co_occurrences;
  };
  static constexpr std::uint32_t EMPTY_SLOT = std::numeric_limits<std::uint32_t>::max();

  /** Open-addressing (linear probing) table of the pairs {owner, neighbour}
   * with neighbour > owner. */
  struct NeighbourTable {
    std::vector<Slot> slots; // capacity: 0 or a power of two
    std::uint32_t size = 0;
    std::uint32_t shift = 32; // 32 - log2 (capacity)
    /** Neighbours whose pair has co-occurred at least once, in the order
     * they first did: graph () visits these instead of every slot (most
     * co-observed pairs never co-occur). */
    std::vector<std::uint32_t> edges;

    Slot*
    find (std::uint32_t neighbour);
    const Slot*
    find (std::uint32_t neighbour) const;
    /** Returns the slot of neighbour, inserting a zeroed one if absent. */
    Slot&
    findOrInsert (std::uint32_t neighbour, bool& inserted);
    void
    reserve (std::uint32_t expected);
    void
    rehash (std::size_t capacity);
  };

  std::uint32_t
  denseIndex (std::uint64_t id) const;
  std::uint32_t
  denseIndexOrInsert (std::uint64_t id, bool& inserted);
  const Slot*
  findPair (std::uint32_t a, std::uint32_t b) const;

  unsigned int min_observations_ = 2;

  std::unordered_map<std::uint64_t, std::uint32_t> index_;
  std::vector<std::uint64_t> ids_;
  std::vector<std::uint32_t> observations_;
  std::vector<NeighbourTable> tables_;
  std::size_t num_pairs_ = 0;
  std::uint64_t num_keyframes_ = 0;
  std::vector<std::uint8_t> user_blob_;
  std::size_t duplicates_ignored_ = 0;

  // scratch of addKeyframe (kept to avoid allocations per keyframe)
  std::vector<std::uint32_t> scratch_order_;
};

} // namespace live_cluster
} // namespace pcl
