/*
 * pcl_live_cluster - persistent feature identity without ids: association of
 * keyframe features with the map's features by 3D proximity, with the
 * depth-relative tolerance of Angeli & Davison, "Live Feature Clustering in
 * Video Using Appearance and 3D Geometry", BMVC 2010, Eq. 1 (section 2.1).
 */
#pragma once

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/types.h>

#include <Eigen/Core>

#include <pcl_live_cluster/sequence/feature_id.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {

/** \brief What the last association did. */
struct AssociationStats {
  std::size_t matched = 0;  ///< features given the id of an existing map feature
  std::size_t created = 0;  ///< features given a fresh id (new map features)
  std::size_t invalid = 0;  ///< NaN / out-of-range features (INVALID_FEATURE_ID)
  std::size_t repeated = 0; ///< repeated cloud indices (given the id of the first)
  std::size_t conflicts =
      0; ///< features whose nearest candidate was claimed by a closer one
  std::size_t candidates = 0; ///< (feature, map feature) pairs within tolerance
  std::size_t local_map =
      0; ///< map features in the keyframe's grown bounding box (in the kd-tree)
  double tree_build_ms = 0.0; ///< time to select the local map and rebuild the kd-tree
  double total_ms = 0.0;      ///< time of the whole association
};

/** \brief Parameters of FeatureAssociation (the map's matching rule; the
 * paper assumes ids from the SLAM system and has no such step). */
struct FeatureAssociationParameters {
  /** Relative tolerance of a match, dGeom of Eq. 1 (default 0.02,
   * dimensionless: 2 cm at 1 m; negative values act as 0, exact positions). */
  double tolerance = 0.02;
};

/** \brief The map of world-frame feature positions behind FeatureAssociation,
 * independent of the point type (the template only extracts xyz).
 *
 * Each map feature has a persistent id and the running mean of the positions
 * it was observed at. associate () matches one keyframe against the map as it
 * was before the keyframe (features of one keyframe never match each other)
 * and then updates it.
 *
 * Matching rule (depth-relative, paper Eq. 1): keyframe feature x, seen from
 * camera centre c, may match map feature m only if
 *   ||x - m|| <= tolerance * ||x - c||,
 * i.e. the relative 3D distance dGeom of Eq. 1 (with ||x - c|| as the
 * normaliser) is at most \a tolerance. Every (x, m) pair within tolerance is
 * a candidate; candidates are taken greedily by increasing distance (ties:
 * lower keyframe feature position, then lower map index), each keyframe
 * feature taking at most one map feature and each map feature claimed by at
 * most one keyframe feature; a feature whose candidates were all claimed by
 * closer features gets a fresh id. The result is deterministic.
 *
 * Fresh ids are sequential, starting at setFirstId () (default 0), assigned
 * in increasing keyframe feature position.
 *
 * Cost per keyframe: the map features inside the keyframe's bounding box,
 * grown by the largest search radius, are selected by a linear scan, O(M)
 * (only they can be within tolerance of a keyframe feature); a FLANN kd-tree
 * (pcl::KdTreeFLANN, exact search) is rebuilt over these L local features,
 * O(L log L) (rebuilt every time because positions move with their running
 * means and the map grows); the n radius searches cost about O(n log L).
 * The scan and rebuild are reported in stats ().tree_build_ms. The result
 * does not depend on the pre-selection (it only drops features that cannot
 * match).
 */
class AssociationMap {
public:
  AssociationMap() = default;

  /** \brief Associates the keyframe features at world positions \a points
   * (non-finite = invalid, gets INVALID_FEATURE_ID) seen from the camera
   * centre \a camera_centre; updates the map. \return one id per point. */
  std::vector<std::uint64_t>
  associate (const std::vector<Eigen::Vector3d>& points,
             const Eigen::Vector3d& camera_centre);

  /** \brief Relative tolerance of the match (see the class doc): a keyframe
   * feature at distance r from the camera matches a map feature within
   * tolerance * r. Dimensionless; default 0.02 (2 cm at 1 m, 6 cm at 3 m).
   * Negative values are clamped to 0 (exact positions only). */
  void
  setTolerance (double tolerance)
  {
    params_.tolerance = tolerance > 0.0 ? tolerance : 0.0;
  }
  /** \brief See setTolerance (). */
  double
  getTolerance () const
  {
    return params_.tolerance;
  }
  /** \brief Sets every parameter at once (the tolerance clamped as by setTolerance). */
  void
  setParameters (const FeatureAssociationParameters& params)
  {
    setTolerance (params.tolerance);
  }
  const FeatureAssociationParameters&
  getParameters () const
  {
    return params_;
  }

  /** \brief Next fresh id is \a id (default 0). Ids already given are kept;
   * choose \a id above them to keep ids unique. */
  void
  setFirstId (std::uint64_t id)
  {
    next_id_ = id;
  }
  /** \brief The id the next new feature will get. */
  std::uint64_t
  getNextId () const
  {
    return next_id_;
  }

  /** \brief Number of map features. */
  std::size_t
  size () const
  {
    return ids_.size();
  }
  /** \brief Id of each map feature (map index order = creation order). */
  const std::vector<std::uint64_t>&
  ids () const
  {
    return ids_;
  }
  /** \brief Running mean of the observed positions of each map feature. */
  const std::vector<Eigen::Vector3d>&
  positions () const
  {
    return positions_;
  }
  /** \brief Number of keyframes each map feature was observed in. */
  const std::vector<std::uint32_t>&
  observations () const
  {
    return observations_;
  }
  /** \brief Statistics of the last associate (). */
  const AssociationStats&
  stats () const
  {
    return stats_;
  }

  /** \brief Forgets all map features; the next fresh id is kept. */
  void
  clear ();

  /** \brief Appends the map (ids, means, counts, next id; not the tolerance)
   * to \a out, little-endian, so it can go in the user blob of a
   * CooccurrenceAccumulator checkpoint:
   * "PLCFAMAP" (8 bytes), u32 version 1, u64 next id, u64 M,
   * M x { u64 id, u32 observations, 3 x f64 position (IEEE-754 bits) }. */
  void
  serialize (std::vector<std::uint8_t>& out) const;
  /** \brief Restores a map written by serialize () from bytes
   * [offset, offset + size) of \a in; \a consumed (if non-null) receives the
   * bytes read. On failure the map is unchanged and \a error is set. */
  bool
  deserialize (const std::vector<std::uint8_t>& in,
               std::size_t offset,
               std::size_t* consumed,
               std::string* error);

private:
  FeatureAssociationParameters params_;
  std::uint64_t next_id_ = 0;
  std::vector<std::uint64_t> ids_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<std::uint32_t> observations_;
  AssociationStats stats_;
};

/** \brief Gives the features of keyframes whose point type carries no id
 * (pcl::PointXYZRGB, the default) persistent ids, by associating them in 3D
 * with the features of the map built from the previous keyframes.
 *
 * The features are the points of the cloud selected by the indices
 * (setIndices / the feature_indices argument; all points if none), in world
 * coordinates; the camera centre c is the cloud's sensor_origin_ (PCD
 * VIEWPOINT). A feature x takes the id of map feature m only if
 * ||x - m|| <= tolerance * ||x - c|| (paper Eq. 1, relative distance; default
 * tolerance 0.02), one-to-one, greedily by increasing distance (see
 * AssociationMap). Unmatched features get fresh sequential ids; the matched
 * map features move to the running mean of their observations.
 *
 * Features with a non-finite coordinate, or indices outside the cloud, get
 * INVALID_FEATURE_ID (std::uint64_t max), which CooccurrenceAccumulator
 * ignores; a cloud index listed twice gets the id of its first listing.
 *
 * \code
 * pcl::live_cluster::FeatureAssociation<pcl::PointXYZRGB> association;
 * association.setTolerance (0.02);
 * std::vector<std::uint64_t> ids = association.associate (*keyframe, feature_indices);
 * accumulator.addKeyframe (ids, labels);
 * \endcode
 */
template <typename PointT = pcl::PointXYZRGB>
class FeatureAssociation : public pcl::PCLBase<PointT> {
public:
  using PointCloud = pcl::PointCloud<PointT>;
  using PointCloudConstPtr = typename PointCloud::ConstPtr;

  FeatureAssociation() = default;

  /** \brief Associates the features \a feature_indices of \a keyframe_cloud
   * with the map and updates it. \return one id per entry of
   * \a feature_indices (INVALID_FEATURE_ID for invalid features). */
  std::vector<std::uint64_t>
  associate (const PointCloud& keyframe_cloud, const pcl::Indices& feature_indices);

  /** \brief Same, all points of \a keyframe_cloud being features. */
  std::vector<std::uint64_t>
  associate (const PointCloud& keyframe_cloud);

  /** \brief PCLBase style: associates the input cloud's indices (setInputCloud,
   * setIndices). \return false (ids cleared) without an input cloud. */
  bool
  associate (std::vector<std::uint64_t>& ids);

  /** \brief Sets every parameter at once (forwarded to the map). */
  void
  setParameters (const FeatureAssociationParameters& params)
  {
    map_.setParameters (params);
  }
  const FeatureAssociationParameters&
  getParameters () const
  {
    return map_.getParameters();
  }
  /** \brief Relative tolerance (default 0.02, dimensionless; see AssociationMap). */
  void
  setTolerance (double tolerance)
  {
    map_.setTolerance (tolerance);
  }
  /** \brief See setTolerance (). */
  double
  getTolerance () const
  {
    return map_.getTolerance();
  }
  /** \brief First fresh id (default 0). */
  void
  setFirstId (std::uint64_t id)
  {
    map_.setFirstId (id);
  }
  /** \brief The id the next new feature will get. */
  std::uint64_t
  getNextId () const
  {
    return map_.getNextId();
  }

  /** \brief The map of features (ids, mean positions, observation counts). */
  const AssociationMap&
  map () const
  {
    return map_;
  }
  /** \brief Mutable map, e.g. to deserialize () it from a checkpoint. */
  AssociationMap&
  map ()
  {
    return map_;
  }
  /** \brief Statistics of the last association. */
  const AssociationStats&
  stats () const
  {
    return stats_;
  }

protected:
  using pcl::PCLBase<PointT>::input_;
  using pcl::PCLBase<PointT>::indices_;
  using pcl::PCLBase<PointT>::initCompute;
  using pcl::PCLBase<PointT>::deinitCompute;

  AssociationMap map_;
  AssociationStats stats_;
};
} // namespace live_cluster
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_live_cluster/sequence/impl/feature_association.hpp>
#endif
