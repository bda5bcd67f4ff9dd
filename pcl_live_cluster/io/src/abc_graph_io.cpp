/*
 * pcl_live_cluster - abc graph and cluster file I/O, see abc_graph_io.h.
 */
#include <pcl_live_cluster/io/abc_graph_io.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string_view>
#include <system_error>

namespace pcl {
namespace live_cluster {
namespace {
bool
isBlank (char c)
{
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

bool
slurp (const std::string& path, std::string& text, std::string& error)
{
  std::ifstream in (path, std::ios::binary);
  if (!in) {
    error = path + ": cannot open file";
    return false;
  }
  in.seekg (0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) {
    error = path + ": cannot read file";
    return false;
  }
  text.resize (static_cast<std::size_t> (size));
  in.seekg (0, std::ios::beg);
  if (size > 0 && !in.read (&text[0], size)) {
    error = path + ": cannot read file";
    return false;
  }
  return true;
}

/** Label -> node index, open addressing: graphs have up to millions of
 * labels and two look-ups per line, where std::unordered_map's node chasing
 * dominated the parse time.
 */
class LabelIndex {
public:
  explicit LabelIndex (std::vector<std::string>& labels) : labels_ (labels)
  {
    rebuild (1024);
  }

  void
  prefetch (std::uint64_t h) const
  {
    __builtin_prefetch (&slots_[h & mask_]);
  }

  int
  findOrInsert (std::string_view label, std::uint64_t h)
  {
    const std::uint8_t tag = inlineTag (label);
    std::size_t i = h & mask_;
    while (true) {
      const Slot& slot = slots_[i];
      if (slot.id == 0)
        break;
      // Labels of up to kInline bytes are compared inside the slot, which
      // saves a cache miss on the label itself.
      if (slot.len == tag &&
          (tag != kLong ? std::memcmp (slot.key, label.data(), tag) == 0
                        : labels_[slot.id - 1] == label))
        return static_cast<int> (slot.id - 1);
      i = (i + 1) & mask_;
    }
    const int id = static_cast<int> (labels_.size());
    labels_.emplace_back (label);
    place (i, label, static_cast<std::uint32_t> (id + 1));
    if (2 * labels_.size() > slots_.size())
      rebuild (2 * slots_.size());
    return id;
  }

  static std::uint64_t
  hash (std::string_view s)
  {
    // FNV-1a with a final mix.
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s)
      h = (h ^ c) * 1099511628211ull;
    return h ^ (h >> 29);
  }

private:
  static constexpr std::size_t kInline = 11;
  static constexpr std::uint8_t kLong = 255;
  struct Slot {
    std::uint32_t id; // node index + 1; 0 = empty
    std::uint8_t len; // label length if <= kInline, else kLong
    char key[kInline];
  };

  static std::uint8_t
  inlineTag (std::string_view s)
  {
    return s.size() <= kInline ? static_cast<std::uint8_t> (s.size()) : kLong;
  }

  void
  place (std::size_t i, std::string_view label, std::uint32_t id)
  {
    Slot& slot = slots_[i];
    slot.id = id;
    slot.len = inlineTag (label);
    if (slot.len != kLong)
      std::memcpy (slot.key, label.data(), label.size());
  }

  void
  rebuild (std::size_t size)
  {
    slots_.assign (size, Slot{});
    mask_ = size - 1;
    for (std::size_t id = 0; id < labels_.size(); ++id) {
      std::size_t i = hash (labels_[id]) & mask_;
      while (slots_[i].id != 0)
        i = (i + 1) & mask_;
      place (i, labels_[id], static_cast<std::uint32_t> (id + 1));
    }
  }

  std::vector<std::string>& labels_;
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

std::string
shorten (std::string_view s)
{
  if (s.size() > 40)
    return std::string (s.substr (0, 37)) + "...";
  return std::string (s);
}
} // namespace

namespace {
bool
parseAbc (const char* data,
          std::size_t len,
          const std::string& name,
          AbcGraph& graph,
          std::string& error)
{
  const std::string_view text (data, len);
  graph = AbcGraph();
  error.clear();
  LabelIndex index (graph.labels);
  struct Edge {
    int a, b;
    double w;
  };
  std::vector<Edge> edges;
  // One edge per line at most: reserving avoids regrowing a large array. An
  // edge line takes at least 6 bytes ("a b 1\n"): a file of empty lines must
  // not reserve 16 bytes per byte.
  edges.reserve (std::min (
      static_cast<std::size_t> (std::count (data, data + len, '\n')) + 1, len / 6 + 1));
  std::size_t line_no = 0;
  std::size_t pos = 0;
  // The label look-ups of a line are done one line late, after prefetching
  // their hash slots: the table outgrows the caches on large graphs.
  struct Pending {
    std::string_view a, b;
    std::uint64_t ha = 0, hb = 0;
    double w = 0.0;
    bool valid = false;
  } pending;
  auto flush = [&] () {
    if (!pending.valid)
      return;
    const int a = index.findOrInsert (pending.a, pending.ha);
    const int b = index.findOrInsert (pending.b, pending.hb);
    if (pending.w > 0.0)
      edges.push_back ({a, b, pending.w});
    pending.valid = false;
  };
  while (pos < len) {
    ++line_no;
    std::size_t end = text.find ('\n', pos);
    if (end == std::string::npos)
      end = len;
    std::string_view fields[4];
    int count = 0;
    std::size_t p = pos;
    while (p < end) {
      while (p < end && isBlank (text[p]))
        ++p;
      if (p >= end)
        break;
      std::size_t q = p;
      while (q < end && !isBlank (text[q]))
        ++q;
      if (count < 4)
        fields[count] = std::string_view (text.data() + p, q - p);
      ++count;
      p = q;
    }
    pos = end + 1;
    if (count == 0)
      continue;
    // Built only on error: a stream per line would dominate the parse time.
    auto where = [&] () { return name + ":" + std::to_string (line_no) + ": "; };
    if (count != 3) {
      error = where() + "expected 3 fields (label label weight), found " +
              std::to_string (count);
      return false;
    }
    double w = 0.0;
    const char* first = fields[2].data();
    const char* last = first + fields[2].size();
    if (*first == '+')
      ++first;
    const auto res = std::from_chars (first, last, w);
    if (res.ec == std::errc::result_out_of_range) {
      error = where() + "weight '" + shorten (fields[2]) + "' is out of range";
      return false;
    }
    if (res.ec != std::errc() || res.ptr != last) {
      error = where() + "weight '" + shorten (fields[2]) + "' is not a number";
      return false;
    }
    if (!std::isfinite (w)) {
      error = where() + "weight '" + shorten (fields[2]) + "' is not a finite number";
      return false;
    }
    if (w < 0.0) {
      error = where() + "negative weight '" + shorten (fields[2]) +
              "' (weights must be >= 0)";
      return false;
    }
    const std::uint64_t ha = LabelIndex::hash (fields[0]),
                        hb = LabelIndex::hash (fields[1]);
    index.prefetch (ha);
    index.prefetch (hb);
    flush();
    pending = {fields[0], fields[1], ha, hb, w, true};
    ++graph.num_edge_lines;
  }
  flush();
  if (graph.num_edge_lines == 0) {
    error = name + ": no edges (empty graph file)";
    return false;
  }
  const int n = static_cast<int> (graph.labels.size());
  // Build the column-major adjacency with a counting sort; duplicates keep the
  // largest weight, as mcl does.
  std::vector<int> outer (n + 1, 0);
  for (const Edge& e : edges)
    ++outer[e.b + 1];
  for (int j = 0; j < n; ++j)
    outer[j + 1] += outer[j];
  std::vector<int> rows (edges.size());
  std::vector<double> vals (edges.size());
  {
    std::vector<int> fill (outer.begin(), outer.end() - 1);
    for (const Edge& e : edges) {
      const int at = fill[e.b]++;
      rows[at] = e.a;
      vals[at] = e.w;
    }
  }
  std::vector<Edge>().swap (edges);
  graph.adjacency.resize (n, n);
  std::size_t nnz = 0;
  std::vector<std::pair<int, double>> col;
  std::vector<int> out_outer (n + 1, 0);
  for (int j = 0; j < n; ++j) {
    col.clear();
    for (int p = outer[j]; p < outer[j + 1]; ++p)
      col.emplace_back (rows[p], vals[p]);
    std::sort (col.begin(), col.end());
    for (std::size_t t = 0; t < col.size(); ++t) {
      if (nnz > static_cast<std::size_t> (out_outer[j]) &&
          rows[nnz - 1] == col[t].first)
        vals[nnz - 1] = std::max (vals[nnz - 1], col[t].second);
      else {
        rows[nnz] = col[t].first;
        vals[nnz] = col[t].second;
        ++nnz;
      }
    }
    out_outer[j + 1] = static_cast<int> (nnz);
  }
  graph.adjacency.resizeNonZeros (static_cast<Eigen::Index> (nnz));
  std::copy (out_outer.begin(), out_outer.end(), graph.adjacency.outerIndexPtr());
  std::copy (rows.begin(), rows.begin() + nnz, graph.adjacency.innerIndexPtr());
  std::copy (vals.begin(), vals.begin() + nnz, graph.adjacency.valuePtr());
  return true;
}
} // namespace

bool
parseAbcGraph (const std::string& text,
               const std::string& name,
               AbcGraph& graph,
               std::string& error)
{
  return parseAbc (text.data(), text.size(), name, graph, error);
}

bool
readAbcGraph (const std::string& path, AbcGraph& graph, std::string& error)
{
  // Read into an uninitialised buffer: graph files reach hundreds of MB and
  // a zero-filled std::string costs a full extra pass.
  std::unique_ptr<std::FILE, int (*) (std::FILE*)> f (std::fopen (path.c_str(), "rb"),
                                                      &std::fclose);
  if (!f) {
    error = path + ": cannot open file";
    return false;
  }
  std::size_t size = 0;
  if (std::fseek (f.get(), 0, SEEK_END) == 0) {
    const long end = std::ftell (f.get());
    std::rewind (f.get());
    if (end >= 0) {
      std::unique_ptr<char[]> buffer (new char[static_cast<std::size_t> (end) + 1]);
      size = std::fread (buffer.get(), 1, static_cast<std::size_t> (end), f.get());
      if (std::ferror (f.get()) || size != static_cast<std::size_t> (end)) {
        error = path + ": cannot read file";
        return false;
      }
      return parseAbc (buffer.get(), size, path, graph, error);
    }
  }
  error = path + ": cannot read file (not a regular file?)";
  return false;
}

bool
writeAbcGraph (const std::string& path,
               const std::vector<std::string>& labels,
               const Eigen::SparseMatrix<double>& adjacency,
               std::string& error)
{
  if (adjacency.rows() != adjacency.cols() ||
      static_cast<std::size_t> (adjacency.rows()) != labels.size()) {
    error = path + ": adjacency size does not match the number of labels";
    return false;
  }
  std::unique_ptr<std::FILE, int (*) (std::FILE*)> f (std::fopen (path.c_str(), "w"),
                                                      &std::fclose);
  if (!f) {
    error = path + ": cannot open file for writing";
    return false;
  }
  // Both triangles are folded onto r < c with the maximum, which is how mcl
  // mirrors the graph anyway.
  Eigen::SparseMatrix<double> t = adjacency.transpose();
  for (int c = 0; c < adjacency.outerSize(); ++c) {
    Eigen::SparseMatrix<double>::InnerIterator it (adjacency, c), jt (t, c);
    std::vector<std::pair<int, double>> col;
    for (; it; ++it)
      if (it.row() < c && it.value() > 0.0)
        col.emplace_back (static_cast<int> (it.row()), it.value());
    for (; jt; ++jt)
      if (jt.row() < c && jt.value() > 0.0)
        col.emplace_back (static_cast<int> (jt.row()), jt.value());
    std::sort (col.begin(), col.end());
    for (std::size_t k = 0; k < col.size(); ++k) {
      if (k + 1 < col.size() && col[k + 1].first == col[k].first)
        continue; // sorted ascending: the last duplicate holds the maximum
      std::fprintf (f.get(),
                    "%s\t%s\t%.9g\n",
                    labels[col[k].first].c_str(),
                    labels[c].c_str(),
                    col[k].second);
    }
  }
  if (std::ferror (f.get())) {
    error = path + ": write error";
    return false;
  }
  return true;
}

bool
writeClusterFile (const std::string& path,
                  const std::vector<std::vector<int>>& clusters,
                  const std::vector<std::string>& labels,
                  std::string& error)
{
  std::unique_ptr<std::FILE, int (*) (std::FILE*)> f (std::fopen (path.c_str(), "w"),
                                                      &std::fclose);
  if (!f) {
    error = path + ": cannot open file for writing";
    return false;
  }
  std::string line;
  for (const auto& c : clusters) {
    line.clear();
    for (std::size_t k = 0; k < c.size(); ++k) {
      if (c[k] < 0 || static_cast<std::size_t> (c[k]) >= labels.size()) {
        error = path + ": cluster member " + std::to_string (c[k]) + " has no label";
        return false;
      }
      if (k)
        line += '\t';
      line += labels[c[k]];
    }
    line += '\n';
    std::fwrite (line.data(), 1, line.size(), f.get());
  }
  if (std::ferror (f.get())) {
    error = path + ": write error";
    return false;
  }
  return true;
}

bool
readClusterFile (const std::string& path,
                 std::vector<std::vector<std::string>>& clusters,
                 std::string& error)
{
  clusters.clear();
  std::string text;
  if (!slurp (path, text, error))
    return false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find ('\n', pos);
    if (end == std::string::npos)
      end = text.size();
    std::vector<std::string> cluster;
    std::size_t p = pos;
    while (p < end) {
      while (p < end && isBlank (text[p]))
        ++p;
      std::size_t q = p;
      while (q < end && !isBlank (text[q]))
        ++q;
      if (q > p)
        cluster.emplace_back (text, p, q - p);
      p = q;
    }
    if (!cluster.empty())
      clusters.push_back (std::move (cluster));
    pos = end + 1;
  }
  return true;
}

bool
readClusterFile (const std::string& path,
                 const std::vector<std::string>& labels,
                 std::vector<std::vector<int>>& clusters,
                 std::string& error)
{
  clusters.clear();
  std::vector<std::vector<std::string>> named;
  if (!readClusterFile (path, named, error))
    return false;
  std::unordered_map<std::string, int> index;
  index.reserve (labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i)
    index.emplace (labels[i], static_cast<int> (i));
  std::vector<char> used (labels.size(), 0);
  for (std::size_t c = 0; c < named.size(); ++c) {
    std::vector<int> ids;
    ids.reserve (named[c].size());
    for (const auto& label : named[c]) {
      auto it = index.find (label);
      if (it == index.end()) {
        error = path + ": cluster " + std::to_string (c + 1) + ": unknown label '" +
                shorten (label) + "'";
        return false;
      }
      if (used[it->second]) {
        error =
            path + ": label '" + shorten (label) + "' appears in more than one place";
        return false;
      }
      used[it->second] = 1;
      ids.push_back (it->second);
    }
    clusters.push_back (std::move (ids));
  }
  return true;
}

} // namespace live_cluster
} // namespace pcl
