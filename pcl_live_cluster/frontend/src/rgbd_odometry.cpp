/*
 * pcl_live_cluster - frame-to-keyframe RGB-D odometry (see rgbd_odometry.h).
 */
#include <Eigen/Dense>

#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>

#include <pcl_live_cluster/frontend/rgbd_odometry.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl {
namespace live_cluster {
namespace {
constexpr double kDegree = M_PI / 180.0;

double
rotationDeg (const Eigen::Isometry3d& t)
{
  return Eigen::AngleAxisd (t.rotation()).angle() / kDegree;
}

cv::Mat
toCv (const Eigen::Isometry3d& t)
{
  cv::Mat m (4, 4, CV_64F);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      m.at<double> (r, c) = t.matrix() (r, c);
  return m;
}

bool
say (std::string* why, const std::string& text)
{
  if (why)
    *why = text;
  return false;
}

std::string
format (double v, int digits = 3)
{
  char buf[32];
  std::snprintf (buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
/** Depth at \a size: each pixel the nearest valid depth of its block of the
 * full image. Not an average (across an occluding edge it makes points on
 * neither surface) nor the block's centre pixel (depth forward-warped onto the
 * colour camera misses whole rows and columns: realsense-box keeps a third of
 * its pixels and the normals of ICP need neighbours). */
cv::Mat
shrinkDepth (const cv::Mat& depth_m, const cv::Size& size)
{
  cv::Mat out (size, CV_32F, cv::Scalar (0));
  for (int v = 0; v < size.height; ++v) {
    const int y0 = v * depth_m.rows / size.height;
    const int y1 = std::max (y0 + 1, (v + 1) * depth_m.rows / size.height);
    float* dst = out.ptr<float> (v);
    for (int u = 0; u < size.width; ++u) {
      const int x0 = u * depth_m.cols / size.width;
      const int x1 = std::max (x0 + 1, (u + 1) * depth_m.cols / size.width);
      float best = 0.0f;
      for (int y = y0; y < y1; ++y) {
        const float* src = depth_m.ptr<float> (y);
        for (int x = x0; x < x1; ++x)
          if (src[x] > 0.0f && (best == 0.0f || src[x] < best))
            best = src[x];
      }
      dst[u] = best;
    }
  }
  return out;
}
} // namespace

struct RgbdOdometry::Impl {
  /** A frame the odometry can align to: its cv::rgbd cache, its depth at the
   * odometry's scale and its camera-to-world pose. */
  struct Reference {
    cv::Ptr<cv::rgbd::OdometryFrame> frame;
    cv::Mat depth;
    Eigen::Isometry3d pose;
  };

  cv::Ptr<cv::rgbd::Odometry> odometry;
  cv::Size size;
  /** Intrinsics at the odometry's scale. */
  double fx = 0, fy = 0, cx = 0, cy = 0;
  /** The current keyframe first, then earlier ones. */
  std::vector<Reference> keyframes;
  /** The last frame with a pose. */
  Reference previous;
  bool has_previous = false;
  /** Frames since the last pose (refused ones count). */
  std::size_t since_last = 0;

  /** Of the points of \a depth (every second pixel) moved by \a
   * camera_to_reference into \a ref: the fraction of those landing on valid
   * reference depth that lie within \a distance of it (\a inliers), and the
   * fraction of all valid points that do (\a overlap). */
  void
  alignment (const cv::Mat& depth,
             const Reference& ref,
             const Eigen::Isometry3d& camera_to_reference,
             float distance,
             double& inliers,
             double& overlap) const
  {
    const Eigen::Matrix3f R = camera_to_reference.rotation().cast<float>();
    const Eigen::Vector3f t = camera_to_reference.translation().cast<float>();
    std::size_t valid = 0, landed = 0, close = 0;
    for (int v = 0; v < depth.rows; v += 2) {
      const float* row = depth.ptr<float> (v);
      for (int u = 0; u < depth.cols; u += 2) {
        const float z = row[u];
        if (!(z > 0.0f))
          continue;
        ++valid;
        const Eigen::Vector3f p =
            R * Eigen::Vector3f (static_cast<float> ((u - cx) / fx) * z,
                                 static_cast<float> ((v - cy) / fy) * z,
                                 z) +
            t;
        if (!(p.z() > 0.0f))
          continue;
        const int ur = static_cast<int> (std::lround (fx * p.x() / p.z() + cx));
        const int vr = static_cast<int> (std::lround (fy * p.y() / p.z() + cy));
        if (ur < 0 || vr < 0 || ur >= ref.depth.cols || vr >= ref.depth.rows)
          continue;
        const float zr = ref.depth.at<float> (vr, ur);
        if (!(zr > 0.0f))
          continue;
        ++landed;
        if (std::abs (zr - p.z()) <= distance)
          ++close;
      }
    }
    inliers = landed ? static_cast<double> (close) / static_cast<double> (landed) : 0.0;
    overlap = valid ? static_cast<double> (close) / static_cast<double> (valid) : 0.0;
  }
};

RgbdOdometry::RgbdOdometry (const RgbdOdometryParameters& params)
: impl_ (new Impl), params_ (params)
{}

RgbdOdometry::~RgbdOdometry() = default;

void
RgbdOdometry::setParameters (const RgbdOdometryParameters& params)
{
  params_ = params;
  impl_.reset (new Impl); // the next frame starts again at the initial pose
}

bool
RgbdOdometry::track (const cv::Mat& bgr,
                     const cv::Mat& depth_m,
                     const PinholeIntrinsics& K,
                     Eigen::Isometry3d& camera_to_world,
                     std::string* why)
{
  ++frames_;
  if (bgr.empty() || bgr.type() != CV_8UC3 || depth_m.type() != CV_32F ||
      depth_m.size() != bgr.size() || !K.valid() ||
      !(params_.scale > 0.0 && params_.scale <= 1.0)) {
    ++refused_;
    return say (why,
                "odometry needs an 8-bit colour image, a CV_32F depth image of its "
                "size, valid intrinsics and a scale in (0, 1]");
  }
  Impl& d = *impl_;
  const double s = params_.scale;
  cv::Mat gray, depth;
  cv::cvtColor (bgr, gray, cv::COLOR_BGR2GRAY);
  if (s < 1.0) {
    cv::Mat g;
    cv::resize (gray, g, cv::Size(), s, s, cv::INTER_AREA);
    depth = shrinkDepth (depth_m, g.size());
    gray = g;
  }
  else
    depth = depth_m.clone();
  // cv::rgbd reads 0 as a depth, not as missing: missing is NaN.
  cv::Mat odometry_depth = depth.clone();
  odometry_depth.setTo (std::numeric_limits<float>::quiet_NaN(), depth <= 0.0f);
  if (!d.odometry || d.size != gray.size()) {
    // Pixel centres: u' + 0.5 = s (u + 0.5).
    d.fx = s * K.fx;
    d.fy = s * K.fy;
    d.cx = s * (K.cx + 0.5) - 0.5;
    d.cy = s * (K.cy + 0.5) - 0.5;
    const cv::Mat k = (cv::Mat_<float> (3, 3) << d.fx, 0, d.cx, 0, d.fy, d.cy, 0, 0, 1);
    switch (params_.method) {
    case RgbdOdometryParameters::Method::Icp: {
      auto o = cv::rgbd::ICPOdometry::create (
          k, params_.min_depth, params_.max_depth, params_.max_depth_diff);
      o->setMaxTranslation (params_.max_translation);
      o->setMaxRotation (params_.max_rotation_deg);
      o->setMaxPointsPart (params_.max_points_part);
      d.odometry = o;
      break;
    }
    case RgbdOdometryParameters::Method::FastIcp: {
      // OpenCV's bilateral smoothing (sigma 0.04 m, 4.5 px, 7 x 7) is sized
      // for full resolution.
      d.odometry = cv::rgbd::FastICPOdometry::create (
          k,
          params_.max_depth_diff,
          static_cast<float> (30.0 * kDegree),
          0.04f,
          static_cast<float> (std::max (1, params_.smoothing_kernel)) / 2.0f,
          std::max (1, params_.smoothing_kernel));
      break;
    }
    case RgbdOdometryParameters::Method::Rgbd: {
      auto o = cv::rgbd::RgbdOdometry::create (
          k, params_.min_depth, params_.max_depth, params_.max_depth_diff);
      o->setMaxTranslation (params_.max_translation);
      o->setMaxRotation (params_.max_rotation_deg);
      o->setMaxPointsPart (params_.max_points_part);
      d.odometry = o;
      break;
    }
    default: {
      auto o = cv::rgbd::RgbdICPOdometry::create (
          k, params_.min_depth, params_.max_depth, params_.max_depth_diff);
      o->setMaxTranslation (params_.max_translation);
      o->setMaxRotation (params_.max_rotation_deg);
      o->setMaxPointsPart (params_.max_points_part);
      d.odometry = o;
    }
    }
    d.size = gray.size();
    d.keyframes.clear();
    d.has_previous = false;
  }
  Impl::Reference current;
  current.depth = depth;
  // Depth outside the range takes no part in the check either.
  current.depth.setTo (0.0f, (depth < params_.min_depth) | (depth > params_.max_depth));
  // FastICP (KinFu's) reads 0 as missing and has no depth range of its own.
  if (params_.method == RgbdOdometryParameters::Method::FastIcp)
    odometry_depth = current.depth;
  current.frame = cv::rgbd::OdometryFrame::create (gray, odometry_depth);
  try {
    d.odometry->prepareFrameCache (current.frame, cv::rgbd::OdometryFrame::CACHE_ALL);
  }
  catch (const cv::Exception& e) {
    ++refused_;
    return say (why, std::string ("odometry cannot use the frame: ") + e.what());
  }
  if (d.keyframes.empty()) {
    current.pose = initial_pose_;
    d.keyframes.push_back (current);
    d.previous = current;
    d.has_previous = true;
    d.since_last = 0;
    ++keyframes_;
    last_inliers_ = 1.0;
    camera_to_world = current.pose;
    return true;
  }
  ++d.since_last;
  const Eigen::Isometry3d last_pose = d.previous.pose;
  // Candidates: the current keyframe; then the previous frame (when the
  // keyframe no longer overlaps enough); then the earlier keyframes nearest
  // to the last pose (re-anchoring after a refusal).
  std::vector<const Impl::Reference*> candidates;
  candidates.push_back (&d.keyframes.front());
  if (d.has_previous && d.previous.frame != d.keyframes.front().frame)
    candidates.push_back (&d.previous);
  {
    std::vector<const Impl::Reference*> older;
    for (std::size_t k = 1; k < d.keyframes.size(); ++k)
      older.push_back (&d.keyframes[k]);
    std::stable_sort (
        older.begin(),
        older.end(),
        [&] (const Impl::Reference* a, const Impl::Reference* b) {
          return (a->pose.translation() - last_pose.translation()).norm() <
                 (b->pose.translation() - last_pose.translation()).norm();
        });
    candidates.insert (candidates.end(), older.begin(), older.end());
  }
  const double steps = static_cast<double> (d.since_last);
  std::string refusal = "no estimate converged";
  std::size_t used = candidates.size();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double inliers = 0.0, overlap = 0.0;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const Impl::Reference& ref = *candidates[k];
    cv::Ptr<cv::rgbd::OdometryFrame> ref_frame = ref.frame;
    cv::Mat rt;
    bool converged = false;
    try {
      // rt: dst_p = rt * src_p with the frame as source, the reference as
      // destination, i.e. camera-to-reference; initialised at the last pose.
      // FastICPOdometry (opencv_contrib 4.6) ignores the initial transform:
      // it starts at the reference's pose and covers the whole motion since
      // the keyframe in its fixed iterations. Refining its result to
      // convergence changes the error of 8-frame pairs of the shared
      // sequences by under 0.1 mm (docs/experiments.md, "the ATE target").
      converged = d.odometry->compute (
          current.frame, ref_frame, rt, toCv (ref.pose.inverse() * last_pose));
    }
    catch (const cv::Exception& e) {
      refusal = std::string ("OpenCV: ") + e.what();
      continue;
    }
    if (!converged || rt.empty()) {
      refusal = "no estimate converged within " + format (params_.max_translation, 2) +
                " m / " + format (params_.max_rotation_deg, 1) +
                " deg of the reference";
      continue;
    }
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        m (r, c) = rt.at<double> (r, c);
    if (!m.allFinite()) {
      refusal = "the estimate is not finite";
      continue;
    }
    Eigen::Isometry3d rel;
    rel.matrix() = m;
    const Eigen::Isometry3d candidate = ref.pose * rel;
    const Eigen::Isometry3d step = last_pose.inverse() * candidate;
    const double t = step.translation().norm() / steps, r = rotationDeg (step) / steps;
    if (t > params_.max_frame_translation || r > params_.max_frame_rotation_deg) {
      refusal = "the camera would have moved " + format (t) + " m, " + format (r, 1) +
                " deg per frame (limit " + format (params_.max_frame_translation) +
                " m, " + format (params_.max_frame_rotation_deg, 1) + " deg)";
      continue;
    }
    d.alignment (depth,
                 ref,
                 rel,
                 static_cast<float> (params_.inlier_distance),
                 inliers,
                 overlap);
    if (inliers < params_.min_inlier_fraction) {
      refusal = "only " + format (100.0 * inliers, 1) +
                " % of the points align within " + format (params_.inlier_distance) +
                " m (limit " + format (100.0 * params_.min_inlier_fraction, 1) + " %)";
      continue;
    }
    pose = candidate;
    used = k;
    break;
  }
  if (used == candidates.size()) {
    ++refused_;
    return say (why,
                "odometry refused the frame (" + refusal + "; " +
                    std::to_string (candidates.size()) + " reference frame" +
                    (candidates.size() == 1 ? "" : "s") + " tried)");
  }
  if (used > 0)
    ++reanchored_;
  const bool frame_to_frame = candidates[used] == &d.previous;
  const std::size_t anchor =
      frame_to_frame ? 0
                     : static_cast<std::size_t> (candidates[used] - d.keyframes.data());
  current.pose = pose;
  last_inliers_ = inliers;
  d.previous = current;
  d.since_last = 0;
  camera_to_world = pose;
  if (frame_to_frame) {
    // Aligned to the previous frame only: the keyframe no longer covers the
    // view, this frame replaces it.
    d.keyframes.insert (d.keyframes.begin(), current);
    ++keyframes_;
  }
  else {
    // Re-anchored on an earlier keyframe: it becomes the current one.
    std::rotate (d.keyframes.begin(),
                 d.keyframes.begin() + static_cast<std::ptrdiff_t> (anchor),
                 d.keyframes.begin() + static_cast<std::ptrdiff_t> (anchor) + 1);
    // A new keyframe when the camera has moved away from it or it no longer
    // covers the view.
    const Eigen::Isometry3d from_ref = d.keyframes.front().pose.inverse() * pose;
    if (from_ref.translation().norm() > params_.keyframe_translation ||
        rotationDeg (from_ref) > params_.keyframe_rotation_deg ||
        overlap < params_.keyframe_overlap) {
      d.keyframes.insert (d.keyframes.begin(), current);
      ++keyframes_;
    }
  }
  while (d.keyframes.size() > params_.anchors + 1)
    d.keyframes.pop_back();
  return true;
}

double
absoluteTrajectoryError (const std::vector<Eigen::Isometry3d>& estimated,
                         const std::vector<Eigen::Isometry3d>& truth,
                         double* max_error)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (max_error)
    *max_error = nan;
  if (estimated.size() != truth.size() || estimated.size() < 3)
    return nan;
  const Eigen::Index n = static_cast<Eigen::Index> (estimated.size());
  Eigen::Matrix3Xd p (3, n), q (3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    p.col (i) = estimated[static_cast<std::size_t> (i)].translation();
    q.col (i) = truth[static_cast<std::size_t> (i)].translation();
  }
  const Eigen::Matrix4d a = Eigen::umeyama (p, q, false);
  double sum = 0.0, worst = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double e =
        (a.topLeftCorner<3, 3>() * p.col (i) + a.topRightCorner<3, 1>() - q.col (i))
            .norm();
    sum += e * e;
    worst = std::max (worst, e);
  }
  if (max_error)
    *max_error = worst;
  return std::sqrt (sum / static_cast<double> (n));
}
} // namespace live_cluster
} // namespace pcl
