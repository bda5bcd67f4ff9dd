/*
 * pcl_live_cluster - Markov Cluster algorithm (van Dongen 2000), see
 * markov_clustering.h. Written from the observable behaviour of mcl 22-282
 * (docs/design.md section 4); no code of mcl is used.
 */
#include <pcl/console/print.h>

#include <pcl_live_cluster/sequence/markov_clustering.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <numeric>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

namespace pcl {
namespace live_cluster {
namespace {
using Clock = std::chrono::steady_clock;

double
secondsSince (Clock::time_point start)
{
  return std::chrono::duration<double> (Clock::now() - start).count();
}

/** Growable array of trivially copyable values. Unlike std::vector it does
 * not zero-fill what it grows by (resize would cost one more pass over the
 * output of every iteration), and it grows with realloc, which moves large
 * blocks by remapping their pages instead of copying them.
 */
template <typename T>
class PodArray {
public:
  PodArray() = default;
  PodArray (const PodArray&) = delete;
  PodArray&
  operator= (const PodArray&) = delete;
  PodArray (PodArray&& o) noexcept { swap (o); }
  PodArray&
  operator= (PodArray&& o) noexcept
  {
    swap (o);
    return *this;
  }
  ~PodArray() { std::free (data_); }

  void
  swap (PodArray& o) noexcept
  {
    std::swap (data_, o.data_);
    std::swap (size_, o.size_);
    std::swap (cap_, o.cap_);
  }
  T*
  data ()
  {
    return data_;
  }
  const T*
  data () const
  {
    return data_;
  }
  std::size_t
  size () const
  {
    return size_;
  }
  T&
  operator[] (std::size_t i)
  {
    return data_[i];
  }
  const T&
  operator[] (std::size_t i) const
  {
    return data_[i];
  }
  void
  clear ()
  {
    size_ = 0;
  }

  void
  reserve (std::size_t cap)
  {
    if (cap <= cap_)
      return;
    void* p = std::realloc (data_, cap * sizeof (T));
    if (!p)
      throw std::bad_alloc();
    data_ = static_cast<T*> (p);
    cap_ = cap;
  }
  /** Sets the size to \a k; new values are uninitialised. */
  void
  resize (std::size_t k)
  {
    reserve (k);
    size_ = k;
  }
  /** Appends \a k uninitialised values and returns the first. */
  T*
  grow (std::size_t k)
  {
    if (size_ + k > cap_)
      reserve (std::max (size_ + k, cap_ + cap_ / 2));
    T* p = data_ + size_;
    size_ += k;
    return p;
  }
  void
  push_back (T v)
  {
    *grow (1) = v;
  }
  /** Frees the memory. */
  void
  release ()
  {
    std::free (data_);
    data_ = nullptr;
    size_ = cap_ = 0;
  }

private:
  T* data_ = nullptr;
  std::size_t size_ = 0, cap_ = 0;
};

/** Row indices readable past the last entry of a matrix (the expansion
 * prefetches that far ahead).
 */
constexpr std::size_t kPad = 16;

/** Compressed-column sparse matrix of the MCL iterands. Scalar is float
 * because mcl keeps its matrices in single precision (the template
 * parameter only serves experiments with other precisions).
 *
 * During the iterations the matrix is kept in "position space": node j is
 * column position[j] and row position[j], where position is the locality
 * order (localityOrder), so that the columns an expansion reads and the
 * accumulator entries it writes lie close together in memory. Within a
 * column the entries stay in ascending order of the ORIGINAL node numbers:
 * the expansion sums its terms in that order, as mcl does, so the result
 * does not depend on the renumbering.
 */
template <typename Scalar>
struct Csc {
  int n = 0;
  PodArray<std::size_t> outer; // n + 1 column starts
  PodArray<int> rows;          // kPad readable values past the end
  PodArray<Scalar> vals;
  // The same columns as blocks of four consecutive positions (block b holds
  // rows 4b .. 4b+3, absent ones as zeros), for the columns where that
  // wastes at most half of the lanes; the others have no blocks.
  PodArray<std::size_t> bouter; // n + 1
  PodArray<int> bid;
  PodArray<Scalar> bval; // 4 per block

  std::size_t
  nnz () const
  {
    return outer[n];
  }
  void
  swap (Csc& o) noexcept
  {
    std::swap (n, o.n);
    outer.swap (o.outer);
    rows.swap (o.rows);
    vals.swap (o.vals);
    bouter.swap (o.bouter);
    bid.swap (o.bid);
    bval.swap (o.bval);
  }
  /** Builds the blocks; \a slot: (n + 3) / 4 values, all -1, left so. */
  void
  buildBlocks (std::vector<int>& slot)
  {
    bouter.resize (static_cast<std::size_t> (n) + 1);
    bouter[0] = 0;
    bid.clear();
    bval.clear();
    bid.reserve (1); // never null: the expansion prefetches from them
    bval.reserve (4);
    for (int c = 0; c < n; ++c) {
      const std::size_t begin = outer[c], end = outer[c + 1], first = bid.size();
      if (end - begin >= 8) {
        for (std::size_t p = begin; p < end; ++p) {
          const int b = rows[p] >> 2;
          if (slot[b] < 0) {
            slot[b] = static_cast<int> (bid.size() - first);
            bid.push_back (b);
            Scalar* v = bval.grow (4);
            v[0] = v[1] = v[2] = v[3] = Scalar (0);
          }
          bval[4 * (first + static_cast<std::size_t> (slot[b])) + (rows[p] & 3)] =
              vals[p];
        }
        for (std::size_t u = first; u < bid.size(); ++u)
          slot[bid[u]] = -1;
        if (2 * (bid.size() - first) > end - begin) {
          bid.resize (first); // too sparse: entries only
          bval.resize (4 * first);
        }
      }
      bouter[c + 1] = bid.size();
    }
  }
  /** Makes the kPad values after the last row index valid row indices. */
  void
  pad ()
  {
    const std::size_t nz = rows.size();
    rows.reserve (nz + kPad);
    std::fill (rows.data() + nz, rows.data() + nz + kPad, 0);
  }
};

using Float4 = float __attribute__ ((vector_size (16)));
using Double4 = double __attribute__ ((vector_size (32)));

/** d[0..3] += v[0..3] * b, lane-wise in double precision (each product of
 * two floats is exact, so this is the scalar arithmetic four at a time).
 */
__attribute__ ((always_inline)) inline void
addBlock (double* d, const float* v, double b)
{
  Float4 x;
  Double4 y;
  std::memcpy (&x, v, sizeof (x));
  std::memcpy (&y, d, sizeof (y));
  const Double4 bb = {b, b, b, b};
  y += __builtin_convertvector(x, Double4) * bb;
  std::memcpy (d, &y, sizeof (y));
}

/** Expansion of one column into the accumulator \a a: for each entry
 * (k, b) of the column in stored order, a += b * M(:,k), through M's blocks
 * where it has them. With \a track, the blocks of \a a written for the
 * first time are listed in \a tb (\a mark: one flag per block, set).
 * Returns the number of blocks listed.
 */
__attribute__ ((always_inline)) inline std::size_t
expandBody (const Csc<float>& m,
            std::size_t c_begin,
            std::size_t c_end,
            double* a,
            int* tb,
            unsigned char* mark,
            bool track)
{
  const std::size_t* outer = m.outer.data();
  const int* rows = m.rows.data();
  const float* val = m.vals.data();
  const std::size_t* bouter = m.bouter.data();
  const int* bid = m.bid.data();
  const float* bval = m.bval.data();
  std::size_t TB = 0;
  for (std::size_t p = c_begin; p < c_end; ++p) {
    const int k = rows[p];
    const double b = val[p];
    {
      // The columns read next are scattered in memory: fetch them early.
      const int ahead = rows[p + 2];
      __builtin_prefetch (bid + bouter[ahead]);
      __builtin_prefetch (bval + 4 * bouter[ahead]);
      __builtin_prefetch (rows + outer[ahead]);
      __builtin_prefetch (val + outer[ahead]);
    }
    const std::size_t b_begin = bouter[k], b_end = bouter[k + 1];
    if (b_begin != b_end) {
      if (track)
        for (std::size_t u = b_begin; u < b_end; ++u) {
          const int blk = bid[u];
          tb[TB] = blk;
          TB += mark[blk] == 0;
          mark[blk] = 1;
          addBlock (a + 4 * static_cast<std::size_t> (blk), bval + 4 * u, b);
        }
      else
        for (std::size_t u = b_begin; u < b_end; ++u)
          addBlock (a + 4 * static_cast<std::size_t> (bid[u]), bval + 4 * u, b);
      continue;
    }
    const std::size_t end = outer[k + 1];
    if (track)
      for (std::size_t q = outer[k]; q < end; ++q) {
        const int i = rows[q];
        tb[TB] = i >> 2;
        TB += mark[i >> 2] == 0;
        mark[i >> 2] = 1;
        a[i] += static_cast<double> (val[q]) * b;
      }
    else
      for (std::size_t q = outer[k]; q < end; ++q)
        a[rows[q]] += static_cast<double> (val[q]) * b;
  }
  return TB;
}

using ExpandFn = std::size_t (*) (
    const Csc<float>&, std::size_t, std::size_t, double*, int*, unsigned char*, bool);

/** One term of a grouped expansion: acc += b * M(:,k). */
struct Term {
  double* acc;
  int k;
  float b;
};

/** Applies the terms in order (dense accumulators, no bookkeeping). */
__attribute__ ((always_inline)) inline void
expandTermsBody (const Csc<float>& m, const Term* terms, std::size_t count)
{
  const std::size_t* outer = m.outer.data();
  const int* rows = m.rows.data();
  const float* val = m.vals.data();
  const std::size_t* bouter = m.bouter.data();
  const int* bid = m.bid.data();
  const float* bval = m.bval.data();
  for (std::size_t t = 0; t < count; ++t) {
    double* a = terms[t].acc;
    const int k = terms[t].k;
    const double b = terms[t].b;
    const std::size_t b_begin = bouter[k], b_end = bouter[k + 1];
    if (b_begin != b_end) {
      for (std::size_t u = b_begin; u < b_end; ++u)
        addBlock (a + 4 * static_cast<std::size_t> (bid[u]), bval + 4 * u, b);
      continue;
    }
    const std::size_t end = outer[k + 1];
    for (std::size_t q = outer[k]; q < end; ++q)
      a[rows[q]] += static_cast<double> (val[q]) * b;
  }
}

using ExpandTermsFn = void (*) (const Csc<float>&, const Term*, std::size_t);

void
expandTermsGeneric (const Csc<float>& m, const Term* terms, std::size_t count)
{
  expandTermsBody (m, terms, count);
}

std::size_t
expandGeneric (const Csc<float>& m,
               std::size_t c_begin,
               std::size_t c_end,
               double* a,
               int* tb,
               unsigned char* mark,
               bool track)
{
  return expandBody (m, c_begin, c_end, a, tb, mark, track);
}

#if defined(__GNUC__) && defined(__x86_64__)
/** The same compiled for AVX2 (four lanes per instruction), chosen at run
 * time on processors that have it.
 */
__attribute__ ((target ("avx2"))) std::size_t
expandAvx2 (const Csc<float>& m,
            std::size_t c_begin,
            std::size_t c_end,
            double* a,
            int* tb,
            unsigned char* mark,
            bool track)
{
  return expandBody (m, c_begin, c_end, a, tb, mark, track);
}

__attribute__ ((target ("avx2"))) void
expandTermsAvx2 (const Csc<float>& m, const Term* terms, std::size_t count)
{
  expandTermsBody (m, terms, count);
}
#endif

ExpandTermsFn
chooseExpandTerms ()
{
#if defined(__GNUC__) && defined(__x86_64__)
  if (__builtin_cpu_supports ("avx2"))
    return &expandTermsAvx2;
#endif
  return &expandTermsGeneric;
}

ExpandFn
chooseExpand ()
{
#if defined(__GNUC__) && defined(__x86_64__)
  if (__builtin_cpu_supports ("avx2"))
    return &expandAvx2;
#endif
  return &expandGeneric;
}

template <typename Scalar>
class Engine {
public:
  /** \a node_of: the original node at each position (the inverse of the
   * locality order).
   */
  Engine (const MarkovClusteringParameters& p, std::vector<int> node_of)
  : p_ (p)
  , node_of_ (std::move (node_of))
  , expand_ (chooseExpand())
  , expand_terms_ (chooseExpandTerms())
  {}

  /** Builds the blocks of \a m (see Csc). */
  void
  buildBlocks (Csc<Scalar>& m)
  {
    slot_.assign ((m.n + 3) / 4, -1);
    m.buildBlocks (slot_);
  }

  /** One MCL iteration: next = inflate (prune (M * M)), column-wise. */
  double
  iterate (const Csc<Scalar>& m, Csc<Scalar>& next, double inflation)
  {
    const int n = m.n;
    const int block = 128;
    const int num_blocks = (n + block - 1) / block;
    const int threads = std::max (1, std::min (p_.num_threads, num_blocks));
    while (static_cast<int> (work_.size()) < threads)
      work_.emplace_back (n);
    findDuplicates (m);
    next.n = n;
    next.outer.resize (static_cast<std::size_t> (n) + 1);
    next.outer[0] = 0;
    next.rows.clear();
    next.vals.clear();
    double max_chaos = 0.0;

    if (threads == 1) {
      // One thread: straight into the next matrix.
      max_chaos = processRange (m,
                                0,
                                n,
                                inflation,
                                work_[0],
                                next.rows,
                                next.vals,
                                nullptr,
                                next.outer.data());
      next.pad();
      buildBlocks (next);
      return max_chaos;
    }

    if (static_cast<int> (blocks_.size()) < num_blocks)
      blocks_.resize (num_blocks);
    std::atomic<int> next_block (0);
    auto worker = [&] (int t) {
      Workspace& ws = work_[t];
      for (int b = next_block++; b < num_blocks; b = next_block++) {
        Block& out = blocks_[b];
        out.counts.clear();
        out.rows.clear();
        out.vals.clear();
        out.max_chaos = 0.0;
        const int end = std::min (n, (b + 1) * block);
        out.max_chaos = processRange (
            m, b * block, end, inflation, ws, out.rows, out.vals, &out.counts, nullptr);
      }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back (worker, t);
    for (auto& th : pool)
      th.join();

    // Assemble the blocks in column order: the result is the same whichever
    // thread computed which block.
    std::size_t nnz = 0;
    for (int b = 0; b < num_blocks; ++b)
      max_chaos = std::max (max_chaos, blocks_[b].max_chaos);
    for (int c = 0; c < n; ++c) {
      const int r = rep_[c];
      nnz += r == c || !emptied_[r] ? outputSize_[r] : 1;
    }
    next.rows.resize (nnz);
    next.vals.resize (nnz);
    std::size_t pos = 0;
    int col = 0;
    for (int b = 0; b < num_blocks; ++b) {
      const Block& out = blocks_[b];
      std::size_t from = 0; // in out.rows
      for (std::size_t u = 0; u < out.counts.size(); ++u) {
        if (out.counts[u] < 0)
          pos += copyDuplicate (
              col, next.outer.data(), next.rows.data(), next.vals.data(), pos);
        else {
          const std::size_t len = static_cast<std::size_t> (out.counts[u]);
          std::copy (out.rows.data() + from,
                     out.rows.data() + from + len,
                     next.rows.data() + pos);
          std::copy (out.vals.data() + from,
                     out.vals.data() + from + len,
                     next.vals.data() + pos);
          from += len;
          pos += len;
        }
        next.outer[++col] = pos;
      }
    }
    next.rows.resize (pos);
    next.vals.resize (pos);
    next.pad();
    buildBlocks (next);
    return max_chaos;
  }

private:
  /** Per-thread scratch space for one column; T <= n entries each. */
  struct Workspace {
    explicit Workspace (int n)
    : acc (4 * static_cast<std::size_t> ((n + 3) / 4), 0.0)
    , touched (4 * static_cast<std::size_t> ((n + 3) / 4) + 4)
    , x (n)
    , kept (n)
    , dropped (n)
    , keys (n)
    , kept_at (n, -1)
    , tb ((n + 3) / 4 + 1)
    , mark ((n + 3) / 4, 0)
    {}
    std::vector<double>
        acc; // dense accumulator of the expanded column, all 0 between columns
    std::vector<int>
        touched; // accumulator positions in use (acc != 0); written one past the last
    std::vector<double> x;    // their values, rounded to Scalar
    std::vector<int> kept;    // indices into touched / x surviving pruning
    std::vector<int> dropped; // removed by pruning or selection
    std::vector<std::uint64_t>
        keys;                 // (original row, index) of the kept entries, for sorting
    std::vector<int> kept_at; // original row -> kept index; -1 between columns
    std::vector<std::tuple<double, int, int>> order;
    bool emptied = false; // the last column lost all its entries
    std::vector<int> tb;  // accumulator blocks in use; written one past the last
    std::vector<unsigned char> mark; // 1 for the blocks listed in tb
    // Grouped expansion of dense columns (see expandGroup).
    std::vector<double> gacc; // one accumulator per column of the group
    std::vector<char> gdense; // column of the group expanded there
    std::vector<int> count;   // counting sort by original row
    std::vector<Term> terms, sorted;
  };

  /** Output of one block of consecutive columns, filled by one thread. */
  struct Block {
    PodArray<int> counts;
    PodArray<int> rows;
    PodArray<Scalar> vals;
    double max_chaos = 0.0;
  };

  /** rep_[c]: the first column bitwise equal to column c of \a m (c itself
   * if none). A column's result depends only on its entries and on m (a
   * column that loses all its entries, which becomes its own loop, is the
   * exception: such a column is never a representative), so equal columns
   * have equal results and only the first is computed. Co-occurrence
   * graphs have many: features always observed together.
   */
  void
  findDuplicates (const Csc<Scalar>& m)
  {
    const int n = m.n;
    rep_.resize (n);
    outputSize_.resize (n);
    emptied_.assign (n, 0);
    hashes_.resize (n);
    for (int c = 0; c < n; ++c) {
      std::uint64_t h = 1469598103934665603ull ^ (m.outer[c + 1] - m.outer[c]);
      for (std::size_t p = m.outer[c]; p < m.outer[c + 1]; ++p) {
        std::uint32_t bits;
        std::memcpy (&bits, &m.vals[p], sizeof (bits));
        h = (h ^ static_cast<std::uint32_t> (m.rows[p])) * 1099511628211ull;
        h = (h ^ bits) * 1099511628211ull;
      }
      hashes_[c] = {h, c};
      rep_[c] = c;
    }
    std::sort (hashes_.begin(), hashes_.end());
    auto same = [&m] (int u, int v) {
      const std::size_t len = m.outer[u + 1] - m.outer[u];
      return len == m.outer[v + 1] - m.outer[v] &&
             std::equal (m.rows.data() + m.outer[u],
                         m.rows.data() + m.outer[u] + len,
                         m.rows.data() + m.outer[v]) &&
             std::memcmp (m.vals.data() + m.outer[u],
                          m.vals.data() + m.outer[v],
                          len * sizeof (Scalar)) == 0;
    };
    for (std::size_t u = 0; u < hashes_.size();) {
      std::size_t e = u + 1;
      while (e < hashes_.size() && hashes_[e].first == hashes_[u].first)
        ++e;
      // Within a run (ascending column), each column joins the first equal one.
      for (std::size_t v = u + 1; v < e; ++v)
        for (std::size_t w = u; w < v; ++w) {
          const int cw = hashes_[w].second;
          if (rep_[cw] == cw && same (cw, hashes_[v].second)) {
            rep_[hashes_[v].second] = cw;
            break;
          }
        }
      u = e;
    }
  }

  /** Writes the result of duplicate column c at \a at (the result of
   * rep_[c], in a matrix under construction with column starts \a outer);
   * returns its length.
   */
  std::size_t
  copyDuplicate (
      int c, const std::size_t* outer, int* rows, Scalar* vals, std::size_t at) const
  {
    const int r = rep_[c];
    if (emptied_[r]) {
      // Both lost all their entries: each becomes its own loop.
      rows[at] = c;
      vals[at] = Scalar (1);
      return 1;
    }
    const std::size_t len = outer[r + 1] - outer[r];
    std::copy (rows + outer[r], rows + outer[r + 1], rows + at);
    std::copy (vals + outer[r], vals + outer[r + 1], vals + at);
    return len;
  }

  /** Accumulator entries the expansion of column c writes (lanes of blocks
   * included).
   */
  static std::size_t
  columnWork (const Csc<Scalar>& m, int c)
  {
    std::size_t work = 0;
    for (std::size_t p = m.outer[c]; p < m.outer[c + 1]; ++p) {
      const int k = m.rows[p];
      const std::size_t nb = m.bouter[k + 1] - m.bouter[k];
      work += nb ? 4 * nb : m.outer[k + 1] - m.outer[k];
    }
    return work;
  }

  /** Columns expanded together by expandGroup: as many dense accumulators
   * as fit in about 256 KiB.
   */
  static int
  groupSize (int n)
  {
    return std::max (
        1,
        std::min (32,
                  static_cast<int> ((256 * 1024) /
                                    (8 * (static_cast<std::size_t> (n) + 4)))));
  }

  /** Expands the dense columns among c0 .. c1-1 together, each into its own
   * accumulator of ws.gacc: their terms are applied in ascending original
   * order of k (a counting sort, stable in column order), so each column
   * still receives its terms in the order of its entries, while a column
   * M(:,k) that several of them need is read from memory once for all.
   */
  void
  expandGroup (const Csc<Scalar>& m, int c0, int c1, Workspace& ws) const
  {
    const int n = m.n;
    const std::size_t n4 = 4 * static_cast<std::size_t> ((n + 3) / 4);
    ws.gdense.assign (c1 - c0, 0);
    ws.terms.clear();
    int dense = 0;
    for (int c = c0; c < c1; ++c) {
      if (rep_[c] != c || columnWork (m, c) < static_cast<std::size_t> (n))
        continue;
      ws.gdense[c - c0] = 1;
      ++dense;
      double* acc = ws.gacc.data() + static_cast<std::size_t> (c - c0) * n4;
      for (std::size_t p = m.outer[c]; p < m.outer[c + 1]; ++p)
        ws.terms.push_back ({acc, m.rows[p], m.vals[p]});
    }
    if (dense == 0)
      return;
    if (dense == 1) {
      expand_terms_ (m, ws.terms.data(), ws.terms.size());
      return;
    }
    std::vector<int>& count = ws.count;
    count.assign (static_cast<std::size_t> (n) + 1, 0);
    for (const Term& t : ws.terms)
      ++count[node_of_[t.k] + 1];
    for (int i = 0; i < n; ++i)
      count[i + 1] += count[i];
    ws.sorted.resize (ws.terms.size());
    for (const Term& t : ws.terms)
      ws.sorted[count[node_of_[t.k]]++] = t;
    expand_terms_ (m, ws.sorted.data(), ws.sorted.size());
  }

  /** Processes columns c0 .. c1-1, appending them to rows_out / vals_out;
   * returns their largest chaos; \a counts, if given, gets their sizes.
   */
  double
  processRange (const Csc<Scalar>& m,
                int c0,
                int c1,
                double inflation,
                Workspace& ws,
                PodArray<int>& rows_out,
                PodArray<Scalar>& vals_out,
                PodArray<int>* counts,
                std::size_t* outer_out)
  {
    const int G = groupSize (m.n);
    const std::size_t n4 = 4 * static_cast<std::size_t> ((m.n + 3) / 4);
    if (G > 1 && ws.gacc.size() < G * n4)
      ws.gacc.assign (G * n4, 0.0);
    double max_chaos = 0.0;
    for (int g0 = c0; g0 < c1; g0 += G) {
      const int g1 = std::min (c1, g0 + G);
      if (G > 1)
        expandGroup (m, g0, g1, ws);
      for (int c = g0; c < g1; ++c) {
        const int r = rep_[c];
        if (r != c) {
          // Same column as r (an earlier one): same result, see findDuplicates.
          if (counts)
            counts->push_back (-1); // filled in when the blocks are assembled
          else {
            const std::size_t len = emptied_[r] ? 1 : outer_out[r + 1] - outer_out[r];
            const std::size_t at = rows_out.size();
            rows_out.grow (len);
            vals_out.grow (len);
            copyDuplicate (c, outer_out, rows_out.data(), vals_out.data(), at);
            outer_out[c + 1] = rows_out.size();
          }
          continue;
        }
        double* pre = G > 1 && ws.gdense[c - g0]
                          ? ws.gacc.data() + static_cast<std::size_t> (c - g0) * n4
                          : nullptr;
        const std::size_t before = rows_out.size();
        max_chaos = std::max (
            max_chaos, processColumn (m, c, inflation, ws, rows_out, vals_out, pre));
        outputSize_[c] = rows_out.size() - before;
        emptied_[c] = ws.emptied;
        if (counts)
          counts->push_back (static_cast<int> (rows_out.size() - before));
        if (outer_out)
          outer_out[c + 1] = rows_out.size();
      }
    }
    return max_chaos;
  }

  /** Computes column c of the next matrix, appends it to rows_out /
   * vals_out and returns its chaos. \a pre: the column already expanded
   * there (dense), or null.
   */
  double
  processColumn (const Csc<Scalar>& m,
                 int c,
                 double inflation,
                 Workspace& ws,
                 PodArray<int>& rows_out,
                 PodArray<Scalar>& vals_out,
                 double* pre) const
  {
    const std::size_t* outer = m.outer.data();
    const int n = m.n;
    int* touched = ws.touched.data();
    double* a = ws.acc.data();
    std::size_t T = 0;

    // Expansion: column c of M * M as the sum over k of M(k,c) * M(:,k), k
    // in the stored order of column c (ascending original node numbers, as
    // mcl sums), accumulated in double precision and then stored in Scalar.
    // The double sum makes the stored value (almost always) independent of
    // the summation order, so symmetric graphs stay symmetric as they do in
    // mcl; a float sum breaks such ties differently per column. A product
    // of two floats is exact in double. acc is all zeros between columns;
    // products of positive weights are positive, so a zero entry is an
    // untouched one.
    const std::size_t c_begin = outer[c], c_end = outer[c + 1];
    const int nblocks = (n + 3) / 4;
    if (pre || columnWork (m, c) >= static_cast<std::size_t> (n)) {
      // Dense column: no bookkeeping in the inner loop, one scan at the end
      // (positions ascending), skipping zero blocks (entries are >= 0, so a
      // zero bit pattern is the only zero).
      if (pre)
        a = pre;
      else
        expand_ (m, c_begin, c_end, a, nullptr, nullptr, false);
      for (int blk = 0; blk < nblocks; ++blk) {
        std::uint64_t w[4];
        std::memcpy (w, a + 4 * blk, sizeof (w));
        if ((w[0] | w[1] | w[2] | w[3]) == 0)
          continue;
        for (int t = 0; t < 4; ++t) {
          touched[T] = 4 * blk + t;
          T += w[t] != 0;
        }
      }
    }
    else {
      // Sparse column: the blocks written are listed as they are first
      // touched; their non-zero entries, block after block, are the column.
      int* tb = ws.tb.data();
      unsigned char* mark = ws.mark.data();
      const std::size_t TB = expand_ (m, c_begin, c_end, a, tb, mark, true);
      for (std::size_t u = 0; u < TB; ++u) {
        const int blk = tb[u];
        mark[blk] = 0;
        std::uint64_t w[4];
        std::memcpy (w, a + 4 * blk, sizeof (w));
        for (int t = 0; t < 4; ++t) {
          touched[T] = 4 * blk + t;
          T += w[t] != 0;
        }
      }
    }

    // Gather the expanded column (values rounded to Scalar), clear the
    // accumulator and apply mcl's rigid pruning (cutoff 1/P, with a small
    // tolerance). Max and sum of squares are taken before any pruning: mcl's
    // chaos is measured on them (see below).
    const double cutoff = 0.99999 / p_.prune_number;
    double* x = ws.x.data();
    int* kept = ws.kept.data();
    int* dropped = ws.dropped.data();
    std::size_t nk = 0, nd = 0;
    double exp_max = 0.0, exp_ssq = 0.0, mass = 0.0;
    for (std::size_t t = 0; t < T; ++t) {
      const int i = touched[t];
      const double v = static_cast<double> (static_cast<Scalar> (a[i]));
      a[i] = 0.0;
      x[t] = v;
      exp_max = std::max (exp_max, v);
      exp_ssq += v * v;
      const bool keep = v >= cutoff;
      kept[nk] = static_cast<int> (t);
      dropped[nd] = static_cast<int> (t);
      nk += keep;
      nd += !keep;
      mass += keep ? v : 0.0; // + 0.0 leaves the sum unchanged
    }

    const std::size_t R = static_cast<std::size_t> (p_.recover_number);
    const std::size_t S = static_cast<std::size_t> (p_.select_number);
    const double pct = p_.recover_percentage;
    const int* node_of = node_of_.data();
    auto& ord = ws.order; // (value, original row, index)
    auto larger = [] (const std::tuple<double, int, int>& u,
                      const std::tuple<double, int, int>& v) {
      return std::get<0> (u) > std::get<0> (v) ||
             (std::get<0> (u) == std::get<0> (v) && std::get<1> (u) < std::get<1> (v));
    };
    auto recover = [&] () {
      // Restore the largest discarded entries until R entries are held
      // (equal values: the smaller row first).
      const std::size_t want = R - nk;
      ord.clear();
      for (std::size_t u = 0; u < nd; ++u)
        ord.emplace_back (x[dropped[u]], node_of[touched[dropped[u]]], dropped[u]);
      const std::size_t take = std::min (want, ord.size());
      if (take < ord.size())
        std::nth_element (ord.begin(), ord.begin() + take, ord.end(), larger);
      for (std::size_t r = 0; r < take; ++r)
        kept[nk++] = std::get<2> (ord[r]);
    };

    if (nk < R && mass < pct)
      recover();
    else if (nk > S) {
      // Selection: keep the S largest, plus entries tied with the S-th.
      ord.clear();
      for (std::size_t u = 0; u < nk; ++u)
        ord.emplace_back (x[kept[u]], node_of[touched[kept[u]]], kept[u]);
      std::nth_element (ord.begin(), ord.begin() + (S - 1), ord.end(), larger);
      const double limit = std::get<0> (ord[S - 1]);
      nk = 0;
      mass = 0.0;
      for (const auto& e : ord) {
        if (std::get<0> (e) >= limit) {
          kept[nk++] = std::get<2> (e);
          mass += std::get<0> (e);
        }
        else
          dropped[nd++] = std::get<2> (e);
      }
      if (nk < R && mass < pct)
        recover();
    }

    // Output in ascending original row order: the next expansion sums its
    // terms in that order, as mcl does.
    // Columns that fill a good part of their span of original rows (the
    // dense ones of the first iterations) are ordered by one scan of that
    // span instead of a sort.
    std::uint64_t* keys = ws.keys.data();
    int lo = std::numeric_limits<int>::max(), hi = -1;
    for (std::size_t u = 0; u < nk; ++u) {
      const int o = node_of[touched[kept[u]]];
      lo = std::min (lo, o);
      hi = std::max (hi, o);
    }
    if (nk > 64 && static_cast<std::size_t> (hi - lo + 1) <= 8 * nk) {
      int* kept_at = ws.kept_at.data();
      for (std::size_t u = 0; u < nk; ++u)
        kept_at[node_of[touched[kept[u]]]] = kept[u];
      std::size_t w = 0;
      for (int o = lo; o <= hi; ++o)
        if (kept_at[o] >= 0) {
          keys[w++] = (static_cast<std::uint64_t> (o) << 32) |
                      static_cast<std::uint32_t> (kept_at[o]);
          kept_at[o] = -1;
        }
    }
    else {
      for (std::size_t u = 0; u < nk; ++u)
        keys[u] = (static_cast<std::uint64_t> (node_of[touched[kept[u]]]) << 32) |
                  static_cast<std::uint32_t> (kept[u]);
      std::sort (keys, keys + nk);
    }
    const std::size_t cnt = nk ? nk : 1;
    int* r = rows_out.grow (cnt);
    Scalar* v = vals_out.grow (cnt);
    ws.emptied = nk == 0;
    if (nk == 0) {
      // A column that lost everything becomes a loop of weight 1.
      r[0] = c;
      v[0] = Scalar (1);
    }
    else {
      double sum = 0.0;
      for (std::size_t u = 0; u < nk; ++u)
        sum += x[static_cast<std::uint32_t> (keys[u])];
      for (std::size_t u = 0; u < nk; ++u) {
        const std::uint32_t t = static_cast<std::uint32_t> (keys[u]);
        r[u] = touched[t];
        v[u] = static_cast<Scalar> (x[t] / sum);
      }
    }

    // Chaos: (max - sum of squares) of the expanded column, times the number
    // of entries kept; 0 exactly when the column is homogeneous. Measuring
    // before pruning (not on the rescaled column) is what makes mcl run one
    // more iteration when pruning has just removed the last tiny entries.
    const double chaos = (exp_max - exp_ssq) * static_cast<double> (cnt);

    // Inflation: entry-wise power, then rescaling.
    double isum = 0.0;
    if (inflation == 2.0) {
      // Same value as pow (x, 2): the square of a float is exact in double.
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

  MarkovClusteringParameters p_;
  std::vector<int> node_of_; // position -> original node
  ExpandFn expand_;
  ExpandTermsFn expand_terms_;
  std::vector<int> rep_;                // see findDuplicates
  std::vector<std::size_t> outputSize_; // entries of each computed column
  std::vector<char> emptied_;           // computed column that lost all its entries
  std::vector<std::pair<std::uint64_t, int>> hashes_;
  std::vector<int> slot_;
  std::vector<Block> blocks_;
  std::vector<Workspace> work_;
};

/** Eigen view of the limit matrix, in original node numbers. */
template <typename Scalar>
using Matrix = Eigen::SparseMatrix<Scalar, Eigen::ColMajor, int>;

/** Accumulator position of every node: nodes joined by strong edges get
 * neighbouring positions (a greedy maximum-weight traversal, like Prim's
 * algorithm, following only edges of at least a quarter of a node's
 * strongest one), so that the rows an expanded column touches share cache
 * lines and the columns it reads lie together. Only memory locality
 * depends on it, never a result.
 */
template <typename Scalar>
std::vector<int>
localityOrder (const Csc<Scalar>& m)
{
  const int n = m.n;
  const std::size_t* outer = m.outer.data();
  const int* inner = m.rows.data();
  const Scalar* val = m.vals.data();
  std::vector<int> position (n, -1);
  int next = 0;
  std::vector<std::pair<Scalar, int>> heap; // max-heap on (weight, -node)
  auto cmp = [] (const std::pair<Scalar, int>& u, const std::pair<Scalar, int>& v) {
    return u.first < v.first || (u.first == v.first && u.second > v.second);
  };
  for (int s = 0; s < n; ++s) {
    if (position[s] >= 0)
      continue;
    heap.assign (1, {Scalar (1), s});
    while (!heap.empty()) {
      std::pop_heap (heap.begin(), heap.end(), cmp);
      const int v = heap.back().second;
      heap.pop_back();
      if (position[v] >= 0)
        continue;
      position[v] = next++;
      Scalar strongest (0);
      for (std::size_t p = outer[v]; p < outer[v + 1]; ++p)
        if (inner[p] != v)
          strongest = std::max (strongest, val[p]);
      for (std::size_t p = outer[v]; p < outer[v + 1]; ++p) {
        const int u = inner[p];
        if (u != v && position[u] < 0 && val[p] * 4 >= strongest) {
          heap.emplace_back (val[p], u);
          std::push_heap (heap.begin(), heap.end(), cmp);
        }
      }
    }
  }
  return position;
}

/** Mirrored, loop-adjusted, column-normalised start matrix, in original
 * node numbers.
 */
template <typename Scalar>
void
buildStart (const Eigen::SparseMatrix<double>& adjacency, Csc<Scalar>& start)
{
  const int n = static_cast<int> (adjacency.rows());
  using Entry = std::pair<int, Scalar>;
  using Iterator = Eigen::SparseMatrix<double>::InnerIterator;
  // The transposed off-diagonal positive entries, bucketed by row with a
  // counting sort: iterating the columns in order leaves each bucket sorted.
  std::vector<std::size_t> toff (static_cast<std::size_t> (n) + 1, 0);
  for (int k = 0; k < adjacency.outerSize(); ++k)
    for (Iterator it (adjacency, k); it; ++it)
      if (it.row() != it.col() && static_cast<Scalar> (it.value()) > Scalar (0))
        ++toff[it.row() + 1];
  for (int j = 0; j < n; ++j)
    toff[j + 1] += toff[j];
  const std::size_t count = toff[n];
  PodArray<int> trow;
  PodArray<Scalar> tval;
  trow.resize (count);
  tval.resize (count);
  {
    std::vector<std::size_t> fill (toff.begin(), toff.end() - 1);
    for (int k = 0; k < adjacency.outerSize(); ++k)
      for (Iterator it (adjacency, k); it; ++it) {
        const int r = static_cast<int> (it.row());
        const Scalar w = static_cast<Scalar> (it.value());
        if (r == k || !(w > Scalar (0)))
          continue;
        const std::size_t at = fill[r]++;
        trow[at] = k;
        tval[at] = w;
      }
  }

  start.n = n;
  start.outer.resize (static_cast<std::size_t> (n) + 1);
  start.rows.resize (2 * count + n); // at most; the tail stays untouched
  start.vals.resize (2 * count + n);
  int* inner = start.rows.data();
  Scalar* values = start.vals.data();
  std::vector<Entry> own, merged;
  std::size_t pos = 0;
  start.outer[0] = 0;
  for (int j = 0; j < n; ++j) {
    // Column j of the adjacency (sorted by Eigen; sorted here if not).
    own.clear();
    bool sorted = true;
    for (Iterator it (adjacency, j); it; ++it) {
      const int r = static_cast<int> (it.row());
      const Scalar w = static_cast<Scalar> (it.value());
      if (r == j || !(w > Scalar (0)))
        continue;
      if (!own.empty() && own.back().first >= r)
        sorted = false;
      own.emplace_back (r, w);
    }
    if (!sorted)
      std::sort (own.begin(), own.end());
    // Merged with the transposed entries; duplicates (and the mirrored copy)
    // keep the largest weight.
    merged.clear();
    auto put = [&merged] (int r, Scalar w) {
      if (!merged.empty() && merged.back().first == r)
        merged.back().second = std::max (merged.back().second, w);
      else
        merged.emplace_back (r, w);
    };
    std::size_t a = 0, b = toff[j];
    const std::size_t b_end = toff[j + 1];
    while (a < own.size() || b < b_end) {
      if (b == b_end || (a < own.size() && own[a].first <= trow[b])) {
        put (own[a].first, own[a].second);
        ++a;
      }
      else {
        put (trow[b], tval[b]);
        ++b;
      }
    }
    // The loop: the largest weight of the column, 1 for a node without edges.
    Scalar loop (0);
    for (const Entry& e : merged)
      loop = std::max (loop, e.second);
    if (merged.empty())
      loop = Scalar (1);
    const std::size_t begin = pos;
    bool placed = false;
    for (const Entry& e : merged) {
      if (!placed && e.first > j) {
        inner[pos] = j;
        values[pos++] = loop;
        placed = true;
      }
      inner[pos] = e.first;
      values[pos++] = e.second;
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
    start.outer[j + 1] = pos;
  }
  start.rows.resize (pos);
  start.vals.resize (pos);
}

template <typename Scalar>
int
runMcl (Csc<Scalar>& start,
        const MarkovClusteringParameters& params,
        std::vector<std::vector<int>>& clusters,
        double& final_chaos,
        double& iter_seconds,
        double& interpret_seconds)
{
  // Renumber rows and columns into the locality order (see Csc).
  const int n = start.n;
  const std::vector<int> position = localityOrder (start);
  std::vector<int> node_of (n);
  for (int j = 0; j < n; ++j)
    node_of[position[j]] = j;
  Csc<Scalar> a, b;
  a.n = n;
  a.outer.resize (static_cast<std::size_t> (n) + 1);
  a.rows.resize (start.nnz());
  a.vals.resize (start.nnz());
  a.outer[0] = 0;
  std::size_t fill = 0;
  for (int c = 0; c < n; ++c) {
    const int j = node_of[c];
    for (std::size_t p = start.outer[j]; p < start.outer[j + 1]; ++p, ++fill) {
      a.rows[fill] = position[start.rows[p]];
      a.vals[fill] = start.vals[p];
    }
    a.outer[c + 1] = fill;
  }
  a.pad();
  start.outer.release();
  start.rows.release();
  start.vals.release();

  Engine<Scalar> engine (params, node_of);
  engine.buildBlocks (a);
  double inflation = params.inflation;
  int it = 0;
  final_chaos = 0.0;
  const auto t0 = Clock::now();
  while (it < params.max_iterations) {
    ++it;
    // mcl 22-282 raises the inflation after each iteration past the 40th:
    // iteration 41 uses I x 1.001, iteration 42 I x 1.001^2, ...
    if (params.inflation_bump_start > 0 && it > params.inflation_bump_start)
      inflation *= params.inflation_bump_factor;
    final_chaos = engine.iterate (a, b, inflation);
    a.swap (b);
    if (final_chaos < params.chaos_threshold)
      break;
  }
  iter_seconds = secondsSince (t0);
  const auto t1 = Clock::now();
  // Back to the original node numbers (the entries of each column are in
  // ascending original order already).
  Matrix<Scalar> limit (n, n);
  limit.resizeNonZeros (static_cast<Eigen::Index> (a.nnz()));
  int* outer = limit.outerIndexPtr();
  int* inner = limit.innerIndexPtr();
  Scalar* values = limit.valuePtr();
  outer[0] = 0;
  std::size_t pos = 0;
  for (int j = 0; j < n; ++j) {
    const int c = position[j];
    for (std::size_t p = a.outer[c]; p < a.outer[c + 1]; ++p, ++pos) {
      inner[pos] = node_of[a.rows[p]];
      values[pos] = a.vals[p];
    }
    outer[j + 1] = static_cast<int> (pos);
  }
  clusters = interpretMclLimit (
      n, limit.outerIndexPtr(), limit.innerIndexPtr(), limit.valuePtr());
  interpret_seconds = secondsSince (t1);
  return it;
}
} // namespace

void
sortClusters (std::vector<std::vector<int>>& clusters)
{
  for (auto& c : clusters)
    std::sort (c.begin(), c.end());
  std::sort (clusters.begin(),
             clusters.end(),
             [] (const std::vector<int>& a, const std::vector<int>& b) {
               if (a.size() != b.size())
                 return a.size() > b.size();
               if (a.empty())
                 return false;
               return a.front() < b.front();
             });
}

namespace {
/** Union-find over attractors. */
int
findRoot (std::vector<int>& parent, int x)
{
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

template <typename OuterIndex>
std::vector<std::vector<int>>
interpretLimit (int n, const OuterIndex* outer, const int* inner, const float* val)
{
  using Scalar = float;
  // The "DAG": per column, the entries close to its loop or maximum value.
  std::vector<int> dag_outer (n + 1, 0);
  std::vector<int> dag_rows;
  std::vector<char> attractor (n, 0);
  std::vector<int> col_rows;
  std::vector<Scalar> col_vals;
  for (int j = 0; j < n; ++j) {
    Scalar self (0), mx (0);
    for (OuterIndex p = outer[j]; p < outer[j + 1]; ++p) {
      if (inner[p] == j)
        self = val[p];
      mx = std::max (mx, val[p]);
    }
    const double s = self, M = mx;
    const double thr = s < M ? 0.999 * s + 0.001 * M : s / 1.01;
    col_rows.clear();
    col_vals.clear();
    double sum = 0.0;
    for (OuterIndex p = outer[j]; p < outer[j + 1]; ++p)
      if (static_cast<double> (val[p]) >= thr) {
        col_rows.push_back (inner[p]);
        col_vals.push_back (val[p]);
        sum += val[p];
      }
    const double floor_value = 1.0 / (static_cast<double> (col_rows.size()) + 1.0);
    for (std::size_t t = 0; t < col_rows.size(); ++t) {
      if (sum > 0.0 && col_vals[t] / sum < floor_value)
        continue;
      dag_rows.push_back (col_rows[t]);
      if (col_rows[t] == j)
        attractor[j] = 1;
    }
    dag_outer[j + 1] = static_cast<int> (dag_rows.size());
  }

  // Attractor systems: connected components of attractors.
  std::vector<int> parent (n);
  std::iota (parent.begin(), parent.end(), 0);
  for (int j = 0; j < n; ++j) {
    if (!attractor[j])
      continue;
    for (int p = dag_outer[j]; p < dag_outer[j + 1]; ++p) {
      const int i = dag_rows[p];
      if (attractor[i]) {
        const int a = findRoot (parent, i), b = findRoot (parent, j);
        if (a != b)
          parent[std::max (a, b)] = std::min (a, b);
      }
    }
  }
  // Cluster ids in order of the smallest attractor of each system.
  std::vector<int> cluster_of (n, -1);
  std::vector<std::vector<int>> clusters;
  for (int j = 0; j < n; ++j) {
    if (!attractor[j])
      continue;
    const int r = findRoot (parent, j);
    if (cluster_of[r] < 0) {
      cluster_of[r] = static_cast<int> (clusters.size());
      clusters.emplace_back();
    }
    cluster_of[j] = cluster_of[r];
  }

  // Every other node joins the first (lowest id) system it flows to.
  std::vector<int> stack;
  std::vector<int> visited_stamp (n, -1);
  for (int j = 0; j < n; ++j) {
    if (attractor[j]) {
      clusters[cluster_of[j]].push_back (j);
      continue;
    }
    int best = -1;
    stack.assign (1, j);
    visited_stamp[j] = j;
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      for (int p = dag_outer[x]; p < dag_outer[x + 1]; ++p) {
        const int i = dag_rows[p];
        if (visited_stamp[i] == j)
          continue;
        visited_stamp[i] = j;
        if (attractor[i]) {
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
} // namespace

std::vector<std::vector<int>>
interpretMclLimit (int n, const int* outer, const int* inner, const float* values)
{
  return interpretLimit (n, outer, inner, values);
}

std::vector<std::vector<int>>
interpretMclLimit (int n,
                   const std::int64_t* outer,
                   const int* inner,
                   const float* values)
{
  return interpretLimit (n, outer, inner, values);
}

namespace {
/** The shift fitWeightsToSinglePrecision applies (0: none). */
int
singlePrecisionShift (const Eigen::SparseMatrix<double>& adjacency)
{
  double largest = 0.0;
  for (int k = 0; k < adjacency.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it (adjacency, k); it; ++it)
      if (std::isfinite (it.value()))
        largest = std::max (largest, std::abs (it.value()));
  if (largest == 0.0 ||
      (largest >= std::ldexp (1.0, -64) && largest <= std::ldexp (1.0, 64)))
    return 0;
  int exponent = 0;
  std::frexp (largest, &exponent); // largest = f * 2^exponent, f in [0.5, 1)
  return 1 - exponent;             // largest * 2^shift in [1, 2)
}
} // namespace

int
fitWeightsToSinglePrecision (Eigen::SparseMatrix<double>& adjacency)
{
  const int shift = singlePrecisionShift (adjacency);
  if (shift != 0)
    for (int k = 0; k < adjacency.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it (adjacency, k); it; ++it)
        it.valueRef() = std::ldexp (it.value(), shift);
  return shift;
}

bool
MarkovClustering::fail (const std::string& message)
{
  PCL_ERROR ("[pcl::live_cluster::MarkovClustering::cluster] %s\n", message.c_str());
  return false;
}

bool
MarkovClustering::cluster (const Eigen::SparseMatrix<double>& adjacency,
                           std::vector<std::vector<int>>& clusters)
{
  // No exception crosses the API: running out of memory (the grow-only
  // buffers, std::vector) is reported like any other refusal.
  try {
    return run (adjacency, clusters);
  }
  catch (const std::bad_alloc&) {
    clusters.clear();
    return fail ("out of memory");
  }
}

bool
MarkovClustering::run (const Eigen::SparseMatrix<double>& adjacency,
                       std::vector<std::vector<int>>& clusters)
{
  clusters.clear();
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
  if (adjacency.rows() != adjacency.cols()) {
    std::ostringstream s;
    s << "adjacency matrix must be square, got " << adjacency.rows() << " x "
      << adjacency.cols();
    return fail (s.str());
  }
  if (adjacency.rows() >= std::numeric_limits<int>::max() / 2)
    return fail ("too many nodes");
  for (int k = 0; k < adjacency.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it (adjacency, k); it; ++it)
      if (!std::isfinite (it.value()) || it.value() < 0.0) {
        std::ostringstream s;
        s << "invalid weight " << it.value() << " at (" << it.row() << ", " << it.col()
          << "): weights must be finite and non-negative";
        return fail (s.str());
      }
  if (adjacency.rows() == 0)
    return true;

  const auto t0 = Clock::now();
  // Single precision storage with double accumulation: checked against mcl
  // on the test corpus, the other candidates (float accumulation, double
  // storage) break the symmetry of uniform graphs differently from mcl.
  Csc<float> start;
  if (singlePrecisionShift (adjacency) != 0) {
    Eigen::SparseMatrix<double> scaled = adjacency;
    fitWeightsToSinglePrecision (scaled);
    buildStart (scaled, start);
  }
  else
    buildStart (adjacency, start);
  setup_seconds_ = secondsSince (t0);
  iterations_ =
      runMcl (start, p, clusters, final_chaos_, iteration_seconds_, interpret_seconds_);
  sortClusters (clusters);
  return true;
}

} // namespace live_cluster
} // namespace pcl
