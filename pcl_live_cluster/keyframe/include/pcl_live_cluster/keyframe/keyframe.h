/*
 * pcl_live_cluster - the keyframe model (docs/design.md section 3): what one
 * keyframe of a SLAM system or RGB-D front end hands to the pipeline.
 */
#pragma once

#include <pcl/pcl_base.h> // pcl::IndicesConstPtr
#include <pcl/point_cloud.h>
#include <pcl/types.h>

#include <opencv2/core.hpp>

#include <pcl_live_cluster/keyframe/pinhole_intrinsics.h>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief One keyframe: world-frame features, camera pose, persistent ids and
 * the appearance source.
 *
 * - \a cloud holds the features in the world frame, or a whole organized
 *   RGB-D frame with the features selected by \a indices. Its viewpoint
 *   (sensor_origin_, sensor_orientation_; PCD field VIEWPOINT) is the camera
 *   pose, camera-to-world: the camera centre of Eq. 1.
 * - \a ids gives the persistent id of each feature (one per index, or per
 *   point when \a indices is null): the same physical feature keeps its id
 *   across keyframes. Empty: LiveClustering takes the ids from the `label`
 *   field of point types that have one, else associates the features with
 *   the map by 3D proximity (FeatureAssociation).
 * - Appearance: \a image (8-bit BGR) with \a intrinsics, when given, is where
 *   the 15x15 patches are read; otherwise an organized \a cloud's own
 *   colours; otherwise (sparse cloud, no image) each feature's point colour
 *   (see AppearanceSource).
 */
template <typename PointT>
struct Keyframe {
  typename pcl::PointCloud<PointT>::ConstPtr cloud;
  pcl::IndicesConstPtr indices;
  std::vector<std::uint64_t> ids;
  cv::Mat image;
  PinholeIntrinsics intrinsics;
};
/** \brief Checks that a keyframe image can be used with its cloud: 8-bit BGR,
 * valid intrinsics and, when the cloud is organized (an RGB-D frame), the
 * same width and height as the cloud, whose pixels it must be. An empty image
 * means "no image" and passes.
 * \return true when usable; otherwise false and \a problem (optional) says why, with
 * both sizes (an image of the wrong resolution or the wrong file is the usual
 * cause, and its patches would silently describe the wrong pixels). */
template <typename PointT>
bool
checkKeyframeImage (const pcl::PointCloud<PointT>& cloud,
                    const cv::Mat& image,
                    const PinholeIntrinsics& intrinsics,
                    std::string* problem = nullptr)
{
  if (problem)
    problem->clear();
  if (image.empty())
    return true;
  std::ostringstream s;
  if (image.type() != CV_8UC3)
    s << "the image is not 8-bit BGR (" << image.channels()
      << " channel(s), depth code " << image.depth() << ")";
  else if (!intrinsics.valid())
    s << "the image has no valid intrinsics (fx " << intrinsics.fx << ", fy "
      << intrinsics.fy << ")";
  else if (cloud.height > 1 && cloud.isOrganized() &&
           (static_cast<int> (cloud.width) != image.cols ||
            static_cast<int> (cloud.height) != image.rows))
    s << "the image is " << image.cols << "x" << image.rows
      << " but the organized cloud is " << cloud.width << "x" << cloud.height;
  if (problem)
    *problem = s.str();
  return s.str().empty();
}

} // namespace live_cluster
} // namespace pcl
