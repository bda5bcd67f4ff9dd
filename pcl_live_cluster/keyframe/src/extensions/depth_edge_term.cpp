// Explicit instantiations of DepthEdgeTerm for the point types with colour
// that KeyframeClustering is instantiated for; others: define PCL_NO_PRECOMPILE.
#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>
#include <pcl_live_cluster/keyframe/extensions/impl/depth_edge_term.hpp>

PCL_INSTANTIATE_DepthEdgeTerm (pcl::PointXYZRGB)
    PCL_INSTANTIATE_DepthEdgeTerm (pcl::PointXYZRGBA)
        PCL_INSTANTIATE_DepthEdgeTerm (pcl::PointXYZRGBL)
