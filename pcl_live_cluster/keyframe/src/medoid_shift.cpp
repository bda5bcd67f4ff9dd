#include <cblas.h>
#include <pcl_live_cluster/keyframe/medoid_shift.h>

#include <algorithm>

namespace pcl {
namespace live_cluster {
MedoidShiftResult
medoidShift (const Eigen::Ref<const Eigen::MatrixXf>& D,
             const Eigen::Ref<const Eigen::MatrixXf>& S)
{
  Eigen::MatrixXf cost (D.rows(), D.rows());
  return medoidShift (D, S, cost);
}

MedoidShiftResult
medoidShift (const Eigen::Ref<const Eigen::MatrixXf>& D,
             const Eigen::Ref<const Eigen::MatrixXf>& S,
             Eigen::Ref<Eigen::MatrixXf> cost)
{
  const Eigen::Index n = D.rows();
  // cost(j, i) = sum_k D(j, k) S(k, i): column i holds the candidates for i.
  if (n > 0)
    cblas_sgemm (CblasColMajor,
                 CblasNoTrans,
                 CblasNoTrans,
                 static_cast<int> (n),
                 static_cast<int> (n),
                 static_cast<int> (n),
                 1.0f,
                 D.data(),
                 static_cast<int> (D.outerStride()),
                 S.data(),
                 static_cast<int> (S.outerStride()),
                 0.0f,
                 cost.data(),
                 static_cast<int> (cost.outerStride()));
  std::vector<int> successors (static_cast<std::size_t> (n));
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Index best = 0;
    cost.col (i).minCoeff (&best); // first minimum: the smaller index wins ties
    successors[static_cast<std::size_t> (i)] = static_cast<int> (best);
  }
  return medoidShiftFromSuccessors (successors);
}

MedoidShiftResult
medoidShiftFromSuccessors (const std::vector<int>& successors)
{
  const int n = static_cast<int> (successors.size());
  MedoidShiftResult out;
  out.successors = successors;
  std::vector<int> mode_of (static_cast<std::size_t> (n), -1);
  std::vector<int> seen_in (static_cast<std::size_t> (n), -1);
  std::vector<int> path;
  for (int start = 0; start < n; ++start) {
    if (mode_of[start] >= 0)
      continue;
    path.clear();
    int p = start;
    while (mode_of[p] < 0 && seen_in[p] != start) {
      seen_in[p] = start;
      path.push_back (p);
      p = successors[p];
    }
    int mode;
    if (mode_of[p] >= 0)
      mode = mode_of[p];
    else {
      // p is on a cycle of this walk (a fixed point is a cycle of length 1).
      const auto cycle_begin = std::find (path.begin(), path.end(), p);
      mode = *std::min_element (cycle_begin, path.end());
    }
    for (int q : path)
      mode_of[q] = mode;
  }
  for (int i = 0; i < n; ++i)
    if (mode_of[i] == i)
      out.modes.push_back (i);
  std::vector<int> label_of_mode (static_cast<std::size_t> (n), -1);
  for (std::size_t c = 0; c < out.modes.size(); ++c)
    label_of_mode[out.modes[c]] = static_cast<int> (c);
  out.labels.resize (static_cast<std::size_t> (n));
  for (int i = 0; i < n; ++i)
    out.labels[i] = label_of_mode[mode_of[i]];
  return out;
}
} // namespace live_cluster
} // namespace pcl
