#include <pcl_live_cluster/keyframe_io.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace pcl
{
namespace live_cluster
{
namespace
{
// "TYPE F, SIZE 8, COUNT 1" of a PCD field, for error messages.
std::string
fieldTypeName (const pcl::PCLPointField& f)
{
  char type = '?';
  int size = 0;
  switch (f.datatype)
  {
  case pcl::PCLPointField::INT8: type = 'I'; size = 1; break;
  case pcl::PCLPointField::UINT8: type = 'U'; size = 1; break;
  case pcl::PCLPointField::INT16: type = 'I'; size = 2; break;
  case pcl::PCLPointField::UINT16: type = 'U'; size = 2; break;
  case pcl::PCLPointField::INT32: type = 'I'; size = 4; break;
  case pcl::PCLPointField::UINT32: type = 'U'; size = 4; break;
  case pcl::PCLPointField::FLOAT32: type = 'F'; size = 4; break;
  case pcl::PCLPointField::FLOAT64: type = 'F'; size = 8; break;
  default: break;
  }
  return std::string ("TYPE ") + type + ", SIZE " + std::to_string (size) + ", COUNT " + std::to_string (f.count);
}

/** PCL 1.13's readHeader allocates WIDTH x HEIGHT (or POINTS) x the sum of
  * SIZE x COUNT bytes before it reads any data, so a 300-byte header can ask
  * for terabytes (found by fuzz/fuzz_keyframe_pcd). This pre-scan of the
  * header refuses non-integer or absurd SIZE / COUNT / WIDTH / HEIGHT /
  * POINTS values and any header whose cloud could not come from a file of
  * \a file_size bytes (ascii needs >= 2 characters per value of <= 8 bytes,
  * LZF compresses at most ~100:1; the bound is 128 x the file size + 1 MiB). */
bool
headerFitsFile (const std::string& path, std::uint64_t file_size, std::string& problem)
{
  std::ifstream in (path, std::ios::binary);
  std::string line;
  long double sizes_max = 0, counts_sum = 0, width = 1, height = 1, points = 0;
  bool have_count = false;
  for (int n = 0; n < 64 && std::getline (in, line); ++n)
  {
    std::istringstream ls (line);
    std::string key;
    if (!(ls >> key) || key[0] == '#')
      continue;
    if (key == "DATA")
      break;
    if (key != "SIZE" && key != "COUNT" && key != "WIDTH" && key != "HEIGHT" && key != "POINTS")
      continue;
    std::string token;
    while (ls >> token)
    {
      if (token.size () > 10 || token.find_first_not_of ("0123456789") != std::string::npos)
      {
        problem = key + " value '" + token.substr (0, 12) + "' is not a valid count";
        return false;
      }
      const long double v = std::stold (token);
      if (key == "SIZE")
        sizes_max = std::max (sizes_max, v);
      else if (key == "COUNT")
      {
        counts_sum += v;
        have_count = true;
      }
      else if (key == "WIDTH")
        width = v;
      else if (key == "HEIGHT")
        height = v;
      else
        points = v;
    }
  }
  if (!have_count)
    counts_sum = 64; // PCL assumes COUNT 1 per field; a generous bound
  const long double bytes = std::max (width * height, points) * sizes_max * counts_sum;
  if (bytes > 128.0L * static_cast<long double> (file_size) + 1048576.0L)
  {
    problem = "the header announces far more data than the file holds";
    return false;
  }
  return true;
}
/** PCL 1.13's reader takes SIZE on trust, and readBodyASCII / readBodyBinary
  * and fromPCLPointCloud2 then write or copy sizeof (type) bytes per field:
  * every field must fit in the point (found by fuzz/fuzz_keyframe_pcd:
  * "SIZE 4 4 0 0" read past the data, repeated FIELDS lines wrote past it). */
bool
fieldsFit (const pcl::PCLPointCloud2& blob, const std::string& path, std::string& error)
{
  for (const auto& f : blob.fields)
  {
    std::uint64_t bytes = 0;
    switch (f.datatype)
    {
    case pcl::PCLPointField::INT8: case pcl::PCLPointField::UINT8: bytes = 1; break;
    case pcl::PCLPointField::INT16: case pcl::PCLPointField::UINT16: bytes = 2; break;
    case pcl::PCLPointField::INT32: case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32: bytes = 4; break;
    case pcl::PCLPointField::FLOAT64: bytes = 8; break;
    default: break; // no valid TYPE / SIZE (e.g. no SIZE line): refused
    }
    if (bytes == 0 || f.count == 0 ||
        static_cast<std::uint64_t> (f.offset) + bytes * f.count > blob.point_step)
    {
      error = path + ": field '" + f.name + "' does not fit in the point (inconsistent FIELDS / SIZE / TYPE / COUNT)";
      return false;
    }
  }
  return true;
}
} // namespace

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
    std::string problem;
    if (!headerFitsFile (path, static_cast<std::uint64_t> (st.st_size), problem))
    {
      error = path + ": not a readable PCD file (" + problem + ")";
      return false;
    }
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
    if (!fieldsFit (header, path, error))
      return false;
    const std::uint64_t points = static_cast<std::uint64_t> (header.width) * header.height;
    // A FIELDS line after POINTS changes point_step but not the buffer PCL
    // sized at POINTS, which readBody* then overruns (found by fuzz/fuzz_keyframe_pcd).
    if (header.data.size () < points * header.point_step ||
        static_cast<std::uint64_t> (header.row_step) < static_cast<std::uint64_t> (header.width) * header.point_step)
    {
      error = path + ": inconsistent PCD header (FIELDS / POINTS / WIDTH / HEIGHT do not agree)";
      return false;
    }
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
    if (data_type == 2)
    {
      // PCL 1.13 allocates the uncompressed size stored in the file before it
      // checks it (found by fuzz/fuzz_keyframe_pcd: a 4 GB allocation).
      std::ifstream in (path, std::ios::binary);
      std::uint8_t sizes[8] = {};
      in.seekg (data_idx);
      in.read (reinterpret_cast<char*> (sizes), 8);
      const auto u32 = [&sizes] (int at) {
        return static_cast<std::uint64_t> (sizes[at]) | static_cast<std::uint64_t> (sizes[at + 1]) << 8 |
               static_cast<std::uint64_t> (sizes[at + 2]) << 16 | static_cast<std::uint64_t> (sizes[at + 3]) << 24;
      };
      if (!in || data_idx + 8u + u32 (0) > static_cast<std::uint64_t> (st.st_size) ||
          u32 (4) != points * static_cast<std::uint64_t> (header.point_step))
      {
        error = path + ": corrupt compressed data (sizes do not match the header or the file)";
        return false;
      }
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
  // fromPCLPointCloud2 copies only fields of the exact type of the point's,
  // and leaves the others at their default (x = y = z = 0, label 0): a cloud
  // written as double or with 16-bit labels would load as all-identical
  // features with one id. Refuse it and say what is expected.
  for (const auto& f : blob.fields)
  {
    const bool coordinate = f.name == "x" || f.name == "y" || f.name == "z";
    const bool label = f.name == "label";
    const bool colour = f.name == "rgb" || f.name == "rgba";
    if (!coordinate && !label && !colour)
      continue;
    const bool ok = f.count == 1 &&
                    (coordinate ? f.datatype == pcl::PCLPointField::FLOAT32
                     : label    ? f.datatype == pcl::PCLPointField::UINT32
                                : (f.datatype == pcl::PCLPointField::UINT32 ||
                                   (f.name == "rgb" && f.datatype == pcl::PCLPointField::FLOAT32)));
    if (!ok)
    {
      error = path + ": field '" + f.name + "' is " + fieldTypeName (f) + "; keyframes need " +
              (coordinate ? "x y z as float32 (TYPE F, SIZE 4, COUNT 1)"
               : label    ? "label as uint32 (TYPE U, SIZE 4, COUNT 1)"
                          : "rgb as packed float or uint32, or rgba as uint32 (SIZE 4, COUNT 1)");
      return false;
    }
  }
  if (!fieldsFit (blob, path, error))
    return false;
  if (static_cast<std::uint64_t> (blob.row_step) < static_cast<std::uint64_t> (blob.width) * blob.point_step ||
      blob.data.size () < static_cast<std::size_t> (blob.row_step) * blob.height)
  {
    error = path + ": truncated data";
    return false;
  }
  cloud.clear ();
  // Silence PCL's "Failed to find match for field" for the optional fields.
  const auto level = pcl::console::getVerbosityLevel ();
  pcl::console::setVerbosityLevel (pcl::console::L_ERROR);
  // PCL 1.13's fromPCLPointCloud2 takes &cloud[0] of the resized cloud, which
  // is undefined for a file of zero points (found by fuzz/fuzz_keyframe_pcd).
  if (static_cast<std::uint64_t> (blob.width) * blob.height > 0)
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
