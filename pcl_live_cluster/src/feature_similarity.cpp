#include <pcl_live_cluster/feature_similarity.h>

#include <cmath>
#include <limits>

namespace pcl
{
namespace live_cluster
{
namespace
{
// Range (max - min) of f(m(i, j)) over the pairs i < j.
template <typename F> float
pairRange (const Eigen::MatrixXf& m, F&& f)
{
  float lo = std::numeric_limits<float>::infinity ();
  float hi = -lo;
  for (Eigen::Index j = 0; j < m.cols (); ++j)
    for (Eigen::Index i = j + 1; i < m.rows (); ++i)
    {
      const float v = f (m (i, j));
      lo = std::min (lo, v);
      hi = std::max (hi, v);
    }
  return hi > lo ? hi - lo : 0.0f;
}
} // namespace

PairwiseSimilarity
computePairwiseSimilarity (const Eigen::MatrixXf& d_rgb, const Eigen::MatrixXf& d_geom2,
                           const SimilarityParameters& params)
{
  PairwiseSimilarity out;
  out.sigma_rgb = params.sigma_fraction * pairRange (d_rgb, [] (float v) { return v; });
  out.sigma_geom = params.sigma_fraction * pairRange (d_geom2, [] (float v) { return std::sqrt (v); });
  const float w_rgb = out.sigma_rgb > 0.0f ? 1.0f / (out.sigma_rgb * out.sigma_rgb) : 0.0f;
  const float w_geom = out.sigma_geom > 0.0f ? params.alpha / (out.sigma_geom * out.sigma_geom) : 0.0f;
  out.distance = w_rgb * d_rgb.array ().square ().matrix () + w_geom * d_geom2;
  out.distance.diagonal ().setZero ();
  out.similarity = (-out.distance.array ()).exp ().matrix ();
  return out;
}
} // namespace live_cluster
} // namespace pcl
