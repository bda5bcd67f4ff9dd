/*
 * Tests of pcl::live_cluster::MarkovClustering and the abc graph I/O, checked
 * against the reference program mcl (Debian mcl 22-282), the oracle of
 * docs/design.md section 4.
 */
#include <gtest/gtest.h>

#include "test_support.h"
#include <pcl_live_cluster/io/abc_graph_io.h>
#include <pcl_live_cluster/sequence/markov_clustering.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace fs = std::filesystem;
using pcl::live_cluster::AbcGraph;
using pcl::live_cluster::MarkovClustering;
using pcl::live_cluster::MarkovClusteringParameters;

namespace {
const char* const kMcl = "/usr/bin/mcl";

using Edge = std::tuple<int, int, double>;
using Partition = std::set<std::set<std::string>>;

struct TestGraph {
  std::string name;
  int num_nodes = 0;
  std::vector<Edge> edges;      // written in this order
  std::vector<int> extra_nodes; // nodes written only as "x x 1" self-loops
};

fs::path
tempDir ()
{
  static const fs::path dir = [] {
    fs::path d =
        fs::temp_directory_path() / ("plc_test_mcl_" + std::to_string (::getpid()));
    fs::create_directories (d);
    return d;
  }();
  return dir;
}

std::string
label (int i)
{
  return "f" + std::to_string (i);
}

std::string
writeGraph (const TestGraph& g)
{
  const fs::path path = tempDir() / (g.name + ".abc");
  std::FILE* f = std::fopen (path.c_str(), "w");
  EXPECT_NE (f, nullptr);
  for (const auto& [a, b, w] : g.edges)
    std::fprintf (f, "%s %s %.6g\n", label (a).c_str(), label (b).c_str(), w);
  for (int x : g.extra_nodes)
    std::fprintf (f, "%s\t%s\t1\n", label (x).c_str(), label (x).c_str());
  std::fclose (f);
  return path.string();
}

int
exitCode (int status)
{
  if (status == -1)
    return -1;
  return WIFEXITED (status) ? WEXITSTATUS (status)
                            : 128 + (WIFSIGNALED (status) ? WTERMSIG (status) : 0);
}

bool
haveMcl ()
{
  return ::access (kMcl, X_OK) == 0;
}

bool
onCi ()
{
  const char* ci = std::getenv ("CI");
  return ci && std::string (ci) == "true";
}

#define REQUIRE_MCL()                                                                  \
  do {                                                                                 \
    if (!haveMcl()) {                                                                  \
      if (onCi())                                                                      \
        FAIL() << kMcl << " (Debian package mcl) is required on CI";                   \
      GTEST_SKIP() << kMcl                                                             \
                   << " not found: install the Debian package mcl (the oracle)";       \
    }                                                                                  \
  }                                                                                    \
  while (0)

Partition
toPartition (const std::vector<std::vector<std::string>>& clusters)
{
  Partition p;
  for (const auto& c : clusters)
    p.insert (std::set<std::string> (c.begin(), c.end()));
  return p;
}

Partition
toPartition (const std::vector<std::vector<int>>& clusters,
             const std::vector<std::string>& labels)
{
  Partition p;
  for (const auto& c : clusters) {
    std::set<std::string> s;
    for (int i : c)
      s.insert (labels[i]);
    p.insert (s);
  }
  return p;
}

/** Runs mcl on the file and returns its partition; iterations from its log. */
bool
runReference (const std::string& abc, Partition& partition, int& iterations)
{
  const std::string out = abc + ".mcl.out", log = abc + ".mcl.log";
  const std::string cmd = std::string (kMcl) + " '" + abc + "' --abc -I 2 -te 1 -o '" +
                          out + "' > '" + log + "' 2>&1";
  if (exitCode (std::system (cmd.c_str())) != 0)
    return false;
  std::vector<std::vector<std::string>> clusters;
  std::string error;
  if (!pcl::live_cluster::readClusterFile (out, clusters, error))
    return false;
  partition = toPartition (clusters);
  // Iteration lines of the log start with the iteration number.
  std::ifstream in (log);
  std::string line;
  iterations = 0;
  while (std::getline (in, line)) {
    std::istringstream ls (line);
    int it;
    std::string dots;
    if (ls >> it >> dots && dots.find ('.') != std::string::npos &&
        it == iterations + 1)
      iterations = it;
  }
  return true;
}

std::string
appPath ()
{
  const char* dir = std::getenv ("PLC_APP_DIR");
  const std::string d = dir ? dir : std::string (PLC_BINARY_DIR) + "/apps";
  return d + "/pcl_live_cluster_mcl";
}

/** Clusters the file with the library; optional thread count. */
Partition
runLibrary (const std::string& abc, int threads, int* iterations = nullptr)
{
  AbcGraph g;
  std::string error;
  EXPECT_TRUE (pcl::live_cluster::readAbcGraph (abc, g, error)) << error;
  MarkovClustering mcl;
  MarkovClusteringParameters p;
  p.num_threads = threads;
  mcl.setParameters (p);
  std::vector<std::vector<int>> clusters;
  EXPECT_TRUE (mcl.cluster (g.adjacency, clusters)); // PCL_ERROR says why
  if (iterations)
    *iterations = mcl.getIterations();
  // Every node exactly once.
  std::vector<int> seen (g.labels.size(), 0);
  for (const auto& c : clusters)
    for (int i : c)
      ++seen[i];
  EXPECT_TRUE (std::all_of (seen.begin(), seen.end(), [] (int s) { return s == 1; }));
  return toPartition (clusters, g.labels);
}

// ------------------------------------------------------------ generators
/** Random weighted graph with about n * degree / 2 edges, weights in (0, 1]. */
TestGraph
randomGraph (const std::string& name, int n, double degree, unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_int_distribution<int> node (0, n - 1);
  std::uniform_real_distribution<double> weight (0.001, 1.0);
  TestGraph g;
  g.name = name;
  g.num_nodes = n;
  const long m = static_cast<long> (n * degree / 2);
  for (long e = 0; e < m; ++e) {
    const int a = node (rng), b = node (rng);
    if (a != b)
      g.edges.emplace_back (a, b, weight (rng));
  }
  return g;
}

/** Co-occurrence-like graph: groups of features with high probabilities
 * inside and low-probability noise edges across, weights in (0, 1].
 */
TestGraph
cooccurrenceGraph (const std::string& name,
                   int n,
                   int min_group,
                   int max_group,
                   double inner_p,
                   double cross_per_node,
                   unsigned seed)
{
  std::mt19937 rng (seed);
  TestGraph g;
  g.name = name;
  g.num_nodes = n;
  std::vector<int> group (n);
  std::vector<std::pair<int, int>> groups;
  std::uniform_int_distribution<int> size (min_group, max_group);
  for (int start = 0; start < n;) {
    const int s = std::min (n - start, size (rng));
    groups.emplace_back (start, start + s);
    for (int i = start; i < start + s; ++i)
      group[i] = static_cast<int> (groups.size()) - 1;
    start += s;
  }
  std::uniform_real_distribution<double> u (0.0, 1.0);
  for (const auto& [b, e] : groups)
    for (int i = b; i < e; ++i)
      for (int j = i + 1; j < e; ++j)
        if (u (rng) < inner_p)
          g.edges.emplace_back (i, j, 0.5 + 0.5 * u (rng));
  std::uniform_int_distribution<int> node (0, n - 1);
  const long cross = static_cast<long> (n * cross_per_node);
  for (long k = 0; k < cross; ++k) {
    const int a = node (rng), b = node (rng);
    if (group[a] != group[b])
      g.edges.emplace_back (a, b, 0.02 + 0.3 * u (rng) * u (rng));
  }
  // Features are not observed in group order: shuffle the lines.
  std::shuffle (g.edges.begin(), g.edges.end(), rng);
  return g;
}

/** Hub graph: leaves in weighted triangles plus hubs joined to every leaf
 * with weak random weights. A hub's expanded column holds more than S = 1100
 * entries above the pruning cutoff (so selection, then recovery, run) or,
 * with more leaves, many entries just below it (recovery after pruning);
 * the leaves stay cheap.
 */
TestGraph
hubGraph (const std::string& name, int leaves, int hubs, unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_real_distribution<double> strong (0.5, 1.0), weak (0.01, 0.1);
  TestGraph g;
  g.name = name;
  g.num_nodes = leaves + hubs;
  for (int t = 0; t + 2 < leaves; t += 3) {
    g.edges.emplace_back (t, t + 1, strong (rng));
    g.edges.emplace_back (t + 1, t + 2, strong (rng));
    g.edges.emplace_back (t, t + 2, strong (rng));
  }
  for (int h = 0; h < hubs; ++h)
    for (int l = 0; l < leaves; ++l)
      g.edges.emplace_back (leaves + h, l, weak (rng));
  std::shuffle (g.edges.begin(), g.edges.end(), rng);
  return g;
}

/** Ring of n nodes, each joined to its k nearest on each side, weight 1. */
TestGraph
ringGraph (const std::string& name, int n, int k)
{
  TestGraph g;
  g.name = name;
  g.num_nodes = n;
  for (int i = 0; i < n; ++i)
    for (int d = 1; d <= k; ++d)
      g.edges.emplace_back (i, (i + d) % n, 1.0);
  return g;
}

void
expectSameAsReference (const TestGraph& g,
                       bool check_app = true,
                       int* our_iterations = nullptr,
                       int* ref_iterations = nullptr)
{
  const std::string abc = writeGraph (g);
  Partition ref;
  int ref_it = 0;
  ASSERT_TRUE (runReference (abc, ref, ref_it)) << "mcl failed on " << abc;
  int it = 0;
  const Partition lib = runLibrary (abc, 1, &it);
  EXPECT_EQ (lib.size(), ref.size()) << g.name;
  EXPECT_TRUE (lib == ref) << g.name << ": library partition differs from mcl ("
                           << lib.size() << " vs " << ref.size() << " clusters)";
  EXPECT_EQ (it, ref_it) << g.name << ": iteration count";
  if (our_iterations)
    *our_iterations = it;
  if (ref_iterations)
    *ref_iterations = ref_it;
  if (check_app) {
    const std::string out = abc + ".app.out";
    const std::string cmd =
        "'" + appPath() + "' '" + abc + "' -o '" + out + "' -I 2 -q";
    ASSERT_EQ (exitCode (std::system (cmd.c_str())), 0) << cmd;
    std::vector<std::vector<std::string>> clusters;
    std::string error;
    ASSERT_TRUE (pcl::live_cluster::readClusterFile (out, clusters, error)) << error;
    EXPECT_TRUE (toPartition (clusters) == ref)
        << g.name << ": app partition differs from mcl";
  }
}

Eigen::SparseMatrix<double>
fromEdges (int n, const std::vector<Edge>& edges)
{
  std::vector<Eigen::Triplet<double>> t;
  for (const auto& [a, b, w] : edges)
    t.emplace_back (a, b, w);
  Eigen::SparseMatrix<double> m (n, n);
  m.setFromTriplets (t.begin(), t.end());
  return m;
}
} // namespace

// ------------------------------------------------------------ hand-worked graphs
TEST (MarkovClustering, TwoTrianglesJoinedByWeakEdge)
{
  const auto a = fromEdges (
      6,
      {{0, 1, 1}, {1, 2, 1}, {0, 2, 1}, {3, 4, 1}, {4, 5, 1}, {3, 5, 1}, {2, 3, 0.1}});
  MarkovClustering mcl;
  std::vector<std::vector<int>> clusters;
  ASSERT_TRUE (mcl.cluster (a, clusters));
  ASSERT_EQ (clusters.size(), 2u);
  EXPECT_EQ (clusters[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ (clusters[1], (std::vector<int>{3, 4, 5}));
  EXPECT_GT (mcl.getIterations(), 1);
}

TEST (MarkovClustering, IsolatedNodesAreSingletons)
{
  // Nodes 3 and 4 have no edge at all, node 5 only a self-loop.
  const auto a = fromEdges (6, {{0, 1, 1}, {1, 2, 1}, {0, 2, 1}, {5, 5, 3.0}});
  MarkovClustering mcl;
  std::vector<std::vector<int>> clusters;
  ASSERT_TRUE (mcl.cluster (a, clusters));
  ASSERT_EQ (clusters.size(), 4u);
  EXPECT_EQ (clusters[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ (clusters[1], (std::vector<int>{3}));
  EXPECT_EQ (clusters[2], (std::vector<int>{4}));
  EXPECT_EQ (clusters[3], (std::vector<int>{5}));
}

TEST (MarkovClustering, EmptyGraph)
{
  MarkovClustering mcl;
  std::vector<std::vector<int>> clusters{{1}};
  ASSERT_TRUE (mcl.cluster (Eigen::SparseMatrix<double> (0, 0), clusters));
  EXPECT_TRUE (clusters.empty());
}

TEST (MarkovClustering, SelfLoopsOnly)
{
  const auto a = fromEdges (3, {{0, 0, 1}, {1, 1, 0.5}, {2, 2, 2}});
  MarkovClustering mcl;
  std::vector<std::vector<int>> clusters;
  ASSERT_TRUE (mcl.cluster (a, clusters));
  EXPECT_EQ (clusters, (std::vector<std::vector<int>>{{0}, {1}, {2}}));
}

TEST (MarkovClustering, AsymmetricInputIsMirroredWithMax)
{
  // Only one direction given, and a duplicate in the other with a smaller weight.
  const auto one = fromEdges (
      6,
      {{0, 1, 1}, {1, 2, 1}, {2, 0, 1}, {3, 4, 1}, {4, 5, 1}, {5, 3, 1}, {3, 2, 0.1}});
  const auto both = fromEdges (6,
                               {{0, 1, 1},
                                {1, 0, 0.2},
                                {1, 2, 1},
                                {2, 1, 1},
                                {2, 0, 1},
                                {0, 2, 1},
                                {3, 4, 1},
                                {4, 3, 1},
                                {4, 5, 1},
                                {5, 4, 1},
                                {5, 3, 1},
                                {3, 5, 1},
                                {3, 2, 0.1},
                                {2, 3, 0.1}});
  MarkovClustering mcl;
  std::vector<std::vector<int>> c1, c2;
  ASSERT_TRUE (mcl.cluster (one, c1));
  const int it1 = mcl.getIterations();
  ASSERT_TRUE (mcl.cluster (both, c2));
  EXPECT_EQ (c1, c2);
  EXPECT_EQ (it1, mcl.getIterations());
}

TEST (MarkovClustering, WeightsBeyondSinglePrecisionGiveTheUnscaledPartition)
{
  // Iterands are floats: 1e60 would be infinite and 1e-50 zero. A common
  // factor does not change MCL's result, so the scaled graphs must give the
  // partition of the graph in the usual range (the fuzzer found the first
  // overflowing the accumulator with NaNs).
  const std::vector<Edge> edges{{0, 1, 1},
                                {1, 2, 0.7},
                                {0, 2, 0.9},
                                {3, 4, 1},
                                {4, 5, 0.8},
                                {3, 5, 1},
                                {2, 3, 0.1},
                                {5, 6, 0.05}};
  auto scaled = [&edges] (double f) {
    std::vector<Edge> e = edges;
    for (auto& [a, b, w] : e)
      w *= f;
    return fromEdges (7, e);
  };
  MarkovClustering mcl;
  std::vector<std::vector<int>> expected, clusters;
  ASSERT_TRUE (mcl.cluster (fromEdges (7, edges), expected));
  ASSERT_GE (expected.size(), 2u);
  for (const double f : {1e60, 1e300, 1e-50, 1e-300}) {
    ASSERT_TRUE (mcl.cluster (scaled (f), clusters)) << f;
    EXPECT_EQ (clusters, expected) << "weights times " << f;
  }
  // In the usual range the weights are used exactly as given (as mcl).
  auto same = fromEdges (7, edges);
  EXPECT_EQ (pcl::live_cluster::fitWeightsToSinglePrecision (same), 0);
  EXPECT_EQ ((same - fromEdges (7, edges)).norm(), 0.0);
  auto big = scaled (1e60);
  const int shift = pcl::live_cluster::fitWeightsToSinglePrecision (big);
  EXPECT_LT (shift, 0);
  EXPECT_EQ (big.coeff (0, 1), std::ldexp (1e60, shift));
  EXPECT_GE (big.coeff (0, 1), 1.0);
  EXPECT_LT (big.coeff (0, 1), 2.0);
}

TEST (MarkovClustering, InvalidInput)
{
  MarkovClustering mcl;
  std::vector<std::vector<int>> clusters;
  testing::internal::CaptureStderr();
  EXPECT_FALSE (mcl.cluster (Eigen::SparseMatrix<double> (3, 4), clusters));
  EXPECT_NE (testing::internal::GetCapturedStderr().find ("square"), std::string::npos);
  testing::internal::CaptureStderr();
  EXPECT_FALSE (mcl.cluster (fromEdges (3, {{0, 1, -1.0}}), clusters));
  EXPECT_NE (testing::internal::GetCapturedStderr().find ("non-negative"),
             std::string::npos);
  EXPECT_FALSE (mcl.cluster (fromEdges (3, {{0, 1, std::nan ("")}}), clusters));
  EXPECT_FALSE (mcl.cluster (
      fromEdges (3, {{0, 1, std::numeric_limits<double>::infinity()}}), clusters));
  MarkovClusteringParameters p;
  p.num_threads = 0;
  mcl.setParameters (p);
  EXPECT_FALSE (mcl.cluster (fromEdges (3, {{0, 1, 1.0}}), clusters));
  EXPECT_TRUE (clusters.empty());
}

// ------------------------------------------------------------ equality with mcl
TEST (MarkovClusteringReference, SmallHandGraphsWithLabels)
{
  REQUIRE_MCL();
  // Zero-weight edges and self-loop-only nodes, as mcl treats them: nodes
  // without any positive edge end up as singletons.
  TestGraph g;
  g.name = "hand";
  g.num_nodes = 9;
  g.edges = {{0, 1, 1},
             {1, 2, 1},
             {0, 2, 1},
             {2, 3, 0.1},
             {3, 4, 1},
             {4, 5, 1},
             {3, 5, 1},
             {7, 8, 0}};
  g.extra_nodes = {6};
  expectSameAsReference (g);
}

TEST (MarkovClusteringReference, RandomGraphs)
{
  REQUIRE_MCL();
  unsigned seed = 1;
  for (int n : {20, 60, 200, 700, 2000})
    for (double degree : {2.0, 4.0, 8.0, 16.0}) {
      if (n == 2000 && degree > 4.0)
        continue;
      for (int rep = 0; rep < (n <= 200 ? 4 : 1); ++rep, ++seed) {
        const TestGraph g = randomGraph ("random_n" + std::to_string (n) + "_d" +
                                             std::to_string (int (degree)) + "_s" +
                                             std::to_string (seed),
                                         n,
                                         degree,
                                         seed);
        expectSameAsReference (g, n == 200 && rep == 0);
      }
    }
}

TEST (MarkovClusteringReference, SelectionAndRecovery)
{
  REQUIRE_MCL();
  // Hub columns exceed S = 1100 and R = 1400 entries after expansion, so
  // selection (ties kept) and recovery run with mcl's default -S / -R.
  expectSameAsReference (hubGraph ("hub_1500", 1500, 1, 101), true);
  expectSameAsReference (hubGraph ("hub_3000x2", 3000, 2, 102), false);
  expectSameAsReference (hubGraph ("hub_4500", 4500, 1, 103), false);
  // A dense random graph: about 40 neighbours per node, two-hop columns of
  // more than 1100 entries everywhere in the first iterations.
  expectSameAsReference (randomGraph ("dense_1200", 1200, 40.0, 104), false);
}

TEST (MarkovClusteringReference, DisconnectedWithIsolatedNodes)
{
  REQUIRE_MCL();
  TestGraph g;
  g.name = "disconnected";
  std::mt19937 rng (7);
  std::uniform_real_distribution<double> w (0.05, 1.0);
  int base = 0;
  for (int comp = 0; comp < 12; ++comp) {
    const TestGraph part =
        randomGraph ("part", 10 + 7 * comp, 3.0 + comp % 4, 200 + comp);
    for (const auto& [a, b, x] : part.edges)
      g.edges.emplace_back (base + a, base + b, x);
    base += part.num_nodes;
  }
  // Nodes with zero-weight edges only, and nodes with self-loops only.
  for (int k = 0; k < 5; ++k)
    g.edges.emplace_back (base + k, base + k + 5, 0.0);
  for (int k = 10; k < 15; ++k)
    g.extra_nodes.push_back (base + k);
  g.num_nodes = base + 15;
  std::shuffle (g.edges.begin(), g.edges.end(), rng);
  expectSameAsReference (g);
}

TEST (MarkovClusteringReference, CooccurrenceLikeGraphs)
{
  REQUIRE_MCL();
  unsigned seed = 300;
  for (int n : {100, 500, 2000})
    for (double cross : {0.5, 3.0, 10.0}) {
      const TestGraph g = cooccurrenceGraph ("cooc_n" + std::to_string (n) + "_c" +
                                                 std::to_string (int (cross)),
                                             n,
                                             5,
                                             n >= 2000 ? 60 : 25,
                                             0.6,
                                             cross,
                                             seed++);
      expectSameAsReference (g, n == 500);
    }
}

TEST (MarkovClusteringReference, SlowConvergenceUsesInflationBump)
{
  REQUIRE_MCL();
  // A uniform ring converges slowly: mcl needs more than 40 iterations, so the
  // late inflation increase (x1.001 per iteration from iteration 40) matters.
  int ours = 0, ref = 0;
  expectSameAsReference (ringGraph ("ring_slow", 60, 2), true, &ours, &ref);
  EXPECT_GT (ref, 40);
  EXPECT_GT (ours, 40);
}

TEST (MarkovClusteringReference, ThreadCountDoesNotMatter)
{
  for (const TestGraph& g :
       {cooccurrenceGraph ("threads_cooc", 3000, 20, 60, 0.8, 12.0, 77),
        hubGraph ("threads_hub", 2400, 2, 78)}) {
    const std::string abc = writeGraph (g);
    int it1 = 0, it2 = 0, it4 = 0;
    const Partition p1 = runLibrary (abc, 1, &it1);
    const Partition p2 = runLibrary (abc, 2, &it2);
    const Partition p4 = runLibrary (abc, 4, &it4);
    EXPECT_GT (p1.size(), 10u) << g.name;
    EXPECT_TRUE (p1 == p2) << g.name;
    EXPECT_TRUE (p1 == p4) << g.name;
    EXPECT_EQ (it1, it2) << g.name;
    EXPECT_EQ (it1, it4) << g.name;
  }
}

// ------------------------------------------------------------ I/O and bad input
TEST (AbcGraphIo, ReadsLabelsInOrderOfFirstAppearanceAndKeepsMaxDuplicate)
{
  AbcGraph g;
  std::string error;
  ASSERT_TRUE (pcl::live_cluster::parseAbcGraph (
      "b a 0.5\n\n a\tc 2\nb a 0.7\nc c 1\nd e 0\n", "mem", g, error))
      << error;
  EXPECT_EQ (g.labels, (std::vector<std::string>{"b", "a", "c", "d", "e"}));
  EXPECT_EQ (g.num_edge_lines, 5u);
  EXPECT_DOUBLE_EQ (g.adjacency.coeff (0, 1), 0.7);
  EXPECT_DOUBLE_EQ (g.adjacency.coeff (1, 2), 2.0);
  EXPECT_DOUBLE_EQ (g.adjacency.coeff (2, 2), 1.0);
  EXPECT_EQ (g.adjacency.nonZeros(), 3);
}

TEST (AbcGraphIo, ClusterFileRoundTrip)
{
  const std::vector<std::string> labels{"x", "y", "z", "w"};
  const std::vector<std::vector<int>> clusters{{1, 2}, {0}, {3}};
  const std::string path = (tempDir() / "roundtrip.txt").string();
  std::string error;
  ASSERT_TRUE (pcl::live_cluster::writeClusterFile (path, clusters, labels, error))
      << error;
  EXPECT_EQ (plc_test::readFile (path), "y\tz\nx\nw\n");
  std::vector<std::vector<int>> back;
  ASSERT_TRUE (pcl::live_cluster::readClusterFile (path, labels, back, error)) << error;
  EXPECT_EQ (back, clusters);
  EXPECT_FALSE (pcl::live_cluster::readClusterFile (
      path, std::vector<std::string>{"x", "y"}, back, error));
  EXPECT_NE (error.find ("unknown label"), std::string::npos);
}

TEST (AbcGraphIo, WriteThenReadGraph)
{
  const auto a = fromEdges (4, {{0, 1, 0.25}, {2, 1, 0.5}, {1, 2, 0.75}, {3, 3, 1.0}});
  const std::vector<std::string> labels{"p", "q", "r", "s"};
  const std::string path = (tempDir() / "written.abc").string();
  std::string error;
  ASSERT_TRUE (pcl::live_cluster::writeAbcGraph (path, labels, a, error)) << error;
  AbcGraph g;
  ASSERT_TRUE (pcl::live_cluster::readAbcGraph (path, g, error)) << error;
  EXPECT_EQ (g.adjacency.nonZeros(), 2); // the loop of s is not written
  EXPECT_EQ (g.labels, (std::vector<std::string>{"p", "q", "r"}));
  EXPECT_DOUBLE_EQ (g.adjacency.coeff (0, 1), 0.25);
  EXPECT_DOUBLE_EQ (g.adjacency.coeff (1, 2), 0.75);
}

namespace {
struct BadInput {
  const char* name;
  const char* content; // nullptr: the file does not exist
  const char* expect;  // part of the error message
};

const BadInput kBadInputs[] = {
    {"missing", nullptr, "cannot open"},
    {"two_fields", "a b 1\nb c\n", ":2: expected 3 fields"},
    {"four_fields", "a b 1 2\n", ":1: expected 3 fields"},
    {"non_numeric", "a b 1\nb c heavy\n", ":2: weight 'heavy' is not a number"},
    {"trailing_garbage", "a b 1.5x\n", ":1: weight '1.5x' is not a number"},
    {"nan", "a b 1\n\nc d nan\n", ":3: weight 'nan' is not a finite number"},
    {"inf", "a b inf\n", ":1: weight 'inf' is not a finite number"},
    {"negative", "a b -0.5\n", ":1: negative weight"},
    {"empty", "", "no edges"},
    {"blank_lines", "\n  \n\t\n", "no edges"},
};
} // namespace

TEST (AbcGraphIo, BadInputGivesClearErrors)
{
  for (const BadInput& bad : kBadInputs) {
    const std::string path =
        (tempDir() / (std::string ("bad_") + bad.name + ".abc")).string();
    if (bad.content) {
      std::ofstream (path) << bad.content;
    }
    AbcGraph g;
    std::string error;
    EXPECT_FALSE (pcl::live_cluster::readAbcGraph (path, g, error)) << bad.name;
    EXPECT_NE (error.find (path), std::string::npos) << bad.name << ": " << error;
    EXPECT_NE (error.find (bad.expect), std::string::npos) << bad.name << ": " << error;
  }
}

TEST (MclApp, BadInputExitsNonZeroWithMessage)
{
  const std::string app = appPath();
  if (::access (app.c_str(), X_OK) != 0) {
    if (onCi())
      FAIL() << app << " not built";
    GTEST_SKIP() << app << " not built";
  }
  for (const BadInput& bad : kBadInputs) {
    const std::string path =
        (tempDir() / (std::string ("app_bad_") + bad.name + ".abc")).string();
    if (bad.content) {
      std::ofstream (path) << bad.content;
    }
    const std::string log = path + ".log";
    const std::string cmd =
        "'" + app + "' '" + path + "' -o '" + path + ".out' 2> '" + log + "'";
    const int code = exitCode (std::system (cmd.c_str()));
    EXPECT_NE (code, 0) << bad.name;
    EXPECT_LT (code, 128) << bad.name << ": the app must not crash";
    const std::string all = plc_test::readFile (log);
    EXPECT_NE (all.find ("error"), std::string::npos) << bad.name << ": " << all;
    EXPECT_NE (all.find (bad.expect), std::string::npos) << bad.name << ": " << all;
    EXPECT_LE (std::count (all.begin(), all.end(), '\n'), 1)
        << bad.name << ": one line expected: " << all;
  }
  // Bad arguments.
  for (const char* args : {"",
                           " -o",
                           " x.abc",
                           " x.abc -o y -I abc",
                           " x.abc -o y -te 0",
                           " x.abc -o y --bogus"}) {
    const std::string cmd = "'" + app + "'" + args + " 2>/dev/null";
    const int code = exitCode (std::system (cmd.c_str()));
    EXPECT_NE (code, 0) << args;
    EXPECT_LT (code, 128) << args;
  }
}
