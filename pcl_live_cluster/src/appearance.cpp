#include <pcl_live_cluster/appearance.h>

namespace pcl
{
namespace live_cluster
{
void
accumulateColour (std::uint8_t r, std::uint8_t g, std::uint8_t b,
                  const HistogramParameters& params, float* hist)
{
  const int bins = params.bins_per_channel;
  hist[r * bins / 256] += 1.0f;
  hist[bins + g * bins / 256] += 1.0f;
  hist[2 * bins + b * bins / 256] += 1.0f;
}

int
accumulateImagePatch (const cv::Mat& bgr, int u, int v, const HistogramParameters& params,
                      float* hist)
{
  if (bgr.empty () || bgr.type () != CV_8UC3)
    return 0;
  return accumulatePatch (u, v, bgr.cols, bgr.rows, params,
                          [&bgr] (int x, int y, std::uint8_t& r, std::uint8_t& g, std::uint8_t& b)
                          {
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
  for (Eigen::Index i = 0; i < hists.rows (); ++i)
  {
    const float sum = hists.row (i).sum ();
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
  for (int k = 0; k < size; ++k)
  {
    const float d = a[k] - b[k];
    sum += d * d / (a[k] + b[k] + 1e-30f);
  }
  return 0.5f * sum;
}

Eigen::MatrixXf
chiSquaredDistanceMatrix (const HistogramMatrix& hists)
{
  const Eigen::Index n = hists.rows ();
  const int size = static_cast<int> (hists.cols ());
  Eigen::MatrixXf d = Eigen::MatrixXf::Zero (n, n);
  for (Eigen::Index j = 0; j < n; ++j)
  {
    const float* hj = hists.row (j).data ();
    for (Eigen::Index i = j + 1; i < n; ++i)
    {
      const float v = chiSquaredDistance (hists.row (i).data (), hj, size);
      d (i, j) = v;
      d (j, i) = v;
    }
  }
  return d;
}
} // namespace live_cluster
} // namespace pcl
