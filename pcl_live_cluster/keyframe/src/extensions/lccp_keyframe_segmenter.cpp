// Explicit instantiations of LccpKeyframeSegmenter for the point types with
// colour; others: define PCL_NO_PRECOMPILE.
#include <pcl_live_cluster/keyframe/extensions/impl/lccp_keyframe_segmenter.hpp>
#include <pcl_live_cluster/keyframe/extensions/lccp_keyframe_segmenter.h>

PCL_INSTANTIATE_LccpKeyframeSegmenter (pcl::PointXYZRGB)
    PCL_INSTANTIATE_LccpKeyframeSegmenter (pcl::PointXYZRGBA)
        PCL_INSTANTIATE_LccpKeyframeSegmenter (pcl::PointXYZRGBL)
