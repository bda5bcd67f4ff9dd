#include <pcl_live_cluster/keyframe_io.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <exception>
#include <sstream>
#include <sys/stat.h>

namespace pcl
{
namespace live_cluster
{
bool
loadKeyframePCD (const std::string& path, pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                 KeyframeFileInfo& info, std::string& error)
{
  info = KeyframeFileInfo ();
  struct stat st;
  if (::stat (path.c_str (), &st) != 0)
  {
    error = path + ": no such file";
    return false;
  }
  if (!S_ISREG (st.st_mode))
  {
    error = path + ": not a regular file";
    return false;
  }
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  try
  {
    // Validate the header before reading: PCL 1.13's reader dereferences
    // missing fields and reads past short binary data.
    pcl::PCDReader reader;
    int pcd_version = 0, data_type = 0;
    unsigned int data_idx = 0;
    pcl::PCLPointCloud2 header;
    const auto level = pcl::console::getVerbosityLevel ();
    pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
    const int rc = reader.readHeader (path, header, origin, orientation, pcd_version, data_type, data_idx);
    pcl::console::setVerbosityLevel (level);
    if (rc < 0 || header.fields.empty ())
    {
      error = path + ": not a PCD file (no valid header with FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, POINTS, DATA)";
      return false;
    }
    const std::uint64_t points = static_cast<std::uint64_t> (header.width) * header.height;
    if (data_type == 1 &&
        static_cast<std::uint64_t> (st.st_size) < data_idx + points * static_cast<std::uint64_t> (header.point_step))
    {
      error = path + ": truncated binary data (" + std::to_string (st.st_size) + " bytes, header announces " +
              std::to_string (points) + " points of " + std::to_string (header.point_step) + " bytes)";
      return false;
    }
    if (data_type == 2 && static_cast<std::uint64_t> (st.st_size) < data_idx + 8u)
    {
      error = path + ": truncated compressed data";
      return false;
    }
    if (reader.read (path, blob, origin, orientation, pcd_version) < 0)
    {
      error = path + ": not a readable PCD file (bad header, truncated or corrupt data)";
      return false;
    }
  }
  catch (const std::exception& e)
  {
    error = path + ": not a readable PCD file (" + e.what () + ")";
    return false;
  }
  bool x = false, y = false, z = false;
  for (const auto& f : blob.fields)
  {
    x |= f.name == "x";
    y |= f.name == "y";
    z |= f.name == "z";
    info.has_label |= f.name == "label";
    info.has_colour |= f.name == "rgb" || f.name == "rgba";
  }
  if (!(x && y && z))
  {
    error = path + ": no x, y, z fields: not a point cloud of features";
    return false;
  }
  if (blob.data.size () < static_cast<std::size_t> (blob.row_step) * blob.height)
  {
    error = path + ": truncated data";
    return false;
  }
  cloud.clear ();
  // Silence PCL's "Failed to find match for field" for the optional fields.
  const auto level = pcl::console::getVerbosityLevel ();
  pcl::console::setVerbosityLevel (pcl::console::L_ERROR);
  pcl::fromPCLPointCloud2 (blob, cloud);
  pcl::console::setVerbosityLevel (level);
  if (!info.has_label)
    for (auto& p : cloud)
      p.label = 0;
  if (!info.has_colour)
    for (auto& p : cloud)
      p.rgba = 0;
  cloud.sensor_origin_ = origin;
  cloud.sensor_orientation_ = orientation;
  const float qn = orientation.coeffs ().norm ();
  if (!origin.head<3> ().allFinite () || !std::isfinite (qn) || qn < 1e-6f)
  {
    info.warnings.push_back (path + ": degenerate VIEWPOINT; using the identity pose (camera at the origin)");
    cloud.sensor_origin_ = Eigen::Vector4f (0, 0, 0, 1);
    cloud.sensor_orientation_ = Eigen::Quaternionf::Identity ();
  }
  else if (std::abs (qn - 1.0f) > 1e-3f)
  {
    info.warnings.push_back (path + ": VIEWPOINT quaternion not unit; normalised");
    cloud.sensor_orientation_.normalize ();
  }
  cloud.sensor_origin_[3] = 1.0f;
  return true;
}

bool
parseIntrinsics (const std::string& text, PinholeIntrinsics& intrinsics)
{
  std::stringstream ss (text);
  double v[4];
  char sep;
  for (int i = 0; i < 4; ++i)
  {
    if (!(ss >> v[i]))
      return false;
    if (i < 3 && !(ss >> sep && sep == ','))
      return false;
  }
  if (!(ss >> std::ws).eof ())
    return false;
  intrinsics.fx = v[0];
  intrinsics.fy = v[1];
  intrinsics.cx = v[2];
  intrinsics.cy = v[3];
  return intrinsics.valid () && std::isfinite (v[2]) && std::isfinite (v[3]);
}
} // namespace live_cluster
} // namespace pcl
