/*
 * pcl_live_cluster - reading keyframe PCD files: a sparse feature cloud (or an
 * organized RGB-D cloud) with the camera pose in its VIEWPOINT field.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <pcl_live_cluster/keyframe/pinhole_intrinsics.h>

#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief What loadKeyframePCD found besides the points. */
struct KeyframeFileInfo {
  /** The file has a `label` field (the feature ids of a sparse keyframe). */
  bool has_label = false;
  /** The file has an `rgb` or `rgba` field; without one colours are 0. */
  bool has_colour = false;
  /** Warnings worth printing (e.g. a degenerate viewpoint replaced by identity). */
  std::vector<std::string> warnings;
};

/** \brief Loads a keyframe PCD into PointXYZRGBL, keeping the viewpoint
 * (sensor_origin_ = camera centre, sensor_orientation_ = camera-to-world).
 * Refuses, with a message naming the file and the problem in \a error:
 * a missing or unreadable file, a corrupt or truncated one, a file without
 * x, y, z fields. A non-finite origin or a zero or non-finite orientation
 * quaternion is replaced by the identity pose, with a warning in \a info.
 */
bool
loadKeyframePCD (const std::string& path,
                 pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                 KeyframeFileInfo& info,
                 std::string& error);

/** \brief Parses "fx,fy,cx,cy" (pixels). \return false on anything else. */
bool
parseIntrinsics (const std::string& text, PinholeIntrinsics& intrinsics);

} // namespace live_cluster
} // namespace pcl
