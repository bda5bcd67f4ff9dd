/*
 * pcl_live_cluster - exchange of graphs and clusterings with mcl / HipMCL.
 *
 * The co-occurrence graph of the sequence clustering stage (Angeli & Davison,
 * BMVC 2010, section 2.2) can be written in the label ("abc") format that
 * van Dongen's `mcl --abc` and HipMCL read, and the clusterings they write
 * (one cluster per line, labels separated by tabs) can be read back, so that
 * graphs too large for one machine can be clustered externally.
 */
#pragma once

#include <Eigen/SparseCore>

#include <cstddef>
#include <string>
#include <unordered_map>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief A labelled weighted graph as read from an abc file. */
struct AbcGraph {
  /** Node labels; node i has label labels[i]. Nodes are numbered in order of
   * first appearance in the file (as mcl numbers them).
   */
  std::vector<std::string> labels;
  /** adjacency(a, b) = the largest weight of the lines "a b w" (not mirrored:
   * MarkovClustering mirrors it). Zero weights are not stored, but their
   * nodes exist (they end up as singletons, as in mcl).
   */
  Eigen::SparseMatrix<double> adjacency;
  /** Number of edge lines read. */
  std::size_t num_edge_lines = 0;
};

/** \brief Parses abc text: one edge per line, "label label weight", fields
 * separated by blanks or tabs; empty lines are skipped. Weights must be
 * finite and >= 0. Stricter than mcl on purpose (mcl accepts two-field lines
 * and negative or NaN weights, which would not describe probabilities).
 * \param[in] text the content
 * \param[in] name the name used in error messages (usually the file name)
 * \param[out] graph the graph
 * \param[out] error "name:line: problem" on failure
 * \return false on malformed input or when there is no edge line at all
 */
bool
parseAbcGraph (const std::string& text,
               const std::string& name,
               AbcGraph& graph,
               std::string& error);

/** \brief Reads an abc file (see parseAbcGraph). */
bool
readAbcGraph (const std::string& path, AbcGraph& graph, std::string& error);

/** \brief Writes the non-zero off-diagonal entries (r, c) of \a adjacency with
 * r < c as lines "label_r label_c weight" (mcl mirrors them back), with
 * enough digits to restore single-precision weights exactly.
 */
bool
writeAbcGraph (const std::string& path,
               const std::vector<std::string>& labels,
               const Eigen::SparseMatrix<double>& adjacency,
               std::string& error);

/** \brief Writes clusters in mcl's label output format: one cluster per
 * line, labels separated by tabs, clusters in the given order.
 */
bool
writeClusterFile (const std::string& path,
                  const std::vector<std::vector<int>>& clusters,
                  const std::vector<std::string>& labels,
                  std::string& error);

/** \brief Reads a cluster file written by mcl / HipMCL / writeClusterFile as
 * lists of labels (one vector per non-empty line).
 */
bool
readClusterFile (const std::string& path,
                 std::vector<std::vector<std::string>>& clusters,
                 std::string& error);

/** \brief Reads a cluster file and maps its labels to node indices through
 * \a labels (index -> label). Fails on an unknown or repeated label.
 */
bool
readClusterFile (const std::string& path,
                 const std::vector<std::string>& labels,
                 std::vector<std::vector<int>>& clusters,
                 std::string& error);

} // namespace live_cluster
} // namespace pcl
