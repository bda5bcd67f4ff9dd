/*
 * Tests of pcl::live_cluster::CooccurrenceAccumulator (paper section 2.2).
 */
#include <gtest/gtest.h>

#include <pcl_live_cluster/sequence/cooccurrence_accumulator.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>

using pcl::live_cluster::CooccurrenceAccumulator;
using pcl::live_cluster::CooccurrenceGraph;
using pcl::live_cluster::INVALID_FEATURE_ID;

namespace {
std::string
scratchDir ()
{
  static std::string dir;
  if (dir.empty()) {
    char tmpl[] = "/tmp/plc_acc_test_XXXXXX";
    const char* d = ::mkdtemp (tmpl);
    dir = d ? d : "/tmp";
  }
  return dir;
}

/** Removes the scratch directory after the suites. */
class ScratchCleanup : public ::testing::Environment {
public:
  void
  TearDown () override
  {
    const std::string dir = scratchDir();
    if (dir != "/tmp")
      std::filesystem::remove_all (dir);
  }
};
const auto* const cleanup = ::testing::AddGlobalTestEnvironment (new ScratchCleanup);

std::vector<std::uint8_t>
readAll (const std::string& path)
{
  std::ifstream is (path, std::ios::binary);
  return std::vector<std::uint8_t> ((std::istreambuf_iterator<char> (is)),
                                    std::istreambuf_iterator<char>());
}

void
writeAll (const std::string& path, const std::vector<std::uint8_t>& bytes)
{
  // unlink first: on ext4, truncating an existing file forces a flush on close
  ::unlink (path.c_str());
  std::ofstream os (path, std::ios::binary | std::ios::trunc);
  os.write (reinterpret_cast<const char*> (bytes.data()),
            static_cast<std::streamsize> (bytes.size()));
}

/** Bitwise CRC-32 (IEEE, as zlib), independent of the library's table version. */
std::uint32_t
crc32 (const std::uint8_t* p, std::size_t n)
{
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k)
      c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return ~c;
}

/** Recomputes the trailer so that only the deliberate edit is "wrong". */
void
fixChecksum (std::vector<std::uint8_t>& bytes)
{
  const std::uint32_t c = crc32 (bytes.data(), bytes.size() - 4);
  for (int i = 0; i < 4; ++i)
    bytes[bytes.size() - 4 + i] = static_cast<std::uint8_t> (c >> (8 * i));
}

/** The three keyframes computed by hand in HandComputedProbabilities. */
CooccurrenceAccumulator
threeKeyframes ()
{
  CooccurrenceAccumulator acc;
  acc.addKeyframe ({1, 2, 3, 4}, {0, 0, 1, 1});
  acc.addKeyframe ({1, 2, 3}, {0, 1, 1});
  acc.addKeyframe ({2, 3, 5}, {2, 2, 2});
  return acc;
}

double
entry (const CooccurrenceGraph& g, std::uint64_t a, std::uint64_t b)
{
  const auto ia = std::lower_bound (g.ids.begin(), g.ids.end(), a) - g.ids.begin();
  const auto ib = std::lower_bound (g.ids.begin(), g.ids.end(), b) - g.ids.begin();
  return g.probabilities.coeff (ia, ib);
}

void
expectWellFormed (const CooccurrenceGraph& g)
{
  ASSERT_EQ (g.probabilities.rows(), static_cast<Eigen::Index> (g.ids.size()));
  ASSERT_EQ (g.probabilities.cols(), static_cast<Eigen::Index> (g.ids.size()));
  EXPECT_TRUE (std::is_sorted (g.ids.begin(), g.ids.end()));
  EXPECT_EQ (std::adjacent_find (g.ids.begin(), g.ids.end()), g.ids.end());
  const Eigen::SparseMatrix<double> t = g.probabilities.transpose();
  EXPECT_EQ ((g.probabilities - t).norm(), 0.0);
  EXPECT_TRUE (g.probabilities.isCompressed());
  for (Eigen::Index c = 0; c < g.probabilities.outerSize(); ++c) {
    Eigen::Index previous_row = -1; // Eigen's products assume ascending rows
    for (Eigen::SparseMatrix<double>::InnerIterator it (g.probabilities, c); it; ++it) {
      EXPECT_GT (it.row(), previous_row);
      previous_row = it.row();
      EXPECT_NE (it.row(), it.col());
      EXPECT_GT (it.value(), 0.0);
      EXPECT_LE (it.value(), 1.0);
    }
  }
}

/** Brute-force reference of the counts. */
struct Reference {
  std::map<std::uint64_t, std::uint32_t> obs;
  std::map<std::pair<std::uint64_t, std::uint64_t>,
           std::pair<std::uint32_t, std::uint32_t>>
      pairs;

  void
  add (const std::vector<std::uint64_t>& ids, const std::vector<int>& labels)
  {
    std::vector<std::pair<std::uint64_t, int>> kept;
    std::set<std::uint64_t> seen;
    for (std::size_t i = 0; i < ids.size(); ++i)
      if (labels[i] >= 0 && seen.insert (ids[i]).second)
        kept.emplace_back (ids[i], labels[i]);
    for (const auto& k : kept)
      ++obs[k.first];
    for (std::size_t i = 0; i < kept.size(); ++i)
      for (std::size_t j = i + 1; j < kept.size(); ++j) {
        auto key = std::minmax (kept[i].first, kept[j].first);
        auto& c = pairs[{key.first, key.second}];
        ++c.first;
        if (kept[i].second == kept[j].second)
          ++c.second;
      }
  }
};

/** Random keyframes over a pool of ids, with skips and duplicates. */
void
randomSequence (CooccurrenceAccumulator& acc,
                Reference* ref,
                int keyframes,
                int pool,
                int per_keyframe,
                unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_int_distribution<int> id_d (0, pool - 1), label_d (-1, 4);
  for (int k = 0; k < keyframes; ++k) {
    std::vector<std::uint64_t> ids;
    std::vector<int> labels;
    for (int i = 0; i < per_keyframe; ++i) {
      ids.push_back (1000 + 7 * static_cast<std::uint64_t> (id_d (rng)));
      labels.push_back (label_d (rng));
    }
    acc.addKeyframe (ids, labels);
    if (ref)
      ref->add (ids, labels);
  }
}
} // namespace

TEST (CooccurrenceAccumulator, HandComputedProbabilities)
{
  const CooccurrenceAccumulator acc = threeKeyframes();
  EXPECT_EQ (acc.numKeyframes(), 3u);
  EXPECT_EQ (acc.numFeatures(), 5u);
  EXPECT_EQ (acc.numPairs(), 8u); // 12 13 14 23 24 34 25 35
  EXPECT_EQ (acc.observations (1), 2u);
  EXPECT_EQ (acc.observations (2), 3u);
  EXPECT_EQ (acc.observations (3), 3u);
  EXPECT_EQ (acc.observations (4), 1u);
  EXPECT_EQ (acc.observations (5), 1u);
  EXPECT_EQ (acc.observations (6), 0u);

  EXPECT_EQ (acc.pairCounts (1, 2).co_observations, 2u);
  EXPECT_EQ (acc.pairCounts (2, 1).co_occurrences, 1u);
  EXPECT_DOUBLE_EQ (acc.probability (1, 2), 0.5);
  EXPECT_DOUBLE_EQ (acc.probability (1, 3), 0.0);
  EXPECT_EQ (acc.pairCounts (1, 3).co_observations, 2u);
  EXPECT_DOUBLE_EQ (acc.probability (2, 3), 2.0 / 3.0);
  EXPECT_EQ (acc.pairCounts (3, 2).co_observations, 3u);
  EXPECT_DOUBLE_EQ (acc.probability (3, 4), 1.0);
  EXPECT_DOUBLE_EQ (acc.probability (2, 4), 0.0);
  EXPECT_DOUBLE_EQ (acc.probability (2, 5), 1.0);
  EXPECT_DOUBLE_EQ (acc.probability (3, 5), 1.0);
  EXPECT_EQ (acc.pairCounts (1, 5).co_observations, 0u); // never together
  EXPECT_EQ (acc.pairCounts (4, 5).co_observations, 0u);
  EXPECT_EQ (acc.pairCounts (2, 2).co_observations, 0u);
}

TEST (CooccurrenceAccumulator, SixtyFourBitIdsAndOrderIndependence)
{
  const std::uint64_t big = INVALID_FEATURE_ID - 1, mid = 1ull << 40;
  CooccurrenceAccumulator a, b;
  a.addKeyframe ({big, mid, 3}, {1, 1, 2});
  a.addKeyframe ({3, big}, {0, 0});
  b.addKeyframe ({3, big}, {0, 0});         // same keyframes, other order,
  b.addKeyframe ({mid, 3, big}, {1, 2, 1}); // other feature order
  EXPECT_TRUE (a.sameState (b));
  EXPECT_DOUBLE_EQ (a.probability (mid, big), 1.0);
  EXPECT_DOUBLE_EQ (a.probability (3, big), 0.5);
  a.setMinObservations (1);
  b.setMinObservations (1);
  const CooccurrenceGraph ga = a.graph(), gb = b.graph();
  EXPECT_EQ (ga.ids, (std::vector<std::uint64_t>{3, mid, big}));
  EXPECT_EQ (ga.ids, gb.ids);
  EXPECT_EQ ((ga.probabilities - gb.probabilities).norm(), 0.0);
  // different counts are told apart
  b.addKeyframe ({3, mid}, {0, 1});
  EXPECT_FALSE (a.sameState (b));
}

TEST (CooccurrenceAccumulator, MinObservationsFiltersTheGraph)
{
  CooccurrenceAccumulator acc = threeKeyframes();
  EXPECT_EQ (acc.getMinObservations(), 2u); // documented default

  CooccurrenceGraph g = acc.graph();
  expectWellFormed (g);
  EXPECT_EQ (g.ids, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ (g.probabilities.nonZeros(), 4); // (1,2) and (2,3); (1,3) has p = 0
  EXPECT_DOUBLE_EQ (entry (g, 1, 2), 0.5);
  EXPECT_DOUBLE_EQ (entry (g, 2, 1), 0.5);
  EXPECT_DOUBLE_EQ (entry (g, 2, 3), 2.0 / 3.0);
  EXPECT_EQ (entry (g, 1, 3), 0.0);
  EXPECT_EQ (acc.numReliableFeatures(), 3u);

  acc.setMinObservations (1);
  g = acc.graph();
  expectWellFormed (g);
  EXPECT_EQ (g.ids, (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ (g.probabilities.nonZeros(), 10); // 12 23 34 25 35
  EXPECT_DOUBLE_EQ (entry (g, 4, 3), 1.0);
  EXPECT_DOUBLE_EQ (entry (g, 5, 2), 1.0);

  acc.setMinObservations (3);
  g = acc.graph();
  EXPECT_EQ (g.ids, (std::vector<std::uint64_t>{2, 3}));
  EXPECT_EQ (g.probabilities.nonZeros(), 2);
  EXPECT_DOUBLE_EQ (entry (g, 3, 2), 2.0 / 3.0);

  acc.setMinObservations (4);
  g = acc.graph();
  EXPECT_TRUE (g.ids.empty());
  EXPECT_EQ (g.probabilities.rows(), 0);
}

TEST (CooccurrenceAccumulator, IsolatedReliableFeatureIsANodeWithoutEdges)
{
  CooccurrenceAccumulator acc;
  acc.addKeyframe ({10, 20}, {0, 1});
  acc.addKeyframe ({10, 20}, {0, 1});
  const CooccurrenceGraph g = acc.graph();
  EXPECT_EQ (g.ids, (std::vector<std::uint64_t>{10, 20}));
  EXPECT_EQ (g.probabilities.nonZeros(), 0); // co-observed twice, never co-occurring
  EXPECT_EQ (acc.pairCounts (10, 20).co_observations, 2u);
}

TEST (CooccurrenceAccumulator, SkippedLabelsAndInvalidIdsAreIgnoredEntirely)
{
  CooccurrenceAccumulator acc;
  const auto r = acc.addKeyframe ({1, 2, 3, 4, INVALID_FEATURE_ID}, {0, -1, 0, -5, 0});
  EXPECT_TRUE (r.accepted);
  EXPECT_EQ (r.added, 2u);
  EXPECT_EQ (r.skipped, 3u);
  EXPECT_EQ (r.duplicates, 0u);
  EXPECT_EQ (r.ignored(), 3u);
  EXPECT_EQ (acc.numFeatures(), 2u);
  EXPECT_FALSE (acc.hasFeature (2));
  EXPECT_FALSE (acc.hasFeature (4));
  EXPECT_FALSE (acc.hasFeature (INVALID_FEATURE_ID));
  EXPECT_EQ (acc.numPairs(), 1u);
  EXPECT_EQ (acc.pairCounts (1, 2).co_observations, 0u);
  EXPECT_DOUBLE_EQ (acc.probability (1, 3), 1.0);

  // a keyframe where everything is skipped still counts as a keyframe
  const auto r2 = acc.addKeyframe ({1, 3}, {-1, -1});
  EXPECT_TRUE (r2.accepted);
  EXPECT_EQ (r2.added, 0u);
  EXPECT_EQ (acc.numKeyframes(), 2u);
  EXPECT_EQ (acc.observations (1), 1u);
}

TEST (CooccurrenceAccumulator, DuplicateIdsKeepTheFirstOccurrence)
{
  CooccurrenceAccumulator acc;
  const auto r = acc.addKeyframe ({7, 8, 7, 9, 7}, {0, 1, 1, 0, 1});
  EXPECT_EQ (r.added, 3u);
  EXPECT_EQ (r.duplicates, 2u);
  EXPECT_EQ (r.ignored(), 2u);
  EXPECT_EQ (acc.observations (7), 1u); // never double counted
  EXPECT_EQ (acc.numPairs(), 3u);
  EXPECT_EQ (acc.pairCounts (7, 8).co_observations, 1u);
  EXPECT_EQ (acc.pairCounts (7, 8).co_occurrences, 0u); // first 7 has label 0
  EXPECT_EQ (acc.pairCounts (7, 9).co_occurrences, 1u);
  EXPECT_EQ (acc.pairCounts (7, 7).co_observations, 0u);
  acc.addKeyframe ({8, 8}, {0, 0});
  EXPECT_EQ (acc.numDuplicatesIgnored(), 3u);
  EXPECT_EQ (acc.observations (8), 2u);

  // a skipped first occurrence does not count: the next one is "the first"
  CooccurrenceAccumulator acc2;
  const auto r2 = acc2.addKeyframe ({5, 5, 6}, {-1, 3, 3});
  EXPECT_EQ (r2.skipped, 1u);
  EXPECT_EQ (r2.duplicates, 0u);
  EXPECT_DOUBLE_EQ (acc2.probability (5, 6), 1.0);
}

TEST (CooccurrenceAccumulator, MismatchedSizesAreRefused)
{
  CooccurrenceAccumulator acc = threeKeyframes();
  const CooccurrenceAccumulator before = acc;
  const auto r = acc.addKeyframe ({1, 2, 3}, {0, 0});
  EXPECT_FALSE (r.accepted);
  EXPECT_EQ (r.added, 0u);
  EXPECT_TRUE (acc.sameState (before));
  EXPECT_EQ (acc.numKeyframes(), 3u);
}

TEST (CooccurrenceAccumulator, MatchesBruteForceReferenceAndStoresOnlyPairsSeen)
{
  CooccurrenceAccumulator acc;
  Reference ref;
  randomSequence (acc, &ref, 60, 400, 40, 7u);
  EXPECT_EQ (acc.numFeatures(), ref.obs.size());
  EXPECT_EQ (acc.numPairs(),
             ref.pairs.size()); // exactly the distinct co-observed pairs
  for (const auto& o : ref.obs)
    EXPECT_EQ (acc.observations (o.first), o.second);
  for (const auto& p : ref.pairs) {
    const auto c = acc.pairCounts (p.first.first, p.first.second);
    EXPECT_EQ (c.co_observations, p.second.first);
    EXPECT_EQ (c.co_occurrences, p.second.second);
  }
  // graph: every reliable pair with p > 0 and nothing else
  acc.setMinObservations (3);
  const CooccurrenceGraph g = acc.graph();
  expectWellFormed (g);
  std::size_t expected_edges = 0;
  std::size_t expected_nodes = 0;
  for (const auto& o : ref.obs)
    expected_nodes += o.second >= 3;
  for (const auto& p : ref.pairs)
    if (ref.obs[p.first.first] >= 3 && ref.obs[p.first.second] >= 3 &&
        p.second.second > 0) {
      ++expected_edges;
      EXPECT_DOUBLE_EQ (entry (g, p.first.first, p.first.second),
                        static_cast<double> (p.second.second) / p.second.first);
    }
  EXPECT_EQ (g.ids.size(), expected_nodes);
  EXPECT_EQ (static_cast<std::size_t> (g.probabilities.nonZeros()), 2 * expected_edges);
}

TEST (CooccurrenceAccumulator, MemoryGrowsWithPairsNotWithFeaturesSquared)
{
  // 100 000 features in disjoint keyframes of 10: 450 000 pairs, while
  // features^2 / 2 would be 5e9.
  CooccurrenceAccumulator acc;
  std::vector<std::uint64_t> ids (10);
  const std::vector<int> labels (10, 0);
  for (std::uint64_t k = 0; k < 10000; ++k) {
    for (std::uint64_t i = 0; i < 10; ++i)
      ids[i] = k * 10 + i;
    acc.addKeyframe (ids, labels);
  }
  EXPECT_EQ (acc.numFeatures(), 100000u);
  EXPECT_EQ (acc.numPairs(), 450000u);
  const double per_pair = static_cast<double> (acc.pairTableBytes()) / acc.numPairs();
  EXPECT_LE (per_pair, 2.0 * 12.0 * 8.0 / 7.0 + 1e-9); // 12-byte slots, >= 7/16 full
  EXPECT_LT (acc.memoryBytes(), 40u * 1000 * 1000);

  // revisiting adds no pair
  acc.addKeyframe ({0, 1, 2}, {0, 0, 0});
  EXPECT_EQ (acc.numPairs(), 450000u);
  EXPECT_EQ (acc.pairCounts (0, 2).co_observations, 2u);
}

TEST (CooccurrenceAccumulator, WritesMclAbcFormat)
{
  CooccurrenceAccumulator acc = threeKeyframes();
  acc.addKeyframe ({1, 2, 6}, {0, 0, 1});
  acc.addKeyframe ({6}, {0});
  // reliable: 1 (3 obs), 2 (4), 3 (3), 6 (2); edges 1-2 (2/3), 2-3 (2/3); 6 isolated
  std::ostringstream os;
  ASSERT_TRUE (acc.writeAbc (os));
  EXPECT_EQ (os.str(),
             "1\t2\t0.66666666666666663\n2\t3\t0.66666666666666663\n6\t6\t1\n");
  std::ostringstream from_graph;
  ASSERT_TRUE (pcl::live_cluster::writeAbc (acc.graph(), from_graph));
  EXPECT_EQ (from_graph.str(), os.str());
  std::ostringstream no_isolated;
  ASSERT_TRUE (acc.writeAbc (no_isolated, false));
  EXPECT_EQ (no_isolated.str(),
             "1\t2\t0.66666666666666663\n2\t3\t0.66666666666666663\n");
  std::string error;
  const std::string path = scratchDir() + "/graph.abc";
  ASSERT_TRUE (acc.writeAbc (path, &error)) << error;
  const auto bytes = readAll (path);
  EXPECT_EQ (std::string (bytes.begin(), bytes.end()), os.str());
}

TEST (CooccurrenceAccumulator, AbcExportIsReadByMcl)
{
  // planted groups: 4 x 20 features, keyframes see 30 random ones, labels =
  // group with 10 % noise; one reliable feature (999) without edges.
  if (std::system ("command -v mcl > /dev/null 2>&1") != 0) {
    const char* ci = std::getenv ("CI");
    if (ci && std::string (ci) == "true")
      FAIL() << "mcl (Debian package mcl) is required in CI";
    GTEST_SKIP() << "mcl not installed";
  }
  CooccurrenceAccumulator acc;
  std::mt19937 rng (1);
  for (int k = 0; k < 60; ++k) {
    std::vector<std::uint64_t> ids;
    std::vector<int> labels;
    for (int i = 0; i < 30; ++i) {
      const std::uint64_t id = 100 + rng() % 80;
      ids.push_back (id);
      labels.push_back (rng() % 10 == 0 ? 7 : static_cast<int> ((id - 100) / 20));
    }
    acc.addKeyframe (ids, labels);
  }
  acc.addKeyframe ({999}, {0});
  acc.addKeyframe ({999}, {0});
  const std::string abc = scratchDir() + "/planted.abc",
                    out = scratchDir() + "/planted.mcl";
  ASSERT_TRUE (acc.writeAbc (abc, nullptr));
  const std::string cmd =
      "mcl '" + abc + "' --abc -I 2 -o '" + out + "' > /dev/null 2>&1";
  ASSERT_EQ (std::system (cmd.c_str()), 0) << cmd;
  std::ifstream is (out);
  std::vector<std::set<std::uint64_t>> clusters;
  for (std::string line; std::getline (is, line);) {
    std::istringstream ls (line);
    std::set<std::uint64_t> c;
    for (std::uint64_t id; ls >> id;)
      c.insert (id);
    clusters.push_back (c);
  }
  ASSERT_EQ (clusters.size(), 5u);
  std::set<std::set<std::uint64_t>> expected;
  for (std::uint64_t g = 0; g < 4; ++g) {
    std::set<std::uint64_t> c;
    for (std::uint64_t i = 0; i < 20; ++i)
      c.insert (100 + 20 * g + i);
    expected.insert (c);
  }
  expected.insert ({999});
  EXPECT_EQ (std::set<std::set<std::uint64_t>> (clusters.begin(), clusters.end()),
             expected);
}

TEST (CooccurrenceAccumulator, SaveLoadRoundTrip)
{
  CooccurrenceAccumulator acc;
  randomSequence (acc, nullptr, 80, 500, 50, 11u);
  acc.setUserBlob ({1, 2, 3, 0, 255});
  const std::string path = scratchDir() + "/roundtrip.plcc";
  std::string error;
  ASSERT_TRUE (acc.save (path, &error)) << error;

  CooccurrenceAccumulator loaded (5);
  ASSERT_TRUE (loaded.load (path, &error)) << error;
  EXPECT_TRUE (loaded.sameState (acc));
  EXPECT_EQ (loaded.getMinObservations(), 5u); // parameters are not state
  EXPECT_EQ (loaded.getUserBlob(), (std::vector<std::uint8_t>{1, 2, 3, 0, 255}));
  EXPECT_EQ (loaded.featureIds(), acc.featureIds());
  loaded.setMinObservations (acc.getMinObservations());
  const CooccurrenceGraph a = acc.graph(), b = loaded.graph();
  EXPECT_EQ (a.ids, b.ids);
  EXPECT_EQ ((a.probabilities - b.probabilities).norm(), 0.0);

  // the loaded state keeps working exactly like the original
  randomSequence (acc, nullptr, 20, 700, 50, 12u);
  randomSequence (loaded, nullptr, 20, 700, 50, 12u);
  EXPECT_TRUE (loaded.sameState (acc));
  // the graph too: load rebuilds the lists of pairs that co-occurred
  const CooccurrenceGraph c = acc.graph(), d = loaded.graph();
  expectWellFormed (d);
  EXPECT_EQ (c.ids, d.ids);
  EXPECT_EQ (c.probabilities.nonZeros(), d.probabilities.nonZeros());
  EXPECT_EQ ((c.probabilities - d.probabilities).norm(), 0.0);

  // save is deterministic: same history, same bytes
  const std::string again = scratchDir() + "/roundtrip2.plcc";
  ASSERT_TRUE (acc.save (path, &error));
  ASSERT_TRUE (loaded.save (again, &error));
  EXPECT_EQ (readAll (path), readAll (again));

  // empty accumulator round trip
  CooccurrenceAccumulator empty;
  ASSERT_TRUE (empty.save (path, &error)) << error;
  ASSERT_TRUE (loaded.load (path, &error)) << error;
  EXPECT_EQ (loaded.numFeatures(), 0u);
  EXPECT_EQ (loaded.numKeyframes(), 0u);
  EXPECT_TRUE (loaded.getUserBlob().empty());
}

TEST (CooccurrenceAccumulator, FileLayoutIsLittleEndianAsDocumented)
{
  CooccurrenceAccumulator acc;
  acc.addKeyframe ({0x0102030405060708ull, 9}, {0, 0});
  acc.setUserBlob ({0xAB});
  const std::string path = scratchDir() + "/layout.plcc";
  ASSERT_TRUE (acc.save (path));
  const auto f = readAll (path);
  // 24 header + payload (24 + 2*12 + 2*4 + 1*12 + 8 + 1 = 77) + 4 trailer
  ASSERT_EQ (f.size(), 24u + 77u + 4u);
  EXPECT_EQ (std::string (f.begin(), f.begin() + 7), "PLCCOOC");
  EXPECT_EQ (f[7], 0);
  EXPECT_EQ (f[8], 1); // version 1, little-endian
  EXPECT_EQ (f[9] | f[10] | f[11], 0);
  EXPECT_EQ (f[16], 77);
  EXPECT_EQ (f[24], 1); // one keyframe
  EXPECT_EQ (f[32], 2); // two features
  EXPECT_EQ (f[40], 1); // one pair
  // features in dense order: a keyframe's new ids are numbered in ascending id order
  EXPECT_EQ (f[48], 9);
  EXPECT_EQ (f[60], 0x08); // second id, lowest byte first
  EXPECT_EQ (f[67], 0x01);
  EXPECT_EQ (f[f.size() - 5], 0xAB); // blob just before the trailer
  std::uint32_t c = 0;
  for (int i = 3; i >= 0; --i)
    c = (c << 8) | f[f.size() - 4 + i];
  EXPECT_EQ (c, crc32 (f.data(), f.size() - 4));
  // the standard check value of CRC-32
  const std::string check = "123456789";
  EXPECT_EQ (crc32 (reinterpret_cast<const std::uint8_t*> (check.data()), 9),
             0xCBF43926u);
}

class CheckpointRefusal : public ::testing::Test {
protected:
  void
  SetUp () override
  {
    CooccurrenceAccumulator small = threeKeyframes();
    small.setUserBlob ({42, 43});
    path_ = scratchDir() + "/small.plcc";
    ASSERT_TRUE (small.save (path_));
    good_ = readAll (path_);
    // the accumulator whose state must survive every failed load
    randomSequence (current_, nullptr, 5, 30, 8, 3u);
    current_.setUserBlob ({9, 9, 9});
    before_ = current_;
    victim_ = scratchDir() + "/victim.plcc";
  }

  /** Loads \a bytes and expects a refusal that leaves the state untouched. */
  void
  expectRefused (const std::vector<std::uint8_t>& bytes,
                 const std::string& what,
                 const std::string& message_part = "")
  {
    writeAll (victim_, bytes);
    std::string error;
    EXPECT_FALSE (current_.load (victim_, &error)) << what;
    EXPECT_NE (error.find (victim_), std::string::npos) << what << ": " << error;
    if (!message_part.empty()) {
      EXPECT_NE (error.find (message_part), std::string::npos) << what << ": " << error;
    }
    EXPECT_TRUE (current_.sameState (before_)) << what;
  }

  std::string path_, victim_;
  std::vector<std::uint8_t> good_;
  CooccurrenceAccumulator current_, before_;
};

TEST_F (CheckpointRefusal, GoodFileLoads)
{
  CooccurrenceAccumulator acc;
  writeAll (victim_, good_);
  std::string error;
  ASSERT_TRUE (acc.load (victim_, &error)) << error;
  CooccurrenceAccumulator expected = threeKeyframes();
  expected.setUserBlob ({42, 43});
  EXPECT_TRUE (acc.sameState (expected));
}

TEST_F (CheckpointRefusal, MissingFile)
{
  std::string error;
  const std::string missing = scratchDir() + "/does_not_exist.plcc";
  EXPECT_FALSE (current_.load (missing, &error));
  EXPECT_NE (error.find (missing), std::string::npos) << error;
  EXPECT_NE (error.find ("cannot open"), std::string::npos) << error;
  EXPECT_TRUE (current_.sameState (before_));
}

TEST_F (CheckpointRefusal, TruncatedAtEveryLength)
{
  for (std::size_t n = 0; n < good_.size(); ++n)
    expectRefused (std::vector<std::uint8_t> (good_.begin(), good_.begin() + n),
                   "truncated to " + std::to_string (n) + " bytes",
                   "truncated");
  // trailing garbage is refused too
  auto longer = good_;
  longer.push_back (0);
  expectRefused (longer, "one extra byte", "size mismatch");
}

TEST_F (CheckpointRefusal, EverySingleBitFlip)
{
  for (std::size_t i = 0; i < good_.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      auto bad = good_;
      bad[i] ^= static_cast<std::uint8_t> (1u << bit);
      // past the header, the checksum is what reports the corruption
      expectRefused (bad,
                     "bit " + std::to_string (bit) + " of byte " + std::to_string (i),
                     i >= 24 ? "checksum mismatch" : "");
    }
  // and a flip in the payload is reported as corruption
  auto bad = good_;
  bad[40] ^= 0x10;
  expectRefused (bad, "payload flip", "checksum mismatch");
}

TEST_F (CheckpointRefusal, WrongMagic)
{
  auto bad = good_;
  bad[0] = 'X';
  fixChecksum (bad);
  expectRefused (bad, "wrong magic", "bad magic");
  expectRefused (std::vector<std::uint8_t>{'h', 'e', 'l', 'l', 'o', '\n'},
                 "text file",
                 "bad magic");
}

TEST_F (CheckpointRefusal, OtherVersion)
{
  for (std::uint8_t v : {0, 2, 7}) {
    auto bad = good_;
    bad[8] = v;
    fixChecksum (bad);
    expectRefused (
        bad, "version " + std::to_string (v), "version " + std::to_string (v));
  }
}

TEST_F (CheckpointRefusal, InconsistentContentWithValidChecksum)
{
  // co_occurrences > co_observations on the first pair, checksum recomputed:
  // a forged file is still refused by the structural checks.
  // layout: 24 header, 24 counts, 5 x 12 features, then u32 degree of feature 0
  const std::size_t first_pair = 24 + 24 + 5 * 12 + 4;
  auto bad = good_;
  bad[first_pair + 8] = 200; // co_occurrences of pair (1, 2)
  fixChecksum (bad);
  expectRefused (bad, "forged counts", "inconsistent");
  auto bad2 = good_;
  bad2[first_pair] = 0; // neighbour index 0 == owner
  fixChecksum (bad2);
  expectRefused (bad2, "forged neighbour", "inconsistent");
}

TEST (CooccurrenceAccumulatorCheckpoint, StaleTmpFromACrashedSaveIsIgnored)
{
  const std::string path = scratchDir() + "/crash.plcc";
  const CooccurrenceAccumulator old_state = threeKeyframes();
  ASSERT_TRUE (old_state.save (path));
  // a crashed save left a half-written path.tmp behind
  auto partial = readAll (path);
  partial.resize (partial.size() / 2);
  writeAll (path + ".tmp", partial);

  CooccurrenceAccumulator acc;
  std::string error;
  ASSERT_TRUE (acc.load (path, &error)) << error;
  EXPECT_TRUE (acc.sameState (old_state));

  // the next save overwrites the stale tmp and replaces the file completely
  acc.addKeyframe ({100, 101}, {0, 0});
  ASSERT_TRUE (acc.save (path, &error)) << error;
  EXPECT_NE (::access ((path + ".tmp").c_str(), F_OK), 0); // renamed away
  CooccurrenceAccumulator reloaded;
  ASSERT_TRUE (reloaded.load (path, &error)) << error;
  EXPECT_TRUE (reloaded.sameState (acc));
}

TEST (CooccurrenceAccumulatorCheckpoint, SaveIntoMissingDirectoryFailsAndKeepsNothing)
{
  const CooccurrenceAccumulator acc = threeKeyframes();
  std::string error;
  EXPECT_FALSE (acc.save (scratchDir() + "/no/such/dir/x.plcc", &error));
  EXPECT_NE (error.find ("x.plcc"), std::string::npos) << error;
  EXPECT_FALSE (std::filesystem::exists (scratchDir() + "/no"));

  // The temporary file is written but cannot replace the target (here a
  // folder; for root a read-only folder would not stop the write): the save
  // fails, names the path and leaves neither a temporary file nor a change.
  const std::string target = scratchDir() + "/occupied.plcc";
  std::filesystem::create_directories (target + "/inside");
  error.clear();
  EXPECT_FALSE (acc.save (target, &error));
  EXPECT_NE (error.find ("occupied.plcc"), std::string::npos) << error;
  EXPECT_FALSE (std::filesystem::exists (target + ".tmp"))
      << "the temporary file was left behind";
  EXPECT_TRUE (std::filesystem::is_directory (target + "/inside"));

  // A read-only folder refuses the temporary file itself (not for root).
  const std::string locked = scratchDir() + "/read_only";
  std::filesystem::create_directories (locked);
  std::filesystem::permissions (
      locked, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  if (::geteuid() != 0) {
    error.clear();
    EXPECT_FALSE (acc.save (locked + "/x.plcc", &error));
    EXPECT_NE (error.find ("x.plcc"), std::string::npos) << error;
    EXPECT_TRUE (std::filesystem::is_empty (locked));
  }
  std::filesystem::permissions (locked, std::filesystem::perms::owner_all);
}

TEST (CooccurrenceAccumulatorCheckpoint, KilledSaveLeavesOldOrNewCompleteFile)
{
  // A child process saves a large state over an existing checkpoint again and
  // again and is SIGKILLed at varied moments; every time, the file at path
  // must load and be either the old or the new state.
  const std::string path = scratchDir() + "/killed.plcc";
  CooccurrenceAccumulator old_state = threeKeyframes();
  CooccurrenceAccumulator new_state;
  randomSequence (new_state, nullptr, 100, 2000, 120, 5u); // a few MB on disk
  // kill moments spread over about three save durations
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE (new_state.save (scratchDir() + "/killed_timing.plcc"));
  const int save_us =
      static_cast<int> (std::chrono::duration_cast<std::chrono::microseconds> (
                            std::chrono::steady_clock::now() - t0)
                            .count());
  RecordProperty ("save_us", save_us);
  std::mt19937 rng (1);
  int saw_old = 0, saw_new = 0;
  for (int trial = 0; trial < 12; ++trial) {
    // The last trial waits long enough for several saves to complete.
    const int wait_us =
        trial == 11 ? 10 * save_us + 200000
                    : std::uniform_int_distribution<int> (0, 3 * save_us + 1000) (rng);
    ASSERT_TRUE (old_state.save (path));
    const pid_t child = ::fork();
    ASSERT_GE (child, 0);
    if (child == 0) {
      for (;;)
        new_state.save (path);
      ::_exit (0);
    }
    std::this_thread::sleep_for (std::chrono::microseconds (wait_us));
    ::kill (child, SIGKILL);
    int status = 0;
    ::waitpid (child, &status, 0);
    CooccurrenceAccumulator acc;
    std::string error;
    ASSERT_TRUE (acc.load (path, &error)) << "trial " << trial << ": " << error;
    if (acc.sameState (old_state))
      ++saw_old;
    else if (acc.sameState (new_state))
      ++saw_new;
    else
      ADD_FAILURE() << "trial " << trial << ": neither the old nor the new state";
  }
  EXPECT_EQ (saw_old + saw_new, 12);
  EXPECT_GT (saw_new, 0) << "no save over the old checkpoint ever completed";
  RecordProperty ("saw_old", saw_old);
  RecordProperty ("saw_new", saw_new);
}
