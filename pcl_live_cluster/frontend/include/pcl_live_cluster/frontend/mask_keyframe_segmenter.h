/*
 * pcl_live_cluster - per-frame instance masks of any 2D instance segmenter
 * (SAM-style) as the keyframe stage of Angeli & Davison, BMVC 2010: each
 * feature takes the instance of its pixel, and the co-occurrence graph and
 * MCL (section 2.2) fuse the per-frame instances, whose ids need not agree
 * between frames, into persistent 3D objects.
 */
#pragma once

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/PointIndices.h>

#include <opencv2/core.hpp>

#include <pcl_live_cluster/keyframe/keyframe_segmenter.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Reads a per-frame instance mask: a 16-bit single-channel PNG, 0 =
 * no instance, other values instance ids that mean something within the
 * frame only.
 * \param[in] path the mask file, e.g. frame-000042.mask.png.
 * \param[in] width, height the frame's size; <= 0 skips the size check.
 * \param[out] mask CV_16UC1 on success.
 * \param[out] error (optional) on failure, why, starting with \a path: missing,
 *   unreadable (not an image, or a header announcing more pixels than the
 *   file holds), 8-bit or colour instead of 16-bit single-channel, or of
 *   another size than the frame.
 * \return true when the mask is usable; never throws (OpenCV's exceptions
 *   become false with the message). */
bool
readInstanceMask (const std::string& path,
                  int width,
                  int height,
                  cv::Mat& mask,
                  std::string* error = nullptr);

/** \brief Checks that \a mask is an instance mask of a \a width x \a height
 * frame: CV_16UC1 of that size (<= 0: any size). \return false with the
 * reason (both sizes, or the type found) in \a problem (optional). */
bool
checkInstanceMask (const cv::Mat& mask,
                   int width,
                   int height,
                   std::string* problem = nullptr);

/** \brief Parameters of MaskKeyframeSegmenter (the border rule; the masks come from an
 * external 2D segmenter, not from the paper). */
struct MaskKeyframeSegmenterParameters {
  /** Border rule's window radius (default 0, pixels: the pixel's instance as it is; not
   * in the paper). */
  int border_radius = 0;
  /** Share of the window that must have the pixel's instance, in (0, 1] (default 1:
   * erosion). */
  float min_agreement = 1.0f;
};

/** \brief A KeyframeSegmenter that takes the keyframe's clusters from a
 * per-frame instance mask given by an external 2D segmenter.
 *
 * Before each LiveClustering::addKeyframe, setMask gives the mask of that
 * keyframe's frame (CV_16UC1, the colour image's size); segmentKeyframe
 * consumes it, so that a stale mask is never applied to the next keyframe
 * (without a mask it fails). Each feature is looked up at its pixel:
 *  - organized keyframe cloud of the mask's size (the RGB-D frame, features
 *    selected by indices): the pixel of the feature's index;
 *  - otherwise (sparse feature cloud): the feature's world point projected
 *    with the keyframe's viewpoint (camera-to-world) and intrinsics, rounded
 *    to the nearest pixel; the keyframe image, when given, must have the
 *    mask's size.
 *
 * Features whose pixel has instance 0, lies outside the mask, has no finite
 * point, or fails the border rule below are in no cluster: the keyframe
 * stage skipped them (label -1 in LiveClustering's KeyframeReport and in the
 * sequence app's keyframes/<stem>.csv). A skipped feature gains neither an
 * observation nor a co-observation in the CooccurrenceAccumulator, so a frame
 * without instances leaves the graph as it was, and "no instance" is never
 * read as "one big instance".
 *
 * Border rule (setBorderRadius, setMinAgreement; off by default): masks are
 * least reliable on their borders, where corner features are most likely to
 * be. With radius r > 0, a feature takes its pixel's instance only when at
 * least the fraction min_agreement of the (2r + 1)^2 window around the pixel
 * (the part inside the image) has that instance; otherwise it is skipped.
 * Measured on spoiled synthetic masks (README, "Masks from a 2D segmenter"):
 * r = 2 raises the persistent clusters' ARI where masks are split or their
 * borders shifted, but lowers it, sometimes far, where neighbours are
 * sometimes merged: a feature near the border of two objects is then skipped
 * in the frames that separate them and counted in those that merge them, so
 * its co-occurrence with the other object tends to 1. Hence r = 0 (the
 * pixel's instance as it is) by default.
 *
 * Clusters come out largest first (ties: smaller first index first), each
 * sorted; one cluster per instance present among the features.
 *
 * \code
 * auto masks =
 * std::make_shared<pcl::live_cluster::MaskKeyframeSegmenter<pcl::PointXYZRGBL>> ();
 * live.setKeyframeSegmenter (masks);
 * cv::Mat mask; std::string error;
 * if (pcl::live_cluster::readInstanceMask ("frame-000042.mask.png", 640, 480, mask,
 * &error))
 * {
 *   masks->setMask (mask, "frame-000042.mask.png");
 *   live.addKeyframe (keyframe);
 * }
 * \endcode
 */
template <typename PointT>
class MaskKeyframeSegmenter : public KeyframeSegmenter<PointT> {
public:
  using Ptr = std::shared_ptr<MaskKeyframeSegmenter<PointT>>;

  MaskKeyframeSegmenter() = default;

  /** \brief Sets every parameter at once; the setters below change one
   * field of the same struct. */
  void
  setParameters (const MaskKeyframeSegmenterParameters& params)
  {
    params_ = params;
  }
  const MaskKeyframeSegmenterParameters&
  getParameters () const
  {
    return params_;
  }

  /** \brief Gives the instance mask of the next keyframe (CV_16UC1, 0 = no
   * instance; not copied: the caller must not write to it until the next
   * segmentKeyframe). \a source names it in messages (e.g. the file). */
  void
  setMask (const cv::Mat& mask, const std::string& source = "")
  {
    mask_ = mask;
    mask_source_ = source.empty() ? std::string ("the mask") : source;
  }
  /** \brief Forgets the mask given with setMask. */
  void
  clearMask ()
  {
    mask_.release();
  }
  /** \brief True when a mask is waiting for the next keyframe. */
  bool
  hasMask () const
  {
    return !mask_.empty();
  }

  /** \brief Sets the border rule's window radius, pixels (default 0: the
   * pixel's instance as it is). */
  void
  setBorderRadius (int pixels)
  {
    params_.border_radius = pixels;
  }
  int
  getBorderRadius () const
  {
    return params_.border_radius;
  }
  /** \brief Sets the share of the window that must have the pixel's instance,
   * in (0, 1] (default 1: erosion). */
  void
  setMinAgreement (float fraction)
  {
    params_.min_agreement = fraction;
  }
  float
  getMinAgreement () const
  {
    return params_.min_agreement;
  }

  /** \brief KeyframeSegmenter: groups \a features by the instance at their
   * pixel in the mask of setMask, which is consumed.
   * \return false (with a PCL_ERROR naming the mask) without a mask, with a
   * mask that is not CV_16UC1 or not of the frame's size, with invalid
   * parameters, or with a sparse cloud and no valid intrinsics. */
  bool
  segmentKeyframe (const Keyframe<PointT>& keyframe,
                   const pcl::IndicesPtr& features,
                   std::vector<pcl::PointIndices>& clusters) override;
  double
  lastSegmentationMs () const override
  {
    return last_ms_;
  }
  std::string
  segmenterName () const override
  {
    return "masks";
  }

  /** \brief The instance each feature of the last segmentKeyframe took
   * (parallel to its features; 0: skipped). */
  const std::vector<std::uint16_t>&
  getFeatureInstances () const
  {
    return feature_instances_;
  }
  /** \brief Features of the last segmentKeyframe on instance 0 or outside the mask. */
  std::size_t
  getUnassignedCount () const
  {
    return unassigned_;
  }
  /** \brief Features of the last segmentKeyframe skipped by the border rule. */
  std::size_t
  getBorderSkippedCount () const
  {
    return border_skipped_;
  }

protected:
  std::string
  getClassName () const
  {
    return "MaskKeyframeSegmenter";
  }

private:
  MaskKeyframeSegmenterParameters params_;
  cv::Mat mask_;
  std::string mask_source_ = "the mask";
  double last_ms_ = 0.0;
  std::vector<std::uint16_t> feature_instances_;
  std::size_t unassigned_ = 0, border_skipped_ = 0;
};
} // namespace live_cluster
} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_live_cluster/frontend/impl/mask_keyframe_segmenter.hpp>
#endif
