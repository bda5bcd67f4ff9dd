// Explicit instantiations of LiveClustering; other point types: define
// PCL_NO_PRECOMPILE before including the header.
#include <pcl_live_cluster/keyframe/impl/keyframe_clustering.hpp>
#include <pcl_live_cluster/sequence/impl/feature_association.hpp>
#include <pcl_live_cluster/sequence/impl/live_clustering.hpp>
#include <pcl_live_cluster/sequence/live_clustering.h>

PCL_INSTANTIATE_LiveClustering (pcl::PointXYZRGB)
    PCL_INSTANTIATE_LiveClustering (pcl::PointXYZRGBA)
        PCL_INSTANTIATE_LiveClustering (pcl::PointXYZRGBL)
