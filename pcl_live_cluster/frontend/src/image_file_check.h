/*
 * pcl_live_cluster - internal: an image file's header checked against its
 * size before the decoder allocates what the header announces.
 */
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace pcl {
namespace live_cluster {
namespace detail {
/** \brief False, with the reason in \a problem, for a PNG whose IHDR announces
 * more pixels than its bytes can hold: cv::imread allocates width x height
 * before it decodes, and deflate expands at most 1032:1, so a 100-byte file
 * announcing 60000 x 60000 pixels cannot be a valid image. Other formats
 * pass (OpenCV's own limit of 2^30 pixels then applies). */
bool
imageFitsFile (const std::string& path, std::string& problem);

/** \brief cv::imread that never throws: an image OpenCV throws on (a
 * corrupt file, too many pixels) reads as empty, as an undecodable one does.
 * No exception crosses the library's API. */
cv::Mat
readImageNoThrow (const std::string& path, int flags);

/** \brief cv::imwrite that never throws: false where OpenCV throws (no
 * encoder for the extension, an image it cannot encode). */
bool
writeImageNoThrow (const std::string& path, const cv::Mat& image);
} // namespace detail
} // namespace live_cluster
} // namespace pcl
