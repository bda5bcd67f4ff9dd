#include <opencv2/imgproc.hpp>

#include <pcl_live_cluster/frontend/feature_detection.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pcl {
namespace live_cluster {
namespace {
// Index of row or column i of an n-long axis under OpenCV's BORDER_REFLECT_101
// (the border cv::cornerMinEigenVal uses for its block sums).
inline int
reflect101 (int i, int n)
{
  if (n == 1)
    return 0;
  if (i < 0)
    return -i;
  if (i >= n)
    return 2 * n - 2 - i;
  return i;
}

// Minimum eigenvalue of the 2x2 structure tensor summed over 3x3 blocks, per
// pixel, up to a constant factor (cv::cornerMinEigenVal (gray, eig, 3, 3)
// scales the derivatives by 1 / (4 x 3 x 255); only ratios and order matter).
void
minEigenValues (const cv::Mat& gray, cv::Mat& eig)
{
  const int rows = gray.rows, cols = gray.cols;
  cv::Mat dx, dy;
  cv::Sobel (gray, dx, CV_16S, 1, 0, 3, 1.0, 0.0, cv::BORDER_REFLECT_101);
  cv::Sobel (gray, dy, CV_16S, 0, 1, 3, 1.0, 0.0, cv::BORDER_REFLECT_101);
  eig.create (rows, cols, CV_32F);
  // Column sums over three rows of dx^2, dx dy, dy^2, exact in 32 bits
  // (|d| <= 1020, so a 3x3 sum is below 10^7); one padded row per product.
  std::vector<std::int32_t> cxx (static_cast<std::size_t> (cols) + 2), cxy (cxx.size()),
      cyy (cxx.size());
  for (int y = 0; y < rows; ++y) {
    const std::int16_t* x0 = dx.ptr<std::int16_t> (reflect101 (y - 1, rows));
    const std::int16_t* x1 = dx.ptr<std::int16_t> (y);
    const std::int16_t* x2 = dx.ptr<std::int16_t> (reflect101 (y + 1, rows));
    const std::int16_t* y0 = dy.ptr<std::int16_t> (reflect101 (y - 1, rows));
    const std::int16_t* y1 = dy.ptr<std::int16_t> (y);
    const std::int16_t* y2 = dy.ptr<std::int16_t> (reflect101 (y + 1, rows));
    std::int32_t* sxx = cxx.data() + 1;
    std::int32_t* sxy = cxy.data() + 1;
    std::int32_t* syy = cyy.data() + 1;
    for (int x = 0; x < cols; ++x) {
      const std::int32_t a0 = x0[x], a1 = x1[x], a2 = x2[x], b0 = y0[x], b1 = y1[x],
                         b2 = y2[x];
      sxx[x] = a0 * a0 + a1 * a1 + a2 * a2;
      sxy[x] = a0 * b0 + a1 * b1 + a2 * b2;
      syy[x] = b0 * b0 + b1 * b1 + b2 * b2;
    }
    const int left = reflect101 (-1, cols), right = reflect101 (cols, cols);
    sxx[-1] = sxx[left], sxy[-1] = sxy[left], syy[-1] = syy[left];
    sxx[cols] = sxx[right], sxy[cols] = sxy[right], syy[cols] = syy[right];
    float* e = eig.ptr<float> (y);
    for (int x = 0; x < cols; ++x) {
      const float a = 0.5f * static_cast<float> (sxx[x - 1] + sxx[x] + sxx[x + 1]);
      const float b = static_cast<float> (sxy[x - 1] + sxy[x] + sxy[x + 1]);
      const float c = 0.5f * static_cast<float> (syy[x - 1] + syy[x] + syy[x + 1]);
      e[x] = (a + c) - std::sqrt ((a - c) * (a - c) + b * b);
    }
  }
}
} // namespace

std::vector<cv::Point2f>
shiTomasiCorners (const cv::Mat& gray,
                  const cv::Mat& mask,
                  int max_corners,
                  double quality_level,
                  double min_distance)
{
  std::vector<cv::Point2f> corners;
  if (gray.empty() || gray.type() != CV_8UC1 ||
      (!mask.empty() && (mask.size() != gray.size() || mask.type() != CV_8UC1)))
    return corners;
  const int rows = gray.rows, cols = gray.cols;
  cv::Mat eig;
  minEigenValues (gray, eig);
  double max_value = 0.0;
  cv::minMaxLoc (eig, nullptr, &max_value, nullptr, nullptr, mask);
  const float threshold = static_cast<float> (max_value * quality_level);

  // Candidates: strictly above the threshold (THRESH_TOZERO), the maximum of
  // their 3x3 neighbourhood (cv::dilate), not on the outermost pixels.
  struct Candidate {
    float value;
    int offset;
  };
  std::vector<Candidate> candidates;
  // Flags first, without branches (a third of the pixels pass the threshold,
  // so a branch per pixel mispredicts), then the rare candidates.
  std::vector<std::uint8_t> flags (static_cast<std::size_t> (cols), 0);
  for (int y = 1; y < rows - 1; ++y) {
    const float* above = eig.ptr<float> (y - 1);
    const float* row = eig.ptr<float> (y);
    const float* below = eig.ptr<float> (y + 1);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t> (y);
    for (int x = 1; x < cols - 1; ++x) {
      const float v = row[x];
      flags[x] = (v > threshold) & (v != 0.0f) & (v >= row[x - 1]) & (v >= row[x + 1]) &
                 (v >= above[x - 1]) & (v >= above[x]) & (v >= above[x + 1]) &
                 (v >= below[x - 1]) & (v >= below[x]) & (v >= below[x + 1]);
    }
    for (int x = 1; x < cols - 1; ++x)
      if (flags[x] && (!m || m[x] != 0))
        candidates.push_back ({row[x], y * cols + x});
  }
  // Strongest first; ties to the later pixel, as OpenCV's greaterThanPtr.
  std::sort (candidates.begin(),
             candidates.end(),
             [] (const Candidate& a, const Candidate& b) {
               return a.value != b.value ? a.value > b.value : a.offset > b.offset;
             });

  const std::size_t limit =
      max_corners > 0 ? static_cast<std::size_t> (max_corners) : candidates.size();
  if (min_distance < 1.0) {
    for (std::size_t i = 0; i < candidates.size() && corners.size() < limit; ++i)
      corners.emplace_back (static_cast<float> (candidates[i].offset % cols),
                            static_cast<float> (candidates[i].offset / cols));
    return corners;
  }
  // A grid of min_distance cells: a corner's rivals are in its 3x3 cells.
  const int cell = cvRound (min_distance);
  const int grid_w = (cols + cell - 1) / cell, grid_h = (rows + cell - 1) / cell;
  std::vector<std::vector<cv::Point2f>> grid (static_cast<std::size_t> (grid_w) *
                                              grid_h);
  const double min_sq = min_distance * min_distance;
  for (const Candidate& c : candidates) {
    const int x = c.offset % cols, y = c.offset / cols;
    const int gx = x / cell, gy = y / cell;
    bool good = true;
    for (int yy = std::max (0, gy - 1); good && yy <= std::min (grid_h - 1, gy + 1);
         ++yy)
      for (int xx = std::max (0, gx - 1); good && xx <= std::min (grid_w - 1, gx + 1);
           ++xx)
        for (const cv::Point2f& q : grid[static_cast<std::size_t> (yy) * grid_w + xx]) {
          const float ddx = static_cast<float> (x) - q.x,
                      ddy = static_cast<float> (y) - q.y;
          if (ddx * ddx + ddy * ddy < min_sq) {
            good = false;
            break;
          }
        }
    if (!good)
      continue;
    const cv::Point2f p (static_cast<float> (x), static_cast<float> (y));
    grid[static_cast<std::size_t> (gy) * grid_w + gx].push_back (p);
    corners.push_back (p);
    if (corners.size() >= limit)
      break;
  }
  return corners;
}

std::vector<cv::Point>
detectImageFeatures (const cv::Mat& gray,
                     const cv::Mat& mask,
                     const FeatureDetectionParameters& params)
{
  std::vector<cv::Point> out;
  if (gray.empty() || params.max_features <= 0)
    return out;
  cv::Mat m =
      mask.empty() ? cv::Mat (gray.size(), CV_8U, cv::Scalar (255)) : mask.clone();
  const int b = std::max (0, params.border);
  if (2 * b >= m.cols || 2 * b >= m.rows)
    return out;
  // Keep the whole patch inside the image.
  m.rowRange (0, b).setTo (0);
  m.rowRange (m.rows - b, m.rows).setTo (0);
  m.colRange (0, b).setTo (0);
  m.colRange (m.cols - b, m.cols).setTo (0);
  for (const auto& c : shiTomasiCorners (
           gray, m, params.max_features, params.quality_level, params.min_distance))
    out.emplace_back (cvRound (c.x), cvRound (c.y));
  return out;
}
} // namespace live_cluster
} // namespace pcl
