// Tests of the dense-keyframe additions the evaluation compares: the
// depth-edge pairwise term, the supervoxel + LCCP keyframe segmenter, and
// dense mode against the paper's defaults on real mOSD scenes.
#include <Eigen/Geometry>

#include "test_support.h"
#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/evaluation/mosd.h>
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>
#include <pcl_live_cluster/keyframe/extensions/lccp_keyframe_segmenter.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>

namespace plc = pcl::live_cluster;
using PointT = pcl::PointXYZRGB;

namespace {
/** Axis-aligned box of the table frame (Y up, the table is Y = 0). */
struct Box {
  Eigen::Vector3f min, max;
  std::uint8_t r, g, b;
};

/** A ray-cast Kinect-like keyframe: a table (Y = 0, |X| < 0.6, -0.3 < Z < 1.2)
 * seen from above at an angle, two boxes on it, the nearer one lower, the
 * farther one taller. Surface ids: 0 none, 1 table, 2 near box, 3 far box. */
struct SyntheticScene {
  pcl::PointCloud<PointT>::Ptr cloud{new pcl::PointCloud<PointT>};
  std::vector<int> surface;
  Eigen::Vector3f centre{0.0f, 0.9f, -0.5f};
  Eigen::Matrix3f rotation; // camera to world
  float f = 260.0f;
  int width = 320, height = 240;

  SyntheticScene()
  {
    const std::vector<Box> boxes = {
        {{-0.25f, 0.0f, 0.0f}, {-0.05f, 0.15f, 0.2f}, 200, 40, 40},
        {{0.05f, 0.0f, 0.35f}, {0.3f, 0.25f, 0.55f}, 40, 60, 200}};
    const Eigen::Vector3f forward =
        (Eigen::Vector3f (0.0f, 0.0f, 0.3f) - centre).normalized();
    const Eigen::Vector3f right = forward.cross (Eigen::Vector3f::UnitY()).normalized();
    const Eigen::Vector3f down = forward.cross (right);
    rotation.col (0) = right;
    rotation.col (1) = down;
    rotation.col (2) = forward;
    cloud->width = width;
    cloud->height = height;
    cloud->is_dense = false;
    cloud->resize (static_cast<std::size_t> (width) * height);
    cloud->sensor_origin_ = Eigen::Vector4f (centre.x(), centre.y(), centre.z(), 0.0f);
    cloud->sensor_orientation_ = Eigen::Quaternionf (rotation);
    surface.assign (cloud->size(), 0);
    std::mt19937 rng (7);
    std::normal_distribution<float> noise (0.0f, 0.001f); // 1 mm, Kinect-like at 1 m
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        const Eigen::Vector3f dir =
            rotation *
            Eigen::Vector3f ((u - width / 2.0f) / f, (v - height / 2.0f) / f, 1.0f);
        float best = std::numeric_limits<float>::infinity();
        int id = 0;
        std::uint8_t r = 0, g = 0, b = 0;
        if (dir.y() < 0.0f) {
          const float t = -centre.y() / dir.y();
          const Eigen::Vector3f p = centre + t * dir;
          if (std::abs (p.x()) < 0.6f && p.z() > -0.3f && p.z() < 1.2f) {
            best = t;
            id = 1;
            r = g = b = 150;
          }
        }
        for (std::size_t k = 0; k < boxes.size(); ++k) {
          // Slab intersection.
          float t0 = 0.0f, t1 = std::numeric_limits<float>::infinity();
          for (int a = 0; a < 3; ++a) {
            const float inv = 1.0f / dir[a];
            float ta = (boxes[k].min[a] - centre[a]) * inv,
                  tb = (boxes[k].max[a] - centre[a]) * inv;
            if (ta > tb)
              std::swap (ta, tb);
            t0 = std::max (t0, ta);
            t1 = std::min (t1, tb);
          }
          if (t0 <= t1 && t0 < best) {
            best = t0;
            id = static_cast<int> (k) + 2;
            r = boxes[k].r;
            g = boxes[k].g;
            b = boxes[k].b;
          }
        }
        PointT& pt = (*cloud) (u, v);
        if (id == 0) {
          pt.x = pt.y = pt.z = std::numeric_limits<float>::quiet_NaN();
          continue;
        }
        const float t = best * (1.0f + noise (rng) / best);
        pt.getVector3fMap() = centre + t * dir;
        pt.r = r;
        pt.g = g;
        pt.b = b;
        surface[static_cast<std::size_t> (v) * width + u] = id;
      }
  }

  /** Cloud index of the pixel that sees world point \a x. */
  pcl::index_t
  project (const Eigen::Vector3f& x) const
  {
    const Eigen::Vector3f c = rotation.transpose() * (x - centre);
    const int u = static_cast<int> (std::lround (f * c.x() / c.z() + width / 2.0f));
    const int v = static_cast<int> (std::lround (f * c.y() / c.z() + height / 2.0f));
    return static_cast<pcl::index_t> (v * width + u);
  }
};

const SyntheticScene&
scene ()
{
  static const SyntheticScene s;
  return s;
}
} // namespace

TEST (DepthEdgeTerm, SeparatesAcrossDepthJumpsAndConcaveJunctionsOnly)
{
  const SyntheticScene& s = scene();
  // Points on the surfaces, checked against what the ray cast saw.
  const pcl::index_t near_top_a = s.project ({-0.2f, 0.15f, 0.05f}),
                     near_top_b = s.project ({-0.1f, 0.15f, 0.15f});
  const pcl::index_t near_front = s.project ({-0.15f, 0.06f, 0.0f});
  const pcl::index_t table_front = s.project ({-0.15f, 0.0f, -0.06f});
  const pcl::index_t far_front = s.project ({0.175f, 0.12f, 0.35f}),
                     far_top = s.project ({0.175f, 0.25f, 0.45f});
  const pcl::index_t table_left_a = s.project ({-0.4f, 0.0f, -0.1f}),
                     table_left_b = s.project ({-0.4f, 0.0f, 0.6f});
  ASSERT_EQ (s.surface[near_top_a], 2);
  ASSERT_EQ (s.surface[near_top_b], 2);
  ASSERT_EQ (s.surface[near_front], 2);
  ASSERT_EQ (s.surface[table_front], 1);
  ASSERT_EQ (s.surface[far_front], 3);
  ASSERT_EQ (s.surface[far_top], 3);
  ASSERT_EQ (s.surface[table_left_a], 1);
  ASSERT_EQ (s.surface[table_left_b], 1);

  plc::DepthEdgeTerm<PointT> term; // the defaults chosen on mOSD learn
  // One face, and two faces over a convex edge: kept.
  EXPECT_FALSE (term.separates (*s.cloud, near_top_a, near_top_b));
  EXPECT_FALSE (term.separates (*s.cloud, near_top_a, near_front));
  EXPECT_FALSE (term.separates (*s.cloud, far_front, far_top));
  EXPECT_FALSE (term.separates (*s.cloud, table_left_a, table_left_b));
  // The concave junction of box and table, and the depth jump between the boxes.
  EXPECT_TRUE (term.separates (*s.cloud, near_front, table_front));
  EXPECT_TRUE (term.separates (*s.cloud, near_top_b, far_front));
  EXPECT_TRUE (term.separates (*s.cloud, near_front, far_top));
  // Symmetric.
  EXPECT_TRUE (term.separates (*s.cloud, far_front, near_top_b));
  EXPECT_TRUE (term.separates (*s.cloud, table_front, near_front));

  // apply() adds the penalty to exactly those pairs, symmetrically.
  const pcl::Indices features = {
      near_top_a, near_top_b, near_front, table_front, far_front, far_top};
  Eigen::MatrixXf d = Eigen::MatrixXf::Constant (6, 6, 1.0f);
  term.apply (*s.cloud, features, d);
  EXPECT_TRUE (d.isApprox (d.transpose()));
  EXPECT_FLOAT_EQ (d (0, 1), 1.0f);
  EXPECT_FLOAT_EQ (d (0, 2), 1.0f);
  EXPECT_FLOAT_EQ (d (4, 5), 1.0f);
  EXPECT_FLOAT_EQ (d (2, 3), 1.0f + term.getPenalty());
  EXPECT_FLOAT_EQ (d (1, 4), 1.0f + term.getPenalty());
  EXPECT_EQ (term.getStatistics().pairs, 15u);
  EXPECT_GE (term.getStatistics().cut, 3u);
}

TEST (DepthEdgeTerm, LeavesUnorganizedCloudsAlone)
{
  pcl::PointCloud<PointT> sparse;
  sparse.resize (3);
  for (auto& p : sparse)
    p.getVector3fMap() = Eigen::Vector3f::Random() + Eigen::Vector3f (0, 0, 2);
  plc::DepthEdgeTerm<PointT> term;
  Eigen::MatrixXf d = Eigen::MatrixXf::Ones (3, 3);
  term.apply (sparse, {0, 1, 2}, d);
  EXPECT_TRUE (d.isApprox (Eigen::MatrixXf::Ones (3, 3)));
}

TEST (LccpKeyframeSegmenter, SeparatesTwoBoxes)
{
  const SyntheticScene& s = scene();
  pcl::IndicesPtr features (new pcl::Indices);
  std::vector<int> truth;
  // A grid of features over the image, on finite points.
  for (int v = 10; v < s.height; v += 12)
    for (int u = 10; u < s.width; u += 12) {
      const pcl::index_t idx = v * s.width + u;
      if (s.surface[idx] != 0) {
        features->push_back (idx);
        truth.push_back (s.surface[idx]);
      }
    }
  plc::LccpKeyframeSegmenter<PointT> lccp;
  lccp.setInputCloud (s.cloud);
  lccp.setIndices (features);
  std::vector<pcl::PointIndices> clusters;
  lccp.extract (clusters);
  ASSERT_FALSE (clusters.empty());
  EXPECT_GT (lccp.getSupervoxelCount(), 10u);
  std::map<pcl::index_t, int> cluster_of;
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto idx : clusters[c].indices)
      cluster_of[idx] = static_cast<int> (c);
  // Each box's features: mostly in one segment, and that segment is not the other
  // box's.
  std::map<int, std::map<int, int>> votes; // surface -> cluster -> count
  for (std::size_t i = 0; i < features->size(); ++i)
    ++votes[truth[i]][cluster_of.at ((*features)[i])];
  const auto majority = [&votes] (int surface) {
    int best = -1, count = 0, total = 0;
    for (const auto& [c, n] : votes[surface]) {
      total += n;
      if (n > count) {
        count = n;
        best = c;
      }
    }
    return std::make_pair (best, static_cast<double> (count) / total);
  };
  const auto a = majority (2), b = majority (3), table = majority (1);
  EXPECT_NE (a.first, b.first);
  EXPECT_NE (a.first, table.first);
  EXPECT_NE (b.first, table.first);
  EXPECT_GT (a.second, 0.8);
  EXPECT_GT (b.second, 0.8);
  EXPECT_GT (table.second, 0.8);
}

TEST (DenseMode, BeatsThePaperDefaultsOnRealScenes)
{
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  // One scene of each category: boxes, stacked boxes, occluded, cylindric.
  const std::vector<std::string> scenes = {"learn3", "learn20", "learn26", "learn38"};
  plc::KeyframeClustering<pcl::PointXYZRGBL> paper, dense;
  dense.setParameters (plc::KeyframeClusteringParameters::dense());
  double paper_ari = 0.0, dense_ari = 0.0;
  for (const auto& name : scenes) {
    pcl::PointCloud<pcl::PointXYZRGBL>::Ptr cloud (
        new pcl::PointCloud<pcl::PointXYZRGBL>);
    plc::KeyframeFileInfo info;
    std::string error;
    ASSERT_TRUE (plc::loadKeyframePCD (dir + "/" + name + ".pcd", *cloud, info, error))
        << error;
    pcl::IndicesPtr features (new pcl::Indices (
        plc::detectOrganizedFeatures (*cloud, plc::FeatureDetectionParameters())));
    ASSERT_GT (features->size(), 50u);
    std::vector<std::int64_t> truth;
    for (const auto idx : *features)
      truth.push_back (plc::mosdObjectLabel ((*cloud)[idx].label));
    const auto ari = [&] (plc::KeyframeClustering<pcl::PointXYZRGBL>& kc) {
      kc.setInputCloud (cloud);
      kc.setIndices (features);
      std::vector<pcl::PointIndices> clusters;
      kc.extract (clusters);
      std::map<pcl::index_t, std::int64_t> label;
      for (std::size_t c = 0; c < clusters.size(); ++c)
        for (const auto idx : clusters[c].indices)
          label[idx] = static_cast<std::int64_t> (c);
      std::vector<std::int64_t> predicted;
      for (const auto idx : *features)
        predicted.push_back (label.at (idx));
      return plc::adjustedRandIndex (truth, predicted);
    };
    const double p = ari (paper), d = ari (dense);
    std::printf ("%s: paper ARI %.3f, dense ARI %.3f\n", name.c_str(), p, d);
    paper_ari += p / scenes.size();
    dense_ari += d / scenes.size();
  }
  std::printf ("mean: paper ARI %.3f, dense ARI %.3f\n", paper_ari, dense_ari);
  // Measured: paper 0.14, dense 0.99 on these four scenes (0.96 with the
  // previous AIC level choice; 45-scene means: paper 0.13, dense 0.91, 0.87
  // with the AIC; MosdRealScenes.DenseModeChoosesNearlyTheBestLevel).
  EXPECT_LT (paper_ari, 0.25);
  EXPECT_GT (dense_ari, 0.9);
  EXPECT_GT (dense_ari - paper_ari, 0.7);
}
