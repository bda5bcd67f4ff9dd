/*
 * pcl_live_cluster - a real labelled RGB-D frame (an mOSD scene) seen from a
 * few nearby camera poses, written as a posed 7-Scenes sequence with its
 * true object ids: real colour and depth, and real holes, for the sequence
 * stages that have only synthetic labelled video otherwise (the masks
 * stage's "true masks on real frames" check, README "Masks from a 2D
 * segmenter").
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <pcl_live_cluster/keyframe/pinhole_intrinsics.h>

#include <cstddef>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief \a count camera poses around a frame's own camera (camera-to-world,
 * the frame's camera = identity): the camera slides along an arc of
 * \a extent metres (x, then a little y) while turning to keep looking at the
 * point \a distance metres ahead, as a hand-held camera browsing a table
 * does; the middle pose is the frame's own. Defaults: 10 poses, 0.08 m,
 * 1.0 m. */
std::vector<Eigen::Isometry3d>
makeFrameViewPath (std::size_t count = 10, double extent = 0.08, double distance = 1.0);

/** \brief What writeOrganizedFrameViews wrote. */
struct FrameViewsInfo {
  PinholeIntrinsics K;        ///< the pinhole fitted to the frame's grid
  std::size_t frames = 0;     ///< frames written
  double mean_coverage = 0.0; ///< share of pixels with depth, mean over the frames
  /** The frame in its camera's coordinates (the sequence's world frame):
   * every point keeps its label; the truth of the features. */
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
};

/** \brief Writes the organized, labelled \a frame (any viewpoint convention
 * resolveOrganizedViewpoint accepts; mOSD labels) as seen from \a views
 * into \a dir, in the 7-Scenes layout of writeSyntheticSequence:
 * frame-NNNNNN.color.png / .depth.png (mm) / .pose.txt (the view) /
 * .label.png (mosdObjectLabel: the table 1, object L / 10) and
 * camera-intrinsics.txt (the fitted pinhole). Each view is the frame's
 * points projected into the moved camera (the nearest wins); a pixel no
 * point reaches, with 5 or more of its 8 neighbours reached (a crack of the
 * re-sampling; two passes), takes its nearest neighbour's colour, depth and label,
 * larger gaps (disocclusions, the sensor's own holes) stay without depth.
 * \return false with \a error when the frame is not organized, no pinhole
 * explains its grid, or a file cannot be written. */
bool
writeOrganizedFrameViews (const pcl::PointCloud<pcl::PointXYZRGBL>& frame,
                          const std::vector<Eigen::Isometry3d>& views,
                          const std::string& dir,
                          FrameViewsInfo* info = nullptr,
                          std::string* error = nullptr);
} // namespace live_cluster
} // namespace pcl
