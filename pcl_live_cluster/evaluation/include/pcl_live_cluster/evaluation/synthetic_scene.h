/*
 * pcl_live_cluster - a synthetic tabletop scene with ground truth, rendered by
 * ray casting: the data of the quick-start demo (a fresh machine has no real
 * RGB-D data) and of the consistency-across-camera-motions evaluation (Angeli &
 * Davison, BMVC 2010, Figures 3 and 4: the same scene seen along several camera
 * paths, and while the camera approaches the objects).
 *
 * World frame: metres, Z up, the table top is the plane z = 0 centred on the
 * origin, the cameras stand at negative y and look towards +y, the background
 * wall is behind the table at positive y. Camera frame: X right, Y down, Z
 * forward (OpenCV's convention, as PinholeIntrinsics). Depth is the camera-frame
 * Z of the hit point (what an RGB-D sensor reports), not the ray length.
 *
 * Every surface belongs to one object with an integer id: 0 = no surface, 1 =
 * the table, 2..7 = the objects on it, 8 = the background wall, 9 = the floor.
 * Textures are procedural functions of the surface coordinates (hashed value
 * noise, seeded), so a surface point has the same colour from every viewpoint
 * up to the Lambertian shading, and rendering is deterministic.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <opencv2/core.hpp>

#include <pcl_live_cluster/keyframe/pinhole_intrinsics.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Shape of a scene object. All shapes are solids given in a local frame
 * centred on the object, rotated by a yaw about the world Z axis. */
enum class SyntheticShape {
  /** Axis-aligned (in the local frame) box with full extents size. */
  Box,
  /** Cylinder with its axis along Z; size = (2 r, 2 r, height). */
  Cylinder,
  /** Sphere; size = (2 r, 2 r, 2 r). */
  Sphere
};

/** \brief Procedural texture of a scene object, evaluated on surface
 * coordinates in metres. The object patterns have corners on purpose, so that
 * corner detectors (Shi-Tomasi, FAST) find features on every object. */
enum class SyntheticPattern {
  /** Brown wood grain: rings distorted by value noise (the table). */
  Wood,
  /** Plaid: bands in both directions, corners where they cross. */
  Plaid,
  /** Checkerboard. */
  Checks,
  /** Random discs of a second colour, one per cell at a random offset. */
  Blobs,
  /** Lines of small dark rectangles of random widths, like printed text. */
  Text,
  /** Regular dots on a latitude/longitude grid (the sphere). */
  Dots,
  /** Low-contrast brick wall. */
  Brick,
  /** Large floor tiles with grout lines. */
  Tiles
};

/** \brief One solid of the synthetic scene. */
struct SyntheticObject {
  /** Ground-truth id (1 table, 2..7 objects, 8 wall, 9 floor; 0 is never used). */
  int id = 0;
  /** Short name, e.g. "table", "red_box". */
  std::string name;
  /** Solid type; decides how size is read. */
  SyntheticShape shape = SyntheticShape::Box;
  /** Centre of the solid in world coordinates, metres. */
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  /** Full extents along the local X, Y, Z axes, metres (see SyntheticShape). */
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  /** Rotation about the world Z axis, radians. */
  double yaw = 0.0;
  /** Procedural texture of the surface. */
  SyntheticPattern pattern = SyntheticPattern::Checks;
  /** Main colour (albedo), RGB in [0, 1]. */
  Eigen::Vector3d colour = Eigen::Vector3d::Ones();
  /** Second colour of the pattern, RGB in [0, 1]. */
  Eigen::Vector3d colour2 = Eigen::Vector3d::Zero();
  /** Human-readable colour, e.g. "red/white" (written to scene.txt). */
  std::string colour_name;
  /** Size of the pattern's cell, metres (stripe pitch, check side, ...). */
  double pattern_scale = 0.02;
};

/** \brief Output of SyntheticScene::render: one posed RGB-D frame with ground truth. */
struct SyntheticFrame {
  /** CV_8UC3, OpenCV's BGR channel order. */
  cv::Mat bgr;
  /** CV_32F, camera-frame Z in metres; 0 where the ray hits nothing. */
  cv::Mat depth;
  /** CV_32S, object id per pixel; 0 where the ray hits nothing. */
  cv::Mat labels;
  /** Camera-to-world transform the frame was rendered from. */
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
  /** Intrinsics the frame was rendered with. */
  PinholeIntrinsics K;
};

/** \brief Rendering settings. */
struct SyntheticRenderOptions {
  /** Image width, pixels (default 640). */
  int width = 640;
  /** Image height, pixels (default 480). */
  int height = 480;
  /** Fraction of the albedo lit by ambient light, in [0, 1] (default 0.35). */
  double ambient = 0.35;
  /** Direction towards the light, world frame (default from above, front-left). */
  Eigen::Vector3d light_direction = Eigen::Vector3d (-0.35, -0.5, 1.0);
  /** Cast shadow rays (default true): shadows are fixed on the surfaces, so
   * they do not break appearance consistency across viewpoints. */
  bool shadows = true;
};

/** \brief The Kinect-like default intrinsics of the synthetic camera:
 * fx = fy = 525, cx = 319.5, cy = 239.5 (for 640 x 480 images). */
PinholeIntrinsics
syntheticDefaultIntrinsics ();

/** \brief A tabletop scene: a wooden table with six textured objects (boxes,
 * cylinders, a sphere) at different depths, a brick wall behind it and a
 * tiled floor below, rendered by analytic ray casting. */
class SyntheticScene {
public:
  /** \brief Builds the default tabletop scene.
   * \param[in] seed seeds the procedural textures (default 42); the geometry
   * does not depend on it, so ground-truth positions are the same for every seed. */
  explicit SyntheticScene (std::uint32_t seed = 42);

  /** \brief A scene of the given solids (ids must run 1, 2, ... in order:
   * object (id) is objects[id - 1]); \a seed seeds the textures. */
  SyntheticScene (std::vector<SyntheticObject> objects, std::uint32_t seed);

  /** \brief The solids of the scene, in id order (index i holds id i + 1). */
  const std::vector<SyntheticObject>&
  objects () const
  {
    return objects_;
  }

  /** \brief The object with id \a id, or nullptr. */
  const SyntheticObject*
  object (int id) const;

  /** \brief Ids of the objects standing on the table (2..7). */
  std::vector<int>
  tabletopObjectIds () const;

  /** \brief Texture seed the scene was built with. */
  std::uint32_t
  seed () const
  {
    return seed_;
  }

  /** \brief The point the camera paths look at: above the table centre, metres. */
  static Eigen::Vector3d
  lookAtTarget ()
  {
    return Eigen::Vector3d (0.0, 0.05, 0.06);
  }

  /** \brief Casts one ray (world frame; \a direction need not be unit).
   * \param[out] t ray parameter of the nearest hit: hit = origin + t * direction.
   * \param[out] normal outward unit surface normal at the hit (may be null).
   * \return id of the hit object, 0 when nothing is hit for t > 0. */
  int
  castRay (const Eigen::Vector3d& origin,
           const Eigen::Vector3d& direction,
           double& t,
           Eigen::Vector3d* normal = nullptr) const;

  /** \brief Signed distance of a world point to the surface of \a object,
   * metres (negative inside). */
  static double
  signedDistance (const SyntheticObject& object, const Eigen::Vector3d& point);

  /** \brief Ground truth for an arbitrary 3D point (e.g. a triangulated
   * feature): the id of the object whose surface is nearest to \a point, if
   * it is within \a tolerance metres (default 0.01), otherwise 0. */
  int
  objectAt (const Eigen::Vector3d& point, double tolerance = 0.01) const;

  /** \brief Albedo (RGB in [0, 1]) of \a object at surface point \a point
   * (world frame), before shading. */
  Eigen::Vector3d
  albedo (const SyntheticObject& object, const Eigen::Vector3d& point) const;

  /** \brief Renders one frame by casting one ray per pixel centre (pixel (u, v)
   * looks along ((u - cx) / fx, (v - cy) / fy, 1) in the camera frame).
   * Rows are rendered in parallel; the result does not depend on the thread count.
   * \param[in] camera_to_world camera pose (camera frame X right, Y down, Z forward).
   * \param[in] K intrinsics, pixels (see syntheticDefaultIntrinsics ()).
   * \param[out] frame colour, depth (metres) and ids.
   * \param[in] options image size, lighting.
   * \return false (with PCL_ERROR) on invalid intrinsics or image size. */
  bool
  render (const Eigen::Isometry3d& camera_to_world,
          const PinholeIntrinsics& K,
          SyntheticFrame& frame,
          const SyntheticRenderOptions& options = SyntheticRenderOptions()) const;

  /** \brief Writes the scene description: one line per object,
   * "id shape name cx cy cz sx sy sz yaw_deg pattern colour", metres and
   * degrees, after '#' comment lines naming the fields and the frame conventions. */
  bool
  writeDescription (const std::string& path, std::string* error = nullptr) const;

private:
  std::vector<SyntheticObject> objects_;
  // cos and sin of each object's yaw: the ray loop would otherwise spend its time in
  // trigonometry.
  std::vector<Eigen::Vector2d> yaw_cos_sin_;
  std::uint32_t seed_;
};

/** \brief Camera motions over the tabletop, all looking at the table
 * (Angeli & Davison, Figure 3: the same scene along different motions;
 * Figure 4: approaching the objects). */
enum class CameraPath {
  /** Left-to-right sweep (x from -0.55 to 0.55 m) 0.85 m in front of the table centre,
     0.55 m high. */
  Sweep,
  /** Arc orbit of +-55 degrees around the table centre, radius 1.0 m, 0.6 m high. */
  Orbit,
  /** Forward-backward dolly along a 30 degree line of sight (1.25 m -> 0.75 m -> 1.25 m
   * from the target) with a +-0.15 m sideways sway. */
  Dolly,
  /** High, steep (about 65 degrees down) sweep over the table: x from -0.3 to 0.3
     m, 1.0 m high. */
  TopDown,
  /** Straight approach towards the objects along a 28 degree line of sight, from 1.5 m
   * to 0.65 m from the target. */
  Approach
};

/** \brief Every camera path, in enum order. */
std::vector<CameraPath>
allCameraPaths ();

/** \brief Lower-case name of a path: "sweep", "orbit", "dolly", "topdown", "approach".
 */
std::string
cameraPathName (CameraPath path);

/** \brief Parses a name of cameraPathName (). \return false on an unknown name. */
bool
parseCameraPath (const std::string& name, CameraPath& path);

/** \brief Camera-to-world pose at \a eye looking at \a target, with the image
 * up direction as close as possible to \a up (default world +Z).
 * \a up must not be parallel to target - eye. */
Eigen::Isometry3d
lookAt (const Eigen::Vector3d& eye,
        const Eigen::Vector3d& target,
        const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

/** \brief \a frames camera-to-world poses along \a path (default 40), evenly
 * spaced in the path parameter from its start to its end, all looking near
 * SyntheticScene::lookAtTarget (). One frame gives the path's start. */
std::vector<Eigen::Isometry3d>
makeCameraPath (CameraPath path, std::size_t frames = 40);

/** \brief Converts a rendered frame to an organized cloud (width x height) in
 * the WORLD frame: xyz of the hit point (NaN where depth is 0), rgb from the
 * image, label = object id; sensor_origin_ / sensor_orientation_ = the camera
 * pose (camera-to-world), as the keyframe readers expect the viewpoint. */
void
syntheticFrameToCloud (const SyntheticFrame& frame,
                       pcl::PointCloud<pcl::PointXYZRGBL>& cloud);

/** \brief Writes one frame in the Microsoft 7-Scenes layout into \a dir (which
 * must exist): frame-NNNNNN.color.png (8-bit RGB), .depth.png (16-bit mm,
 * 0 = none, rounded, clamped to 65534 because 65535 means invalid),
 * .pose.txt (4x4 camera-to-world, row-major, metres) and the ground truth
 * .label.png (16-bit object id). */
bool
writeSevenScenesFrame (const std::string& dir,
                       std::size_t index,
                       const SyntheticFrame& frame,
                       std::string* error = nullptr);

/** \brief Writes K as the 7-Scenes camera-intrinsics.txt (3x3, one row per line). */
bool
writeSyntheticIntrinsics (const std::string& path,
                          const PinholeIntrinsics& K,
                          std::string* error = nullptr);

/** \brief Renders \a poses and writes them as a 7-Scenes sequence into \a dir
 * (created if missing), with camera-intrinsics.txt and scene.txt.
 * \return false with a message (also PCL_ERROR) when the folder cannot be
 * created or a file cannot be written. */
bool
writeSyntheticSequence (
    const SyntheticScene& scene,
    const std::vector<Eigen::Isometry3d>& poses,
    const PinholeIntrinsics& K,
    const std::string& dir,
    std::string* error = nullptr,
    const SyntheticRenderOptions& options = SyntheticRenderOptions());

struct DepthDegradation;

/** \brief Kinds of the hard tabletops (makeHardTabletop), the validation
 * set of the keyframe stages beside the mOSD scenes. */
enum class HardTabletopKind {
  /** 2-4 stacks of 2-3 boxes, plus free objects: 5-12 objects. */
  Stacked,
  /** Rows of boxes and cylinders standing against each other: 5-10 objects. */
  Touching,
  /** 4-8 objects behind 1-2 thin poles that split them in the image: 5-10. */
  Occluded,
  /** 12-20 small boxes, cylinders and balls, some touching. */
  Cluttered
};

/** \brief Every HardTabletopKind, in enum order. */
std::vector<HardTabletopKind>
allHardTabletopKinds ();

/** \brief "stacked", "touching", "occluded", "cluttered". */
std::string
hardTabletopKindName (HardTabletopKind kind);

/** \brief A hard tabletop of \a kind drawn from \a seed (deterministic, the
 * same on every platform: its own integer random numbers): a 2 x 2 m table
 * (id 1) and the objects (ids 2, 3, ...) with random sizes, textures and
 * colours, and the camera looking down at them from 0.7-1.0 m, 35-55
 * degrees above the table (\a camera_to_world). */
SyntheticScene
makeHardTabletop (HardTabletopKind kind,
                  std::uint32_t seed,
                  Eigen::Isometry3d& camera_to_world);

/** \brief Renders makeHardTabletop (\a kind, \a seed) at 640 x 480 with the
 * default intrinsics, degrades the depth (degradeDepth, frame index \a
 * seed; e.g. noise growing with z^2 and holes at borders) and writes it as an
 * mOSD scene: an organized camera-frame cloud (identity viewpoint), label 1
 * on the table, 10 k on object k (mosdObjectLabel gives k), 0 and NaN where
 * there is no depth. \return false with a message on a rendering failure. */
bool
renderHardTabletop (HardTabletopKind kind,
                    std::uint32_t seed,
                    pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                    const DepthDegradation& degradation,
                    std::string* error = nullptr);
} // namespace live_cluster
} // namespace pcl
