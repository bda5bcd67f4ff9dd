/*
 * pcl_live_cluster - persistent sparse co-occurrence accumulator
 * (Angeli & Davison, BMVC 2010, section 2.2).
 */
#include <pcl/console/print.h>

#include <fcntl.h>
#include <pcl_live_cluster/sequence/cooccurrence_accumulator.h>
#include <pcl_live_cluster/sequence/impl/little_endian.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <ostream>
#include <utility>

namespace pcl {
namespace live_cluster {
namespace {
// ------------------------------------------------------------------ CRC-32
/** CRC-32 of the checkpoint (zlib's: the IEEE 802.3 polynomial, as in PNG and
 * gzip). It detects every error burst of up to 32 bits, so any change within
 * one byte. */
inline std::uint32_t
crc32Update (std::uint32_t crc, const std::uint8_t* p, std::size_t n)
{
  return static_cast<std::uint32_t> (::crc32_z (crc, p, n));
}

inline std::uint32_t
slotHash (std::uint32_t key, std::uint32_t shift)
{
  // Fibonacci hashing: consecutive dense indices spread over the table.
  return static_cast<std::uint32_t> (key * 2654435769u) >> shift;
}

constexpr std::size_t HEADER_SIZE = 24;
constexpr std::size_t TRAILER_SIZE = 4;
constexpr std::size_t IO_BUFFER = 1 << 20;

std::string
errnoText ()
{
  return std::strerror (errno);
}

/** Buffered writer onto a POSIX file descriptor, computing the CRC-32 of
 * what it writes. */
class FileWriter {
public:
  explicit FileWriter (int fd) : fd_ (fd), buffer_ (IO_BUFFER) {}

  void
  bytes (const std::uint8_t* data, std::size_t n)
  {
    while (n > 0) {
      if (used_ == buffer_.size())
        flush();
      const std::size_t k = std::min (buffer_.size() - used_, n);
      std::memcpy (buffer_.data() + used_, data, k);
      used_ += k;
      data += k;
      n -= k;
    }
  }
  void
  u32 (std::uint32_t v)
  {
    detail::storeLE<std::uint32_t> (room (4), v);
    used_ += 4;
  }
  void
  u64 (std::uint64_t v)
  {
    detail::storeLE<std::uint64_t> (room (8), v);
    used_ += 8;
  }
  /** Writes the CRC-32 of everything written so far (itself not included). */
  void
  trailer ()
  {
    flush();
    std::uint8_t b[4];
    detail::storeLE<std::uint32_t> (b, crc_);
    writeRaw (b, 4);
  }
  void
  flush ()
  {
    if (ok_ && used_ > 0) {
      crc_ = crc32Update (crc_, buffer_.data(), used_);
      writeRaw (buffer_.data(), used_);
    }
    used_ = 0;
  }
  bool
  ok () const
  {
    return ok_;
  }
  const std::string&
  error () const
  {
    return error_;
  }

private:
  std::uint8_t*
  room (std::size_t n)
  {
    if (used_ + n > buffer_.size())
      flush();
    return buffer_.data() + used_;
  }
  void
  writeRaw (const std::uint8_t* data, std::size_t n)
  {
    while (n > 0 && ok_) {
      const ssize_t w = ::write (fd_, data, n);
      if (w < 0) {
        if (errno == EINTR)
          continue;
        ok_ = false;
        error_ = "write failed: " + errnoText();
        return;
      }
      data += w;
      n -= static_cast<std::size_t> (w);
    }
  }

  int fd_;
  std::vector<std::uint8_t> buffer_;
  std::size_t used_ = 0;
  std::uint32_t crc_ = 0;
  bool ok_ = true;
  std::string error_;
};

/** Buffered sequential reader of a POSIX file descriptor that computes the
 * CRC-32 of the bytes at file offsets [0, crc_limit) as they go by. */
class FileReader {
public:
  explicit FileReader (int fd) : fd_ (fd) {}

  /** Reads exactly n bytes; false on a short read or an error. */
  bool
  bytes (std::uint8_t* out, std::size_t n)
  {
    while (n > 0) {
      if (pos_ == end_ && !fill())
        return false;
      const std::size_t k = std::min (n, end_ - pos_);
      std::memcpy (out, buffer_.data() + pos_, k);
      pos_ += k;
      out += k;
      n -= k;
    }
    return true;
  }
  bool
  u32 (std::uint32_t& v)
  {
    if (end_ - pos_ >= 4) {
      v = detail::loadLE<std::uint32_t> (buffer_.data() + pos_);
      pos_ += 4;
      return true;
    }
    std::uint8_t b[4];
    if (!bytes (b, 4))
      return false;
    v = detail::loadLE<std::uint32_t> (b);
    return true;
  }
  bool
  u64 (std::uint64_t& v)
  {
    if (end_ - pos_ >= 8) {
      v = detail::loadLE<std::uint64_t> (buffer_.data() + pos_);
      pos_ += 8;
      return true;
    }
    std::uint8_t b[8];
    if (!bytes (b, 8))
      return false;
    v = detail::loadLE<std::uint64_t> (b);
    return true;
  }
  void
  setCrcLimit (std::uint64_t limit)
  {
    crc_limit_ = limit;
  }
  /** Reads on to the CRC limit and returns the CRC-32 of [0, limit). */
  bool
  finishCrc (std::uint32_t& crc)
  {
    while (base_ + pos_ < crc_limit_) {
      if (pos_ == end_ && !fill())
        return false;
      pos_ += static_cast<std::size_t> (
          std::min<std::uint64_t> (end_ - pos_, crc_limit_ - (base_ + pos_)));
    }
    crcUpTo (pos_);
    crc = crc_;
    return true;
  }
  const std::string&
  error () const
  {
    return error_;
  }

private:
  /** CRC of the buffered bytes [crc_done_, index) that lie below the limit. */
  void
  crcUpTo (std::size_t index)
  {
    if (base_ + crc_done_ < crc_limit_) {
      const std::size_t stop = static_cast<std::size_t> (
          std::min<std::uint64_t> (index, crc_limit_ - base_));
      if (stop > crc_done_)
        crc_ = crc32Update (crc_, buffer_.data() + crc_done_, stop - crc_done_);
    }
    crc_done_ = std::max (crc_done_, index);
  }
  bool
  fill ()
  {
    crcUpTo (end_);
    if (buffer_.empty())
      buffer_.resize (IO_BUFFER);
    for (;;) {
      const ssize_t r = ::read (fd_, buffer_.data(), buffer_.size());
      if (r < 0) {
        if (errno == EINTR)
          continue;
        error_ = "read failed: " + errnoText();
        return false;
      }
      if (r == 0) {
        error_ = "unexpected end of file";
        return false;
      }
      base_ += end_;
      pos_ = crc_done_ = 0;
      end_ = static_cast<std::size_t> (r);
      return true;
    }
  }

  int fd_;
  std::vector<std::uint8_t> buffer_;
  std::uint64_t base_ = 0; // file offset of buffer_[0]
  std::size_t pos_ = 0, end_ = 0, crc_done_ = 0;
  std::uint64_t crc_limit_ = std::numeric_limits<std::uint64_t>::max();
  std::uint32_t crc_ = 0;
  std::string error_;
};

struct FdCloser {
  int fd = -1;
  ~FdCloser()
  {
    if (fd >= 0)
      ::close (fd);
  }
};

std::string
parentDirectory (const std::string& path)
{
  const auto slash = path.find_last_of ('/');
  if (slash == std::string::npos)
    return ".";
  if (slash == 0)
    return "/";
  return path.substr (0, slash);
}

bool
fail (std::string* error, const char* method, const std::string& message)
{
  PCL_ERROR (
      "[pcl::live_cluster::CooccurrenceAccumulator::%s] %s\n", method, message.c_str());
  if (error)
    *error = message;
  return false;
}
} // namespace

// ================================================================ tables
CooccurrenceAccumulator::Slot*
CooccurrenceAccumulator::NeighbourTable::find (std::uint32_t neighbour)
{
  return const_cast<Slot*> (
      static_cast<const NeighbourTable*> (this)->find (neighbour));
}

const CooccurrenceAccumulator::Slot*
CooccurrenceAccumulator::NeighbourTable::find (std::uint32_t neighbour) const
{
  if (slots.empty())
    return nullptr;
  const std::uint32_t mask = static_cast<std::uint32_t> (slots.size() - 1);
  for (std::uint32_t i = slotHash (neighbour, shift);; i = (i + 1) & mask) {
    const Slot& s = slots[i];
    if (s.neighbour == neighbour)
      return &s;
    if (s.neighbour == EMPTY_SLOT)
      return nullptr;
  }
}

void
CooccurrenceAccumulator::NeighbourTable::rehash (std::size_t capacity)
{
  std::vector<Slot> fresh (capacity, Slot{EMPTY_SLOT, 0, 0});
  std::uint32_t log2 = 0;
  while ((std::size_t (1) << log2) < capacity)
    ++log2;
  const std::uint32_t new_shift = 32 - log2;
  const std::uint32_t mask = static_cast<std::uint32_t> (capacity - 1);
  for (const Slot& s : slots) {
    if (s.neighbour == EMPTY_SLOT)
      continue;
    std::uint32_t i = slotHash (s.neighbour, new_shift);
    while (fresh[i].neighbour != EMPTY_SLOT)
      i = (i + 1) & mask;
    fresh[i] = s;
  }
  slots.swap (fresh);
  shift = new_shift;
}

void
CooccurrenceAccumulator::NeighbourTable::reserve (std::uint32_t expected)
{
  // keep the table at most 7/8 full
  if (static_cast<std::uint64_t> (expected) * 8 <=
      static_cast<std::uint64_t> (slots.size()) * 7)
    return;
  std::size_t capacity = std::max<std::size_t> (slots.size(), 4);
  while (static_cast<std::uint64_t> (expected) * 8 >
         static_cast<std::uint64_t> (capacity) * 7)
    capacity *= 2;
  rehash (capacity);
}

CooccurrenceAccumulator::Slot&
CooccurrenceAccumulator::NeighbourTable::findOrInsert (std::uint32_t neighbour,
                                                       bool& inserted)
{
  reserve (size + 1);
  const std::uint32_t mask = static_cast<std::uint32_t> (slots.size() - 1);
  for (std::uint32_t i = slotHash (neighbour, shift);; i = (i + 1) & mask) {
    Slot& s = slots[i];
    if (s.neighbour == neighbour) {
      inserted = false;
      return s;
    }
    if (s.neighbour == EMPTY_SLOT) {
      s.neighbour = neighbour;
      s.co_observations = 0;
      s.co_occurrences = 0;
      ++size;
      inserted = true;
      return s;
    }
  }
}

// ================================================================ lookup
std::uint32_t
CooccurrenceAccumulator::denseIndex (std::uint64_t id) const
{
  const auto it = index_.find (id);
  return it == index_.end() ? EMPTY_SLOT : it->second;
}

std::uint32_t
CooccurrenceAccumulator::denseIndexOrInsert (std::uint64_t id, bool& inserted)
{
  const auto res = index_.emplace (id, static_cast<std::uint32_t> (ids_.size()));
  inserted = res.second;
  if (inserted) {
    ids_.push_back (id);
    observations_.push_back (0);
    tables_.emplace_back();
  }
  return res.first->second;
}

const CooccurrenceAccumulator::Slot*
CooccurrenceAccumulator::findPair (std::uint32_t a, std::uint32_t b) const
{
  if (a == b || a == EMPTY_SLOT || b == EMPTY_SLOT)
    return nullptr;
  if (a > b)
    std::swap (a, b);
  return tables_[a].find (b);
}

std::uint32_t
CooccurrenceAccumulator::observations (std::uint64_t id) const
{
  const std::uint32_t k = denseIndex (id);
  return k == EMPTY_SLOT ? 0 : observations_[k];
}

PairCounts
CooccurrenceAccumulator::pairCounts (std::uint64_t a, std::uint64_t b) const
{
  PairCounts c;
  if (const Slot* s = findPair (denseIndex (a), denseIndex (b))) {
    c.co_observations = s->co_observations;
    c.co_occurrences = s->co_occurrences;
  }
  return c;
}

double
CooccurrenceAccumulator::probability (std::uint64_t a, std::uint64_t b) const
{
  const PairCounts c = pairCounts (a, b);
  return c.co_observations == 0
             ? 0.0
             : static_cast<double> (c.co_occurrences) / c.co_observations;
}

std::size_t
CooccurrenceAccumulator::numReliableFeatures() const
{
  return static_cast<std::size_t> (std::count_if (
      observations_.begin(), observations_.end(), [this] (std::uint32_t o) {
        return o >= min_observations_;
      }));
}

std::size_t
CooccurrenceAccumulator::pairTableBytes() const
{
  std::size_t bytes = 0;
  for (const NeighbourTable& t : tables_)
    bytes += t.slots.capacity() * sizeof (Slot) +
             t.edges.capacity() * sizeof (std::uint32_t);
  return bytes;
}

std::size_t
CooccurrenceAccumulator::memoryBytes() const
{
  // libstdc++ node of unordered_map<uint64, uint32> without cached hash:
  // next pointer + key + value (24 bytes) plus the allocator's 8-byte header.
  const std::size_t index_bytes =
      index_.size() * 32 + index_.bucket_count() * sizeof (void*);
  return pairTableBytes() + tables_.capacity() * sizeof (NeighbourTable) +
         ids_.capacity() * sizeof (std::uint64_t) +
         observations_.capacity() * sizeof (std::uint32_t) + index_bytes +
         user_blob_.capacity();
}

// ================================================================ counting
AddKeyframeResult
CooccurrenceAccumulator::addKeyframe (const std::vector<std::uint64_t>& ids,
                                      const std::vector<int>& cluster_labels)
{
  AddKeyframeResult result;
  if (ids.size() != cluster_labels.size()) {
    PCL_ERROR (
        "[pcl::live_cluster::CooccurrenceAccumulator::addKeyframe] %zu ids but %zu "
        "cluster labels; keyframe refused.\n",
        ids.size(),
        cluster_labels.size());
    return result;
  }
  if (ids_.size() + ids.size() >= EMPTY_SLOT) {
    PCL_ERROR (
        "[pcl::live_cluster::CooccurrenceAccumulator::addKeyframe] more than 2^32-2 "
        "features; keyframe refused.\n");
    return result;
  }
  result.accepted = true;
  ++num_keyframes_;

  // 1. positions of the features not skipped, ordered by (id, position): the
  //    first occurrence of each id is kept, later ones are duplicates.
  scratch_order_.clear();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (cluster_labels[i] < 0 || ids[i] == INVALID_FEATURE_ID)
      ++result.skipped;
    else
      scratch_order_.push_back (static_cast<std::uint32_t> (i));
  }
  std::sort (scratch_order_.begin(),
             scratch_order_.end(),
             [&ids] (std::uint32_t a, std::uint32_t b) {
               return ids[a] != ids[b] ? ids[a] < ids[b] : a < b;
             });

  // 2. dense indices (new features appended) and labels of the kept ones
  struct Kept {
    std::uint32_t index;
    int label;
  };
  std::vector<Kept> kept;
  kept.reserve (scratch_order_.size());
  for (std::size_t k = 0; k < scratch_order_.size(); ++k) {
    const std::uint32_t pos = scratch_order_[k];
    if (k > 0 && ids[scratch_order_[k - 1]] == ids[pos]) {
      ++result.duplicates;
      continue;
    }
    bool inserted = false;
    const std::uint32_t dense = denseIndexOrInsert (ids[pos], inserted);
    if (inserted)
      ++result.new_features;
    ++observations_[dense];
    kept.push_back ({dense, cluster_labels[pos]});
  }
  if (result.duplicates > 0) {
    // warn once per accumulator, then at debug level (a front end that
    // repeats ids would otherwise flood the console every keyframe)
    if (duplicates_ignored_ == 0)
      PCL_WARN ("[pcl::live_cluster::CooccurrenceAccumulator::addKeyframe] %zu "
                "duplicate feature "
                "id(s) in keyframe %" PRIu64
                "; only the first occurrence of each is counted "
                "(further duplicates are reported at debug level).\n",
                result.duplicates,
                num_keyframes_ - 1);
    else
      PCL_DEBUG ("[pcl::live_cluster::CooccurrenceAccumulator::addKeyframe] %zu "
                 "duplicate feature "
                 "id(s) in keyframe %" PRIu64 " ignored.\n",
                 result.duplicates,
                 num_keyframes_ - 1);
    duplicates_ignored_ += result.duplicates;
  }
  result.added = kept.size();

  // 3. every pair {a < b}: one co-observation, one co-occurrence if same label
  std::sort (kept.begin(), kept.end(), [] (const Kept& a, const Kept& b) {
    return a.index < b.index;
  });
  const std::size_t n = kept.size();
  for (std::size_t i = 0; i + 1 < n; ++i) {
    NeighbourTable& table = tables_[kept[i].index];
    const int label = kept[i].label;
    for (std::size_t j = i + 1; j < n; ++j) {
      bool inserted = false;
      Slot& s = table.findOrInsert (kept[j].index, inserted);
      if (inserted)
        ++result.new_pairs;
      ++s.co_observations;
      if (kept[j].label == label && s.co_occurrences++ == 0)
        table.edges.push_back (kept[j].index);
    }
  }
  num_pairs_ += result.new_pairs;
  return result;
}

// ================================================================ graph
CooccurrenceGraph
CooccurrenceAccumulator::graph() const
{
  CooccurrenceGraph g;
  std::vector<std::uint32_t> reliable;
  for (std::uint32_t k = 0; k < ids_.size(); ++k)
    if (observations_[k] >= min_observations_)
      reliable.push_back (k);
  std::sort (reliable.begin(),
             reliable.end(),
             [this] (std::uint32_t a, std::uint32_t b) { return ids_[a] < ids_[b]; });
  std::vector<int> node (ids_.size(), -1);
  g.ids.resize (reliable.size());
  for (std::size_t r = 0; r < reliable.size(); ++r) {
    node[reliable[r]] = static_cast<int> (r);
    g.ids[r] = ids_[reliable[r]];
  }

  // Compressed columns built directly (no triplets, no sort) from the
  // tables' edge lists, not from every slot: most co-observed pairs never
  // co-occur. Each node's entries are gathered as its row, then transposed by
  // counting, which leaves every column's rows ascending. The graph is built
  // after every keyframe, so this is on the global stage's latency path.
  const std::size_t n = g.ids.size();
  struct Edge {
    int u, v;
    double p;
  };
  std::vector<Edge> edges;
  std::vector<Eigen::Index> degree (n + 1, 0);
  for (std::uint32_t a = 0; a < tables_.size(); ++a) {
    const int u = node[a];
    if (u < 0)
      continue;
    const NeighbourTable& table = tables_[a];
    for (const std::uint32_t b : table.edges) {
      const int v = node[b];
      if (v < 0)
        continue;
      const Slot& s = *table.find (b);
      edges.push_back (
          {u, v, static_cast<double> (s.co_occurrences) / s.co_observations});
      ++degree[static_cast<std::size_t> (u) + 1];
      ++degree[static_cast<std::size_t> (v) + 1];
    }
  }
  for (std::size_t r = 0; r < n; ++r)
    degree[r + 1] += degree[r];
  const std::size_t nnz = static_cast<std::size_t> (degree[n]);
  // Rows: (column, p) of each node, in table order.
  std::vector<std::pair<int, double>> rows (nnz);
  std::vector<Eigen::Index> fill (degree.begin(), degree.end() - 1);
  for (const Edge& e : edges) {
    rows[static_cast<std::size_t> (fill[static_cast<std::size_t> (e.u)]++)] = {e.v,
                                                                               e.p};
    rows[static_cast<std::size_t> (fill[static_cast<std::size_t> (e.v)]++)] = {e.u,
                                                                               e.p};
  }
  auto& P = g.probabilities;
  P.resize (static_cast<Eigen::Index> (n), static_cast<Eigen::Index> (n));
  P.resizeNonZeros (static_cast<Eigen::Index> (nnz));
  std::copy (degree.begin(),
             degree.end(),
             P.outerIndexPtr()); // symmetric: column c has as many entries as row c
  std::copy (degree.begin(), degree.end() - 1, fill.begin());
  for (std::size_t r = 0; r < n; ++r)
    for (Eigen::Index q = degree[r]; q < degree[r + 1]; ++q) {
      const auto& e = rows[static_cast<std::size_t> (q)];
      const Eigen::Index at = fill[static_cast<std::size_t> (e.first)]++;
      P.innerIndexPtr()[at] = static_cast<int> (r);
      P.valuePtr()[at] = e.second;
    }
  return g;
}

bool
CooccurrenceAccumulator::writeAbc (std::ostream& os, bool include_isolated) const
{
  return pcl::live_cluster::writeAbc (graph(), os, include_isolated);
}

bool
writeAbc (const CooccurrenceGraph& g, std::ostream& os, bool include_isolated)
{
  char line[96];
  for (Eigen::Index c = 0; c < g.probabilities.outerSize(); ++c) {
    bool any = false;
    for (Eigen::SparseMatrix<double>::InnerIterator it (g.probabilities, c); it; ++it) {
      any = true;
      if (it.row() <= c)
        continue;
      const int len = std::snprintf (line,
                                     sizeof (line),
                                     "%" PRIu64 "\t%" PRIu64 "\t%.17g\n",
                                     g.ids[c],
                                     g.ids[it.row()],
                                     it.value());
      os.write (line, len);
    }
    if (!any && include_isolated) {
      const int len = std::snprintf (
          line, sizeof (line), "%" PRIu64 "\t%" PRIu64 "\t1\n", g.ids[c], g.ids[c]);
      os.write (line, len);
    }
  }
  os.flush();
  return static_cast<bool> (os);
}

bool
CooccurrenceAccumulator::writeAbc (const std::string& path,
                                   std::string* error,
                                   bool include_isolated) const
{
  std::ofstream os (path, std::ios::binary | std::ios::trunc);
  if (!os)
    return fail (
        error, "writeAbc", "cannot open '" + path + "' for writing: " + errnoText());
  if (!writeAbc (os, include_isolated))
    return fail (error, "writeAbc", "writing '" + path + "' failed");
  return true;
}

// ================================================================ state
void
CooccurrenceAccumulator::clear()
{
  CooccurrenceAccumulator empty;
  swapState (empty);
}

void
CooccurrenceAccumulator::swapState (CooccurrenceAccumulator& other) noexcept
{
  index_.swap (other.index_);
  ids_.swap (other.ids_);
  observations_.swap (other.observations_);
  tables_.swap (other.tables_);
  std::swap (num_pairs_, other.num_pairs_);
  std::swap (num_keyframes_, other.num_keyframes_);
  user_blob_.swap (other.user_blob_);
}

bool
CooccurrenceAccumulator::sameState (const CooccurrenceAccumulator& other) const
{
  if (num_keyframes_ != other.num_keyframes_ || ids_.size() != other.ids_.size() ||
      num_pairs_ != other.num_pairs_ || user_blob_ != other.user_blob_)
    return false;
  std::vector<std::uint32_t> to_other (ids_.size());
  for (std::uint32_t k = 0; k < ids_.size(); ++k) {
    const std::uint32_t o = other.denseIndex (ids_[k]);
    if (o == EMPTY_SLOT || other.observations_[o] != observations_[k])
      return false;
    to_other[k] = o;
  }
  for (std::uint32_t a = 0; a < tables_.size(); ++a)
    for (const Slot& s : tables_[a].slots) {
      if (s.neighbour == EMPTY_SLOT)
        continue;
      const Slot* t = other.findPair (to_other[a], to_other[s.neighbour]);
      if (!t || t->co_observations != s.co_observations ||
          t->co_occurrences != s.co_occurrences)
        return false;
    }
  return true;
}

// ================================================================ checkpoint
bool
CooccurrenceAccumulator::save (const std::string& path, std::string* error) const
{
  const std::string tmp = path + ".tmp";
  const std::string where = "cannot save checkpoint '" + path + "': ";
  FdCloser file;
  file.fd = ::open (tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (file.fd < 0)
    return fail (error, "save", where + "cannot create '" + tmp + "': " + errnoText());

  const std::uint64_t F = ids_.size();
  const std::uint64_t payload =
      8 + 8 + 8 + 12 * F + 4 * F + 12 * num_pairs_ + 8 + user_blob_.size();
  FileWriter w (file.fd);
  w.bytes (reinterpret_cast<const std::uint8_t*> (CHECKPOINT_MAGIC), 8);
  w.u32 (CHECKPOINT_VERSION);
  w.u32 (0); // flags
  w.u64 (payload);
  w.u64 (num_keyframes_);
  w.u64 (F);
  w.u64 (num_pairs_);
  for (std::size_t k = 0; k < F; ++k) {
    w.u64 (ids_[k]);
    w.u32 (observations_[k]);
  }
  std::vector<Slot> used;
  for (const NeighbourTable& t : tables_) {
    used.clear();
    for (const Slot& s : t.slots)
      if (s.neighbour != EMPTY_SLOT)
        used.push_back (s);
    std::sort (used.begin(), used.end(), [] (const Slot& a, const Slot& b) {
      return a.neighbour < b.neighbour;
    });
    w.u32 (static_cast<std::uint32_t> (used.size()));
    for (const Slot& s : used) {
      w.u32 (s.neighbour);
      w.u32 (s.co_observations);
      w.u32 (s.co_occurrences);
    }
  }
  w.u64 (user_blob_.size());
  w.bytes (user_blob_.data(), user_blob_.size());
  w.trailer();

  std::string message;
  if (!w.ok())
    message = "writing '" + tmp + "': " + w.error();
  else if (::fsync (file.fd) != 0)
    message = "fsync of '" + tmp + "' failed: " + errnoText();
  if (message.empty()) {
    const int fd = file.fd;
    file.fd = -1;
    if (::close (fd) != 0)
      message = "closing '" + tmp + "' failed: " + errnoText();
  }
  if (message.empty() && std::rename (tmp.c_str(), path.c_str()) != 0)
    message = "renaming '" + tmp + "' to '" + path + "' failed: " + errnoText();
  if (!message.empty()) {
    if (file.fd >= 0) {
      ::close (file.fd);
      file.fd = -1;
    }
    ::unlink (tmp.c_str());
    return fail (error, "save", where + message);
  }

  // make the rename itself durable
  const std::string dir = parentDirectory (path);
  FdCloser d;
  d.fd = ::open (dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (d.fd < 0 || ::fsync (d.fd) != 0)
    return fail (error,
                 "save",
                 where + "the file was written but fsync of directory '" + dir +
                     "' failed: " + errnoText());
  return true;
}

bool
CooccurrenceAccumulator::load (const std::string& path, std::string* error)
{
  const std::string where = "cannot load checkpoint '" + path + "': ";
  FdCloser file;
  file.fd = ::open (path.c_str(), O_RDONLY | O_CLOEXEC);
  if (file.fd < 0)
    return fail (error, "load", where + "cannot open: " + errnoText());
  struct stat st;
  if (::fstat (file.fd, &st) != 0)
    return fail (error, "load", where + "fstat failed: " + errnoText());
  if (!S_ISREG (st.st_mode))
    return fail (error, "load", where + "not a regular file");
  const std::uint64_t file_size = static_cast<std::uint64_t> (st.st_size);

  // header: magic, version, flags, payload size (checked before any trust)
  FileReader r (file.fd);
  std::uint8_t header[HEADER_SIZE];
  const std::size_t head =
      static_cast<std::size_t> (std::min<std::uint64_t> (file_size, HEADER_SIZE));
  if (!r.bytes (header, head))
    return fail (error, "load", where + r.error());
  if (std::memcmp (header, CHECKPOINT_MAGIC, std::min<std::size_t> (head, 8)) != 0)
    return fail (error, "load", where + "not a co-occurrence checkpoint (bad magic)");
  if (head < HEADER_SIZE)
    return fail (error,
                 "load",
                 where + "file is truncated (" + std::to_string (file_size) +
                     " bytes, shorter than the " + std::to_string (HEADER_SIZE) +
                     "-byte header)");
  const std::uint32_t version = detail::loadLE<std::uint32_t> (header + 8);
  if (version != CHECKPOINT_VERSION)
    return fail (error,
                 "load",
                 where + "unsupported format version " + std::to_string (version) +
                     " (this build reads version " +
                     std::to_string (CHECKPOINT_VERSION) + ")");
  const std::uint32_t flags = detail::loadLE<std::uint32_t> (header + 12);
  if (flags != 0)
    return fail (error,
                 "load",
                 where + "unknown flags " + std::to_string (flags) +
                     " (corrupted or written by a newer version)");
  const std::uint64_t payload = detail::loadLE<std::uint64_t> (header + 16);
  if (payload > file_size || file_size - payload != HEADER_SIZE + TRAILER_SIZE) {
    const bool short_file =
        payload > file_size || file_size < payload + HEADER_SIZE + TRAILER_SIZE;
    return fail (error,
                 "load",
                 where + (short_file ? "file is truncated (" : "file size mismatch (") +
                     std::to_string (file_size) + " bytes, the header announces " +
                     (payload > file_size
                          ? std::string ("more")
                          : std::to_string (payload + HEADER_SIZE + TRAILER_SIZE)) +
                     ")");
  }
  r.setCrcLimit (HEADER_SIZE + payload);

  // payload, parsed and validated into a temporary while the CRC runs
  CooccurrenceAccumulator tmp;
  std::string problem; // structural problem found while parsing
  const auto parse = [&] () -> bool {
    std::uint64_t F = 0, N = 0;
    if (!r.u64 (tmp.num_keyframes_) || !r.u64 (F) || !r.u64 (N))
      return false;
    const std::uint64_t fixed = 8 + 8 + 8 + 8;
    if (F >= EMPTY_SLOT || F > payload / 16 || N > payload / 12 ||
        fixed + 16 * F + 12 * N > payload) {
      problem = "feature/pair counts do not fit the payload";
      return false;
    }
    const std::uint64_t blob_expected = payload - (fixed + 16 * F + 12 * N);
    tmp.ids_.resize (F);
    tmp.observations_.resize (F);
    tmp.tables_.resize (F);
    tmp.index_.reserve (F);
    for (std::uint64_t k = 0; k < F; ++k) {
      std::uint64_t id;
      std::uint32_t obs;
      if (!r.u64 (id) || !r.u32 (obs))
        return false;
      if (id == INVALID_FEATURE_ID)
        problem = "invalid feature id";
      else if (obs == 0 || obs > tmp.num_keyframes_)
        problem = "observation count out of range";
      else if (!tmp.index_.emplace (id, static_cast<std::uint32_t> (k)).second)
        problem = "duplicate feature id";
      if (!problem.empty())
        return false;
      tmp.ids_[k] = id;
      tmp.observations_[k] = obs;
    }
    std::uint64_t pairs = 0;
    for (std::uint64_t a = 0; a < F; ++a) {
      std::uint32_t degree;
      if (!r.u32 (degree))
        return false;
      if (degree > F - 1 - a || pairs + degree > N) {
        problem = "neighbour count out of range";
        return false;
      }
      pairs += degree;
      NeighbourTable& table = tmp.tables_[a];
      table.reserve (degree);
      std::uint64_t previous = a;
      for (std::uint32_t e = 0; e < degree; ++e) {
        std::uint32_t b, co_obs, co_occ;
        if (!r.u32 (b) || !r.u32 (co_obs) || !r.u32 (co_occ))
          return false;
        if (b <= previous || b >= F)
          problem = "neighbour index out of order";
        else if (co_obs == 0 || co_occ > co_obs ||
                 co_obs > std::min (tmp.observations_[a], tmp.observations_[b]))
          problem = "pair counts out of range";
        if (!problem.empty())
          return false;
        previous = b;
        bool inserted = false;
        Slot& s = table.findOrInsert (b, inserted);
        s.co_observations = co_obs;
        s.co_occurrences = co_occ;
        if (co_occ != 0)
          table.edges.push_back (b);
      }
    }
    if (pairs != N) {
      problem = "pair count mismatch";
      return false;
    }
    tmp.num_pairs_ = N;
    std::uint64_t blob = 0;
    if (!r.u64 (blob))
      return false;
    if (blob != blob_expected) {
      problem = "user blob size mismatch";
      return false;
    }
    tmp.user_blob_.resize (blob);
    return blob == 0 || r.bytes (tmp.user_blob_.data(), blob);
  };
  const bool parsed = parse();
  if (!parsed && problem.empty())
    return fail (error, "load", where + r.error());

  // the checksum decides first: a corrupted file is reported as such even
  // when the corruption also broke the structure
  std::uint32_t crc = 0, stored = 0;
  if (!r.finishCrc (crc) || !r.u32 (stored))
    return fail (error, "load", where + r.error());
  if (crc != stored)
    return fail (error, "load", where + "checksum mismatch (file is corrupted)");
  if (!parsed)
    return fail (error, "load", where + "inconsistent content (" + problem + ")");

  swapState (tmp);
  return true;
}

} // namespace live_cluster
} // namespace pcl
