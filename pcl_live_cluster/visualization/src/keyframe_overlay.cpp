/*
 * pcl_live_cluster - keyframe overlays and timing plots with OpenCV.
 */
#include <pcl/console/print.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <pcl_live_cluster/io/run_output.h>
#include <pcl_live_cluster/visualization/cluster_palette.h>
#include <pcl_live_cluster/visualization/keyframe_overlay.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace pcl {
namespace live_cluster {
namespace {
bool
setError (std::string* error, const char* method, const std::string& message)
{
  PCL_ERROR ("[pcl::live_cluster::%s] %s\n", method, message.c_str());
  if (error)
    *error = message;
  return false;
}

cv::Scalar
bgr (const PaletteColour& c)
{
  return cv::Scalar (c.b, c.g, c.r);
}

cv::Mat
toBgr (const cv::Mat& image)
{
  cv::Mat out;
  if (image.channels() == 1)
    cv::cvtColor (image, out, cv::COLOR_GRAY2BGR);
  else if (image.channels() == 4)
    cv::cvtColor (image, out, cv::COLOR_BGRA2BGR);
  else
    out = image.clone();
  if (out.depth() != CV_8U)
    out.convertTo (out, CV_8U);
  return out;
}

/** Tick step 1, 2 or 5 x 10^k giving about \a target ticks over [0, max]. */
double
niceStep (double max, int target)
{
  const double raw = max / std::max (1, target);
  const double mag = std::pow (10.0, std::floor (std::log10 (raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

std::string
tickText (double v, double step)
{
  char buf[32];
  if (step >= 1.0)
    std::snprintf (buf, sizeof (buf), "%.0f", v);
  else {
    const int decimals =
        std::min (6, static_cast<int> (std::ceil (-std::log10 (step))));
    std::snprintf (buf, sizeof (buf), "%.*f", decimals, v);
  }
  return buf;
}

enum class Marker { Circle, Cross, Triangle };

void
drawMarker (cv::Mat& img, cv::Point p, Marker m, const cv::Scalar& c, int s)
{
  switch (m) {
  case Marker::Circle:
    cv::circle (img, p, s, c, 1, cv::LINE_AA);
    break;
  case Marker::Cross:
    cv::line (img, p + cv::Point (-s, -s), p + cv::Point (s, s), c, 1, cv::LINE_AA);
    cv::line (img, p + cv::Point (-s, s), p + cv::Point (s, -s), c, 1, cv::LINE_AA);
    break;
  case Marker::Triangle: {
    const std::vector<cv::Point> tri = {
        p + cv::Point (0, -s), p + cv::Point (s, s), p + cv::Point (-s, s)};
    cv::polylines (img, tri, true, c, 1, cv::LINE_AA);
    break;
  }
  }
}

struct Series {
  const std::vector<cv::Point2d>* points;
  Marker marker;
  cv::Scalar colour;
  std::string name;
};

/** One scatter panel into \a roi of \a img. */
void
drawScatter (cv::Mat& img,
             const cv::Rect& roi,
             const std::vector<Series>& series,
             const std::string& title,
             const std::string& xlabel,
             const std::string& ylabel)
{
  const double scale = std::max (0.4, roi.height / 560.0);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double fs = 0.5 * scale;
  const int left = static_cast<int> (80 * scale), right = static_cast<int> (20 * scale);
  const int top = static_cast<int> (45 * scale), bottom = static_cast<int> (65 * scale);
  const cv::Rect plot (roi.x + left,
                       roi.y + top,
                       std::max (10, roi.width - left - right),
                       std::max (10, roi.height - top - bottom));
  double xmax = 0.0, ymax = 0.0;
  for (const auto& s : series)
    for (const auto& p : *s.points) {
      if (std::isfinite (p.x))
        xmax = std::max (xmax, p.x);
      if (std::isfinite (p.y))
        ymax = std::max (ymax, p.y);
    }
  if (!(xmax > 0.0))
    xmax = 1.0;
  if (!(ymax > 0.0))
    ymax = 1.0;
  const double xs = niceStep (xmax * 1.05, 6), ys = niceStep (ymax * 1.05, 6);
  const double xend = std::ceil (xmax * 1.05 / xs) * xs,
               yend = std::ceil (ymax * 1.05 / ys) * ys;
  const auto toPix = [&] (double x, double y) {
    return cv::Point (plot.x + static_cast<int> (std::lround (x / xend * plot.width)),
                      plot.y + plot.height -
                          static_cast<int> (std::lround (y / yend * plot.height)));
  };
  const cv::Scalar axis (40, 40, 40), grid (225, 225, 225);
  // Grid and ticks.
  for (double x = 0.0; x <= xend + 1e-9 * xend; x += xs) {
    const cv::Point a = toPix (x, 0.0);
    cv::line (img, a, cv::Point (a.x, plot.y), grid, 1);
    cv::line (img, a, a + cv::Point (0, static_cast<int> (6 * scale)), axis, 1);
    const std::string t = tickText (x, xs);
    int base = 0;
    const cv::Size ts = cv::getTextSize (t, font, fs, 1, &base);
    cv::putText (
        img,
        t,
        cv::Point (a.x - ts.width / 2, a.y + static_cast<int> (10 * scale) + ts.height),
        font,
        fs,
        axis,
        1,
        cv::LINE_AA);
  }
  for (double y = 0.0; y <= yend + 1e-9 * yend; y += ys) {
    const cv::Point a = toPix (0.0, y);
    cv::line (img, a, cv::Point (plot.x + plot.width, a.y), grid, 1);
    cv::line (img, a, a - cv::Point (static_cast<int> (6 * scale), 0), axis, 1);
    const std::string t = tickText (y, ys);
    int base = 0;
    const cv::Size ts = cv::getTextSize (t, font, fs, 1, &base);
    cv::putText (
        img,
        t,
        cv::Point (a.x - static_cast<int> (10 * scale) - ts.width, a.y + ts.height / 2),
        font,
        fs,
        axis,
        1,
        cv::LINE_AA);
  }
  cv::rectangle (img, plot, axis, 1);
  // Points.
  const int ms = std::max (2, static_cast<int> (std::lround (4 * scale)));
  for (const auto& s : series)
    for (const auto& p : *s.points)
      if (std::isfinite (p.x) && std::isfinite (p.y))
        drawMarker (img, toPix (p.x, p.y), s.marker, s.colour, ms);
  // Labels and title.
  int base = 0;
  const double ls = 0.6 * scale;
  cv::Size ts = cv::getTextSize (xlabel, font, ls, 1, &base);
  cv::putText (img,
               xlabel,
               cv::Point (plot.x + (plot.width - ts.width) / 2,
                          roi.y + roi.height - static_cast<int> (12 * scale)),
               font,
               ls,
               axis,
               1,
               cv::LINE_AA);
  {
    // Vertical y label: draw horizontally, then rotate into place.
    ts = cv::getTextSize (ylabel, font, ls, 1, &base);
    cv::Mat text (
        ts.height + base + 4, ts.width + 4, CV_8UC3, cv::Scalar (255, 255, 255));
    cv::putText (
        text, ylabel, cv::Point (2, ts.height + 2), font, ls, axis, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate (text, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x = roi.x + static_cast<int> (6 * scale);
    const int y = plot.y + (plot.height - rotated.rows) / 2;
    const cv::Rect dst (x, std::max (roi.y, y), rotated.cols, rotated.rows);
    if ((dst & cv::Rect (0, 0, img.cols, img.rows)) == dst)
      rotated.copyTo (img (dst));
  }
  const double tsz = 0.65 * scale;
  ts = cv::getTextSize (title, font, tsz, 2, &base);
  cv::putText (img,
               title,
               cv::Point (plot.x + (plot.width - ts.width) / 2,
                          roi.y + static_cast<int> (28 * scale)),
               font,
               tsz,
               axis,
               1,
               cv::LINE_AA);
  // Legend, top left inside the plot.
  int ly = plot.y + static_cast<int> (16 * scale);
  for (const auto& s : series) {
    if (s.points->empty())
      continue;
    const std::string label = s.name + " (" + std::to_string (s.points->size()) + ")";
    drawMarker (img,
                cv::Point (plot.x + static_cast<int> (14 * scale), ly),
                s.marker,
                s.colour,
                ms);
    cv::putText (img,
                 label,
                 cv::Point (plot.x + static_cast<int> (26 * scale),
                            ly + static_cast<int> (5 * scale)),
                 font,
                 fs,
                 axis,
                 1,
                 cv::LINE_AA);
    ly += static_cast<int> (20 * scale);
  }
}
} // namespace

std::vector<cv::Point2f>
projectFeatures (const pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                 const PinholeIntrinsics& k)
{
  std::vector<cv::Point2f> px (cloud.size(), cv::Point2f (-1.0f, -1.0f));
  const Eigen::Matrix3f world_to_camera =
      cloud.sensor_orientation_.normalized().toRotationMatrix().transpose();
  const Eigen::Vector3f centre = cloud.sensor_origin_.head<3>();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    if (!std::isfinite (p.x) || !std::isfinite (p.y) || !std::isfinite (p.z))
      continue;
    const Eigen::Vector3f c =
        world_to_camera * (Eigen::Vector3f (p.x, p.y, p.z) - centre);
    if (!(c.z() > 1e-6f))
      continue;
    px[i] = cv::Point2f (static_cast<float> (k.fx * c.x() / c.z() + k.cx),
                         static_cast<float> (k.fy * c.y() / c.z() + k.cy));
  }
  return px;
}

std::vector<std::uint32_t>
labelsFromClusters (const std::vector<pcl::PointIndices>& clusters, std::size_t n)
{
  std::vector<std::uint32_t> labels (n, kUnlabelled);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto i : clusters[c].indices)
      if (i >= 0 && static_cast<std::size_t> (i) < n)
        labels[static_cast<std::size_t> (i)] = static_cast<std::uint32_t> (c);
  return labels;
}

cv::Mat
drawClusteredFeatures (const cv::Mat& image,
                       const std::vector<cv::Point2f>& pixels,
                       const std::vector<std::uint32_t>& labels,
                       const FeatureOverlayStyle& style)
{
  if (image.empty()) {
    PCL_ERROR ("[pcl::live_cluster::drawClusteredFeatures] empty image\n");
    return {};
  }
  if (pixels.size() != labels.size()) {
    PCL_ERROR ("[pcl::live_cluster::drawClusteredFeatures] %zu pixels but %zu labels\n",
               pixels.size(),
               labels.size());
    return {};
  }
  cv::Mat out = toBgr (image);
  // Dimming the photo makes the colours stand out, as in the paper's figures.
  if (style.image_dim >= 0.0 && style.image_dim < 1.0)
    out.convertTo (out, CV_8U, style.image_dim);
  const int radius =
      style.radius > 0
          ? style.radius
          : std::max (3, static_cast<int> (std::lround (out.cols / 160.0)));
  const cv::Rect bounds (0, 0, out.cols, out.rows);
  // Unlabelled first, so the clustered features stay on top.
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const bool unlabelled = labels[i] == kUnlabelled;
      if (unlabelled != (pass == 0))
        continue;
      const cv::Point2f& p = pixels[i];
      if (!std::isfinite (p.x) || !std::isfinite (p.y) ||
          !bounds.contains (cv::Point (static_cast<int> (std::floor (p.x)),
                                       static_cast<int> (std::floor (p.y)))))
        continue;
      const cv::Point c (static_cast<int> (std::lround (p.x)),
                         static_cast<int> (std::lround (p.y)));
      const int r = unlabelled ? std::max (2, radius / 2) : radius;
      cv::circle (out, c, r, bgr (clusterColour (labels[i])), cv::FILLED, cv::LINE_AA);
      if (style.outline > 0)
        cv::circle (out,
                    c,
                    r + (style.outline + 1) / 2,
                    style.outline_colour,
                    style.outline,
                    cv::LINE_AA);
    }
  return out;
}

cv::Mat
drawClusteringStages (const cv::Mat& image,
                      const std::vector<cv::Point2f>& pixels,
                      const std::vector<std::uint32_t>& mode_labels,
                      const std::vector<std::uint32_t>& merged_labels,
                      const FeatureOverlayStyle& style)
{
  const cv::Mat a = drawClusteredFeatures (image, pixels, mode_labels, style);
  const cv::Mat b = drawClusteredFeatures (image, pixels, merged_labels, style);
  if (a.empty() || b.empty())
    return {};
  const auto count = [] (const std::vector<std::uint32_t>& l) {
    std::set<std::uint32_t> s (l.begin(), l.end());
    s.erase (kUnlabelled);
    return s.size();
  };
  const int gap = std::max (4, a.cols / 80);
  const double fs = std::max (0.5, a.cols / 900.0);
  int base = 0;
  const int title_h =
      cv::getTextSize ("Mg", cv::FONT_HERSHEY_SIMPLEX, fs, 2, &base).height * 2 + base;
  cv::Mat out (a.rows + title_h, 2 * a.cols + gap, CV_8UC3, cv::Scalar (255, 255, 255));
  a.copyTo (out (cv::Rect (0, title_h, a.cols, a.rows)));
  b.copyTo (out (cv::Rect (a.cols + gap, title_h, b.cols, b.rows)));
  const std::string ta =
      "Medoid-shift modes (" + std::to_string (count (mode_labels)) + ")";
  const std::string tb =
      "Merged clusters (" + std::to_string (count (merged_labels)) + ")";
  for (int k = 0; k < 2; ++k) {
    const std::string& t = k == 0 ? ta : tb;
    const cv::Size ts = cv::getTextSize (t, cv::FONT_HERSHEY_SIMPLEX, fs, 2, &base);
    const int x0 = k == 0 ? 0 : a.cols + gap;
    cv::putText (out,
                 t,
                 cv::Point (x0 + (a.cols - ts.width) / 2, (title_h + ts.height) / 2),
                 cv::FONT_HERSHEY_SIMPLEX,
                 fs,
                 cv::Scalar (30, 30, 30),
                 2,
                 cv::LINE_AA);
  }
  return out;
}

bool
readTimingsCsv (const std::string& path, TimingSamples& samples, std::string* error)
{
  // The run output's one reader (io/run_output.h), which names file and line.
  std::vector<TimingRow> rows;
  std::string why;
  if (!readTimings (path, rows, &why))
    return setError (error, "readTimingsCsv", why);
  samples = TimingSamples();
  for (const auto& r : rows) {
    const double features = static_cast<double> (r.features);
    if (r.type == TimingRow::Type::Keyframe)
      samples.keyframe.emplace_back (features, r.ms);
    else {
      samples.mcl.emplace_back (features, r.ms);
      samples.graph.emplace_back (features, r.graph_ms);
    }
  }
  return true;
}

cv::Mat
drawTimingPlot (const TimingSamples& samples, const cv::Size& size)
{
  const cv::Size sz (std::max (200, size.width), std::max (120, size.height));
  cv::Mat img (sz, CV_8UC3, cv::Scalar (255, 255, 255));
  const int half = sz.width / 2;
  drawScatter (
      img,
      cv::Rect (0, 0, half, sz.height),
      {{&samples.keyframe, Marker::Circle, cv::Scalar (40, 40, 214), "keyframe stage"}},
      "Keyframe clustering",
      "features in the keyframe",
      "time (ms)");
  drawScatter (
      img,
      cv::Rect (half, 0, sz.width - half, sz.height),
      {{&samples.mcl, Marker::Cross, cv::Scalar (180, 100, 31), "MCL"},
       {&samples.graph, Marker::Triangle, cv::Scalar (44, 160, 44), "graph building"}},
      "Sequence clustering",
      "features in the map",
      "time (ms)");
  return img;
}

bool
writeTimingPlot (const std::string& timings_csv,
                 const std::string& png_path,
                 const cv::Size& size,
                 std::string* error)
{
  TimingSamples s;
  if (!readTimingsCsv (timings_csv, s, error))
    return false;
  const cv::Mat img = drawTimingPlot (s, size);
  bool ok = false;
  try {
    ok = cv::imwrite (png_path, img);
  }
  catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok)
    return setError (error, "writeTimingPlot", png_path + ": cannot write the PNG");
  return true;
}

} // namespace live_cluster
} // namespace pcl
