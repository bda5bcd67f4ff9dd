/*
 * pcl_live_cluster - the label scheme of the modified Object Segmentation
 * Database (mOSD; Richtsfeld et al., relabelled by S. Alexandrov), as used in
 * PointCloudLibrary/data segmentation/mOSD.
 */
#pragma once

#include <pcl/common/centroid.h>
#include <pcl/common/eigen.h>
#include <pcl/common/point_tests.h>
#include <pcl/point_cloud.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Per-object ground truth of an mOSD point label: 0 (invalid point)
 * stays 0, 1..9 (parts of the supporting table) become 1, every other label
 * L becomes L / 10 (20..29 -> object 2, 30..39 -> object 3, ...). */
inline std::uint32_t
mosdObjectLabel (std::uint32_t label)
{
  if (label == 0)
    return 0;
  return label < 10 ? 1 : label / 10;
}

/** \brief Category of learn scene \a index of the mOSD learn split:
 * 0-16 boxes, 17-24 stacked boxes, 25-32 occluded objects, 33-44 cylindric
 * objects; "other" outside that range. */
inline std::string
mosdLearnCategory (int index)
{
  if (index < 0)
    return "other";
  if (index <= 16)
    return "boxes";
  if (index <= 24)
    return "stacked boxes";
  if (index <= 32)
    return "occluded objects";
  if (index <= 44)
    return "cylindric objects";
  return "other";
}

/** \brief What the labels of an mOSD scene show about its objects
 * (mosdSceneContent). */
struct MosdSceneContent {
  int objects = 0;      ///< objects (labels > 9) with at least 300 points
  bool stacked = false; ///< an object rests on another one, off the table
  bool occluded =
      false; ///< an object is split in the image by something in front of it
};

/** \brief Reads the content of a labelled organized mOSD scene (any split),
 * from its labels and points only:
 *  - objects: per-object labels (mosdObjectLabel > 1) with >= 300 points;
 *  - stacked: an object A touches (points within 1.5 cm across neighbouring
 *    pixels, 4-neighbourhood at 1 and 2 pixels) an object B, the lowest
 *    points of A (5th percentile of the height above the table plane, fitted
 *    to the table's points) are more than 3 cm above the table and within
 *    3 cm of the highest points of B (95th percentile);
 *  - occluded: an object's pixels form two or more 8-connected components
 *    of >= 10 % of its pixels each, or >= 30 % of its silhouette pixels
 *    border (within 2 pixels) a point at least 3 cm nearer the camera that
 *    is not of a stacked partner.
 * An unorganized cloud gives the object count only. */
template <typename PointT>
MosdSceneContent
mosdSceneContent (const pcl::PointCloud<PointT>& cloud)
{
  MosdSceneContent content;
  const int w = static_cast<int> (cloud.width), h = static_cast<int> (cloud.height);
  std::vector<int> object (cloud.size(), 0);
  std::map<int, std::vector<int>> pixels;
  pcl::Indices table;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!pcl::isXYZFinite (cloud[i]))
      continue;
    const int o = static_cast<int> (
        mosdObjectLabel (static_cast<std::uint32_t> (cloud[i].label)));
    object[i] = o;
    if (o == 1)
      table.push_back (static_cast<pcl::index_t> (i));
    else if (o > 1)
      pixels[o].push_back (static_cast<int> (i));
  }
  std::set<int> kept;
  for (const auto& [o, list] : pixels)
    if (list.size() >= 300)
      kept.insert (o);
  content.objects = static_cast<int> (kept.size());
  if (h <= 1 || static_cast<std::size_t> (w) * h != cloud.size() || kept.empty())
    return content;
  // Height above the table plane (normal towards the camera).
  Eigen::Vector3f up = -Eigen::Vector3f::UnitY(), centre = Eigen::Vector3f::Zero();
  bool has_table = false;
  if (table.size() >= 100) {
    Eigen::Matrix3f covariance;
    Eigen::Vector4f centroid;
    if (pcl::computeMeanAndCovarianceMatrix (cloud, table, covariance, centroid) >=
        100) {
      float value;
      pcl::eigen33 (covariance, value, up);
      centre = centroid.head<3>();
      if (up.dot (cloud.sensor_origin_.template head<3>() - centre) < 0.0f)
        up = -up;
      has_table = up.allFinite();
    }
  }
  const auto height = [&] (int i) {
    return up.dot (cloud[i].getVector3fMap() - centre);
  };
  std::map<int, std::pair<float, float>> low_high; // 5th and 95th percentile heights
  if (has_table)
    for (const int o : kept) {
      std::vector<float> z;
      for (const int i : pixels[o])
        z.push_back (height (i));
      std::sort (z.begin(), z.end());
      low_high[o] = {z[z.size() / 20], z[z.size() - 1 - z.size() / 20]};
    }
  // Touching objects and occlusion borders.
  std::set<std::pair<int, int>> touching;
  std::map<int, int> border, occluded_border;
  const auto depth = [&] (int i) {
    return (cloud[i].getVector3fMap() - cloud.sensor_origin_.template head<3>()).norm();
  };
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u, a = object[i];
      if (!kept.count (a))
        continue;
      bool on_border = false, behind = false;
      for (int r = 1; r <= 2; ++r)
        for (const auto& d : {std::make_pair (r, 0),
                              std::make_pair (-r, 0),
                              std::make_pair (0, r),
                              std::make_pair (0, -r)}) {
          const int uu = u + d.first, vv = v + d.second;
          if (uu < 0 || vv < 0 || uu >= w || vv >= h)
            continue;
          const int j = vv * w + uu, b = object[j];
          if (b == a)
            continue;
          on_border = true;
          if (b == 0)
            continue;
          if (b > 1 && kept.count (b) &&
              (cloud[i].getVector3fMap() - cloud[j].getVector3fMap()).norm() < 0.015f)
            touching.insert ({a, b});
          if (depth (j) < depth (i) - 0.03f)
            behind = true;
        }
      border[a] += on_border ? 1 : 0;
      occluded_border[a] += behind ? 1 : 0;
    }
  std::set<int> partners;
  for (const auto& [a, b] : touching)
    if (has_table && low_high[a].first > 0.03f &&
        std::abs (low_high[a].first - low_high[b].second) < 0.03f) {
      content.stacked = true;
      partners.insert (a);
      partners.insert (b);
    }
  for (const int o : kept) {
    // 8-connected components of the object's pixels.
    std::vector<int> sizes, stack;
    std::vector<char> seen (cloud.size(), 0);
    for (const int start : pixels[o]) {
      if (seen[start])
        continue;
      int n = 0;
      stack.assign (1, start);
      seen[start] = 1;
      while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        ++n;
        const int u = i % w, v = i / w;
        for (int dv = -1; dv <= 1; ++dv)
          for (int du = -1; du <= 1; ++du) {
            const int uu = u + du, vv = v + dv;
            if (uu < 0 || vv < 0 || uu >= w || vv >= h)
              continue;
            const int j = vv * w + uu;
            if (!seen[j] && object[j] == o) {
              seen[j] = 1;
              stack.push_back (j);
            }
          }
      }
      sizes.push_back (n);
    }
    const auto large = std::count_if (sizes.begin(), sizes.end(), [&] (int n) {
      return n >= 0.1 * static_cast<double> (pixels[o].size());
    });
    if (large >= 2 ||
        (!partners.count (o) && border[o] > 0 && occluded_border[o] >= 0.3 * border[o]))
      content.occluded = true;
  }
  return content;
}

/** \brief Category of a scene from its content (mosdSceneContent), for any
 * split: "5+ objects" (5 or more objects), else "stacked", else
 * "occluded", else "apart" (objects standing apart: the boxes and
 * cylindric scenes of learn, which the labels alone do not tell apart). */
inline std::string
mosdContentCategory (const MosdSceneContent& content)
{
  if (content.objects >= 5)
    return "5+ objects";
  if (content.stacked)
    return "stacked";
  if (content.occluded)
    return "occluded";
  return "apart";
}
} // namespace live_cluster
} // namespace pcl
