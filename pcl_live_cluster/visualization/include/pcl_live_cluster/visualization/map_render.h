/*
 * pcl_live_cluster - 3D renders of a clustered map (Angeli & Davison, BMVC
 * 2010, Figure 3): features coloured by persistent cluster id, the camera
 * trajectory and one frustum per keyframe, written as PNG through VTK.
 * Rendering needs an X display; see HeadlessDisplay.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief A keyframe camera pose, camera-to-world (camera frame: X right,
 * Y down, Z forward), metres. */
struct KeyframePose {
  int keyframe = 0;
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
};

/** \brief How renderMap draws. */
struct MapRenderOptions {
  int width =
      1280; ///< image width, pixels (both viewports together with show_original)
  int height = 960;           ///< image height, pixels
  double azimuth_deg = 0.0;   ///< turn of the automatic view about the up axis, degrees
  double elevation_deg = 0.0; ///< tilt of the automatic view above it, degrees
  bool show_original =
      false; ///< second viewport on the right with the points' own colours
  double point_size =
      0.0; ///< point size, pixels; 0 = height / 240 (4 at 960 high), clamped to 2..8
  double frustum_depth = 0.0;  ///< frustum depth, metres; 0 = twice the median keyframe
                               ///< step, within 3-8 % of the fitted radius
  bool draw_trajectory = true; ///< polyline through the camera centres and the frustums
  double background[3] = {0.08, 0.08, 0.11}; ///< background colour, RGB in [0, 1]
  bool titles = true; ///< caption in each viewport (cluster / point counts)
  /** The scene around the features (e.g. MapSurroundings::cloud (): the
   * keyframes' points, voxel-downsampled), drawn small and faint under them so
   * a cluster shows as the object it covers; null or empty: the features alone. */
  pcl::PointCloud<pcl::PointXYZRGB>::ConstPtr surroundings;
  /** Share of the surroundings' own colour, the rest the background's grey
   * (default 0.6: the scene recognisable, the clusters still what stands out). */
  double surroundings_colour = 0.6;
  /** An oriented box (principal axes, the central 90 % of the features along
   * each) in the cluster's colour around each cluster of at least
   * outline_min_features features, labelled with its persistent id; none
   * around a cluster whose box spans over half the scene's radius (a wall,
   * a floor). */
  bool outlines = true;
  int outline_min_features = 8; ///< smallest cluster outlined, features
};

/** \brief Renders \a map (label = persistent cluster id, coloured with
 * clusterColour) and \a trajectory to the PNG \a png_path.
 *
 * The view is found automatically: it looks at the robust centre of the map
 * from behind and above the mean keyframe camera (from the -Z side with
 * -Y up when there is no trajectory), at a distance that fits the central
 * 95 % of the points and the cameras; azimuth / elevation then turn it about
 * the map centre. Needs a working X display (HeadlessDisplay::ensure).
 * \return false with \a error set on bad options, no display or a write failure. */
bool
renderMap (const pcl::PointCloud<pcl::PointXYZRGBL>& map,
           const std::vector<KeyframePose>& trajectory,
           const MapRenderOptions& options,
           const std::string& png_path,
           std::string* error = nullptr);

/** \brief Reads `trajectory.csv` (header `keyframe,frame,tx,ty,tz,qw,qx,qy,qz`,
 * or without the frame column in older runs;
 * camera-to-world, metres) as written by pcl_live_cluster_sequence, through
 * the run output's reader (readTrajectoryRows, io/run_output.h); a
 * non-finite pose or a zero quaternion is refused, poses come sorted by
 * keyframe with unit quaternions. */
bool
readTrajectoryCsv (const std::string& path,
                   std::vector<KeyframePose>& poses,
                   std::string* error = nullptr);

/** \brief Reads the camera poses of a run from \a dir: `dir/trajectory.csv`
 * when present, otherwise the VIEWPOINT headers of `dir/ *.pcd` (then of
 * `dir/keyframes/ *.pcd`), in file-name order. Only headers are read.
 * \a dir may also name a trajectory .csv file. */
bool
readTrajectory (const std::string& dir,
                std::vector<KeyframePose>& poses,
                std::string* error = nullptr);

/** \brief Parses "WxH" (positive, at most 16384 each). */
bool
parseImageSize (const std::string& text, int& width, int& height);

} // namespace live_cluster
} // namespace pcl
