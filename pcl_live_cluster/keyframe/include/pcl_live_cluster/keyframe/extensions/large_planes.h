/*
 * pcl_live_cluster - the large planes of an organized frame (a table, a
 * floor, walls), shared by dense mode's depth-edge term (features on one
 * large plane are not cut from each other) and the every-point labelling of
 * whole frames (each large plane one segment). Not part of Angeli & Davison,
 * BMVC 2010.
 */
#pragma once

#include <pcl/common/point_tests.h>
#include <pcl/point_cloud.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

namespace pcl {
namespace live_cluster {
namespace detail {
/** \brief Distance of point \a p to \a centre (m). */
template <typename PointT>
inline float
rangeTo (const PointT& p, const Eigen::Vector3f& centre)
{
  const float dx = p.x - centre.x(), dy = p.y - centre.y(), dz = p.z - centre.z();
  return std::sqrt (dx * dx + dy * dy + dz * dz);
}
} // namespace detail

/** \brief The large planes of an organized \a cloud (a table, a floor, walls),
 * each as the points of its grid components: RANSAC (fixed seed, 300
 * iterations on about 20000 points) for a plane whose inliers, within
 * \a tolerance x their distance to the camera centre, hold at least
 * \a min_fraction of the finite points; its inliers, split into 4-connected
 * components on the grid, keep the components of at least 2 % of the finite
 * points; repeated on the rest, up to \a max_planes planes. \a sample_size:
 * the points RANSAC scores its hypotheses on (the rest, subsampled). */
template <typename PointT>
std::vector<std::vector<std::size_t>>
findLargePlanes (const pcl::PointCloud<PointT>& cloud,
                 float tolerance = 0.01f,
                 double min_fraction = 0.1,
                 int max_planes = 4,
                 std::size_t sample_size = 20000)
{
  std::vector<std::vector<std::size_t>> planes;
  if (cloud.height <= 1 || cloud.width * cloud.height != cloud.size())
    return planes;
  const Eigen::Vector3f centre = cloud.sensor_origin_.template head<3>();
  std::vector<char> taken (cloud.size(), 0);
  std::vector<std::size_t> finite;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (pcl::isXYZFinite (cloud[i]))
      finite.push_back (i);
  if (finite.size() < 100)
    return planes;
  const std::size_t min_points =
      static_cast<std::size_t> (min_fraction * static_cast<double> (finite.size()));
  const std::size_t min_component = std::max<std::size_t> (1, finite.size() / 50);
  std::mt19937 rng (1);
  const std::size_t w = cloud.width, h = cloud.height;
  for (int plane = 0; plane < max_planes; ++plane) {
    std::vector<std::size_t> rest;
    for (const auto i : finite)
      if (!taken[i])
        rest.push_back (i);
    if (rest.size() < min_points)
      break;
    std::vector<std::size_t> sample;
    const std::size_t stride =
        std::max<std::size_t> (1, rest.size() / std::max<std::size_t> (1, sample_size));
    for (std::size_t k = 0; k < rest.size(); k += stride)
      sample.push_back (rest[k]);
    // The sample as plain coordinates with each point's range to the camera
    // centre: the 300 hypotheses score it without a square root or Eigen
    // temporaries (a fifth of the time in Release, far less under ASan).
    struct Scored {
      float x, y, z, range;
    };
    std::vector<Scored> scored (sample.size());
    for (std::size_t k = 0; k < sample.size(); ++k) {
      const auto& p = cloud[sample[k]];
      scored[k] = {p.x, p.y, p.z, detail::rangeTo (p, centre)};
    }
    std::uniform_int_distribution<std::size_t> pick (0, sample.size() - 1);
    Eigen::Vector3f best_n = Eigen::Vector3f::Zero();
    float best_d = 0.0f;
    std::size_t best_count = 0;
    for (int it = 0; it < 300; ++it) {
      const Eigen::Vector3f a = cloud[sample[pick (rng)]].getVector3fMap(),
                            b = cloud[sample[pick (rng)]].getVector3fMap(),
                            c = cloud[sample[pick (rng)]].getVector3fMap();
      Eigen::Vector3f n = (b - a).cross (c - a);
      if (!(n.norm() > 1e-9f))
        continue;
      n.normalize();
      const float d = -n.dot (a);
      const float nx = n.x(), ny = n.y(), nz = n.z();
      std::size_t count = 0;
      for (const Scored& q : scored)
        count += std::abs (nx * q.x + ny * q.y + nz * q.z + d) <= tolerance * q.range
                     ? 1u
                     : 0u;
      if (count > best_count) {
        best_count = count;
        best_n = n;
        best_d = d;
      }
    }
    if (best_count * stride < min_points)
      break;
    std::vector<char> in (cloud.size(), 0);
    std::size_t total = 0;
    for (const auto i : rest)
      if (std::abs (best_n.x() * cloud[i].x + best_n.y() * cloud[i].y +
                    best_n.z() * cloud[i].z + best_d) <=
          tolerance * detail::rangeTo (cloud[i], centre)) {
        in[i] = 1;
        ++total;
      }
    if (total < min_points)
      break;
    std::vector<std::size_t> kept, stack, members;
    for (const auto seed : rest) {
      if (in[seed] != 1)
        continue;
      members.clear();
      stack.assign (1, seed);
      in[seed] = 2;
      while (!stack.empty()) {
        const std::size_t i = stack.back();
        stack.pop_back();
        members.push_back (i);
        const std::size_t u = i % w, v = i / w;
        const std::size_t next[4] = {u > 0 ? i - 1 : i,
                                     u + 1 < w ? i + 1 : i,
                                     v > 0 ? i - w : i,
                                     v + 1 < h ? i + w : i};
        for (const std::size_t j : next)
          if (j != i && in[j] == 1) {
            in[j] = 2;
            stack.push_back (j);
          }
      }
      if (members.size() >= min_component)
        kept.insert (kept.end(), members.begin(), members.end());
    }
    for (const auto i : rest)
      if (in[i])
        taken[i] = 1; // the whole plane leaves the search, its small pieces too
    if (!kept.empty())
      planes.push_back (std::move (kept));
  }
  return planes;
}
} // namespace live_cluster
} // namespace pcl
