#include <pcl_live_cluster/keyframe/min_max_cut_agglomeration.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace pcl {
namespace live_cluster {
namespace {
// Relabels cluster ids so that clusters are numbered by their smallest member.
std::vector<int>
compactLabels (const std::vector<int>& ids)
{
  std::vector<int> map (ids.size() + 1, -1);
  std::vector<int> out (ids.size());
  int next = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    int& m = map[static_cast<std::size_t> (ids[i])];
    if (m < 0)
      m = next++;
    out[i] = m;
  }
  return out;
}
} // namespace

std::vector<int>
AgglomerationResult::labelsAtLevel (std::size_t level) const
{
  const int m = levels.empty() ? 0 : levels.front().num_clusters;
  std::vector<int> parent (static_cast<std::size_t> (m));
  std::iota (parent.begin(), parent.end(), 0);
  for (std::size_t l = 0; l < std::min (level, merges.size()); ++l)
    for (int& p : parent)
      if (p == merges[l].second)
        p = merges[l].first;
  std::vector<int> ids (initial_labels.size());
  for (std::size_t i = 0; i < ids.size(); ++i)
    ids[i] = parent[static_cast<std::size_t> (initial_labels[i])];
  return compactLabels (ids);
}

std::size_t
selectLevel (const std::vector<AgglomerationLevel>& levels,
             const LevelSelectionParameters& params)
{
  std::size_t chosen = 0;
  if (levels.empty())
    return chosen;
  if (params.method == LevelSelection::MergeCost) {
    const double limit = params.merge_cost_fraction * levels.back().residual;
    while (chosen + 1 < levels.size() &&
           levels[chosen + 1].residual - levels[chosen].residual <= limit)
      ++chosen;
    return chosen;
  }
  if (params.method == LevelSelection::Association) {
    while (chosen + 1 < levels.size() &&
           levels[chosen + 1].association >= params.min_association)
      ++chosen;
    return chosen;
  }
  if (params.method == LevelSelection::PointCost) {
    const double points = levels.back().merged_size;
    const double small = params.small_cluster_fraction * points;
    while (chosen + 1 < levels.size()) {
      const AgglomerationLevel& next = levels[chosen + 1];
      if (next.smaller_size >= small && next.merged_size > 0 &&
          (next.residual - levels[chosen].residual) / next.merged_size >
              params.point_cost)
        break;
      ++chosen;
    }
    return chosen;
  }
  if (params.method == LevelSelection::CostliestMerge) {
    // levels[costliest] is reached by the merge with the largest rise of the
    // residual (the first one on ties); 0 without merges.
    std::size_t costliest = 0;
    double largest = -std::numeric_limits<double>::infinity();
    for (std::size_t l = 1; l < levels.size(); ++l) {
      const double rise = levels[l].residual - levels[l - 1].residual;
      if (rise > largest) {
        largest = rise;
        costliest = l;
      }
    }
    while (chosen + 1 < costliest &&
           levels[chosen + 1].association >= params.min_association)
      ++chosen;
    return chosen;
  }
  for (std::size_t l = 1; l < levels.size(); ++l)
    if (levels[l].aic < levels[chosen].aic)
      chosen = l;
  return chosen;
}

AgglomerationResult
agglomerateMinMaxCut (const Eigen::Ref<const Eigen::MatrixXf>& S,
                      const Eigen::Ref<const Eigen::MatrixXf>& D,
                      const std::vector<int>& initial_labels,
                      int num_initial,
                      double beta)
{
  LevelSelectionParameters selection;
  selection.beta = beta;
  return agglomerateMinMaxCut (S, D, initial_labels, num_initial, selection);
}

AgglomerationResult
agglomerateMinMaxCut (const Eigen::Ref<const Eigen::MatrixXf>& S,
                      const Eigen::Ref<const Eigen::MatrixXf>& D,
                      const std::vector<int>& initial_labels,
                      int num_initial,
                      const LevelSelectionParameters& selection)
{
  const double beta = selection.beta;
  AgglomerationResult out;
  out.initial_labels = initial_labels;
  const int n = static_cast<int> (initial_labels.size());
  const int m = num_initial;
  if (n == 0 || m == 0)
    return out;

  std::vector<std::vector<int>> members (static_cast<std::size_t> (m));
  for (int i = 0; i < n; ++i)
    members[initial_labels[i]].push_back (i);

  // sc(A, B) between the current clusters, kept up to date by merging rows.
  Eigen::MatrixXd sc = Eigen::MatrixXd::Zero (m, m);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      sc (initial_labels[i], initial_labels[j]) += S (i, j);

  // cost[j] = sum of D from j to the members of its cluster; the medoid is
  // the member with the smallest cost, its cost the cluster's residual.
  std::vector<double> cost (static_cast<std::size_t> (n), 0.0);
  for (const auto& c : members)
    for (int j : c)
      for (int i : c)
        cost[j] += D (i, j);
  auto medoidOf = [&] (int c) {
    int best = members[c].front();
    for (int j : members[c])
      if (cost[j] < cost[best] || (cost[j] == cost[best] && j < best))
        best = j;
    return best;
  };
  std::vector<double> residual (static_cast<std::size_t> (m));
  double total_residual = 0.0;
  for (int c = 0; c < m; ++c) {
    residual[c] = cost[medoidOf (c)];
    total_residual += residual[c];
  }
  auto record = [&] (int k,
                     double linkage,
                     double association,
                     int merged_size = 0,
                     int smaller_size = 0) {
    AgglomerationLevel level;
    level.merged_size = merged_size;
    level.smaller_size = smaller_size;
    level.num_clusters = k;
    level.residual = total_residual;
    level.aic = 2.0 * beta * k + 2.0 * total_residual;
    level.linkage = linkage;
    level.association = association;
    out.levels.push_back (level);
  };
  record (m, 0.0, 0.0);

  std::vector<char> active (static_cast<std::size_t> (m), 1);
  const auto associationOf = [&sc] (int a, int b) {
    const double self = sc (a, a) * sc (b, b);
    return self > 0.0 ? sc (a, b) / std::sqrt (self) : 0.0;
  };
  bool constrained = selection.method == LevelSelection::Association;
  std::size_t constrained_level = static_cast<std::size_t> (m - 1); // all merges made
  const auto small_size =
      static_cast<std::size_t> (std::ceil (selection.small_cluster_fraction * n));
  for (int k = m; k > 1; --k) {
    int best_a = -1, best_b = -1;
    double best = -std::numeric_limits<double>::infinity();
    // With the Association selection, the pairs of enough association go
    // first (MinMaxCut order among them): the hierarchy then holds the level
    // where none is left, and continues with the plain MinMaxCut order.
    int constrained_a = -1, constrained_b = -1;
    double constrained_best = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < m; ++a) {
      if (!active[a])
        continue;
      for (int b = a + 1; b < m; ++b) {
        if (!active[b])
          continue;
        const double l = sc (a, b) / (sc (a, a) * sc (b, b));
        if (l > best) {
          best = l;
          best_a = a;
          best_b = b;
        }
        if (constrained && l > constrained_best &&
            (std::min (members[a].size(), members[b].size()) < small_size ||
             associationOf (a, b) >= selection.min_association)) {
          constrained_best = l;
          constrained_a = a;
          constrained_b = b;
        }
      }
    }
    if (constrained_a >= 0) {
      best = constrained_best;
      best_a = constrained_a;
      best_b = constrained_b;
    }
    else if (constrained) {
      constrained =
          false; // no pair left to merge under the threshold: the chosen level
      constrained_level = out.levels.size() - 1;
    }
    const int a = best_a, b = best_b;
    const double association = associationOf (a, b);
    const int smaller =
        static_cast<int> (std::min (members[a].size(), members[b].size()));
    const int merged = static_cast<int> (members[a].size() + members[b].size());
    // Each point's cost gains its distances to the other side.
    for (int j : members[a])
      for (int i : members[b])
        cost[j] += D (i, j);
    for (int j : members[b])
      for (int i : members[a])
        cost[j] += D (i, j);
    const double new_aa = sc (a, a) + sc (b, b) + 2.0 * sc (a, b);
    sc.row (a) += sc.row (b);
    sc.col (a) += sc.col (b);
    sc (a, a) = new_aa;
    active[b] = 0;
    members[a].insert (members[a].end(), members[b].begin(), members[b].end());
    members[b].clear();
    total_residual -= residual[a] + residual[b];
    residual[a] = cost[medoidOf (a)];
    residual[b] = 0.0;
    total_residual += residual[a];
    out.merges.emplace_back (a, b);
    record (k - 1, best, association, merged, smaller);
  }

  out.chosen_level = selection.method == LevelSelection::Association
                         ? constrained_level
                         : selectLevel (out.levels, selection);
  out.labels = out.labelsAtLevel (out.chosen_level);
  // Medoids of the chosen level: recompute costs within its clusters.
  const int k = out.levels[out.chosen_level].num_clusters;
  out.medoids.assign (static_cast<std::size_t> (k), -1);
  std::vector<std::vector<int>> chosen (static_cast<std::size_t> (k));
  for (int i = 0; i < n; ++i)
    chosen[out.labels[i]].push_back (i);
  for (int c = 0; c < k; ++c) {
    double best = std::numeric_limits<double>::infinity();
    for (int j : chosen[c]) {
      double s = 0.0;
      for (int i : chosen[c])
        s += D (i, j);
      if (s < best) {
        best = s;
        out.medoids[c] = j;
      }
    }
  }
  return out;
}
} // namespace live_cluster
} // namespace pcl
