/*
 * pcl_live_cluster - per-frame instance masks made from the synthetic scene's
 * true object ids and spoiled as a 2D instance segmenter spoils them (objects
 * split in two, neighbours merged, frames without masks, ids that change
 * every frame, borders off by a few pixels): the test data of
 * MaskKeyframeSegmenter, where the co-occurrence graph and MCL of Angeli &
 * Davison, BMVC 2010, must fuse per-frame instances into persistent objects.
 */
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

namespace pcl {
namespace live_cluster {
/** \brief How the masks are spoiled; every draw is per frame, from \a seed
 * and the frame index (deterministic). All zero: the true ids as they are. */
struct MaskSpoiling {
  /** Probability, per instance and frame, that it is split in two along a
   * random line through its centroid (default 0). */
  double split = 0.0;
  /** Probability, per instance and frame, that it is merged with the
   * neighbour it shares most border with (default 0). */
  double merge = 0.0;
  /** Probability, per frame, that the mask is all zero (default 0). */
  double drop = 0.0;
  /** Probability, per frame, that the mask file is not written (default 0). */
  double missing = 0.0;
  /** Instance ids replaced by random distinct ones in [1, 65535] every frame (default
   * false). */
  bool shuffle = false;
  /** Border noise: each instance of each frame eroded (to instance 0) or
   * dilated (over its neighbours) by a random number of pixels in
   * [-border, border] (default 0). */
  int border = 0;
  /** Seed of the draws (default 1). */
  std::uint32_t seed = 1;

  /** \brief True when nothing is spoiled. */
  bool
  clean () const
  {
    return split == 0.0 && merge == 0.0 && drop == 0.0 && missing == 0.0 && !shuffle &&
           border == 0;
  }
  /** \brief E.g. "split 0.2, merge 0.1, shuffled" or "clean". */
  std::string
  describe () const;
};

/** \brief Parses "clean" or STEP[+STEP...] of split:P, merge:P, drop:P,
 * missing:P (probabilities in [0, 1]), shuffle, border:N (pixels, 0..20),
 * seed:S. \return false with the reason in \a error. */
bool
parseMaskSpoiling (const std::string& spec,
                   MaskSpoiling& spoiling,
                   std::string* error = nullptr);

/** \brief The instance mask of one frame from its true ids.
 * \param[in] labels CV_32SC1 or CV_16UC1 object ids, 0 = nothing.
 * \param[in] spoiling what to spoil.
 * \param[in] frame_index the frame's index (seeds its draws with spoiling.seed).
 * \param[out] mask CV_16UC1, 0 = no instance; empty when the frame is to have
 *   no mask file (MaskSpoiling::missing).
 * \return false when \a labels is not of a supported type. */
bool
makeInstanceMask (const cv::Mat& labels,
                  const MaskSpoiling& spoiling,
                  std::size_t frame_index,
                  cv::Mat& mask);

/** \brief What writeSyntheticMasks wrote. */
struct SyntheticMaskCounts {
  std::size_t written = 0; ///< mask files written (dropped ones included)
  std::size_t dropped = 0; ///< of which all zero
  std::size_t missing = 0; ///< frames left without a mask file
};

/** \brief Writes frame-XXXXXX.mask.png (16-bit PNG, 0 = no instance) beside
 * every frame-XXXXXX.label.png (the true ids of writeSyntheticSequence) of
 * \a dir, spoiled by \a spoiling with the frame number as the frame index;
 * removes the mask file of a frame drawn missing.
 * \return false with a message naming the file on a read or write failure,
 * or when \a dir has no label images. */
bool
writeSyntheticMasks (const std::string& dir,
                     const MaskSpoiling& spoiling,
                     SyntheticMaskCounts* counts = nullptr,
                     std::string* error = nullptr);
} // namespace live_cluster
} // namespace pcl
