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

namespace pcl
{
namespace live_cluster
{
/** \brief Parameters of cv::goodFeaturesToTrack as the paper-faithful
  * cross-check uses them (300 features, quality 0.01, 7 px apart). */
struct FeatureDetectionParameters
{
  /** Largest number of features (default 300, the paper's typical keyframe). */
  int max_features = 300;
  /** Minimal accepted corner quality relative to the best one. */
  double quality_level = 0.01;
  /** Minimal distance between features, pixels. */
  double min_distance = 7.0;
  /** Margin to the image border, pixels: 7 keeps a 15x15 patch inside. */
  int border = 7;
};

/** \brief Shi-Tomasi corners of a grey image, only where \a mask (CV_8U,
  * may be empty) is non-zero and at least params.border pixels from the
  * border; returned as rounded pixel positions, strongest first. */
std::vector<cv::Point>
detectImageFeatures (const cv::Mat& gray, const cv::Mat& mask, const FeatureDetectionParameters& params);

/** \brief The colours of an organized cloud as an 8-bit BGR image. */
template <typename PointT> cv::Mat
organizedCloudToImage (const pcl::PointCloud<PointT>& cloud)
{
  cv::Mat bgr (static_cast<int> (cloud.height), static_cast<int> (cloud.width), CV_8UC3);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u)
    {
      const PointT& p = cloud (u, v);
      bgr.at<cv::Vec3b> (v, u) = cv::Vec3b (p.b, p.g, p.r);
    }
  return bgr;
}

/** \brief Detects features on the image of an organized cloud, on points
  * with finite coordinates only; returns their cloud indices. An unorganized
  * cloud has no image: returns none. */
template <typename PointT> pcl::Indices
detectOrganizedFeatures (const pcl::PointCloud<PointT>& cloud, const FeatureDetectionParameters& params)
{
  pcl::Indices out;
  if (cloud.height <= 1 || cloud.width * cloud.height != cloud.size ())
    return out;
  const cv::Mat bgr = organizedCloudToImage (cloud);
  cv::Mat mask (bgr.rows, bgr.cols, CV_8U);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u)
      mask.at<std::uint8_t> (v, u) = pcl::isXYZFinite (cloud (u, v)) ? 255 : 0;
  cv::Mat gray;
  cv::cvtColor (bgr, gray, cv::COLOR_BGR2GRAY);
  for (const cv::Point& p : detectImageFeatures (gray, mask, params))
    out.push_back (static_cast<pcl::index_t> (p.y * bgr.cols + p.x));
  return out;
}
} // namespace live_cluster
} // namespace pcl
