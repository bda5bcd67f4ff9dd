#include <pcl_live_cluster/evaluation/clustering_metrics.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace pcl {
namespace live_cluster {
namespace {
struct Contingency {
  std::map<std::pair<std::int64_t, std::int64_t>, double> joint;
  std::map<std::int64_t, double> rows, cols;
  double n = 0.0;
};

Contingency
contingency (const std::vector<std::int64_t>& a, const std::vector<std::int64_t>& b)
{
  if (a.size() != b.size())
    throw std::invalid_argument ("labellings of different sizes");
  Contingency c;
  for (std::size_t i = 0; i < a.size(); ++i) {
    c.joint[{a[i], b[i]}] += 1.0;
    c.rows[a[i]] += 1.0;
    c.cols[b[i]] += 1.0;
  }
  c.n = static_cast<double> (a.size());
  return c;
}

double
pairs (double x)
{
  return 0.5 * x * (x - 1.0);
}
} // namespace

double
adjustedRandIndex (const std::vector<std::int64_t>& a,
                   const std::vector<std::int64_t>& b)
{
  const Contingency c = contingency (a, b);
  double index = 0.0, sum_a = 0.0, sum_b = 0.0;
  for (const auto& e : c.joint)
    index += pairs (e.second);
  for (const auto& e : c.rows)
    sum_a += pairs (e.second);
  for (const auto& e : c.cols)
    sum_b += pairs (e.second);
  const double total = pairs (c.n);
  if (total <= 0.0)
    return 1.0;
  const double expected = sum_a * sum_b / total;
  const double max_index = 0.5 * (sum_a + sum_b);
  if (max_index == expected) // both trivial (one cluster each, or all singletons)
    return 1.0;
  return (index - expected) / (max_index - expected);
}

double
normalizedMutualInformation (const std::vector<std::int64_t>& a,
                             const std::vector<std::int64_t>& b)
{
  const Contingency c = contingency (a, b);
  if (c.n == 0.0)
    return 1.0;
  double mi = 0.0, ha = 0.0, hb = 0.0;
  for (const auto& e : c.joint) {
    const double pij = e.second / c.n;
    mi += pij * std::log (pij * c.n * c.n /
                          (c.rows.at (e.first.first) * c.cols.at (e.first.second)));
  }
  for (const auto& e : c.rows)
    ha -= e.second / c.n * std::log (e.second / c.n);
  for (const auto& e : c.cols)
    hb -= e.second / c.n * std::log (e.second / c.n);
  if (ha == 0.0 && hb == 0.0)
    return 1.0;
  const double den = 0.5 * (ha + hb);
  return den > 0.0 ? std::max (0.0, mi / den) : 0.0;
}
double
adjustedRandIndex (const std::vector<std::vector<std::uint64_t>>& a,
                   const std::vector<std::vector<std::uint64_t>>& b,
                   const std::vector<std::uint64_t>& ids)
{
  auto labelsOf = [&ids] (const std::vector<std::vector<std::uint64_t>>& clusters) {
    std::unordered_map<std::uint64_t, std::int64_t> cluster_of;
    for (std::size_t c = 0; c < clusters.size(); ++c)
      for (const auto id : clusters[c])
        cluster_of[id] = static_cast<std::int64_t> (c);
    std::vector<std::int64_t> labels;
    labels.reserve (ids.size());
    for (const auto id : ids) {
      const auto it = cluster_of.find (id);
      labels.push_back (it == cluster_of.end() ? -1 : it->second);
    }
    return labels;
  };
  return adjustedRandIndex (labelsOf (a), labelsOf (b));
}

} // namespace live_cluster
} // namespace pcl
