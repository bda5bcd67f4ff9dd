// Reading and checking instance masks, and explicit instantiations of
// MaskKeyframeSegmenter for the common point types; others: define
// PCL_NO_PRECOMPILE.
#include <pcl/point_types.h>

#include <opencv2/imgcodecs.hpp>

#include "image_file_check.h"
#include <pcl_live_cluster/frontend/impl/mask_keyframe_segmenter.hpp>
#include <pcl_live_cluster/frontend/mask_keyframe_segmenter.h>

#include <filesystem>
#include <sstream>

namespace pcl {
namespace live_cluster {
bool
checkInstanceMask (const cv::Mat& mask, int width, int height, std::string* problem)
{
  std::ostringstream s;
  if (mask.empty())
    s << "the mask is empty";
  else if (mask.type() != CV_16UC1) {
    s << "the mask is not a 16-bit single-channel image (";
    if (mask.depth() == CV_8U)
      s << "8-bit";
    else if (mask.depth() == CV_16U)
      s << "16-bit";
    else
      s << "depth code " << mask.depth();
    s << ", " << mask.channels() << " channel" << (mask.channels() == 1 ? "" : "s")
      << "): instance masks are 16-bit PNGs, 0 = no instance";
  }
  else if (width > 0 && height > 0 && (mask.cols != width || mask.rows != height))
    s << "the mask is " << mask.cols << "x" << mask.rows << " but the frame is "
      << width << "x" << height;
  if (problem)
    *problem = s.str();
  return s.str().empty();
}

bool
readInstanceMask (
    const std::string& path, int width, int height, cv::Mat& mask, std::string* error)
{
  mask.release();
  const auto fail = [error] (const std::string& message) {
    if (error)
      *error = message;
    return false;
  };
  std::error_code ec;
  if (!std::filesystem::exists (path, ec)) {
    return fail (path + ": no instance mask for this frame (file missing)");
  }
  std::string why;
  if (!detail::imageFitsFile (path, why)) {
    return fail (path + ": unreadable instance mask (" + why + ")");
  }
  cv::Mat m;
  try {
    m = cv::imread (path, cv::IMREAD_UNCHANGED);
  }
  catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty()) {
    return fail (path + ": unreadable instance mask (not an image OpenCV can decode)");
  }
  if (!checkInstanceMask (m, width, height, &why))
    return fail (path + ": " + why);
  mask = m;
  if (error)
    error->clear();
  return true;
}
} // namespace live_cluster
} // namespace pcl

PCL_INSTANTIATE_MaskKeyframeSegmenter (pcl::PointXYZ)
    PCL_INSTANTIATE_MaskKeyframeSegmenter (pcl::PointXYZRGB)
        PCL_INSTANTIATE_MaskKeyframeSegmenter (pcl::PointXYZRGBA)
            PCL_INSTANTIATE_MaskKeyframeSegmenter (pcl::PointXYZRGBL)
