/*
 * pcl_live_cluster - persistent cluster ids across re-clusterings of the
 * sequence stage (Angeli & Davison, BMVC 2010, section 2.2: clusters that
 * persist over the video).
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Gives the clusters of each new sequence clustering the ids of the
 * previous clustering's clusters they overlap, so that a cluster keeps its
 * id while it persists.
 *
 * Rule, applied at each update: for every pair (new cluster C, previous id p)
 * the overlap is the number of features of C whose previous id was p. Pairs
 * are taken greedily by decreasing overlap (ties: smaller p, then earlier C);
 * a pair is accepted when neither C nor p has been matched yet, and C then
 * keeps id p. Every new cluster left without a match gets a fresh id, never
 * used before (ids only grow), in the order the clusters were given. Features
 * not in the new clustering lose their label.
 */
class ClusterIdTracker {
public:
  /** \brief Assigns ids to \a clusters (feature ids; each feature in at most
   * one cluster) and makes them the current labels.
   * \return the id of each cluster, in the order given. */
  std::vector<std::uint32_t>
  update (const std::vector<std::vector<std::uint64_t>>& clusters);

  /** \brief Current labels: feature id -> persistent cluster id. */
  const std::unordered_map<std::uint64_t, std::uint32_t>&
  labels () const
  {
    return labels_;
  }

  /** \brief Share of the features labelled both before and after the last
   * update whose id did not change (1 when there were none). */
  double
  lastStability () const
  {
    return stability_;
  }
  /** \brief Features labelled both before and after the last update. */
  std::size_t
  lastSharedFeatures () const
  {
    return shared_;
  }

  /** \brief The id the next new cluster will get. */
  std::uint32_t
  nextId () const
  {
    return next_id_;
  }

  /** \brief Number of updates so far. */
  std::uint64_t
  updates () const
  {
    return updates_;
  }

  /** \brief Appends the state (little-endian, versioned) to \a out. */
  void
  serialize (std::vector<std::uint8_t>& out) const;
  /** \brief Restores a state written by serialize; on failure the tracker is
   * unchanged and \a error says why. \a consumed (optional) receives the
   * bytes read. */
  bool
  deserialize (const std::uint8_t* data,
               std::size_t size,
               std::string* error,
               std::size_t* consumed = nullptr);

private:
  std::unordered_map<std::uint64_t, std::uint32_t> labels_;
  std::uint32_t next_id_ = 0;
  std::uint64_t updates_ = 0;
  double stability_ = 1.0;
  std::size_t shared_ = 0;
};
} // namespace live_cluster
} // namespace pcl
