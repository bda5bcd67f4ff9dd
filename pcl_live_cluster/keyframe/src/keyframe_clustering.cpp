// Explicit instantiations of KeyframeClustering for the point types with
// colour that PCL users hand over; other types: define PCL_NO_PRECOMPILE.
#include <pcl_live_cluster/keyframe/impl/keyframe_clustering.hpp>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>

PCL_INSTANTIATE_KeyframeClustering (pcl::PointXYZRGB)
    PCL_INSTANTIATE_KeyframeClustering (pcl::PointXYZRGBA)
        PCL_INSTANTIATE_KeyframeClustering (pcl::PointXYZRGBL)
