/*
 * Benchmark of pcl::live_cluster::MarkovClustering on co-occurrence-like
 * graphs (the sequence clustering stage of Angeli & Davison, BMVC 2010,
 * section 2.2): groups of features that are clustered together in most
 * keyframes (high p(i,j)) and weaker edges between features of neighbouring
 * groups that are co-observed but seldom clustered together.
 *
 *   pcl_live_cluster_bench_mcl [google benchmark options]
 *   pcl_live_cluster_bench_mcl --generate NODES SEED OUT.abc   (graph for
 * compare_mcl.sh) pcl_live_cluster_bench_mcl --family FAMILY NODES DEGREE SEED OUT.abc
 *       (graphs for compare_mcl_families.sh; FAMILY er, powerlaw or groups,
 *        DEGREE = edge lines per node)
 */
#include <benchmark/benchmark.h>
#include <pcl_live_cluster/sequence/markov_clustering.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

namespace {
struct WeightedEdge {
  int a, b;
  float w;
};

/** Co-occurrence-like graph of \a n features: groups of 30-60 features with
 * inner co-occurrence probabilities in [0.3, 1] (85 % of the pairs present)
 * and 24 weak cross edges per feature to features of other groups, weights
 * in (0.01, 0.03]. About 43 edges per node: ~86 000 edges at 2 000 nodes,
 * ~864 000 at 20 000, ~8.6 million at 200 000.
 */
std::vector<WeightedEdge>
makeCooccurrenceGraph (int n, unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_int_distribution<int> group_size (30, 60);
  std::uniform_real_distribution<float> u (0.0f, 1.0f);
  std::vector<int> starts;
  for (int s = 0; s < n; s += group_size (rng))
    starts.push_back (s);
  starts.push_back (n);
  const int groups = static_cast<int> (starts.size()) - 1;
  std::vector<WeightedEdge> edges;
  edges.reserve (static_cast<std::size_t> (n) * 44);
  for (int g = 0; g < groups; ++g)
    for (int i = starts[g]; i < starts[g + 1]; ++i)
      for (int j = i + 1; j < starts[g + 1]; ++j)
        if (u (rng) < 0.85f)
          edges.push_back ({i, j, 0.3f + 0.7f * u (rng)});
  // Weak cross edges: features co-observed with other groups' features but
  // seldom clustered with them (p in (0.01, 0.03]).
  std::uniform_int_distribution<int> any_group (0, groups - 1);
  for (int g = 0; g < groups; ++g)
    for (int i = starts[g]; i < starts[g + 1]; ++i)
      for (int k = 0; k < 24; ++k) {
        const int h = any_group (rng);
        if (h == g)
          continue;
        std::uniform_int_distribution<int> member (starts[h], starts[h + 1] - 1);
        edges.push_back ({i, member (rng), 0.01f + 0.02f * u (rng) * u (rng)});
      }
  // Features are numbered in order of first observation, not by group.
  std::vector<int> perm (n);
  for (int i = 0; i < n; ++i)
    perm[i] = i;
  std::shuffle (perm.begin(), perm.end(), rng);
  for (auto& e : edges) {
    e.a = perm[e.a];
    e.b = perm[e.b];
  }
  std::shuffle (edges.begin(), edges.end(), rng);
  return edges;
}

/** Erdos-Renyi-like graph: n * degree distinct random pairs, weights
 * uniform in (0.05, 1].
 */
std::vector<WeightedEdge>
makeRandomGraph (int n, double degree, unsigned seed)
{
  std::mt19937_64 rng (seed);
  std::uniform_int_distribution<int> node (0, n - 1);
  std::uniform_real_distribution<float> u (0.0f, 1.0f);
  const std::size_t m = static_cast<std::size_t> (n * degree);
  std::vector<WeightedEdge> edges;
  edges.reserve (m);
  while (edges.size() < m) {
    const int a = node (rng), b = node (rng);
    if (a != b)
      edges.push_back ({a, b, 0.05f + 0.95f * (1.0f - u (rng))});
  }
  return edges;
}

/** Power-law degrees (Chung-Lu): node i has expected degree proportional
 * to (i + i0)^(-1 / (gamma - 1)), gamma = 2.5, about 2 * degree on
 * average (n * degree edge lines); weights uniform in (0.05, 1]. Node ids
 * are shuffled so that hubs are not the first labels.
 */
std::vector<WeightedEdge>
makePowerLawGraph (int n, double degree, unsigned seed)
{
  std::mt19937_64 rng (seed);
  std::vector<double> cum (n);
  double total = 0.0;
  for (int i = 0; i < n; ++i) {
    total += std::pow (static_cast<double> (i) + 10.0, -1.0 / 1.5);
    cum[i] = total;
  }
  std::uniform_real_distribution<double> pick (0.0, total);
  std::uniform_real_distribution<float> u (0.0f, 1.0f);
  std::vector<int> perm (n);
  for (int i = 0; i < n; ++i)
    perm[i] = i;
  std::shuffle (perm.begin(), perm.end(), rng);
  auto draw = [&] () {
    return perm[static_cast<int> (
        std::lower_bound (cum.begin(), cum.end(), pick (rng)) - cum.begin())];
  };
  const std::size_t m = static_cast<std::size_t> (n * degree);
  std::vector<WeightedEdge> edges;
  edges.reserve (m);
  while (edges.size() < m) {
    const int a = draw(), b = draw();
    if (a != b)
      edges.push_back ({a, b, 0.05f + 0.95f * (1.0f - u (rng))});
  }
  return edges;
}

/** Dense groups with weak cross edges, about \a degree edge lines per node:
 * groups of degree to 2 degree features (at least 8 to 16), 85 % of their
 * pairs present with weights in [0.3, 1], and the rest of the degree as
 * cross edges to random other groups with weights in (0.01, 0.03].
 */
std::vector<WeightedEdge>
makeGroupGraph (int n, double degree, unsigned seed)
{
  std::mt19937 rng (seed);
  const int lo = std::max (8, static_cast<int> (degree)),
            hi = std::max (16, static_cast<int> (2 * degree));
  std::uniform_int_distribution<int> group_size (lo, hi);
  std::uniform_real_distribution<float> u (0.0f, 1.0f);
  std::vector<int> starts;
  for (int s = 0; s < n; s += group_size (rng))
    starts.push_back (s);
  starts.push_back (n);
  const int groups = static_cast<int> (starts.size()) - 1;
  std::vector<WeightedEdge> edges;
  for (int g = 0; g < groups; ++g)
    for (int i = starts[g]; i < starts[g + 1]; ++i)
      for (int j = i + 1; j < starts[g + 1]; ++j)
        if (u (rng) < 0.85f)
          edges.push_back ({i, j, 0.3f + 0.7f * u (rng)});
  const std::size_t target = static_cast<std::size_t> (n * degree);
  std::uniform_int_distribution<int> any_node (0, n - 1);
  std::vector<int> group_of (n);
  for (int g = 0; g < groups; ++g)
    for (int i = starts[g]; i < starts[g + 1]; ++i)
      group_of[i] = g;
  while (edges.size() < target && groups > 1) {
    const int a = any_node (rng), b = any_node (rng);
    if (group_of[a] != group_of[b])
      edges.push_back ({a, b, 0.01f + 0.02f * u (rng) * u (rng)});
  }
  std::vector<int> perm (n);
  for (int i = 0; i < n; ++i)
    perm[i] = i;
  std::shuffle (perm.begin(), perm.end(), rng);
  for (auto& e : edges) {
    e.a = perm[e.a];
    e.b = perm[e.b];
  }
  std::shuffle (edges.begin(), edges.end(), rng);
  return edges;
}

int
generateFamily (int argc, char** argv)
{
  if (argc != 7) {
    std::fprintf (stderr,
                  "usage: %s --family er|powerlaw|groups NODES DEGREE SEED OUT.abc\n",
                  argv[0]);
    return 1;
  }
  const std::string family = argv[2];
  const int n = std::atoi (argv[3]);
  const double degree = std::atof (argv[4]);
  const unsigned seed = static_cast<unsigned> (std::strtoul (argv[5], nullptr, 10));
  if (n < 2 || !(degree > 0.0) || degree > n / 4.0) {
    std::fprintf (stderr, "--family: NODES must be >= 2 and 0 < DEGREE <= NODES / 4\n");
    return 1;
  }
  std::vector<WeightedEdge> edges;
  if (family == "er")
    edges = makeRandomGraph (n, degree, seed);
  else if (family == "powerlaw")
    edges = makePowerLawGraph (n, degree, seed);
  else if (family == "groups")
    edges = makeGroupGraph (n, degree, seed);
  else {
    std::fprintf (stderr,
                  "--family: unknown family '%s' (er, powerlaw, groups)\n",
                  family.c_str());
    return 1;
  }
  std::FILE* f = std::fopen (argv[6], "w");
  if (!f) {
    std::fprintf (stderr, "--family: cannot write %s\n", argv[6]);
    return 1;
  }
  for (const auto& e : edges)
    std::fprintf (f, "f%d\tf%d\t%.6g\n", e.a, e.b, static_cast<double> (e.w));
  return std::fclose (f) == 0 ? 0 : 1;
}

Eigen::SparseMatrix<double>
toMatrix (int n, const std::vector<WeightedEdge>& edges)
{
  std::vector<Eigen::Triplet<double>> t;
  t.reserve (edges.size());
  for (const auto& e : edges)
    t.emplace_back (e.a, e.b, e.w);
  Eigen::SparseMatrix<double> m (n, n);
  m.setFromTriplets (
      t.begin(), t.end(), [] (double x, double y) { return std::max (x, y); });
  return m;
}

void
BM_MarkovClustering (benchmark::State& state)
{
  const int n = static_cast<int> (state.range (0));
  const auto edges = makeCooccurrenceGraph (n, 42);
  const auto adjacency = toMatrix (n, edges);
  pcl::live_cluster::MarkovClustering mcl;
  pcl::live_cluster::MarkovClusteringParameters p;
  const char* threads = std::getenv ("PLC_MCL_THREADS");
  p.num_threads = threads ? std::max (1, std::atoi (threads)) : 1;
  mcl.setParameters (p);
  std::vector<std::vector<int>> clusters;
  for (auto _ : state) {
    if (!mcl.cluster (adjacency, clusters))
      state.SkipWithError ("MarkovClustering::cluster failed (see PCL_ERROR)");
    benchmark::DoNotOptimize (clusters.data());
  }
  state.counters["edges"] = static_cast<double> (edges.size());
  state.counters["clusters"] = static_cast<double> (clusters.size());
  state.counters["iterations"] = mcl.getIterations();
  state.counters["threads"] = p.num_threads;
}

int
generate (int argc, char** argv)
{
  if (argc != 5) {
    std::fprintf (stderr, "usage: %s --generate NODES SEED OUT.abc\n", argv[0]);
    return 1;
  }
  const int n = std::atoi (argv[2]);
  const unsigned seed = static_cast<unsigned> (std::strtoul (argv[3], nullptr, 10));
  if (n < 2) {
    std::fprintf (stderr, "--generate: NODES must be >= 2\n");
    return 1;
  }
  std::FILE* f = std::fopen (argv[4], "w");
  if (!f) {
    std::fprintf (stderr, "--generate: cannot write %s\n", argv[4]);
    return 1;
  }
  for (const auto& e : makeCooccurrenceGraph (n, seed))
    std::fprintf (f, "f%d\tf%d\t%.6g\n", e.a, e.b, static_cast<double> (e.w));
  return std::fclose (f) == 0 ? 0 : 1;
}
} // namespace

// Argument: number of nodes. Threads: PLC_MCL_THREADS (default 1, as mcl).
BENCHMARK (BM_MarkovClustering)
    ->Arg (2000)
    ->Arg (20000)
    ->Unit (benchmark::kMillisecond);
BENCHMARK (BM_MarkovClustering)
    ->Arg (200000)
    ->Unit (benchmark::kMillisecond)
    ->Iterations (1);

int
main (int argc, char** argv)
{
  if (argc > 1 && std::strcmp (argv[1], "--generate") == 0)
    return generate (argc, argv);
  if (argc > 1 && std::strcmp (argv[1], "--family") == 0)
    return generateFamily (argc, argv);
  benchmark::Initialize (&argc, argv);
  if (benchmark::ReportUnrecognizedArguments (argc, argv))
    return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
