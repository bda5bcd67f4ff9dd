#include <pcl_live_cluster/keyframe/appearance.h>

namespace pcl {
namespace live_cluster {
void
accumulateColour (std::uint8_t r,
                  std::uint8_t g,
                  std::uint8_t b,
                  const HistogramParameters& params,
                  float* hist)
{
  const int bins = params.bins_per_channel;
  hist[r * bins / 256] += 1.0f;
  hist[bins + g * bins / 256] += 1.0f;
  hist[2 * bins + b * bins / 256] += 1.0f;
}

int
accumulateImagePatch (
    const cv::Mat& bgr, int u, int v, const HistogramParameters& params, float* hist)
{
  if (bgr.empty() || bgr.type() != CV_8UC3)
    return 0;
  return accumulatePatch (
      u,
      v,
      bgr.cols,
      bgr.rows,
      params,
      [&bgr] (int x, int y, std::uint8_t& r, std::uint8_t& g, std::uint8_t& b) {
        const cv::Vec3b& p = bgr.at<cv::Vec3b> (y, x);
        b = p[0];
        g = p[1];
        r = p[2];
      },
      hist);
}

void
normalizeHistograms (HistogramMatrix& hists)
{
  for (Eigen::Index i = 0; i < hists.rows(); ++i) {
    const float sum = hists.row (i).sum();
    if (sum > 0.0f)
      hists.row (i) /= sum;
  }
}

float
chiSquaredDistance (const float* a, const float* b, int size)
{
  // a + b > 0 in every bin that matters; the tiny offset makes empty bins
  // contribute 0 / tiny = 0 without a branch, so the loop vectorises.
  float sum = 0.0f;
  for (int k = 0; k < size; ++k) {
    const float d = a[k] - b[k];
    sum += d * d / (a[k] + b[k] + 1e-30f);
  }
  return 0.5f * sum;
}

Eigen::MatrixXf
chiSquaredDistanceMatrix (const HistogramMatrix& hists)
{
  Eigen::MatrixXf d (hists.rows(), hists.rows());
  chiSquaredDistanceMatrix (hists, d);
  return d;
}

void
chiSquaredDistanceMatrix (const HistogramMatrix& hists, Eigen::Ref<Eigen::MatrixXf> d)
{
  const Eigen::Index n = hists.rows();
  const Eigen::Index size = hists.cols();
  // Column-major copy: bin k of every feature is contiguous, so for a fixed i
  // the loop over j is element-wise and vectorises; each entry still sums its
  // bins in the same order, so the result does not depend on the vector width.
  const Eigen::MatrixXf by_bin = hists;
  d.setZero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index first = i + 1, count = n - first;
    if (count <= 0)
      break;
    float* __restrict out = d.col (i).data() + first;
    for (Eigen::Index k = 0; k < size; ++k) {
      const float a = by_bin (i, k);
      const float* __restrict b = by_bin.col (k).data() + first;
      for (Eigen::Index j = 0; j < count; ++j) {
        const float diff = a - b[j];
        out[j] += diff * diff / (a + b[j] + 1e-30f);
      }
    }
    for (Eigen::Index j = 0; j < count; ++j)
      out[j] *= 0.5f;
  }
  d.triangularView<Eigen::StrictlyUpper>() = d.transpose();
}
} // namespace live_cluster
} // namespace pcl
