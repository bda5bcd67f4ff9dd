/*
 * pcl_live_cluster - IncrementalMarkovClustering.
 */
#include <pcl/common/time.h>
#include <pcl/console/print.h>

#include <pcl_live_cluster/sequence/incremental_markov_clustering.h>

#include <algorithm>
#include <cmath>

namespace pcl {
namespace live_cluster {
namespace {
std::size_t
undirectedEdges (const Eigen::SparseMatrix<double>& m)
{
  std::size_t n = 0;
  for (int c = 0; c < m.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it (m, c); it; ++it)
      if (it.row() < it.col())
        ++n;
  return n;
}
} // namespace

void
IncrementalMarkovClustering::setPartition (
    std::vector<std::vector<std::uint64_t>> clusters)
{
  for (auto& c : clusters)
    std::sort (c.begin(), c.end());
  clusters.erase (std::remove_if (clusters.begin(),
                                  clusters.end(),
                                  [] (const auto& c) { return c.empty(); }),
                  clusters.end());
  // Largest first, ties by the smallest id: the same partition always gives
  // the same order.
  std::sort (clusters.begin(), clusters.end(), [] (const auto& a, const auto& b) {
    return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
  });
  clusters_ = std::move (clusters);
  cluster_of_.clear();
  for (std::size_t c = 0; c < clusters_.size(); ++c)
    for (const auto id : clusters_[c])
      cluster_of_[id] = static_cast<std::uint32_t> (c);
}

void
IncrementalMarkovClustering::adopt (std::vector<std::vector<std::uint64_t>> clusters)
{
  setPartition (std::move (clusters));
}

void
IncrementalMarkovClustering::clear()
{
  clusters_.clear();
  cluster_of_.clear();
}

bool
IncrementalMarkovClustering::clusterAll (const CooccurrenceGraph& graph,
                                         IncrementalMarkovReport* report)
{
  pcl::StopWatch sw;
  MarkovClustering mcl;
  mcl.setParameters (params_.mcl);
  std::vector<std::vector<int>> clusters;
  if (!mcl.cluster (graph.probabilities, clusters)) // prints why
    return false;
  std::vector<std::vector<std::uint64_t>> by_id (clusters.size());
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const int node : clusters[c])
      by_id[c].push_back (graph.ids[static_cast<std::size_t> (node)]);
  setPartition (std::move (by_id));
  if (report) {
    report->full = true;
    report->graph_nodes = report->region_nodes = graph.ids.size();
    report->region_edges =
        static_cast<std::size_t> (graph.probabilities.nonZeros()) / 2;
    report->iterations = mcl.getIterations();
    report->ms = sw.getTime();
  }
  return true;
}

bool
IncrementalMarkovClustering::update (const CooccurrenceGraph& graph,
                                     const std::unordered_set<std::uint64_t>& changed,
                                     IncrementalMarkovReport* report)
{
  if (clusters_.empty())
    return clusterAll (graph, report);
  pcl::StopWatch sw;
  const auto& P = graph.probabilities;
  const std::size_t n = graph.ids.size();
  if (P.rows() != static_cast<Eigen::Index> (n) ||
      P.cols() != static_cast<Eigen::Index> (n)) {
    PCL_ERROR ("[pcl::live_cluster::IncrementalMarkovClustering::update] graph of %zu "
               "ids but a %lld x %lld matrix!\n",
               n,
               static_cast<long long> (P.rows()),
               static_cast<long long> (P.cols()));
    return false;
  }

  // The region: whole previous clusters of the changed features and of their
  // strong neighbours, and every node the previous partition does not know.
  std::vector<char> in_region (n, 0);
  std::vector<char> cluster_taken (clusters_.size(), 0);
  auto takeNode = [&] (std::size_t node) {
    const auto it = cluster_of_.find (graph.ids[node]);
    if (it == cluster_of_.end())
      in_region[node] = 1;
    else
      cluster_taken[it->second] = 1;
  };
  for (std::size_t node = 0; node < n; ++node) {
    const std::uint64_t id = graph.ids[node];
    const bool known = cluster_of_.count (id) != 0;
    if (!known)
      in_region[node] = 1;
    if (!changed.count (id))
      continue;
    takeNode (node);
    double strongest = 0.0;
    for (Eigen::SparseMatrix<double>::InnerIterator it (
             P, static_cast<Eigen::Index> (node));
         it;
         ++it)
      if (static_cast<std::size_t> (it.row()) != node)
        strongest = std::max (strongest, it.value());
    const double floor = params_.neighbour_fraction * strongest;
    for (Eigen::SparseMatrix<double>::InnerIterator it (
             P, static_cast<Eigen::Index> (node));
         it;
         ++it)
      if (static_cast<std::size_t> (it.row()) != node && it.value() >= floor)
        takeNode (static_cast<std::size_t> (it.row()));
  }
  std::unordered_map<std::uint64_t, std::size_t> node_of;
  node_of.reserve (n);
  for (std::size_t node = 0; node < n; ++node)
    node_of[graph.ids[node]] = node;
  // Clusters strongly associated with a region cluster join the region too:
  // the changed edges may let MCL's flow merge them.
  if (params_.cluster_association > 0.0) {
    std::vector<int> cluster_of_node (n, -1);
    for (std::size_t node = 0; node < n; ++node) {
      const auto it = cluster_of_.find (graph.ids[node]);
      if (it != cluster_of_.end())
        cluster_of_node[node] = static_cast<int> (it->second);
    }
    std::vector<double> within (clusters_.size(), 0.0);
    std::unordered_map<std::uint64_t, double>
        between; // (region cluster, other cluster) -> w
    for (std::size_t node = 0; node < n; ++node) {
      const int c = cluster_of_node[node];
      if (c < 0)
        continue;
      for (Eigen::SparseMatrix<double>::InnerIterator it (
               P, static_cast<Eigen::Index> (node));
           it;
           ++it) {
        const std::size_t other = static_cast<std::size_t> (it.row());
        const int d = cluster_of_node[other];
        if (d < 0 || other == node)
          continue;
        if (d == c)
          within[static_cast<std::size_t> (c)] += 0.5 * it.value();
        else if (cluster_taken[static_cast<std::size_t> (c)] &&
                 !cluster_taken[static_cast<std::size_t> (d)])
          between[(static_cast<std::uint64_t> (c) << 32) |
                  static_cast<std::uint32_t> (d)] += it.value();
      }
    }
    std::vector<std::size_t> join;
    for (const auto& e : between) {
      const std::size_t c = static_cast<std::size_t> (e.first >> 32),
                        d = static_cast<std::size_t> (e.first & 0xffffffffu);
      const double norm = std::sqrt (within[c] * within[d]);
      if (norm > 0.0 && e.second >= params_.cluster_association * norm)
        join.push_back (d);
    }
    for (const auto d : join)
      cluster_taken[d] = 1;
  }
  for (std::size_t c = 0; c < clusters_.size(); ++c)
    if (cluster_taken[c])
      for (const auto id : clusters_[c]) {
        const auto it = node_of.find (id);
        if (it != node_of.end())
          in_region[it->second] = 1;
      }
  std::vector<std::size_t> region;
  for (std::size_t node = 0; node < n; ++node)
    if (in_region[node])
      region.push_back (node);
  if (static_cast<double> (region.size()) >
      params_.max_region_fraction * static_cast<double> (n))
    return clusterAll (graph, report);

  // The subgraph the region induces, filled column by column in order
  // (region nodes are ascending, so each column's rows stay ascending).
  std::vector<int> local (n, -1);
  for (std::size_t k = 0; k < region.size(); ++k)
    local[region[k]] = static_cast<int> (k);
  const Eigen::Index rn = static_cast<Eigen::Index> (region.size());
  Eigen::SparseMatrix<double> sub (rn, rn);
  for (Eigen::Index k = 0; k < rn; ++k) {
    sub.startVec (k);
    for (Eigen::SparseMatrix<double>::InnerIterator it (
             P, static_cast<Eigen::Index> (region[static_cast<std::size_t> (k)]));
         it;
         ++it) {
      const int r = local[static_cast<std::size_t> (it.row())];
      if (r >= 0)
        sub.insertBack (r, k) = it.value();
    }
  }
  sub.finalize();

  MarkovClustering mcl;
  mcl.setParameters (params_.mcl);
  std::vector<std::vector<int>> sub_clusters;
  if (!mcl.cluster (sub, sub_clusters)) // prints why
    return false;

  // Clusters outside the region stay; the region's are replaced.
  std::vector<std::vector<std::uint64_t>> next;
  next.reserve (clusters_.size() + sub_clusters.size());
  for (std::size_t c = 0; c < clusters_.size(); ++c)
    if (!cluster_taken[c])
      next.push_back (clusters_[c]);
  for (const auto& sc : sub_clusters) {
    std::vector<std::uint64_t> ids;
    ids.reserve (sc.size());
    for (const int k : sc)
      ids.push_back (graph.ids[region[static_cast<std::size_t> (k)]]);
    next.push_back (std::move (ids));
  }
  setPartition (std::move (next));
  if (report) {
    report->full = false;
    report->graph_nodes = n;
    report->region_nodes = region.size();
    report->region_edges = undirectedEdges (sub);
    report->iterations = mcl.getIterations();
    report->ms = sw.getTime();
  }
  return true;
}
} // namespace live_cluster
} // namespace pcl
