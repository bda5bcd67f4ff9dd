/*
 * pcl_live_cluster - RGB-D front end (see feature_tracker.h).
 */
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/exceptions.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "image_file_check.h"
#include "report_failure.h"
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/frontend/feature_tracker.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace fs = std::filesystem;

namespace pcl {
namespace live_cluster {
namespace {
using detail::fail;
} // namespace

FeatureTracker::FeatureTracker (const Parameters& params) : params_ (params) {}

void
FeatureTracker::reset()
{
  tracks_.clear();
  prev_pyramid_.clear();
  have_prev_ = false;
  have_keyframe_ = false;
  last_keyframe_pose_.setIdentity();
  frame_count_ = 0;
  keyframe_count_ = 0;
  next_id_ = 0;
  keyframe_counts_.clear();
  stats_ = FrameStatistics();
}

std::uint32_t
FeatureTracker::keyframeObservations (std::uint64_t id) const
{
  const auto it = keyframe_counts_.find (id);
  return it == keyframe_counts_.end() ? 0u : it->second;
}

float
FeatureTracker::depthAt (const cv::Mat& depth_m, const cv::Point2f& p) const
{
  if (!std::isfinite (p.x) || !std::isfinite (p.y))
    return 0.0f;
  const int x = static_cast<int> (std::lround (p.x)),
            y = static_cast<int> (std::lround (p.y));
  if (x < 0 || y < 0 || x >= depth_m.cols || y >= depth_m.rows)
    return 0.0f;
  const float lo = params_.min_depth, hi = params_.max_depth;
  const int r = std::max (0, std::min (params_.depth_window / 2, 7));
  // Median of the valid depths of the window: robust to noise and to holes
  // (the pixel itself may have none), a missing sample is never a value.
  float values[225];
  int n = 0, near = 0;
  for (int yy = std::max (0, y - r); yy <= std::min (depth_m.rows - 1, y + r); ++yy) {
    const float* row = depth_m.ptr<float> (yy);
    for (int xx = std::max (0, x - r); xx <= std::min (depth_m.cols - 1, x + r); ++xx)
      if (row[xx] >= lo && row[xx] <= hi) {
        values[n++] = row[xx];
        near += std::abs (xx - x) <= 1 && std::abs (yy - y) <= 1 ? 1 : 0;
      }
  }
  // Depth next to the pixel too (3x3): one-pixel holes are bridged, a pixel
  // inside a wider hole (a shadow beside an occluding edge) has no depth.
  // At most the whole window can be asked for (a 1x1 window: its pixel).
  const int need =
      std::min (std::max (1, params_.min_valid_depths), (2 * r + 1) * (2 * r + 1));
  if (n == 0 || n < need || (r >= 1 && near == 0))
    return 0.0f;
  std::nth_element (values, values + n / 2, values + n);
  return values[n / 2];
}

void
FeatureTracker::depthWindowStatistics (const cv::Mat& depth_m,
                                       const cv::Mat& valid,
                                       cv::Mat& valid_count,
                                       cv::Mat& depth_min,
                                       cv::Mat& depth_max,
                                       cv::Mat& valid_near) const
{
  // Min and max over the valid samples only: invalid ones become +inf for
  // the minimum and -inf for the maximum, so that they never win.
  const int r = std::max (0, std::min (params_.depth_window / 2, 7));
  cv::Mat for_min (
      depth_m.size(), CV_32F, cv::Scalar (std::numeric_limits<float>::infinity()));
  cv::Mat for_max (
      depth_m.size(), CV_32F, cv::Scalar (-std::numeric_limits<float>::infinity()));
  depth_m.copyTo (for_min, valid);
  depth_m.copyTo (for_max, valid);
  const cv::Mat kernel =
      cv::getStructuringElement (cv::MORPH_RECT, cv::Size (2 * r + 1, 2 * r + 1));
  cv::erode (for_min,
             depth_min,
             kernel,
             cv::Point (-1, -1),
             1,
             cv::BORDER_CONSTANT,
             cv::Scalar (std::numeric_limits<float>::infinity()));
  cv::dilate (for_max,
              depth_max,
              kernel,
              cv::Point (-1, -1),
              1,
              cv::BORDER_CONSTANT,
              cv::Scalar (-std::numeric_limits<float>::infinity()));
  cv::Mat ones;
  valid.convertTo (ones, CV_32F, 1.0 / 255.0);
  cv::boxFilter (ones,
                 valid_count,
                 CV_32F,
                 cv::Size (2 * r + 1, 2 * r + 1),
                 cv::Point (-1, -1),
                 false,
                 cv::BORDER_CONSTANT);
  if (r >= 1)
    cv::dilate (
        valid, valid_near, cv::Mat::ones (3, 3, CV_8U)); // valid depth within one pixel
  else
    valid_near = valid;
}

std::string
FrameStatistics::shortfallReason() const
{
  if (!detection_ran || detected >= detection_wanted)
    return std::string();
  std::ostringstream s;
  s << detected << " of " << detection_wanted << " wanted features found";
  if (!diagnosed)
    s << " (" << detection_candidates << " corners where depth allows, "
      << detection_candidates - std::min (detection_candidates, detected)
      << " dropped at the image border or without depth after sub-pixel refinement)";
  else if (corners > 0) {
    s << " (" << corners << " corners: ";
    const char* sep = "";
    auto part = [&] (std::size_t n, const char* what) {
      if (n) {
        s << sep << n << ' ' << what;
        sep = ", ";
      }
    };
    part (corners_no_depth, "without valid depth around them");
    part (corners_depth_step, "on depth edges");
    part (corners_near_tracks, "next to live tracks");
    if (!corners_no_depth && !corners_depth_step && !corners_near_tracks)
      s << "all usable";
    s << ')';
  }
  else
    s << " (no corner in the image)";
  s << "; depth " << static_cast<int> (std::lround (100.0 * depth_valid_fraction))
    << " % valid";
  return s.str();
}

bool
FeatureTracker::insidePatchBorder (const cv::Point2f& p, int width, int height) const
{
  const int half = std::max (0, params_.patch_size / 2);
  const long x = std::lround (p.x), y = std::lround (p.y);
  return x - half >= 0 && y - half >= 0 &&
         x - half + params_.patch_size - 1 <= width - 1 &&
         y - half + params_.patch_size - 1 <= height - 1 && std::isfinite (p.x) &&
         std::isfinite (p.y);
}

void
FeatureTracker::detect (const cv::Mat& gray,
                        const RgbdFrame& frame,
                        const cv::Mat& valid_count,
                        const cv::Mat& depth_min,
                        const cv::Mat& depth_max,
                        const cv::Mat& valid_near)
{
  const int wanted = params_.max_features - static_cast<int> (tracks_.size());
  if (wanted <= 0)
    return;
  stats_.detection_ran = true;
  stats_.detection_wanted = static_cast<std::size_t> (wanted);
  const int W = gray.cols, H = gray.rows;
  const int half = std::max (0, params_.patch_size / 2);
  // Feasible pixels: patch inside the image, enough valid depths in the
  // depth window and no depth edge among them (min / max of the valid ones).
  const int window = 2 * std::max (0, std::min (params_.depth_window / 2, 7)) + 1;
  const float min_valid =
      static_cast<float> (
          std::min (std::max (1, params_.min_valid_depths), window * window)) -
      0.5f;
  const float step = static_cast<float> (params_.max_detection_depth_step);
  const float noise =
      3.0f * static_cast<float> (std::max (0.0, params_.detection_depth_noise));
  auto feasible = [&] (int x, int y, int& why) // why: 1 no depth, 2 depth edge
  {
    if (!(valid_count.at<float> (y, x) >= min_valid) ||
        !valid_near.at<std::uint8_t> (y, x))
      return why = 1, false;
    const float a = depth_min.at<float> (y, x), b = depth_max.at<float> (y, x);
    if (step > 0.0f && !(b - a <= step * a + noise * a * a))
      return why = 2, false;
    return true;
  };
  cv::Mat mask (H, W, CV_8U, cv::Scalar (0));
  const int x0 = half, x1 = W - 1 - (params_.patch_size - 1 - half);
  const int y0 = half, y1 = H - 1 - (params_.patch_size - 1 - half);
  for (int y = y0; y <= y1; ++y) {
    std::uint8_t* m = mask.ptr<std::uint8_t> (y);
    for (int x = x0; x <= x1; ++x) {
      int why = 0;
      if (feasible (x, y, why))
        m[x] = 255;
    }
  }
  const int radius = static_cast<int> (std::ceil (params_.min_distance));
  for (const auto& t : tracks_)
    cv::circle (mask,
                cv::Point (static_cast<int> (std::lround (t.pixel.x)),
                           static_cast<int> (std::lround (t.pixel.y))),
                radius,
                cv::Scalar (0),
                cv::FILLED);

  // shiTomasiCorners is cv::goodFeaturesToTrack for 3x3 blocks, in a fraction
  // of its time; other block sizes go to OpenCV.
  std::vector<cv::Point2f> corners;
  if (params_.block_size == 3 && gray.type() == CV_8UC1)
    corners = shiTomasiCorners (
        gray, mask, wanted, params_.quality_level, params_.min_distance);
  else
    cv::goodFeaturesToTrack (gray,
                             corners,
                             wanted,
                             params_.quality_level,
                             params_.min_distance,
                             mask,
                             params_.block_size,
                             false,
                             0.04);
  stats_.detection_candidates = corners.size();
  if (static_cast<int> (corners.size()) < wanted) {
    stats_.diagnosed = true;
    // Fewer than wanted: find out why, with the corners the detector sees
    // without the depth conditions (only then, to keep detection cheap).
    cv::Mat border_mask (H, W, CV_8U, cv::Scalar (0));
    if (x1 >= x0 && y1 >= y0)
      border_mask (cv::Rect (x0, y0, x1 - x0 + 1, y1 - y0 + 1)).setTo (255);
    std::vector<cv::Point2f> all;
    if (params_.block_size == 3 && gray.type() == CV_8UC1)
      all = shiTomasiCorners (gray,
                              border_mask,
                              params_.max_features,
                              params_.quality_level,
                              params_.min_distance);
    else
      cv::goodFeaturesToTrack (gray,
                               all,
                               params_.max_features,
                               params_.quality_level,
                               params_.min_distance,
                               border_mask,
                               params_.block_size,
                               false,
                               0.04);
    stats_.corners = all.size();
    for (const auto& c : all) {
      const int x = static_cast<int> (std::lround (c.x)),
                y = static_cast<int> (std::lround (c.y));
      int why = 0;
      if (!feasible (x, y, why))
        ++(why == 1 ? stats_.corners_no_depth : stats_.corners_depth_step);
      else if (mask.at<std::uint8_t> (y, x) == 0)
        ++stats_.corners_near_tracks;
    }
  }
  if (corners.empty())
    return;
  if (params_.subpixel)
    cv::cornerSubPix (
        gray,
        corners,
        cv::Size (2, 2),
        cv::Size (-1, -1),
        cv::TermCriteria (cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.03));

  const Eigen::Isometry3d& T = frame.camera_to_world;
  // A new feature's id is its birth frame and pixel (featureIdAt), not a
  // running count: a count shifts every later id by one as soon as one track
  // is kept in one run and dropped in another (millimetres of pose apart),
  // so that the same id names other corners in two runs of one sequence.
  std::vector<std::uint64_t> frame_ids;
  for (const auto& c : corners) {
    if (!insidePatchBorder (c, W, H))
      continue;
    const float d = depthAt (frame.depth_m, c);
    if (d <= 0.0f)
      continue;
    const std::uint64_t id = featureIdAt (frame_count_, c, W, H);
    // Two corners rounding to one pixel (only with min_distance < 1 px):
    // the weaker one is dropped, ids stay unique.
    if (std::find (frame_ids.begin(), frame_ids.end(), id) != frame_ids.end())
      continue;
    frame_ids.push_back (id);
    FeatureTrack t;
    t.id = id;
    ++next_id_;
    t.pixel = c;
    t.depth = d;
    t.world_first = T * backProjectPixel (frame.K, c.x, c.y, d);
    t.world = t.world_first;
    t.world_reference = t.world_first;
    t.pixel_reference = c;
    t.first_frame = frame_count_;
    t.frames_tracked = 1;
    t.keyframe_count = 0;
    tracks_.push_back (t);
    ++stats_.detected;
  }
}

FeatureTracker::FrameStatus
FeatureTracker::processFrame (const RgbdFrame& frame,
                              TrackerKeyframe* keyframe,
                              std::string* error)
{
  const char* method = "FeatureTracker::processFrame";
  if (frame.bgr.empty() || frame.bgr.type() != CV_8UC3)
    return fail (error,
                 method,
                 "frame '" + frame.name +
                     "': colour image must be non-empty 8-bit BGR"),
           FrameStatus::Invalid;
  if (frame.depth_m.type() != CV_32FC1 || frame.depth_m.size() != frame.bgr.size())
    return fail (error,
                 method,
                 "frame '" + frame.name +
                     "': depth must be CV_32F of the colour image's size"),
           FrameStatus::Invalid;
  if (!frame.K.valid())
    return fail (error, method, "frame '" + frame.name + "': invalid intrinsics"),
           FrameStatus::Invalid;
  if (!frame.camera_to_world.matrix().allFinite())
    return fail (error, method, "frame '" + frame.name + "': non-finite pose"),
           FrameStatus::Invalid;
  if (params_.max_features <= 0 || params_.patch_size < 1 || params_.lk_window < 3 ||
      params_.lk_levels < 0)
    return fail (error, method, "invalid parameters"), FrameStatus::Invalid;

  stats_ = FrameStatistics();
  stats_.tracks_in = tracks_.size();
  const int W = frame.bgr.cols, H = frame.bgr.rows;
  cv::Mat gray;
  cv::cvtColor (frame.bgr, gray, cv::COLOR_BGR2GRAY);
  const cv::Size win (params_.lk_window, params_.lk_window);
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid (gray, pyramid, win, params_.lk_levels, true);

  const Eigen::Isometry3d& T = frame.camera_to_world;
  const Eigen::Isometry3d T_inv = T.inverse();

  // ---- track
  if (have_prev_ && prev_size_ == gray.size() && !tracks_.empty()) {
    std::vector<cv::Point2f> p0 (tracks_.size()), p1, pb;
    for (std::size_t k = 0; k < tracks_.size(); ++k)
      p0[k] = tracks_[k].pixel;
    std::vector<unsigned char> st_f, st_b;
    std::vector<float> err;
    const cv::TermCriteria term (cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                 params_.lk_max_iterations,
                                 params_.lk_epsilon);
    cv::calcOpticalFlowPyrLK (
        prev_pyramid_, pyramid, p0, p1, st_f, err, win, params_.lk_levels, term);
    pb = p0; // initial guess for the backward flow
    cv::calcOpticalFlowPyrLK (pyramid,
                              prev_pyramid_,
                              p1,
                              pb,
                              st_b,
                              err,
                              win,
                              params_.lk_levels,
                              term,
                              cv::OPTFLOW_USE_INITIAL_FLOW);
    const double fb2 =
        params_.max_forward_backward_error * params_.max_forward_backward_error;
    const double rep2 = params_.max_reprojection_error * params_.max_reprojection_error;
    std::size_t kept = 0;
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      FeatureTrack& t = tracks_[k];
      const cv::Point2f d = pb[k] - p0[k];
      if (!st_f[k] || !st_b[k] || !(d.x * d.x + d.y * d.y <= fb2)) {
        ++stats_.lost_flow;
        continue;
      }
      const cv::Point2f p = p1[k];
      if (!insidePatchBorder (p, W, H)) {
        ++stats_.lost_border;
        continue;
      }
      const float z = depthAt (frame.depth_m, p);
      if (z <= 0.0f && static_cast<int> (t.frames_without_depth) >=
                           std::max (0, params_.max_frames_without_depth)) {
        ++stats_.lost_depth;
        continue;
      }
      double u, v;
      bool ok = projectPoint (frame.K, T_inv * t.world_reference, u, v);
      if (ok) {
        const double e2 = (u - p.x) * (u - p.x) + (v - p.y) * (v - p.y);
        if (params_.max_reprojection_error_ratio > 0.0) {
          const double moved =
              std::hypot (u - t.pixel_reference.x, v - t.pixel_reference.y);
          const double lim = params_.max_reprojection_error +
                             params_.max_reprojection_error_ratio * moved;
          ok = e2 <= lim * lim;
        }
        else
          ok = e2 <= rep2;
      }
      if (!ok) {
        ++stats_.lost_reprojection;
        continue;
      }
      if (z <= 0.0f) {
        // A hole at its pixel: the track lives on its 2D match alone (the
        // reprojection test above) and keeps its last measured point.
        t.pixel = p;
        ++t.frames_without_depth;
        ++t.frames_tracked;
        ++stats_.kept_without_depth;
        tracks_[kept++] = t;
        continue;
      }
      const Eigen::Vector3d w = T * backProjectPixel (frame.K, p.x, p.y, z);
      if ((w - t.world_reference).norm() > params_.max_relative_3d_error * z) {
        ++stats_.lost_3d;
        continue;
      }
      t.pixel = p;
      t.depth = z;
      t.world = w;
      t.frames_without_depth = 0;
      if (params_.reference == Parameters::Reference::PreviousFrame) {
        t.world_reference = w;
        t.pixel_reference = p;
      }
      ++t.frames_tracked;
      tracks_[kept++] = t;
    }
    tracks_.resize (kept);
  }
  else
    tracks_.clear(); // first frame, or the image size changed

  // ---- keyframe decision
  bool is_keyframe = !have_keyframe_;
  if (!is_keyframe) {
    const Eigen::Isometry3d rel = last_keyframe_pose_.inverse() * T;
    const double dt = rel.translation().norm();
    const double angle = Eigen::AngleAxisd (rel.rotation()).angle() * 180.0 / M_PI;
    is_keyframe =
        dt > params_.keyframe_translation || angle > params_.keyframe_rotation_deg;
  }

  // ---- refill
  const cv::Mat valid = (frame.depth_m >= params_.min_depth) &
                        (frame.depth_m <= params_.max_depth); // NaN: false
  stats_.depth_valid_fraction =
      cv::countNonZero (valid) / static_cast<double> (frame.depth_m.total());
  if (is_keyframe || static_cast<double> (tracks_.size()) <
                         params_.refill_ratio * params_.max_features) {
    cv::Mat valid_count, depth_min, depth_max, valid_near;
    depthWindowStatistics (
        frame.depth_m, valid, valid_count, depth_min, depth_max, valid_near);
    detect (gray, frame, valid_count, depth_min, depth_max, valid_near);
  }

  prev_pyramid_ = std::move (pyramid);
  prev_size_ = gray.size();
  have_prev_ = true;
  stats_.tracks_out = tracks_.size();
  stats_.keyframe = is_keyframe;
  const std::size_t this_frame = frame_count_++;
  if (!is_keyframe)
    return FrameStatus::Tracked;

  have_keyframe_ = true;
  last_keyframe_pose_ = T;
  const std::size_t kf_index = keyframe_count_++;
  for (auto& t : tracks_) {
    keyframe_counts_[t.id] = ++t.keyframe_count;
    if (params_.reference == Parameters::Reference::LastKeyframe) {
      t.world_reference = t.world;
      t.pixel_reference = t.pixel;
    }
  }

  if (keyframe) {
    TrackerKeyframe& kf = *keyframe;
    kf.keyframe_index = kf_index;
    kf.frame_index = this_frame;
    kf.timestamp = frame.timestamp;
    kf.name = frame.name;
    kf.cloud.reset (new pcl::PointCloud<pcl::PointXYZRGBL>);
    kf.cloud->points.resize (tracks_.size());
    kf.cloud->width = static_cast<std::uint32_t> (tracks_.size());
    kf.cloud->height = 1;
    kf.cloud->is_dense = true;
    kf.ids.resize (tracks_.size());
    kf.pixels.resize (tracks_.size());
    kf.keyframe_counts.resize (tracks_.size());
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      const FeatureTrack& t = tracks_[k];
      pcl::PointXYZRGBL& q = (*kf.cloud)[k];
      q.x = static_cast<float> (t.world.x());
      q.y = static_cast<float> (t.world.y());
      q.z = static_cast<float> (t.world.z());
      const int x = static_cast<int> (std::lround (t.pixel.x)),
                y = static_cast<int> (std::lround (t.pixel.y));
      const cv::Vec3b c = frame.bgr.at<cv::Vec3b> (y, x);
      q.b = c[0];
      q.g = c[1];
      q.r = c[2];
      q.a = 255;
      q.label = static_cast<std::uint32_t> (t.id);
      kf.ids[k] = t.id;
      kf.pixels[k] = t.pixel;
      kf.keyframe_counts[k] = t.keyframe_count;
    }
    kf.cloud->sensor_origin_ =
        Eigen::Vector4f (static_cast<float> (T.translation().x()),
                         static_cast<float> (T.translation().y()),
                         static_cast<float> (T.translation().z()),
                         0.0f);
    kf.cloud->sensor_orientation_ = Eigen::Quaternionf (T.rotation().cast<float>());
    kf.bgr = frame.bgr.clone();
    kf.K = frame.K;
    kf.camera_to_world = T;
  }
  return FrameStatus::Keyframe;
}

// ------------------------------------------------------------------ I/O

std::string
keyframeStem (std::size_t index)
{
  char buf[64];
  std::snprintf (buf, sizeof (buf), "keyframe-%06zu", index);
  return buf;
}

bool
saveKeyframe (const TrackerKeyframe& kf,
              const std::string& dir,
              const std::string& stem_in,
              std::string* error)
{
  const char* method = "saveKeyframe";
  if (!kf.cloud)
    return fail (error, method, "keyframe has no cloud");
  if (kf.ids.size() != kf.cloud->size() || kf.pixels.size() != kf.cloud->size())
    return fail (error, method, "keyframe cloud, ids and pixels differ in size");
  std::error_code ec;
  fs::create_directories (dir, ec);
  if (!fs::is_directory (dir, ec))
    return fail (error, method, dir + ": cannot create folder");
  const std::string stem = stem_in.empty() ? keyframeStem (kf.keyframe_index) : stem_in;
  const fs::path base = fs::path (dir) / stem;
  const std::string pcd = base.string() + ".pcd";
  // savePCDFileBinaryCompressed refuses empty clouds; write ASCII then (the
  // viewpoint is kept either way).
  // PCL's writers also throw (pcl::IOException): no exception crosses the API.
  int rc = -1;
  try {
    rc = kf.cloud->empty() ? pcl::io::savePCDFileASCII (pcd, *kf.cloud)
                           : pcl::io::savePCDFileBinaryCompressed (pcd, *kf.cloud);
  }
  catch (const pcl::PCLException&) {
    rc = -1;
  }
  if (rc != 0)
    return fail (error, method, pcd + ": cannot write PCD");
  if (!kf.bgr.empty() && !detail::writeImageNoThrow (base.string() + ".png", kf.bgr))
    return fail (error, method, base.string() + ".png: cannot write image");
  if (kf.K.valid() &&
      !writeIntrinsicsFile (base.string() + ".intrinsics.txt", kf.K, error))
    return false;
  std::ofstream f (base.string() + ".features.txt");
  if (!f)
    return fail (
        error, method, base.string() + ".features.txt: cannot open for writing");
  f << "# id u v keyframe_count\n";
  f.precision (9);
  for (std::size_t k = 0; k < kf.ids.size(); ++k)
    f << kf.ids[k] << ' ' << kf.pixels[k].x << ' ' << kf.pixels[k].y << ' '
      << (k < kf.keyframe_counts.size() ? kf.keyframe_counts[k] : 0u) << '\n';
  if (!f)
    return fail (error, method, base.string() + ".features.txt: write failed");
  return true;
}

bool
loadKeyframe (const std::string& pcd_path, TrackerKeyframe& kf, std::string* error)
{
  const char* method = "loadKeyframe";
  std::error_code ec;
  if (!fs::exists (pcd_path, ec))
    return fail (error, method, pcd_path + ": file does not exist");
  TrackerKeyframe out;
  out.cloud.reset (new pcl::PointCloud<pcl::PointXYZRGBL>);
  int rc = -1;
  try {
    rc = pcl::io::loadPCDFile (pcd_path, *out.cloud);
  }
  catch (const pcl::PCLException&) {
    rc = -1;
  }
  if (rc != 0)
    return fail (error, method, pcd_path + ": cannot read PCD");
  std::string base = pcd_path;
  if (base.size() > 4 && base.compare (base.size() - 4, 4, ".pcd") == 0)
    base.resize (base.size() - 4);
  out.name = fs::path (base).filename().string();
  out.camera_to_world.setIdentity();
  out.camera_to_world.linear() =
      out.cloud->sensor_orientation_.normalized().toRotationMatrix().cast<double>();
  out.camera_to_world.translation() =
      out.cloud->sensor_origin_.head<3>().cast<double>();
  if (fs::exists (base + ".png", ec)) {
    out.bgr = detail::readImageNoThrow (base + ".png", cv::IMREAD_COLOR);
    if (out.bgr.empty())
      return fail (error, method, base + ".png: cannot decode image");
  }
  if (fs::exists (base + ".intrinsics.txt", ec) &&
      !readIntrinsicsFile (base + ".intrinsics.txt", out.K, error))
    return false;
  const std::size_t n = out.cloud->size();
  out.ids.resize (n);
  out.pixels.assign (n, cv::Point2f (-1.0f, -1.0f));
  out.keyframe_counts.assign (n, 0u);
  for (std::size_t k = 0; k < n; ++k)
    out.ids[k] = (*out.cloud)[k].label;
  const std::string feat = base + ".features.txt";
  if (fs::exists (feat, ec)) {
    std::ifstream f (feat);
    std::string line;
    std::size_t k = 0, line_no = 0;
    while (std::getline (f, line)) {
      ++line_no;
      if (line.empty() || line[0] == '#')
        continue;
      std::istringstream s (line);
      std::uint64_t id;
      float u, v;
      std::uint32_t c;
      if (!(s >> id >> u >> v >> c))
        return fail (error,
                     method,
                     feat + ":" + std::to_string (line_no) +
                         ": expected 'id u v keyframe_count'");
      if (k >= n)
        return fail (error, method, feat + ": more lines than points in " + pcd_path);
      if (static_cast<std::uint32_t> (id) != (*out.cloud)[k].label)
        return fail (error,
                     method,
                     feat + ":" + std::to_string (line_no) +
                         ": id does not match the point's label");
      out.ids[k] = id;
      out.pixels[k] = cv::Point2f (u, v);
      out.keyframe_counts[k] = c;
      ++k;
    }
    if (k != n)
      return fail (error, method, feat + ": fewer lines than points in " + pcd_path);
  }
  else if (out.K.valid()) {
    const Eigen::Isometry3d inv = out.camera_to_world.inverse();
    for (std::size_t k = 0; k < n; ++k) {
      double u, v;
      if (projectPoint (
              out.K, inv * (*out.cloud)[k].getVector3fMap().cast<double>(), u, v))
        out.pixels[k] = cv::Point2f (static_cast<float> (u), static_cast<float> (v));
    }
  }
  kf = std::move (out);
  return true;
}
} // namespace live_cluster
} // namespace pcl
