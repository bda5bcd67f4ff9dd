/*
 * pcl_live_cluster - AssociationMap (point-type independent core of
 * FeatureAssociation) and the explicit instantiations of FeatureAssociation
 * for the point types with colour; other types: define PCL_NO_PRECOMPILE.
 */
#include <pcl/common/time.h>
#include <pcl/console/print.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <pcl_live_cluster/sequence/feature_association.h>
#include <pcl_live_cluster/sequence/impl/feature_association.hpp>
#include <pcl_live_cluster/sequence/impl/little_endian.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <tuple>

namespace pcl {
namespace live_cluster {
namespace {
constexpr char MAP_MAGIC[8] = {'P', 'L', 'C', 'F', 'A', 'M', 'A', 'P'};
constexpr std::uint32_t MAP_VERSION = 1;
constexpr std::size_t MAP_HEADER = 8 + 4 + 8 + 8;
constexpr std::size_t MAP_ENTRY = 8 + 4 + 24;
} // namespace

std::vector<std::uint64_t>
AssociationMap::associate (const std::vector<Eigen::Vector3d>& points,
                           const Eigen::Vector3d& camera_centre)
{
  pcl::StopWatch total;
  stats_ = AssociationStats();
  const std::size_t n = points.size();
  std::vector<std::uint64_t> ids (n, INVALID_FEATURE_ID);
  std::vector<char> valid (n, 0);
  for (std::size_t q = 0; q < n; ++q)
    valid[q] = points[q].allFinite();

  // 1. candidates: every (feature q, map feature m) within tolerance * depth
  struct Candidate {
    double d2;
    std::uint32_t q;
    std::uint32_t m;
  };
  std::vector<Candidate> candidates;
  if (!ids_.empty() && !camera_centre.allFinite())
    PCL_WARN ("[pcl::live_cluster::AssociationMap::associate] the camera centre is not "
              "finite: "
              "no feature can be matched, all get fresh ids.\n");
  if (!ids_.empty() && camera_centre.allFinite()) {
    // Only map features inside the keyframe's bounding box grown by the
    // largest search radius can be candidates: the kd-tree is rebuilt over
    // those (an O(M) scan) instead of over the whole map.
    pcl::StopWatch build;
    std::vector<double> search_radius (n, 0.0);
    Eigen::Vector3d lo =
        Eigen::Vector3d::Constant (std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    double max_radius = 0.0;
    for (std::size_t q = 0; q < n; ++q) {
      if (!valid[q])
        continue;
      const double radius = params_.tolerance * (points[q] - camera_centre).norm();
      // search a little wider in float, then decide exactly in double
      search_radius[q] = radius * (1.0 + 1e-5) + 1e-6 * (1.0 + points[q].norm());
      max_radius = std::max (max_radius, search_radius[q]);
      lo = lo.cwiseMin (points[q]);
      hi = hi.cwiseMax (points[q]);
    }
    lo.array() -= max_radius;
    hi.array() += max_radius;
    std::vector<std::uint32_t> local;
    for (std::size_t m = 0; m < ids_.size(); ++m) {
      const Eigen::Vector3d& p = positions_[m];
      if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all())
        local.push_back (static_cast<std::uint32_t> (m));
    }
    stats_.local_map = local.size();
    pcl::KdTreeFLANN<pcl::PointXYZ> tree (false);
    if (!local.empty()) {
      pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
      cloud->resize (local.size());
      for (std::size_t l = 0; l < local.size(); ++l)
        (*cloud)[l].getVector3fMap() = positions_[local[l]].cast<float>();
      tree.setInputCloud (cloud);
    }
    stats_.tree_build_ms = build.getTime();

    pcl::Indices found;
    std::vector<float> found_d2;
    for (std::size_t q = 0; q < n && !local.empty(); ++q) {
      if (!valid[q])
        continue;
      const double radius = params_.tolerance * (points[q] - camera_centre).norm();
      pcl::PointXYZ query;
      query.getVector3fMap() = points[q].cast<float>();
      if (tree.radiusSearch (query, search_radius[q], found, found_d2) <= 0)
        continue;
      for (const auto l : found) {
        const std::uint32_t m = local[static_cast<std::size_t> (l)];
        const double d2 = (points[q] - positions_[m]).squaredNorm();
        if (d2 <= radius * radius)
          candidates.push_back ({d2, static_cast<std::uint32_t> (q), m});
      }
    }
  }
  stats_.candidates = candidates.size();

  // 2. greedy one-to-one assignment by increasing distance, ties by index
  std::sort (candidates.begin(),
             candidates.end(),
             [] (const Candidate& a, const Candidate& b) {
               return std::tie (a.d2, a.q, a.m) < std::tie (b.d2, b.q, b.m);
             });
  std::vector<char> claimed (ids_.size(), 0), has_candidate (n, 0);
  std::vector<std::uint32_t> match (n, std::numeric_limits<std::uint32_t>::max());
  for (const Candidate& c : candidates) {
    has_candidate[c.q] = 1;
    if (match[c.q] != std::numeric_limits<std::uint32_t>::max() || claimed[c.m])
      continue;
    match[c.q] = c.m;
    claimed[c.m] = 1;
  }

  // 3. ids, running means of the matched, fresh ids for the others
  for (std::size_t q = 0; q < n; ++q) {
    if (!valid[q]) {
      ++stats_.invalid;
      continue;
    }
    const std::uint32_t m = match[q];
    if (m != std::numeric_limits<std::uint32_t>::max()) {
      ids[q] = ids_[m];
      ++observations_[m];
      positions_[m] +=
          (points[q] - positions_[m]) / static_cast<double> (observations_[m]);
      ++stats_.matched;
      continue;
    }
    if (has_candidate[q])
      ++stats_.conflicts;
    ids[q] = next_id_++;
    ids_.push_back (ids[q]);
    positions_.push_back (points[q]);
    observations_.push_back (1);
    ++stats_.created;
  }
  stats_.total_ms = total.getTime();
  return ids;
}

void
AssociationMap::clear()
{
  ids_.clear();
  positions_.clear();
  observations_.clear();
  stats_ = AssociationStats();
}

void
AssociationMap::serialize (std::vector<std::uint8_t>& out) const
{
  out.reserve (out.size() + MAP_HEADER + MAP_ENTRY * ids_.size());
  out.insert (out.end(), MAP_MAGIC, MAP_MAGIC + 8);
  detail::putLE<std::uint32_t> (out, MAP_VERSION);
  detail::putLE<std::uint64_t> (out, next_id_);
  detail::putLE<std::uint64_t> (out, ids_.size());
  for (std::size_t m = 0; m < ids_.size(); ++m) {
    detail::putLE<std::uint64_t> (out, ids_[m]);
    detail::putLE<std::uint32_t> (out, observations_[m]);
    for (int k = 0; k < 3; ++k)
      detail::putLE<double> (out, positions_[m][k]);
  }
}

bool
AssociationMap::deserialize (const std::vector<std::uint8_t>& in,
                             std::size_t offset,
                             std::size_t* consumed,
                             std::string* error)
{
  const auto fail = [error] (const std::string& message) {
    PCL_ERROR ("[pcl::live_cluster::AssociationMap::deserialize] %s\n",
               message.c_str());
    if (error)
      *error = message;
    return false;
  };
  if (offset > in.size() || in.size() - offset < MAP_HEADER)
    return fail ("feature map truncated (header)");
  const std::uint8_t* p = in.data() + offset;
  if (std::memcmp (p, MAP_MAGIC, 8) != 0)
    return fail ("not a feature map (bad magic)");
  const std::uint32_t version = detail::loadLE<std::uint32_t> (p + 8);
  if (version != MAP_VERSION)
    return fail ("unsupported feature map version " + std::to_string (version));
  const std::uint64_t next_id = detail::loadLE<std::uint64_t> (p + 12);
  const std::uint64_t count = detail::loadLE<std::uint64_t> (p + 20);
  if (count > (in.size() - offset - MAP_HEADER) / MAP_ENTRY)
    return fail ("feature map truncated (" + std::to_string (count) +
                 " features announced)");
  std::vector<std::uint64_t> ids (count);
  std::vector<std::uint32_t> observations (count);
  std::vector<Eigen::Vector3d> positions (count);
  p += MAP_HEADER;
  for (std::uint64_t m = 0; m < count; ++m, p += MAP_ENTRY) {
    ids[m] = detail::loadLE<std::uint64_t> (p);
    observations[m] = detail::loadLE<std::uint32_t> (p + 8);
    for (int k = 0; k < 3; ++k)
      positions[m][k] = detail::loadLE<double> (p + 12 + 8 * k);
    if (ids[m] == INVALID_FEATURE_ID || observations[m] == 0 ||
        !positions[m].allFinite())
      return fail ("feature map entry " + std::to_string (m) + " is invalid");
  }
  ids_.swap (ids);
  observations_.swap (observations);
  positions_.swap (positions);
  next_id_ = next_id;
  stats_ = AssociationStats();
  if (consumed)
    *consumed = MAP_HEADER + MAP_ENTRY * count;
  return true;
}
} // namespace live_cluster
} // namespace pcl

PCL_INSTANTIATE_FeatureAssociation (pcl::PointXYZRGB)
    PCL_INSTANTIATE_FeatureAssociation (pcl::PointXYZRGBA)
        PCL_INSTANTIATE_FeatureAssociation (pcl::PointXYZRGBL)
