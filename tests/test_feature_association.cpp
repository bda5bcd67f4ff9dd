/*
 * Tests of pcl::live_cluster::FeatureAssociation: persistent feature ids from
 * 3D proximity with a depth-relative tolerance (paper Eq. 1).
 */
#include <gtest/gtest.h>

#include <pcl_live_cluster/sequence/cooccurrence_accumulator.h>
#include <pcl_live_cluster/sequence/feature_association.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>

using pcl::live_cluster::AssociationMap;
using pcl::live_cluster::CooccurrenceAccumulator;
using pcl::live_cluster::FeatureAssociation;
using pcl::live_cluster::INVALID_FEATURE_ID;

namespace {
template <typename PointT>
PointT
makePoint (double x, double y, double z)
{
  PointT p;
  p.x = static_cast<float> (x);
  p.y = static_cast<float> (y);
  p.z = static_cast<float> (z);
  p.r = p.g = p.b = 128;
  return p;
}

pcl::PointCloud<pcl::PointXYZRGB>
cloudOf (const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& camera)
{
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  for (const auto& p : pts)
    cloud.push_back (makePoint<pcl::PointXYZRGB> (p.x(), p.y(), p.z()));
  cloud.sensor_origin_ = Eigen::Vector4f (static_cast<float> (camera.x()),
                                          static_cast<float> (camera.y()),
                                          static_cast<float> (camera.z()),
                                          0.0f);
  return cloud;
}

/** Result of associating a synthetic sequence whose true ids are withheld. */
struct SequenceScore {
  std::size_t observations = 0;
  std::size_t consistent = 0; // same recovered id as the true id's first observation
  std::size_t pure = 0;       // recovered id first given to this same true id
  std::size_t true_features = 0;
  std::size_t map_features = 0;
  std::size_t nan_features = 0;
  std::size_t nan_with_id = 0;
  double max_tree_ms = 0.0;
  std::vector<std::vector<std::uint64_t>>
      ids;                            // per keyframe, the ids given to its points
  std::vector<std::uint64_t> map_ids; // the map at the end: ids and positions
  std::vector<Eigen::Vector3d> map_positions;
};

/** Random features in front of a camera that moves along x; each keyframe
 * sees the features in its field of view, minus random dropouts, with
 * Gaussian position noise of sigma = noise * depth per axis, in shuffled
 * order and with NaN points mixed in. */
SequenceScore
runSequence (unsigned seed,
             int features,
             double min_separation,
             double noise,
             int keyframes,
             double tolerance)
{
  std::mt19937 rng (seed);
  std::uniform_real_distribution<double> ux (-3.0, 3.0), uy (-1.0, 1.0), uz (1.5, 5.0),
      u01 (0, 1);
  std::normal_distribution<double> gauss (0.0, 1.0);
  std::vector<Eigen::Vector3d> truth;
  while (static_cast<int> (truth.size()) < features) {
    const Eigen::Vector3d p (ux (rng), uy (rng), uz (rng));
    bool ok = true;
    for (const auto& q : truth)
      if ((p - q).norm() < min_separation) {
        ok = false;
        break;
      }
    if (ok)
      truth.push_back (p);
  }

  FeatureAssociation<pcl::PointXYZRGB> association;
  association.setTolerance (tolerance);
  SequenceScore score;
  std::map<std::size_t, std::uint64_t> first_recovered; // true id -> recovered id
  std::map<std::uint64_t, std::size_t> owner;           // recovered id -> true id
  for (int k = 0; k < keyframes; ++k) {
    const double t = keyframes > 1 ? static_cast<double> (k) / (keyframes - 1) : 0.0;
    const Eigen::Vector3d camera (-2.0 + 4.0 * t, 0.2 * std::sin (6.0 * t), 0.3 * t);
    std::vector<std::size_t> seen;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const Eigen::Vector3d d = truth[i] - camera;
      if (d.z() > 0.5 && std::abs (d.x() / d.z()) < 0.6 &&
          std::abs (d.y() / d.z()) < 0.45 && u01 (rng) > 0.25)
        seen.push_back (i);
    }
    std::shuffle (seen.begin(), seen.end(), rng);
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    cloud.sensor_origin_ = Eigen::Vector4f (static_cast<float> (camera.x()),
                                            static_cast<float> (camera.y()),
                                            static_cast<float> (camera.z()),
                                            0.0f);
    std::vector<long> truth_of; // per cloud point: true id, -1 for NaN
    for (std::size_t s = 0; s < seen.size(); ++s) {
      if (s % 37 == 5) {
        const float nan = std::numeric_limits<float>::quiet_NaN();
        pcl::PointXYZRGB p;
        p.x = p.y = p.z = nan;
        cloud.push_back (p);
        truth_of.push_back (-1);
      }
      const Eigen::Vector3d& x = truth[seen[s]];
      const double depth = (x - camera).norm();
      const Eigen::Vector3d noisy =
          x + noise * depth * Eigen::Vector3d (gauss (rng), gauss (rng), gauss (rng));
      cloud.push_back (makePoint<pcl::PointXYZRGB> (noisy.x(), noisy.y(), noisy.z()));
      truth_of.push_back (static_cast<long> (seen[s]));
    }
    pcl::Indices indices (cloud.size());
    std::iota (indices.begin(), indices.end(), 0);
    const std::vector<std::uint64_t> ids = association.associate (cloud, indices);
    score.ids.push_back (ids);
    score.max_tree_ms = std::max (score.max_tree_ms, association.stats().tree_build_ms);
    for (std::size_t q = 0; q < ids.size(); ++q) {
      if (truth_of[q] < 0) {
        ++score.nan_features;
        score.nan_with_id += ids[q] != INVALID_FEATURE_ID;
        continue;
      }
      const std::size_t true_id = static_cast<std::size_t> (truth_of[q]);
      ++score.observations;
      const auto f = first_recovered.emplace (true_id, ids[q]);
      score.consistent += f.first->second == ids[q];
      const auto o = owner.emplace (ids[q], true_id);
      score.pure += o.first->second == true_id;
    }
  }
  score.true_features = first_recovered.size();
  score.map_features = association.map().size();
  score.map_ids.assign (association.map().ids().begin(), association.map().ids().end());
  score.map_positions = association.map().positions();
  return score;
}
} // namespace

TEST (FeatureAssociation, RecoversWithheldIdsOneToOne)
{
  // separation 0.15 m > 2 * 0.02 * 5 m: unambiguous at tolerance 0.02
  const SequenceScore s = runSequence (1u, 600, 0.15, 0.002, 25, 0.02);
  ASSERT_GT (s.observations, 3000u);
  const double consistent = static_cast<double> (s.consistent) / s.observations;
  const double pure = static_cast<double> (s.pure) / s.observations;
  RecordProperty ("observations", static_cast<int> (s.observations));
  RecordProperty ("consistent_permille", static_cast<int> (1000 * consistent));
  RecordProperty ("pure_permille", static_cast<int> (1000 * pure));
  EXPECT_GE (consistent, 0.99) << s.consistent << " / " << s.observations;
  EXPECT_GE (pure, 0.99) << s.pure << " / " << s.observations;
  // one map feature per true feature seen (within 1 %)
  EXPECT_LE (s.map_features, s.true_features + s.true_features / 100);
  EXPECT_GE (s.map_features, s.true_features);
  EXPECT_GT (s.nan_features, 0u);
  EXPECT_EQ (s.nan_with_id, 0u);
}

TEST (FeatureAssociation, RecoversIdsOfRandomFeaturesWithoutSeparation)
{
  // 1500 uniform random features (close pairs within the tolerance happen:
  // mean spacing ~0.3 m, radius up to 0.1 m), larger noise
  const SequenceScore s = runSequence (2u, 1500, 0.0, 0.003, 25, 0.02);
  const double consistent = static_cast<double> (s.consistent) / s.observations;
  const double pure = static_cast<double> (s.pure) / s.observations;
  RecordProperty ("consistent_permille", static_cast<int> (1000 * consistent));
  RecordProperty ("pure_permille", static_cast<int> (1000 * pure));
  EXPECT_GE (consistent, 0.97);
  EXPECT_GE (pure, 0.97);
}

TEST (FeatureAssociation, NoiseAboveToleranceBreaksIdentity)
{
  // the test above can fail: with noise of the order of the tolerance,
  // identities are lost (so the >= 99 % really measures something)
  const SequenceScore s = runSequence (3u, 300, 0.15, 0.02, 15, 0.02);
  const double consistent = static_cast<double> (s.consistent) / s.observations;
  RecordProperty ("consistent_permille", static_cast<int> (1000 * consistent));
  EXPECT_LT (consistent, 0.9);
  EXPECT_GT (s.map_features, s.true_features + s.true_features / 10);
}

TEST (FeatureAssociation, ToleranceScalesWithDepth)
{
  const Eigen::Vector3d camera (0, 0, 0);
  for (double depth : {3.0, 0.3}) {
    FeatureAssociation<pcl::PointXYZRGB> association;
    EXPECT_DOUBLE_EQ (association.getTolerance(), 0.02); // documented default
    const auto first = association.associate (cloudOf ({{0, 0, depth}}, camera));
    ASSERT_EQ (first, (std::vector<std::uint64_t>{0}));
    // a 2 cm offset: within 0.02 * 3 m = 6 cm, not within 0.02 * 0.3 m = 6 mm
    const auto second = association.associate (cloudOf ({{0.02, 0, depth}}, camera));
    if (depth == 3.0) {
      EXPECT_EQ (second[0], 0u) << "2 cm at 3 m must match";
      EXPECT_EQ (association.stats().matched, 1u);
    }
    else {
      EXPECT_EQ (second[0], 1u) << "2 cm at 0.3 m must not match";
      EXPECT_EQ (association.stats().created, 1u);
    }
  }
}

TEST (FeatureAssociation, ToleranceBoundaryUsesDistanceToCameraCentre)
{
  // camera away from the origin: the depth is ||x - c||, c = sensor_origin_
  const Eigen::Vector3d camera (5, 1, -2);
  const Eigen::Vector3d m (5, 1, 0); // 2 m in front of the camera
  for (const auto& c :
       std::vector<std::pair<double, bool>>{{0.0395, true}, {0.0405, false}}) {
    FeatureAssociation<pcl::PointXYZRGB> association;
    association.associate (cloudOf ({m}, camera));
    const Eigen::Vector3d x = m + Eigen::Vector3d (c.first, 0, 0);
    // ||x - c|| = sqrt (4 + d^2) ~ 2.0004: limit 0.040008
    const auto ids = association.associate (cloudOf ({x}, camera));
    EXPECT_EQ (ids[0] == 0u, c.second) << "offset " << c.first;
  }
  // tolerance 0 matches exact positions only
  FeatureAssociation<pcl::PointXYZRGB> exact;
  exact.setTolerance (0.0);
  exact.associate (cloudOf ({m}, camera));
  EXPECT_EQ (exact.associate (cloudOf ({m}, camera))[0], 0u);
  EXPECT_EQ (exact.associate (cloudOf ({m + Eigen::Vector3d (1e-4, 0, 0)}, camera))[0],
             1u);
}

TEST (FeatureAssociation, ConflictsResolvedGreedilyByDistanceThenIndex)
{
  const Eigen::Vector3d camera (0, 0, 0);
  {
    // two keyframe features near one map feature: the closer wins
    FeatureAssociation<pcl::PointXYZRGB> a;
    a.associate (cloudOf ({{0, 0, 1}}, camera));
    const auto ids = a.associate (cloudOf ({{0.01, 0, 1}, {0.005, 0, 1}}, camera));
    EXPECT_EQ (ids, (std::vector<std::uint64_t>{1, 0}));
    EXPECT_EQ (a.stats().conflicts, 1u);
    EXPECT_EQ (a.stats().matched, 1u);
    EXPECT_EQ (a.stats().created, 1u);
  }
  {
    // equidistant: the lower keyframe index wins
    FeatureAssociation<pcl::PointXYZRGB> a;
    a.associate (cloudOf ({{0, 0, 1}}, camera));
    const auto ids = a.associate (cloudOf ({{0.005, 0, 1}, {-0.005, 0, 1}}, camera));
    EXPECT_EQ (ids, (std::vector<std::uint64_t>{0, 1}));
  }
  {
    // the loser of a conflict falls back to its next candidate
    FeatureAssociation<pcl::PointXYZRGB> a;
    EXPECT_EQ (a.associate (cloudOf ({{0, 0, 1}, {0.012, 0, 1}}, camera)),
               (std::vector<std::uint64_t>{0, 1}));
    const auto ids = a.associate (cloudOf ({{0.011, 0, 1}, {0.010, 0, 1}}, camera));
    EXPECT_EQ (ids, (std::vector<std::uint64_t>{1, 0}));
    EXPECT_EQ (a.stats().created, 0u);
  }
  {
    // one keyframe feature never takes two map features, and features of the
    // same keyframe never match each other
    FeatureAssociation<pcl::PointXYZRGB> a;
    const auto ids = a.associate (cloudOf ({{0, 0, 1}, {0.001, 0, 1}}, camera));
    EXPECT_EQ (ids, (std::vector<std::uint64_t>{0, 1}));
    EXPECT_EQ (a.associate (cloudOf ({{0.0005, 0, 1}}, camera)).size(), 1u);
    EXPECT_EQ (a.map().size(), 2u);
  }
}

TEST (FeatureAssociation, RunningMeanAndFreshIds)
{
  const Eigen::Vector3d camera (0, 0, 0);
  FeatureAssociation<pcl::PointXYZRGB> a;
  a.setFirstId (1000);
  EXPECT_EQ (a.associate (cloudOf ({{0, 0, 2}, {1, 0, 2}}, camera)),
             (std::vector<std::uint64_t>{1000, 1001}));
  a.associate (cloudOf ({{0.02, 0, 2}}, camera));
  a.associate (cloudOf ({{0.01, 0.03, 2}}, camera));
  EXPECT_EQ (a.map().observations()[0], 3u);
  EXPECT_NEAR (a.map().positions()[0].x(), 0.01, 1e-7);
  EXPECT_NEAR (a.map().positions()[0].y(), 0.01, 1e-7);
  EXPECT_NEAR (a.map().positions()[0].z(), 2.0, 1e-6);
  EXPECT_EQ (a.map().observations()[1], 1u);
  EXPECT_EQ (a.getNextId(), 1002u);
  EXPECT_EQ (a.associate (cloudOf ({{-1, 0, 2}}, camera))[0], 1002u);
}

TEST (FeatureAssociation, InvalidRepeatedAndOutOfRangeFeatures)
{
  const Eigen::Vector3d camera (0, 0, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  FeatureAssociation<pcl::PointXYZRGB> a;
  const auto cloud = cloudOf ({{0, 0, 1}, {nan, 0, 1}, {1, 0, 1}}, camera);
  const auto ids = a.associate (cloud, pcl::Indices{0, 1, 2, 0, 7, -1});
  ASSERT_EQ (ids.size(), 6u);
  EXPECT_EQ (ids[0], 0u);
  EXPECT_EQ (ids[1], INVALID_FEATURE_ID);
  EXPECT_EQ (ids[2], 1u);
  EXPECT_EQ (ids[3], 0u); // repeated index: id of the first listing
  EXPECT_EQ (ids[4], INVALID_FEATURE_ID);
  EXPECT_EQ (ids[5], INVALID_FEATURE_ID);
  EXPECT_EQ (a.stats().invalid, 3u);
  EXPECT_EQ (a.stats().repeated, 1u);
  EXPECT_EQ (a.map().size(), 2u);
  EXPECT_EQ (a.map().observations()[0], 1u); // not updated twice

  // the accumulator ignores the sentinel
  CooccurrenceAccumulator acc;
  const auto r = acc.addKeyframe (ids, {0, 0, 0, 0, 0, 0});
  EXPECT_EQ (r.added, 2u);
  EXPECT_EQ (r.skipped, 3u);
  EXPECT_EQ (r.duplicates, 1u);
}

TEST (FeatureAssociation, PclBaseInterfaceAndOtherPointTypes)
{
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGBL>>();
  for (int i = 0; i < 5; ++i)
    cloud->push_back (makePoint<pcl::PointXYZRGBL> (i, 0, 2));
  FeatureAssociation<pcl::PointXYZRGBL> a;
  std::vector<std::uint64_t> ids;
  EXPECT_FALSE (a.associate (ids)); // no input
  a.setInputCloud (cloud);
  auto indices = pcl::make_shared<pcl::Indices> (pcl::Indices{4, 2});
  a.setIndices (indices);
  ASSERT_TRUE (a.associate (ids));
  EXPECT_EQ (ids, (std::vector<std::uint64_t>{0, 1}));
  ASSERT_TRUE (a.associate (ids));
  EXPECT_EQ (ids, (std::vector<std::uint64_t>{0, 1}));

  pcl::PointCloud<pcl::PointXYZRGBA> rgba;
  rgba.push_back (makePoint<pcl::PointXYZRGBA> (0, 0, 1));
  FeatureAssociation<pcl::PointXYZRGBA> b;
  EXPECT_EQ (b.associate (rgba)[0], 0u);
  EXPECT_EQ (b.associate (rgba)[0], 0u);
}

TEST (FeatureAssociation, DeterministicAcrossRuns)
{
  const SequenceScore a = runSequence (9u, 300, 0.0, 0.003, 10, 0.02);
  const SequenceScore b = runSequence (9u, 300, 0.0, 0.003, 10, 0.02);
  EXPECT_EQ (a.consistent, b.consistent);
  EXPECT_EQ (a.pure, b.pure);
  EXPECT_EQ (a.map_features, b.map_features);
  // Not only the totals: every id of every keyframe, and the map itself.
  ASSERT_EQ (a.ids.size(), 10u);
  EXPECT_EQ (a.ids, b.ids);
  EXPECT_EQ (a.map_ids, b.map_ids);
  ASSERT_EQ (a.map_positions.size(), b.map_positions.size());
  for (std::size_t i = 0; i < a.map_positions.size(); ++i)
    EXPECT_TRUE (a.map_positions[i] == b.map_positions[i]) << i;
}

TEST (FeatureAssociation, MapSerializesIntoTheCheckpointBlob)
{
  const Eigen::Vector3d camera (0, 0, 0);
  std::mt19937 rng (4);
  std::uniform_real_distribution<double> u (-1, 1);
  std::vector<std::vector<Eigen::Vector3d>> frames;
  for (int k = 0; k < 6; ++k) {
    std::vector<Eigen::Vector3d> f;
    for (int i = 0; i < 50; ++i)
      f.emplace_back (0.3 * i / 50.0 + 0.001 * u (rng), 0.001 * u (rng), 2.0);
    frames.push_back (f);
  }
  FeatureAssociation<pcl::PointXYZRGB> uninterrupted, first_half;
  first_half.setFirstId (10);
  uninterrupted.setFirstId (10);
  for (int k = 0; k < 3; ++k) {
    uninterrupted.associate (cloudOf (frames[k], camera));
    first_half.associate (cloudOf (frames[k], camera));
  }
  // checkpoint the map inside the accumulator's user blob
  CooccurrenceAccumulator acc;
  std::vector<std::uint8_t> blob = {7}; // other stages may put bytes before
  first_half.map().serialize (blob);
  acc.setUserBlob (blob);
  const std::string path =
      std::string (PLC_BINARY_DIR) + "/test_feature_association.plcc";
  std::string error;
  ASSERT_TRUE (acc.save (path, &error)) << error;

  CooccurrenceAccumulator restored_acc;
  ASSERT_TRUE (restored_acc.load (path, &error)) << error;
  FeatureAssociation<pcl::PointXYZRGB> restored;
  std::size_t consumed = 0;
  ASSERT_TRUE (
      restored.map().deserialize (restored_acc.getUserBlob(), 1, &consumed, &error))
      << error;
  EXPECT_EQ (consumed + 1, restored_acc.getUserBlob().size());
  EXPECT_EQ (restored.map().ids(), first_half.map().ids());
  EXPECT_EQ (restored.map().positions(), first_half.map().positions());
  EXPECT_EQ (restored.getNextId(), first_half.getNextId());
  for (int k = 3; k < 6; ++k)
    EXPECT_EQ (restored.associate (cloudOf (frames[k], camera)),
               uninterrupted.associate (cloudOf (frames[k], camera)));
  std::remove (path.c_str());

  // refusals leave the map unchanged
  const auto before = restored.map().ids();
  std::vector<std::uint8_t> bytes;
  restored.map().serialize (bytes);
  for (std::size_t cut : {std::size_t (0), std::size_t (10), bytes.size() - 1})
    EXPECT_FALSE (restored.map().deserialize (
        std::vector<std::uint8_t> (bytes.begin(),
                                   bytes.begin() + static_cast<long> (cut)),
        0,
        nullptr,
        &error));
  bytes[0] = 'X';
  EXPECT_FALSE (restored.map().deserialize (bytes, 0, nullptr, &error));
  EXPECT_EQ (restored.map().ids(), before);
}
