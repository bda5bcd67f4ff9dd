/*
 * pcl_live_cluster_mcl_mpi - Markov clustering (van Dongen 2000) of an abc
 * graph file across MPI ranks, the expansion's sparse product computed by
 * CombBLAS (Buluc & Gilbert; Debian libcombblas-dev 1.6.2, the library under
 * HipMCL) as a distributed 2D SpGEMM. Same input and output formats and the
 * same partition as pcl_live_cluster_mcl (pcl::live_cluster::
 * MarkovClustering, the sequence clustering stage of Angeli & Davison, BMVC
 * 2010, section 2.2).
 *
 *   mpirun -np N pcl_live_cluster_mcl_mpi graph.abc -o clusters.txt [-I F]
 *
 * N must be a square (1, 4, 9, ...): CombBLAS multiplies on a square grid.
 *
 * How the result stays the same as the in-process MCL
 * (pcl_live_cluster/src/markov_clustering.cpp, mirrored here step by step):
 *  - the iterand M lives column-distributed (each rank owns a block of whole
 *    columns, single precision, rows ascending), exactly the matrix the
 *    in-process MCL holds;
 *  - each iteration M is copied into CombBLAS's 2D layout (two copies: the
 *    operands of Mult_AnXBn_Synch must not alias), multiplied in double
 *    precision, and the product is sent back to the column owners;
 *  - the in-process MCL sums the terms of an expanded entry in ascending k in
 *    double and rounds to float; CombBLAS sums them in another order (per
 *    stage, then merged), which can change the double sum by a few units in
 *    its last place. The float rounding of the two sums can differ only when
 *    the sum lies within that error bound (4 T 2^-53 of its value, T the
 *    number of terms) of a float rounding boundary; those few entries are
 *    recomputed in ascending k from the owners of the needed M(i,k) (one
 *    request / reply exchange per iteration). The expanded columns, and so
 *    pruning, selection, recovery, rescaling and inflation, which work on
 *    whole columns on their owner with the in-process rules, are then
 *    bit-identical;
 *  - the limit matrix is gathered on rank 0 and read off with the in-process
 *    interpretation and output order (sortClusters, writeClusterFile).
 * The only sums whose order still differs are the column's sum of squares
 * (chaos) and its kept mass (the recovery test): they are compared with a
 * threshold, and a different order changes them by ~1e-16 relative.
 */
#include <pcl/console/print.h>

#include "mcl_options.h"
#include <CombBLAS/CombBLAS.h>
#include <mpi.h>
#include <pcl_live_cluster/io/abc_graph_io.h>
#include <pcl_live_cluster/sequence/markov_clustering.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <sys/resource.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

using namespace pcl::console;
using pcl::live_cluster::MarkovClusteringParameters;

namespace {
const char* const kName = "pcl_live_cluster_mcl_mpi";
int g_rank = 0;
int g_size = 1;

using Index = std::int64_t;
using DistMatrix = combblas::SpParMat<Index, double, combblas::SpDCCols<Index, double>>;

void
printHelp (const char* prog)
{
  print_info (
      stderr,
      "Markov clustering (MCL, van Dongen 2000) of a graph in abc format on MPI "
      "ranks,\n"
      "the expansion a CombBLAS distributed sparse product. Same formats and "
      "partition\n"
      "as pcl_live_cluster_mcl (and `mcl FILE --abc -I 2 -o OUT`, mcl 22-282).\n\n"
      "Usage: mpirun -np N %s graph.abc -o clusters.txt [options]\n"
      "  N                a square: 1, 4, 9, 16, ... (CombBLAS's process grid)\n"
      "  graph.abc        lines 'label label weight', weights finite and >= 0 (read on "
      "rank 0)\n"
      "  -o FILE          output: one cluster per line, labels tab-separated,\n"
      "                   largest cluster first (required; written by rank 0)\n"
      "  -I X             inflation (default 2.0)\n"
      "  -te N            OpenMP threads per rank inside CombBLAS (default 1)\n"
      "  -P N, -S N, -R N, -pct N   pruning / selection / recovery, as mcl (10000, "
      "1100, 1400, 90)\n"
      "  --abc            accepted for compatibility with mcl (always on)\n"
      "  -V X, -v X       accepted for compatibility with mcl (its verbosity; "
      "ignored)\n"
      "  -q               no progress output\n",
      prog);
}

/** Prints the error on rank 0 only; every rank returns 1. */
int
fail (const std::string& message)
{
  if (g_rank == 0)
    print_error (stderr, "[%s] error: %s\n", kName, message.c_str());
  return 1;
}

/** All ranks agree on \a ok_here (logical and). */
bool
allOk (bool ok_here)
{
  int ok = ok_here ? 1 : 0, all = 0;
  MPI_Allreduce (&ok, &all, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
  return all != 0;
}

// ------------------------------------------------------------ layouts
/** Blocks of a range of n split into parts the way CombBLAS splits rows and
 * columns over its grid (SpParMat::Owner): n / parts each, the last part
 * takes the remainder (all of it when n < parts). */
struct Blocks {
  Index n = 0;
  int parts = 1;
  Index per = 0;
  Blocks() = default;
  Blocks (Index n_, int parts_) : n (n_), parts (parts_), per (n_ / parts_) {}
  int
  owner (Index g) const
  {
    return per != 0 ? static_cast<int> (std::min<Index> (g / per, parts - 1))
                    : parts - 1;
  }
  Index
  start (int b) const
  {
    return static_cast<Index> (b) * per;
  }
  Index
  size (int b) const
  {
    return b < parts - 1 ? per : n - static_cast<Index> (parts - 1) * per;
  }
};

/** The columns this rank owns, whole (the iterand M, as the in-process MCL
 * holds it: rows ascending, single precision). */
struct LocalColumns {
  Index first = 0;           // global index of the first column
  std::vector<Index> ptr{0}; // column c: entries ptr[c] .. ptr[c + 1]
  std::vector<int> rows;
  std::vector<float> vals;
  Index
  cols () const
  {
    return static_cast<Index> (ptr.size()) - 1;
  }
};

template <typename T>
MPI_Datatype
byteType ()
{
  static MPI_Datatype type = [] {
    MPI_Datatype t;
    MPI_Type_contiguous (static_cast<int> (sizeof (T)), MPI_BYTE, &t);
    MPI_Type_commit (&t);
    return t;
  }();
  return type;
}

/** All-to-all of records: out[r] goes to rank r; returns what arrived,
 * concatenated in source rank order. */
template <typename T>
std::vector<T>
exchange (std::vector<std::vector<T>>& out)
{
  std::vector<int> send_counts (g_size), recv_counts (g_size), sdispl (g_size + 1, 0),
      rdispl (g_size + 1, 0);
  for (int r = 0; r < g_size; ++r) {
    if (out[r].size() > static_cast<std::size_t> (std::numeric_limits<int>::max()))
      throw std::runtime_error (
          "more than 2^31 records for one rank in one exchange: use more ranks");
    send_counts[r] = static_cast<int> (out[r].size());
  }
  MPI_Alltoall (
      send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::size_t total_send = 0, total_recv = 0;
  for (int r = 0; r < g_size; ++r) {
    total_send += send_counts[r];
    total_recv += recv_counts[r];
  }
  if (total_send > static_cast<std::size_t> (std::numeric_limits<int>::max()) ||
      total_recv > static_cast<std::size_t> (std::numeric_limits<int>::max()))
    throw std::runtime_error (
        "more than 2^31 records on one rank in one exchange: use more ranks");
  std::vector<T> send;
  send.reserve (total_send);
  for (int r = 0; r < g_size; ++r) {
    sdispl[r + 1] = sdispl[r] + send_counts[r];
    rdispl[r + 1] = rdispl[r] + recv_counts[r];
    send.insert (send.end(), out[r].begin(), out[r].end());
    std::vector<T>().swap (out[r]);
  }
  std::vector<T> recv (total_recv);
  MPI_Alltoallv (send.data(),
                 send_counts.data(),
                 sdispl.data(),
                 byteType<T>(),
                 recv.data(),
                 recv_counts.data(),
                 rdispl.data(),
                 byteType<T>(),
                 MPI_COMM_WORLD);
  return recv;
}

struct Triple {
  Index row, col;
  double val;
};

// ------------------------------------------------------------ start matrix
/** Mirrored, loop-adjusted, column-normalised start matrix: the same as
 * buildStart in markov_clustering.cpp (float storage, double sums). */
void
buildStart (const Eigen::SparseMatrix<double>& adjacency,
            std::vector<Index>& outer,
            std::vector<int>& inner,
            std::vector<float>& values)
{
  using Scalar = float;
  const int n = static_cast<int> (adjacency.rows());
  using Entry = std::pair<int, Scalar>;
  std::vector<std::size_t> offset (n + 1, 0);
  for (int k = 0; k < adjacency.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it (adjacency, k); it; ++it)
      if (it.row() != it.col() && static_cast<Scalar> (it.value()) > Scalar (0)) {
        ++offset[it.col() + 1];
        ++offset[it.row() + 1];
      }
  for (int j = 0; j < n; ++j)
    offset[j + 1] += offset[j];
  std::vector<Entry> entries (offset[n]);
  {
    std::vector<std::size_t> fill (offset.begin(), offset.end() - 1);
    for (int k = 0; k < adjacency.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it (adjacency, k); it; ++it) {
        const int r = static_cast<int> (it.row()), c = static_cast<int> (it.col());
        const Scalar w = static_cast<Scalar> (it.value());
        if (r == c || !(w > Scalar (0)))
          continue;
        entries[fill[c]++] = {r, w};
        entries[fill[r]++] = {c, w};
      }
  }
  std::vector<std::size_t> length (n, 0);
  std::size_t nnz = 0;
  for (int j = 0; j < n; ++j) {
    Entry* b = entries.data() + offset[j];
    Entry* e = entries.data() + offset[j + 1];
    std::sort (b, e, [] (const Entry& x, const Entry& y) {
      return x.first < y.first || (x.first == y.first && x.second > y.second);
    });
    e = std::unique (
        b, e, [] (const Entry& x, const Entry& y) { return x.first == y.first; });
    length[j] = static_cast<std::size_t> (e - b);
    nnz += length[j] + 1;
  }
  outer.assign (n + 1, 0);
  inner.resize (nnz);
  values.resize (nnz);
  std::size_t pos = 0;
  for (int j = 0; j < n; ++j) {
    const Entry* col = entries.data() + offset[j];
    const std::size_t len = length[j];
    Scalar loop (0);
    for (std::size_t t = 0; t < len; ++t)
      loop = std::max (loop, col[t].second);
    if (len == 0)
      loop = Scalar (1);
    const std::size_t begin = pos;
    bool placed = false;
    for (std::size_t t = 0; t < len; ++t) {
      if (!placed && col[t].first > j) {
        inner[pos] = j;
        values[pos++] = loop;
        placed = true;
      }
      inner[pos] = col[t].first;
      values[pos++] = col[t].second;
    }
    if (!placed) {
      inner[pos] = j;
      values[pos++] = loop;
    }
    double sum = 0.0;
    for (std::size_t t = begin; t < pos; ++t)
      sum += values[t];
    for (std::size_t t = begin; t < pos; ++t)
      values[t] = static_cast<Scalar> (values[t] / sum);
    outer[j + 1] = static_cast<Index> (pos);
  }
}

// ------------------------------------------------------------ one column
/** Scratch space of processColumn. */
struct Workspace {
  std::vector<int> kept, dropped;
  std::vector<std::tuple<double, int, int>> order;
};

/** Pruning, recovery / selection, rescaling, chaos and inflation of one
 * expanded column (idx: rows, x: values already rounded to float), appended
 * to out; the rules of Engine::processColumn in markov_clustering.cpp. */
double
processColumn (const MarkovClusteringParameters& p,
               int j,
               const std::vector<int>& idx,
               const std::vector<double>& x,
               double inflation,
               Workspace& ws,
               std::vector<int>& out_rows,
               std::vector<float>& out_vals)
{
  using Scalar = float;
  const std::size_t T = idx.size();
  double exp_max = 0.0, exp_ssq = 0.0;
  for (std::size_t t = 0; t < T; ++t) {
    exp_max = std::max (exp_max, x[t]);
    exp_ssq += x[t] * x[t];
  }

  const double cutoff = 0.99999 / p.prune_number;
  std::vector<int>& kept = ws.kept;
  std::vector<int>& dropped = ws.dropped;
  kept.clear();
  dropped.clear();
  double mass = 0.0;
  for (std::size_t t = 0; t < T; ++t) {
    if (x[t] >= cutoff) {
      kept.push_back (static_cast<int> (t));
      mass += x[t];
    }
    else
      dropped.push_back (static_cast<int> (t));
  }

  const int R = p.recover_number;
  const int S = p.select_number;
  const double pct = p.recover_percentage;
  auto& ord = ws.order;
  auto larger = [] (const std::tuple<double, int, int>& u,
                    const std::tuple<double, int, int>& v) {
    return std::get<0> (u) > std::get<0> (v) ||
           (std::get<0> (u) == std::get<0> (v) && std::get<1> (u) < std::get<1> (v));
  };
  auto recover = [&] () {
    const std::size_t want = static_cast<std::size_t> (R) - kept.size();
    ord.clear();
    for (int t : dropped)
      ord.emplace_back (x[t], idx[t], t);
    const std::size_t take = std::min (want, ord.size());
    if (take < ord.size())
      std::nth_element (ord.begin(), ord.begin() + take, ord.end(), larger);
    for (std::size_t r = 0; r < take; ++r)
      kept.push_back (std::get<2> (ord[r]));
  };

  if (static_cast<int> (kept.size()) < R && mass < pct)
    recover();
  else if (static_cast<int> (kept.size()) > S) {
    ord.clear();
    for (int t : kept)
      ord.emplace_back (x[t], idx[t], t);
    std::nth_element (ord.begin(), ord.begin() + (S - 1), ord.end(), larger);
    const double limit = std::get<0> (ord[S - 1]);
    kept.clear();
    mass = 0.0;
    for (const auto& e : ord) {
      if (std::get<0> (e) >= limit) {
        kept.push_back (std::get<2> (e));
        mass += std::get<0> (e);
      }
      else
        dropped.push_back (std::get<2> (e));
    }
    if (static_cast<int> (kept.size()) < R && mass < pct)
      recover();
  }

  std::sort (
      kept.begin(), kept.end(), [&idx] (int u, int v) { return idx[u] < idx[v]; });
  const std::size_t first = out_rows.size();
  if (kept.empty()) {
    out_rows.push_back (j);
    out_vals.push_back (Scalar (1));
  }
  else {
    double sum = 0.0;
    for (int t : kept)
      sum += x[t];
    for (int t : kept) {
      out_rows.push_back (idx[t]);
      out_vals.push_back (static_cast<Scalar> (x[t] / sum));
    }
  }
  Scalar* v = out_vals.data() + first;
  const std::size_t cnt = out_vals.size() - first;
  const double chaos = (exp_max - exp_ssq) * static_cast<double> (cnt);

  double isum = 0.0;
  if (inflation == 2.0) {
    for (std::size_t t = 0; t < cnt; ++t) {
      const double y = v[t];
      v[t] = static_cast<Scalar> (y * y);
      isum += v[t];
    }
  }
  else
    for (std::size_t t = 0; t < cnt; ++t) {
      v[t] = static_cast<Scalar> (std::pow (static_cast<double> (v[t]), inflation));
      isum += v[t];
    }
  if (isum > 0.0)
    for (std::size_t t = 0; t < cnt; ++t)
      v[t] = static_cast<Scalar> (v[t] / isum);
  return chaos;
}

/** True when float(d) might differ from the float rounding of the same sum
 * taken in another order: d lies within \a bound of a rounding boundary
 * (the midpoint between two neighbouring floats). */
bool
nearFloatBoundary (double d, double bound)
{
  const float f = static_cast<float> (d);
  const double fd = f;
  const double up = std::nextafter (f, std::numeric_limits<float>::infinity());
  const double down = std::nextafter (f, 0.0f);
  return (0.5 * (fd + up) - d) <= bound || (d - 0.5 * (fd + down)) <= bound;
}

// ------------------------------------------------------------ the distributed MCL
struct Stats {
  int iterations = 0;
  double spgemm_seconds = 0.0, exchange_seconds = 0.0, column_seconds = 0.0;
  long long recomputed = 0, expanded = 0;
  Index phases = 1; // the most column phases of one iteration
};

/** Product entries per rank and column phase (about 24 bytes each, held a
 * few times over while CombBLAS merges and the owners receive them). */
constexpr double kPhaseEntries = 4e6;

class DistributedMcl {
public:
  DistributedMcl (const MarkovClusteringParameters& p,
                  Index n,
                  std::shared_ptr<combblas::CommGrid> grid,
                  int side)
  : p_ (p), n_ (n), grid_ (grid), side_ (side), cols1d_ (n, g_size), blocks2d_ (n, side)
  {
    exact_all_ = std::getenv ("PLC_MCL_MPI_EXACT_ALL") != nullptr;
  }

  /** Runs the iterations on \a m (this rank's columns) until the largest chaos
   * falls below the threshold or the iteration limit. */
  void
  run (LocalColumns& m, Stats& stats)
  {
    double inflation = p_.inflation;
    int it = 0;
    while (it < p_.max_iterations) {
      ++it;
      if (p_.inflation_bump_start > 0 && it > p_.inflation_bump_start)
        inflation *= p_.inflation_bump_factor;
      double chaos = iterate (m, inflation, stats);
      double global = 0.0;
      MPI_Allreduce (&chaos, &global, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
      if (global < p_.chaos_threshold)
        break;
    }
    stats.iterations = it;
    long long expanded = stats.expanded;
    MPI_Allreduce (
        &expanded, &stats.expanded, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  }

private:
  /** M (column owners) -> CombBLAS 2D blocks. */
  DistMatrix
  toGrid (const LocalColumns& m, Index phases = 1, Index phase = 0)
  {
    std::vector<std::vector<Triple>> out (g_size);
    for (Index c = 0; c < m.cols(); ++c) {
      const Index j = m.first + c;
      if (j % phases != phase)
        continue;
      const int cb = blocks2d_.owner (j);
      const Index lj = j - blocks2d_.start (cb);
      for (Index q = m.ptr[c]; q < m.ptr[c + 1]; ++q) {
        const int rb = blocks2d_.owner (m.rows[q]);
        out[rb * side_ + cb].push_back (
            {m.rows[q] - blocks2d_.start (rb), lj, static_cast<double> (m.vals[q])});
      }
    }
    std::vector<Triple> in = exchange (out);
    // Sources own ascending column ranges and send columns in order, so the
    // arrival order is already by column, then row; sort only if it is not.
    auto by_col = [] (const Triple& a, const Triple& b) {
      return a.col < b.col || (a.col == b.col && a.row < b.row);
    };
    if (!std::is_sorted (in.begin(), in.end(), by_col))
      std::sort (in.begin(), in.end(), by_col);
    std::vector<std::tuple<Index, Index, double>> tuples (in.size());
    for (std::size_t t = 0; t < in.size(); ++t)
      tuples[t] = std::make_tuple (in[t].row, in[t].col, in[t].val);
    std::vector<Triple>().swap (in);
    const int my_rb = g_rank / side_, my_cb = g_rank % side_;
    auto* seq =
        new combblas::SpDCCols<Index, double> (blocks2d_.size (my_rb),
                                               blocks2d_.size (my_cb),
                                               static_cast<Index> (tuples.size()),
                                               tuples.data(),
                                               false);
    return DistMatrix (seq, grid_);
  }

  /** Value M(i, k) of this rank's column k (0 when absent). */
  float
  lookup (const LocalColumns& m, Index i, Index k) const
  {
    const Index c = k - m.first;
    const int* b = m.rows.data() + m.ptr[c];
    const int* e = m.rows.data() + m.ptr[c + 1];
    const int* at = std::lower_bound (b, e, static_cast<int> (i));
    return (at != e && *at == i) ? m.vals[at - m.rows.data()] : 0.0f;
  }

  double
  iterate (LocalColumns& m, double inflation, Stats& stats)
  {
    // Phases: CombBLAS materialises the whole unpruned product of its
    // operands, so the columns are expanded in groups (column j in phase
    // j mod phases) small enough for kPhaseEntries product entries per rank,
    // each group pruned before the next is multiplied (as HipMCL does). The
    // columns are independent: the result does not depend on the grouping.
    double t0 = MPI_Wtime();
    const Index ncols = m.cols();
    std::vector<Index> lengths (ncols);
    for (Index c = 0; c < ncols; ++c)
      lengths[c] = m.ptr[c + 1] - m.ptr[c];
    std::vector<Index> all_lengths (n_);
    {
      std::vector<int> counts (g_size), displ (g_size);
      for (int r = 0; r < g_size; ++r) {
        counts[r] = static_cast<int> (cols1d_.size (r));
        displ[r] = static_cast<int> (cols1d_.start (r));
      }
      MPI_Allgatherv (lengths.data(),
                      static_cast<int> (ncols),
                      MPI_INT64_T,
                      all_lengths.data(),
                      counts.data(),
                      displ.data(),
                      MPI_INT64_T,
                      MPI_COMM_WORLD);
    }
    double flops = 0.0,
           max_flops = 0.0; // an upper bound of this rank's product entries
    for (Index q = 0; q < m.ptr[ncols]; ++q)
      flops += static_cast<double> (all_lengths[m.rows[q]]);
    MPI_Allreduce (&flops, &max_flops, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    const Index phases = std::max<Index> (
        1,
        std::min<Index> (n_,
                         static_cast<Index> (std::ceil (max_flops / kPhaseEntries))));
    stats.phases = std::max (stats.phases, phases);

    std::vector<std::vector<int>> next_rows (ncols);
    std::vector<std::vector<float>> next_vals (ncols);
    double max_chaos = 0.0;
    DistMatrix a = toGrid (m);
    stats.exchange_seconds += MPI_Wtime() - t0;
    for (Index phase = 0; phase < phases; ++phase) {
      // Expansion on the grid: M * M(:, phase columns), two separate
      // matrices (the operands of Mult_AnXBn_Synch must not alias).
      t0 = MPI_Wtime();
      std::vector<Triple> product;
      {
        DistMatrix b = toGrid (m, phases, phase);
        stats.exchange_seconds += MPI_Wtime() - t0;
        t0 = MPI_Wtime();
        const int my_rb = g_rank / side_, my_cb = g_rank % side_;
        const Index row0 = blocks2d_.start (my_rb), col0 = blocks2d_.start (my_cb);
        std::vector<std::vector<Triple>> out (g_size);
        {
          DistMatrix c =
              combblas::Mult_AnXBn_Synch<combblas::PlusTimesSRing<double, double>,
                                         double,
                                         combblas::SpDCCols<Index, double>> (
                  a, b, false, true);
          stats.spgemm_seconds += MPI_Wtime() - t0;
          t0 = MPI_Wtime();
          // Back to the column owners.
          auto& s = c.seq();
          for (auto col = s.begcol(); col != s.endcol(); ++col) {
            const Index j = col0 + col.colid();
            auto& dest = out[cols1d_.owner (j)];
            for (auto nz = s.begnz (col); nz != s.endnz (col); ++nz)
              dest.push_back ({row0 + nz.rowid(), j, nz.value()});
          }
        }
        product = exchange (out);
      }

      // Bucket the product by local column, rows ascending.
      std::vector<Index> cptr (ncols + 1, 0);
      for (const Triple& t : product)
        ++cptr[t.col - m.first + 1];
      for (Index c = 0; c < ncols; ++c)
        cptr[c + 1] += cptr[c];
      std::vector<int> crows (product.size());
      std::vector<double> cvals (product.size());
      {
        std::vector<Index> fill (cptr.begin(), cptr.end() - 1);
        for (const Triple& t : product) {
          const Index q = fill[t.col - m.first]++;
          crows[q] = static_cast<int> (t.row);
          cvals[q] = t.val;
        }
        std::vector<Triple>().swap (product);
        std::vector<std::pair<int, double>> tmp;
        for (Index c = 0; c < ncols; ++c) {
          const Index b = cptr[c], e = cptr[c + 1];
          bool sorted = true;
          for (Index q = b + 1; q < e && sorted; ++q)
            sorted = crows[q - 1] < crows[q];
          if (sorted)
            continue;
          tmp.clear();
          for (Index q = b; q < e; ++q)
            tmp.emplace_back (crows[q], cvals[q]);
          std::sort (tmp.begin(), tmp.end());
          for (Index q = b; q < e; ++q) {
            crows[q] = tmp[q - b].first;
            cvals[q] = tmp[q - b].second;
          }
        }
      }
      stats.exchange_seconds += MPI_Wtime() - t0;
      t0 = MPI_Wtime();
      stats.expanded += static_cast<long long> (crows.size());

      // Entries whose float rounding may depend on the summation order are
      // recomputed in ascending k, as the in-process MCL sums them.
      recomputeNearBoundaries (m, cptr, crows, cvals, stats);

      // Whole columns, in-process rules.
      std::vector<int> idx;
      std::vector<double> x;
      for (Index c = 0; c < ncols; ++c) {
        if ((m.first + c) % phases != phase)
          continue;
        idx.assign (crows.begin() + cptr[c], crows.begin() + cptr[c + 1]);
        x.resize (idx.size());
        for (Index q = cptr[c]; q < cptr[c + 1]; ++q)
          x[q - cptr[c]] = static_cast<double> (static_cast<float> (cvals[q]));
        max_chaos = std::max (max_chaos,
                              processColumn (p_,
                                             static_cast<int> (m.first + c),
                                             idx,
                                             x,
                                             inflation,
                                             ws_,
                                             next_rows[c],
                                             next_vals[c]));
      }
      stats.column_seconds += MPI_Wtime() - t0;
    }

    LocalColumns next;
    next.first = m.first;
    next.ptr.assign (1, 0);
    for (Index c = 0; c < ncols; ++c) {
      next.rows.insert (next.rows.end(), next_rows[c].begin(), next_rows[c].end());
      next.vals.insert (next.vals.end(), next_vals[c].begin(), next_vals[c].end());
      next.ptr.push_back (static_cast<Index> (next.rows.size()));
      std::vector<int>().swap (next_rows[c]);
      std::vector<float>().swap (next_vals[c]);
    }
    std::swap (m, next);
    return max_chaos;
  }

  void
  recomputeNearBoundaries (const LocalColumns& m,
                           const std::vector<Index>& cptr,
                           const std::vector<int>& crows,
                           std::vector<double>& cvals,
                           Stats& stats)
  {
    struct Request {
      Index row, col;
    };
    std::vector<std::vector<Request>> requests (g_size);
    std::vector<Index> risky; // positions in crows / cvals
    const Index ncols = m.cols();
    for (Index c = 0; c < ncols; ++c) {
      const Index terms = m.ptr[c + 1] - m.ptr[c];
      for (Index q = cptr[c]; q < cptr[c + 1]; ++q) {
        const double d = cvals[q];
        // Any two summation orders of T positive terms differ by at most
        // 2 (T - 1) 2^-53 of the sum; twice that as the margin.
        if (!exact_all_ &&
            !nearFloatBoundary (d, d * static_cast<double> (terms) * 0x1p-51))
          continue;
        risky.push_back (q);
        for (Index t = m.ptr[c]; t < m.ptr[c + 1]; ++t)
          requests[cols1d_.owner (m.rows[t])].push_back ({crows[q], m.rows[t]});
      }
    }
    long long n_risky = static_cast<long long> (risky.size()), any = 0;
    MPI_Allreduce (&n_risky, &any, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
    stats.recomputed += any;
    if (any == 0)
      return;
    // Requests out, in destination order; remember the order to match replies.
    std::vector<std::vector<Request>> sent = requests;
    std::vector<Request> asked = exchange (requests);
    // Replies, in the order the requests arrived (source rank order).
    std::vector<int> recv_counts (g_size), send_counts (g_size);
    for (int r = 0; r < g_size; ++r)
      send_counts[r] = static_cast<int> (sent[r].size());
    MPI_Alltoall (
        send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    std::vector<std::vector<float>> replies (g_size);
    {
      std::size_t at = 0;
      for (int r = 0; r < g_size; ++r)
        for (int k = 0; k < recv_counts[r]; ++k, ++at)
          replies[r].push_back (lookup (m, asked[at].row, asked[at].col));
    }
    std::vector<float> answers = exchange (replies);
    // answers: per source rank (the owners asked), in the order asked.
    std::vector<std::size_t> base (g_size + 1, 0);
    for (int r = 0; r < g_size; ++r)
      base[r + 1] = base[r] + sent[r].size();
    std::vector<std::size_t> next (base.begin(), base.end() - 1);
    for (Index q : risky) {
      // Column of q.
      const Index c = std::upper_bound (cptr.begin(), cptr.end(), q) - cptr.begin() - 1;
      double a = 0.0;
      for (Index t = m.ptr[c]; t < m.ptr[c + 1]; ++t) {
        const float mik = answers[next[cols1d_.owner (m.rows[t])]++];
        a += static_cast<double> (mik) * static_cast<double> (m.vals[t]);
      }
      cvals[q] = a;
    }
  }

  MarkovClusteringParameters p_;
  Index n_;
  std::shared_ptr<combblas::CommGrid> grid_;
  int side_;
  Blocks cols1d_, blocks2d_;
  Workspace ws_;
  bool exact_all_ = false;
};

// ------------------------------------------------------------ the program
/** Rank 0 reads and checks the graph into the start matrix (outer, inner,
 * values0: whole columns); every rank learns n, or that it failed. */
bool
readGraph (const std::string& input,
           pcl::live_cluster::AbcGraph& graph,
           std::vector<Index>& outer,
           std::vector<int>& inner,
           std::vector<float>& values0,
           Index& n,
           std::string& error)
{
  bool ok = true;
  if (g_rank == 0) {
    ok = pcl::live_cluster::readAbcGraph (input, graph, error);
    if (ok && graph.adjacency.rows() >= std::numeric_limits<int>::max() / 2) {
      ok = false;
      error = input + ": too many nodes";
    }
    if (ok) {
      n = graph.adjacency.rows();
      pcl::live_cluster::fitWeightsToSinglePrecision (graph.adjacency);
      buildStart (graph.adjacency, outer, inner, values0);
      graph.adjacency = Eigen::SparseMatrix<double>();
    }
  }
  if (!allOk (ok))
    return false;
  MPI_Bcast (&n, 1, MPI_INT64_T, 0, MPI_COMM_WORLD);
  return true;
}

/** Rank 0's start matrix scattered as whole columns to their owners
 * (cols1d); rank 0's copy is freed. */
bool
scatterColumns (const std::string& input,
                const Blocks& cols1d,
                Index n,
                std::vector<Index>& outer,
                std::vector<int>& inner,
                std::vector<float>& values0,
                LocalColumns& m,
                std::string& error)
{
  m.first = cols1d.start (g_rank);
  const Index my_cols = cols1d.size (g_rank);
  std::vector<int> col_counts (g_size), col_displ (g_size), nz_counts (g_size),
      nz_displ (g_size);
  std::vector<Index> lengths;
  bool fits = true;
  if (g_rank == 0) {
    lengths.resize (n);
    for (Index j = 0; j < n; ++j)
      lengths[j] = outer[j + 1] - outer[j];
    for (int r = 0; r < g_size; ++r) {
      col_counts[r] = static_cast<int> (cols1d.size (r));
      col_displ[r] = static_cast<int> (cols1d.start (r));
      const Index nz =
          outer[cols1d.start (r) + cols1d.size (r)] - outer[cols1d.start (r)];
      fits = fits && outer[n] < std::numeric_limits<int>::max();
      nz_counts[r] = static_cast<int> (nz);
      nz_displ[r] = static_cast<int> (outer[cols1d.start (r)]);
    }
  }
  if (!allOk (fits)) {
    error = input + ": more than 2^31 matrix entries: too large for this tool";
    return false;
  }
  std::vector<Index> my_lengths (my_cols);
  MPI_Scatterv (lengths.data(),
                col_counts.data(),
                col_displ.data(),
                MPI_INT64_T,
                my_lengths.data(),
                static_cast<int> (my_cols),
                MPI_INT64_T,
                0,
                MPI_COMM_WORLD);
  m.ptr.assign (my_cols + 1, 0);
  for (Index c = 0; c < my_cols; ++c)
    m.ptr[c + 1] = m.ptr[c] + my_lengths[c];
  m.rows.resize (m.ptr[my_cols]);
  m.vals.resize (m.ptr[my_cols]);
  MPI_Scatterv (inner.data(),
                nz_counts.data(),
                nz_displ.data(),
                MPI_INT,
                m.rows.data(),
                static_cast<int> (m.rows.size()),
                MPI_INT,
                0,
                MPI_COMM_WORLD);
  MPI_Scatterv (values0.data(),
                nz_counts.data(),
                nz_displ.data(),
                MPI_FLOAT,
                m.vals.data(),
                static_cast<int> (m.vals.size()),
                MPI_FLOAT,
                0,
                MPI_COMM_WORLD);
  std::vector<Index>().swap (outer);
  std::vector<int>().swap (inner);
  std::vector<float>().swap (values0);
  return true;
}

/** The limit matrix gathered on rank 0 and its clusters read off (largest
 * first); empty on the other ranks. */
std::vector<std::vector<int>>
gatherClusters (const Blocks& cols1d, Index n, const LocalColumns& m)
{
  const Index my_cols = cols1d.size (g_rank);
  std::vector<std::vector<int>> clusters;
  std::vector<Index> lengths (my_cols);
  for (Index c = 0; c < my_cols; ++c)
    lengths[c] = m.ptr[c + 1] - m.ptr[c];
  int my_nz = static_cast<int> (m.rows.size());
  std::vector<int> col_counts (g_size), col_displ (g_size), nz_counts (g_size),
      nz_displ (g_size + 1, 0);
  for (int r = 0; r < g_size; ++r) {
    col_counts[r] = static_cast<int> (cols1d.size (r));
    col_displ[r] = static_cast<int> (cols1d.start (r));
  }
  MPI_Gather (&my_nz, 1, MPI_INT, nz_counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  for (int r = 0; r < g_size; ++r)
    nz_displ[r + 1] = nz_displ[r] + nz_counts[r];
  std::vector<Index> all_lengths (g_rank == 0 ? n : 0);
  std::vector<int> rows (g_rank == 0 ? nz_displ[g_size] : 0);
  std::vector<float> vals (rows.size());
  MPI_Gatherv (lengths.data(),
               static_cast<int> (my_cols),
               MPI_INT64_T,
               all_lengths.data(),
               col_counts.data(),
               col_displ.data(),
               MPI_INT64_T,
               0,
               MPI_COMM_WORLD);
  MPI_Gatherv (m.rows.data(),
               my_nz,
               MPI_INT,
               rows.data(),
               nz_counts.data(),
               nz_displ.data(),
               MPI_INT,
               0,
               MPI_COMM_WORLD);
  MPI_Gatherv (m.vals.data(),
               my_nz,
               MPI_FLOAT,
               vals.data(),
               nz_counts.data(),
               nz_displ.data(),
               MPI_FLOAT,
               0,
               MPI_COMM_WORLD);
  if (g_rank == 0) {
    std::vector<Index> all_outer (n + 1, 0);
    for (Index j = 0; j < n; ++j)
      all_outer[j + 1] = all_outer[j] + all_lengths[j];
    clusters = pcl::live_cluster::interpretMclLimit (
        static_cast<int> (n), all_outer.data(), rows.data(), vals.data());
    pcl::live_cluster::sortClusters (clusters);
  }
  return clusters;
}

/** Peak memory over the ranks, KiB (on rank 0). */
void
peakRss (long& min_rss, long& max_rss)
{
  struct rusage usage;
  getrusage (RUSAGE_SELF, &usage);
  long my_rss = usage.ru_maxrss;
  MPI_Reduce (&my_rss, &min_rss, 1, MPI_LONG, MPI_MIN, 0, MPI_COMM_WORLD);
  MPI_Reduce (&my_rss, &max_rss, 1, MPI_LONG, MPI_MAX, 0, MPI_COMM_WORLD);
}

int
run (int argc, char** argv)
{
  plc_apps::MclCommandLine cl;
  std::string bad;
  if (!plc_apps::parseMclCommandLine (argc, argv, cl, bad))
    return fail (bad);
  const std::string& input = cl.input;
  const std::string& output = cl.output;
  MarkovClusteringParameters params = cl.params;
  // -te: OpenMP threads of CombBLAS on each rank; the column work is serial.
  const int threads = params.num_threads;
  params.num_threads = 1;
  (void)threads; // without OpenMP
  const bool quiet = cl.quiet;
#ifdef _OPENMP
  omp_set_num_threads (threads);
#endif

  // CombBLAS multiplies on a square grid only (it aborts otherwise).
  int side = static_cast<int> (std::lround (std::sqrt (static_cast<double> (g_size))));
  if (side * side != g_size)
    return fail (
        "CombBLAS needs a square process grid: run on 1, 4, 9, 16, ... ranks, not " +
        std::to_string (g_size));

  const double t_start = MPI_Wtime();
  pcl::live_cluster::AbcGraph graph;
  std::vector<Index> outer;
  std::vector<int> inner;
  std::vector<float> values0;
  Index n = 0;
  std::string error;
  if (!readGraph (input, graph, outer, inner, values0, n, error))
    return fail (error);
  const double t_read = MPI_Wtime();
  if (g_rank == 0 && !quiet)
    print_info (
        stderr,
        "[%s] read %s: %lld nodes, %zu edge lines; %d ranks (%dx%d grid) in %.1f ms\n",
        kName,
        input.c_str(),
        static_cast<long long> (n),
        graph.num_edge_lines,
        g_size,
        side,
        side,
        1e3 * (t_read - t_start));

  const Blocks cols1d (n, g_size);
  LocalColumns m;
  if (!scatterColumns (input, cols1d, n, outer, inner, values0, m, error))
    return fail (error);

  const double t_iter = MPI_Wtime();
  Stats stats;
  {
    auto grid = std::make_shared<combblas::CommGrid> (MPI_COMM_WORLD, side, side);
    DistributedMcl mcl (params, n, grid, side);
    mcl.run (m, stats);
  }
  const double t_gather = MPI_Wtime();
  const std::vector<std::vector<int>> clusters = gatherClusters (cols1d, n, m);
  const double t_write = MPI_Wtime();
  long min_rss = 0, max_rss = 0;
  peakRss (min_rss, max_rss);
  bool ok = true;
  if (g_rank == 0) {
    if (!quiet)
      print_info (stderr,
                  "[%s] %zu clusters, %d iterations (inflation %g) in %.1f ms "
                  "(iterations %.1f: SpGEMM %.1f, "
                  "exchange %.1f, columns %.1f; up to %lld column phases; %lld of %lld "
                  "expanded entries "
                  "re-summed in order; interpretation %.1f)\n",
                  kName,
                  clusters.size(),
                  stats.iterations,
                  params.inflation,
                  1e3 * (t_write - t_iter),
                  1e3 * (t_gather - t_iter),
                  1e3 * stats.spgemm_seconds,
                  1e3 * stats.exchange_seconds,
                  1e3 * stats.column_seconds,
                  static_cast<long long> (stats.phases),
                  stats.recomputed,
                  stats.expanded,
                  1e3 * (t_write - t_gather));
    ok = pcl::live_cluster::writeClusterFile (output, clusters, graph.labels, error);
    if (ok && !quiet)
      print_info (stderr,
                  "[%s] wrote %s; total %.1f ms; max RSS per rank %.1f .. %.1f MiB\n",
                  kName,
                  output.c_str(),
                  1e3 * (MPI_Wtime() - t_start),
                  min_rss / 1024.0,
                  max_rss / 1024.0);
  }
  if (!allOk (ok))
    return fail (error);
  return 0;
}

/** Rank of this process before MPI_Init (set by mpirun), 0 without one. */
int
launcherRank ()
{
  for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
    if (const char* v = std::getenv (var))
      return std::atoi (v);
  return 0;
}
} // namespace

int
main (int argc, char** argv)
{
  // Help needs no MPI (and prints once under mpirun).
  bool help = argc < 2;
  for (int i = 1; i < argc; ++i)
    help = help || std::strcmp (argv[i], "-h") == 0 ||
           std::strcmp (argv[i], "--help") == 0;
  if (help) {
    if (launcherRank() == 0)
      printHelp (argv[0]);
    return argc < 2 ? 1 : 0;
  }

  MPI_Init (&argc, &argv);
  MPI_Comm_rank (MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size (MPI_COMM_WORLD, &g_size);
  int rc = 1;
  try {
    rc = run (argc, argv);
  }
  catch (const std::bad_alloc&) {
    // One rank failing alone must not leave the others waiting in a
    // collective: abort the whole job.
    print_error (stderr, "[%s] error: out of memory on rank %d\n", kName, g_rank);
    MPI_Abort (MPI_COMM_WORLD, 1);
  }
  catch (const std::exception& e) {
    print_error (stderr, "[%s] error on rank %d: %s\n", kName, g_rank, e.what());
    MPI_Abort (MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return rc;
}
