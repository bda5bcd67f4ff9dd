// The header-only opt-in: with PCL_NO_PRECOMPILE the templates compile for a
// point type the library was not built for.
#define PCL_NO_PRECOMPILE
#include <gtest/gtest.h>

#include <pcl_live_cluster/keyframe/keyframe_clustering.h>
#include <pcl_live_cluster/sequence/live_clustering.h>

TEST (HeaderOnly, KeyframeClusteringOnPointXYZRGBNormal)
{
  pcl::PointCloud<pcl::PointXYZRGBNormal>::Ptr cloud (
      new pcl::PointCloud<pcl::PointXYZRGBNormal>);
  for (int g = 0; g < 2; ++g)
    for (int k = 0; k < 15; ++k) {
      pcl::PointXYZRGBNormal p;
      p.x = (g ? 0.5f : -0.5f) + 0.003f * static_cast<float> (k);
      p.y = 0.0f;
      p.z = 1.5f;
      p.r = g ? 230 : 20;
      p.g = 30;
      p.b = g ? 20 : 230;
      cloud->push_back (p);
    }
  pcl::live_cluster::KeyframeClustering<pcl::PointXYZRGBNormal> kc;
  kc.setInputCloud (cloud);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  ASSERT_EQ (clusters.size(), 2u);
  EXPECT_EQ (clusters[0].indices.size(), 15u);

  // The live pipeline too (ids by association: the type has no label).
  pcl::live_cluster::LiveClustering<pcl::PointXYZRGBNormal> live;
  for (int f = 0; f < 3; ++f) {
    pcl::live_cluster::Keyframe<pcl::PointXYZRGBNormal> kf;
    kf.cloud = cloud;
    ASSERT_TRUE (live.addKeyframe (kf));
  }
  live.flush();
  const auto r = live.clusterLabels();
  EXPECT_EQ (r->labels.size(), 30u);
  std::set<std::uint32_t> ids;
  for (const auto& e : r->labels)
    ids.insert (e.second);
  EXPECT_EQ (ids.size(), 2u);
}
