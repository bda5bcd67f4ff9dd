/*
 * pcl_live_cluster - Markov Cluster algorithm (van Dongen 2000), see
 * markov_clustering.h. Written from the observable behaviour of mcl 22-282
 * (DESIGN.md section 5); no code of mcl is used.
 */
#include <pcl_live_cluster/markov_clustering.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <sstream>
#include <thread>
#include <utility>

namespace pcl
{
namespace live_cluster
{
namespace
{
using Clock = std::chrono::steady_clock;

double
secondsSince (Clock::time_point start)
{
  return std::chrono::duration<double> (Clock::now () - start).count ();
}

/** Column-major sparse matrix of the MCL iterands. Scalar is float by default
  * because mcl keeps its matrices in single precision; the double variant is
  * only used to check that choice (PLC_MCL_PRECISION=double).
  */
template <typename Scalar>
using Matrix = Eigen::SparseMatrix<Scalar, Eigen::ColMajor, int>;

/** Output of one block of consecutive columns, filled by one thread. */
template <typename Scalar>
struct BlockOutput
{
  std::vector<int> counts;   // entries per column of the block
  std::vector<int> rows;     // row indices, column after column
  std::vector<Scalar> values;
  double max_chaos = 0.0;
};

/** Per-thread scratch space for one column. */
template <typename Scalar>
struct Workspace
{
  explicit Workspace (int n) : acc (n, Scalar (0)), seen (n, 0) {}
  std::vector<Scalar> acc;       // dense accumulator of the expanded column
  std::vector<char> seen;        // which rows of acc are in use
  std::vector<int> touched;      // rows in use, in order of first touch
  std::vector<int> kept;         // rows surviving pruning
  std::vector<int> dropped;      // rows removed by pruning or selection
  std::vector<std::pair<Scalar, int>> order;
};

template <typename Scalar>
class Engine
{
public:
  Engine (const MarkovClusteringParameters& p) : p_ (p) {}

  /** One MCL iteration: next = inflate (prune (M * M)), column-wise. */
  double
  iterate (const Matrix<Scalar>& m, Matrix<Scalar>& next, double inflation)
  {
    const int n = static_cast<int> (m.cols ());
    const int block = 128;
    const int num_blocks = (n + block - 1) / block;
    if (static_cast<int> (blocks_.size ()) < num_blocks)
      blocks_.resize (num_blocks);
    const int threads = std::max (1, std::min (p_.num_threads, num_blocks));
    while (static_cast<int> (work_.size ()) < threads)
      work_.emplace_back (n);

    std::atomic<int> next_block (0);
    auto worker = [&] (int t) {
      Workspace<Scalar>& ws = work_[t];
      for (int b = next_block++; b < num_blocks; b = next_block++)
      {
        BlockOutput<Scalar>& out = blocks_[b];
        out.counts.clear ();
        out.rows.clear ();
        out.values.clear ();
        out.max_chaos = 0.0;
        const int end = std::min (n, (b + 1) * block);
        for (int j = b * block; j < end; ++j)
          processColumn (m, j, inflation, ws, out);
      }
    };
    if (threads == 1)
      worker (0);
    else
    {
      std::vector<std::thread> pool;
      for (int t = 0; t < threads; ++t)
        pool.emplace_back (worker, t);
      for (auto& th : pool)
        th.join ();
    }

    // Assemble the blocks in column order: the result is the same whichever
    // thread computed which block.
    std::size_t nnz = 0;
    double max_chaos = 0.0;
    for (int b = 0; b < num_blocks; ++b)
    {
      nnz += blocks_[b].rows.size ();
      max_chaos = std::max (max_chaos, blocks_[b].max_chaos);
    }
    next.resize (n, n);
    next.resizeNonZeros (static_cast<Eigen::Index> (nnz));
    int* outer = next.outerIndexPtr ();
    int* inner = next.innerIndexPtr ();
    Scalar* values = next.valuePtr ();
    std::size_t pos = 0;
    int col = 0;
    outer[0] = 0;
    for (int b = 0; b < num_blocks; ++b)
    {
      const BlockOutput<Scalar>& out = blocks_[b];
      std::copy (out.rows.begin (), out.rows.end (), inner + pos);
      std::copy (out.values.begin (), out.values.end (), values + pos);
      for (int c : out.counts)
      {
        pos += c;
        outer[++col] = static_cast<int> (pos);
      }
    }
    return max_chaos;
  }

private:
  void
  processColumn (const Matrix<Scalar>& m, int j, double inflation, Workspace<Scalar>& ws,
                 BlockOutput<Scalar>& out) const
  {
    const int* outer = m.outerIndexPtr ();
    const int* inner = m.innerIndexPtr ();
    const Scalar* val = m.valuePtr ();
    std::vector<Scalar>& acc = ws.acc;
    std::vector<char>& seen = ws.seen;
    std::vector<int>& touched = ws.touched;
    touched.clear ();

    // Expansion: column j of M * M as the sum over k (ascending) of
    // M(k,j) * M(:,k), accumulated densely.
    for (int p = outer[j]; p < outer[j + 1]; ++p)
    {
      const int k = inner[p];
      const Scalar b = val[p];
      for (int q = outer[k]; q < outer[k + 1]; ++q)
      {
        const int i = inner[q];
        if (!seen[i])
        {
          seen[i] = 1;
          touched.push_back (i);
          acc[i] = val[q] * b;
        }
        else
          acc[i] += val[q] * b;
      }
    }

    // Rigid pruning: mcl's cutoff 1/P, applied with a small tolerance.
    const Scalar cutoff = static_cast<Scalar> (0.99999 / p_.prune_number);
    std::vector<int>& kept = ws.kept;
    std::vector<int>& dropped = ws.dropped;
    kept.clear ();
    dropped.clear ();
    double mass = 0.0;
    for (int i : touched)
    {
      if (acc[i] >= cutoff)
      {
        kept.push_back (i);
        mass += acc[i];
      }
      else
        dropped.push_back (i);
    }

    const int R = p_.recover_number;
    const int S = p_.select_number;
    const double pct = p_.recover_percentage;
    auto recover = [&] () {
      // Restore the largest discarded entries until R entries are held.
      const std::size_t want = static_cast<std::size_t> (R) - kept.size ();
      auto& ord = ws.order;
      ord.clear ();
      for (int i : dropped)
        ord.emplace_back (acc[i], i);
      const std::size_t take = std::min (want, ord.size ());
      auto larger = [] (const std::pair<Scalar, int>& a, const std::pair<Scalar, int>& b) {
        return a.first > b.first || (a.first == b.first && a.second < b.second);
      };
      if (take < ord.size ())
        std::nth_element (ord.begin (), ord.begin () + take, ord.end (), larger);
      for (std::size_t t = 0; t < take; ++t)
        kept.push_back (ord[t].second);
    };

    if (static_cast<int> (kept.size ()) < R && mass < pct)
      recover ();
    else if (static_cast<int> (kept.size ()) > S)
    {
      // Selection: keep the S largest, plus entries tied with the S-th.
      auto& ord = ws.order;
      ord.clear ();
      for (int i : kept)
        ord.emplace_back (acc[i], i);
      std::nth_element (ord.begin (), ord.begin () + (S - 1), ord.end (),
                        [] (const std::pair<Scalar, int>& a, const std::pair<Scalar, int>& b) {
                          return a.first > b.first;
                        });
      const Scalar limit = ord[S - 1].first;
      kept.clear ();
      mass = 0.0;
      for (const auto& e : ord)
      {
        if (e.first >= limit)
        {
          kept.push_back (e.second);
          mass += e.first;
        }
        else
          dropped.push_back (e.second);
      }
      if (static_cast<int> (kept.size ()) < R && mass < pct)
        recover ();
    }

    for (int i : touched)
      seen[i] = 0;

    std::sort (kept.begin (), kept.end ());
    const std::size_t first = out.rows.size ();
    if (kept.empty ())
    {
      // A column that lost everything becomes a loop of weight 1.
      out.rows.push_back (j);
      out.values.push_back (Scalar (1));
    }
    else
    {
      Scalar sum (0);
      for (int i : kept)
        sum += acc[i];
      for (int i : kept)
      {
        out.rows.push_back (i);
        out.values.push_back (acc[i] / sum);
      }
    }
    Scalar* v = out.values.data () + first;
    const std::size_t cnt = out.values.size () - first;

    // Chaos of the rescaled column: 0 exactly when all its entries are equal.
    Scalar mx (0), ssq (0);
    for (std::size_t t = 0; t < cnt; ++t)
    {
      mx = std::max (mx, v[t]);
      ssq += v[t] * v[t];
    }
    const double chaos = (static_cast<double> (mx) - static_cast<double> (ssq)) * static_cast<double> (cnt);
    out.max_chaos = std::max (out.max_chaos, chaos);

    // Inflation: entry-wise power, then rescaling.
    Scalar isum (0);
    for (std::size_t t = 0; t < cnt; ++t)
    {
      v[t] = static_cast<Scalar> (std::pow (static_cast<double> (v[t]), inflation));
      isum += v[t];
    }
    if (isum > Scalar (0))
      for (std::size_t t = 0; t < cnt; ++t)
        v[t] /= isum;
    out.counts.push_back (static_cast<int> (cnt));
  }

  MarkovClusteringParameters p_;
  std::vector<BlockOutput<Scalar>> blocks_;
  std::vector<Workspace<Scalar>> work_;
};

/** Union-find over attractors. */
int
findRoot (std::vector<int>& parent, int x)
{
  while (parent[x] != x)
  {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

/** Reads clusters off the limit matrix (mcl's interpretation, overlap "cut"). */
template <typename Scalar>
std::vector<std::vector<int>>
interpret (const Matrix<Scalar>& m)
{
  const int n = static_cast<int> (m.cols ());
  const int* outer = m.outerIndexPtr ();
  const int* inner = m.innerIndexPtr ();
  const Scalar* val = m.valuePtr ();

  // The "DAG": per column, the entries close to its loop or maximum value.
  std::vector<int> dag_outer (n + 1, 0);
  std::vector<int> dag_rows;
  std::vector<char> attractor (n, 0);
  std::vector<int> col_rows;
  std::vector<Scalar> col_vals;
  for (int j = 0; j < n; ++j)
  {
    Scalar self (0), mx (0);
    for (int p = outer[j]; p < outer[j + 1]; ++p)
    {
      if (inner[p] == j)
        self = val[p];
      mx = std::max (mx, val[p]);
    }
    const double s = self, M = mx;
    const double thr = s < M ? 0.999 * s + 0.001 * M : s / 1.01;
    col_rows.clear ();
    col_vals.clear ();
    double sum = 0.0;
    for (int p = outer[j]; p < outer[j + 1]; ++p)
      if (static_cast<double> (val[p]) >= thr)
      {
        col_rows.push_back (inner[p]);
        col_vals.push_back (val[p]);
        sum += val[p];
      }
    const double floor_value = 1.0 / (static_cast<double> (col_rows.size ()) + 1.0);
    for (std::size_t t = 0; t < col_rows.size (); ++t)
    {
      if (sum > 0.0 && col_vals[t] / sum < floor_value)
        continue;
      dag_rows.push_back (col_rows[t]);
      if (col_rows[t] == j)
        attractor[j] = 1;
    }
    dag_outer[j + 1] = static_cast<int> (dag_rows.size ());
  }

  // Attractor systems: connected components of attractors.
  std::vector<int> parent (n);
  std::iota (parent.begin (), parent.end (), 0);
  for (int j = 0; j < n; ++j)
  {
    if (!attractor[j])
      continue;
    for (int p = dag_outer[j]; p < dag_outer[j + 1]; ++p)
    {
      const int i = dag_rows[p];
      if (attractor[i])
      {
        const int a = findRoot (parent, i), b = findRoot (parent, j);
        if (a != b)
          parent[std::max (a, b)] = std::min (a, b);
      }
    }
  }
  // Cluster ids in order of the smallest attractor of each system.
  std::vector<int> cluster_of (n, -1);
  std::vector<std::vector<int>> clusters;
  for (int j = 0; j < n; ++j)
  {
    if (!attractor[j])
      continue;
    const int r = findRoot (parent, j);
    if (cluster_of[r] < 0)
    {
      cluster_of[r] = static_cast<int> (clusters.size ());
      clusters.emplace_back ();
    }
    cluster_of[j] = cluster_of[r];
  }

  // Every other node joins the first (lowest id) system it flows to.
  std::vector<int> stack;
  std::vector<int> visited_stamp (n, -1);
  for (int j = 0; j < n; ++j)
  {
    if (attractor[j])
    {
      clusters[cluster_of[j]].push_back (j);
      continue;
    }
    int best = -1;
    stack.assign (1, j);
    visited_stamp[j] = j;
    while (!stack.empty ())
    {
      const int x = stack.back ();
      stack.pop_back ();
      for (int p = dag_outer[x]; p < dag_outer[x + 1]; ++p)
      {
        const int i = dag_rows[p];
        if (visited_stamp[i] == j)
          continue;
        visited_stamp[i] = j;
        if (attractor[i])
        {
          if (best < 0 || cluster_of[i] < best)
            best = cluster_of[i];
        }
        else
          stack.push_back (i);
      }
    }
    if (best >= 0)
      clusters[best].push_back (j);
    else
      clusters.push_back ({j});
  }
  return clusters;
}

template <typename Scalar>
int
runMcl (const Matrix<Scalar>& start, const MarkovClusteringParameters& params,
        std::vector<std::vector<int>>& clusters, double& final_chaos, double& iter_seconds,
        double& interpret_seconds)
{
  Engine<Scalar> engine (params);
  Matrix<Scalar> a = start, b;
  double inflation = params.inflation;
  int it = 0;
  final_chaos = 0.0;
  const auto t0 = Clock::now ();
  while (it < params.max_iterations)
  {
    ++it;
    if (params.inflation_bump_start > 0 && it >= params.inflation_bump_start)
      inflation *= params.inflation_bump_factor;
    final_chaos = engine.iterate (a, b, inflation);
    a.swap (b);
    if (final_chaos < params.chaos_threshold)
      break;
  }
  iter_seconds = secondsSince (t0);
  const auto t1 = Clock::now ();
  clusters = interpret (a);
  interpret_seconds = secondsSince (t1);
  return it;
}

/** Mirrored, loop-adjusted, column-normalised start matrix. */
template <typename Scalar>
void
buildStart (const Eigen::SparseMatrix<double>& adjacency, Matrix<Scalar>& start)
{
  const int n = static_cast<int> (adjacency.rows ());
  // Collect both directions of every off-diagonal non-zero edge.
  std::vector<std::vector<std::pair<int, Scalar>>> cols (n);
  for (int k = 0; k < adjacency.outerSize (); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it (adjacency, k); it; ++it)
    {
      const int r = static_cast<int> (it.row ()), c = static_cast<int> (it.col ());
      const Scalar w = static_cast<Scalar> (it.value ());
      if (r == c || !(w > Scalar (0)))
        continue;
      cols[c].emplace_back (r, w);
      cols[r].emplace_back (c, w);
    }
  std::size_t nnz = 0;
  for (auto& col : cols)
  {
    std::sort (col.begin (), col.end (), [] (const auto& x, const auto& y) {
      return x.first < y.first || (x.first == y.first && x.second > y.second);
    });
    // Duplicates (and the mirrored copy) keep the largest weight.
    col.erase (std::unique (col.begin (), col.end (),
                            [] (const auto& x, const auto& y) { return x.first == y.first; }),
               col.end ());
    nnz += col.size () + 1;
  }
  start.resize (n, n);
  start.resizeNonZeros (static_cast<Eigen::Index> (nnz));
  int* outer = start.outerIndexPtr ();
  int* inner = start.innerIndexPtr ();
  Scalar* values = start.valuePtr ();
  std::size_t pos = 0;
  outer[0] = 0;
  for (int j = 0; j < n; ++j)
  {
    const auto& col = cols[j];
    Scalar loop (0);
    for (const auto& e : col)
      loop = std::max (loop, e.second);
    if (col.empty ())
      loop = Scalar (1);
    const std::size_t begin = pos;
    bool placed = false;
    for (const auto& e : col)
    {
      if (!placed && e.first > j)
      {
        inner[pos] = j;
        values[pos++] = loop;
        placed = true;
      }
      inner[pos] = e.first;
      values[pos++] = e.second;
    }
    if (!placed)
    {
      inner[pos] = j;
      values[pos++] = loop;
    }
    Scalar sum (0);
    for (std::size_t t = begin; t < pos; ++t)
      sum += values[t];
    for (std::size_t t = begin; t < pos; ++t)
      values[t] /= sum;
    outer[j + 1] = static_cast<int> (pos);
    std::vector<std::pair<int, Scalar>> ().swap (cols[j]);
  }
}
} // namespace

void
sortClusters (std::vector<std::vector<int>>& clusters)
{
  for (auto& c : clusters)
    std::sort (c.begin (), c.end ());
  std::sort (clusters.begin (), clusters.end (), [] (const std::vector<int>& a, const std::vector<int>& b) {
    if (a.size () != b.size ())
      return a.size () > b.size ();
    if (a.empty ())
      return false;
    return a.front () < b.front ();
  });
}

bool
MarkovClustering::fail (const std::string& message)
{
  last_error_ = message;
  PCL_ERROR ("[pcl::live_cluster::MarkovClustering::cluster] %s\n", message.c_str ());
  return false;
}

bool
MarkovClustering::cluster (const Eigen::SparseMatrix<double>& adjacency,
                           std::vector<std::vector<int>>& clusters)
{
  clusters.clear ();
  last_error_.clear ();
  iterations_ = 0;
  final_chaos_ = 0.0;
  setup_seconds_ = iteration_seconds_ = interpret_seconds_ = 0.0;
  const MarkovClusteringParameters& p = params_;

  if (!(std::isfinite (p.inflation) && p.inflation > 0.0))
    return fail ("inflation must be a positive finite number");
  if (p.prune_number < 1 || p.select_number < 1 || p.recover_number < 0)
    return fail ("prune_number and select_number must be >= 1, recover_number >= 0");
  if (!(p.recover_percentage >= 0.0 && p.recover_percentage <= 1.0))
    return fail ("recover_percentage must lie in [0, 1]");
  if (p.max_iterations < 1 || !(p.chaos_threshold >= 0.0))
    return fail ("max_iterations must be >= 1 and chaos_threshold >= 0");
  if (!(std::isfinite (p.inflation_bump_factor) && p.inflation_bump_factor > 0.0))
    return fail ("inflation_bump_factor must be a positive finite number");
  if (p.num_threads < 1)
    return fail ("num_threads must be >= 1");
  if (adjacency.rows () != adjacency.cols ())
  {
    std::ostringstream s;
    s << "adjacency matrix must be square, got " << adjacency.rows () << " x " << adjacency.cols ();
    return fail (s.str ());
  }
  if (adjacency.rows () >= std::numeric_limits<int>::max () / 2)
    return fail ("too many nodes");
  for (int k = 0; k < adjacency.outerSize (); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it (adjacency, k); it; ++it)
      if (!std::isfinite (it.value ()) || it.value () < 0.0)
      {
        std::ostringstream s;
        s << "invalid weight " << it.value () << " at (" << it.row () << ", " << it.col ()
          << "): weights must be finite and non-negative";
        return fail (s.str ());
      }
  if (adjacency.rows () == 0)
    return true;

  const auto t0 = Clock::now ();
  const char* precision = std::getenv ("PLC_MCL_PRECISION");
  if (precision && std::string (precision) == "double")
  {
    Matrix<double> start;
    buildStart (adjacency, start);
    setup_seconds_ = secondsSince (t0);
    iterations_ = runMcl (start, p, clusters, final_chaos_, iteration_seconds_, interpret_seconds_);
  }
  else
  {
    Matrix<float> start;
    buildStart (adjacency, start);
    setup_seconds_ = secondsSince (t0);
    iterations_ = runMcl (start, p, clusters, final_chaos_, iteration_seconds_, interpret_seconds_);
  }
  sortClusters (clusters);
  return true;
}

} // namespace live_cluster
} // namespace pcl
