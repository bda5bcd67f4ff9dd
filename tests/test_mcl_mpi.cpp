/*
 * pcl_live_cluster_mcl_mpi (MCL on CombBLAS under MPI) against the in-process
 * pcl_live_cluster_mcl: the same cluster file, byte for byte, on 1, 4 and 9
 * ranks (oversubscribed) for the abc fuzz corpus and generated graphs; a
 * one-line refusal of a non-square rank count; the same file:line errors on
 * bad input, a non-zero exit, never a hang. Registered only when the MPI
 * program is built (PLC_WITH_MPI).
 */
#include <gtest/gtest.h>

#include "test_support.h"
#include <pcl_live_cluster/io/abc_graph_io.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace fs = std::filesystem;

namespace {
const char* const kMpiApp = "pcl_live_cluster_mcl_mpi";
const int kRankCounts[] = {1, 4, 9};

std::string
app (const std::string& name)
{
  return plc_test::appDir() + "/" + name;
}

/** The launcher line for \a ranks ranks, under a time limit: a hang shows as
 * exit code 124 instead of a stuck test. */
std::string
mpirun (int ranks, int seconds = 120, const std::string& env = "")
{
  std::string cmd =
      "timeout -k 5 " + std::to_string (seconds) + " " PLC_MPIEXEC " --oversubscribe";
  if (::geteuid() == 0)
    cmd += " --allow-run-as-root";
  if (!env.empty())
    cmd += " -x " + env;
  return cmd + " -np " + std::to_string (ranks) + " ";
}

int
exitCode (int status)
{
  if (status == -1)
    return -1;
  return WIFEXITED (status) ? WEXITSTATUS (status)
                            : 128 + (WIFSIGNALED (status) ? WTERMSIG (status) : 0);
}

int
sh (const std::string& cmd)
{
  return exitCode (std::system (cmd.c_str()));
}

std::set<std::set<std::string>>
partition (const std::string& path)
{
  std::vector<std::vector<std::string>> clusters;
  std::string error;
  EXPECT_TRUE (pcl::live_cluster::readClusterFile (path, clusters, error)) << error;
  std::set<std::set<std::string>> p;
  for (const auto& c : clusters)
    p.emplace (c.begin(), c.end());
  return p;
}

/** The lines of \a text that contain \a what. */
std::vector<std::string>
linesWith (const std::string& text, const std::string& what)
{
  std::vector<std::string> lines;
  std::istringstream in (text);
  for (std::string line; std::getline (in, line);)
    if (line.find (what) != std::string::npos)
      lines.push_back (line);
  return lines;
}

// ------------------------------------------------------------ generated graphs
using Edge = std::tuple<int, int, double>;

void
writeEdges (const fs::path& path, const std::vector<Edge>& edges)
{
  std::FILE* f = std::fopen (path.c_str(), "w");
  ASSERT_NE (f, nullptr);
  for (const auto& [a, b, w] : edges)
    std::fprintf (f, "f%d f%d %.6g\n", a, b, w);
  std::fclose (f);
}

std::vector<Edge>
randomGraph (int n, double degree, unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_int_distribution<int> node (0, n - 1);
  std::uniform_real_distribution<double> weight (0.001, 1.0);
  std::vector<Edge> edges;
  for (long e = 0; e < static_cast<long> (n * degree / 2); ++e) {
    const int a = node (rng), b = node (rng);
    if (a != b)
      edges.emplace_back (a, b, weight (rng));
  }
  return edges;
}

/** Groups of features with strong edges inside, weak noise across, shuffled. */
std::vector<Edge>
cooccurrenceGraph (int n,
                   int min_group,
                   int max_group,
                   double inner_p,
                   double cross_per_node,
                   unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_real_distribution<double> u (0.0, 1.0);
  std::uniform_int_distribution<int> size (min_group, max_group);
  std::vector<int> group (n);
  std::vector<Edge> edges;
  int g = 0;
  for (int start = 0; start < n; ++g) {
    const int end = std::min (n, start + size (rng));
    for (int i = start; i < end; ++i) {
      group[i] = g;
      for (int j = i + 1; j < end; ++j)
        if (u (rng) < inner_p)
          edges.emplace_back (i, j, 0.5 + 0.5 * u (rng));
    }
    start = end;
  }
  std::uniform_int_distribution<int> node (0, n - 1);
  for (long k = 0; k < static_cast<long> (n * cross_per_node); ++k) {
    const int a = node (rng), b = node (rng);
    if (group[a] != group[b])
      edges.emplace_back (a, b, 0.02 + 0.3 * u (rng) * u (rng));
  }
  std::shuffle (edges.begin(), edges.end(), rng);
  return edges;
}

/** Leaves in triangles plus one hub joined weakly to every leaf: the hub's
 * expanded column exceeds S = 1100 and R = 1400 (selection, recovery). */
std::vector<Edge>
hubGraph (int leaves, unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_real_distribution<double> strong (0.5, 1.0), weak (0.01, 0.1);
  std::vector<Edge> edges;
  for (int t = 0; t + 2 < leaves; t += 3) {
    edges.emplace_back (t, t + 1, strong (rng));
    edges.emplace_back (t + 1, t + 2, strong (rng));
    edges.emplace_back (t, t + 2, strong (rng));
  }
  for (int l = 0; l < leaves; ++l)
    edges.emplace_back (leaves, l, weak (rng));
  std::shuffle (edges.begin(), edges.end(), rng);
  return edges;
}

/** Uniform ring, each node joined to its k nearest on each side: symmetric
 * ties everywhere, slow convergence (the late inflation increase). */
std::vector<Edge>
ringGraph (int n, int k)
{
  std::vector<Edge> edges;
  for (int i = 0; i < n; ++i)
    for (int d = 1; d <= k; ++d)
      edges.emplace_back (i, (i + d) % n, 1.0);
  return edges;
}

#define REQUIRE_MPI_APP()                                                              \
  do {                                                                                 \
    if (::access (app (kMpiApp).c_str(), X_OK) != 0)                                   \
      FAIL() << app (kMpiApp) << " not built (PLC_WITH_MPI is on)";                    \
    if (::access (app ("pcl_live_cluster_mcl").c_str(), X_OK) != 0)                    \
      FAIL() << app ("pcl_live_cluster_mcl") << " not built";                          \
  }                                                                                    \
  while (0)

/** The in-process program's cluster file for \a abc, then the MPI tool's on
 * every rank count: exit 0 and the same bytes. */
void
expectSameAsInProcess (const fs::path& abc,
                       const std::string& name,
                       const std::vector<int>& ranks,
                       const std::string& env = "",
                       const std::string& args = "")
{
  const std::string ref = abc.string() + ".ref";
  ASSERT_EQ (sh ("'" + app ("pcl_live_cluster_mcl") + "' '" + abc.string() + "' -o '" +
                 ref + "' -q " + args + " 2>/dev/null"),
             0)
      << name;
  const std::string expected = plc_test::readFile (ref);
  ASSERT_FALSE (expected.empty()) << name;
  for (int n : ranks) {
    const std::string out = abc.string() + ".mpi" + std::to_string (n);
    const std::string log = out + ".log";
    const std::string cmd =
        (env.empty() ? "" : "env " + env + " ") +
        mpirun (n, 120, env.empty() ? "" : env.substr (0, env.find ('='))) + "'" +
        app (kMpiApp) + "' '" + abc.string() + "' -o '" + out + "' " + args + " > '" +
        log + "' 2>&1";
    const int rc = sh (cmd);
    ASSERT_EQ (rc, 0) << name << " on " << n << " ranks (124: timed out)\n"
                      << plc_test::readFile (log);
    EXPECT_EQ (plc_test::readFile (out), expected)
        << name << " on " << n << " ranks: the cluster file differs";
    EXPECT_EQ (partition (out), partition (ref)) << name << " on " << n << " ranks";
  }
}
} // namespace

TEST (MclMpiApp, SamePartitionsAsInProcessOnTheFuzzCorpus)
{
  REQUIRE_MPI_APP();
  const fs::path dir = plc_test::tempDir ("mcl_mpi_corpus");
  int checked = 0;
  for (const auto& entry : fs::directory_iterator (fs::path (PLC_SOURCE_DIR) /
                                                   "fuzz/corpus/fuzz_abc_graph")) {
    const fs::path abc = dir / entry.path().filename();
    fs::copy_file (entry.path(), abc);
    // The corpus holds malformed files too: those are the bad-input test's.
    if (sh ("'" + app ("pcl_live_cluster_mcl") + "' '" + abc.string() +
            "' -o /dev/null -q 2>/dev/null") != 0)
      continue;
    expectSameAsInProcess (abc, entry.path().filename().string(), {1, 4, 9});
    ++checked;
  }
  EXPECT_GE (checked, 5);
}

TEST (MclMpiApp, SamePartitionsAsInProcessOnGeneratedGraphs)
{
  REQUIRE_MPI_APP();
  const fs::path dir = plc_test::tempDir ("mcl_mpi_generated");
  struct Case {
    std::string name;
    std::vector<Edge> edges;
  };
  std::vector<Case> cases;
  // CombBLAS 1.6.2's local product is a heap merge, some 50x the in-process
  // MCL's time per entry: graphs of a few thousand nodes whose expanded
  // columns stay small keep this test within its time budget.
  cases.push_back ({"random_n2000_d3", randomGraph (2000, 3.0, 11)});
  cases.push_back ({"cooc_n3000", cooccurrenceGraph (3000, 5, 15, 0.6, 0.3, 13)});
  cases.push_back ({"hub_1500", hubGraph (1500, 15)});
  // Over 100 iterations (the late inflation increase); on 9 oversubscribed
  // ranks each iteration's collectives wait for the scheduler: 1 and 4 ranks
  // (uniform_ring_12 of the corpus, 57 iterations, runs on 9).
  cases.push_back ({"ring_60_slow", ringGraph (60, 2)});
  // Isolated and zero-weight nodes next to a component.
  std::vector<Edge> mixed = randomGraph (200, 3.0, 16);
  for (int k = 0; k < 5; ++k)
    mixed.emplace_back (300 + k, 305 + k, 0.0);
  mixed.emplace_back (400, 400, 1.0);
  cases.push_back ({"mixed_isolated", mixed});
  for (const Case& c : cases) {
    const fs::path abc = dir / (c.name + ".abc");
    writeEdges (abc, c.edges);
    if (c.name == "ring_60_slow")
      expectSameAsInProcess (abc, c.name, {1, 4});
    else
      expectSameAsInProcess (abc, c.name, {1, 4, 9});
  }
}

TEST (MclMpiApp, OrderedResummationPathGivesTheSameFile)
{
  // PLC_MCL_MPI_EXACT_ALL=1 re-sums every expanded entry in ascending k
  // (normally only the few near a float rounding boundary are): the request /
  // reply exchange behind the bit-identical expansion is exercised on all.
  REQUIRE_MPI_APP();
  const fs::path dir = plc_test::tempDir ("mcl_mpi_exact");
  const fs::path abc = dir / "cooc_n150.abc";
  writeEdges (abc, cooccurrenceGraph (150, 5, 15, 0.6, 2.0, 21));
  expectSameAsInProcess (
      abc, "cooc_n150 (all re-summed)", {4, 9}, "PLC_MCL_MPI_EXACT_ALL=1");
}

TEST (MclMpiApp, SamePartitionsWithOtherInflationAndPruningOptions)
{
  // Inflation other than 2 (the std::pow path) and smaller -P / -S / -R /
  // -pct, so that pruning, selection and recovery all act on many columns.
  REQUIRE_MPI_APP();
  const fs::path dir = plc_test::tempDir ("mcl_mpi_options");
  const fs::path abc = dir / "cooc_n300.abc";
  writeEdges (abc, cooccurrenceGraph (300, 5, 20, 0.6, 2.0, 31));
  expectSameAsInProcess (abc, "cooc_n300 -I 1.5", {4}, "", "-I 1.5");
  expectSameAsInProcess (abc, "cooc_n300 -I 3", {9}, "", "-I 3");
  // (these give another partition than the defaults)
  expectSameAsInProcess (
      abc, "cooc_n300 -P 50 -S 3 -R 3 -pct 50", {4}, "", "-P 50 -S 3 -R 3 -pct 50");
  expectSameAsInProcess (
      abc, "cooc_n300 -P 100 -S 5 -R 8 -pct 95", {9}, "", "-P 100 -S 5 -R 8 -pct 95");
}

TEST (MclMpiApp, NonSquareRankCountIsRefusedInOneLine)
{
  REQUIRE_MPI_APP();
  const fs::path dir = plc_test::tempDir ("mcl_mpi_nonsquare");
  const fs::path abc = dir / "g.abc";
  writeEdges (abc, ringGraph (30, 2));
  for (int n : {2, 3}) {
    const std::string log = (dir / ("np" + std::to_string (n) + ".log")).string();
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = sh (mpirun (n, 60) + "'" + app (kMpiApp) + "' '" + abc.string() +
                       "' -o '" + abc.string() + ".out' > '" + log + "' 2>&1");
    const double seconds =
        std::chrono::duration<double> (std::chrono::steady_clock::now() - t0).count();
    EXPECT_NE (rc, 0) << n << " ranks";
    EXPECT_NE (rc, 124) << n << " ranks: timed out (hang)";
    EXPECT_LT (seconds, 30.0) << n << " ranks";
    const std::string all = plc_test::readFile (log);
    const auto ours = linesWith (all, std::string ("[") + kMpiApp + "]");
    ASSERT_EQ (ours.size(), 1u) << n << " ranks: one line from rank 0 expected:\n"
                                << all;
    EXPECT_NE (ours[0].find ("square"), std::string::npos) << ours[0];
    EXPECT_NE (ours[0].find ("not " + std::to_string (n)), std::string::npos)
        << ours[0];
    EXPECT_FALSE (fs::exists (abc.string() + ".out"));
  }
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
    {"non_numeric", "a b 1\nb c heavy\n", ":2: weight 'heavy' is not a number"},
    {"nan", "a b 1\n\nc d nan\n", ":3: weight 'nan' is not a finite number"},
    {"negative", "a b -0.5\n", ":1: negative weight"},
    {"empty", "", "no edges"},
};

/** The message of the line "[program] error: MESSAGE". */
std::string
message (const std::string& line)
{
  const std::size_t at = line.find ("error: ");
  return at == std::string::npos ? line : line.substr (at + 7);
}
} // namespace

TEST (MclMpiApp, BadInputGivesTheSameFileLineErrorFromRankZeroAndNeverHangs)
{
  REQUIRE_MPI_APP();
  const fs::path dir = plc_test::tempDir ("mcl_mpi_bad");
  for (const BadInput& bad : kBadInputs) {
    const std::string path = (dir / (std::string (bad.name) + ".abc")).string();
    if (bad.content)
      std::ofstream (path) << bad.content;
    const std::string ref_log = path + ".ref.log";
    EXPECT_NE (sh ("'" + app ("pcl_live_cluster_mcl") + "' '" + path + "' -o '" + path +
                   ".ref' 2> '" + ref_log + "'"),
               0);
    const auto ref_lines = linesWith (plc_test::readFile (ref_log), "error");
    ASSERT_EQ (ref_lines.size(), 1u) << bad.name;
    // Every file on 4 ranks; one on 1 and 9 as well (each launch costs ~2 s
    // on a loaded machine).
    std::vector<int> ranks{4};
    if (std::string (bad.name) == "two_fields")
      ranks = {1, 4, 9};
    for (int n : ranks) {
      const std::string log = path + ".np" + std::to_string (n) + ".log";
      const auto t0 = std::chrono::steady_clock::now();
      const int rc = sh (mpirun (n, 60) + "'" + app (kMpiApp) + "' '" + path +
                         "' -o '" + path + ".out' > '" + log + "' 2>&1");
      const double seconds =
          std::chrono::duration<double> (std::chrono::steady_clock::now() - t0).count();
      EXPECT_NE (rc, 0) << bad.name << " on " << n << " ranks";
      EXPECT_NE (rc, 124) << bad.name << " on " << n << " ranks: timed out (hang)";
      EXPECT_LT (seconds, 30.0) << bad.name << " on " << n << " ranks";
      const std::string all = plc_test::readFile (log);
      const auto ours = linesWith (all, std::string ("[") + kMpiApp + "]");
      ASSERT_EQ (ours.size(), 1u)
          << bad.name << " on " << n << " ranks: one line from rank 0 expected:\n"
          << all;
      EXPECT_NE (ours[0].find ("error"), std::string::npos) << ours[0];
      EXPECT_NE (ours[0].find (path), std::string::npos) << ours[0];
      EXPECT_NE (ours[0].find (bad.expect), std::string::npos) << ours[0];
      EXPECT_EQ (message (ours[0]), message (ref_lines[0]))
          << bad.name << ": not the message pcl_live_cluster_mcl gives";
      EXPECT_FALSE (fs::exists (path + ".out")) << bad.name;
    }
  }
}

TEST (MclMpiApp, BadArgumentsAndUnwritableOutputExitNonZeroOnEveryRank)
{
  REQUIRE_MPI_APP();
  const fs::path dir = plc_test::tempDir ("mcl_mpi_args");
  const fs::path abc = dir / "g.abc";
  writeEdges (abc, cooccurrenceGraph (60, 5, 10, 0.8, 0.2, 41));
  const std::string g = "'" + abc.string() + "'";
  for (const std::string& args : {g,
                                  g + " -o y -I 1",
                                  g + " -o y --bogus",
                                  g + " -o /nonexistent_dir_plc/out.txt"}) {
    const std::string log = (dir / "args.log").string();
    const int rc = sh (mpirun (4, 60) + "'" + app (kMpiApp) + "' " + args + " > '" +
                       log + "' 2>&1");
    EXPECT_NE (rc, 0) << args;
    EXPECT_NE (rc, 124) << args << ": timed out (hang)";
    const auto ours =
        linesWith (plc_test::readFile (log), std::string ("[") + kMpiApp + "] error");
    EXPECT_EQ (ours.size(), 1u) << args << ": one error line from rank 0 expected\n"
                                << plc_test::readFile (log);
  }
  // Help: exit 0, printed once even on several ranks.
  const std::string log = (dir / "help.log").string();
  EXPECT_EQ (sh (mpirun (4, 60) + "'" + app (kMpiApp) + "' -h > '" + log + "' 2>&1"),
             0);
  EXPECT_EQ (linesWith (plc_test::readFile (log), "Usage:").size(), 1u)
      << plc_test::readFile (log);
}
