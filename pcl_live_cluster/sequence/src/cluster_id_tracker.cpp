#include <pcl_live_cluster/sequence/cluster_id_tracker.h>
#include <pcl_live_cluster/sequence/impl/little_endian.h>

#include <algorithm>
#include <map>
#include <tuple>

namespace pcl {
namespace live_cluster {
namespace {
using detail::getLE;
using detail::putLE;
constexpr std::uint32_t kTrackerMagic = 0x54444943u; // "CIDT"
constexpr std::uint32_t kTrackerVersion = 1;

} // namespace

std::vector<std::uint32_t>
ClusterIdTracker::update (const std::vector<std::vector<std::uint64_t>>& clusters)
{
  // overlap[(C, p)] = features of C previously labelled p.
  std::map<std::pair<std::size_t, std::uint32_t>, std::size_t> overlap;
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto f : clusters[c]) {
      const auto it = labels_.find (f);
      if (it != labels_.end())
        ++overlap[{c, it->second}];
    }
  std::vector<std::tuple<std::size_t, std::uint32_t, std::size_t>>
      pairs; // (overlap, p, C)
  pairs.reserve (overlap.size());
  for (const auto& e : overlap)
    pairs.emplace_back (e.second, e.first.second, e.first.first);
  std::sort (pairs.begin(), pairs.end(), [] (const auto& a, const auto& b) {
    if (std::get<0> (a) != std::get<0> (b))
      return std::get<0> (a) > std::get<0> (b);
    if (std::get<1> (a) != std::get<1> (b))
      return std::get<1> (a) < std::get<1> (b);
    return std::get<2> (a) < std::get<2> (b);
  });
  std::vector<std::uint32_t> ids (clusters.size());
  std::vector<char> matched (clusters.size(), 0);
  std::unordered_map<std::uint32_t, char> taken;
  for (const auto& [count, p, c] : pairs) {
    if (matched[c] || taken.count (p))
      continue;
    matched[c] = 1;
    taken[p] = 1;
    ids[c] = p;
  }
  for (std::size_t c = 0; c < clusters.size(); ++c)
    if (!matched[c])
      ids[c] = next_id_++;

  std::unordered_map<std::uint64_t, std::uint32_t> next;
  std::size_t same = 0;
  shared_ = 0;
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto f : clusters[c]) {
      next[f] = ids[c];
      const auto it = labels_.find (f);
      if (it != labels_.end()) {
        ++shared_;
        same += it->second == ids[c];
      }
    }
  stability_ =
      shared_ ? static_cast<double> (same) / static_cast<double> (shared_) : 1.0;
  labels_.swap (next);
  ++updates_;
  return ids;
}

void
ClusterIdTracker::serialize (std::vector<std::uint8_t>& out) const
{
  putLE (out, kTrackerMagic);
  putLE (out, kTrackerVersion);
  putLE (out, next_id_);
  putLE (out, updates_);
  putLE (out, static_cast<std::uint64_t> (labels_.size()));
  // Sorted, so the same state always gives the same bytes.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted (labels_.begin(),
                                                               labels_.end());
  std::sort (sorted.begin(), sorted.end());
  for (const auto& e : sorted) {
    putLE (out, e.first);
    putLE (out, e.second);
  }
}

bool
ClusterIdTracker::deserialize (const std::uint8_t* data,
                               std::size_t size,
                               std::string* error,
                               std::size_t* consumed)
{
  auto fail = [error] (const std::string& what) {
    if (error)
      *error = "cluster id state: " + what;
    return false;
  };
  std::size_t pos = 0;
  std::uint32_t magic = 0, version = 0, next_id = 0;
  std::uint64_t updates = 0, count = 0;
  if (!getLE (data, size, pos, magic) || magic != kTrackerMagic)
    return fail ("bad magic");
  if (!getLE (data, size, pos, version) || version != kTrackerVersion)
    return fail ("unsupported version " + std::to_string (version));
  if (!getLE (data, size, pos, next_id) || !getLE (data, size, pos, updates) ||
      !getLE (data, size, pos, count))
    return fail ("truncated header");
  if (count > (size - pos) / 12)
    return fail ("truncated labels");
  std::unordered_map<std::uint64_t, std::uint32_t> labels;
  labels.reserve (static_cast<std::size_t> (count));
  for (std::uint64_t i = 0; i < count; ++i) {
    std::uint64_t f = 0;
    std::uint32_t id = 0;
    getLE (data, size, pos, f);
    getLE (data, size, pos, id);
    if (id >= next_id)
      return fail ("label " + std::to_string (id) + " not below the next id " +
                   std::to_string (next_id));
    labels[f] = id;
  }
  labels_.swap (labels);
  next_id_ = next_id;
  updates_ = updates;
  stability_ = 1.0;
  shared_ = 0;
  if (consumed)
    *consumed = pos;
  return true;
}
} // namespace live_cluster
} // namespace pcl
