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
using Cloud = pcl::PointCloud<pcl::PointXYZRGBL>;

/** One keyframe through the keyframe stage: its options, its clouds, its
 * clusters. A step that fails sets \a status, the exit status. */
struct KeyframeRun {
  std::string in_path, out_path;
  plc::KeyframeClustering<pcl::PointXYZRGBL> kc;
  plc::LccpKeyframeSegmenter<pcl::PointXYZRGBL> lccp;
  plc_apps::KeyframeMethod method = plc_apps::KeyframeMethod::Auto;
  plc::FeatureDetectionParameters detection;
  Cloud::Ptr cloud{new Cloud};
  /** The cloud the stages see: an organized frame in its camera's frame when
   * its VIEWPOINT contradicts its grid or it has no colour (then shaded by its
   * surface normals); otherwise the cloud as read. Indices are shared. */
  Cloud::Ptr work;
  plc::KeyframeFileInfo info;
  cv::Mat image; ///< -image
  plc::PinholeIntrinsics intrinsics;
  bool organized = false;
  std::size_t finite = 0; ///< points with a finite position
  std::vector<pcl::PointIndices> clusters;
  TicToc tt;
  int status = -1;
};

/** The options checked before the cloud is read (-method auto is resolved
 * once it is known whether the cloud is organized). */
bool
parseOptions (int argc, char** argv, KeyframeRun& run)
{
  const std::vector<int> pcd_args = parse_file_extension_argument (argc, argv, ".pcd");
  if (pcd_args.size() != 2) {
    print_error ("Need one input PCD file and one output PCD file.\n");
    return false;
  }
  run.in_path = argv[pcd_args[0]];
  run.out_path = argv[pcd_args[1]];
  if (!plc_apps::applyKeyframeOptions (argc, argv, run.kc, &run.method))
    return false;
  if (run.method == plc_apps::KeyframeMethod::Lccp &&
      !plc_apps::applyLccpOptions (argc, argv, run.lccp))
    return false;
  parse_argument (argc, argv, "-max_features", run.detection.max_features);
  if (run.detection.max_features < 1) {
    print_error ("-max_features must be >= 1.\n");
    return false;
  }
  run.detection.border = run.kc.getPatchSize() / 2;
  if (find_switch (argc, argv, "-label_all") &&
      find_switch (argc, argv, "-features_only")) {
    print_error ("-label_all and -features_only exclude each other.\n");
    return false;
  }
  return true;
}

bool
loadCloud (KeyframeRun& run)
{
  run.tt.tic();
  std::string error;
  if (!plc::loadKeyframePCD (run.in_path, *run.cloud, run.info, error)) {
    print_error ("%s\n", error.c_str());
    return false;
  }
  for (const auto& w : run.info.warnings)
    print_warn ("%s\n", w.c_str());
  print_info ("Loaded ");
  print_value ("%s", run.in_path.c_str());
  print_info (" [done, ");
  print_value ("%g", run.tt.toc());
  print_info (" ms : ");
  print_value ("%u x %u", run.cloud->width, run.cloud->height);
  print_info (" points]\n");
  return true;
}

/** -intrinsics without -image: an unorganized cloud of one view (NaNs removed)
 * back into its grid, so that features are detected on its image and dense
 * mode can run. */
bool
reprojectCloud (KeyframeRun& run,
                const std::string& intrinsics_text,
                const std::string& size_text)
{
  plc::PinholeIntrinsics intrinsics;
  int width = 640, height = 480;
  if (!plc::parseIntrinsics (intrinsics_text, intrinsics) ||
      (!size_text.empty() && !plc::parseImageSize (size_text, width, height))) {
    print_error ("-intrinsics needs fx,fy,cx,cy (positive focal lengths), -size WxH "
                 "(default 640x480).\n");
    return false;
  }
  Cloud& cloud = *run.cloud;
  if (plc::isOrganizedKeyframeCloud (cloud)) {
    print_warn ("%s: already organized; -intrinsics without -image ignored\n",
                run.in_path.c_str());
    return true;
  }
  run.tt.tic();
  const std::size_t before = cloud.size();
  std::string why;
  if (plc::reprojectToOrganized (cloud, intrinsics, width, height, cloud, &why) < 0) {
    print_error ("%s: %s\n", run.in_path.c_str(), why.c_str());
    return false;
  }
  std::size_t placed = 0;
  for (const auto& p : cloud)
    placed += pcl::isXYZFinite (p) ? 1 : 0;
  print_info ("Re-projected ");
  print_value ("%zu", placed);
  print_info (" of %zu points into the %dx%d grid of the intrinsics (nearest per "
              "pixel) in ",
              before,
              width,
              height);
  print_value ("%g", run.tt.toc());
  print_info (" ms\n");
  return true;
}

/** -image with -intrinsics: the keyframe image the patches are read from. */
bool
readKeyframeImage (KeyframeRun& run,
                   const std::string& image_path,
                   const std::string& intrinsics_text)
{
  plc::PinholeIntrinsics intrinsics;
  if (image_path.empty() || !plc::parseIntrinsics (intrinsics_text, intrinsics)) {
    print_error ("-image needs -intrinsics fx,fy,cx,cy (positive focal lengths) and "
                 "vice versa.\n");
    return false;
  }
  const cv::Mat image = cv::imread (image_path, cv::IMREAD_COLOR);
  if (image.empty()) {
    print_error ("%s: cannot read the image\n", image_path.c_str());
    return false;
  }
  std::string problem;
  if (!plc::checkKeyframeImage (*run.cloud, image, intrinsics, &problem)) {
    print_error (
        "%s for %s: %s\n", image_path.c_str(), run.in_path.c_str(), problem.c_str());
    return false;
  }
  run.image = image;
  run.intrinsics = intrinsics;
  return true;
}

bool
applyImageOptions (int argc, char** argv, KeyframeRun& run)
{
  std::string image_path, intrinsics_text, size_text;
  parse_argument (argc, argv, "-image", image_path);
  parse_argument (argc, argv, "-intrinsics", intrinsics_text);
  parse_argument (argc, argv, "-size", size_text);
  if (image_path.empty() && !intrinsics_text.empty())
    return reprojectCloud (run, intrinsics_text, size_text);
  if (!image_path.empty() || !intrinsics_text.empty())
    return readKeyframeImage (run, image_path, intrinsics_text);
  return true;
}

/** The keyframe stage for the cloud as read, and the cloud it sees. */
bool
prepareStage (int argc, char** argv, KeyframeRun& run)
{
  run.organized = plc::isOrganizedKeyframeCloud (*run.cloud);
  run.kc =
      plc::KeyframeClustering<pcl::PointXYZRGBL>(); // the first pass's settings off
  if (!plc_apps::applyKeyframeOptions (argc, argv, run.kc, &run.method, run.organized))
    return false;
  if (!run.image.empty())
    run.kc.setImage (run.image, run.intrinsics);
  print_info ("Keyframe stage: ");
  print_value ("%s", plc_apps::keyframeMethodName (run.method));
  print_info (" (%s cloud)\n", run.organized ? "organized" : "sparse");
  run.work = run.cloud;
  const bool colourless = !run.info.has_colour || plc::hasNoColour (*run.cloud);
  const char* no_colour_reason =
      !run.info.has_colour ? "no rgb field" : "rgb is black on every point";
  const char* in = run.in_path.c_str();
  if (run.organized) {
    const bool turned = plc_apps::correctOrganizedViewpoint (*run.cloud, run.in_path);
    if (turned || colourless) {
      run.work.reset (new Cloud);
      plc::toCameraFrame (*run.cloud, *run.work);
    }
    if (colourless) {
      const std::size_t shaded = plc::shadeByNormals (*run.work);
      if (shaded == 0) {
        print_error ("%s: %s and no point has a surface normal: neither colour nor "
                     "geometry to detect features "
                     "on\n",
                     in,
                     no_colour_reason);
        run.status = 3;
        return false;
      }
      print_warn ("%s: %s: features detected and patches read on its surface normals "
                  "shaded as colour (geometry "
                  "only; %zu points have a normal)\n",
                  in,
                  no_colour_reason,
                  shaded);
    }
  }
  else if (colourless)
    print_warn ("%s: %s: every point is black, so appearance is alike for all and 3D "
                "geometry alone separates the "
                "clusters\n",
                in,
                no_colour_reason);
  run.kc.setInputCloud (run.work);
  if (plc_apps::needsOrganizedCloud (run.method) && !run.organized) {
    print_error ("%s: not organized (%u x %u points): -method %s needs an organized "
                 "RGB-D cloud\n",
                 in,
                 run.cloud->width,
                 run.cloud->height,
                 plc_apps::keyframeMethodName (run.method));
    return false;
  }
  return true;
}

/** The features: detected on an organized cloud's image, or spread evenly
 * over a scan (a cloud of more points than a feature cloud has). Never an
 * empty output reported as done: a cloud without usable points is refused. */
bool
chooseFeatures (KeyframeRun& run)
{
  const Cloud& cloud = *run.cloud;
  const int max_features = run.detection.max_features;
  if (run.organized) {
    run.tt.tic();
    pcl::IndicesPtr features (
        new pcl::Indices (plc::detectOrganizedFeatures (*run.work, run.detection)));
    const double detect_ms = run.tt.toc();
    run.kc.setIndices (features);
    print_info ("Detected ");
    print_value ("%zu", features->size());
    print_info (" features on the %ux%u image in ", cloud.width, cloud.height);
    print_value ("%g", detect_ms);
    print_info (" ms\n");
  }
  for (const auto& p : cloud)
    run.finite += pcl::isXYZFinite (p) ? 1 : 0;
  if (!run.organized && run.finite > static_cast<std::size_t> (max_features) &&
      (!run.info.has_label || run.finite > run.kc.getMaxFeatures())) {
    run.tt.tic();
    float leaf = 0.0f;
    pcl::IndicesPtr features (new pcl::Indices (
        plc::uniformSubsample (cloud, static_cast<std::size_t> (max_features), &leaf)));
    run.kc.setIndices (features);
    print_info ("Chose ");
    print_value ("%zu", features->size());
    print_info (" of %zu points as features by uniform sampling (pcl::UniformSampling, "
                "voxel %.4g m; "
                "-max_features %d) in ",
                run.finite,
                leaf,
                max_features);
    print_value ("%g", run.tt.toc());
    print_info (" ms\n");
  }
  run.status = 3;
  if (run.finite == 0) {
    print_error ("%s: no point has a finite position (%zu points: no usable depth); "
                 "nothing to cluster\n",
                 run.in_path.c_str(),
                 cloud.size());
    return false;
  }
  if (run.organized && run.kc.getIndices()->empty()) {
    print_error ("%s: no feature detected (%zu of %zu points have depth, %.0f %%; the "
                 "image has no corner "
                 "where there is depth)\n",
                 run.in_path.c_str(),
                 run.finite,
                 cloud.size(),
                 100.0 * run.finite / cloud.size());
    return false;
  }
  return true;
}

/** "Final clusters: K (sizes ...)" for both stages. */
void
printClusters (const std::vector<pcl::PointIndices>& clusters)
{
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
}

/** -method lccp: supervoxels + LCCP on the organized frame. */
void
runLccp (KeyframeRun& run)
{
  run.lccp.setInputCloud (run.work);
  // The detected features (organized is checked before).
  run.lccp.setIndices (run.kc.getIndices());
  run.lccp.extract (run.clusters);
  const auto& t = run.lccp.getTimings();
  print_info ("Features: ");
  print_value ("%zu", run.kc.getIndices()->size());
  print_info ("; supervoxels: ");
  print_value ("%zu", run.lccp.getSupervoxelCount());
  printClusters (run.clusters);
  print_info ("Time (ms): supervoxels ");
  print_value ("%.2f", t.supervoxels_ms);
  print_info (", lccp ");
  print_value ("%.2f", t.lccp_ms);
  print_info (", total ");
  print_value ("%.2f", t.total_ms);
  print_info ("\n");
}

/** The paper's keyframe stage (section 2.1) or one of its modes. */
void
runKeyframeClustering (KeyframeRun& run)
{
  auto& kc = run.kc;
  kc.extract (run.clusters);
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
  printClusters (run.clusters);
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

/** The clusters; never an empty output reported as done. */
bool
cluster (KeyframeRun& run)
{
  if (run.method == plc_apps::KeyframeMethod::Lccp)
    runLccp (run);
  else
    runKeyframeClustering (run);
  if (!run.clusters.empty())
    return true;
  const std::size_t n = run.organized ? run.kc.getIndices()->size() : run.finite;
  if (run.method != plc_apps::KeyframeMethod::Lccp && n > run.kc.getMaxFeatures())
    print_error ("%s: %zu features exceed the keyframe stage's limit of %zu (its "
                 "matrices grow with the square): "
                 "an unorganized view can be re-projected into its image with "
                 "-intrinsics fx,fy,cx,cy, which "
                 "detects features on it; otherwise subsample the cloud\n",
                 run.in_path.c_str(),
                 n,
                 run.kc.getMaxFeatures());
  else
    print_error ("%s: the keyframe stage gave no cluster for %zu features\n",
                 run.in_path.c_str(),
                 n);
  run.status = 3;
  return false;
}

/** -label_all: every point takes the cluster of its region's features, as
 * PCL's segmentations label every point: label 1 + cluster, 0 without depth.
 * \return the points labelled. */
std::size_t
labelAllPoints (KeyframeRun& run, Cloud& out)
{
  run.tt.tic();
  plc::PointLabelling how;
  const std::vector<int> labels = plc::labelEveryPoint (*run.work, run.clusters, &how);
  out = *run.cloud;
  std::size_t labelled = 0;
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
              run.organized ? "image grid" : "(no) grid",
              how.by_nearest,
              how.planes,
              how.own_segments);
  print_value ("%g", run.tt.toc());
  print_info (" ms\n");
  return labelled;
}

/** out.pcd: every point labelled (-label_all) or the features alone. */
bool
writeOutput (int argc, char** argv, KeyframeRun& run)
{
  const bool label_all = find_switch (argc, argv, "-label_all") ||
                         (run.organized && !find_switch (argc, argv, "-features_only"));
  Cloud out;
  std::size_t labelled = 0;
  if (label_all)
    labelled = labelAllPoints (run, out);
  else
    for (std::size_t c = 0; c < run.clusters.size(); ++c)
      for (const auto idx : run.clusters[c].indices) {
        pcl::PointXYZRGBL p = (*run.cloud)[idx];
        p.label = static_cast<std::uint32_t> (c);
        out.push_back (p);
        ++labelled;
      }
  out.sensor_origin_ = run.cloud->sensor_origin_;
  out.sensor_orientation_ = run.cloud->sensor_orientation_;
  run.tt.tic();
  // PCL refuses to write an empty binary cloud; an ASCII header-only file is valid.
  const int written = label_all && !out.empty()
                          ? pcl::io::savePCDFileBinaryCompressed (run.out_path, out)
                      : out.empty() ? pcl::io::savePCDFileASCII (run.out_path, out)
                                    : pcl::io::savePCDFileBinary (run.out_path, out);
  if (written < 0) {
    print_error ("%s: cannot write\n", run.out_path.c_str());
    return false;
  }
  print_info ("Wrote ");
  print_value ("%s", run.out_path.c_str());
  print_info (" [");
  print_value ("%zu", labelled);
  if (label_all)
    print_info (" labelled points of %zu, ", out.size());
  else
    print_info (" labelled features, ");
  print_value ("%g", run.tt.toc());
  print_info (" ms]\n");
  return true;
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
  KeyframeRun run;
  if (!parseOptions (argc, argv, run) || !loadCloud (run) ||
      !applyImageOptions (argc, argv, run) || !prepareStage (argc, argv, run) ||
      !chooseFeatures (run) || !cluster (run))
    return run.status;
  run.status = -1;
  return writeOutput (argc, argv, run) ? 0 : -1;
}
