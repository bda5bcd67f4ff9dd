/*
 * pcl_live_cluster - live feature clustering with appearance and 3D geometry.
 *
 * Appearance descriptor of Angeli & Davison, "Live Feature Clustering in Video
 * Using Appearance and 3D Geometry", BMVC 2010, section 2.1: a 1D RGB
 * histogram (channels concatenated, 16 bins each) over the 15x15 patch around
 * the feature, compared with the chi-squared distance.
 */
#pragma once

#include <Eigen/Core>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>

namespace pcl {
namespace live_cluster {
/** \brief Row-major matrix of per-feature histograms, one feature per row. */
using HistogramMatrix =
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/** \brief Parameters of the colour-histogram descriptor (paper, section 2.1). */
struct HistogramParameters {
  /** Side of the square patch around the feature, in pixels (paper: 15; odd). */
  int patch_size = 15;
  /** Bins per colour channel; the histogram has 3 x bins entries (paper: 16). */
  int bins_per_channel = 16;

  /** \brief Number of entries of one histogram. */
  int
  size () const
  {
    return 3 * bins_per_channel;
  }
  /** \brief True when the values can describe a patch. */
  bool
  valid () const
  {
    return patch_size >= 1 && bins_per_channel >= 1 && bins_per_channel <= 256;
  }
};

/** \brief Adds the pixels of the patch centred on (u, v) to \a hist (3 x bins,
 * R then G then B), reading colours through \a pixel (x, y, r, g, b) for each
 * pixel inside [0, width) x [0, height). Pixels of the patch outside the
 * image are left out (the patch is clipped).
 * \return the number of pixels counted; 0 when the patch misses the image.
 */
template <typename PixelFn>
int
accumulatePatch (int u,
                 int v,
                 int width,
                 int height,
                 const HistogramParameters& params,
                 PixelFn&& pixel,
                 float* hist)
{
  const int half = params.patch_size / 2;
  const int x0 = std::max (0, u - half),
            x1 = std::min (width - 1, u - half + params.patch_size - 1);
  const int y0 = std::max (0, v - half),
            y1 = std::min (height - 1, v - half + params.patch_size - 1);
  const int bins = params.bins_per_channel;
  int count = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      std::uint8_t r, g, b;
      pixel (x, y, r, g, b);
      hist[r * bins / 256] += 1.0f;
      hist[bins + g * bins / 256] += 1.0f;
      hist[2 * bins + b * bins / 256] += 1.0f;
      ++count;
    }
  return count;
}

/** \brief Histogram of a single colour: what appearance means for a feature
 * without image patch (sparse cloud without image, or a feature that projects
 * outside the image). Adds one count per channel to \a hist.
 */
void
accumulateColour (std::uint8_t r,
                  std::uint8_t g,
                  std::uint8_t b,
                  const HistogramParameters& params,
                  float* hist);

/** \brief Histogram of the patch of an 8-bit BGR image (OpenCV's channel
 * order) centred on pixel (u, v). \return pixels counted (0: outside). */
int
accumulateImagePatch (
    const cv::Mat& bgr, int u, int v, const HistogramParameters& params, float* hist);

/** \brief Scales every row of \a hists to sum 1 (rows summing to 0 stay 0). */
void
normalizeHistograms (HistogramMatrix& hists);

/** \brief Chi-squared distance between two L1-normalised histograms:
 * 0.5 * sum over bins with a + b > 0 of (a - b)^2 / (a + b); in [0, 1].
 */
float
chiSquaredDistance (const float* a, const float* b, int size);

/** \brief Symmetric matrix of chi-squared distances between all rows of
 * \a hists (zero diagonal), computed once for all pairs, into \a out
 * (n x n, storage owned by the caller so that it can be reused).
 */
void
chiSquaredDistanceMatrix (const HistogramMatrix& hists,
                          Eigen::Ref<Eigen::MatrixXf> out);

/** \brief As above, into a new matrix. */
Eigen::MatrixXf
chiSquaredDistanceMatrix (const HistogramMatrix& hists);

} // namespace live_cluster
} // namespace pcl
