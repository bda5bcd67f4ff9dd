// Scoring finished sequence runs, and the whole pipeline on a generated scene.
#include "test_support.h"
#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/evaluation/sequence_evaluation.h>
#include <pcl_live_cluster/evaluation/synthetic_scene.h>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

TEST (ClusteringMetrics, HandComputedValues)
{
  // Identical partitions up to renaming.
  EXPECT_DOUBLE_EQ (plc::adjustedRandIndex ({0, 0, 1, 1}, {5, 5, 7, 7}), 1.0);
  EXPECT_DOUBLE_EQ (plc::normalizedMutualInformation ({0, 0, 1, 1}, {5, 5, 7, 7}), 1.0);
  // a = {0,0,0,1,1,1}, b = {0,0,1,1,2,2}: contingency [[2,1,0],[0,1,2]];
  // sum C(nij,2) = 2, sum C(ai,2) = 6, sum C(bj,2) = 3, C(6,2) = 15:
  // expected = 6*3/15 = 1.2, max = 4.5, ARI = (2 - 1.2) / (4.5 - 1.2) = 0.2424...
  EXPECT_NEAR (plc::adjustedRandIndex ({0, 0, 0, 1, 1, 1}, {0, 0, 1, 1, 2, 2}),
               0.8 / 3.3,
               1e-12);
  // NMI of the same: cells 2,1,1,2 of 6 with marginals 1/2 and 1/3:
  //   I = 2 * (1/3) log((1/3) / (1/6)) + 2 * (1/6) log((1/6) / (1/6)) = (2/3) log 2;
  //   H(a) = log 2, H(b) = log 3; NMI = I / ((H(a) + H(b)) / 2).
  const double i = 2.0 / 3.0 * std::log (2.0);
  EXPECT_NEAR (
      plc::normalizedMutualInformation ({0, 0, 0, 1, 1, 1}, {0, 0, 1, 1, 2, 2}),
      i / (0.5 * (std::log (2.0) + std::log (3.0))),
      1e-12);
  // Independent: one cluster against two.
  EXPECT_DOUBLE_EQ (plc::adjustedRandIndex ({0, 0, 1, 1}, {0, 0, 0, 0}), 0.0);
  EXPECT_DOUBLE_EQ (plc::normalizedMutualInformation ({0, 0, 1, 1}, {0, 0, 0, 0}), 0.0);
}

namespace {
void
writeRun (const fs::path& dir,
          const std::vector<std::tuple<std::uint64_t, double, double, std::uint32_t>>&
              features,
          const std::vector<std::vector<std::pair<std::uint64_t, int>>>& keyframes)
{
  fs::create_directories (dir / "keyframes");
  std::ofstream map (dir / "map_features.csv");
  map << "feature_id,x,y,z,cluster\n";
  for (const auto& [id, x, y, c] : features)
    map << id << "," << x << "," << y << ",1," << c << "\n";
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    std::ofstream kf (dir / "keyframes" / ("kf" + std::to_string (k) + ".csv"));
    kf << "feature_id,cluster\n";
    for (const auto& [id, c] : keyframes[k])
      kf << id << "," << c << "\n";
  }
  std::ofstream t (dir / "timings.csv");
  t << "type,index,keyframes,features,edges,clusters,ms,graph_ms,stability\n"
    << "global,0,1,4,2,2,1,0.1,1\nglobal,1,2,4,2,2,1,0.1,0.5\nglobal,2,3,4,2,2,1,0.1,"
       "1\n";
}
} // namespace

TEST (SequenceEvaluation, ScoresAgainstTruthOverTimeAndAcrossRuns)
{
  const fs::path dir = plc_test::tempDir ("seqeval");
  // Two objects: x < 0 is object 1, x > 0 object 2. Run A gets them right;
  // its keyframes mixed one feature up. Run B, shifted by 2 mm and with other
  // ids, splits object 2.
  writeRun (dir / "a",
            {{1, -1.0, 0, 7}, {2, -1.1, 0, 7}, {3, 1.0, 0, 9}, {4, 1.1, 0, 9}},
            {{{1, 0}, {2, 0}, {3, 1}, {4, 1}}, {{1, 0}, {2, 1}, {3, 1}, {4, 1}}});
  writeRun (dir / "b",
            {{11, -1.002, 0, 3}, {12, -1.1, 0, 3}, {13, 1.0, 0, 4}, {14, 1.1, 0, 5}},
            {});
  plc::SequenceRunResult a, b;
  std::string error;
  ASSERT_TRUE (plc::loadSequenceRun ((dir / "a").string(), a, &error)) << error;
  ASSERT_TRUE (plc::loadSequenceRun ((dir / "b").string(), b, &error)) << error;
  const plc::TruthFunction truth = [] (const Eigen::Vector3d& p) {
    return p.x() < 0 ? 1 : 2;
  };
  const auto sa = plc::scoreSequenceRun (a, truth);
  EXPECT_EQ (sa.features, 4u);
  EXPECT_DOUBLE_EQ (sa.ari, 1.0);
  EXPECT_EQ (sa.clusters, 2u);
  EXPECT_NEAR (sa.nmi, 1.0, 1e-12);
  // Keyframe ARIs by hand: the first keyframe is exact (1). The second,
  // truth {1,1,2,2} against {0,1,1,1}: contingency [[1,1],[0,2]];
  // sum C(nij,2) = 1, sum C(ai,2) = 2, sum C(bj,2) = 0 + 3 = 3, C(4,2) = 6;
  // expected = 2 * 3 / 6 = 1, max = 2.5, ARI = (1 - 1) / (2.5 - 1) = 0.
  // Mean 0.5.
  EXPECT_NEAR (sa.keyframe_ari, 0.5, 1e-12);
  EXPECT_NEAR (
      sa.mean_stability, 0.75, 1e-12); // global runs after the first: 0.5 and 1
  std::size_t shared = 0;
  const double agreement = plc::crossRunAgreement (a, b, 0.01, &shared);
  EXPECT_EQ (shared, 4u);
  // By hand, {7,7,9,9} against {3,3,4,5}: contingency [[2,0,0],[0,1,1]];
  // sum C(nij,2) = 1, sum C(ai,2) = 2, sum C(bj,2) = 1, C(4,2) = 6;
  // expected = 2 * 1 / 6 = 1/3, max = 1.5, ARI = (2/3) / (7/6) = 4/7.
  EXPECT_NEAR (agreement, 4.0 / 7.0, 1e-12);
  // The 2 mm shift no longer matches: features 2, 3, 4 against 12, 13, 14,
  // {7,9,9} against {3,4,5}: sum C(nij,2) = 0, sum C(ai,2) = 1,
  // sum C(bj,2) = 0; expected 0, max 0.5, ARI = 0.
  EXPECT_NEAR (plc::crossRunAgreement (a, b, 0.001, &shared), 0.0, 1e-12);
  EXPECT_EQ (shared, 3u);

  // Bad input names the file.
  {
    std::ofstream bad (dir / "a" / "map_features.csv", std::ios::app);
    bad << "1,2,three,4,5\n";
  }
  EXPECT_FALSE (plc::loadSequenceRun ((dir / "a").string(), a, &error));
  EXPECT_NE (error.find ("map_features.csv:6"), std::string::npos) << error;
  EXPECT_FALSE (plc::loadSequenceRun ((dir / "none").string(), a, &error));
}

TEST (SequenceEvaluation, GeneratedSceneEndToEnd)
{
  // Render a sweep past the synthetic tabletop, run the whole pipeline on the
  // RGB-D frames (tracking, keyframes, clustering, MCL), and score the
  // persistent clusters against the scene's objects.
  const fs::path dir = plc_test::tempDir ("seqeval_e2e");
  const plc::SyntheticScene scene;
  std::string error;
  ASSERT_TRUE (
      plc::writeSyntheticSequence (scene,
                                   plc::makeCameraPath (plc::CameraPath::Sweep, 24),
                                   plc::syntheticDefaultIntrinsics(),
                                   (dir / "sweep").string(),
                                   &error))
      << error;
  // The paper's keyframe stage (-method paper): over-segmented keyframes that
  // the co-occurrence statistics join, the paper's claim checked below. The
  // default method is scored at the end.
  const std::string cmd = plc_test::appDir() + "/pcl_live_cluster_sequence " +
                          (dir / "sweep").string() + " -o " + (dir / "out").string() +
                          " -method paper -export_abc " + (dir / "graph.abc").string() +
                          " > " + (dir / "log").string() + " 2>&1";
  ASSERT_EQ (std::system (cmd.c_str()), 0);
  plc::SequenceRunResult run;
  ASSERT_TRUE (plc::loadSequenceRun ((dir / "out").string(), run, &error)) << error;
  const auto s = plc::scoreSequenceRun (
      run, [&] (const Eigen::Vector3d& p) { return scene.objectAt (p, 0.02); });
  std::cout << "synthetic sweep: " << s.features << " features, persistent ARI "
            << s.ari << " NMI " << s.nmi << " (" << s.clusters << " clusters, "
            << s.objects << " objects), keyframe ARI " << s.keyframe_ari
            << ", stability " << s.mean_stability << std::endl;
  EXPECT_GT (s.features, 250u);
  EXPECT_GE (s.objects, 6u);
  // What the paper-default pipeline reaches here (measured 0.55 / NMI 0.80 on
  // 40 frames): the clusters are mostly single objects, some objects split.
  EXPECT_GE (s.ari, 0.45);
  EXPECT_GE (s.nmi, 0.70);
  EXPECT_GT (s.ari, s.keyframe_ari)
      << "the persistent clusters must beat single keyframes";
  EXPECT_GE (s.mean_stability, 0.9);
  // The same through the eval app's sequence mode.
  const std::string eval = plc_test::appDir() + "/pcl_live_cluster_eval sequence " +
                           (dir / "out").string() + " " + (dir / "sweep").string() +
                           " -json " + (dir / "seq.json").string() + " > " +
                           (dir / "eval.log").string() + " 2>&1";
  ASSERT_EQ (std::system (eval.c_str()), 0);
  // Its JSON holds the scores computed above in this process (6 digits).
  const std::string text = plc_test::readFile (dir / "seq.json");
  const auto field = [&] (const std::string& key) {
    const std::size_t at = text.find ("\"" + key + "\": ");
    EXPECT_NE (at, std::string::npos) << key << " missing in\n" << text;
    return at == std::string::npos ? -1e9
                                   : std::stod (text.substr (at + key.size() + 4));
  };
  EXPECT_EQ (field ("features"), static_cast<double> (s.features)) << text;
  EXPECT_NEAR (field ("ari"), s.ari, 1e-5 * std::max (1.0, std::abs (s.ari))) << text;
  EXPECT_NEAR (field ("nmi"), s.nmi, 1e-5) << text;
  EXPECT_EQ (field ("clusters"), static_cast<double> (s.clusters)) << text;
  EXPECT_EQ (field ("objects"), static_cast<double> (s.objects)) << text;
  EXPECT_NEAR (field ("keyframe_ari"), s.keyframe_ari, 1e-5) << text;
  EXPECT_NEAR (field ("stability"), s.mean_stability, 1e-5) << text;
  const std::string bad = plc_test::appDir() + "/pcl_live_cluster_eval sequence " +
                          (dir / "out").string() + " " + (dir / "out").string() +
                          " > /dev/null 2>&1";
  EXPECT_NE (std::system (bad.c_str()), 0)
      << "a TRUTH without scene.txt must be refused";
  // Its co-occurrence graph: our MCL equals the reference mcl.
  plc_test::expectSameClustersAsMcl ((dir / "graph.abc").string());

  // The default method (dense on RGB-D): keyframes already near the objects,
  // and the persistent clusters keep that (measured 0.973 against 0.974 per
  // keyframe, 7 clusters for 8 objects: the table's few features join the
  // objects they touch).
  const std::string dense_cmd = plc_test::appDir() + "/pcl_live_cluster_sequence " +
                                (dir / "sweep").string() + " -o " +
                                (dir / "dense").string() + " > " +
                                (dir / "dense.log").string() + " 2>&1";
  ASSERT_EQ (std::system (dense_cmd.c_str()), 0)
      << plc_test::readFile (dir / "dense.log");
  plc::SequenceRunResult dense_run;
  ASSERT_TRUE (plc::loadSequenceRun ((dir / "dense").string(), dense_run, &error))
      << error;
  const auto d = plc::scoreSequenceRun (
      dense_run, [&] (const Eigen::Vector3d& p) { return scene.objectAt (p, 0.02); });
  std::cout << "default method: persistent ARI " << d.ari << " (" << d.clusters
            << " clusters), keyframe ARI " << d.keyframe_ari << std::endl;
  EXPECT_GE (d.ari, 0.95);
  EXPECT_GE (d.ari, d.keyframe_ari - 0.01);
  EXPECT_GT (d.ari, s.ari) << "the default method must beat the paper's";
}
