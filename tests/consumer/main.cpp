// A separate project that uses the installed package: clusters two
// well-separated groups of features and checks it gets two clusters. Built
// against the whole package (CMakeLists.txt here), against the keyframe
// component alone (keyframe/CMakeLists.txt) and with pkg-config.
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>

#include <iostream>

int
main ()
{
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZRGB>);
  for (int i = 0; i < 20; ++i) {
    pcl::PointXYZRGB p;
    const bool second = i >= 10;
    p.x = (second ? 0.5f : -0.5f) + 0.01f * static_cast<float> (i % 10);
    p.y = 0.0f;
    p.z = 1.0f;
    p.r = second ? 250 : 10;
    p.g = 10;
    p.b = second ? 10 : 250;
    cloud->push_back (p);
  }
  pcl::live_cluster::KeyframeClustering<pcl::PointXYZRGB> kc;
  kc.setInputCloud (cloud);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  std::cout << "clusters: " << clusters.size() << std::endl;
  return clusters.size() == 2 ? 0 : 1;
}
