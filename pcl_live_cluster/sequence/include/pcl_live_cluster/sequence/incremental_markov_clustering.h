/*
 * pcl_live_cluster - sequence clustering whose cost follows what a keyframe
 * changed, not the size of the map (beyond Angeli & Davison, BMVC 2010,
 * section 2.2, where MCL re-clusters the whole co-occurrence graph after every
 * keyframe).
 */
#pragma once

#include <pcl_live_cluster/sequence/cooccurrence_accumulator.h>
#include <pcl_live_cluster/sequence/markov_clustering.h>

#include <cstdint>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Parameters of IncrementalMarkovClustering. */
struct IncrementalMarkovParameters {
  /** MCL itself (inflation 2, mcl's pruning). */
  MarkovClusteringParameters mcl;
  /** A neighbour j of a changed feature i pulls its cluster into the region
   * when p(i, j) is at least this fraction of i's largest p (default 0.5:
   * the edges MCL's flow follows; weaker ones are cut by inflation). */
  double neighbour_fraction = 0.5;
  /** A cluster outside the region joins it when its normalised association
   * with a region cluster, w(C, D) / sqrt(W(C) W(D)) (w: sum of p between,
   * W: within), is at least this (default 0.1): a region cluster MCL may
   * now merge with it. */
  double cluster_association = 0.1;
  /** When the region would hold more than this share of the graph, the
   * whole graph is clustered instead (default 0.5). */
  double max_region_fraction = 0.5;
};

/** \brief What one update did. */
struct IncrementalMarkovReport {
  /** True when the whole graph was clustered. */
  bool full = false;
  /** Nodes and undirected edges of the graph clustered (the region). */
  std::size_t region_nodes = 0;
  std::size_t region_edges = 0;
  /** Nodes of the whole graph. */
  std::size_t graph_nodes = 0;
  /** MCL iterations and time of the whole update, ms. */
  int iterations = 0;
  double ms = 0.0;
};

/** \brief MCL over a growing co-occurrence graph, re-clustering only the part
 * a keyframe changed.
 *
 * A keyframe changes p(i, j) only for pairs of its own features, and MCL's
 * flow follows the strong edges: so after a keyframe, only the clusters of
 * its features and of their strong neighbours (p at least
 * neighbour_fraction of the feature's largest p) can change. update ()
 * clusters the subgraph those whole clusters (plus the features new to the
 * graph) induce, and keeps every other cluster as it was. Edges leaving the
 * region are left out of its MCL: they are the weak edges the previous run
 * cut. The drift this leaves is bounded by clustering the whole graph now and
 * then (clusterAll, or a partition computed elsewhere given to adopt), as
 * LiveClustering does in the background.
 *
 * Clusters are sets of feature ids, largest first, every node of the last
 * graph in exactly one.
 */
class IncrementalMarkovClustering {
public:
  void
  setParameters (const IncrementalMarkovParameters& params)
  {
    params_ = params;
  }
  const IncrementalMarkovParameters&
  getParameters () const
  {
    return params_;
  }

  /** \brief Clusters the whole graph (the from-scratch MCL).
   * \return false, with a PCL_ERROR, when MCL refuses the graph or the
   * parameters (update too; the partition is then left as it was). */
  bool
  clusterAll (const CooccurrenceGraph& graph,
              IncrementalMarkovReport* report = nullptr);
  /** \brief Re-clusters the region \a changed reaches (feature ids whose
   * edges changed since the last update). Without a previous partition, or
   * when the region is too large, clusters the whole graph. */
  bool
  update (const CooccurrenceGraph& graph,
          const std::unordered_set<std::uint64_t>& changed,
          IncrementalMarkovReport* report = nullptr);
  /** \brief Takes \a clusters (feature ids) as the current partition, e.g. a
   * full MCL run on an earlier graph by another thread. */
  void
  adopt (std::vector<std::vector<std::uint64_t>> clusters);
  /** \brief Forgets the partition. */
  void
  clear ();

  /** \brief The current partition: feature ids per cluster, largest first. */
  const std::vector<std::vector<std::uint64_t>>&
  clusters () const
  {
    return clusters_;
  }
  bool
  empty () const
  {
    return clusters_.empty();
  }

private:
  void
  setPartition (std::vector<std::vector<std::uint64_t>> clusters);

  IncrementalMarkovParameters params_;
  std::vector<std::vector<std::uint64_t>> clusters_;
  std::unordered_map<std::uint64_t, std::uint32_t> cluster_of_;
};
} // namespace live_cluster
} // namespace pcl
