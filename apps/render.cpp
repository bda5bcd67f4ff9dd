/*
 * pcl_live_cluster_render: pictures of a run (Angeli & Davison, BMVC 2010):
 * the clustered 3D map with the camera trajectory (Figure 3), keyframe
 * overlays and the two clustering stages (Figure 1), and the timing plots
 * (Figure 6). Map renders need an X display; without one a private Xvfb is
 * started when installed.
 */
#include <pcl/common/io.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include <opencv2/imgcodecs.hpp>

#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>
#include <pcl_live_cluster/visualization/cluster_palette.h>
#include <pcl_live_cluster/visualization/headless_display.h>
#include <pcl_live_cluster/visualization/keyframe_overlay.h>
#include <pcl_live_cluster/visualization/map_render.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <set>

using namespace pcl::console;
namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace {
void
printHelp (const char* name)
{
  print_error ("Syntax is: %s INPUT -o out.png <options>\n", name);
  print_info (
      "  INPUT is one of:\n"
      "    map.pcd       : PointXYZRGBL map, label = persistent cluster id "
      "(pcl_live_cluster_sequence's map.pcd):\n"
      "                    a 3D render, points coloured by cluster (needs X; a private "
      "Xvfb is started if needed)\n"
      "    keyframe.pcd  : with -overlay or -stages, the keyframe image with its "
      "features in cluster colours\n"
      "    timings.csv   : the timing plots (keyframe stage vs features per keyframe, "
      "MCL vs features in the map)\n"
      "  where options are:\n"
      "    -o out.png             : output image (required)\n"
      "    -size WxH              : image size, pixels (default 1280x960 for a map, "
      "1400x560 for timings;\n"
      "                             overlays keep the keyframe image's size)\n"
      "  map renders:\n"
      "    -trajectory OUTDIR     : camera poses from OUTDIR/trajectory.csv, else the "
      "VIEWPOINTs of OUTDIR/*.pcd\n"
      "                             (or OUTDIR/keyframes/*.pcd), or a trajectory.csv "
      "file itself:\n"
      "                             trajectory polyline + one frustum per keyframe\n"
      "    -view AZ,EL            : turn the automatic view by AZ degrees about the up "
      "axis and EL degrees up\n"
      "    -original              : second viewport on the right with the points' own "
      "colours\n"
      "    -point_size P          : point size, pixels (default: height / 240)\n"
      "    -frustum D             : frustum depth, metres (default: twice the median "
      "keyframe step)\n"
      "    -white                 : white background (default: dark)\n"
      "    -surroundings S.pcd    : the scene around the features, drawn faint "
      "(OUTDIR/render/surroundings.pcd\n"
      "                             of a sequence run with -render)\n"
      "    -no_outlines           : no box and id around each cluster\n"
      "  keyframe overlays (no display needed):\n"
      "    -overlay               : draw the features with the PCD's labels as cluster "
      "ids\n"
      "    -stages                : cluster the keyframe and draw medoid-shift modes "
      "beside merged clusters (Fig. 1)\n"
      "    -image img.png         : keyframe image (default: <stem>.png next to the "
      "PCD)\n"
      "    -intrinsics fx,fy,cx,cy: pinhole intrinsics, pixels (default: "
      "<stem>.intrinsics.txt or intrinsics.txt)\n"
      "    -radius R              : feature disc radius, pixels (default: image width "
      "/ 160)\n"
      "  labelled whole frames (no display needed):\n"
      "    -labels                : an organized PCD with a label on every point "
      "(pcl_live_cluster_keyframe's\n"
      "                             output, -label_all: 1 + cluster, 0 = no depth): "
      "its colour image beside\n"
      "                             the points in cluster colours, black where there "
      "is no depth\n");
}

bool
hasExtension (const std::string& path, const std::string& ext)
{
  return path.size() >= ext.size() &&
         std::equal (ext.rbegin(), ext.rend(), path.rbegin(), [] (char a, char b) {
           return a == std::tolower (static_cast<unsigned char> (b));
         });
}

/** The overlay's intrinsics: -intrinsics, else <stem>.intrinsics.txt or the
 * folder's intrinsics.txt. False after printing why. */
bool
overlayIntrinsics (int argc,
                   char** argv,
                   const std::string& in_path,
                   const fs::path& stem,
                   plc::PinholeIntrinsics& K)
{
  std::string intrinsics_text, error;
  parse_argument (argc, argv, "-intrinsics", intrinsics_text);
  if (!intrinsics_text.empty()) {
    if (!plc::parseIntrinsics (intrinsics_text, K)) {
      print_error ("-intrinsics needs fx,fy,cx,cy with positive focal lengths.\n");
      return false;
    }
    return true;
  }
  std::error_code ec;
  const fs::path own = stem.string() + ".intrinsics.txt",
                 shared = fs::path (in_path).parent_path() / "intrinsics.txt";
  const fs::path file = fs::exists (own, ec) ? own : shared;
  if (!fs::exists (file, ec) || !plc::readIntrinsicsFile (file.string(), K, &error)) {
    print_error ("%s: no usable intrinsics (%s); give -intrinsics fx,fy,cx,cy\n",
                 in_path.c_str(),
                 error.empty() ? "no .intrinsics.txt" : error.c_str());
    return false;
  }
  return true;
}

/** -stages: the keyframe clustered, medoid-shift modes beside merged clusters
 * (Fig. 1); else the features with the PCD's labels as cluster ids. */
cv::Mat
drawOverlay (const pcl::PointCloud<pcl::PointXYZRGBL>::Ptr& cloud,
             const cv::Mat& image,
             const plc::PinholeIntrinsics& K,
             const plc::FeatureOverlayStyle& style,
             bool stages)
{
  const std::vector<cv::Point2f> pixels = plc::projectFeatures (*cloud, K);
  if (!stages) {
    std::vector<std::uint32_t> labels (cloud->size());
    for (std::size_t i = 0; i < cloud->size(); ++i)
      labels[i] = (*cloud)[i].label;
    return plc::drawClusteredFeatures (image, pixels, labels, style);
  }
  plc::KeyframeClustering<pcl::PointXYZRGBL> kc;
  kc.setInputCloud (cloud);
  kc.setImage (image, K);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  const cv::Mat out = plc::drawClusteringStages (
      image,
      pixels,
      plc::labelsFromClusters (kc.getMedoidShiftClusters(), cloud->size()),
      plc::labelsFromClusters (clusters, cloud->size()),
      style);
  print_info ("Medoid-shift modes: ");
  print_value ("%zu", kc.getMedoidShiftClusters().size());
  print_info (", merged clusters: ");
  print_value ("%zu", clusters.size());
  print_info ("\n");
  return out;
}

/** `-overlay` / `-stages`: a keyframe's features drawn on its image. */
int
keyframeOverlay (int argc,
                 char** argv,
                 const std::string& in_path,
                 const std::string& out_path,
                 bool stages)
{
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
  const fs::path stem = fs::path (in_path).replace_extension();
  std::string image_path = stem.string() + ".png";
  parse_argument (argc, argv, "-image", image_path);
  plc::PinholeIntrinsics K;
  if (!overlayIntrinsics (argc, argv, in_path, stem, K))
    return -1;
  const cv::Mat image = cv::imread (image_path, cv::IMREAD_COLOR);
  if (image.empty()) {
    print_error ("%s: cannot read the image (give -image)\n", image_path.c_str());
    return -1;
  }
  plc::FeatureOverlayStyle style;
  parse_argument (argc, argv, "-radius", style.radius);
  if (style.radius < 0) {
    print_error ("-radius must be >= 0.\n");
    return -1;
  }
  const cv::Mat out = drawOverlay (cloud, image, K, style, stages);
  bool ok = !out.empty();
  try {
    ok = ok && cv::imwrite (out_path, out);
  }
  catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) {
    print_error ("%s: cannot write\n", out_path.c_str());
    return -1;
  }
  print_info ("Wrote ");
  print_value ("%s", out_path.c_str());
  print_info (" [%d x %d, %zu features, ", out.cols, out.rows, cloud->size());
  print_value ("%g", tt.toc());
  print_info (" ms]\n");
  return 0;
}

/** `-labels`: an organized cloud labelled on every point, as an image pair. */
int
labelledFrame (const std::string& in_path, const std::string& out_path)
{
  TicToc tt;
  tt.tic();
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  plc::KeyframeFileInfo info;
  std::string error;
  if (!plc::loadKeyframePCD (in_path, cloud, info, error)) {
    print_error ("%s\n", error.c_str());
    return -1;
  }
  if (cloud.height <= 1 || !info.has_label) {
    print_error ("%s: -labels needs an organized cloud with a label field "
                 "(pcl_live_cluster_keyframe -label_all)\n",
                 in_path.c_str());
    return -1;
  }
  const int w = static_cast<int> (cloud.width), h = static_cast<int> (cloud.height);
  cv::Mat image (h, 2 * w, CV_8UC3, cv::Scalar (0, 0, 0));
  std::set<std::uint32_t> labels;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const auto& p = cloud (u, v);
      image.at<cv::Vec3b> (v, u) = cv::Vec3b (p.b, p.g, p.r);
      if (p.label == 0 || !std::isfinite (p.z))
        continue;
      labels.insert (p.label);
      // The cluster's colour, shaded by the point's brightness so that the scene stays
      // legible.
      const plc::PaletteColour c = plc::clusterColour (p.label - 1);
      const float grey = (0.299f * p.r + 0.587f * p.g + 0.114f * p.b) / 255.0f,
                  k = 0.55f + 0.45f * grey;
      image.at<cv::Vec3b> (v, w + u) = cv::Vec3b (static_cast<std::uint8_t> (c.b * k),
                                                  static_cast<std::uint8_t> (c.g * k),
                                                  static_cast<std::uint8_t> (c.r * k));
    }
  // Cluster boundaries in white.
  for (int v = 1; v < h; ++v)
    for (int u = 1; u < w; ++u) {
      const auto a = cloud (u, v).label, l = cloud (u - 1, v).label,
                 t = cloud (u, v - 1).label;
      if (a != 0 && ((l != 0 && l != a) || (t != 0 && t != a)))
        image.at<cv::Vec3b> (v, w + u) = cv::Vec3b (255, 255, 255);
    }
  if (!cv::imwrite (out_path, image)) {
    print_error ("%s: cannot write\n", out_path.c_str());
    return -1;
  }
  print_info ("Wrote ");
  print_value ("%s", out_path.c_str());
  print_info (" [%d x %d, %zu clusters, ", 2 * w, h, labels.size());
  print_value ("%g", tt.toc());
  print_info (" ms]\n");
  return 0;
}
/** The one input (map.pcd, keyframe.pcd or timings.csv): the argument with
 * such an extension that is no option's value. False after printing why. */
bool
findInput (int argc, char** argv, std::string& in_path)
{
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const std::string previous = i > 1 ? argv[i - 1] : "";
    // Values of options are not the input (-trajectory may name a .csv).
    if ((hasExtension (a, ".pcd") || hasExtension (a, ".csv")) && previous != "-o" &&
        previous != "-trajectory" && previous != "-image" &&
        previous != "-surroundings") {
      if (!in_path.empty()) {
        print_error ("Need exactly one input (map.pcd, keyframe.pcd or timings.csv), "
                     "got %s and %s\n",
                     in_path.c_str(),
                     a.c_str());
        return false;
      }
      in_path = a;
    }
  }
  if (in_path.empty()) {
    print_error ("Need one input: map.pcd, keyframe.pcd or timings.csv\n");
    return false;
  }
  return true;
}

/** timings.csv: Figure 6, the timing plots. */
int
timingPlot (const std::string& in_path,
            const std::string& out_path,
            const cv::Size& size)
{
  TicToc tt;
  tt.tic();
  std::string error;
  if (!plc::writeTimingPlot (in_path, out_path, size, &error)) {
    print_error ("%s\n", error.c_str());
    return -1;
  }
  print_info ("Wrote ");
  print_value ("%s", out_path.c_str());
  print_info (" [%d x %d, ", size.width, size.height);
  print_value ("%g", tt.toc());
  print_info (" ms]\n");
  return 0;
}

/** The map render's options: -view, -original, -point_size, -frustum, -white. */
bool
parseMapOptions (int argc, char** argv, plc::MapRenderOptions& options)
{
  std::vector<double> view;
  if (parse_x_arguments (argc, argv, "-view", view) >= 0) {
    if (view.size() != 2 || !std::isfinite (view[0]) || !std::isfinite (view[1])) {
      print_error ("-view must be AZ,EL in degrees\n");
      return false;
    }
    options.azimuth_deg = view[0];
    options.elevation_deg = view[1];
  }
  options.show_original = find_switch (argc, argv, "-original");
  parse_argument (argc, argv, "-point_size", options.point_size);
  parse_argument (argc, argv, "-frustum", options.frustum_depth);
  if (!(options.point_size >= 0.0) || !(options.frustum_depth >= 0.0)) {
    print_error ("-point_size and -frustum must be >= 0\n");
    return false;
  }
  if (find_switch (argc, argv, "-white"))
    options.background[0] = options.background[1] = options.background[2] = 1.0;
  options.outlines = !find_switch (argc, argv, "-no_outlines");
  std::string around;
  if (parse_argument (argc, argv, "-surroundings", around) >= 0) {
    pcl::PointCloud<pcl::PointXYZRGBL> points;
    plc::KeyframeFileInfo info;
    std::string error;
    if (!plc::loadKeyframePCD (around, points, info, error)) {
      print_error ("-surroundings: %s\n", error.c_str());
      return false;
    }
    pcl::PointCloud<pcl::PointXYZRGB>::Ptr rgb (new pcl::PointCloud<pcl::PointXYZRGB>);
    pcl::copyPointCloud (points, *rgb);
    options.surroundings = rgb;
  }
  return true;
}

/** The clustered map, and (-trajectory) the camera path. */
bool
loadMap (int argc,
         char** argv,
         const std::string& in_path,
         pcl::PointCloud<pcl::PointXYZRGBL>& map,
         std::vector<plc::KeyframePose>& trajectory)
{
  TicToc tt;
  tt.tic();
  plc::KeyframeFileInfo info;
  std::string error;
  if (!plc::loadKeyframePCD (in_path, map, info, error)) {
    print_error ("%s\n", error.c_str());
    return false;
  }
  if (!info.has_label)
    print_warn ("%s: no label field; every point gets cluster 0's colour\n",
                in_path.c_str());
  std::set<std::uint32_t> labels;
  for (const auto& p : map)
    labels.insert (p.label);
  print_info ("Loaded ");
  print_value ("%s", in_path.c_str());
  print_info (" [");
  print_value ("%zu", map.size());
  print_info (" points, ");
  print_value ("%zu", labels.size());
  print_info (" clusters, %g ms]\n", tt.toc());
  std::string trajectory_dir;
  if (parse_argument (argc, argv, "-trajectory", trajectory_dir) < 0)
    return true;
  if (!plc::readTrajectory (trajectory_dir, trajectory, &error)) {
    print_error ("%s\n", error.c_str());
    return false;
  }
  print_info ("Trajectory: ");
  print_value ("%zu", trajectory.size());
  print_info (" keyframes\n");
  return true;
}

/** map.pcd: the clustered map in VTK (under a private Xvfb without DISPLAY). */
int
mapImage (int argc,
          char** argv,
          const std::string& in_path,
          const std::string& out_path,
          const plc::MapRenderOptions& options)
{
  pcl::PointCloud<pcl::PointXYZRGBL> map;
  std::vector<plc::KeyframePose> trajectory;
  if (!loadMap (argc, argv, in_path, map, trajectory))
    return -1;
  // Before any VTK window: VTK aborts the process when X cannot be opened.
  plc::HeadlessDisplay display;
  std::string error;
  if (!display.ensure (&error)) {
    print_error ("%s\n", error.c_str());
    return 2;
  }
  if (display.startedXvfb())
    print_info ("Started a private Xvfb on %s\n", display.display().c_str());
  TicToc tt;
  tt.tic();
  if (!plc::renderMap (map, trajectory, options, out_path, &error)) {
    print_error ("%s\n", error.c_str());
    return -1;
  }
  print_info ("Wrote ");
  print_value ("%s", out_path.c_str());
  print_info (" [%d x %d, ", options.width, options.height);
  print_value ("%g", tt.toc());
  print_info (" ms]\n");
  return 0;
}
} // namespace

int
main (int argc, char** argv)
{
  print_info ("Render a clustered map, keyframe overlays or timing plots. For more "
              "information, use: %s -h\n",
              argv[0]);
  if (argc < 2 || find_switch (argc, argv, "-h")) {
    printHelp (argv[0]);
    return argc < 2 ? -1 : 0;
  }
  std::string out_path, in_path, size_text;
  parse_argument (argc, argv, "-o", out_path);
  if (out_path.empty()) {
    print_error ("Need an output image: -o out.png\n");
    return -1;
  }
  if (!hasExtension (out_path, ".png")) {
    print_error ("%s: the output must be a .png file\n", out_path.c_str());
    return -1;
  }
  if (!findInput (argc, argv, in_path))
    return -1;
  const bool have_size = parse_argument (argc, argv, "-size", size_text) >= 0;
  int width = 0, height = 0;
  if (have_size && !plc::parseImageSize (size_text, width, height)) {
    print_error ("-size must be WxH with 1 <= W, H <= 16384 (got '%s')\n",
                 size_text.c_str());
    return -1;
  }
  if (hasExtension (in_path, ".csv"))
    return timingPlot (
        in_path, out_path, have_size ? cv::Size (width, height) : cv::Size (1400, 560));
  if (find_switch (argc, argv, "-labels"))
    return labelledFrame (in_path, out_path);
  const bool stages = find_switch (argc, argv, "-stages");
  if (stages || find_switch (argc, argv, "-overlay"))
    return keyframeOverlay (argc, argv, in_path, out_path, stages);
  plc::MapRenderOptions options;
  if (have_size) {
    options.width = width;
    options.height = height;
  }
  if (!parseMapOptions (argc, argv, options))
    return -1;
  return mapImage (argc, argv, in_path, out_path, options);
}
