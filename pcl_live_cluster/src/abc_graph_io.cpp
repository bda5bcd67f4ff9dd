/*
 * pcl_live_cluster - abc graph and cluster file I/O, see abc_graph_io.h.
 */
#include <pcl_live_cluster/abc_graph_io.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string_view>
#include <system_error>

namespace pcl
{
namespace live_cluster
{
namespace
{
bool
isBlank (char c)
{
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

bool
slurp (const std::string& path, std::string& text, std::string& error)
{
  std::ifstream in (path, std::ios::binary);
  if (!in)
  {
    error = path + ": cannot open file";
    return false;
  }
  in.seekg (0, std::ios::end);
  const std::streamoff size = in.tellg ();
  if (size < 0)
  {
    error = path + ": cannot read file";
    return false;
  }
  text.resize (static_cast<std::size_t> (size));
  in.seekg (0, std::ios::beg);
  if (size > 0 && !in.read (&text[0], size))
  {
    error = path + ": cannot read file";
    return false;
  }
  return true;
}

std::string
shorten (std::string_view s)
{
  if (s.size () > 40)
    return std::string (s.substr (0, 37)) + "...";
  return std::string (s);
}
} // namespace

bool
parseAbcGraph (const std::string& text, const std::string& name, AbcGraph& graph, std::string& error)
{
  graph = AbcGraph ();
  error.clear ();
  std::unordered_map<std::string_view, int> index;
  struct Edge
  {
    int a, b;
    double w;
  };
  std::vector<Edge> edges;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  const std::size_t len = text.size ();
  auto label_index = [&] (std::string_view label) {
    auto it = index.find (label);
    if (it != index.end ())
      return it->second;
    const int id = static_cast<int> (graph.labels.size ());
    graph.labels.emplace_back (label);
    index.emplace (label, id);
    return id;
  };
  while (pos < len)
  {
    ++line_no;
    std::size_t end = text.find ('\n', pos);
    if (end == std::string::npos)
      end = len;
    std::string_view fields[4];
    int count = 0;
    std::size_t p = pos;
    while (p < end)
    {
      while (p < end && isBlank (text[p]))
        ++p;
      if (p >= end)
        break;
      std::size_t q = p;
      while (q < end && !isBlank (text[q]))
        ++q;
      if (count < 4)
        fields[count] = std::string_view (text.data () + p, q - p);
      ++count;
      p = q;
    }
    pos = end + 1;
    if (count == 0)
      continue;
    std::ostringstream where;
    where << name << ":" << line_no << ": ";
    if (count != 3)
    {
      error = where.str () + "expected 3 fields (label label weight), found " + std::to_string (count);
      return false;
    }
    double w = 0.0;
    const char* first = fields[2].data ();
    const char* last = first + fields[2].size ();
    if (*first == '+')
      ++first;
    const auto res = std::from_chars (first, last, w);
    if (res.ec == std::errc::result_out_of_range)
    {
      error = where.str () + "weight '" + shorten (fields[2]) + "' is out of range";
      return false;
    }
    if (res.ec != std::errc () || res.ptr != last)
    {
      error = where.str () + "weight '" + shorten (fields[2]) + "' is not a number";
      return false;
    }
    if (!std::isfinite (w))
    {
      error = where.str () + "weight '" + shorten (fields[2]) + "' is not a finite number";
      return false;
    }
    if (w < 0.0)
    {
      error = where.str () + "negative weight '" + shorten (fields[2]) + "' (weights must be >= 0)";
      return false;
    }
    const int a = label_index (fields[0]);
    const int b = label_index (fields[1]);
    ++graph.num_edge_lines;
    if (w > 0.0)
      edges.push_back ({a, b, w});
  }
  if (graph.num_edge_lines == 0)
  {
    error = name + ": no edges (empty graph file)";
    return false;
  }
  const int n = static_cast<int> (graph.labels.size ());
  // Build the column-major adjacency with a counting sort; duplicates keep the
  // largest weight, as mcl does.
  std::vector<int> outer (n + 1, 0);
  for (const Edge& e : edges)
    ++outer[e.b + 1];
  for (int j = 0; j < n; ++j)
    outer[j + 1] += outer[j];
  std::vector<int> rows (edges.size ());
  std::vector<double> vals (edges.size ());
  {
    std::vector<int> fill (outer.begin (), outer.end () - 1);
    for (const Edge& e : edges)
    {
      const int at = fill[e.b]++;
      rows[at] = e.a;
      vals[at] = e.w;
    }
  }
  std::vector<Edge> ().swap (edges);
  graph.adjacency.resize (n, n);
  std::size_t nnz = 0;
  std::vector<std::pair<int, double>> col;
  std::vector<int> out_outer (n + 1, 0);
  for (int j = 0; j < n; ++j)
  {
    col.clear ();
    for (int p = outer[j]; p < outer[j + 1]; ++p)
      col.emplace_back (rows[p], vals[p]);
    std::sort (col.begin (), col.end ());
    for (std::size_t t = 0; t < col.size (); ++t)
    {
      if (nnz > static_cast<std::size_t> (out_outer[j]) && rows[nnz - 1] == col[t].first)
        vals[nnz - 1] = std::max (vals[nnz - 1], col[t].second);
      else
      {
        rows[nnz] = col[t].first;
        vals[nnz] = col[t].second;
        ++nnz;
      }
    }
    out_outer[j + 1] = static_cast<int> (nnz);
  }
  graph.adjacency.resizeNonZeros (static_cast<Eigen::Index> (nnz));
  std::copy (out_outer.begin (), out_outer.end (), graph.adjacency.outerIndexPtr ());
  std::copy (rows.begin (), rows.begin () + nnz, graph.adjacency.innerIndexPtr ());
  std::copy (vals.begin (), vals.begin () + nnz, graph.adjacency.valuePtr ());
  return true;
}

bool
readAbcGraph (const std::string& path, AbcGraph& graph, std::string& error)
{
  std::string text;
  if (!slurp (path, text, error))
    return false;
  return parseAbcGraph (text, path, graph, error);
}

bool
writeAbcGraph (const std::string& path, const std::vector<std::string>& labels,
               const Eigen::SparseMatrix<double>& adjacency, std::string& error)
{
  if (adjacency.rows () != adjacency.cols () || static_cast<std::size_t> (adjacency.rows ()) != labels.size ())
  {
    error = path + ": adjacency size does not match the number of labels";
    return false;
  }
  std::unique_ptr<std::FILE, int (*) (std::FILE*)> f (std::fopen (path.c_str (), "w"), &std::fclose);
  if (!f)
  {
    error = path + ": cannot open file for writing";
    return false;
  }
  // Both triangles are folded onto r < c with the maximum, which is how mcl
  // mirrors the graph anyway.
  Eigen::SparseMatrix<double> t = adjacency.transpose ();
  for (int c = 0; c < adjacency.outerSize (); ++c)
  {
    Eigen::SparseMatrix<double>::InnerIterator it (adjacency, c), jt (t, c);
    std::vector<std::pair<int, double>> col;
    for (; it; ++it)
      if (it.row () < c && it.value () > 0.0)
        col.emplace_back (static_cast<int> (it.row ()), it.value ());
    for (; jt; ++jt)
      if (jt.row () < c && jt.value () > 0.0)
        col.emplace_back (static_cast<int> (jt.row ()), jt.value ());
    std::sort (col.begin (), col.end ());
    for (std::size_t k = 0; k < col.size (); ++k)
    {
      if (k + 1 < col.size () && col[k + 1].first == col[k].first)
        continue;  // sorted ascending: the last duplicate holds the maximum
      std::fprintf (f.get (), "%s\t%s\t%.9g\n", labels[col[k].first].c_str (), labels[c].c_str (),
                    col[k].second);
    }
  }
  if (std::ferror (f.get ()))
  {
    error = path + ": write error";
    return false;
  }
  return true;
}

bool
writeClusterFile (const std::string& path, const std::vector<std::vector<int>>& clusters,
                  const std::vector<std::string>& labels, std::string& error)
{
  std::unique_ptr<std::FILE, int (*) (std::FILE*)> f (std::fopen (path.c_str (), "w"), &std::fclose);
  if (!f)
  {
    error = path + ": cannot open file for writing";
    return false;
  }
  std::string line;
  for (const auto& c : clusters)
  {
    line.clear ();
    for (std::size_t k = 0; k < c.size (); ++k)
    {
      if (c[k] < 0 || static_cast<std::size_t> (c[k]) >= labels.size ())
      {
        error = path + ": cluster member " + std::to_string (c[k]) + " has no label";
        return false;
      }
      if (k)
        line += '\t';
      line += labels[c[k]];
    }
    line += '\n';
    std::fwrite (line.data (), 1, line.size (), f.get ());
  }
  if (std::ferror (f.get ()))
  {
    error = path + ": write error";
    return false;
  }
  return true;
}

bool
readClusterFile (const std::string& path, std::vector<std::vector<std::string>>& clusters, std::string& error)
{
  clusters.clear ();
  std::string text;
  if (!slurp (path, text, error))
    return false;
  std::size_t pos = 0;
  while (pos < text.size ())
  {
    std::size_t end = text.find ('\n', pos);
    if (end == std::string::npos)
      end = text.size ();
    std::vector<std::string> cluster;
    std::size_t p = pos;
    while (p < end)
    {
      while (p < end && isBlank (text[p]))
        ++p;
      std::size_t q = p;
      while (q < end && !isBlank (text[q]))
        ++q;
      if (q > p)
        cluster.emplace_back (text, p, q - p);
      p = q;
    }
    if (!cluster.empty ())
      clusters.push_back (std::move (cluster));
    pos = end + 1;
  }
  return true;
}

bool
readClusterFile (const std::string& path, const std::vector<std::string>& labels,
                 std::vector<std::vector<int>>& clusters, std::string& error)
{
  clusters.clear ();
  std::vector<std::vector<std::string>> named;
  if (!readClusterFile (path, named, error))
    return false;
  std::unordered_map<std::string, int> index;
  index.reserve (labels.size ());
  for (std::size_t i = 0; i < labels.size (); ++i)
    index.emplace (labels[i], static_cast<int> (i));
  std::vector<char> used (labels.size (), 0);
  for (std::size_t c = 0; c < named.size (); ++c)
  {
    std::vector<int> ids;
    ids.reserve (named[c].size ());
    for (const auto& label : named[c])
    {
      auto it = index.find (label);
      if (it == index.end ())
      {
        error = path + ": cluster " + std::to_string (c + 1) + ": unknown label '" + shorten (label) + "'";
        return false;
      }
      if (used[it->second])
      {
        error = path + ": label '" + shorten (label) + "' appears in more than one place";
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
