#include <pcl_live_cluster/feature_detection.h>

#include <opencv2/imgproc.hpp>

namespace pcl
{
namespace live_cluster
{
std::vector<cv::Point>
detectImageFeatures (const cv::Mat& gray, const cv::Mat& mask, const FeatureDetectionParameters& params)
{
  std::vector<cv::Point> out;
  if (gray.empty () || params.max_features <= 0)
    return out;
  cv::Mat m = mask.empty () ? cv::Mat (gray.size (), CV_8U, cv::Scalar (255)) : mask.clone ();
  const int b = std::max (0, params.border);
  if (2 * b >= m.cols || 2 * b >= m.rows)
    return out;
  // Keep the whole patch inside the image.
  m.rowRange (0, b).setTo (0);
  m.rowRange (m.rows - b, m.rows).setTo (0);
  m.colRange (0, b).setTo (0);
  m.colRange (m.cols - b, m.cols).setTo (0);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack (gray, corners, params.max_features, params.quality_level, params.min_distance, m);
  for (const auto& c : corners)
  {
    const cv::Point p (cvRound (c.x), cvRound (c.y));
    if (p.x >= b && p.y >= b && p.x < m.cols - b && p.y < m.rows - b && m.at<std::uint8_t> (p) != 0)
      out.push_back (p);
  }
  return out;
}
} // namespace live_cluster
} // namespace pcl
