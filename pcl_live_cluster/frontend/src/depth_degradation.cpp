/*
 * pcl_live_cluster - depth degraded as real sensors deliver it (see
 * depth_degradation.h).
 */
#include <opencv2/imgproc.hpp>

#include <pcl_live_cluster/frontend/depth_degradation.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

namespace pcl {
namespace live_cluster {
namespace {
bool
fail (std::string* error, const std::string& message)
{
  if (error)
    *error = message;
  return false;
}

bool
parseNumber (const std::string& text, double& value)
{
  std::istringstream s (text);
  char rest = 0;
  return static_cast<bool> (s >> value) && !(s >> rest) && std::isfinite (value);
}
} // namespace

std::string
DepthDegradation::describe() const
{
  std::ostringstream s;
  const char* sep = "";
  for (const auto& step : steps) {
    s << sep;
    sep = "+";
    switch (step.kind) {
    case DepthDegradationStep::Kind::HoleGrid:
      s << "grid:" << static_cast<int> (step.amount);
      break;
    case DepthDegradationStep::Kind::Dropout:
      s << "dropout:" << step.amount;
      break;
    case DepthDegradationStep::Kind::BorderBlobs:
      s << "blobs:" << step.amount;
      break;
    case DepthDegradationStep::Kind::Noise:
      s << "noise:" << step.amount;
      break;
    case DepthDegradationStep::Kind::Quantise:
      s << "quantise:" << step.amount;
      break;
    case DepthDegradationStep::Kind::Shift:
      s << "shift:" << step.dx << "," << step.dy;
      break;
    }
  }
  return s.str();
}

bool
parseDepthDegradation (const std::string& text,
                       DepthDegradation& degradation,
                       std::string* error)
{
  DepthDegradation out;
  out.seed = degradation.seed;
  if (text.empty() || text.front() == '+' || text.back() == '+' ||
      text.find ("++") != std::string::npos)
    return fail (error, "depth degradation '" + text + "': an empty step");
  std::stringstream all (text);
  std::string item;
  while (std::getline (all, item, '+')) {
    const auto colon = item.find (':');
    if (colon == std::string::npos)
      return fail (error, "depth degradation '" + item + "': expected NAME:VALUE");
    const std::string name = item.substr (0, colon), value = item.substr (colon + 1);
    DepthDegradationStep step;
    double v = 0.0;
    if (name == "shift") {
      const auto comma = value.find (',');
      double dx = 0.0, dy = 0.0;
      if (comma == std::string::npos || !parseNumber (value.substr (0, comma), dx) ||
          !parseNumber (value.substr (comma + 1), dy) || std::abs (dx) > 64 ||
          std::abs (dy) > 64 || dx != std::round (dx) || dy != std::round (dy))
        return fail (error,
                     "depth degradation '" + item +
                         "': shift needs DX,DY, whole pixels within 64");
      step.kind = DepthDegradationStep::Kind::Shift;
      step.dx = static_cast<int> (dx);
      step.dy = static_cast<int> (dy);
    }
    else {
      if (!parseNumber (value, v))
        return fail (
            error, "depth degradation '" + item + "': '" + value + "' is not a number");
      if (name == "grid" && v >= 2 && v <= 64 && v == std::round (v))
        step.kind = DepthDegradationStep::Kind::HoleGrid;
      else if (name == "dropout" && v >= 0.0 && v <= 1.0)
        step.kind = DepthDegradationStep::Kind::Dropout;
      else if (name == "blobs" && v > 0.0 && v <= 1.0)
        step.kind = DepthDegradationStep::Kind::BorderBlobs;
      else if (name == "noise" && v >= 0.0 && v <= 1.0)
        step.kind = DepthDegradationStep::Kind::Noise;
      else if (name == "quantise" && v > 0.0 && v <= 1.0)
        step.kind = DepthDegradationStep::Kind::Quantise;
      else
        return fail (error,
                     "depth degradation '" + item +
                         "': expected grid:N (2..64), dropout:P or blobs:P (0..1), "
                         "noise:C, quantise:Q "
                         "(metres) or shift:DX,DY");
      step.amount = v;
    }
    out.steps.push_back (step);
  }
  if (out.steps.empty())
    return fail (error, "depth degradation '" + text + "': no step");
  degradation = out;
  return true;
}

void
degradeDepth (cv::Mat& depth_m,
              const DepthDegradation& degradation,
              std::size_t frame_index)
{
  if (depth_m.empty() || depth_m.type() != CV_32FC1)
    return;
  std::mt19937 rng (degradation.seed + static_cast<std::uint32_t> (frame_index));
  const int W = depth_m.cols, H = depth_m.rows;
  for (const auto& step : degradation.steps) {
    switch (step.kind) {
    case DepthDegradationStep::Kind::HoleGrid: {
      const int period = static_cast<int> (step.amount);
      for (int y = 0; y < H; ++y) {
        float* row = depth_m.ptr<float> (y);
        for (int x = 0; x < W; ++x)
          if (y % period == period - 1 || x % period == period - 1)
            row[x] = 0.0f;
      }
      break;
    }
    case DepthDegradationStep::Kind::Dropout: {
      std::bernoulli_distribution drop (step.amount);
      for (int y = 0; y < H; ++y) {
        float* row = depth_m.ptr<float> (y);
        for (int x = 0; x < W; ++x)
          if (drop (rng))
            row[x] = 0.0f;
      }
      break;
    }
    case DepthDegradationStep::Kind::BorderBlobs: {
      // Depth-edge pixels: a valid 4-neighbour a depth step above 3 % away
      // (missing neighbours do not count, so that the step means the same
      // after a hole grid); a share of them become blob centres.
      std::bernoulli_distribution centre (step.amount);
      std::uniform_int_distribution<int> radius (2, 6);
      std::vector<cv::Point> centres;
      for (int y = 1; y + 1 < H; ++y) {
        const float* row = depth_m.ptr<float> (y);
        const float* up = depth_m.ptr<float> (y - 1);
        const float* down = depth_m.ptr<float> (y + 1);
        for (int x = 1; x + 1 < W; ++x) {
          const float z = row[x];
          if (!(z > 0.0f))
            continue;
          bool edge = false;
          for (const float n : {row[x - 1], row[x + 1], up[x], down[x]})
            edge = edge || (n > 0.0f && std::abs (n - z) > 0.03f * z);
          if (edge && centre (rng))
            centres.emplace_back (x, y);
        }
      }
      for (const auto& c : centres)
        cv::circle (depth_m, c, radius (rng), cv::Scalar (0.0), cv::FILLED);
      break;
    }
    case DepthDegradationStep::Kind::Noise: {
      std::normal_distribution<float> gauss (0.0f, 1.0f);
      const float c = static_cast<float> (step.amount);
      for (int y = 0; y < H; ++y) {
        float* row = depth_m.ptr<float> (y);
        for (int x = 0; x < W; ++x)
          if (row[x] > 0.0f) {
            const float z = row[x] + c * row[x] * row[x] * gauss (rng);
            row[x] = z > 0.0f ? z : 0.0f;
          }
      }
      break;
    }
    case DepthDegradationStep::Kind::Quantise: {
      const double q = step.amount;
      for (int y = 0; y < H; ++y) {
        float* row = depth_m.ptr<float> (y);
        for (int x = 0; x < W; ++x)
          if (row[x] > 0.0f)
            row[x] = static_cast<float> (std::max (1.0, std::round (row[x] / q)) * q);
      }
      break;
    }
    case DepthDegradationStep::Kind::Shift: {
      cv::Mat moved (depth_m.size(), CV_32F, cv::Scalar (0.0));
      const cv::Mat m = (cv::Mat_<double> (2, 3) << 1, 0, step.dx, 0, 1, step.dy);
      cv::warpAffine (depth_m,
                      moved,
                      m,
                      depth_m.size(),
                      cv::INTER_NEAREST,
                      cv::BORDER_CONSTANT,
                      cv::Scalar (0.0));
      depth_m = moved;
      break;
    }
    }
  }
}
} // namespace live_cluster
} // namespace pcl
