/*
 * pcl_live_cluster - the clouds PCL users have, prepared for the keyframe
 * stage: the viewpoint convention of an organized frame checked against its
 * own image grid, colourless frames shaded by their surface normals, big
 * unorganized clouds subsampled to a feature budget, and the clusters of the
 * features spread to every point of the cloud.
 */
#pragma once

#include <pcl/common/point_tests.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/filters/uniform_sampling.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/PointIndices.h>

#include <Eigen/Geometry>

#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>
#include <pcl_live_cluster/keyframe/extensions/large_planes.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief The camera orientations resolveOrganizedViewpoint tries. */
enum class ViewpointConvention {
  AsWritten, ///< the file's own VIEWPOINT
  Identity, ///< camera frame: x right, y down, z forward (OpenNI / Kinect clouds, mOSD)
  TurnX180, ///< 180 degrees about x: y up, -z forward (points at negative z,
            ///< OpenGL-like)
  TurnY180, ///< 180 degrees about y: -z forward with x mirrored
  TurnZ180  ///< 180 degrees about z: the image upside down
};

inline const char*
viewpointConventionName (ViewpointConvention c)
{
  switch (c) {
  case ViewpointConvention::Identity:
    return "identity (z forward, y down)";
  case ViewpointConvention::TurnX180:
    return "a 180 deg turn about x (-z forward, y up)";
  case ViewpointConvention::TurnY180:
    return "a 180 deg turn about y (-z forward, x mirrored)";
  case ViewpointConvention::TurnZ180:
    return "a 180 deg turn about z";
  default:
    return "the VIEWPOINT as written";
  }
}

/** \brief How well a camera pose explains an organized cloud's grid. */
struct ViewpointFit {
  std::size_t samples = 0; ///< finite points tested
  double in_front = 0.0;   ///< fraction of them in front of the camera
  double on_grid = 0.0;    ///< fraction that reproject within 1 pixel of their own cell
                           ///< (fitted pinhole)
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0; ///< the fitted pinhole
};

/** \brief Projects the finite points of the organized \a cloud (every
 * few pixels, about 20000 of them) with the camera pose (\a origin,
 * \a orientation: camera-to-world), fits u = fx x / z + cx and
 * v = fy y / z + cy by least squares to the points in front, and counts the
 * points that lie in front and land within a pixel of their own cell. A
 * pose that fits has fx, fy > 0, (nearly) all points in front and on their
 * cells. */
template <typename PointT>
ViewpointFit
fitOrganizedViewpoint (const pcl::PointCloud<PointT>& cloud,
                       const Eigen::Vector4f& origin,
                       const Eigen::Quaternionf& orientation)
{
  ViewpointFit fit;
  if (cloud.height <= 1 || cloud.width * cloud.height != cloud.size())
    return fit;
  const int width = static_cast<int> (cloud.width),
            height = static_cast<int> (cloud.height);
  const Eigen::Matrix3f world_to_camera =
      orientation.normalized().toRotationMatrix().transpose();
  const Eigen::Vector3f centre = origin.head<3>();
  const int stride = std::max (
      1, static_cast<int> (std::sqrt (static_cast<double> (cloud.size()) / 20000.0)));
  struct Sample {
    double a, b, u, v;
  };
  std::vector<Sample> front;
  std::size_t behind = 0;
  for (int v = 0; v < height; v += stride)
    for (int u = 0; u < width; u += stride) {
      const PointT& p = cloud[static_cast<std::size_t> (v) * width + u];
      if (!pcl::isXYZFinite (p))
        continue;
      const Eigen::Vector3f q = world_to_camera * (p.getVector3fMap() - centre);
      if (!(q.z() > 0.0f)) {
        ++behind;
        continue;
      }
      front.push_back ({q.x() / static_cast<double> (q.z()),
                        q.y() / static_cast<double> (q.z()),
                        static_cast<double> (u),
                        static_cast<double> (v)});
    }
  fit.samples = front.size() + behind;
  if (fit.samples == 0)
    return fit;
  fit.in_front = static_cast<double> (front.size()) / static_cast<double> (fit.samples);
  if (front.size() < 10)
    return fit;
  // Two independent 1D regressions: u on x/z and v on y/z.
  const auto regress = [&front] (bool along_u, double& slope, double& intercept) {
    double sa = 0, sb = 0, saa = 0, sab = 0;
    for (const auto& s : front) {
      const double a = along_u ? s.a : s.b, b = along_u ? s.u : s.v;
      sa += a;
      sb += b;
      saa += a * a;
      sab += a * b;
    }
    const double n = static_cast<double> (front.size()), var = saa - sa * sa / n;
    if (!(var > 0.0)) {
      slope = 0.0;
      intercept = 0.0;
      return;
    }
    slope = (sab - sa * sb / n) / var;
    intercept = (sb - slope * sa) / n;
  };
  regress (true, fit.fx, fit.cx);
  regress (false, fit.fy, fit.cy);
  if (!(fit.fx > 0.0) || !(fit.fy > 0.0))
    return fit;
  std::size_t on = 0;
  for (const auto& s : front)
    on += std::abs (fit.fx * s.a + fit.cx - s.u) <= 1.0 &&
          std::abs (fit.fy * s.b + fit.cy - s.v) <= 1.0;
  fit.on_grid = static_cast<double> (on) / static_cast<double> (fit.samples);
  return fit;
}

/** \brief What resolveOrganizedViewpoint found. */
struct ViewpointResolution {
  /** The cloud is organized and some convention explains its grid. */
  bool found = false;
  /** The convention chosen differs from the VIEWPOINT as written. */
  bool changed = false;
  ViewpointConvention convention = ViewpointConvention::AsWritten;
  ViewpointFit written; ///< the VIEWPOINT as written
  ViewpointFit used;    ///< the pose chosen
  Eigen::Vector4f origin = Eigen::Vector4f (0, 0, 0, 1);
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  /** One line for the user when the VIEWPOINT was replaced, or when none
   * explains the grid ("" otherwise). */
  std::string message;
};

/** \brief Checks the viewpoint of an organized cloud against its image grid:
 * under the camera pose the points must lie in front of the camera and
 * reproject onto their own grid cells (a pinhole fitted to them). The
 * VIEWPOINT as written is kept when it fits (at least 95 % in front, 80 %
 * on their cells); otherwise identity, a 180 degree turn about x (PCL's
 * viewer convention for OpenNI-era frames, and clouds at negative z), about
 * y and about z are tried, with the written origin and then the origin, and
 * the best is used. An unorganized cloud: found = false, no message. */
template <typename PointT>
ViewpointResolution
resolveOrganizedViewpoint (const pcl::PointCloud<PointT>& cloud)
{
  ViewpointResolution r;
  r.origin = cloud.sensor_origin_;
  r.orientation = cloud.sensor_orientation_;
  if (cloud.height <= 1 || cloud.width * cloud.height != cloud.size())
    return r;
  const auto fits = [] (const ViewpointFit& f) {
    return f.samples > 0 && f.in_front >= 0.95 && f.on_grid >= 0.8;
  };
  r.written =
      fitOrganizedViewpoint (cloud, cloud.sensor_origin_, cloud.sensor_orientation_);
  r.used = r.written;
  if (fits (r.written)) {
    r.found = true;
    return r;
  }
  const std::pair<ViewpointConvention, Eigen::Quaternionf> candidates[] = {
      {ViewpointConvention::Identity, Eigen::Quaternionf (1, 0, 0, 0)},
      {ViewpointConvention::TurnX180, Eigen::Quaternionf (0, 1, 0, 0)},
      {ViewpointConvention::TurnY180, Eigen::Quaternionf (0, 0, 1, 0)},
      {ViewpointConvention::TurnZ180, Eigen::Quaternionf (0, 0, 0, 1)}};
  const Eigen::Vector4f origins[] = {Eigen::Vector4f (cloud.sensor_origin_.x(),
                                                      cloud.sensor_origin_.y(),
                                                      cloud.sensor_origin_.z(),
                                                      1.0f),
                                     Eigen::Vector4f (0, 0, 0, 1)};
  double best = -1.0;
  for (const auto& o : origins)
    for (const auto& [convention, q] : candidates) {
      const ViewpointFit f = fitOrganizedViewpoint (cloud, o, q);
      const double score = f.in_front + f.on_grid;
      if (fits (f) && score > best + 1e-9) {
        best = score;
        r.found = true;
        r.changed = true;
        r.convention = convention;
        r.used = f;
        r.origin = o;
        r.orientation = q;
      }
    }
  char line[512];
  const Eigen::Quaternionf& w = cloud.sensor_orientation_;
  const Eigen::Vector4f& t = cloud.sensor_origin_;
  if (r.found)
    std::snprintf (line,
                   sizeof (line),
                   "VIEWPOINT %g %g %g %g %g %g %g puts %.0f %% of the points behind "
                   "the camera and %.0f %% on their "
                   "own grid cells; using %s, camera at (%g, %g, %g): %.0f %% in "
                   "front, %.0f %% on their cells",
                   t.x(),
                   t.y(),
                   t.z(),
                   w.w(),
                   w.x(),
                   w.y(),
                   w.z(),
                   100.0 * (1.0 - r.written.in_front),
                   100.0 * r.written.on_grid,
                   viewpointConventionName (r.convention),
                   r.origin.x(),
                   r.origin.y(),
                   r.origin.z(),
                   100.0 * r.used.in_front,
                   100.0 * r.used.on_grid);
  else
    std::snprintf (line,
                   sizeof (line),
                   "no camera convention (VIEWPOINT as written, identity, 180 deg "
                   "about x, y or z) puts the points "
                   "in front of the camera on their own grid cells (as written: %.0f "
                   "%% in front, %.0f %% on their "
                   "cells); keeping the VIEWPOINT: the image grid is not a pinhole "
                   "image of this camera",
                   100.0 * r.written.in_front,
                   100.0 * r.written.on_grid);
  r.message = line;
  return r;
}

/** \brief \a cloud in the camera frame of its viewpoint (points R^T (p - t),
 * identity viewpoint); rotations by 180 degrees about an axis and a zero
 * origin are exact. */
template <typename PointT>
void
toCameraFrame (const pcl::PointCloud<PointT>& cloud, pcl::PointCloud<PointT>& out)
{
  const Eigen::Matrix3f world_to_camera =
      cloud.sensor_orientation_.normalized().toRotationMatrix().transpose();
  const Eigen::Vector3f centre = cloud.sensor_origin_.template head<3>();
  pcl::PointCloud<PointT> result = cloud;
  for (auto& p : result)
    if (pcl::isXYZFinite (p))
      p.getVector3fMap() = world_to_camera * (p.getVector3fMap() - centre);
  result.sensor_origin_ = Eigen::Vector4f (0, 0, 0, 1);
  result.sensor_orientation_ = Eigen::Quaternionf::Identity();
  out.swap (result);
}

/** \brief True when no finite point of \a cloud has a colour other than black. */
template <typename PointT>
bool
hasNoColour (const pcl::PointCloud<PointT>& cloud)
{
  for (const auto& p : cloud)
    if (pcl::isXYZFinite (p) && (p.r != 0 || p.g != 0 || p.b != 0))
      return false;
  return true;
}

/** \brief Gives every point of the organized \a cloud (camera frame) the
 * colour of its surface normal, (n + 1) / 2 per channel, normals facing the
 * camera (PCL's IntegralImageNormalEstimation, average 3D gradient, depth
 * change factor 0.02, smoothing 10 px); points without a normal are black.
 * Corners of the shading are where faces meet, and the histograms of its
 * patches compare surface orientations: a colourless frame then has
 * features and an appearance cue from its geometry. \return the number of
 * points with a normal. */
template <typename PointT>
std::size_t
shadeByNormals (pcl::PointCloud<PointT>& cloud)
{
  if (cloud.height <= 1 || cloud.width * cloud.height != cloud.size())
    return 0;
  typename pcl::PointCloud<PointT>::Ptr input (new pcl::PointCloud<PointT> (cloud));
  pcl::PointCloud<pcl::Normal> normals;
  pcl::IntegralImageNormalEstimation<PointT, pcl::Normal> ne;
  ne.setNormalEstimationMethod (ne.AVERAGE_3D_GRADIENT);
  ne.setMaxDepthChangeFactor (0.02f);
  ne.setNormalSmoothingSize (10.0f);
  ne.setViewPoint (0.0f, 0.0f, 0.0f);
  ne.setInputCloud (input);
  ne.compute (normals);
  std::size_t with = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    auto& p = cloud[i];
    const auto& n = normals[i];
    p.r = p.g = p.b = 0;
    if (!pcl::isXYZFinite (p) || !pcl::isNormalFinite (n))
      continue;
    Eigen::Vector3f v (n.normal_x, n.normal_y, n.normal_z);
    if (v.dot (p.getVector3fMap()) > 0.0f) // facing the camera at the origin
      v = -v;
    const auto channel = [] (float c) {
      return static_cast<std::uint8_t> (
          std::lround (std::min (255.0f, std::max (0.0f, 127.5f * (c + 1.0f)))));
    };
    p.r = channel (v.x());
    p.g = channel (v.y());
    p.b = channel (v.z());
    ++with;
  }
  return with;
}

/** \brief Up to \a max_points finite points of an unorganized \a cloud,
 * evenly over its extent: pcl::UniformSampling (the point nearest each
 * voxel's centre) with the smallest voxel (to 2 %, by bisection) that keeps
 * at most \a max_points. \a leaf_out: the voxel side used. All finite points
 * when there are no more than \a max_points. */
template <typename PointT>
pcl::Indices
uniformSubsample (const pcl::PointCloud<PointT>& cloud,
                  std::size_t max_points,
                  float* leaf_out = nullptr)
{
  pcl::Indices finite;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant (std::numeric_limits<float>::max()),
                  hi = -lo;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (pcl::isXYZFinite (cloud[i])) {
      finite.push_back (static_cast<pcl::index_t> (i));
      lo = lo.cwiseMin (cloud[i].getVector3fMap());
      hi = hi.cwiseMax (cloud[i].getVector3fMap());
    }
  if (leaf_out)
    *leaf_out = 0.0f;
  if (finite.size() <= max_points || max_points == 0)
    return max_points == 0 ? pcl::Indices() : finite;
  typename pcl::PointCloud<PointT>::Ptr input (new pcl::PointCloud<PointT>);
  pcl::copyPointCloud (cloud, finite, *input);
  input->is_dense = true;
  const auto sample = [&input] (float leaf, pcl::Indices& kept) {
    pcl::UniformSampling<PointT> us (true);
    us.setInputCloud (input);
    us.setRadiusSearch (leaf);
    pcl::PointCloud<PointT> out;
    us.filter (out);
    std::vector<char> removed (input->size(), 0);
    for (const auto i : *us.getRemovedIndices())
      removed[static_cast<std::size_t> (i)] = 1;
    kept.clear();
    for (std::size_t i = 0; i < input->size(); ++i)
      if (!removed[i])
        kept.push_back (static_cast<pcl::index_t> (i));
  };
  // Bisection on a log scale between a voxel that keeps too many and one that keeps few
  // enough.
  const float extent = std::max (1e-6f, (hi - lo).maxCoeff());
  float small = extent * 1e-4f, large = extent * 1.01f;
  pcl::Indices kept, best;
  sample (large, best);
  for (int it = 0; it < 40 && large / small > 1.02f; ++it) {
    const float mid = std::sqrt (small * large);
    sample (mid, kept);
    if (kept.size() <= max_points) {
      large = mid;
      best.swap (kept);
    }
    else
      small = mid;
  }
  if (leaf_out)
    *leaf_out = large;
  pcl::Indices out;
  out.reserve (best.size());
  for (const auto i : best)
    out.push_back (finite[static_cast<std::size_t> (i)]);
  std::sort (out.begin(), out.end());
  return out;
}

/** \brief How labelEveryPoint labelled the points. */
struct PointLabelling {
  std::size_t valid = 0; ///< finite points
  std::size_t by_region =
      0; ///< organized: from a feature of their region (see labelEveryPoint)
  std::size_t by_nearest =
      0; ///< regions without a feature (or an unorganized cloud): nearest feature in 3D
  std::size_t surfaces = 0; ///< organized: smooth surfaces the grid was cut into
  std::size_t own_segments =
      0; ///< large featureless surfaces and planes labelled as segments of their own
  std::size_t planes =
      0;              ///< large planes (findLargePlanes) labelled as one segment each
  int next_label = 0; ///< 1 + the largest label given (clusters, then own segments)
};

/** \brief The cluster of every finite point of \a cloud from the clusters of
 * its features (\a clusters hold cloud indices; cluster c gets label c).
 *
 * Organized clouds, a coarse grid (every \a step-th pixel of every
 * \a step-th row) first:
 *  1. a coarse pixel takes the cluster of the nearest of its \a candidates
 *     nearest features (in the image) that lies on its surface: neither
 *     their image segment nor its extension 8 px past the feature crosses a
 *     depth edge or concave fold (DepthEdgeTerm::separates with \a edges,
 *     the test dense mode cuts pairs with; the extension keeps features
 *     sitting on a fold, e.g. the bottom edge of a box, from labelling
 *     the table);
 *  2. in rounds, coarse pixels still without a cluster take that of the
 *     nearest labelled coarse pixel 5-12 steps away on their surface (same
 *     test), so labels spread over featureless parts of a surface;
 *  3. what is left and connected without an edge, if at least 1 % of the
 *     coarse pixels (a bare table or wall), becomes a segment of its own
 *     (labels from clusters.size () on, PointLabelling::own_segments).
 * Every other point grows from those pixels and the features over the grid
 * (4-neighbour steps, nearest first) across no depth jump (neighbours whose
 * distances to the camera centre differ by more than \a depth_jump_ratio of
 * the smaller). Points that none reaches, and every point of an unorganized
 * cloud, take the cluster of the nearest feature in 3D.
 * \return a label per point, -1 for non-finite points (and for all points
 * when there is no feature). */
template <typename PointT>
std::vector<int>
labelEveryPoint (const pcl::PointCloud<PointT>& cloud,
                 const std::vector<pcl::PointIndices>& clusters,
                 PointLabelling* stats = nullptr,
                 DepthEdgeTerm<PointT> edges = DepthEdgeTerm<PointT>(),
                 bool use_planes = true,
                 int step = 4,
                 int candidates = 8,
                 float depth_jump_ratio = 0.04f)
{
  std::vector<int> label (cloud.size(), -1);
  PointLabelling s;
  typename pcl::PointCloud<PointT>::Ptr feature_cloud (new pcl::PointCloud<PointT>);
  std::vector<int> feature_label;
  pcl::Indices feature_index;
  const bool organized = cloud.height > 1 && cloud.width * cloud.height == cloud.size();
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto idx : clusters[c].indices) {
      if (idx < 0 || static_cast<std::size_t> (idx) >= cloud.size() ||
          !pcl::isXYZFinite (cloud[idx]))
        continue;
      feature_cloud->push_back (cloud[idx]);
      feature_label.push_back (static_cast<int> (c));
      feature_index.push_back (idx);
    }
  for (const auto& p : cloud)
    s.valid += pcl::isXYZFinite (p) ? 1u : 0u;
  if (feature_cloud->empty()) {
    if (stats)
      *stats = s;
    return label;
  }
  if (organized) {
    const int width = static_cast<int> (cloud.width),
              height = static_cast<int> (cloud.height);
    std::deque<std::size_t> queue;
    if (use_planes) {
      // A large plane (table, floor, wall) is one segment: the cluster that
      // has most of its features on it if at least half of that cluster's
      // features are on it, else a segment of its own (dense mode often puts
      // the few features of a bare table in an object's cluster).
      std::vector<std::size_t> cluster_size (clusters.size(), 0);
      for (const int l : feature_label)
        ++cluster_size[static_cast<std::size_t> (l)];
      std::vector<char> on_plane (cloud.size(), 0);
      for (const auto& plane : findLargePlanes (cloud)) {
        for (const auto i : plane)
          on_plane[i] = 1;
        std::vector<std::size_t> votes (clusters.size(), 0);
        for (std::size_t f = 0; f < feature_index.size(); ++f)
          if (on_plane[static_cast<std::size_t> (feature_index[f])])
            ++votes[static_cast<std::size_t> (feature_label[f])];
        const auto c = static_cast<std::size_t> (
            std::max_element (votes.begin(), votes.end()) - votes.begin());
        int chosen;
        if (votes[c] > 0 && 2 * votes[c] >= cluster_size[c])
          chosen = static_cast<int> (c);
        else
          chosen = static_cast<int> (clusters.size() + s.own_segments++);
        for (const auto i : plane) {
          label[i] = chosen;
          on_plane[i] = 0;
          queue.push_back (i);
        }
        ++s.planes;
      }
    }
    for (std::size_t f = 0; f < feature_index.size(); ++f) {
      const auto i = static_cast<std::size_t> (feature_index[f]);
      if (label[i] < 0) {
        label[i] = feature_label[f];
        queue.push_back (i);
      }
    }
    // Point i and source j (a feature or a labelled pixel) are on one surface
    // when neither the segment i-j nor its extension 8 pixels past j crosses
    // an edge: a source on a fold (GFTT features sit on the bottom edges of
    // boxes) is then on neither side.
    const auto same_surface = [&] (std::size_t i, std::size_t j) {
      if (edges.separates (
              cloud, static_cast<pcl::index_t> (j), static_cast<pcl::index_t> (i)))
        return false;
      const double du = static_cast<double> (j % width) -
                        static_cast<double> (i % width),
                   dv = static_cast<double> (j / width) -
                        static_cast<double> (i / width);
      const double len = std::sqrt (du * du + dv * dv);
      if (len < 1.0)
        return true;
      const long x = std::lround (static_cast<double> (j % width) + 8.0 * du / len),
                 y = std::lround (static_cast<double> (j / width) + 8.0 * dv / len);
      if (x < 0 || y < 0 || x >= width || y >= height)
        return false;
      const std::size_t e =
          static_cast<std::size_t> (y) * width + static_cast<std::size_t> (x);
      return pcl::isXYZFinite (cloud[e]) &&
             !edges.separates (
                 cloud, static_cast<pcl::index_t> (e), static_cast<pcl::index_t> (i));
    };
    // The pixels of a coarse grid: the nearest feature of their region.
    step = std::max (1, step);
    std::vector<std::pair<long, std::size_t>> nearest;
    for (int v = step / 2; v < height; v += step)
      for (int u = step / 2; u < width; u += step) {
        const std::size_t i = static_cast<std::size_t> (v) * width + u;
        if (label[i] >= 0 || !pcl::isXYZFinite (cloud[i]))
          continue;
        nearest.clear();
        for (std::size_t f = 0; f < feature_index.size(); ++f) {
          const long du = static_cast<long> (feature_index[f] % width) - u,
                     dv = static_cast<long> (feature_index[f] / width) - v;
          nearest.emplace_back (du * du + dv * dv, f);
        }
        const std::size_t k = std::min<std::size_t> (
            static_cast<std::size_t> (std::max (1, candidates)), nearest.size());
        std::partial_sort (
            nearest.begin(), nearest.begin() + static_cast<long> (k), nearest.end());
        for (std::size_t c = 0; c < k; ++c)
          if (same_surface (
                  i, static_cast<std::size_t> (feature_index[nearest[c].second]))) {
            label[i] = feature_label[nearest[c].second];
            queue.push_back (i);
            break;
          }
      }
    const Eigen::Vector3f centre = cloud.sensor_origin_.template head<3>();
    std::vector<float> range (cloud.size(), -1.0f);
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (pcl::isXYZFinite (cloud[i]))
        range[i] = (cloud[i].getVector3fMap() - centre).norm();
    const std::size_t w = cloud.width, h = cloud.height;
    const auto jump = [&range, depth_jump_ratio] (std::size_t i, std::size_t j) {
      return std::abs (range[j] - range[i]) >
             depth_jump_ratio * std::min (range[j], range[i]);
    };
    // Coarse pixels without a feature of their region among the nearest:
    // in rounds, the nearest labelled coarse pixels 5 to 12 steps away (a
    // segment long enough to see a fold) whose segment to them crosses no
    // edge give their cluster, so that labels spread over featureless
    // surfaces (a table, a wall) from where they are known, not over folds.
    {
      const int cw = (width - step / 2 + step - 1) / step,
                ch = (height - step / 2 + step - 1) / step;
      std::vector<std::pair<int, int>> ring;
      for (int dv = -12; dv <= 12; ++dv)
        for (int du = -12; du <= 12; ++du) {
          const int d2 = du * du + dv * dv;
          if (d2 >= 25 && d2 <= 144)
            ring.emplace_back (du, dv);
        }
      std::stable_sort (
          ring.begin(),
          ring.end(),
          [] (const std::pair<int, int>& a, const std::pair<int, int>& b) {
            return a.first * a.first + a.second * a.second <
                   b.first * b.first + b.second * b.second;
          });
      const auto at = [&] (int cu, int cv) {
        return static_cast<std::size_t> (cv * step + step / 2) * width +
               static_cast<std::size_t> (cu * step + step / 2);
      };
      std::vector<std::pair<std::size_t, int>> found;
      for (int round = 0; round < 40; ++round) {
        found.clear();
        for (int cv = 0; cv < ch; ++cv)
          for (int cu = 0; cu < cw; ++cu) {
            const std::size_t i = at (cu, cv);
            if (label[i] >= 0 || !pcl::isXYZFinite (cloud[i]))
              continue;
            int tested = 0;
            for (const auto& [du, dv] : ring) {
              const int x = cu + du, y = cv + dv;
              if (x < 0 || y < 0 || x >= cw || y >= ch)
                continue;
              const std::size_t j = at (x, y);
              if (label[j] < 0)
                continue;
              if (same_surface (i, j)) {
                found.emplace_back (i, label[j]);
                break;
              }
              if (++tested >= candidates)
                break;
            }
          }
        if (found.empty())
          break;
        for (const auto& [i, l] : found) {
          label[i] = l;
          queue.push_back (i);
        }
      }
      // What is left: surfaces no feature reaches (a bare table or wall).
      // Coarse pixels joined where their segment crosses no edge; components
      // of at least 1 % of the coarse pixels become segments of their own.
      std::vector<int> component (static_cast<std::size_t> (cw) * ch, -1);
      std::vector<std::pair<int, int>> stack, members;
      std::size_t coarse_valid = 0;
      for (int cv = 0; cv < ch; ++cv)
        for (int cu = 0; cu < cw; ++cu)
          coarse_valid += pcl::isXYZFinite (cloud[at (cu, cv)]) ? 1u : 0u;
      const std::size_t min_own = std::max<std::size_t> (4, coarse_valid / 100);
      int components = 0;
      for (int cv = 0; cv < ch; ++cv)
        for (int cu = 0; cu < cw; ++cu) {
          const std::size_t c0 = static_cast<std::size_t> (cv) * cw + cu;
          if (component[c0] >= 0 || label[at (cu, cv)] >= 0 ||
              !pcl::isXYZFinite (cloud[at (cu, cv)]))
            continue;
          members.clear();
          stack.assign (1, {cu, cv});
          component[c0] = components;
          while (!stack.empty()) {
            const auto [x, y] = stack.back();
            stack.pop_back();
            members.emplace_back (x, y);
            const int nx[4] = {x + 1, x - 1, x, x}, ny[4] = {y, y, y + 1, y - 1};
            for (int k = 0; k < 4; ++k) {
              if (nx[k] < 0 || ny[k] < 0 || nx[k] >= cw || ny[k] >= ch)
                continue;
              const std::size_t c = static_cast<std::size_t> (ny[k]) * cw + nx[k];
              const std::size_t a = at (x, y), b = at (nx[k], ny[k]);
              if (component[c] >= 0 || label[b] >= 0 || !pcl::isXYZFinite (cloud[b]) ||
                  edges.separates (cloud,
                                   static_cast<pcl::index_t> (a),
                                   static_cast<pcl::index_t> (b)) ||
                  jump (a, b))
                continue;
              component[c] = components;
              stack.emplace_back (nx[k], ny[k]);
            }
          }
          ++components;
          if (members.size() < min_own)
            continue;
          const int own = static_cast<int> (clusters.size() + s.own_segments);
          ++s.own_segments;
          for (const auto& [x, y] : members) {
            label[at (x, y)] = own;
            queue.push_back (at (x, y));
          }
        }
    }
    while (!queue.empty()) {
      const std::size_t i = queue.front();
      queue.pop_front();
      const std::size_t u = i % w, v = i / w;
      const std::size_t next[4] = {u > 0 ? i - 1 : i,
                                   u + 1 < w ? i + 1 : i,
                                   v > 0 ? i - w : i,
                                   v + 1 < h ? i + w : i};
      for (const std::size_t j : next) {
        if (j == i || label[j] >= 0 || range[j] < 0.0f)
          continue;
        if (jump (i, j))
          continue;
        label[j] = label[i];
        queue.push_back (j);
      }
    }
    for (std::size_t i = 0; i < cloud.size(); ++i)
      s.by_region += label[i] >= 0 ? 1u : 0u;
  }
  pcl::KdTreeFLANN<PointT> tree;
  tree.setInputCloud (feature_cloud);
  pcl::Indices k (1);
  std::vector<float> d (1);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (label[i] < 0 && pcl::isXYZFinite (cloud[i]) &&
        tree.nearestKSearch (cloud[i], 1, k, d) == 1) {
      label[i] = feature_label[static_cast<std::size_t> (k[0])];
      ++s.by_nearest;
    }
  s.next_label = static_cast<int> (clusters.size() + s.own_segments);
  if (stats)
    *stats = s;
  return label;
}
} // namespace live_cluster
} // namespace pcl
