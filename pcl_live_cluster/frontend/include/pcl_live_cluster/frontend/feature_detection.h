/*
 * pcl_live_cluster - feature detection on organized RGB-D clouds: what the
 * keyframe app and the evaluation use when a cloud comes without features.
 */
#pragma once

#include <pcl/common/point_tests.h>
#include <pcl/point_cloud.h>
#include <pcl/types.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace pcl {
namespace live_cluster {
/** \brief Parameters of cv::goodFeaturesToTrack as the paper-faithful
 * cross-check uses them (300 features, quality 0.01, 7 px apart). */
struct FeatureDetectionParameters {
  /** Largest number of features (default 300, the paper's typical keyframe). */
  int max_features = 300;
  /** Minimal accepted corner quality relative to the best one (default
   * 0.01, unitless; the paper does not give its detector's settings). */
  double quality_level = 0.01;
  /** Minimal distance between features (default 7, pixels). */
  double min_distance = 7.0;
  /** Margin to the image border (default 7, pixels: keeps the paper's
   * 15x15 patch inside). */
  int border = 7;
};

/** \brief Shi-Tomasi corners of an 8-bit grey image: the selection of
 * cv::goodFeaturesToTrack (minimum eigenvalue of the structure tensor over
 * 3x3 blocks of 3x3 Sobel derivatives; local maxima above \a quality_level
 * of the strongest one inside \a mask; strongest first, none closer than
 * \a min_distance pixels to a stronger one; at most \a max_corners, 0 or
 * less for no limit), in one pass over the image.
 *
 * Why not cv::goodFeaturesToTrack itself: Debian's OpenCV 4.6 runs its
 * floating-point box filter and structure tensor without SIMD, 10 ms of a
 * 640x480 frame on this machine, half the 20 ms budget of a dense keyframe.
 * Here the derivatives are cv::Sobel's 16-bit ones and the block sums exact
 * integers, so the eigenvalues differ from OpenCV's only by its float
 * rounding; the corners are the same up to near-ties
 * (test FeatureDetection.SameCornersAsGoodFeaturesToTrack).
 * \param[in] gray CV_8UC1 image
 * \param[in] mask CV_8UC1 of the image's size (non-zero: allowed), or empty
 * \return integer pixel positions, strongest first; none for an empty or
 * non-8-bit image or a mask of another size */
std::vector<cv::Point2f>
shiTomasiCorners (const cv::Mat& gray,
                  const cv::Mat& mask,
                  int max_corners,
                  double quality_level,
                  double min_distance);

/** \brief Shi-Tomasi corners of a grey image (shiTomasiCorners), only where
 * \a mask (CV_8U, may be empty) is non-zero and at least params.border pixels
 * from the border; returned as pixel positions, strongest first (none
 * unless \a gray is CV_8UC1). */
std::vector<cv::Point>
detectImageFeatures (const cv::Mat& gray,
                     const cv::Mat& mask,
                     const FeatureDetectionParameters& params);

/** \brief The colours of an organized cloud as an 8-bit BGR image. */
template <typename PointT>
cv::Mat
organizedCloudToImage (const pcl::PointCloud<PointT>& cloud)
{
  cv::Mat bgr (
      static_cast<int> (cloud.height), static_cast<int> (cloud.width), CV_8UC3);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      const PointT& p = cloud (u, v);
      bgr.at<cv::Vec3b> (v, u) = cv::Vec3b (p.b, p.g, p.r);
    }
  return bgr;
}

/** \brief Detects features on the image of an organized cloud, on points
 * with finite coordinates only; returns their cloud indices. An unorganized
 * cloud has no image: returns none. */
template <typename PointT>
pcl::Indices
detectOrganizedFeatures (const pcl::PointCloud<PointT>& cloud,
                         const FeatureDetectionParameters& params)
{
  pcl::Indices out;
  if (cloud.height <= 1 || cloud.width * cloud.height != cloud.size())
    return out;
  // Grey image and mask in one pass over the cloud (a BGR image and
  // cv::cvtColor took two passes and 5 ms of a 640x480 frame), with
  // cv::cvtColor's fixed-point weights for 8 bits, 4899, 9617, 1868 (0.299,
  // 0.587, 0.114 x 2^14), rounded: OpenCV's vector code differs by one
  // level on 2 pixels in 10^4 of the mOSD scenes, which moved 4 of their
  // 8187 features.
  const int width = static_cast<int> (cloud.width),
            height = static_cast<int> (cloud.height);
  cv::Mat gray (height, width, CV_8U), mask (height, width, CV_8U);
  for (int v = 0; v < height; ++v) {
    const PointT* row = &cloud[static_cast<std::size_t> (v) * width];
    std::uint8_t* g = gray.ptr<std::uint8_t> (v);
    std::uint8_t* m = mask.ptr<std::uint8_t> (v);
    for (int u = 0; u < width; ++u) {
      const PointT& p = row[u];
      g[u] = static_cast<std::uint8_t> (
          (p.r * 4899 + p.g * 9617 + p.b * 1868 + (1 << 13)) >> 14);
      m[u] = pcl::isXYZFinite (p) ? 255 : 0;
    }
  }
  for (const cv::Point& p : detectImageFeatures (gray, mask, params))
    out.push_back (static_cast<pcl::index_t> (p.y * width + p.x));
  return out;
}
} // namespace live_cluster
} // namespace pcl
