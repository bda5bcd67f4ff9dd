#include <pcl_live_cluster/keyframe/feature_similarity.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace pcl {
namespace live_cluster {
namespace {
// Smallest and largest m(i, j) over the pairs i < j (0, 0 without pairs).
std::pair<float, float>
pairExtremes (const Eigen::Ref<const Eigen::MatrixXf>& m)
{
  if (m.rows() < 2)
    return {0.0f, 0.0f};
  float lo = std::numeric_limits<float>::infinity();
  float hi = -lo;
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    const Eigen::Index count = m.rows() - j - 1;
    if (count <= 0)
      break;
    const auto tail = m.col (j).tail (count);
    lo = std::min (lo, tail.minCoeff());
    hi = std::max (hi, tail.maxCoeff());
  }
  return {lo, hi};
}

// dGeom from each feature to its k-th nearest other feature (k clamped to
// n - 1), from the squared distances of Eq. 1.
Eigen::VectorXf
neighbourDistances (const Eigen::Ref<const Eigen::MatrixXf>& d_geom2, int k)
{
  const Eigen::Index n = d_geom2.rows();
  Eigen::VectorXf out = Eigen::VectorXf::Zero (n);
  if (n < 2)
    return out;
  const Eigen::Index kth = std::min<Eigen::Index> (std::max (k, 1), n - 1);
  std::vector<float> column (static_cast<std::size_t> (n));
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::Map<Eigen::VectorXf> (column.data(), n) = d_geom2.col (j);
    // The feature itself (0 on the diagonal) is the 0-th.
    column[static_cast<std::size_t> (j)] = -1.0f;
    std::nth_element (column.begin(), column.begin() + kth, column.end());
    out (j) = std::sqrt (std::max (column[static_cast<std::size_t> (kth)], 0.0f));
  }
  return out;
}

// The q quantile of v (nearest rank).
float
quantile (Eigen::VectorXf v, float q)
{
  if (v.size() == 0)
    return 0.0f;
  const auto rank = static_cast<Eigen::Index> (
      std::lround (std::clamp (q, 0.0f, 1.0f) * static_cast<float> (v.size() - 1)));
  std::nth_element (v.data(), v.data() + rank, v.data() + v.size());
  return v (rank);
}
} // namespace

void
similarityFromDistance (const Eigen::Ref<const Eigen::MatrixXf>& distance,
                        Eigen::Ref<Eigen::MatrixXf> similarity)
{
  // exp(-69.0776) = 1e-30: the products D x S of the medoid-shift cost stay normal
  // floats.
  constexpr float kMaxDistance = 69.0776f;
  similarity = (distance.array() > kMaxDistance)
                   .select (0.0f, (-distance.array().min (kMaxDistance)).exp())
                   .matrix();
}

SimilarityScales
computePairwiseSimilarity (const Eigen::Ref<const Eigen::MatrixXf>& d_rgb,
                           const Eigen::Ref<const Eigen::MatrixXf>& d_geom2,
                           const SimilarityParameters& params,
                           Eigen::Ref<Eigen::MatrixXf> distance,
                           Eigen::Ref<Eigen::MatrixXf> similarity)
{
  SimilarityScales out;
  const auto rgb = pairExtremes (d_rgb);
  out.sigma_rgb = params.sigma_fraction * (rgb.second - rgb.first);
  const float w_rgb =
      out.sigma_rgb > 0.0f ? 1.0f / (out.sigma_rgb * out.sigma_rgb) : 0.0f;
  const bool neighbours = params.sigma_geom <= 0.0f && params.geom_neighbours > 0;
  if (neighbours && params.geom_local_scale) {
    // sigma_i = factor x the feature's k-th neighbour distance; a feature whose
    // k-th neighbour coincides with it (duplicated points) takes the median.
    Eigen::VectorXf local = params.geom_neighbour_factor *
                            neighbourDistances (d_geom2, params.geom_neighbours);
    out.sigma_geom = quantile (local, 0.5f);
    if (out.sigma_geom > 0.0f) {
      local = (local.array() > 0.0f).select (local, out.sigma_geom);
      const Eigen::VectorXf inv = local.cwiseInverse();
      // Written column by column: distance may alias d_geom2.
      for (Eigen::Index j = 0; j < distance.cols(); ++j)
        distance.col (j) =
            w_rgb * d_rgb.col (j).array().square().matrix() +
            (params.alpha * inv (j)) * (inv.array() * d_geom2.col (j).array()).matrix();
      distance.diagonal().setZero();
      similarityFromDistance (distance, similarity);
      return out;
    }
  }
  else if (neighbours)
    out.sigma_geom = params.geom_neighbour_factor *
                     quantile (neighbourDistances (d_geom2, params.geom_neighbours),
                               params.geom_neighbour_quantile);
  else {
    // sqrt is monotonic: the range of dGeom comes from the extremes of dGeom^2.
    const auto geom = pairExtremes (d_geom2);
    out.sigma_geom = params.sigma_geom > 0.0f
                         ? params.sigma_geom
                         : params.sigma_fraction *
                               (std::sqrt (geom.second) - std::sqrt (geom.first));
  }
  const float w_geom =
      out.sigma_geom > 0.0f ? params.alpha / (out.sigma_geom * out.sigma_geom) : 0.0f;
  distance = w_rgb * d_rgb.array().square().matrix() + w_geom * d_geom2;
  distance.diagonal().setZero();
  similarityFromDistance (distance, similarity);
  return out;
}

PairwiseSimilarity
computePairwiseSimilarity (const Eigen::MatrixXf& d_rgb,
                           const Eigen::MatrixXf& d_geom2,
                           const SimilarityParameters& params)
{
  PairwiseSimilarity out;
  out.distance.resize (d_rgb.rows(), d_rgb.cols());
  out.similarity.resize (d_rgb.rows(), d_rgb.cols());
  const SimilarityScales s =
      computePairwiseSimilarity (d_rgb, d_geom2, params, out.distance, out.similarity);
  out.sigma_rgb = s.sigma_rgb;
  out.sigma_geom = s.sigma_geom;
  return out;
}
} // namespace live_cluster
} // namespace pcl
