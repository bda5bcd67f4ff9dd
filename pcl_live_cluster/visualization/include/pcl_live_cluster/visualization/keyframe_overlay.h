/*
 * pcl_live_cluster - 2D pictures with OpenCV: keyframe images with the
 * features in their cluster colours (Angeli & Davison, BMVC 2010, Figure 1)
 * and the computation-time plots of Figure 6. No display is needed.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/PointIndices.h>

#include <opencv2/core.hpp>

#include <pcl_live_cluster/keyframe/pinhole_intrinsics.h>
#include <pcl_live_cluster/visualization/cluster_palette.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief How features are drawn on a keyframe image. */
struct FeatureOverlayStyle {
  int radius = 0;  ///< disc radius, pixels; 0 = from the image size (4 at 640 wide)
  int outline = 1; ///< dark outline width, pixels
  cv::Scalar outline_colour{20, 20, 20}; ///< BGR
  double image_dim =
      0.75; ///< image brightness under the features, 0..1 (1 = unchanged)
};

/** \brief Projects world-frame points into the keyframe camera given by the
 * cloud's viewpoint (sensor_origin_, sensor_orientation_ camera-to-world).
 * Points behind the camera or non-finite get (-1, -1). */
std::vector<cv::Point2f>
projectFeatures (const pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                 const PinholeIntrinsics& intrinsics);

/** \brief Per-feature labels from clusters of indices into a set of \a n
 * features: label = cluster position; features in no cluster get kUnlabelled. */
std::vector<std::uint32_t>
labelsFromClusters (const std::vector<pcl::PointIndices>& clusters, std::size_t n);

/** \brief A copy of \a image (BGR or grey) with each feature drawn as a filled
 * disc in clusterColour(label) with a dark outline. Features outside the
 * image are skipped; unlabelled ones are drawn small and grey.
 * \param[in] pixels feature positions, pixels; \param[in] labels same size. */
cv::Mat
drawClusteredFeatures (const cv::Mat& image,
                       const std::vector<cv::Point2f>& pixels,
                       const std::vector<std::uint32_t>& labels,
                       const FeatureOverlayStyle& style = {});

/** \brief Figure 1: two titled panels side by side, the medoid-shift modes
 * (left) and the merged clusters (right), each drawn with
 * drawClusteredFeatures. Titles give the number of clusters. */
cv::Mat
drawClusteringStages (const cv::Mat& image,
                      const std::vector<cv::Point2f>& pixels,
                      const std::vector<std::uint32_t>& mode_labels,
                      const std::vector<std::uint32_t>& merged_labels,
                      const FeatureOverlayStyle& style = {});

/** \brief The samples of a `timings.csv` written by pcl_live_cluster_sequence. */
struct TimingSamples {
  std::vector<cv::Point2d> keyframe; ///< (features in the keyframe, keyframe-stage ms)
  std::vector<cv::Point2d> mcl;      ///< (features in the global graph, MCL ms)
  std::vector<cv::Point2d>
      graph; ///< (features in the global graph, graph-building ms), when logged
};

/** \brief Reads `timings.csv` through the run output's reader
 * (pcl::live_cluster::readTimings, io/run_output.h: the header first, whole
 * rows, the file and line named on an error) into the plot's samples. */
bool
readTimingsCsv (const std::string& path,
                TimingSamples& samples,
                std::string* error = nullptr);

/** \brief Figure 6 as one image of \a size (white background): left, keyframe
 * stage ms against features per keyframe; right, MCL ms (and graph-building
 * ms, if any) against features in the map. Scatter plots, axes with ticks,
 * tick labels, axis labels and titles. Empty series give empty axes. */
cv::Mat
drawTimingPlot (const TimingSamples& samples,
                const cv::Size& size = cv::Size (1400, 560));

/** \brief readTimingsCsv + drawTimingPlot + PNG write. */
bool
writeTimingPlot (const std::string& timings_csv,
                 const std::string& png_path,
                 const cv::Size& size = cv::Size (1400, 560),
                 std::string* error = nullptr);

} // namespace live_cluster
} // namespace pcl
