/*
 * pcl_live_cluster - depth degraded the way real sensors deliver it, to test
 * the front end and the dense keyframe stages on what they will meet beyond
 * the data they were tuned on: hole grids of depth registered to colour by
 * forward warping, random dropout, missing blobs on object borders, axial
 * noise growing with z^2, quantisation, colour and depth misregistered.
 */
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief One way of degrading a depth image (CV_32F metres, 0 = invalid). */
struct DepthDegradationStep {
  enum class Kind {
    /** Every period-th row and column without depth ("grid:2" keeps a
     * quarter of the pixels, "grid:3" four ninths): what forward warping of
     * depth onto a colour camera of another resolution leaves. */
    HoleGrid,
    /** Each pixel loses its depth with probability amount ("dropout:0.5"). */
    Dropout,
    /** Discs of radius 2-6 px without depth centred on a share amount of
     * the depth-edge pixels (a valid 4-neighbour more than 3 % of the depth
     * away; "blobs:0.05"): shadows and flying pixels removed at object
     * borders, where structured light and stereo fail. */
    BorderBlobs,
    /** Gaussian axial noise of standard deviation amount x z^2 ("noise:0.0028",
     * metres: Kinect-class structured light, pessimistic at range). */
    Noise,
    /** Depth rounded to multiples of amount metres ("quantise:0.001"). */
    Quantise,
    /** The depth image moved by (dx, dy) pixels against the colour image
     * ("shift:3,2"): colour and depth misregistered. */
    Shift
  };
  Kind kind = Kind::Dropout;
  double amount = 0.0;
  int dx = 0, dy = 0;
};

/** \brief A sequence of degradation steps, applied in order. */
struct DepthDegradation {
  std::vector<DepthDegradationStep> steps;
  /** Seed of the random steps; frame k uses seed + k, so that runs repeat. */
  std::uint32_t seed = 1;

  bool
  empty () const
  {
    return steps.empty();
  }
  /** The text parseDepthDegradation reads back, e.g. "grid:3+noise:0.0028". */
  std::string
  describe () const;
};

/** \brief Parses "STEP[+STEP...]" with STEP one of grid:N (N >= 2),
 * dropout:P (0 <= P <= 1), blobs:P (0 < P <= 1), noise:C (C >= 0, metres),
 * quantise:Q (Q > 0, metres), shift:DX,DY (|DX|, |DY| <= 64 pixels).
 * \return false with a message naming the step on anything else. */
bool
parseDepthDegradation (const std::string& text,
                       DepthDegradation& degradation,
                       std::string* error = nullptr);

/** \brief Applies \a degradation to \a depth_m (CV_32F metres, 0 = invalid)
 * in place; \a frame_index selects the random draws. Invalid pixels stay
 * invalid; noise never makes a depth negative (it becomes invalid). */
void
degradeDepth (cv::Mat& depth_m,
              const DepthDegradation& degradation,
              std::size_t frame_index);
} // namespace live_cluster
} // namespace pcl
