/*
 * pcl_live_cluster_keyframe: clusters the features of one keyframe PCD
 * (Angeli & Davison, BMVC 2010, section 2.1) and writes them labelled.
 * -method auto (the default) runs dense mode on an organized cloud and sparse
 * mode on a sparse one; -method paper is the paper's stage as published;
 * -method dense | lccp segment an organized keyframe with the depth-edge term
 * or PCL supervoxels + LCCP.
 */
#include <pcl/common/point_tests.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/io/pcd_io.h>

#include <opencv2/imgcodecs.hpp>

#include "keyframe_options.h"
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/frontend/organized_projection.h>
#include <pcl_live_cluster/frontend/whole_frame.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/extensions/lccp_keyframe_segmenter.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>
#include <pcl_live_cluster/keyframe/keyframe_segmenter.h>

using namespace pcl::console;
namespace plc = pcl::live_cluster;

namespace {
void
printHelp (const char* name)
{
  print_error ("Syntax is: %s in.pcd out.pcd <options>\n", name);
  print_info (
      "  in.pcd: a sparse feature cloud (viewpoint = camera pose) or an organized "
      "RGB-D cloud\n"
      "          (features are then detected on its image)\n"
      "  out.pcd: PointXYZRGBL, viewpoint kept (corrected where it contradicts an "
      "organized cloud's grid):\n"
      "           organized input: the whole cloud, label = 1 + cluster index (1 = "
      "largest) on every valid\n"
      "           point, 0 on points without depth (-label_all, the default; "
      "-features_only for the\n"
      "           features alone); unorganized input: the features, label = cluster "
      "index (0 = largest)\n"
      "           (-label_all: every finite point, label = 1 + the cluster of its "
      "nearest feature in 3D)\n"
      "  where options are:\n"
      "    -image img.png             : keyframe image the patches are read from (with "
      "-intrinsics)\n"
      "    -intrinsics fx,fy,cx,cy    : pinhole intrinsics of -image, pixels; without "
      "-image, an\n"
      "                                 unorganized in.pcd (one view, NaNs removed) is "
      "re-projected into\n"
      "                                 the organized grid of these intrinsics first\n"
      "    -size WxH                  : that grid's size (default 640x480)\n"
      "%s"
      "    -max_features N  : features detected on an organized cloud, or chosen by "
      "uniform sampling\n"
      "                       (pcl::UniformSampling) from an unorganized cloud of more "
      "points than that\n"
      "                       without feature ids (label field), or of more than 5000 "
      "(default 300)\n"
      "    -label_all       : write every valid point with the cluster of its region "
      "(default for\n"
      "                       organized input)\n"
      "    -features_only   : write the features alone (default for unorganized "
      "input)\n",
      plc_apps::keyframeOptionsHelp());
}
} // namespace

int
main (int argc, char** argv)
{
  print_info ("Cluster the features of a keyframe by appearance and 3D geometry. For "
              "more information, use: %s -h\n",
              argv[0]);
  if (argc < 3 || find_switch (argc, argv, "-h")) {
    printHelp (argv[0]);
    return find_switch (argc, argv, "-h") ? 0 : -1; // help is not an error
  }
  const std::vector<int> pcd_args = parse_file_extension_argument (argc, argv, ".pcd");
  if (pcd_args.size() != 2) {
    print_error ("Need one input PCD file and one output PCD file.\n");
    return -1;
  }
  const std::string in_path = argv[pcd_args[0]], out_path = argv[pcd_args[1]];

  plc::KeyframeClustering<pcl::PointXYZRGBL> kc;
  plc_apps::KeyframeMethod method = plc_apps::KeyframeMethod::Auto;
  // Options are checked before the cloud is read; -method auto is resolved
  // once it is known whether the cloud is organized.
  if (!plc_apps::applyKeyframeOptions (argc, argv, kc, &method))
    return -1;
  plc::LccpKeyframeSegmenter<pcl::PointXYZRGBL> lccp;
  if (method == plc_apps::KeyframeMethod::Lccp &&
      !plc_apps::applyLccpOptions (argc, argv, lccp))
    return -1;
  plc::FeatureDetectionParameters detection;
  parse_argument (argc, argv, "-max_features", detection.max_features);
  if (detection.max_features < 1) {
    print_error ("-max_features must be >= 1.\n");
    return -1;
  }
  detection.border = kc.getPatchSize() / 2;
  if (find_switch (argc, argv, "-label_all") &&
      find_switch (argc, argv, "-features_only")) {
    print_error ("-label_all and -features_only exclude each other.\n");
    return -1;
  }

  TicToc tt;
  tt.tic();
  pcl::PointCloud<pcl::PointXYZRGBL>::Ptr cloud (
      new pcl::PointCloud<pcl::PointXYZRGBL>);
  plc::KeyframeFileInfo info;
  std::string error;
  if (!plc::loadKeyframePCD (in_path, *cloud, info, error)) {
    print_error ("%s\n", error.c_str());
    return -1;
  }
  for (const auto& w : info.warnings)
    print_warn ("%s\n", w.c_str());
  print_info ("Loaded ");
  print_value ("%s", in_path.c_str());
  print_info (" [done, ");
  print_value ("%g", tt.toc());
  print_info (" ms : ");
  print_value ("%u x %u", cloud->width, cloud->height);
  print_info (" points]\n");

  std::string image_path, intrinsics_text, size_text;
  cv::Mat keyframe_image;
  plc::PinholeIntrinsics keyframe_intrinsics;
  parse_argument (argc, argv, "-image", image_path);
  parse_argument (argc, argv, "-intrinsics", intrinsics_text);
  parse_argument (argc, argv, "-size", size_text);
  if (image_path.empty() && !intrinsics_text.empty()) {
    // An unorganized cloud of one view (NaNs removed) back into its grid,
    // so that features are detected on its image and dense mode can run.
    plc::PinholeIntrinsics intrinsics;
    int width = 640, height = 480;
    if (!plc::parseIntrinsics (intrinsics_text, intrinsics) ||
        (!size_text.empty() && !plc::parseImageSize (size_text, width, height))) {
      print_error ("-intrinsics needs fx,fy,cx,cy (positive focal lengths), -size WxH "
                   "(default 640x480).\n");
      return -1;
    }
    if (plc::isOrganizedKeyframeCloud (*cloud))
      print_warn ("%s: already organized; -intrinsics without -image ignored\n",
                  in_path.c_str());
    else {
      tt.tic();
      const std::size_t before = cloud->size();
      std::string why;
      if (plc::reprojectToOrganized (*cloud, intrinsics, width, height, *cloud, &why) <
          0) {
        print_error ("%s: %s\n", in_path.c_str(), why.c_str());
        return -1;
      }
      std::size_t placed = 0;
      for (const auto& p : *cloud)
        placed += pcl::isXYZFinite (p) ? 1 : 0;
      print_info ("Re-projected ");
      print_value ("%zu", placed);
      print_info (" of %zu points into the %dx%d grid of the intrinsics (nearest per "
                  "pixel) in ",
                  before,
                  width,
                  height);
      print_value ("%g", tt.toc());
      print_info (" ms\n");
    }
  }
  else if (!image_path.empty() || !intrinsics_text.empty()) {
    plc::PinholeIntrinsics intrinsics;
    if (image_path.empty() || !plc::parseIntrinsics (intrinsics_text, intrinsics)) {
      print_error ("-image needs -intrinsics fx,fy,cx,cy (positive focal lengths) and "
                   "vice versa.\n");
      return -1;
    }
    const cv::Mat image = cv::imread (image_path, cv::IMREAD_COLOR);
    if (image.empty()) {
      print_error ("%s: cannot read the image\n", image_path.c_str());
      return -1;
    }
    std::string problem;
    if (!plc::checkKeyframeImage (*cloud, image, intrinsics, &problem)) {
      print_error (
          "%s for %s: %s\n", image_path.c_str(), in_path.c_str(), problem.c_str());
      return -1;
    }
    keyframe_image = image;
    keyframe_intrinsics = intrinsics;
  }

  const bool organized = plc::isOrganizedKeyframeCloud (*cloud);
  kc = plc::KeyframeClustering<pcl::PointXYZRGBL>(); // the first pass's settings off
  if (!plc_apps::applyKeyframeOptions (argc, argv, kc, &method, organized))
    return -1;
  if (!keyframe_image.empty())
    kc.setImage (keyframe_image, keyframe_intrinsics);
  print_info ("Keyframe stage: ");
  print_value ("%s", plc_apps::keyframeMethodName (method));
  print_info (" (%s cloud)\n", organized ? "organized" : "sparse");
  // The cloud the stages see: an organized frame in its camera's frame when
  // its VIEWPOINT contradicts its grid or it has no colour (then shaded by
  // its surface normals); otherwise the cloud as read. Indices are shared.
  pcl::PointCloud<pcl::PointXYZRGBL>::Ptr work = cloud;
  const bool colourless = !info.has_colour || plc::hasNoColour (*cloud);
  const char* no_colour_reason =
      !info.has_colour ? "no rgb field" : "rgb is black on every point";
  if (organized) {
    const bool turned = plc_apps::correctOrganizedViewpoint (*cloud, in_path);
    if (turned || colourless) {
      work.reset (new pcl::PointCloud<pcl::PointXYZRGBL>);
      plc::toCameraFrame (*cloud, *work);
    }
    if (colourless) {
      const std::size_t shaded = plc::shadeByNormals (*work);
      if (shaded == 0) {
        print_error ("%s: %s and no point has a surface normal: neither colour nor "
                     "geometry to detect features "
                     "on\n",
                     in_path.c_str(),
                     no_colour_reason);
        return 3;
      }
      print_warn ("%s: %s: features detected and patches read on its surface normals "
                  "shaded as colour (geometry "
                  "only; %zu points have a normal)\n",
                  in_path.c_str(),
                  no_colour_reason,
                  shaded);
    }
  }
  else if (colourless)
    print_warn ("%s: %s: every point is black, so appearance is alike for all and 3D "
                "geometry alone separates the "
                "clusters\n",
                in_path.c_str(),
                no_colour_reason);
  kc.setInputCloud (work);
  if (plc_apps::needsOrganizedCloud (method) && !organized) {
    print_error ("%s: not organized (%u x %u points): -method %s needs an organized "
                 "RGB-D cloud\n",
                 in_path.c_str(),
                 cloud->width,
                 cloud->height,
                 plc_apps::keyframeMethodName (method));
    return -1;
  }
  double detect_ms = 0.0;
  if (organized) {
    tt.tic();
    pcl::IndicesPtr features (
        new pcl::Indices (plc::detectOrganizedFeatures (*work, detection)));
    detect_ms = tt.toc();
    kc.setIndices (features);
    print_info ("Detected ");
    print_value ("%zu", features->size());
    print_info (" features on the %ux%u image in ", cloud->width, cloud->height);
    print_value ("%g", detect_ms);
    print_info (" ms\n");
  }
  // Never an empty output reported as done: a cloud without usable points is refused.
  std::size_t finite = 0;
  for (const auto& p : *cloud)
    finite += pcl::isXYZFinite (p) ? 1 : 0;
  if (!organized && finite > static_cast<std::size_t> (detection.max_features) &&
      (!info.has_label || finite > kc.getMaxFeatures())) {
    // A scan, not a feature cloud: features spread evenly over it.
    tt.tic();
    float leaf = 0.0f;
    pcl::IndicesPtr features (new pcl::Indices (plc::uniformSubsample (
        *cloud, static_cast<std::size_t> (detection.max_features), &leaf)));
    kc.setIndices (features);
    print_info ("Chose ");
    print_value ("%zu", features->size());
    print_info (" of %zu points as features by uniform sampling (pcl::UniformSampling, "
                "voxel %.4g m; "
                "-max_features %d) in ",
                finite,
                leaf,
                detection.max_features);
    print_value ("%g", tt.toc());
    print_info (" ms\n");
  }
  if (finite == 0) {
    print_error ("%s: no point has a finite position (%zu points: no usable depth); "
                 "nothing to cluster\n",
                 in_path.c_str(),
                 cloud->size());
    return 3;
  }
  if (organized && kc.getIndices()->empty()) {
    print_error ("%s: no feature detected (%zu of %zu points have depth, %.0f %%; the "
                 "image has no corner "
                 "where there is depth)\n",
                 in_path.c_str(),
                 finite,
                 cloud->size(),
                 100.0 * finite / cloud->size());
    return 3;
  }

  std::vector<pcl::PointIndices> clusters;
  // "Final clusters: K (sizes ...)" for both stages.
  const auto print_clusters = [&clusters] () {
    print_info ("\nFinal clusters: ");
    print_value ("%zu", clusters.size());
    print_info (" (sizes");
    std::size_t total = 0;
    for (const auto& c : clusters) {
      print_info (" %zu", c.indices.size());
      total += c.indices.size();
    }
    print_info (")");
    if (total > 0)
      print_info ("; largest %.0f %% of the features",
                  100.0 * clusters.front().indices.size() / total);
    print_info ("\n");
  };
  if (method == plc_apps::KeyframeMethod::Lccp) {
    lccp.setInputCloud (work);
    lccp.setIndices (
        kc.getIndices()); // the detected features (organized is checked above)
    lccp.extract (clusters);
    const auto& t = lccp.getTimings();
    print_info ("Features: ");
    print_value ("%zu", kc.getIndices()->size());
    print_info ("; supervoxels: ");
    print_value ("%zu", lccp.getSupervoxelCount());
    print_clusters();
    print_info ("Time (ms): supervoxels ");
    print_value ("%.2f", t.supervoxels_ms);
    print_info (", lccp ");
    print_value ("%.2f", t.lccp_ms);
    print_info (", total ");
    print_value ("%.2f", t.total_ms);
    print_info ("\n");
  }
  else {
    kc.extract (clusters);
    const auto& t = kc.getTimings();
    const char* sources[] = {"image", "organized cloud", "point colour"};
    print_info ("Features: ");
    print_value ("%zu", kc.getFeatureIndices().size());
    print_info (" (skipped non-finite: ");
    print_value ("%zu", kc.getSkippedIndices().size());
    print_info ("; patches from %s",
                sources[static_cast<int> (kc.getAppearanceSource())]);
    if (kc.getAppearanceSource() == plc::AppearanceSource::Image)
      print_info (", %zu fell back to point colour", kc.getPatchFallbackCount());
    print_info (")\nMedoid-shift modes: ");
    print_value ("%zu", kc.getMedoidShiftClusters().size());
    print_clusters();
    print_info ("Time (ms): histograms ");
    print_value ("%.2f", t.histograms_ms);
    print_info (", distances ");
    print_value ("%.2f", t.distances_ms);
    print_info (", medoid-shift ");
    print_value ("%.2f", t.medoid_shift_ms);
    print_info (", agglomeration ");
    print_value ("%.2f", t.agglomeration_ms);
    print_info (", total ");
    print_value ("%.2f", t.total_ms);
    print_info ("\n");
  }

  if (clusters.empty()) {
    // Never an empty output reported as done.
    const std::size_t n = organized ? kc.getIndices()->size() : finite;
    if (method != plc_apps::KeyframeMethod::Lccp && n > kc.getMaxFeatures())
      print_error ("%s: %zu features exceed the keyframe stage's limit of %zu (its "
                   "matrices grow with the square): "
                   "an unorganized view can be re-projected into its image with "
                   "-intrinsics fx,fy,cx,cy, which "
                   "detects features on it; otherwise subsample the cloud\n",
                   in_path.c_str(),
                   n,
                   kc.getMaxFeatures());
    else
      print_error ("%s: the keyframe stage gave no cluster for %zu features\n",
                   in_path.c_str(),
                   n);
    return 3;
  }
  const bool label_all = find_switch (argc, argv, "-label_all") ||
                         (organized && !find_switch (argc, argv, "-features_only"));
  pcl::PointCloud<pcl::PointXYZRGBL> out;
  std::size_t labelled = 0;
  if (label_all) {
    // Every point takes the cluster of its region's features, as PCL's
    // segmentations label every point: label 1 + cluster, 0 without depth.
    tt.tic();
    plc::PointLabelling how;
    const std::vector<int> labels = plc::labelEveryPoint (*work, clusters, &how);
    out = *cloud;
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i].label = labels[i] < 0 ? 0u : static_cast<std::uint32_t> (labels[i]) + 1u;
      labelled += labels[i] < 0 ? 0u : 1u;
    }
    print_info ("Labelled ");
    print_value ("%zu", labelled);
    print_info (" of %zu valid points (%zu over the %s from a feature across no depth "
                "edge or fold, %zu by the "
                "nearest feature in 3D; %zu large planes as one segment each, %zu "
                "surfaces as segments of their own) "
                "in ",
                how.valid,
                how.by_region,
                organized ? "image grid" : "(no) grid",
                how.by_nearest,
                how.planes,
                how.own_segments);
    print_value ("%g", tt.toc());
    print_info (" ms\n");
  }
  else
    for (std::size_t c = 0; c < clusters.size(); ++c)
      for (const auto idx : clusters[c].indices) {
        pcl::PointXYZRGBL p = (*cloud)[idx];
        p.label = static_cast<std::uint32_t> (c);
        out.push_back (p);
        ++labelled;
      }
  out.sensor_origin_ = cloud->sensor_origin_;
  out.sensor_orientation_ = cloud->sensor_orientation_;
  tt.tic();
  if (label_all && !out.empty()) {
    if (pcl::io::savePCDFileBinaryCompressed (out_path, out) < 0) {
      print_error ("%s: cannot write\n", out_path.c_str());
      return -1;
    }
  }
  else if (out.empty()) {
    // PCL refuses to write an empty binary cloud; an ASCII header-only file is valid.
    if (pcl::io::savePCDFileASCII (out_path, out) < 0) {
      print_error ("%s: cannot write\n", out_path.c_str());
      return -1;
    }
  }
  else if (pcl::io::savePCDFileBinary (out_path, out) < 0) {
    print_error ("%s: cannot write\n", out_path.c_str());
    return -1;
  }
  print_info ("Wrote ");
  print_value ("%s", out_path.c_str());
  print_info (" [");
  print_value ("%zu", labelled);
  if (label_all)
    print_info (" labelled points of %zu, ", out.size());
  else
    print_info (" labelled features, ");
  print_value ("%g", tt.toc());
  print_info (" ms]\n");
  return 0;
}
