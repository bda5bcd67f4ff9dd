/*
 * pcl_live_cluster - Markov Cluster algorithm (van Dongen 2000), see
 * markov_clustering.h. Written from the observable behaviour of mcl 22-282
 * (docs/design.md section 4); no code of mcl is used.
 */
#include <pcl_live_cluster/sequence/markov_clustering.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numeric>
#include <sstream>
#include <thread>
#include <tuple>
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

/** Column-major sparse matrix of the MCL iterands. Scalar is float because
  * mcl keeps its matrices in single precision (the template parameter only
  * serves experiments with other precisions).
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
  explicit Workspace (int n) : acc (n, 0.0), touched (n, 0) {}
  std::vector<double> acc;       // dense accumulator of the expanded column
  std::vector<int> touched;      // accumulator positions in use (acc != 0)
  std::vector<int> idx;          // original rows of the expanded column
  std::vector<double> x;         // its values (rounded to Scalar)
  std::vector<int> kept;         // positions in idx / x surviving pruning
  std::vector<int> dropped;      // positions removed by pruning or selection
  std::vector<std::tuple<double, int, int>> order;
};

template <typename Scalar>
class Engine
{
public:
  Engine (const MarkovClusteringParameters& p) : p_ (p) {}

  /** Sets the accumulator position of every node (a permutation). */
  void
  setOrder (const std::vector<int>& position)
  {
    perm_ = position;
    inv_.assign (position.size (), 0);
    for (std::size_t i = 0; i < position.size (); ++i)
      inv_[position[i]] = static_cast<int> (i);
  }

  /** Accumulator positions of the row indices of \a m. */
  void
  positions (const Matrix<Scalar>& m, std::vector<int>& ipos) const
  {
    const std::size_t nnz = static_cast<std::size_t> (m.nonZeros ());
    ipos.assign (nnz + kPrefetch, 0);
    const int* inner = m.innerIndexPtr ();
    for (std::size_t q = 0; q < nnz; ++q)
      ipos[q] = perm_[inner[q]];
  }

  static constexpr int kPrefetch = 16;

  /** One MCL iteration: next = inflate (prune (M * M)), column-wise. */
  double
  iterate (const Matrix<Scalar>& m, const std::vector<int>& ipos, Matrix<Scalar>& next, double inflation)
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
          processColumn (m, ipos.data (), j, inflation, ws, out);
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
  processColumn (const Matrix<Scalar>& m, const int* ipos, int j, double inflation, Workspace<Scalar>& ws,
                 BlockOutput<Scalar>& out) const
  {
    const int* outer = m.outerIndexPtr ();
    const int* inner = m.innerIndexPtr ();
    const Scalar* val = m.valuePtr ();
    // touched has room for all n rows; filled through a raw pointer because
    // the push_back calls were not inlined in these hot loops.
    int* touched = ws.touched.data ();
    std::size_t T = 0;

    // Expansion: column j of M * M as the sum over k (ascending) of
    // M(k,j) * M(:,k), accumulated in double precision and then stored in
    // Scalar. The double sum makes the stored value (almost always)
    // independent of the summation order, so symmetric graphs stay symmetric
    // as they do in mcl; a float sum breaks such ties differently per column.
    // The accumulator is addressed through ipos (a locality-friendly
    // renumbering of the rows): the order of the terms is unchanged.
    // acc is all zeros between columns; products of positive weights are
    // positive, so a zero entry is an untouched one.
    std::size_t work = 0;
    for (int p = outer[j]; p < outer[j + 1]; ++p)
      work += static_cast<std::size_t> (outer[inner[p] + 1] - outer[inner[p]]);
    double* a = ws.acc.data ();
    const int n = static_cast<int> (ws.acc.size ());
    if (work >= static_cast<std::size_t> (n))
    {
      // Dense column: no bookkeeping in the inner loop, one scan at the end.
      for (int p = outer[j]; p < outer[j + 1]; ++p)
      {
        const int k = inner[p];
        const double b = val[p];
        const int end = outer[k + 1];
        for (int q = outer[k]; q < end; ++q)
          a[ipos[q]] += static_cast<double> (val[q]) * b;
      }
      // Collect the non-zeros, skipping zero runs four entries at a time
      // (entries are >= 0, so a zero bit pattern is the only zero).
      int i = 0;
      for (; i + 4 <= n; i += 4)
      {
        std::uint64_t w[4];
        std::memcpy (w, a + i, sizeof (w));
        if ((w[0] | w[1] | w[2] | w[3]) == 0)
          continue;
        for (int t = 0; t < 4; ++t)
          if (w[t] != 0)
            touched[T++] = i + t;
      }
      for (; i < n; ++i)
        if (a[i] != 0.0)
          touched[T++] = i;
    }
    else
    {
      for (int p = outer[j]; p < outer[j + 1]; ++p)
      {
        const int k = inner[p];
        const double b = val[p];
        const int end = outer[k + 1];
        for (int q = outer[k]; q < end; ++q)
        {
          // Large graphs: the accumulator does not fit in cache and these
          // scattered accesses dominate; fetch a few entries ahead (ipos is
          // padded, so reading past the column is safe).
          __builtin_prefetch (a + ipos[q + kPrefetch], 1);
          const int i = ipos[q];
          if (a[i] == 0.0)
            touched[T++] = i;
          a[i] += static_cast<double> (val[q]) * b;
        }
      }
    }

    // Gather the expanded column (original row numbers, values rounded to
    // Scalar) and clear the accumulator. Max and sum of squares are taken
    // here, before any pruning: mcl's chaos is measured on them (see below).
    std::vector<int>& idx = ws.idx;
    std::vector<double>& x = ws.x;
    idx.resize (T);
    x.resize (T);
    double exp_max = 0.0, exp_ssq = 0.0;
    for (std::size_t t = 0; t < T; ++t)
    {
      const int i = touched[t];
      const double v = static_cast<double> (static_cast<Scalar> (a[i]));
      a[i] = 0.0;
      idx[t] = inv_[i];
      x[t] = v;
      exp_max = std::max (exp_max, v);
      exp_ssq += v * v;
    }

    // Rigid pruning: mcl's cutoff 1/P, applied with a small tolerance.
    const double cutoff = 0.99999 / p_.prune_number;
    std::vector<int>& kept = ws.kept;
    std::vector<int>& dropped = ws.dropped;
    kept.resize (T);
    dropped.resize (T);
    std::size_t nk = 0, nd = 0;
    double mass = 0.0;
    for (std::size_t t = 0; t < T; ++t)
    {
      if (x[t] >= cutoff)
      {
        kept[nk++] = static_cast<int> (t);
        mass += x[t];
      }
      else
        dropped[nd++] = static_cast<int> (t);
    }
    kept.resize (nk);
    dropped.resize (nd);

    const int R = p_.recover_number;
    const int S = p_.select_number;
    const double pct = p_.recover_percentage;
    auto& ord = ws.order;  // (value, original row, position)
    auto larger = [] (const std::tuple<double, int, int>& u, const std::tuple<double, int, int>& v) {
      return std::get<0> (u) > std::get<0> (v) ||
             (std::get<0> (u) == std::get<0> (v) && std::get<1> (u) < std::get<1> (v));
    };
    auto recover = [&] () {
      // Restore the largest discarded entries until R entries are held
      // (equal values: the smaller row first).
      const std::size_t want = static_cast<std::size_t> (R) - kept.size ();
      ord.clear ();
      for (int t : dropped)
        ord.emplace_back (x[t], idx[t], t);
      const std::size_t take = std::min (want, ord.size ());
      if (take < ord.size ())
        std::nth_element (ord.begin (), ord.begin () + take, ord.end (), larger);
      for (std::size_t r = 0; r < take; ++r)
        kept.push_back (std::get<2> (ord[r]));
    };

    if (static_cast<int> (kept.size ()) < R && mass < pct)
      recover ();
    else if (static_cast<int> (kept.size ()) > S)
    {
      // Selection: keep the S largest, plus entries tied with the S-th.
      ord.clear ();
      for (int t : kept)
        ord.emplace_back (x[t], idx[t], t);
      std::nth_element (ord.begin (), ord.begin () + (S - 1), ord.end (), larger);
      const double limit = std::get<0> (ord[S - 1]);
      kept.clear ();
      mass = 0.0;
      for (const auto& e : ord)
      {
        if (std::get<0> (e) >= limit)
        {
          kept.push_back (std::get<2> (e));
          mass += std::get<0> (e);
        }
        else
          dropped.push_back (std::get<2> (e));
      }
      if (static_cast<int> (kept.size ()) < R && mass < pct)
        recover ();
    }

    // Output in ascending original row order: the next expansion sums its
    // terms in that order, as mcl does.
    std::sort (kept.begin (), kept.end (), [&idx] (int u, int v) { return idx[u] < idx[v]; });
    const std::size_t first = out.rows.size ();
    if (kept.empty ())
    {
      // A column that lost everything becomes a loop of weight 1.
      out.rows.push_back (j);
      out.values.push_back (Scalar (1));
    }
    else
    {
      double sum = 0.0;
      for (int t : kept)
        sum += x[t];
      out.rows.resize (first + kept.size ());
      out.values.resize (first + kept.size ());
      int* r = out.rows.data () + first;
      Scalar* w = out.values.data () + first;
      for (std::size_t u = 0; u < kept.size (); ++u)
      {
        r[u] = idx[kept[u]];
        w[u] = static_cast<Scalar> (x[kept[u]] / sum);
      }
    }
    Scalar* v = out.values.data () + first;
    const std::size_t cnt = out.values.size () - first;

    // Chaos: (max - sum of squares) of the expanded column, times the number
    // of entries kept; 0 exactly when the column is homogeneous. Measuring
    // before pruning (not on the rescaled column) is what makes mcl run one
    // more iteration when pruning has just removed the last tiny entries.
    const double chaos = (exp_max - exp_ssq) * static_cast<double> (cnt);
    out.max_chaos = std::max (out.max_chaos, chaos);

    // Inflation: entry-wise power, then rescaling.
    double isum = 0.0;
    if (inflation == 2.0)
    {
      // Same value as pow (x, 2): the square of a float is exact in double.
      for (std::size_t t = 0; t < cnt; ++t)
      {
        const double y = v[t];
        v[t] = static_cast<Scalar> (y * y);
        isum += v[t];
      }
    }
    else
      for (std::size_t t = 0; t < cnt; ++t)
      {
        v[t] = static_cast<Scalar> (std::pow (static_cast<double> (v[t]), inflation));
        isum += v[t];
      }
    if (isum > 0.0)
      for (std::size_t t = 0; t < cnt; ++t)
        v[t] = static_cast<Scalar> (v[t] / isum);
    out.counts.push_back (static_cast<int> (cnt));
  }

  MarkovClusteringParameters p_;
  std::vector<int> perm_;  // node -> accumulator position
  std::vector<int> inv_;   // accumulator position -> node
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

/** Accumulator position of every node: nodes joined by strong edges get
  * neighbouring positions (a greedy maximum-weight traversal, like Prim's
  * algorithm, following only edges of at least a quarter of a node's
  * strongest one), so that the rows an expanded column touches share cache
  * lines. Only memory locality depends on it, never a result.
  */
template <typename Scalar>
std::vector<int>
localityOrder (const Matrix<Scalar>& m)
{
  const int n = static_cast<int> (m.cols ());
  const int* outer = m.outerIndexPtr ();
  const int* inner = m.innerIndexPtr ();
  const Scalar* val = m.valuePtr ();
  std::vector<int> position (n, -1);
  int next = 0;
  std::vector<std::pair<Scalar, int>> heap;  // max-heap on (weight, -node)
  auto cmp = [] (const std::pair<Scalar, int>& u, const std::pair<Scalar, int>& v) {
    return u.first < v.first || (u.first == v.first && u.second > v.second);
  };
  for (int s = 0; s < n; ++s)
  {
    if (position[s] >= 0)
      continue;
    heap.assign (1, {Scalar (1), s});
    while (!heap.empty ())
    {
      std::pop_heap (heap.begin (), heap.end (), cmp);
      const int v = heap.back ().second;
      heap.pop_back ();
      if (position[v] >= 0)
        continue;
      position[v] = next++;
      Scalar strongest (0);
      for (int p = outer[v]; p < outer[v + 1]; ++p)
        if (inner[p] != v)
          strongest = std::max (strongest, val[p]);
      for (int p = outer[v]; p < outer[v + 1]; ++p)
      {
        const int u = inner[p];
        if (u != v && position[u] < 0 && val[p] * 4 >= strongest)
        {
          heap.emplace_back (val[p], u);
          std::push_heap (heap.begin (), heap.end (), cmp);
        }
      }
    }
  }
  return position;
}

template <typename Scalar>
int
runMcl (const Matrix<Scalar>& start, const MarkovClusteringParameters& params,
        std::vector<std::vector<int>>& clusters, double& final_chaos, double& iter_seconds,
        double& interpret_seconds)
{
  Engine<Scalar> engine (params);
  engine.setOrder (localityOrder (start));
  Matrix<Scalar> a = start, b;
  std::vector<int> ipos;
  double inflation = params.inflation;
  int it = 0;
  final_chaos = 0.0;
  const auto t0 = Clock::now ();
  while (it < params.max_iterations)
  {
    ++it;
    // mcl 22-282 raises the inflation after each iteration past the 40th:
    // iteration 41 uses I x 1.001, iteration 42 I x 1.001^2, ...
    if (params.inflation_bump_start > 0 && it > params.inflation_bump_start)
      inflation *= params.inflation_bump_factor;
    engine.positions (a, ipos);
    final_chaos = engine.iterate (a, ipos, b, inflation);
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
  using Entry = std::pair<int, Scalar>;
  // Both directions of every off-diagonal positive edge, bucketed by column
  // (counting sort: one pass to count, one to fill).
  std::vector<std::size_t> offset (n + 1, 0);
  for (int k = 0; k < adjacency.outerSize (); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it (adjacency, k); it; ++it)
      if (it.row () != it.col () && static_cast<Scalar> (it.value ()) > Scalar (0))
      {
        ++offset[it.col () + 1];
        ++offset[it.row () + 1];
      }
  for (int j = 0; j < n; ++j)
    offset[j + 1] += offset[j];
  std::vector<Entry> entries (offset[n]);
  {
    std::vector<std::size_t> fill (offset.begin (), offset.end () - 1);
    for (int k = 0; k < adjacency.outerSize (); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it (adjacency, k); it; ++it)
      {
        const int r = static_cast<int> (it.row ()), c = static_cast<int> (it.col ());
        const Scalar w = static_cast<Scalar> (it.value ());
        if (r == c || !(w > Scalar (0)))
          continue;
        entries[fill[c]++] = {r, w};
        entries[fill[r]++] = {c, w};
      }
  }
  // Sort each column by row; duplicates (and the mirrored copy) keep the
  // largest weight.
  std::vector<std::size_t> length (n, 0);
  std::size_t nnz = 0;
  for (int j = 0; j < n; ++j)
  {
    Entry* b = entries.data () + offset[j];
    Entry* e = entries.data () + offset[j + 1];
    std::sort (b, e, [] (const Entry& x, const Entry& y) {
      return x.first < y.first || (x.first == y.first && x.second > y.second);
    });
    e = std::unique (b, e, [] (const Entry& x, const Entry& y) { return x.first == y.first; });
    length[j] = static_cast<std::size_t> (e - b);
    nnz += length[j] + 1;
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
    const Entry* col = entries.data () + offset[j];
    const std::size_t len = length[j];
    // The loop: the largest weight of the column, 1 for a node without edges.
    Scalar loop (0);
    for (std::size_t t = 0; t < len; ++t)
      loop = std::max (loop, col[t].second);
    if (len == 0)
      loop = Scalar (1);
    const std::size_t begin = pos;
    bool placed = false;
    for (std::size_t t = 0; t < len; ++t)
    {
      if (!placed && col[t].first > j)
      {
        inner[pos] = j;
        values[pos++] = loop;
        placed = true;
      }
      inner[pos] = col[t].first;
      values[pos++] = col[t].second;
    }
    if (!placed)
    {
      inner[pos] = j;
      values[pos++] = loop;
    }
    double sum = 0.0;
    for (std::size_t t = begin; t < pos; ++t)
      sum += values[t];
    for (std::size_t t = begin; t < pos; ++t)
      values[t] = static_cast<Scalar> (values[t] / sum);
    outer[j + 1] = static_cast<int> (pos);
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
  // Single precision storage with double accumulation: checked against mcl
  // on the test corpus, the other candidates (float accumulation, double
  // storage) break the symmetry of uniform graphs differently from mcl.
  Matrix<float> start;
  buildStart (adjacency, start);
  setup_seconds_ = secondsSince (t0);
  iterations_ = runMcl (start, p, clusters, final_chaos_, iteration_seconds_, interpret_seconds_);
  sortClusters (clusters);
  return true;
}

} // namespace live_cluster
} // namespace pcl
