#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/conversions.h>
#include <pcl/PCLPointCloud2.h>

#include <pcl_live_cluster/io/keyframe_io.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <sstream>
#include <vector>

namespace pcl {
namespace live_cluster {
namespace {
// "TYPE F, SIZE 8, COUNT 1" of a PCD field, for error messages.
std::string
fieldTypeName (const pcl::PCLPointField& f)
{
  char type = '?';
  int size = 0;
  switch (f.datatype) {
  case pcl::PCLPointField::INT8:
    type = 'I';
    size = 1;
    break;
  case pcl::PCLPointField::UINT8:
    type = 'U';
    size = 1;
    break;
  case pcl::PCLPointField::INT16:
    type = 'I';
    size = 2;
    break;
  case pcl::PCLPointField::UINT16:
    type = 'U';
    size = 2;
    break;
  case pcl::PCLPointField::INT32:
    type = 'I';
    size = 4;
    break;
  case pcl::PCLPointField::UINT32:
    type = 'U';
    size = 4;
    break;
  case pcl::PCLPointField::FLOAT32:
    type = 'F';
    size = 4;
    break;
  case pcl::PCLPointField::FLOAT64:
    type = 'F';
    size = 8;
    break;
  default:
    break;
  }
  return std::string ("TYPE ") + type + ", SIZE " + std::to_string (size) + ", COUNT " +
         std::to_string (f.count);
}

/** What PCL's readHeader will make of a header that scanPcdHeader accepted. */
struct PcdLayout {
  std::uint64_t points = 0;     // POINTS (= WIDTH x HEIGHT)
  std::uint64_t point_step = 0; // sum of SIZE x COUNT
  std::uint64_t values = 0;     // sum of COUNT: values per point (ascii)
  std::uint64_t data_idx = 0;   // first byte after the DATA line
  int data_type = 0;            // 0 ascii, 1 binary, 2 binary_compressed
  bool header_ok = false;       // a refusal is about the data, not the header
};

// Header keywords in the order the PCD format prescribes; COLUMNS is the
// old name of FIELDS.
const char* const kPcdKeys[] = {"VERSION",
                                "FIELDS",
                                "SIZE",
                                "TYPE",
                                "COUNT",
                                "WIDTH",
                                "HEIGHT",
                                "VIEWPOINT",
                                "POINTS",
                                "DATA"};
constexpr int kPcdKeyCount = 10;

/** The keyword PCL 1.13 takes \a word for: it compares only a prefix
 * ("POINTSxyz" is POINTS), so a garbled keyword still sets its value. */
int
pcdKeyOf (const std::string& word)
{
  if (word.compare (0, 7, "COLUMNS") == 0)
    return 1;
  for (int k = 0; k < kPcdKeyCount; ++k)
    if (word.compare (0, std::strlen (kPcdKeys[k]), kPcdKeys[k]) == 0)
      return k;
  return -1;
}

// A header word for an error message: printable and short.
std::string
quoted (const std::string& word)
{
  std::string s;
  for (const char c : word.substr (0, 24))
    s += (c > 32 && c < 127) ? c : '?';
  return "'" + s + (word.size() > 24 ? "...'" : "'");
}

bool
parseCount (const std::string& token, std::uint64_t& value)
{
  if (token.empty() || token.size() > 10 ||
      token.find_first_not_of ("0123456789") != std::string::npos)
    return false;
  value = std::stoull (token);
  return true;
}

/** Reads the header as PCL 1.13's readHeader will (line by line, keywords by
 * prefix, header lines after DATA too) but strictly, and checks it against
 * the file's \a file_size bytes before PCL allocates POINTS x point size
 * (found by fuzz/fuzz_keyframe_pcd: a 281-byte file with a garbled
 * "POINTS..." line made PCL ask for 5.5 GB, a huge COUNT for 48 GB). Refuses
 * what PCL would misread (keywords out of order, repeated or garbled;
 * control characters or stray blanks, which PCL's tokenizer and its number
 * reader split differently) and any cloud the data cannot hold: binary data
 * needs POINTS x point size bytes, ascii data a non-empty line per point and
 * 2 characters per value, compressed data at most LZF's 88:1. \a problem
 * names the field. */
bool
scanPcdHeader (const std::string& path,
               std::uint64_t file_size,
               PcdLayout& layout,
               std::string& problem)
{
  std::ifstream in (path, std::ios::binary);
  if (!in) {
    problem = "cannot open";
    return false;
  }
  std::string line;
  int last_key = -1, line_no = 0;
  bool seen[kPcdKeyCount] = {};
  std::size_t fields = 0;
  std::vector<std::uint64_t> sizes, counts;
  std::uint64_t width = 0, height = 0;
  while (std::getline (in, line)) {
    ++line_no;
    if (line.empty())
      continue; // PCL skips empty lines
    std::istringstream ls (line);
    std::string word;
    ls >> word;
    if (!word.empty() && word[0] == '#')
      continue; // a comment
    const int key = pcdKeyOf (word);
    if (seen[9]) {
      // PCL reads on after DATA until a line it does not know: a header
      // keyword there would be applied after the data was sized.
      if (key >= 0) {
        problem = "header keyword " + quoted (word) + " after DATA (line " +
                  std::to_string (line_no) + ")";
        return false;
      }
      break;
    }
    const std::string where = " (line " + std::to_string (line_no) + ")";
    if (key < 0 ||
        word != (key == 1 && word == "COLUMNS" ? "COLUMNS" : kPcdKeys[key])) {
      problem = key < 0 ? "unknown header line " + quoted (word) + where
                        : "garbled header keyword " + quoted (word) +
                              " (PCL would read it as " + kPcdKeys[key] + ")" + where;
      return false;
    }
    if (seen[key] || key < last_key) {
      problem = std::string (kPcdKeys[key]) +
                (seen[key] ? " given twice" : " out of order") + where;
      return false;
    }
    seen[key] = true;
    last_key = key;
    // One blank between tokens, printable ASCII only: PCL splits a line at
    // ' ', '\t', '\r' (a leading or trailing one makes an empty token) but
    // reads its numbers with >>, which also skips '\v', '\f'.
    for (std::size_t i = 0; i < line.size(); ++i) {
      const unsigned char c = static_cast<unsigned char> (line[i]);
      const bool blank = c == ' ' || c == '\t';
      if ((!blank && (c < 33 || c > 126)) ||
          (blank && (i == 0 || i + 1 == line.size() || line[i + 1] == ' ' ||
                     line[i + 1] == '\t'))) {
        problem = std::string (kPcdKeys[key]) +
                  " line has a control character or stray blank" + where;
        return false;
      }
    }
    std::vector<std::string> tokens;
    for (std::string t; ls >> t;)
      tokens.push_back (t);
    const std::string name = kPcdKeys[key];
    if (key == 1) // FIELDS
    {
      fields = tokens.size();
      if (fields == 0) {
        problem = "FIELDS names no field" + where;
        return false;
      }
      continue;
    }
    if ((key >= 2 && key <= 4) && !seen[1]) {
      problem = name + " before FIELDS" + where;
      return false;
    }
    if ((key >= 2 && key <= 4) && tokens.size() != fields) {
      problem = name + " has " + std::to_string (tokens.size()) + " values for " +
                std::to_string (fields) + " FIELDS" + where;
      return false;
    }
    std::uint64_t v = 0;
    if (key == 2 || key == 4) // SIZE, COUNT
    {
      auto& out = key == 2 ? sizes : counts;
      for (const auto& t : tokens) {
        if (!parseCount (t, v) || (key == 2 && v != 1 && v != 2 && v != 4 && v != 8) ||
            (key == 4 && (v == 0 || v > (1u << 24)))) {
          problem =
              name + " value " + quoted (t) +
              (key == 2 ? " is not 1, 2, 4 or 8" : " is not a count of 1 to 2^24") +
              where;
          return false;
        }
        out.push_back (v);
      }
    }
    else if (key == 3) // TYPE
    {
      for (const auto& t : tokens)
        if (t != "F" && t != "I" && t != "U") {
          problem = "TYPE value " + quoted (t) + " is not F, I or U" + where;
          return false;
        }
    }
    else if (key == 5 || key == 6 || key == 8) // WIDTH, HEIGHT, POINTS
    {
      if (tokens.size() != 1 || !parseCount (tokens[0], v) || v > 0x7fffffffu) {
        problem = name + " value " + quoted (tokens.empty() ? "" : tokens[0]) +
                  " is not a count below 2^31" + where;
        return false;
      }
      (key == 5 ? width : key == 6 ? height : layout.points) = v;
    }
    else if (key == 7) // VIEWPOINT
    {
      for (const auto& t : tokens) {
        char* end = nullptr;
        std::strtof (t.c_str(), &end);
        if (end != t.c_str() + t.size()) {
          problem = "VIEWPOINT value " + quoted (t) + " is not a number" + where;
          return false;
        }
      }
      if (tokens.size() != 7) {
        problem = "VIEWPOINT needs 7 values (tx ty tz qw qx qy qz)" + where;
        return false;
      }
    }
    else if (key == 9) // DATA
    {
      if (tokens.size() != 1 || (tokens[0] != "ascii" && tokens[0] != "binary" &&
                                 tokens[0] != "binary_compressed")) {
        problem = "DATA is not ascii, binary or binary_compressed" + where;
        return false;
      }
      layout.data_type = tokens[0] == "ascii" ? 0 : tokens[0] == "binary" ? 1 : 2;
      const std::streamoff at = in.tellg();
      layout.data_idx = at < 0 ? file_size : static_cast<std::uint64_t> (at);
    }
  }
  for (const int k : {1, 2, 3, 8, 9})
    if (!seen[k]) {
      problem = std::string ("no ") + kPcdKeys[k] + " line";
      return false;
    }
  if ((seen[5] || seen[6]) &&
      (seen[5] ? width : 1) * (seen[6] ? height : 1) != layout.points) {
    problem = "WIDTH x HEIGHT is not POINTS";
    return false;
  }
  for (std::size_t i = 0; i < fields; ++i) {
    const std::uint64_t count = counts.empty() ? 1 : counts[i];
    layout.point_step += sizes[i] * count;
    layout.values += count;
  }
  if (layout.point_step > 0x7fffffffu) {
    problem =
        "SIZE x COUNT: a point of " + std::to_string (layout.point_step) + " bytes";
    return false;
  }
  layout.header_ok = true;
  const std::uint64_t data_bytes =
      file_size > layout.data_idx ? file_size - layout.data_idx : 0;
  const std::uint64_t needed = layout.points * layout.point_step;
  const std::string announced = "POINTS " + std::to_string (layout.points) + " of " +
                                std::to_string (layout.point_step) + " bytes";
  if (layout.data_type == 1 && needed > data_bytes) {
    problem = "truncated binary data (" + announced + " need " +
              std::to_string (needed) + " bytes, the file has " +
              std::to_string (data_bytes) + " after the header)";
    return false;
  }
  if (layout.data_type == 2) {
    // PCL allocates the uncompressed size stored in the file before it
    // checks it (found by fuzz/fuzz_keyframe_pcd: a 4 GB allocation).
    std::uint8_t b[8] = {};
    in.clear();
    in.seekg (static_cast<std::streamoff> (layout.data_idx));
    in.read (reinterpret_cast<char*> (b), 8);
    const auto u32 = [&b] (int at) {
      return static_cast<std::uint64_t> (b[at]) |
             static_cast<std::uint64_t> (b[at + 1]) << 8 |
             static_cast<std::uint64_t> (b[at + 2]) << 16 |
             static_cast<std::uint64_t> (b[at + 3]) << 24;
    };
    // An LZF back reference writes at most 264 bytes for its 3.
    if (!in || data_bytes < 8 || u32 (0) > data_bytes - 8 || u32 (4) != needed ||
        needed > 88 * u32 (0)) {
      problem = "corrupt compressed data (" + announced + "; the file has " +
                std::to_string (data_bytes) +
                " bytes after the header, its sizes say " + std::to_string (u32 (0)) +
                " -> " + std::to_string (u32 (4)) + ")";
      return false;
    }
  }
  if (layout.data_type == 0) {
    // PCL's ascii reader takes each non-empty line for a point; a valid one
    // holds its values separated by one character each.
    if (layout.points * layout.values > (data_bytes + 1) / 2) {
      problem = "truncated ascii data (" + announced + " with " +
                std::to_string (layout.values) + " values each need at least " +
                std::to_string (2 * layout.points * layout.values) +
                " bytes, the file has " + std::to_string (data_bytes) +
                " after the header)";
      return false;
    }
    in.clear();
    in.seekg (static_cast<std::streamoff> (layout.data_idx));
    std::uint64_t lines = 0;
    bool in_line = false;
    char buffer[1 << 16];
    while (lines < layout.points && in) {
      in.read (buffer, sizeof (buffer));
      const std::streamsize n = in.gcount();
      for (std::streamsize i = 0; i < n; ++i) {
        if (buffer[i] == '\n') {
          lines += in_line ? 1u : 0u;
          in_line = false;
        }
        else
          in_line = true;
      }
    }
    lines += in_line ? 1u : 0u;
    if (lines < layout.points) {
      problem = "truncated ascii data (" + announced +
                ", one line each, but the file has " + std::to_string (lines) +
                " lines after the header)";
      return false;
    }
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
  for (const auto& f : blob.fields) {
    std::uint64_t bytes = 0;
    switch (f.datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      bytes = 1;
      break;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      bytes = 2;
      break;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      bytes = 4;
      break;
    case pcl::PCLPointField::FLOAT64:
      bytes = 8;
      break;
    default:
      break; // no valid TYPE / SIZE (e.g. no SIZE line): refused
    }
    if (bytes == 0 || f.count == 0 ||
        static_cast<std::uint64_t> (f.offset) + bytes * f.count > blob.point_step) {
      error = path + ": field '" + f.name +
              "' does not fit in the point (inconsistent FIELDS / SIZE / TYPE / COUNT)";
      return false;
    }
  }
  return true;
}
} // namespace

bool
loadKeyframePCD (const std::string& path,
                 pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                 KeyframeFileInfo& info,
                 std::string& error)
{
  info = KeyframeFileInfo();
  struct stat st;
  if (::stat (path.c_str(), &st) != 0) {
    error = path + ": no such file";
    return false;
  }
  if (!S_ISREG (st.st_mode)) {
    error = path + ": not a regular file";
    return false;
  }
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  try {
    // Validate the header before reading: PCL 1.13's reader dereferences
    // missing fields and reads past short binary data.
    std::string problem;
    PcdLayout layout;
    if (!scanPcdHeader (
            path, static_cast<std::uint64_t> (st.st_size), layout, problem)) {
      error = path + ": " +
              (layout.header_ok ? problem : "not a PCD file (" + problem + ")");
      return false;
    }
    pcl::PCDReader reader;
    int pcd_version = 0, data_type = 0;
    unsigned int data_idx = 0;
    pcl::PCLPointCloud2 header;
    const auto level = pcl::console::getVerbosityLevel();
    pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
    const int rc = reader.readHeader (
        path, header, origin, orientation, pcd_version, data_type, data_idx);
    pcl::console::setVerbosityLevel (level);
    if (rc < 0 || header.fields.empty()) {
      error = path + ": not a PCD file (no valid header with FIELDS, SIZE, TYPE, "
                     "COUNT, WIDTH, HEIGHT, POINTS, DATA)";
      return false;
    }
    if (!fieldsFit (header, path, error))
      return false;
    const std::uint64_t points =
        static_cast<std::uint64_t> (header.width) * header.height;
    // A FIELDS line after POINTS changes point_step but not the buffer PCL
    // sized at POINTS, which readBody* then overruns (found by fuzz/fuzz_keyframe_pcd).
    if (header.data.size() < points * header.point_step ||
        static_cast<std::uint64_t> (header.row_step) <
            static_cast<std::uint64_t> (header.width) * header.point_step) {
      error =
          path +
          ": inconsistent PCD header (FIELDS / POINTS / WIDTH / HEIGHT do not agree)";
      return false;
    }
    if (data_type == 1 &&
        static_cast<std::uint64_t> (st.st_size) <
            data_idx + points * static_cast<std::uint64_t> (header.point_step)) {
      error = path + ": truncated binary data (" + std::to_string (st.st_size) +
              " bytes, header announces " + std::to_string (points) + " points of " +
              std::to_string (header.point_step) + " bytes)";
      return false;
    }
    // scanPcdHeader read the same header: a disagreement is a bug there.
    if (static_cast<std::uint64_t> (data_idx) != layout.data_idx ||
        data_type != layout.data_type || points != layout.points ||
        header.point_step != layout.point_step) {
      error = path + ": inconsistent PCD header";
      return false;
    }
    if (reader.read (path, blob, origin, orientation, pcd_version) < 0) {
      error =
          path + ": not a readable PCD file (bad header, truncated or corrupt data)";
      return false;
    }
  }
  catch (const std::exception& e) {
    error = path + ": not a readable PCD file (" + e.what() + ")";
    return false;
  }
  bool x = false, y = false, z = false;
  for (const auto& f : blob.fields) {
    x |= f.name == "x";
    y |= f.name == "y";
    z |= f.name == "z";
    info.has_label |= f.name == "label";
    info.has_colour |= f.name == "rgb" || f.name == "rgba";
  }
  if (!(x && y && z)) {
    error = path + ": no x, y, z fields: not a point cloud of features";
    return false;
  }
  // fromPCLPointCloud2 copies only fields of the exact type of the point's,
  // and leaves the others at their default (x = y = z = 0, label 0): a cloud
  // written as double or with 16-bit labels would load as all-identical
  // features with one id. Refuse it and say what is expected.
  for (const auto& f : blob.fields) {
    const bool coordinate = f.name == "x" || f.name == "y" || f.name == "z";
    const bool label = f.name == "label";
    const bool colour = f.name == "rgb" || f.name == "rgba";
    if (!coordinate && !label && !colour)
      continue;
    const bool ok =
        f.count == 1 &&
        (coordinate ? f.datatype == pcl::PCLPointField::FLOAT32
         : label    ? f.datatype == pcl::PCLPointField::UINT32
                    : (f.datatype == pcl::PCLPointField::UINT32 ||
                    (f.name == "rgb" && f.datatype == pcl::PCLPointField::FLOAT32)));
    if (!ok) {
      error =
          path + ": field '" + f.name + "' is " + fieldTypeName (f) +
          "; keyframes need " +
          (coordinate ? "x y z as float32 (TYPE F, SIZE 4, COUNT 1)"
           : label
               ? "label as uint32 (TYPE U, SIZE 4, COUNT 1)"
               : "rgb as packed float or uint32, or rgba as uint32 (SIZE 4, COUNT 1)");
      return false;
    }
  }
  if (!fieldsFit (blob, path, error))
    return false;
  if (static_cast<std::uint64_t> (blob.row_step) <
          static_cast<std::uint64_t> (blob.width) * blob.point_step ||
      blob.data.size() < static_cast<std::size_t> (blob.row_step) * blob.height) {
    error = path + ": truncated data";
    return false;
  }
  cloud.clear();
  // Silence PCL's "Failed to find match for field" for the optional fields.
  const auto level = pcl::console::getVerbosityLevel();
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
  const float qn = orientation.coeffs().norm();
  if (!origin.head<3>().allFinite() || !std::isfinite (qn) || qn < 1e-6f) {
    info.warnings.push_back (
        path +
        ": degenerate VIEWPOINT; using the identity pose (camera at the origin)");
    cloud.sensor_origin_ = Eigen::Vector4f (0, 0, 0, 1);
    cloud.sensor_orientation_ = Eigen::Quaternionf::Identity();
  }
  else if (std::abs (qn - 1.0f) > 1e-3f) {
    info.warnings.push_back (path + ": VIEWPOINT quaternion not unit; normalised");
    cloud.sensor_orientation_.normalize();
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
  for (int i = 0; i < 4; ++i) {
    if (!(ss >> v[i]))
      return false;
    if (i < 3 && !(ss >> sep && sep == ','))
      return false;
  }
  if (!(ss >> std::ws).eof())
    return false;
  intrinsics.fx = v[0];
  intrinsics.fy = v[1];
  intrinsics.cx = v[2];
  intrinsics.cy = v[3];
  return intrinsics.valid() && std::isfinite (v[2]) && std::isfinite (v[3]);
}
} // namespace live_cluster
} // namespace pcl
