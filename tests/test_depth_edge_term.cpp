// DepthEdgeTerm::apply against a plain walk of the segments: the optimised
// implementation (tables, SSE chunks of samples, depth computed on demand)
// must cut exactly the pairs the straightforward algorithm cuts.
#include <pcl/common/point_tests.h>

#include <Eigen/Geometry>

#include "test_support.h"
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>

namespace plc = pcl::live_cluster;

namespace {
/** The depth-edge test of DepthEdgeTerm written plainly: the depth image of
 * the whole cloud, and per pair a walk with a division and std::lround per
 * sample, stopping at the first violation. */
template <typename PointT>
struct PlainWalk {
  float step, fold, jump, jump_chord, max_distance;
  int samples, max_invalid;
  bool fill, smooth;
  float fill_agreement;
  std::vector<float> depth;
  int width = 0;

  explicit PlainWalk (const plc::DepthEdgeTerm<PointT>& t)
  : step (t.getSampleStep())
  , fold (t.getFoldTolerance())
  , jump (t.getDepthJumpRatio())
  , jump_chord (t.getJumpChordTolerance())
  , max_distance (t.getMaxPixelDistance())
  , samples (t.getMaxSamples())
  , max_invalid (t.getMaxInvalidSamples())
  , fill (t.getFillHoles())
  , smooth (t.getSmoothDepth())
  , fill_agreement (t.getFillAgreement())
  {}

  void
  computeDepth (const pcl::PointCloud<PointT>& cloud)
  {
    width = static_cast<int> (cloud.width);
    const Eigen::Vector3f axis = cloud.sensor_orientation_.toRotationMatrix().col (2);
    const float offset = axis.dot (cloud.sensor_origin_.template head<3>());
    depth.resize (cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const float z = pcl::isXYZFinite (cloud[i])
                          ? axis.dot (cloud[i].getVector3fMap()) - offset
                          : 0.0f;
      depth[i] = z > 0.0f ? z : std::numeric_limits<float>::quiet_NaN();
    }
    if (!fill && !smooth)
      return;
    // From the raw image: a hole between opposite neighbours that agree
    // within the fill agreement takes the mean of the best-agreeing pair
    // (fill); a pixel with depth the median of its 3x3 window (smooth).
    const std::vector<float> raw = depth;
    const int height = static_cast<int> (cloud.height);
    auto at = [&] (int u, int v) {
      return u < 0 || u >= width || v < 0 || v >= height
                 ? std::numeric_limits<float>::quiet_NaN()
                 : raw[v * width + u];
    };
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        const float z0 = raw[v * width + u];
        if (!std::isfinite (z0) && fill) {
          float best = std::numeric_limits<float>::infinity();
          for (const auto& d : {std::pair<int, int> (1, 0), {0, 1}, {1, 1}, {1, -1}}) {
            const float a = at (u + d.first, v + d.second),
                        b = at (u - d.first, v - d.second);
            if (!std::isfinite (a) || !std::isfinite (b))
              continue;
            if (std::abs (a - b) <= fill_agreement * std::min (a, b) &&
                std::abs (a - b) < best) {
              best = std::abs (a - b);
              depth[v * width + u] = 0.5f * (a + b);
            }
          }
        }
        else if (std::isfinite (z0) && smooth) {
          std::vector<float> z;
          for (int dv = -1; dv <= 1; ++dv)
            for (int du = -1; du <= 1; ++du)
              if (std::isfinite (at (u + du, v + dv)))
                z.push_back (at (u + du, v + dv));
          std::sort (z.begin(), z.end());
          const std::size_t n = z.size();
          depth[v * width + u] = n % 2 ? z[n / 2] : 0.5f * (z[n / 2 - 1] + z[n / 2]);
        }
      }
  }

  bool
  cuts (int ua, int va, float za, int ub, int vb, float zb) const
  {
    const float du = static_cast<float> (ub - ua), dv = static_cast<float> (vb - va);
    const float length = std::max (std::abs (du), std::abs (dv));
    if (length < 2.0f)
      return false;
    const int intervals =
        std::min (std::max (static_cast<int> (std::ceil (length / step)), 2), samples);
    const float inv_a = 1.0f / za, inv_b = 1.0f / zb;
    const bool along_u = std::abs (du) >= std::abs (dv);
    int invalid = 0;
    float previous = za, previous_inv_chord = inv_a;
    for (int k = 1; k < intervals; ++k) {
      const float t = static_cast<float> (k) / static_cast<float> (intervals);
      const int u = static_cast<int> (std::lround (static_cast<float> (ua) + t * du));
      const int v = static_cast<int> (std::lround (static_cast<float> (va) + t * dv));
      const float z = depth[static_cast<std::size_t> (v) * width + u];
      if (!std::isfinite (z)) {
        if (++invalid > max_invalid)
          return true;
        continue;
      }
      const float tu = along_u ? static_cast<float> (u - ua) * (1.0f / du)
                               : static_cast<float> (v - va) * (1.0f / dv);
      const float inv_chord = inv_a + tu * (inv_b - inv_a);
      if (z * inv_chord > 1.0f + fold)
        return true;
      if (jump > 0.0f && std::abs (z - previous) > jump * std::min (z, previous) &&
          (z > previous ? z * inv_chord : previous * previous_inv_chord) >
              1.0f + jump_chord)
        return true;
      previous = z;
      previous_inv_chord = inv_chord;
    }
    return jump > 0.0f && std::abs (zb - previous) > jump * std::min (zb, previous) &&
           (zb > previous ? 1.0f : previous * previous_inv_chord) > 1.0f + jump_chord;
  }

  /** Pairs (i < j) of \a features that are cut, as a 0/1 matrix. */
  Eigen::MatrixXi
  cutPairs (const pcl::PointCloud<PointT>& cloud, const pcl::Indices& features)
  {
    computeDepth (cloud);
    const auto n = static_cast<Eigen::Index> (features.size());
    Eigen::MatrixXi cut = Eigen::MatrixXi::Zero (n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = i + 1; j < n; ++j) {
        const int a = features[i], b = features[j];
        const float za = depth[a], zb = depth[b];
        if (!std::isfinite (za) || !std::isfinite (zb))
          continue;
        const float du = static_cast<float> (b % width - a % width),
                    dv = static_cast<float> (b / width - a / width);
        if (max_distance > 0.0f && du * du + dv * dv > max_distance * max_distance)
          continue;
        cut (i, j) = cuts (a % width, a / width, za, b % width, b / width, zb) ? 1 : 0;
      }
    return cut;
  }
};

/** Runs \a term on \a features of \a cloud from a random distance matrix and
 * expects exactly the plain walk's cuts; returns the number of cut pairs. */
template <typename PointT>
std::size_t
expectSameCuts (plc::DepthEdgeTerm<PointT>& term,
                const pcl::PointCloud<PointT>& cloud,
                const pcl::Indices& features,
                const std::string& what)
{
  // The plain walk has no normals: the tests made from them are compared apart.
  term.setOccluderBridgeAngle (0.0f);
  term.setConcavityAngle (0.0f);
  term.setFoldNoiseFactor (0.0f);
  term.setPlaneJoinFraction (0.0f); // nor planes
  const auto n = static_cast<Eigen::Index> (features.size());
  const Eigen::MatrixXi cut = PlainWalk<PointT> (term).cutPairs (cloud, features);
  Eigen::MatrixXf d0 = (Eigen::MatrixXf::Random (n, n).array() + 2.0f).matrix();
  d0 = (d0 + d0.transpose()).eval();
  Eigen::MatrixXf d = d0;
  term.apply (cloud, features, d);
  std::size_t mismatches = 0, cuts = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const float expected = cut (i, j) ? d0 (i, j) + term.getPenalty() : d0 (i, j);
      mismatches += d (i, j) != expected || d (j, i) != expected;
      cuts += static_cast<std::size_t> (cut (i, j));
    }
  EXPECT_EQ (mismatches, 0u) << what << ": " << n * (n - 1) / 2 << " pairs";
  EXPECT_EQ (term.getStatistics().cut, cuts) << what;
  EXPECT_EQ (term.getStatistics().pairs, static_cast<std::size_t> (n * (n - 1) / 2))
      << what;
  EXPECT_TRUE ((d.diagonal().array() == d0.diagonal().array()).all()) << what;
  return cuts;
}

using PointT = pcl::PointXYZRGB;

/** A pinhole view of a slanted wall with a box in front (depth steps), a
 * concave valley and a convex ridge on the floor (folds), NaN holes, pixels
 * behind the camera or at infinity, and 1 mm noise. The camera is rotated
 * and moved unless \a camera_frame. */
pcl::PointCloud<PointT>::Ptr
syntheticCloud (int width, int height, bool camera_frame, unsigned seed)
{
  pcl::PointCloud<PointT>::Ptr cloud (new pcl::PointCloud<PointT> (width, height));
  const float f = 0.9f * width, cx = width / 2.0f, cy = height / 2.0f;
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  if (!camera_frame) {
    rotation =
        Eigen::AngleAxisf (0.4f, Eigen::Vector3f (0.3f, 1.0f, -0.2f).normalized())
            .toRotationMatrix();
    centre = Eigen::Vector3f (0.2f, 1.1f, -0.7f);
  }
  std::mt19937 rng (seed);
  std::normal_distribution<float> noise (0.0f, 0.001f);
  std::uniform_real_distribution<float> uniform (0.0f, 1.0f);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const float x = (u - cx) / f, y = (v - cy) / f;
      float z = 2.0f + 0.6f * x; // the wall
      if (u > width / 4 && u < width / 2 && v > height / 4 && v < height / 2)
        z = 1.2f + 0.1f * y; // the box
      else if (v > 2 * height / 3) {
        const float across = std::abs (u - 0.7f * width) / width;
        z = u > width / 3
                ? 1.5f - 0.8f * across // valley: the crease is farthest
                : 1.3f + 0.8f * std::abs (u - 0.2f * width) / width; // ridge: nearest
      }
      z += noise (rng);
      PointT& p = (*cloud) (u, v);
      const float hole = uniform (rng);
      const bool in_disc = (u - 0.6f * width) * (u - 0.6f * width) +
                               (v - 0.3f * height) * (v - 0.3f * height) <
                           0.004f * width * width;
      if (hole < 0.03f || in_disc) {
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      Eigen::Vector3f c (x * z, y * z, z);
      if (hole < 0.035f)
        c = -c; // behind the camera
      else if (hole < 0.037f)
        c.x() = std::numeric_limits<float>::infinity();
      p.getVector3fMap() = rotation * c + centre;
      p.r = p.g = p.b = 128;
    }
  cloud->is_dense = false;
  cloud->sensor_origin_ = Eigen::Vector4f (centre.x(), centre.y(), centre.z(), 0.0f);
  cloud->sensor_orientation_ = Eigen::Quaternionf (rotation);
  return cloud;
}

/** Random pixels, the corners, and neighbouring and aligned pixels. */
pcl::Indices
syntheticFeatures (int width, int height, std::size_t count, unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_int_distribution<int> pixel (0, width * height - 1);
  pcl::Indices f = {0, width - 1, (height - 1) * width, width * height - 1};
  while (f.size() < count) {
    const int p = pixel (rng);
    f.push_back (p);
    if (f.size() % 10 == 0 && p % width + 1 < width)
      f.push_back (p + 1); // an adjacent pixel: nothing between
    if (f.size() % 15 == 0)
      f.push_back (p / width * width + (p + 37) % width); // the same row
  }
  return f;
}
} // namespace

TEST (DepthEdgeTerm, CutsTheSamePairsAsThePlainWalk)
{
  for (const bool camera_frame : {false, true}) {
    const auto cloud = syntheticCloud (320, 240, camera_frame, 3);
    const pcl::Indices features = syntheticFeatures (320, 240, 160, 5);
    plc::DepthEdgeTerm<PointT> term; // the defaults
    const std::size_t cuts = expectSameCuts (
        term, *cloud, features, camera_frame ? "camera frame" : "moved camera");
    // Not a vacuous comparison: the scene cuts some pairs and keeps others.
    const std::size_t pairs = features.size() * (features.size() - 1) / 2;
    EXPECT_GT (cuts, pairs / 10);
    EXPECT_LT (cuts, pairs * 9 / 10);
    // separates () makes the same test for one pair.
    PlainWalk<PointT> plain (term);
    const Eigen::MatrixXi cut = plain.cutPairs (*cloud, features);
    for (std::size_t i = 0; i + 1 < features.size(); i += 7)
      EXPECT_EQ (term.separates (*cloud, features[i], features[i + 1]),
                 cut (i, i + 1) == 1)
          << i;
  }
}

TEST (DepthEdgeTerm, CutsTheSamePairsAsThePlainWalkForOtherParameters)
{
  const auto cloud = syntheticCloud (320, 240, false, 11);
  const pcl::Indices features = syntheticFeatures (320, 240, 100, 13);
  struct Setting {
    float step;
    int samples;
    float fold, jump, jump_chord;
    int invalid;
    float max_distance;
  };
  const Setting settings[] = {
      {2.0f, 48, 0.005f, 0.04f, -1.0f, 5, 0.0f},       // dense samples
      {3.7f, 7, 0.005f, 0.04f, -1.0f, 5, 0.0f},        // few samples
      {5.0f, 48, 0.0f, 0.0f, -1.0f, 0, 0.0f},          // folds only, no holes
      {5.0f, 48, 0.01f, 0.02f, 0.002f, 2, 120.0f},     // occluders, short pairs
      {100.0f, 2, 0.005f, 0.04f, -1.0f, 5, 0.0f},      // one sample
      {0.2f, 1500, 0.005f, 0.04f, -1.0f, 1000, 0.0f}}; // untabled fractions
  plc::DepthEdgeTerm<PointT> term;
  for (const Setting& s : settings) {
    term.setSampleStep (s.step);
    term.setMaxSamples (s.samples);
    term.setFoldTolerance (s.fold);
    term.setDepthJumpRatio (s.jump);
    term.setJumpChordTolerance (s.jump_chord);
    term.setMaxInvalidSamples (s.invalid);
    term.setMaxPixelDistance (s.max_distance);
    expectSameCuts (term,
                    *cloud,
                    features,
                    "step " + std::to_string (s.step) + ", " +
                        std::to_string (s.samples) + " samples");
  }
}

TEST (DepthEdgeTerm, CutsTheSamePairsAsThePlainWalkWithEveryHoleHandling)
{
  // The synthetic view, then the same with every 2nd row and column without
  // depth (depth registered to colour by forward warping): hole filling and
  // smoothing on and off, each against the plain walk.
  std::size_t view_cuts = 0;
  const auto view = syntheticCloud (320, 240, false, 31);
  for (const bool grid : {false, true}) {
    auto cloud = syntheticCloud (320, 240, false, 31);
    if (grid)
      for (int v = 0; v < 240; ++v)
        for (int u = 0; u < 320; ++u)
          if (u % 2 == 1 || v % 2 == 1)
            (*cloud) (u, v).x = (*cloud) (u, v).y = (*cloud) (u, v).z =
                std::numeric_limits<float>::quiet_NaN();
    // The same features in both clouds: pixels the grid keeps, snapped to even rows and
    // columns.
    pcl::Indices features;
    for (const auto i : syntheticFeatures (320, 240, 300, 33)) {
      const int u = i % 320 / 2 * 2, v = i / 320 / 2 * 2;
      if (pcl::isXYZFinite ((*cloud) (u, v)) && pcl::isXYZFinite ((*view) (u, v)))
        features.push_back (v * 320 + u);
    }
    std::sort (features.begin(), features.end());
    features.erase (std::unique (features.begin(), features.end()), features.end());
    ASSERT_GE (features.size(), 100u);
    std::size_t cuts[2][2] = {};
    for (const bool fill : {false, true})
      for (const bool smooth : {false, true}) {
        plc::DepthEdgeTerm<PointT> term;
        term.setFillHoles (fill);
        term.setSmoothDepth (smooth);
        cuts[fill][smooth] =
            expectSameCuts (term,
                            *cloud,
                            features,
                            std::string (grid ? "hole grid" : "view") +
                                (fill ? ", fill" : "") + (smooth ? ", smooth" : ""));
      }
    std::cout << (grid ? "hole grid" : "view") << ": cut pairs " << cuts[0][0]
              << " (holes missing), " << cuts[1][0] << " (holes bridged), "
              << cuts[1][1] << " (bridged and smoothed)\n";
    if (!grid)
      view_cuts = cuts[1][0];
    else {
      // Bridged, the grid cuts about the pairs the full view cuts (29 907 and
      // 29 956); read as missing samples, its holes cut more (35 096).
      EXPECT_LE (cuts[1][0], view_cuts + view_cuts / 5) << view_cuts;
      EXPECT_GT (cuts[0][0], cuts[1][0] + cuts[1][0] / 10);
    }
  }
}

TEST (DepthEdgeTerm, ForgetsTheDepthOfThePreviousCloud)
{
  // One term over clouds of the same size and of another size, in turn: no
  // depth computed for one cloud may be used for the next.
  plc::DepthEdgeTerm<PointT> term;
  const auto a = syntheticCloud (320, 240, false, 21),
             b = syntheticCloud (320, 240, true, 22);
  const auto c = syntheticCloud (200, 150, false, 23);
  const pcl::Indices fa = syntheticFeatures (320, 240, 120, 24),
                     fc = syntheticFeatures (200, 150, 80, 25);
  expectSameCuts (term, *a, fa, "first cloud");
  expectSameCuts (term, *b, fa, "second cloud, same size");
  expectSameCuts (term, *c, fc, "third cloud, smaller");
  expectSameCuts (term, *a, fa, "first cloud again");
  // Points moved between two calls on the same cloud are seen too.
  for (auto& p : *a)
    p.z += 0.3f;
  expectSameCuts (term, *a, fa, "first cloud, moved");
}

TEST (DepthEdgeTerm, CutsTheSamePairsAsThePlainWalkOnMosdScenes)
{
  PLC_REQUIRE_SHARED_DATA (dir, "mosd-learn");
  // Every fifth learn scene keeps the test short; one term for all, as the
  // keyframe clustering uses it.
  plc::DepthEdgeTerm<pcl::PointXYZRGBL> term;
  std::size_t pairs = 0, cuts = 0;
  for (int i = 0; i < 45; i += 5) {
    const std::string file = dir + "/learn" + std::to_string (i) + ".pcd";
    pcl::PointCloud<pcl::PointXYZRGBL> cloud;
    plc::KeyframeFileInfo info;
    std::string error;
    ASSERT_TRUE (plc::loadKeyframePCD (file, cloud, info, error)) << error;
    const pcl::Indices features =
        plc::detectOrganizedFeatures (cloud, plc::FeatureDetectionParameters());
    ASSERT_GT (features.size(), 20u) << file;
    cuts += expectSameCuts (term, cloud, features, file);
    pairs += features.size() * (features.size() - 1) / 2;
  }
  std::cout << "mOSD learn (9 scenes): " << pairs << " pairs, " << cuts
            << " cut, as the plain walk\n";
  EXPECT_GT (cuts, pairs / 10);
}

namespace {
/** A camera-frame pinhole view (f = 0.9 width) of the depth \a z (u, v), with
 * \a noise metres of Gaussian noise (NaN depth: no point). */
template <typename DepthFunction>
pcl::PointCloud<PointT>::Ptr
cloudOfDepth (int width, int height, DepthFunction z, float noise, unsigned seed)
{
  pcl::PointCloud<PointT>::Ptr cloud (new pcl::PointCloud<PointT> (width, height));
  const float f = 0.9f * width, cx = width / 2.0f, cy = height / 2.0f;
  std::mt19937 rng (seed);
  std::normal_distribution<float> gauss (0.0f, noise);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const float depth = z (u, v) + (noise > 0.0f ? gauss (rng) : 0.0f);
      PointT& p = (*cloud) (u, v);
      p.x = (u - cx) / f * depth;
      p.y = (v - cy) / f * depth;
      p.z = depth;
      p.r = p.g = p.b = 128;
    }
  cloud->is_dense = false;
  return cloud;
}

/** True when \a term cuts the pair of pixels (u0, v0), (u1, v1) of \a cloud. */
bool
cutsPair (plc::DepthEdgeTerm<PointT>& term,
          const pcl::PointCloud<PointT>& cloud,
          int u0,
          int v0,
          int u1,
          int v1)
{
  const pcl::Indices features = {v0 * static_cast<int> (cloud.width) + u0,
                                 v1 * static_cast<int> (cloud.width) + u1};
  Eigen::MatrixXf d = Eigen::MatrixXf::Zero (2, 2);
  term.apply (cloud, features, d);
  EXPECT_EQ (d (0, 1), d (1, 0));
  return d (0, 1) > 0.0f;
}
} // namespace

TEST (DepthEdgeTerm, OccluderBridgingJoinsAPlaneSeenOnBothSidesOfAPole)
{
  // A slanted wall at about 2 m, a pole 0.8 m in front of it in the middle of
  // the image, and to the right a second wall, parallel to the first, 0.3 m
  // behind it (in the lower half of the image).
  const int w = 320, h = 240;
  const auto cloud = cloudOfDepth (
      w,
      h,
      [w, h] (int u, int v) {
        const float x = (u - w / 2.0f) / (0.9f * w);
        if (u >= 150 && u < 166)
          return 1.2f; // the pole
        return 2.0f + 0.3f * x + (u > 250 && v > h / 2 ? 0.3f : 0.0f);
      },
      0.0005f,
      7);
  plc::DepthEdgeTerm<PointT> term;
  ASSERT_EQ (term.getOccluderBridgeAngle(), 10.0f); // the default
  // The wall is a large plane: the walk is tested without the plane test
  // (PlaneJoinKeepsTheFeaturesOfOneLargePlaneTogether has it).
  term.setPlaneJoinFraction (0.0f);
  // Both sides of the pole on one plane: joined.
  EXPECT_FALSE (cutsPair (term, *cloud, 100, 60, 220, 70));
  EXPECT_EQ (term.getStatistics().bridged, 1u);
  // Without the bridging the pole's depth jumps cut the pair.
  term.setOccluderBridgeAngle (0.0f);
  EXPECT_TRUE (cutsPair (term, *cloud, 100, 60, 220, 70));
  term.setOccluderBridgeAngle (10.0f);
  // The parallel wall behind: same normals, but not the same plane.
  EXPECT_TRUE (cutsPair (term, *cloud, 100, 180, 290, 180));
  // A pole pixel and the wall: a real depth edge, not bridged.
  EXPECT_TRUE (cutsPair (term, *cloud, 157, 100, 220, 100));
  // A pair not crossing the pole is not cut either way.
  EXPECT_FALSE (cutsPair (term, *cloud, 20, 60, 120, 80));
}

TEST (DepthEdgeTerm, PlaneJoinKeepsTheFeaturesOfOneLargePlaneTogether)
{
  // The wall and pole of OccluderBridgingJoinsAPlaneSeenOnBothSidesOfAPole,
  // the wall's right part 0.3 m farther back over the lower half.
  const int w = 320, h = 240;
  const auto cloud = cloudOfDepth (
      w,
      h,
      [w, h] (int u, int v) {
        const float x = (u - w / 2.0f) / (0.9f * w);
        if (u >= 150 && u < 166)
          return 1.2f; // the pole
        return 2.0f + 0.3f * x + (u > 250 && v > h / 2 ? 0.3f : 0.0f);
      },
      0.0005f,
      7);
  plc::DepthEdgeTerm<PointT> term;
  ASSERT_EQ (term.getPlaneJoinFraction(), 0.9f); // the default
  term.setOccluderBridgeAngle (0.0f);            // the plane test alone
  // Both sides of the pole on the wall, a large plane: not tested, not cut.
  EXPECT_FALSE (cutsPair (term, *cloud, 100, 60, 220, 70));
  EXPECT_GE (term.getStatistics().planes, 1u);
  EXPECT_EQ (term.getStatistics().on_plane, 2u);
  EXPECT_EQ (term.getStatistics().coplanar, 1u);
  // Off: the pole's depth jumps cut the pair.
  term.setPlaneJoinFraction (0.0f);
  EXPECT_TRUE (cutsPair (term, *cloud, 100, 60, 220, 70));
  term.setPlaneJoinFraction (0.9f);
  // The part 0.3 m behind is not on the wall's plane: cut.
  EXPECT_TRUE (cutsPair (term, *cloud, 100, 180, 290, 180));
  // A pole pixel and the wall: the pole is no plane of 10 % of the frame.
  EXPECT_TRUE (cutsPair (term, *cloud, 157, 100, 220, 100));
  EXPECT_EQ (term.getStatistics().coplanar, 0u);
}

TEST (DepthEdgeTerm, ConcavityTestCutsAValleyAndKeepsARidge)
{
  // Two faces meeting in a vertical crease at u = 160, 10 cm deep at 1.5 m:
  // a valley (the crease farthest) in the upper half, a ridge (the crease
  // nearest) in the lower half. The walk's own tests are off (fold tolerance
  // 1, no jump test), so only the concavity test can cut.
  const int w = 320, h = 240;
  const auto cloud = cloudOfDepth (
      w,
      h,
      [w, h] (int u, int v) {
        const float across =
            std::abs (u - w / 2.0f) / (0.9f * w); // tan of the angle from the crease
        return v < h / 2 ? 1.6f - 0.5f * across : 1.4f + 0.5f * across;
      },
      0.0005f,
      9);
  plc::DepthEdgeTerm<PointT> term;
  term.setFoldTolerance (1.0f);
  term.setDepthJumpRatio (0.0f);
  term.setOccluderBridgeAngle (0.0f);
  EXPECT_EQ (term.getConcavityAngle(), 0.0f); // off by default
  EXPECT_FALSE (cutsPair (term, *cloud, 60, 50, 260, 60));
  term.setConcavityAngle (20.0f);
  EXPECT_TRUE (cutsPair (term, *cloud, 60, 50, 260, 60)); // across the valley
  EXPECT_EQ (term.getStatistics().concave, 1u);
  EXPECT_FALSE (cutsPair (term, *cloud, 60, 180, 260, 190)); // across the ridge: convex
  EXPECT_FALSE (
      cutsPair (term, *cloud, 40, 50, 120, 70)); // one face of the valley: a plane
  // A steeper angle than the valley's faces (about 24 degrees to the chord) keeps it.
  term.setConcavityAngle (40.0f);
  EXPECT_FALSE (cutsPair (term, *cloud, 60, 50, 260, 60));
}

TEST (DepthEdgeTerm, FoldToleranceFollowsTheDepthNoiseOfTheFrame)
{
  // A wall at 2-2.4 m with axial noise sigma = 0.0028 z^2 (11 mm at 2 m, above
  // the fixed fold tolerance of 0.5 % of depth), and a concave crease 0.3 m
  // deep in its right third: the noise cuts pairs on the wall, the noise
  // factor stops that, and the crease stays cut.
  const int w = 320, h = 240;
  const auto cloud = cloudOfDepth (
      w,
      h,
      [w] (int u, int) {
        const float x = (u - w / 2.0f) / (0.9f * w);
        return 2.0f + 0.2f * x +
               (u > 220 ? 0.6f * (u - 220) / (0.9f * w) * (u < 270 ? 1.0f : -1.0f)
                        : 0.0f) +
               (u >= 270 ? 0.6f * 50.0f / (0.9f * w) * 2.0f : 0.0f);
      },
      0.0f,
      3);
  // The noise: sigma = c z^2 per pixel, deterministic.
  std::mt19937 rng (5);
  std::normal_distribution<float> gauss (0.0f, 1.0f);
  for (auto& p : *cloud) {
    const float z = p.z, dz = 0.0028f * z * z * gauss (rng);
    p.x *= (z + dz) / z;
    p.y *= (z + dz) / z;
    p.z = z + dz;
  }
  plc::DepthEdgeTerm<PointT> term;
  ASSERT_EQ (term.getFoldNoiseFactor(), 4.0f); // the default
  term.setFoldNoiseFactor (0.0f);
  int wall_cut = 0;
  for (int k = 0; k < 10; ++k)
    wall_cut +=
        cutsPair (term, *cloud, 20 + 3 * k, 40 + 10 * k, 190 - 2 * k, 200 - 10 * k) ? 1
                                                                                    : 0;
  EXPECT_GE (wall_cut, 5); // the noise alone cuts most pairs of the wall
  EXPECT_EQ (term.getStatistics().noise_coefficient, 0.0f); // not estimated when off
  term.setFoldNoiseFactor (4.0f);
  wall_cut = 0;
  for (int k = 0; k < 10; ++k)
    wall_cut +=
        cutsPair (term, *cloud, 20 + 3 * k, 40 + 10 * k, 190 - 2 * k, 200 - 10 * k) ? 1
                                                                                    : 0;
  EXPECT_LE (wall_cut, 1);
  // The estimate: about 0.0028 (the lower quartile of the windows' plane fits).
  EXPECT_GT (term.getStatistics().noise_coefficient, 0.0015f);
  EXPECT_LT (term.getStatistics().noise_coefficient, 0.0045f);
  // Across the crease: still cut.
  EXPECT_TRUE (cutsPair (term, *cloud, 150, 120, 300, 120));
}

TEST (DepthEdgeTerm, ConvexBridgingJoinsACylinderSeenOnBothSidesOfAPole)
{
  // A vertical cylinder of radius 0.5 m with its axis at 2 m, a pole 0.8 m
  // in front of it in the middle of the image.
  const int w = 320, h = 240;
  const auto cloud = cloudOfDepth (
      w,
      h,
      [w] (int u, int) {
        if (u >= 150 && u < 166)
          return 1.2f; // the pole
        const float x = (u - w / 2.0f) / (0.9f * w) * 1.8f;
        return 2.0f - std::sqrt (0.25f - x * x);
      },
      0.0002f,
      11);
  plc::DepthEdgeTerm<PointT> term;
  EXPECT_EQ (term.getConvexBridgeAngle(), 0.0f); // off by default
  // The two sides' normals differ by about 45 degrees: not coplanar, cut.
  EXPECT_TRUE (cutsPair (term, *cloud, 130, 100, 190, 110));
  term.setConvexBridgeAngle (60.0f);
  EXPECT_FALSE (cutsPair (term, *cloud, 130, 100, 190, 110));
  EXPECT_EQ (term.getStatistics().bridged, 1u);
  // A pole pixel and the cylinder: still a depth edge.
  EXPECT_TRUE (cutsPair (term, *cloud, 157, 100, 190, 100));
  // Normals further apart than the angle: cut.
  term.setConvexBridgeAngle (20.0f);
  EXPECT_TRUE (cutsPair (term, *cloud, 130, 100, 190, 110));
}
