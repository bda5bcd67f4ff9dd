#include "image_file_check.h"

#include <opencv2/imgcodecs.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>

namespace pcl {
namespace live_cluster {
namespace detail {
cv::Mat
readImageNoThrow (const std::string& path, int flags)
{
  try {
    return cv::imread (path, flags);
  }
  catch (const cv::Exception&) {
    return cv::Mat();
  }
}

bool
writeImageNoThrow (const std::string& path, const cv::Mat& image)
{
  try {
    return cv::imwrite (path, image);
  }
  catch (const cv::Exception&) {
    return false;
  }
}

bool
imageFitsFile (const std::string& path, std::string& problem)
{
  std::ifstream in (path, std::ios::binary | std::ios::ate);
  if (!in)
    return true; // the decoder reports it
  const std::uint64_t file_size = static_cast<std::uint64_t> (in.tellg());
  std::uint8_t h[26] = {};
  in.seekg (0);
  in.read (reinterpret_cast<char*> (h), sizeof (h));
  // PNG signature, then the IHDR chunk (length 13).
  if (!in || std::memcmp (h, "\x89PNG\r\n\x1a\n", 8) != 0)
    return true;
  const auto be32 = [&h] (int at) {
    return static_cast<std::uint64_t> (h[at]) << 24 |
           static_cast<std::uint64_t> (h[at + 1]) << 16 |
           static_cast<std::uint64_t> (h[at + 2]) << 8 |
           static_cast<std::uint64_t> (h[at + 3]);
  };
  const std::uint64_t width = be32 (16), height = be32 (20), depth = h[24];
  int channels = 0;
  switch (h[25]) {
  case 0:
  case 3:
    channels = 1;
    break; // grey, palette index
  case 2:
    channels = 3;
    break;
  case 4:
    channels = 2;
    break;
  case 6:
    channels = 4;
    break;
  default:
    break;
  }
  const std::string size = std::to_string (width) + "x" + std::to_string (height);
  if (be32 (8) != 13 || std::memcmp (h + 12, "IHDR", 4) != 0 || width == 0 ||
      height == 0 || width > 0x7fffffffu || height > 0x7fffffffu || channels == 0 ||
      (depth != 1 && depth != 2 && depth != 4 && depth != 8 && depth != 16)) {
    problem = "not a valid PNG header (IHDR of " + size + " pixels, bit depth " +
              std::to_string (depth) + ", colour type " + std::to_string (h[25]) + ")";
    return false;
  }
  // The filtered rows libpng inflates: one filter byte per row.
  const std::uint64_t row =
      1 + (width * static_cast<std::uint64_t> (channels) * depth + 7) / 8;
  const std::uint64_t inflated = row * height; // < 2^31 x 2^35: no overflow
  if (inflated / 1032 > file_size) {
    problem = "the PNG header announces " + size + " pixels (" +
              std::to_string (inflated) + " bytes inflated), more than its " +
              std::to_string (file_size) + " bytes can hold";
    return false;
  }
  return true;
}
} // namespace detail
} // namespace live_cluster
} // namespace pcl
