// Tests of the single keyframe clustering stage (paper section 2.1).
#include "test_support.h"
#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/keyframe/appearance.h>
#include <pcl_live_cluster/keyframe/feature_similarity.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>
#include <pcl_live_cluster/keyframe/medoid_shift.h>
#include <pcl_live_cluster/keyframe/min_max_cut_agglomeration.h>
#include <pcl_live_cluster/keyframe/relative_distance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace plc = pcl::live_cluster;
using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

namespace {
pcl::PointXYZRGB
point (float x, float y, float z, std::uint8_t r, std::uint8_t g, std::uint8_t b)
{
  pcl::PointXYZRGB p;
  p.x = x;
  p.y = y;
  p.z = z;
  p.r = r;
  p.g = g;
  p.b = b;
  return p;
}

// Cluster label of every point (-1: in no cluster).
std::vector<std::int64_t>
labelsOf (const std::vector<pcl::PointIndices>& clusters, std::size_t n)
{
  std::vector<std::int64_t> l (n, -1);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto i : clusters[c].indices)
      l[static_cast<std::size_t> (i)] = static_cast<std::int64_t> (c);
  return l;
}

std::vector<pcl::PointIndices>
cluster (const Cloud::Ptr& cloud)
{
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (cloud);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  return clusters;
}

// Three groups of 20 features; truth = group index.
struct Groups {
  Cloud::Ptr cloud{new Cloud};
  std::vector<std::int64_t> truth;
};

Groups
makeGroups (bool separate_colour, bool separate_space, unsigned seed)
{
  Groups g;
  std::mt19937 rng (seed);
  std::uniform_real_distribution<float> u (-1.0f, 1.0f);
  const std::uint8_t colours[3][3] = {{220, 30, 30}, {30, 200, 40}, {40, 40, 230}};
  for (int group = 0; group < 3; ++group)
    for (int k = 0; k < 20; ++k) {
      float x, y;
      if (separate_space) {
        x = -0.6f + 0.6f * group + 0.02f * u (rng);
        y = 0.02f * u (rng);
      }
      else {
        // No geometric cue at all: every feature at the same point, so
        // dGeom has zero range and Eq. 2 leaves it out.
        x = 0.1f;
        y = 0.2f;
      }
      const int c = separate_colour ? group : 0;
      g.cloud->push_back (
          point (x, y, 2.0f, colours[c][0], colours[c][1], colours[c][2]));
      g.truth.push_back (group);
    }
  return g;
}
} // namespace

TEST (ChiSquared, HandComputedValues)
{
  // 0.5 * [(0.5-0.5)^2/1 + (0.5-0)^2/0.5 + (0-0.5)^2/0.5] = 0.5
  const float a[4] = {0.5f, 0.5f, 0.0f, 0.0f};
  const float b[4] = {0.5f, 0.0f, 0.5f, 0.0f};
  EXPECT_FLOAT_EQ (plc::chiSquaredDistance (a, b, 4), 0.5f);
  EXPECT_FLOAT_EQ (plc::chiSquaredDistance (a, a, 4), 0.0f);
  const float c[4] = {0.0f, 0.0f, 0.25f, 0.75f};
  EXPECT_FLOAT_EQ (plc::chiSquaredDistance (a, c, 4), 1.0f); // disjoint support
  // 0.5 * [(0.2-0.6)^2/0.8 + (0.8-0.4)^2/1.2] = 0.5 * (0.2 + 0.13333)
  const float d[2] = {0.2f, 0.8f}, e[2] = {0.6f, 0.4f};
  EXPECT_NEAR (
      plc::chiSquaredDistance (d, e, 2), 0.5 * (0.16 / 0.8 + 0.16 / 1.2), 1e-6);

  plc::HistogramMatrix h (3, 4);
  h << 0.5f, 0.5f, 0.0f, 0.0f, 0.5f, 0.0f, 0.5f, 0.0f, 0.0f, 0.0f, 0.25f, 0.75f;
  const Eigen::MatrixXf m = plc::chiSquaredDistanceMatrix (h);
  EXPECT_FLOAT_EQ (m (0, 1), 0.5f);
  EXPECT_FLOAT_EQ (m (1, 0), 0.5f);
  EXPECT_FLOAT_EQ (m (0, 2), 1.0f);
  EXPECT_FLOAT_EQ (m (2, 2), 0.0f);
}

TEST (Histogram, PatchAndPointColour)
{
  plc::HistogramParameters params;                       // 15x15, 16 bins
  cv::Mat img (20, 20, CV_8UC3, cv::Scalar (0, 0, 255)); // pure red (BGR)
  std::vector<float> h (48, 0.0f);
  EXPECT_EQ (plc::accumulateImagePatch (img, 10, 10, params, h.data()), 225);
  EXPECT_EQ (h[15], 225.0f);     // R = 255 -> bin 15
  EXPECT_EQ (h[16 + 0], 225.0f); // G = 0
  EXPECT_EQ (h[32 + 0], 225.0f); // B = 0
  std::fill (h.begin(), h.end(), 0.0f);
  // Corner: the patch is clipped to 8 x 8 pixels.
  EXPECT_EQ (plc::accumulateImagePatch (img, 0, 0, params, h.data()), 64);
  std::fill (h.begin(), h.end(), 0.0f);
  EXPECT_EQ (plc::accumulateImagePatch (img, -30, 5, params, h.data()), 0);
  plc::accumulateColour (128, 64, 255, params, h.data());
  EXPECT_EQ (h[8], 1.0f);
  EXPECT_EQ (h[16 + 4], 1.0f);
  EXPECT_EQ (h[32 + 15], 1.0f);
}

TEST (RelativeDistance, Equation1HandComputed)
{
  const Eigen::Vector3f c (0, 0, 0);
  // |xi - xj|^2 = 2, max(1, 1) = 1
  EXPECT_FLOAT_EQ (plc::relativeSquaredDistance ({1, 0, 0}, {0, 1, 0}, c), 2.0f);
  // |xi - xj|^2 = 25, max(9, 16) = 16
  EXPECT_FLOAT_EQ (plc::relativeSquaredDistance ({3, 0, 0}, {0, 4, 0}, c),
                   25.0f / 16.0f);
  // Camera elsewhere: c = (0, 0, -1): |(0,0,1)-(0,0,3)|^2 = 4, max(4, 16) = 16
  EXPECT_FLOAT_EQ (plc::relativeSquaredDistance ({0, 0, 1}, {0, 0, 3}, {0, 0, -1}),
                   0.25f);
  EXPECT_FLOAT_EQ (plc::relativeSquaredDistance (c, c, c), 0.0f);
  Eigen::Matrix3Xf pts (3, 3);
  pts << 3, 0, 0, 0, 4, 0, 0, 0, 0;
  const Eigen::MatrixXf m = plc::relativeSquaredDistanceMatrix (pts, c);
  EXPECT_FLOAT_EQ (m (0, 1), 25.0f / 16.0f);
  EXPECT_FLOAT_EQ (m (1, 0), 25.0f / 16.0f);
  EXPECT_FLOAT_EQ (m (0, 2), 1.0f); // (3,0,0) vs the camera centre: 9 / 9
}

TEST (Similarity, SigmaIsFractionOfRangeAndDIsMinusLogS)
{
  Eigen::MatrixXf d_rgb (3, 3), d_geom2 (3, 3);
  d_rgb << 0, 0.2f, 0.6f, 0.2f, 0, 0.4f, 0.6f, 0.4f, 0;
  d_geom2 << 0, 0.04f, 0.25f, 0.04f, 0, 0.09f, 0.25f, 0.09f, 0; // dGeom 0.2, 0.5, 0.3
  plc::SimilarityParameters p;
  const auto s = plc::computePairwiseSimilarity (d_rgb, d_geom2, p);
  EXPECT_NEAR (s.sigma_rgb, 0.4f * (0.6f - 0.2f), 1e-6);
  EXPECT_NEAR (s.sigma_geom, 0.4f * (0.5f - 0.2f), 1e-6);
  const float expected = 0.04f / (s.sigma_rgb * s.sigma_rgb) +
                         10.0f * 0.04f / (s.sigma_geom * s.sigma_geom);
  EXPECT_NEAR (s.distance (0, 1), expected, 1e-4);
  EXPECT_NEAR (s.similarity (0, 1), std::exp (-expected), 1e-6);
  EXPECT_FLOAT_EQ (s.similarity (1, 1), 1.0f);
  // A cue with zero range is left out instead of dividing by zero.
  const auto z =
      plc::computePairwiseSimilarity (Eigen::MatrixXf::Zero (3, 3), d_geom2, p);
  EXPECT_EQ (z.sigma_rgb, 0.0f);
  EXPECT_TRUE (z.distance.allFinite());
  EXPECT_NEAR (z.distance (0, 1), 10.0f * 0.04f / (z.sigma_geom * z.sigma_geom), 1e-4);
}

TEST (Similarity, SigmaGeomFromTheFeaturesNeighbourhoods)
{
  // dGeom: (0,1) 0.1, (0,2) 0.3, (0,3) 0.9, (1,2) 0.2, (1,3) 0.8, (2,3) 0.6.
  Eigen::MatrixXf d_geom (4, 4);
  d_geom << 0, 0.1f, 0.3f, 0.9f, 0.1f, 0, 0.2f, 0.8f, 0.3f, 0.2f, 0, 0.6f, 0.9f, 0.8f,
      0.6f, 0;
  const Eigen::MatrixXf d_geom2 = d_geom.array().square().matrix();
  const Eigen::MatrixXf d_rgb = Eigen::MatrixXf::Zero (4, 4);
  plc::SimilarityParameters p;
  p.geom_neighbours = 1;
  p.geom_neighbour_quantile = 0.5f;
  p.geom_neighbour_factor = 2.0f;
  // Nearest neighbours 0.1, 0.1, 0.2, 0.6: the median (rank 2 of 0..3) is 0.2.
  auto s = plc::computePairwiseSimilarity (d_rgb, d_geom2, p);
  EXPECT_NEAR (s.sigma_geom, 0.4f, 1e-6);
  EXPECT_NEAR (s.distance (2, 3), 10.0f * 0.36f / 0.16f, 1e-4);
  EXPECT_NEAR (s.similarity (0, 1), std::exp (-10.0f * 0.01f / 0.16f), 1e-6);
  p.geom_neighbour_quantile = 1.0f; // the largest: 0.6
  EXPECT_NEAR (
      plc::computePairwiseSimilarity (d_rgb, d_geom2, p).sigma_geom, 1.2f, 1e-6);
  p.geom_neighbours = 2; // 2nd neighbours 0.3, 0.2, 0.3, 0.8; the smallest 0.2
  p.geom_neighbour_quantile = 0.0f;
  EXPECT_NEAR (
      plc::computePairwiseSimilarity (d_rgb, d_geom2, p).sigma_geom, 0.4f, 1e-6);
  p.geom_neighbours = 50; // clamped to the 3 other features: 0.9, 0.8, 0.6, 0.9
  EXPECT_NEAR (
      plc::computePairwiseSimilarity (d_rgb, d_geom2, p).sigma_geom, 1.2f, 1e-6);
  // A fixed sigma_Geom takes precedence; without neighbours, the range.
  p.sigma_geom = 0.25f;
  EXPECT_FLOAT_EQ (plc::computePairwiseSimilarity (d_rgb, d_geom2, p).sigma_geom,
                   0.25f);
  p.sigma_geom = 0.0f;
  p.geom_neighbours = 0;
  EXPECT_NEAR (plc::computePairwiseSimilarity (d_rgb, d_geom2, p).sigma_geom,
               p.sigma_fraction * (0.9f - 0.1f),
               1e-6);
  // The scale does not see far features: a fifth feature far from the others
  // (dGeom 1.5-1.8) widens the range 2x, the neighbour-based sigma (smallest
  // nearest-neighbour distance) stays.
  Eigen::MatrixXf wide = Eigen::MatrixXf::Zero (5, 5);
  wide.topLeftCorner (4, 4) = d_geom;
  for (int i = 0; i < 4; ++i)
    wide (i, 4) = wide (4, i) = 1.5f + 0.1f * static_cast<float> (i);
  const Eigen::MatrixXf wide2 = wide.array().square().matrix();
  p.geom_neighbours = 1;
  p.geom_neighbour_quantile = 0.0f;
  p.geom_neighbour_factor = 1.0f;
  EXPECT_NEAR (
      plc::computePairwiseSimilarity (d_rgb, d_geom2, p).sigma_geom, 0.1f, 1e-6);
  EXPECT_NEAR (plc::computePairwiseSimilarity (Eigen::MatrixXf::Zero (5, 5), wide2, p)
                   .sigma_geom,
               0.1f,
               1e-6);
  // Local scaling: sigma_i = factor x the i-th feature's own k-th neighbour
  // distance, D = alpha dGeom^2 / (sigma_i sigma_j); the reported sigma is
  // their median.
  p.geom_neighbour_factor = 2.0f;
  p.geom_local_scale = true;
  s = plc::computePairwiseSimilarity (d_rgb, d_geom2, p);
  // sigma_i: 0.2, 0.2, 0.4, 1.2
  EXPECT_NEAR (s.sigma_geom, 0.4f, 1e-6);
  EXPECT_NEAR (s.distance (0, 1), 10.0f * 0.01f / (0.2f * 0.2f), 1e-4);
  EXPECT_NEAR (s.distance (2, 3), 10.0f * 0.36f / (0.4f * 1.2f), 1e-4);
  EXPECT_NEAR (s.distance (3, 2), s.distance (2, 3), 1e-5);
  EXPECT_FLOAT_EQ (s.distance (1, 1), 0.0f);
  EXPECT_NEAR (s.similarity (0, 3), std::exp (-10.0f * 0.81f / (0.2f * 1.2f)), 1e-6);
}

TEST (MedoidShift, HandWorkedMatrix)
{
  // Points on a line at 0, 1, 2 and 10; D = squared distance, S = exp(-D / 10).
  // For point 0 the candidate costs sum_k D(j,k) S(k,0) are
  //   j=0: 1*e^-0.1 + 4*e^-0.4 + 100*e^-10 = 3.59,  j=1: 1 + e^-0.4 + 81 e^-10 = 1.67,
  //   j=2: 4 + e^-0.1 + 64 e^-10 = 4.91,           j=3: ~216,
  // so 0 -> 1; by symmetry 2 -> 1; 1 -> 1 (cost 2 e^-0.1 = 1.81 vs 4.6 for 0 and 2);
  // 3 -> 3 (cost ~0.135 vs >= 64 elsewhere). Modes {1, 3}.
  const float x[4] = {0, 1, 2, 10};
  Eigen::MatrixXf D (4, 4), S (4, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      D (i, j) = (x[i] - x[j]) * (x[i] - x[j]);
      S (i, j) = std::exp (-D (i, j) / 10.0f);
    }
  const auto r = plc::medoidShift (D, S);
  EXPECT_EQ (r.successors, (std::vector<int>{1, 1, 1, 3}));
  EXPECT_EQ (r.modes, (std::vector<int>{1, 3}));
  EXPECT_EQ (r.labels, (std::vector<int>{0, 0, 0, 1}));
}

TEST (MedoidShift, CyclesTakeTheirSmallestMember)
{
  // 0 <-> 1 is a cycle, 2 -> 1 joins it, 3 is a fixed point.
  const auto r = plc::medoidShiftFromSuccessors ({1, 0, 1, 3});
  EXPECT_EQ (r.modes, (std::vector<int>{0, 3}));
  EXPECT_EQ (r.labels, (std::vector<int>{0, 0, 0, 1}));
}

TEST (Agglomeration, MinMaxCutMergesMostLinkedPairAndAicIsEq3)
{
  // Four singletons; 0-1 and 2-3 strongly similar, weak across.
  Eigen::MatrixXf S (4, 4);
  S << 1, 0.9f, 0.01f, 0.02f, 0.9f, 1, 0.03f, 0.01f, 0.01f, 0.03f, 1, 0.8f, 0.02f,
      0.01f, 0.8f, 1;
  const Eigen::MatrixXf D = -S.array().log().matrix();
  const auto r = plc::agglomerateMinMaxCut (S, D, {0, 1, 2, 3}, 4, 1.0);
  ASSERT_EQ (r.levels.size(), 4u);
  EXPECT_EQ (r.merges[0], std::make_pair (0, 1));
  EXPECT_EQ (r.merges[1], std::make_pair (2, 3));
  // Level 0: k = 4, residual 0.  Level 2: residual = -ln 0.9 - ln 0.8 (medoid ties ->
  // smaller index).
  EXPECT_DOUBLE_EQ (r.levels[0].aic, 2.0 * 4);
  EXPECT_NEAR (r.levels[2].residual, -std::log (0.9) - std::log (0.8), 1e-6);
  EXPECT_NEAR (r.levels[2].aic, 2.0 * 2 + 2.0 * r.levels[2].residual, 1e-6);
  EXPECT_EQ (r.chosen_level, 2u);
  EXPECT_EQ (r.labels, (std::vector<int>{0, 0, 1, 1}));
  EXPECT_EQ (r.labelsAtLevel (0), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ (r.labelsAtLevel (3), (std::vector<int>{0, 0, 0, 0}));
  // A large beta makes one cluster cheaper than two.
  EXPECT_EQ (plc::agglomerateMinMaxCut (S, D, {0, 1, 2, 3}, 4, 1000.0).chosen_level,
             3u);
}

TEST (Agglomeration, AssociationIsNormalisedCutBetweenTheMergedClusters)
{
  // Two pairs: 0-1 and 2-3 strongly similar, weak across.
  Eigen::MatrixXf S (4, 4);
  S << 1, 0.9f, 0.01f, 0.02f, 0.9f, 1, 0.03f, 0.01f, 0.01f, 0.03f, 1, 0.8f, 0.02f,
      0.01f, 0.8f, 1;
  const Eigen::MatrixXf D = -S.array().log().matrix();
  const auto r = plc::agglomerateMinMaxCut (S, D, {0, 1, 2, 3}, 4, 1.0);
  ASSERT_EQ (r.levels.size(), 4u);
  EXPECT_EQ (r.levels[0].association, 0.0);
  // First merge 0-1: sc(0,1) / sqrt (sc(0,0) sc(1,1)) = 0.9 / 1; linkage 0.9 / (1 * 1).
  EXPECT_NEAR (r.levels[1].association, 0.9, 1e-6);
  EXPECT_NEAR (r.levels[1].linkage, 0.9, 1e-6);
  EXPECT_NEAR (r.levels[2].association, 0.8, 1e-6);
  // Last merge {0,1} with {2,3}: sc = 0.01 + 0.02 + 0.03 + 0.01 = 0.07,
  // sc(A,A) = 2 + 1.8, sc(B,B) = 2 + 1.6.
  EXPECT_NEAR (r.levels[3].association, 0.07 / std::sqrt (3.8 * 3.6), 1e-6);
  EXPECT_NEAR (r.levels[3].linkage, 0.07 / (3.8 * 3.6), 1e-6);
}

TEST (Agglomeration, AssociationStopIsScaleFreeAndIgnoresTheAicPenalty)
{
  // Three groups of 3 points; within S = 0.8, across 0.01 (as pairs cut by a
  // DepthEdgeTerm); groups 0 and 1 also share some uncut pairs.
  const int n = 9;
  Eigen::MatrixXf S = Eigen::MatrixXf::Constant (n, n, 0.01f);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i / 3 == j / 3)
        S (i, j) = i == j ? 1.0f : 0.8f;
  S (0, 3) = S (3, 0) = S (1, 4) = S (4, 1) = 0.5f;
  const Eigen::MatrixXf D = -S.array().log().matrix();
  const std::vector<int> singletons = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  plc::LevelSelectionParameters selection;
  selection.method = plc::LevelSelection::Association;
  selection.min_association = 0.3;
  const auto r = plc::agglomerateMinMaxCut (S, D, singletons, n, selection);
  ASSERT_EQ (r.levels.size(), 9u);
  EXPECT_EQ (r.levels[r.chosen_level].num_clusters, 3);
  EXPECT_DOUBLE_EQ (plc::adjustedRandIndex (
                        std::vector<std::int64_t> (r.labels.begin(), r.labels.end()),
                        std::vector<std::int64_t>{0, 0, 0, 1, 1, 1, 2, 2, 2}),
                    1.0);
  // Every merge up to the chosen level has enough association, and the
  // hierarchy still goes on to one cluster.
  for (std::size_t l = 1; l <= r.chosen_level; ++l)
    EXPECT_GE (r.levels[l].association, 0.3);
  EXPECT_LT (r.levels[r.chosen_level + 1].association, 0.3);
  EXPECT_EQ (r.levels.back().num_clusters, 1);
  EXPECT_EQ (plc::selectLevel (r.levels, selection), r.chosen_level);
  // Scaling S leaves the choice unchanged (the AIC's would move), and so does beta.
  const Eigen::MatrixXf S2 = 0.5f * S;
  const Eigen::MatrixXf D2 = -S2.array().log().matrix();
  selection.beta = 1000.0;
  const auto r2 = plc::agglomerateMinMaxCut (S2, D2, singletons, n, selection);
  EXPECT_EQ (r2.chosen_level, r.chosen_level);
  EXPECT_EQ (r2.labels, r.labels);
  // A lower threshold also accepts the merge of groups 0 and 1 (association
  // (2 * 0.5 + 7 * 0.01) / 7.8 = 0.137), not the cut group 2.
  selection.min_association = 0.1;
  const auto r3 = plc::agglomerateMinMaxCut (S, D, singletons, n, selection);
  EXPECT_EQ (r3.levels[r3.chosen_level].num_clusters, 2);
  EXPECT_NEAR (r3.levels[r3.chosen_level].association, 1.07 / 7.8, 1e-5);
}

TEST (Agglomeration, AssociationMergesFirstThePairsAboveTheThreshold)
{
  // Two groups {0, 1, 2}, {3, 4, 5} of one surface (S 0.9 within, 0.3
  // across) and a singleton 6 weakly tied to the first (S 0.15), as a feature
  // whose pairs are mostly cut. MinMaxCut alone joins the singleton first
  // (linkage 0.45 / 8.4 = 0.054 against 2.7 / 8.4^2 = 0.038), although its
  // association is lower (0.45 / sqrt (8.4) = 0.16 against 2.7 / 8.4 = 0.32).
  const int n = 7;
  Eigen::MatrixXf S = Eigen::MatrixXf::Constant (n, n, 1e-4f);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      S (i, j) = i == j ? 1.0f : (i / 3 == j / 3 ? 0.9f : 0.3f);
  for (int i = 0; i < 3; ++i)
    S (i, 6) = S (6, i) = 0.15f;
  S (6, 6) = 1.0f;
  const Eigen::MatrixXf D = -S.array().log().matrix();
  const std::vector<int> initial = {0, 0, 0, 1, 1, 1, 2};
  EXPECT_EQ (plc::agglomerateMinMaxCut (S, D, initial, 3, 5.0).merges[0],
             std::make_pair (0, 2));
  plc::LevelSelectionParameters selection;
  selection.method = plc::LevelSelection::Association;
  selection.min_association = 0.25;
  const auto r = plc::agglomerateMinMaxCut (S, D, initial, 3, selection);
  EXPECT_EQ (r.merges[0], std::make_pair (0, 1));
  EXPECT_NEAR (r.levels[1].association, 2.7 / 8.4, 1e-5);
  // {0..5} with the singleton: 0.45 / sqrt (22.2) = 0.096: stop at two clusters.
  EXPECT_EQ (r.chosen_level, 1u);
  EXPECT_EQ (r.labels, (std::vector<int>{0, 0, 0, 0, 0, 0, 1}));
  EXPECT_EQ (r.levels.back().num_clusters, 1);
  // Small clusters (under 0.2 of the points: the singleton) merge whatever
  // their association: MinMaxCut order, then {0, 1, 2, 6} with {3, 4, 5}
  // (association 2.7 / sqrt (10.3 * 8.4) = 0.29).
  selection.small_cluster_fraction = 0.2;
  const auto rs = plc::agglomerateMinMaxCut (S, D, initial, 3, selection);
  EXPECT_EQ (rs.merges[0], std::make_pair (0, 2));
  EXPECT_EQ (rs.levels[rs.chosen_level].num_clusters, 1);
}

TEST (KeyframeClustering, AicFindsColourOnlyGroups)
{
  const Groups g = makeGroups (true, false, 1);
  const auto clusters = cluster (g.cloud);
  EXPECT_EQ (clusters.size(), 3u);
  EXPECT_DOUBLE_EQ (
      plc::adjustedRandIndex (labelsOf (clusters, g.truth.size()), g.truth), 1.0);
}

TEST (KeyframeClustering, AicFindsColourGroupsScatteredInSpaceWithAlphaZero)
{
  // Groups told apart by colour only, features scattered over the same region:
  // with alpha = 0 Eq. 2 uses appearance alone.
  Groups g = makeGroups (true, false, 12);
  std::mt19937 rng (12);
  std::uniform_real_distribution<float> u (-0.5f, 0.5f);
  for (auto& p : *g.cloud) {
    p.x = u (rng);
    p.y = u (rng);
  }
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (g.cloud);
  kc.setAlpha (0.0f);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  EXPECT_EQ (clusters.size(), 3u);
  EXPECT_DOUBLE_EQ (
      plc::adjustedRandIndex (labelsOf (clusters, g.truth.size()), g.truth), 1.0);
}

TEST (KeyframeClustering, AicFindsGeometryOnlyGroups)
{
  const Groups g = makeGroups (false, true, 2);
  const auto clusters = cluster (g.cloud);
  EXPECT_EQ (clusters.size(), 3u);
  EXPECT_DOUBLE_EQ (
      plc::adjustedRandIndex (labelsOf (clusters, g.truth.size()), g.truth), 1.0);
}

TEST (KeyframeClustering, AicFindsColourAndGeometryGroups)
{
  const Groups g = makeGroups (true, true, 3);
  const auto clusters = cluster (g.cloud);
  EXPECT_EQ (clusters.size(), 3u);
  EXPECT_DOUBLE_EQ (
      plc::adjustedRandIndex (labelsOf (clusters, g.truth.size()), g.truth), 1.0);
}

TEST (KeyframeClustering, NearGapSplitsFarGapDoesNot)
{
  // Two pairs of blobs with the same 0.3 m gap and the same colour, one pair
  // 1 m from the camera, the other 5 m: Eq. 1 splits the near pair only.
  Cloud::Ptr cloud (new Cloud);
  std::mt19937 rng (4);
  std::uniform_real_distribution<float> u (-0.01f, 0.01f);
  const float centres[4][2] = {
      {-0.15f, 1.0f}, {0.15f, 1.0f}, {-0.15f, 5.0f}, {0.15f, 5.0f}};
  for (const auto& c : centres)
    for (int k = 0; k < 15; ++k)
      cloud->push_back (point (c[0] + u (rng), u (rng), c[1] + u (rng), 120, 120, 120));
  const auto l = labelsOf (cluster (cloud), cloud->size());
  auto blob = [&] (int b) { return l[static_cast<std::size_t> (15 * b)]; };
  for (int b = 0; b < 4; ++b)
    for (int k = 0; k < 15; ++k)
      EXPECT_EQ (l[static_cast<std::size_t> (15 * b + k)], blob (b))
          << "blob " << b << " was cut";
  EXPECT_NE (blob (0), blob (1)) << "the near gap must split";
  EXPECT_EQ (blob (2), blob (3)) << "the far gap must not split";
  EXPECT_NE (blob (0), blob (2));
}

TEST (KeyframeClustering, DeterministicAndPermutationInvariant)
{
  Cloud::Ptr cloud (new Cloud);
  std::mt19937 rng (5);
  std::uniform_real_distribution<float> u (-1.0f, 1.0f);
  std::uniform_int_distribution<int> c (0, 255);
  for (int i = 0; i < 250; ++i)
    cloud->push_back (point (u (rng),
                             u (rng),
                             2.0f + u (rng),
                             static_cast<std::uint8_t> (c (rng)),
                             static_cast<std::uint8_t> (c (rng)),
                             static_cast<std::uint8_t> (c (rng))));
  const auto a = cluster (cloud);
  const auto b = cluster (cloud);
  ASSERT_EQ (a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ (a[i].indices, b[i].indices);
  ASSERT_GT (a.size(), 1u);

  std::vector<int> perm (cloud->size());
  std::iota (perm.begin(), perm.end(), 0);
  std::shuffle (perm.begin(), perm.end(), rng);
  Cloud::Ptr shuffled (new Cloud);
  for (int p : perm)
    shuffled->push_back ((*cloud)[static_cast<std::size_t> (p)]);
  const auto s = cluster (shuffled);
  // Map the shuffled clusters back to original indices: the same set of clusters.
  std::vector<std::vector<int>> sa, ss;
  for (const auto& c1 : a)
    sa.emplace_back (c1.indices.begin(), c1.indices.end());
  for (const auto& c2 : s) {
    std::vector<int> m;
    for (const auto i : c2.indices)
      m.push_back (perm[static_cast<std::size_t> (i)]);
    std::sort (m.begin(), m.end());
    ss.push_back (m);
  }
  std::sort (sa.begin(), sa.end());
  std::sort (ss.begin(), ss.end());
  EXPECT_EQ (sa, ss);
}

TEST (KeyframeClustering, ClustersSortedLargestFirstAndCoverEveryFeature)
{
  const Groups g = makeGroups (true, true, 6);
  g.cloud->push_back (point (3.0f, 3.0f, 3.0f, 0, 0, 0)); // an outlier: a cluster of 1
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (g.cloud);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  std::size_t total = 0;
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    total += clusters[i].indices.size();
    if (i > 0) {
      EXPECT_GE (clusters[i - 1].indices.size(), clusters[i].indices.size());
    }
    EXPECT_TRUE (
        std::is_sorted (clusters[i].indices.begin(), clusters[i].indices.end()));
  }
  EXPECT_EQ (total, g.cloud->size());
  EXPECT_GE (kc.getMedoidShiftClusters().size(), clusters.size());
  // The AIC curve: one level per merge, the chosen one minimal.
  const auto& agg = kc.getAgglomeration();
  EXPECT_EQ (agg.levels.size(), kc.getMedoidShiftClusters().size());
  for (const auto& l : agg.levels)
    EXPECT_GE (l.aic, agg.levels[agg.chosen_level].aic);
  EXPECT_EQ (kc.getClustersAtLevel (agg.chosen_level).size(), clusters.size());
}

TEST (KeyframeClustering, IndicesSelectFeatures)
{
  const Groups g = makeGroups (true, true, 7);
  pcl::IndicesPtr idx (new pcl::Indices);
  for (int i = 0; i < 60; i += 2)
    idx->push_back (i);
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (g.cloud);
  kc.setIndices (idx);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  EXPECT_EQ (clusters.size(), 3u);
  for (const auto& c : clusters)
    for (const auto i : c.indices)
      EXPECT_EQ (i % 2, 0);
}

// ---- negative cases, with the documented results

TEST (KeyframeClusteringBadInput, NoInputGivesNoClusters)
{
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  std::vector<pcl::PointIndices> clusters (3);
  kc.extract (clusters);
  EXPECT_TRUE (clusters.empty());
}

TEST (KeyframeClusteringBadInput, EmptyCloudGivesNoClusters)
{
  EXPECT_TRUE (cluster (Cloud::Ptr (new Cloud)).empty());
}

TEST (KeyframeClusteringBadInput, InvalidAssociationParametersGiveNoClusters)
{
  const Groups g = makeGroups (true, false, 1);
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (g.cloud);
  kc.setLevelSelection (plc::LevelSelection::Association);
  kc.setMinAssociation (0.3);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  EXPECT_EQ (clusters.size(), 3u) << "three colour groups, all pairs across them weak";
  kc.setSmallClusterFraction (1.5);
  kc.extract (clusters);
  EXPECT_TRUE (clusters.empty());
  kc.setSmallClusterFraction (0.0);
  kc.setMinAssociation (std::numeric_limits<double>::quiet_NaN());
  kc.extract (clusters);
  EXPECT_TRUE (clusters.empty());
}

TEST (KeyframeClusteringBadInput, OneFeatureIsOneCluster)
{
  Cloud::Ptr cloud (new Cloud);
  cloud->push_back (point (0, 0, 1, 1, 2, 3));
  const auto c = cluster (cloud);
  ASSERT_EQ (c.size(), 1u);
  EXPECT_EQ (c[0].indices, pcl::Indices{0});
}

TEST (KeyframeClusteringBadInput, IdenticalFeaturesAreOneCluster)
{
  Cloud::Ptr cloud (new Cloud);
  for (int i = 0; i < 30; ++i)
    cloud->push_back (point (0.5f, 0.1f, 2.0f, 10, 20, 30));
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (cloud);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  ASSERT_EQ (clusters.size(), 1u); // zero ranges: both cues left out, S = 1
  EXPECT_EQ (clusters[0].indices.size(), 30u);
  EXPECT_EQ (kc.getSimilarityScales().sigma_rgb, 0.0f);
  EXPECT_EQ (kc.getSimilarityScales().sigma_geom, 0.0f);
}

TEST (KeyframeClusteringBadInput, NonFiniteFeaturesAreSkippedAndCounted)
{
  Groups g = makeGroups (true, true, 8);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  g.cloud->push_back (point (nan, 0, 1, 0, 0, 0));
  g.cloud->push_back (point (0, std::numeric_limits<float>::infinity(), 1, 0, 0, 0));
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (g.cloud);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  EXPECT_EQ (kc.getSkippedIndices(), (pcl::Indices{60, 61}));
  EXPECT_EQ (clusters.size(), 3u);
  EXPECT_TRUE (kc.getSimilarityMatrix().allFinite());
  for (const auto& c : clusters)
    for (const auto i : c.indices)
      EXPECT_LT (i, 60);
}

TEST (KeyframeClusteringBadInput, IndexOutsideCloudGivesNoClusters)
{
  const Groups g = makeGroups (true, true, 9);
  pcl::IndicesPtr idx (new pcl::Indices{0, 1, 1000});
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (g.cloud);
  kc.setIndices (idx);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  EXPECT_TRUE (clusters.empty());
}

TEST (KeyframeClusteringBadInput, TooManyFeaturesFailFast)
{
  Cloud::Ptr cloud (new Cloud);
  cloud->resize (100000, point (0, 0, 1, 0, 0, 0));
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (cloud);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters); // would need 40 GB per matrix: refused at once
  EXPECT_TRUE (clusters.empty());
}

TEST (KeyframeClusteringBadInput, PatchLeavingTheImageIsClippedOutsideFallsBack)
{
  // Camera at the origin looking down +Z, 100x100 image; left half red, right half
  // blue.
  cv::Mat img (100, 100, CV_8UC3, cv::Scalar (0, 0, 255));
  img.colRange (50, 100).setTo (cv::Scalar (255, 0, 0));
  const plc::PinholeIntrinsics K{100.0, 100.0, 50.0, 50.0};
  Cloud::Ptr cloud (new Cloud);
  // Features whose patch leaves the image on the left edge (red) and right edge (blue),
  // all with the same (grey) point colour, at the same depth.
  for (int k = 0; k < 10; ++k) {
    const float v = (10.0f + 8.0f * k - 50.0f) / 100.0f;
    cloud->push_back (point ((1.0f - 50.0f) / 100.0f, v, 1.0f, 128, 128, 128)); // u = 1
    cloud->push_back (
        point ((98.0f - 50.0f) / 100.0f, v, 1.0f, 128, 128, 128)); // u = 98
  }
  cloud->push_back (
      point (5.0f, 0.0f, 1.0f, 128, 128, 128)); // projects to u = 550: outside
  cloud->push_back (point (0.0f, 0.0f, -1.0f, 128, 128, 128)); // behind the camera
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (cloud);
  kc.setImage (img, K);
  kc.setAlpha (0.0f); // appearance only
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  EXPECT_EQ (kc.getAppearanceSource(), plc::AppearanceSource::Image);
  EXPECT_EQ (kc.getPatchFallbackCount(), 2u);
  const auto l = labelsOf (clusters, cloud->size());
  for (int k = 1; k < 10; ++k) {
    EXPECT_EQ (l[static_cast<std::size_t> (2 * k)], l[0]);
    EXPECT_EQ (l[static_cast<std::size_t> (2 * k + 1)], l[1]);
  }
  EXPECT_NE (l[0], l[1]) << "the clipped patches still tell red from blue";
}

TEST (KeyframeModel, WithoutImageAppearanceIsThePointColour)
{
  const Groups g = makeGroups (true, false, 10);
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (g.cloud);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  EXPECT_EQ (kc.getAppearanceSource(), plc::AppearanceSource::PointColour);
  // Point colours in different bins of all three channels: chi-squared 1.
  EXPECT_GT (kc.getDistanceMatrix().maxCoeff(), 0.0f);
  EXPECT_EQ (clusters.size(), 3u);
}

TEST (KeyframeModel, OrganizedCloudPatchesComeFromTheGrid)
{
  // A 40x20 organized cloud, flat at z = 1, grey points; the features sit in a
  // left half textured red and a right half textured green: only the patches
  // (read from the grid around each feature) tell the halves apart.
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud (
      new pcl::PointCloud<pcl::PointXYZRGB> (40, 20));
  for (int v = 0; v < 20; ++v)
    for (int u = 0; u < 40; ++u) {
      const bool left = u < 20;
      auto& p = (*cloud) (u, v);
      p = point ((u - 20) * 0.001f,
                 (v - 10) * 0.001f,
                 1.0f,
                 left ? 255 : 0,
                 left ? 0 : 255,
                 0);
    }
  pcl::IndicesPtr features (new pcl::Indices);
  for (int v = 8; v <= 12; v += 2) {
    for (int u : {8, 10, 12, 28, 30, 32}) {
      features->push_back (v * 40 + u);
      (*cloud) (u, v).r = (*cloud) (u, v).g = (*cloud) (u, v).b =
          128; // the feature's own colour is grey
    }
  }
  plc::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (cloud);
  kc.setIndices (features);
  kc.setAlpha (0.0f);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  EXPECT_EQ (kc.getAppearanceSource(), plc::AppearanceSource::OrganizedCloud);
  ASSERT_EQ (clusters.size(), 2u);
  for (const auto& c : clusters)
    for (const auto i : c.indices)
      EXPECT_EQ ((i % 40) < 20, (c.indices.front() % 40) < 20);
}

TEST (KeyframeClustering, InstantiatedForAllColourPointTypes)
{
  pcl::PointCloud<pcl::PointXYZRGBA>::Ptr a (new pcl::PointCloud<pcl::PointXYZRGBA>);
  pcl::PointCloud<pcl::PointXYZRGBL>::Ptr l (new pcl::PointCloud<pcl::PointXYZRGBL>);
  const Groups g = makeGroups (true, true, 11);
  for (const auto& p : *g.cloud) {
    pcl::PointXYZRGBA pa;
    pa.getVector3fMap() = p.getVector3fMap();
    pa.rgba = p.rgba;
    a->push_back (pa);
    pcl::PointXYZRGBL pl;
    pl.getVector3fMap() = p.getVector3fMap();
    pl.rgba = p.rgba;
    l->push_back (pl);
  }
  std::vector<pcl::PointIndices> ca, cl;
  plc::KeyframeClustering<pcl::PointXYZRGBA> ka;
  ka.setInputCloud (a);
  ka.extract (ca);
  plc::KeyframeClustering<pcl::PointXYZRGBL> kl;
  kl.setInputCloud (l);
  kl.extract (cl);
  const auto cg = cluster (g.cloud);
  ASSERT_EQ (ca.size(), cg.size());
  ASSERT_EQ (cl.size(), cg.size());
  for (std::size_t i = 0; i < cg.size(); ++i) {
    EXPECT_EQ (ca[i].indices, cg[i].indices);
    EXPECT_EQ (cl[i].indices, cg[i].indices);
  }
}
