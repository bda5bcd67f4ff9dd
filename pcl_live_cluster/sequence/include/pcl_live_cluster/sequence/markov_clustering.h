/*
 * pcl_live_cluster - live feature clustering with appearance and 3D geometry.
 *
 * Markov Cluster algorithm (MCL) used for the sequence clustering stage of
 * Angeli & Davison, "Live Feature Clustering in Video Using Appearance and 3D
 * Geometry", BMVC 2010, section 2.2: the matrix of pairwise co-occurrence
 * probabilities p(i,j) is clustered with MCL, inflation 2 (section 3).
 *
 * MCL itself: S. van Dongen, "Graph Clustering by Flow Simulation", PhD
 * thesis, University of Utrecht, 2000; and "Graph Clustering Via a Discrete
 * Uncoupling Process", SIAM J. Matrix Anal. Appl. 30(1):121-141, 2008.
 *
 * This is an independent implementation written from the behaviour of the
 * reference program `mcl` (Debian package mcl 22-282), whose partition it
 * reproduces for `mcl FILE --abc -I 2` (see docs/design.md, section 4).
 */
#pragma once

#include <Eigen/SparseCore>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Parameters of MarkovClustering. Each one is named after the `mcl`
 * option it mirrors; the defaults are those of mcl 22-282 (`mcl -z`).
 */
struct MarkovClusteringParameters {
  /** Inflation power, mcl `-I` (default 2.0; the paper, section 3, uses 2).
   * Larger values give finer clusters. Must be > 1 to converge.
   */
  double inflation = 2.0;
  /** Rigid pruning number, mcl `-P` (default 10000). After each expansion the
   * entries of a column smaller than 0.99999 / prune_number are removed
   * (the cutoff mcl derives from -P), so at most about prune_number entries
   * survive this step.
   */
  int prune_number = 10000;
  /** Selection number, mcl `-S` (default 1100). If no recovery took place and
   * more than select_number entries survive pruning, only the select_number
   * largest are kept (entries equal to the smallest kept value are kept too).
   */
  int select_number = 1100;
  /** Recovery number, mcl `-R` (default 1400). When a column keeps fewer than
   * recover_number entries and less than recover_percentage of its mass
   * after pruning (or after selection), the largest discarded entries are
   * restored until it holds recover_number entries.
   */
  int recover_number = 1400;
  /** Recovery mass fraction, mcl `-pct` divided by 100 (default 90 -> 0.90). */
  double recover_percentage = 0.90;
  /** Convergence: the iteration stops once the largest column chaos falls
   * below this value (mcl's fixed 1e-4). The chaos of a column is
   * (max - sum of squares) of the expanded column, before pruning, times the
   * number of entries kept after pruning; it is 0 exactly for a homogeneous
   * column.
   */
  double chaos_threshold = 1e-4;
  /** Iteration limit, mcl `-L` (default 10000). */
  int max_iterations = 10000;
  /** After this many iterations the inflation value is multiplied by
   * inflation_bump_factor before every further iteration (iteration 41 uses
   * I x 1.001, iteration 42 I x 1.001^2, ...), which mcl 22-282 does to make
   * slowly converging graphs settle (default 40, factor 1.001; mcl reports
   * "Inflation bumped to ..."). Set inflation_bump_start <= 0 to disable.
   */
  int inflation_bump_start = 40;
  /** Factor of the late inflation increase (mcl 22-282: 1.001). */
  double inflation_bump_factor = 1.001;
  /** Expansion threads, mcl `-te` (default 1). Every column is computed the
   * same way whatever the thread count, so the result does not depend on it.
   */
  int num_threads = 1;
};

/** \brief Markov Cluster algorithm (van Dongen 2000), matching the partition
 * of the reference program `mcl` 22-282 run as `mcl FILE --abc -I 2`.
 *
 * Steps, as the reference performs them (docs/design.md, section 4):
 *  - the adjacency is mirrored (a missing or smaller reverse weight is
 *    replaced by the larger one), existing self-loops are dropped and every
 *    node gets a loop equal to its largest edge weight (1 if it has none);
 *    columns are normalised to sum 1;
 *  - each iteration, column by column: expansion M * M(:,j), rigid pruning,
 *    recovery / selection (see MarkovClusteringParameters), rescaling, chaos,
 *    inflation (entry-wise power, rescaling);
 *  - when the largest chaos falls below chaos_threshold the limit matrix is
 *    interpreted: attractors are nodes that keep their own loop, connected
 *    attractors form a cluster and every other node joins the first cluster
 *    it flows to (mcl's default overlap mode "cut").
 *
 * Precision: the iterands are stored in single precision, as in mcl, and
 * every sum (expansion, rescaling) is accumulated in double. Checked against
 * mcl: with float sums, or with double storage, the rounding depends on the
 * order of the terms, and graphs with symmetric structure (a uniform ring)
 * then split where mcl keeps them symmetric.
 *
 * Usage (sequence clustering of the paper, section 2.2):
 * \code
 * pcl::live_cluster::MarkovClustering mcl;
 * std::vector<std::vector<int>> clusters;
 * if (!mcl.cluster (cooccurrence_probabilities, clusters))
 *   return false; // cluster has printed why (PCL_ERROR)
 * \endcode
 */
class MarkovClustering {
public:
  MarkovClustering() = default;

  /** \brief Sets all parameters at once. */
  void
  setParameters (const MarkovClusteringParameters& params)
  {
    params_ = params;
  }

  /** \brief The parameters in use. */
  const MarkovClusteringParameters&
  getParameters () const
  {
    return params_;
  }

  /** \brief Sets the inflation power (mcl -I). */
  void
  setInflation (double inflation)
  {
    params_.inflation = inflation;
  }

  /** \brief Sets the number of expansion threads (mcl -te). */
  void
  setNumberOfThreads (int num_threads)
  {
    params_.num_threads = num_threads;
  }

  /** \brief Clusters the graph given by \a adjacency.
   * \param[in] adjacency square matrix of non-negative finite weights, node i
   *   being row / column i; it need not be symmetric (it is mirrored with the
   *   maximum, as mcl does); zeros and the diagonal are ignored.
   * \param[out] clusters the clusters, each sorted ascending, largest first,
   *   ties broken by the smallest member; every node is in exactly one
   *   cluster (nodes in no cluster are returned as singletons).
   * \return false (with a PCL_ERROR saying why, and clusters cleared) on
   *   invalid input or parameters, or when memory runs out on the caller's
   *   thread; never throws.
   */
  bool
  cluster (const Eigen::SparseMatrix<double>& adjacency,
           std::vector<std::vector<int>>& clusters);

  /** \brief Number of MCL iterations (expansion + inflation) of the last run. */
  int
  getIterations () const
  {
    return iterations_;
  }

  /** \brief Largest chaos of the last iteration of the last run. */
  double
  getFinalChaos () const
  {
    return final_chaos_;
  }

  /** \brief Seconds spent in the last run: set-up, iterations, interpretation. */
  double
  getSetupSeconds () const
  {
    return setup_seconds_;
  }
  double
  getIterationSeconds () const
  {
    return iteration_seconds_;
  }
  double
  getInterpretSeconds () const
  {
    return interpret_seconds_;
  }

private:
  bool
  run (const Eigen::SparseMatrix<double>& adjacency,
       std::vector<std::vector<int>>& clusters);
  bool
  fail (const std::string& message);

  MarkovClusteringParameters params_;
  int iterations_ = 0;
  double final_chaos_ = 0.0;
  double setup_seconds_ = 0.0;
  double iteration_seconds_ = 0.0;
  double interpret_seconds_ = 0.0;
};

/** \brief Sorts each cluster ascending, then the clusters largest first with
 * ties broken by the smallest member (the order MarkovClustering returns).
 */
void
sortClusters (std::vector<std::vector<int>>& clusters);

/** \brief Scales the weights of \a adjacency by a power of two when the
 * largest lies outside [2^-64, 2^64], into [1, 2); returns the exponent
 * applied (0: unchanged).
 *
 * MCL stores its iterands in single precision (as mcl does), where a weight
 * of 1e60 is infinite and one of 1e-50 is zero. A common factor does not
 * change MCL's result (the loops scale with the weights and the column
 * normalisation cancels it), and a power of two keeps every mantissa, so
 * weights in the usual range are left exactly as mcl reads them.
 * MarkovClustering::cluster applies it to a copy when needed.
 */
int
fitWeightsToSinglePrecision (Eigen::SparseMatrix<double>& adjacency);

/** \brief Reads the clusters off MCL's limit matrix, as mcl does
 * (interpretation with overlap "cut"): per column, the entries within 0.1 %
 * of its loop (or maximum) value that hold at least 1 / (k + 1) of their sum
 * form a flow graph; the nodes whose column keeps their loop are attractors;
 * attractors joined in it are one cluster (numbered by their smallest node);
 * every other node joins the lowest-numbered cluster it flows to, or is a
 * singleton. The limit is given as \a n compressed columns: column j's rows
 * \a inner and \a values at [outer[j], outer[j + 1]). Shared by
 * MarkovClustering and pcl_live_cluster_mcl_mpi (32- and 64-bit offsets). */
std::vector<std::vector<int>>
interpretMclLimit (int n, const int* outer, const int* inner, const float* values);
std::vector<std::vector<int>>
interpretMclLimit (int n,
                   const std::int64_t* outer,
                   const int* inner,
                   const float* values);

} // namespace live_cluster
} // namespace pcl
