#include <pcl_live_cluster/keyframe/feature_similarity.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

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
  // sqrt is monotonic: the range of dGeom comes from the extremes of dGeom^2.
  const auto geom = pairExtremes (d_geom2);
  out.sigma_geom =
      params.sigma_geom > 0.0f
          ? params.sigma_geom
          : params.sigma_fraction * (std::sqrt (geom.second) - std::sqrt (geom.first));
  const float w_rgb =
      out.sigma_rgb > 0.0f ? 1.0f / (out.sigma_rgb * out.sigma_rgb) : 0.0f;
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
