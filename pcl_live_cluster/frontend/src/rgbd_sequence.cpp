/*
 * pcl_live_cluster - readers for posed RGB-D image sequences.
 */
#include <pcl/console/print.h>

#include <Eigen/SVD>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "image_file_check.h"
#include "report_failure.h"
#include <pcl_live_cluster/frontend/rgbd_sequence.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace fs = std::filesystem;

namespace pcl {
namespace live_cluster {
namespace {
using detail::fail;

/** Reads every whitespace-separated token of a file as a double. A token that
 * does not parse makes the whole read fail (reported as "not a number"). */
bool
readNumbers (const std::string& path, std::vector<double>& values, std::string& problem)
{
  values.clear();
  std::error_code ec;
  if (!fs::exists (path, ec)) {
    problem = "file does not exist";
    return false;
  }
  std::ifstream in (path);
  if (!in) {
    problem = "cannot open file";
    return false;
  }
  std::string token;
  while (in >> token) {
    // std::stod accepts "nan"/"inf"; those are caught as non-finite below.
    try {
      std::size_t used = 0;
      const double v = std::stod (token, &used);
      if (used != token.size())
        throw std::invalid_argument (token);
      values.push_back (v);
    }
    catch (const std::exception&) {
      problem = "'" + token + "' is not a number";
      return false;
    }
  }
  return true;
}

std::string
trim (const std::string& s)
{
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace (static_cast<unsigned char> (s[b])))
    ++b;
  while (e > b && std::isspace (static_cast<unsigned char> (s[e - 1])))
    --e;
  return s.substr (b, e - b);
}

/** Loads colour (8-bit, 1/3/4 channels -> BGR) and depth (16-bit, 1 channel ->
 * metres) images and checks their sizes. */
bool
loadImages (const std::string& color_path,
            const std::string& depth_path,
            double depth_scale,
            bool invalid_65535,
            RgbdFrame& frame,
            std::string* error)
{
  const char* method = "RgbdSequence::read";
  std::error_code ec;
  if (!fs::exists (color_path, ec))
    return fail (error, method, color_path + ": colour image does not exist");
  if (!fs::exists (depth_path, ec))
    return fail (error, method, depth_path + ": depth image does not exist");
  std::string problem; // imread allocates what a header announces
  if (!detail::imageFitsFile (color_path, problem))
    return fail (error, method, color_path + ": " + problem);
  if (!detail::imageFitsFile (depth_path, problem))
    return fail (error, method, depth_path + ": " + problem);
  cv::Mat color = detail::readImageNoThrow (color_path, cv::IMREAD_UNCHANGED);
  if (color.empty())
    return fail (error, method, color_path + ": cannot decode colour image");
  if (color.depth() != CV_8U)
    return fail (error, method, color_path + ": colour image is not 8-bit");
  if (color.channels() == 3)
    frame.bgr = color;
  else if (color.channels() == 4)
    cv::cvtColor (color, frame.bgr, cv::COLOR_BGRA2BGR);
  else if (color.channels() == 1)
    cv::cvtColor (color, frame.bgr, cv::COLOR_GRAY2BGR);
  else
    return fail (error,
                 method,
                 color_path + ": colour image has an unsupported number of channels");

  cv::Mat depth = detail::readImageNoThrow (depth_path, cv::IMREAD_UNCHANGED);
  if (depth.empty())
    return fail (error, method, depth_path + ": cannot decode depth image");
  if (depth.type() != CV_16UC1)
    return fail (
        error, method, depth_path + ": depth image is not 16-bit single-channel");
  if (depth.size() != frame.bgr.size()) {
    std::ostringstream s;
    s << depth_path << ": depth image is " << depth.cols << "x" << depth.rows
      << " but the colour image " << color_path << " is " << frame.bgr.cols << "x"
      << frame.bgr.rows;
    return fail (error, method, s.str());
  }
  frame.depth_m.create (depth.size(), CV_32F);
  const float scale = static_cast<float> (1.0 / depth_scale);
  for (int y = 0; y < depth.rows; ++y) {
    const std::uint16_t* src = depth.ptr<std::uint16_t> (y);
    float* dst = frame.depth_m.ptr<float> (y);
    for (int x = 0; x < depth.cols; ++x)
      dst[x] =
          (src[x] == 0 || (invalid_65535 && src[x] == 65535)) ? 0.0f : src[x] * scale;
  }
  return true;
}

struct TimedEntry {
  double t;
  std::string value;
};

bool
readTumList (const std::string& path,
             std::size_t min_fields,
             std::vector<TimedEntry>& out,
             std::vector<std::vector<double>>* numbers,
             std::string* error)
{
  const char* method = "RgbdSequence::open";
  std::error_code ec;
  if (!fs::exists (path, ec))
    return fail (error, method, path + ": file does not exist");
  std::ifstream in (path);
  if (!in)
    return fail (error, method, path + ": cannot open file");
  std::string line;
  std::size_t line_no = 0;
  while (std::getline (in, line)) {
    ++line_no;
    line = trim (line);
    if (line.empty() || line[0] == '#')
      continue;
    std::istringstream s (line);
    std::vector<std::string> fields;
    std::string f;
    while (s >> f)
      fields.push_back (f);
    std::ostringstream where;
    where << path << ":" << line_no << ": ";
    if (fields.size() < min_fields)
      return fail (error,
                   method,
                   where.str() + "expected at least " + std::to_string (min_fields) +
                       " fields, got " + std::to_string (fields.size()));
    TimedEntry e;
    try {
      std::size_t used = 0;
      e.t = std::stod (fields[0], &used);
      if (used != fields[0].size() || !std::isfinite (e.t))
        throw std::invalid_argument (fields[0]);
    }
    catch (const std::exception&) {
      return fail (error, method, where.str() + "bad timestamp '" + fields[0] + "'");
    }
    if (numbers) {
      std::vector<double> v;
      for (std::size_t k = 1; k < fields.size(); ++k) {
        try {
          std::size_t used = 0;
          const double x = std::stod (fields[k], &used);
          if (used != fields[k].size() || !std::isfinite (x))
            throw std::invalid_argument (fields[k]);
          v.push_back (x);
        }
        catch (const std::exception&) {
          return fail (error,
                       method,
                       where.str() + "'" + fields[k] + "' is not a finite number");
        }
      }
      numbers->push_back (v);
    }
    else
      e.value = fields[1];
    out.push_back (e);
  }
  return true;
}

/** Index of the entry of \a sorted (by t) nearest to \a t, or npos. */
std::size_t
nearest (const std::vector<double>& sorted, double t)
{
  if (sorted.empty())
    return std::string::npos;
  const auto it = std::lower_bound (sorted.begin(), sorted.end(), t);
  std::size_t best = static_cast<std::size_t> (it - sorted.begin());
  if (best == sorted.size())
    best = sorted.size() - 1;
  if (best > 0 && std::abs (sorted[best - 1] - t) <= std::abs (sorted[best] - t))
    --best;
  return best;
}
} // namespace

bool
toRigidTransform (const Eigen::Matrix4d& m,
                  Eigen::Isometry3d& rigid,
                  std::string* error,
                  double tolerance)
{
  if (!m.allFinite()) {
    if (error)
      *error = "matrix has non-finite values";
    return false;
  }
  if (std::abs (m (3, 0)) > 1e-6 || std::abs (m (3, 1)) > 1e-6 ||
      std::abs (m (3, 2)) > 1e-6 || std::abs (m (3, 3) - 1.0) > 1e-6) {
    if (error)
      *error = "last row is not 0 0 0 1";
    return false;
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  const double orth =
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > tolerance || R.determinant() <= 0.0) {
    std::ostringstream s;
    s << "rotation block is not a rotation (max |R^T R - I| = " << orth
      << ", det = " << R.determinant() << ")";
    if (error)
      *error = s.str();
    return false;
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd (R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d Rn = svd.matrixU() * svd.matrixV().transpose();
  if (Rn.determinant() < 0.0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col (2) *= -1.0;
    Rn = U * svd.matrixV().transpose();
  }
  rigid.setIdentity();
  rigid.linear() = Rn;
  rigid.translation() = m.topRightCorner<3, 1>();
  return true;
}

bool
readPoseMatrixFile (const std::string& path,
                    Eigen::Isometry3d& camera_to_world,
                    std::string* error)
{
  const char* method = "RgbdSequence::read";
  std::vector<double> v;
  std::string problem;
  if (!readNumbers (path, v, problem))
    return fail (error, method, path + ": " + problem);
  if (v.size() < 16)
    return fail (error,
                 method,
                 path + ": pose needs 16 numbers (4x4 row-major), found " +
                     std::to_string (v.size()));
  if (v.size() > 16)
    return fail (error,
                 method,
                 path + ": pose needs 16 numbers (4x4 row-major), found " +
                     std::to_string (v.size()));
  for (double x : v)
    if (!std::isfinite (x))
      return fail (error, method, path + ": pose has non-finite values");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      m (r, c) = v[4 * r + c];
  std::string why;
  if (!toRigidTransform (m, camera_to_world, &why))
    return fail (error, method, path + ": pose is not a rigid transform: " + why);
  return true;
}

bool
readIntrinsicsFile (const std::string& path, PinholeIntrinsics& K, std::string* error)
{
  const char* method = "RgbdSequence::open";
  std::vector<double> v;
  std::string problem;
  if (!readNumbers (path, v, problem))
    return fail (error, method, path + ": " + problem);
  for (double x : v)
    if (!std::isfinite (x))
      return fail (error, method, path + ": intrinsics have non-finite values");
  PinholeIntrinsics k;
  const bool is_matrix = v.size() == 9 && v[1] == 0.0 && v[3] == 0.0 && v[6] == 0.0 &&
                         v[7] == 0.0 && v[8] == 1.0;
  if (is_matrix) {
    k.fx = v[0];
    k.cx = v[2];
    k.fy = v[4];
    k.cy = v[5];
  }
  else if (v.size() >= 4 && v.size() <= 9) {
    // "fx fy cx cy" followed by up to 5 distortion coefficients (ignored).
    k.fx = v[0];
    k.fy = v[1];
    k.cx = v[2];
    k.cy = v[3];
  }
  else
    return fail (error,
                 method,
                 path +
                     ": expected a 3x3 K (fx 0 cx / 0 fy cy / 0 0 1) or fx fy cx cy "
                     "[up to 5 distortion coefficients], found " +
                     std::to_string (v.size()) + " numbers");
  if (!k.valid())
    return fail (error, method, path + ": focal lengths must be positive");
  K = k;
  return true;
}

bool
writeIntrinsicsFile (const std::string& path,
                     const PinholeIntrinsics& K,
                     std::string* error)
{
  std::ofstream out (path);
  if (!out)
    return fail (error, "writeIntrinsicsFile", path + ": cannot open for writing");
  out.precision (10);
  out << K.fx << " 0 " << K.cx << "\n0 " << K.fy << " " << K.cy << "\n0 0 1\n";
  if (!out)
    return fail (error, "writeIntrinsicsFile", path + ": write failed");
  return true;
}

PinholeIntrinsics
tumDefaultIntrinsics (const std::string& folder_name)
{
  std::string n = folder_name;
  std::transform (
      n.begin(), n.end(), n.begin(), [] (unsigned char c) { return std::tolower (c); });
  PinholeIntrinsics K;
  if (n.find ("freiburg1") != std::string::npos || n.find ("fr1") != std::string::npos)
    K = {517.3, 516.5, 318.6, 255.3};
  else if (n.find ("freiburg2") != std::string::npos ||
           n.find ("fr2") != std::string::npos)
    K = {520.9, 521.0, 325.1, 249.7};
  else if (n.find ("freiburg3") != std::string::npos ||
           n.find ("fr3") != std::string::npos)
    K = {535.4, 539.2, 320.1, 247.6};
  else
    K = {525.0, 525.0, 319.5, 239.5};
  return K;
}

// ------------------------------------------------------------------ open

std::unique_ptr<RgbdSequence>
RgbdSequence::open (const std::string& dir, std::string* error)
{
  std::error_code ec;
  if (!fs::exists (dir, ec)) {
    fail (error, "RgbdSequence::open", dir + ": folder does not exist");
    return nullptr;
  }
  if (!fs::is_directory (dir, ec)) {
    fail (error, "RgbdSequence::open", dir + ": not a folder");
    return nullptr;
  }
  const fs::path p (dir);
  if (fs::exists (p / "rgb.txt", ec) || fs::exists (p / "depth.txt", ec))
    return TumSequence::open (dir, error);
  for (const auto& e : fs::directory_iterator (p, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind ("frame-", 0) == 0 && name.size() > 10 &&
        (name.compare (name.size() - 10, 10, ".color.png") == 0 ||
         name.compare (name.size() - 10, 10, ".color.jpg") == 0))
      return SevenScenesSequence::open (dir, error);
  }
  fail (error,
        "RgbdSequence::open",
        dir + ": neither a TUM RGB-D folder (rgb.txt, depth.txt, groundtruth.txt) nor "
              "a 7-Scenes "
              "folder (frame-XXXXXX.color.png or .color.jpg / .depth.png / .pose.txt)");
  return nullptr;
}

std::unique_ptr<SevenScenesSequence>
SevenScenesSequence::open (const std::string& dir, std::string* error)
{
  const char* method = "RgbdSequence::open";
  std::error_code ec;
  if (!fs::is_directory (dir, ec)) {
    fail (error, method, dir + ": folder does not exist");
    return nullptr;
  }
  std::unique_ptr<SevenScenesSequence> seq (new SevenScenesSequence);
  seq->dir_ = dir;
  const fs::path p (dir);
  if (!readIntrinsicsFile ((p / "camera-intrinsics.txt").string(), seq->K_, error))
    return nullptr;
  for (const auto& e : fs::directory_iterator (p, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind ("frame-", 0) != 0 || name.size() <= 16)
      continue;
    const std::string suffix = name.substr (name.size() - 10);
    if (suffix != ".color.png" && suffix != ".color.jpg")
      continue;
    const std::string stem = name.substr (0, name.size() - 10);
    const std::string digits = stem.substr (6);
    if (digits.empty() ||
        !std::all_of (digits.begin(), digits.end(), [] (unsigned char c) {
          return std::isdigit (c);
        }))
      continue;
    if (digits.size() > 12)
      continue; // not a frame number std::stol can hold
    seq->frames_.push_back ({stem, std::stol (digits), suffix});
  }
  seq->has_poses_ = false;
  for (const auto& e : fs::directory_iterator (p, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind ("frame-", 0) == 0 && name.size() > 9 &&
        name.compare (name.size() - 9, 9, ".pose.txt") == 0) {
      seq->has_poses_ = true;
      break;
    }
  }
  if (seq->frames_.empty()) {
    fail (error, method, dir + ": no frame-XXXXXX.color.png or .color.jpg files");
    return nullptr;
  }
  std::sort (
      seq->frames_.begin(), seq->frames_.end(), [] (const Entry& a, const Entry& b) {
        return a.number != b.number ? a.number < b.number
                                    : a.color_suffix > b.color_suffix;
      }); // png first
  // A frame with both a PNG and a JPEG colour image is read once (the PNG: lossless).
  seq->frames_.erase (
      std::unique (seq->frames_.begin(),
                   seq->frames_.end(),
                   [] (const Entry& a, const Entry& b) { return a.stem == b.stem; }),
      seq->frames_.end());
  return seq;
}

bool
SevenScenesSequence::read (std::size_t i, RgbdFrame& frame, std::string* error) const
{
  if (i >= frames_.size())
    return fail (error,
                 "RgbdSequence::read",
                 "frame index " + std::to_string (i) + " out of range (size " +
                     std::to_string (frames_.size()) + ")");
  const fs::path base = fs::path (dir_) / frames_[i].stem;
  RgbdFrame f;
  if (!loadImages (base.string() + frames_[i].color_suffix,
                   base.string() + ".depth.png",
                   depth_scale,
                   true,
                   f,
                   error))
    return false;
  // A folder with poses needs one for every frame: none is made up.
  if (has_poses_ &&
      !readPoseMatrixFile (base.string() + ".pose.txt", f.camera_to_world, error))
    return false;
  f.has_pose = has_poses_;
  f.K = K_;
  f.timestamp = frames_[i].number / 30.0;
  f.name = frames_[i].stem;
  frame = std::move (f);
  return true;
}

std::unique_ptr<TumSequence>
TumSequence::open (const std::string& dir, std::string* error)
{
  return open (dir, Options(), error);
}

std::unique_ptr<TumSequence>
TumSequence::open (const std::string& dir, const Options& options, std::string* error)
{
  const char* method = "RgbdSequence::open";
  std::error_code ec;
  if (!fs::is_directory (dir, ec)) {
    fail (error, method, dir + ": folder does not exist");
    return nullptr;
  }
  const fs::path p (dir);
  std::vector<TimedEntry> rgb, depth, gt;
  std::vector<std::vector<double>> gt_values;
  const bool has_poses = fs::exists (p / "groundtruth.txt", ec);
  if (!readTumList ((p / "rgb.txt").string(), 2, rgb, nullptr, error) ||
      !readTumList ((p / "depth.txt").string(), 2, depth, nullptr, error) ||
      (has_poses &&
       !readTumList ((p / "groundtruth.txt").string(), 8, gt, &gt_values, error)))
    return nullptr;
  for (std::size_t k = 0; k < gt_values.size(); ++k)
    if (gt_values[k].size() != 7) {
      fail (error,
            method,
            (p / "groundtruth.txt").string() +
                ": line with t = " + std::to_string (gt[k].t) +
                " needs exactly 8 fields (t tx ty tz qx qy qz qw)");
      return nullptr;
    }

  std::unique_ptr<TumSequence> seq (new TumSequence);
  seq->dir_ = dir;
  seq->has_poses_ = has_poses;
  if (options.K.valid())
    seq->K_ = options.K;
  else if (fs::exists (p / "camera-intrinsics.txt", ec)) {
    if (!readIntrinsicsFile ((p / "camera-intrinsics.txt").string(), seq->K_, error))
      return nullptr;
  }
  else if (fs::exists (p / "calibration.txt", ec)) {
    if (!readIntrinsicsFile ((p / "calibration.txt").string(), seq->K_, error))
      return nullptr;
  }
  else
    seq->K_ = tumDefaultIntrinsics (
        fs::absolute (p, ec).lexically_normal().filename().string() + " " +
        fs::absolute (p, ec).lexically_normal().parent_path().filename().string());

  // rgb <-> depth: one-to-one, greedy on the smallest time difference.
  std::sort (rgb.begin(), rgb.end(), [] (const TimedEntry& a, const TimedEntry& b) {
    return a.t < b.t;
  });
  std::sort (depth.begin(), depth.end(), [] (const TimedEntry& a, const TimedEntry& b) {
    return a.t < b.t;
  });
  std::vector<double> depth_t (depth.size());
  for (std::size_t k = 0; k < depth.size(); ++k)
    depth_t[k] = depth[k].t;
  struct Candidate {
    double dt;
    std::size_t r, d;
  };
  std::vector<Candidate> cand;
  for (std::size_t r = 0; r < rgb.size(); ++r) {
    auto lo = std::lower_bound (
        depth_t.begin(), depth_t.end(), rgb[r].t - options.max_time_difference);
    for (auto it = lo;
         it != depth_t.end() && *it <= rgb[r].t + options.max_time_difference;
         ++it)
      cand.push_back ({std::abs (*it - rgb[r].t),
                       r,
                       static_cast<std::size_t> (it - depth_t.begin())});
  }
  std::stable_sort (
      cand.begin(), cand.end(), [] (const Candidate& a, const Candidate& b) {
        return a.dt < b.dt;
      });
  std::vector<std::size_t> rgb_to_depth (rgb.size(), std::string::npos);
  std::vector<char> depth_used (depth.size(), 0);
  for (const auto& c : cand)
    if (rgb_to_depth[c.r] == std::string::npos && !depth_used[c.d]) {
      rgb_to_depth[c.r] = c.d;
      depth_used[c.d] = 1;
    }

  // Poses: nearest in time.
  std::vector<std::size_t> gt_order (gt.size());
  for (std::size_t k = 0; k < gt.size(); ++k)
    gt_order[k] = k;
  std::sort (gt_order.begin(), gt_order.end(), [&] (std::size_t a, std::size_t b) {
    return gt[a].t < gt[b].t;
  });
  std::vector<double> gt_t (gt.size());
  for (std::size_t k = 0; k < gt.size(); ++k)
    gt_t[k] = gt[gt_order[k]].t;

  for (std::size_t r = 0; r < rgb.size(); ++r) {
    if (rgb_to_depth[r] == std::string::npos)
      continue;
    if (!has_poses) {
      Association a;
      a.t_rgb = rgb[r].t;
      a.t_depth = depth[rgb_to_depth[r]].t;
      a.t_pose = std::numeric_limits<double>::quiet_NaN();
      a.rgb = rgb[r].value;
      a.depth = depth[rgb_to_depth[r]].value;
      a.pose.setIdentity();
      seq->frames_.push_back (a);
      continue;
    }
    const std::size_t g = nearest (gt_t, rgb[r].t);
    if (g == std::string::npos ||
        std::abs (gt_t[g] - rgb[r].t) > options.max_time_difference)
      continue;
    const std::vector<double>& v = gt_values[gt_order[g]];
    Eigen::Quaterniond q (v[6], v[3], v[4], v[5]);
    const double n = q.norm();
    if (std::abs (n - 1.0) > 1e-2) {
      fail (error,
            method,
            (p / "groundtruth.txt").string() +
                ": quaternion at t = " + std::to_string (gt_t[g]) + " has norm " +
                std::to_string (n) + " (not a rotation)");
      return nullptr;
    }
    Association a;
    a.t_rgb = rgb[r].t;
    a.t_depth = depth[rgb_to_depth[r]].t;
    a.t_pose = gt_t[g];
    a.rgb = rgb[r].value;
    a.depth = depth[rgb_to_depth[r]].value;
    a.pose.setIdentity();
    a.pose.linear() = q.normalized().toRotationMatrix();
    a.pose.translation() = Eigen::Vector3d (v[0], v[1], v[2]);
    seq->frames_.push_back (a);
  }
  if (seq->frames_.empty()) {
    fail (error,
          method,
          dir + ": no colour image has a depth image" +
              (has_poses ? " and a pose" : "") + " within " +
              std::to_string (options.max_time_difference) + " s");
    return nullptr;
  }
  return seq;
}

bool
TumSequence::read (std::size_t i, RgbdFrame& frame, std::string* error) const
{
  if (i >= frames_.size())
    return fail (error,
                 "RgbdSequence::read",
                 "frame index " + std::to_string (i) + " out of range (size " +
                     std::to_string (frames_.size()) + ")");
  const Association& a = frames_[i];
  const fs::path base (dir_);
  RgbdFrame f;
  if (!loadImages ((base / a.rgb).string(),
                   (base / a.depth).string(),
                   depth_scale,
                   false,
                   f,
                   error))
    return false;
  f.camera_to_world = a.pose;
  f.has_pose = has_poses_;
  f.K = K_;
  f.timestamp = a.t_rgb;
  std::ostringstream s;
  s.setf (std::ios::fixed);
  s.precision (6);
  s << a.t_rgb;
  f.name = s.str();
  frame = std::move (f);
  return true;
}
void
depthImageToOrganizedCloud (const cv::Mat& bgr,
                            const cv::Mat& depth_m,
                            const PinholeIntrinsics& K,
                            const Eigen::Isometry3d& camera_to_world,
                            float min_depth,
                            float max_depth,
                            pcl::PointCloud<pcl::PointXYZRGBL>& cloud)
{
  const int W = bgr.cols, H = bgr.rows;
  // Every field of every point is written below: a cloud of the right size is
  // reused as it is (constructing 300k points costs as much as filling them).
  if (cloud.size() != static_cast<std::size_t> (W) * static_cast<std::size_t> (H)) {
    cloud.clear();
    cloud.resize (static_cast<std::size_t> (W) * static_cast<std::size_t> (H));
  }
  cloud.width = static_cast<std::uint32_t> (W);
  cloud.height = static_cast<std::uint32_t> (H);
  cloud.is_dense = false;
  const Eigen::Matrix3f R = camera_to_world.linear().cast<float>();
  const Eigen::Vector3f t = camera_to_world.translation().cast<float>();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // The ray of each column and row, once: two divisions per pixel were most
  // of the time of a 640x480 frame (the values are the same).
  std::vector<float> ray_x (static_cast<std::size_t> (W)),
      ray_y (static_cast<std::size_t> (H));
  for (int u = 0; u < W; ++u)
    ray_x[static_cast<std::size_t> (u)] = static_cast<float> ((u - K.cx) / K.fx);
  for (int v = 0; v < H; ++v)
    ray_y[static_cast<std::size_t> (v)] = static_cast<float> ((v - K.cy) / K.fy);
  for (int v = 0; v < H; ++v) {
    const cv::Vec3b* colour = bgr.ptr<cv::Vec3b> (v);
    const float* depth = depth_m.ptr<float> (v);
    const float ry = ray_y[static_cast<std::size_t> (v)];
    pcl::PointXYZRGBL* row =
        &cloud[static_cast<std::size_t> (v) * static_cast<std::size_t> (W)];
    for (int u = 0; u < W; ++u) {
      pcl::PointXYZRGBL& p = row[u];
      p.r = colour[u][2];
      p.g = colour[u][1];
      p.b = colour[u][0];
      p.a = 255;
      p.label = 0;
      p.data[3] = 1.0f;
      const float z = depth[u];
      if (!(z >= min_depth && z <= max_depth)) {
        p.x = p.y = p.z = nan;
        continue;
      }
      const Eigen::Vector3f c (ray_x[static_cast<std::size_t> (u)] * z, ry * z, z);
      p.getVector3fMap() = R * c + t;
    }
  }
  cloud.sensor_origin_ = Eigen::Vector4f (t.x(), t.y(), t.z(), 0.0f);
  cloud.sensor_orientation_ =
      Eigen::Quaternionf (Eigen::Quaterniond (camera_to_world.linear()).cast<float>());
}

bool
rgbdFrameToCloud (const RgbdFrame& frame,
                  pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                  float min_depth,
                  float max_depth,
                  std::string* error)
{
  const char* method = "rgbdFrameToCloud";
  if (frame.bgr.empty() || frame.bgr.type() != CV_8UC3)
    return fail (
        error, method, frame.name + ": the colour image is empty or not 8-bit BGR");
  if (frame.depth_m.type() != CV_32F || frame.depth_m.size() != frame.bgr.size())
    return fail (error,
                 method,
                 frame.name +
                     ": the depth image is not CV_32F of the colour image's size");
  if (!frame.K.valid())
    return fail (error, method, frame.name + ": invalid intrinsics");
  depthImageToOrganizedCloud (frame.bgr,
                              frame.depth_m,
                              frame.K,
                              frame.camera_to_world,
                              min_depth,
                              max_depth,
                              cloud);
  return true;
}

bool
placeFeaturesInOrganizedCloud (const pcl::PointCloud<pcl::PointXYZRGBL>& features,
                               const std::vector<cv::Point2f>& pixels,
                               pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                               pcl::Indices& indices,
                               std::string* error)
{
  const char* method = "placeFeaturesInOrganizedCloud";
  indices.clear();
  if (features.size() != pixels.size())
    return fail (error,
                 method,
                 std::to_string (features.size()) + " features but " +
                     std::to_string (pixels.size()) + " pixels");
  if (cloud.height <= 1 ||
      static_cast<std::size_t> (cloud.width) * cloud.height != cloud.size())
    return fail (error, method, "the cloud is not organized");
  const int W = static_cast<int> (cloud.width), H = static_cast<int> (cloud.height);
  std::vector<bool> taken (cloud.size(), false);
  indices.reserve (features.size());
  for (std::size_t k = 0; k < features.size(); ++k) {
    const int u0 = static_cast<int> (std::lround (pixels[k].x)),
              v0 = static_cast<int> (std::lround (pixels[k].y));
    if (!std::isfinite (pixels[k].x) || !std::isfinite (pixels[k].y) || u0 < 0 ||
        v0 < 0 || u0 >= W || v0 >= H)
      return fail (
          error, method, "feature " + std::to_string (k) + " lies outside the image");
    int best = -1, best_d2 = 0;
    for (int dv = -2; dv <= 2; ++dv)
      for (int du = -2; du <= 2; ++du) {
        const int u = u0 + du, v = v0 + dv, d2 = du * du + dv * dv;
        if (u < 0 || v < 0 || u >= W || v >= H ||
            taken[static_cast<std::size_t> (v * W + u)])
          continue;
        if (best < 0 || d2 < best_d2) {
          best = v * W + u;
          best_d2 = d2;
        }
      }
    if (best < 0)
      return fail (error, method, "no free pixel near feature " + std::to_string (k));
    taken[static_cast<std::size_t> (best)] = true;
    cloud[static_cast<std::size_t> (best)] = features[k];
    indices.push_back (static_cast<pcl::index_t> (best));
  }
  return true;
}
} // namespace live_cluster
} // namespace pcl
