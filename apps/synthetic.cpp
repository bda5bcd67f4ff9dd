/*
 * pcl_live_cluster_synthetic: renders the synthetic tabletop scene (ground
 * truth included) as one organized keyframe PCD or as 7-Scenes sequences
 * along the camera paths of the consistency experiments (Angeli & Davison,
 * BMVC 2010, Figures 3 and 4).
 */
#include <pcl/common/io.h>
#include <pcl/common/point_tests.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/io/pcd_io.h>

#include <opencv2/imgcodecs.hpp>

#include <pcl_live_cluster/evaluation/frame_fixtures.h>
#include <pcl_live_cluster/evaluation/frame_views.h>
#include <pcl_live_cluster/evaluation/synthetic_masks.h>
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/io/keyframe_io.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

using namespace pcl::console;
namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace {
void
printHelp (const char* name)
{
  print_error ("Syntax is: %s keyframe out.pcd <options>\n"
               "       or: %s sequence OUTDIR <options>\n"
               "       or: %s rewrite in.pcd out.pcd <rewrite options>\n"
               "       or: %s views in.pcd OUTDIR <views options>\n",
               name,
               name,
               name,
               name);
  print_info (
      "  keyframe out.pcd : one organized PointXYZRGBL cloud in the world frame, label "
      "= object id,\n"
      "                     viewpoint = camera pose (binary_compressed PCD)\n"
      "  sequence OUTDIR  : one 7-Scenes folder per path, OUTDIR/PATH "
      "(frame-NNNNNN.color/depth/pose/label\n"
      "                     + camera-intrinsics.txt, scene.txt): -path sweep writes "
      "OUTDIR/sweep\n"
      "  where options are:\n"
      "    -path NAME   : sweep | orbit | dolly | topdown | approach (sequence also: "
      "all)\n"
      "                   (default: sweep for keyframe, all for sequence)\n"
      "    -frames N    : frames per path (default 40)\n"
      "    -frame I     : keyframe: which frame of the path (default N / 2)\n"
      "    -seed S      : texture seed (default 42; the geometry does not change)\n"
      "    -image F.png : keyframe: also write the colour image\n"
      "    -masks SPEC  : sequence: also write frame-NNNNNN.mask.png (16-bit instance "
      "ids, 0 = none) from\n"
      "                   the true ids, spoiled per frame as a 2D segmenter would: "
      "SPEC is clean or\n"
      "                   STEP[+STEP...] of split:P (each instance split in two), "
      "merge:P (joined with\n"
      "                   its neighbour), drop:P (all-zero mask), missing:P (no mask "
      "file), shuffle\n"
      "                   (random ids every frame), border:N (borders eroded or "
      "dilated by up to N px),\n"
      "                   seed:S; P are probabilities per instance (split, merge) or "
      "frame\n"
      "  rewrite in.pcd out.pcd : an organized frame (e.g. mOSD, the keyframe above) "
      "as other clouds PCL\n"
      "                     users have (the fixtures of the whole-frame tests):\n"
      "    -convention C: keep | identity | viewpoint-x180 (camera-frame points, "
      "VIEWPOINT 0 0 0 0 1 0 0)\n"
      "                   | negz (points turned 180 deg about x) | negz-mirror (about "
      "y) (default keep)\n"
      "    -walls D     : fill the regions without depth of >= 1 %% of the image with "
      "a back wall at D m,\n"
      "                   a left wall and a floor (labels 100, 110, 120)\n"
      "    -stereo K    : depth noise sigma = K z^2 m, correlated over ~5 px (0.004: a "
      "12 cm stereo rig)\n"
      "    -strip_colour: write FIELDS x y z only;  -black : rgb 0 on every point\n"
      "    -unorganize  : drop the points without depth, height 1\n"
      "  views in.pcd OUTDIR : a labelled organized frame (e.g. mOSD) seen from nearby "
      "poses, as a posed\n"
      "                     7-Scenes sequence with its true ids (label.png: the table "
      "1, objects L / 10):\n"
      "    -frames N    : poses (default 24)\n"
      "    -extent M    : length of the camera's arc, m (default 0.3), looking at the "
      "frame's median depth\n"
      "    -masks SPEC  : also write frame-NNNNNN.mask.png, as for sequence\n"
      "    -seed S      : noise and grain seed (default 1)\n");
}

bool
writeKeyframe (const plc::SyntheticScene& scene,
               plc::CameraPath path,
               int frames,
               int frame_index,
               const std::string& out_path,
               const std::string& image_path)
{
  TicToc tt;
  tt.tic();
  const std::vector<Eigen::Isometry3d> poses =
      plc::makeCameraPath (path, static_cast<std::size_t> (frames));
  plc::SyntheticFrame frame;
  if (!scene.render (poses[static_cast<std::size_t> (frame_index)],
                     plc::syntheticDefaultIntrinsics(),
                     frame)) {
    print_error ("Rendering failed.\n");
    return false;
  }
  const double render_ms = tt.toc();
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  plc::syntheticFrameToCloud (frame, cloud);
  tt.tic();
  int rc = -1;
  try {
    rc = pcl::io::savePCDFileBinaryCompressed (out_path, cloud);
  }
  catch (const std::exception& e) {
    print_error ("%s: cannot write: %s\n", out_path.c_str(), e.what());
    return false;
  }
  if (rc < 0) {
    print_error ("%s: cannot write\n", out_path.c_str());
    return false;
  }
  const double write_ms = tt.toc();
  std::size_t valid = 0;
  for (const auto& p : cloud)
    valid += std::isfinite (p.z) ? 1 : 0;
  print_info ("Wrote ");
  print_value ("%s", out_path.c_str());
  print_info (" [");
  print_value ("%u x %u", cloud.width, cloud.height);
  print_info (" points, ");
  print_value ("%zu", valid);
  print_info (" with depth; path %s frame %d of %d; render ",
              plc::cameraPathName (path).c_str(),
              frame_index,
              frames);
  print_value ("%g", render_ms);
  print_info (" ms, write ");
  print_value ("%g", write_ms);
  print_info (" ms]\n");
  if (!image_path.empty()) {
    bool ok = false;
    try {
      ok = cv::imwrite (image_path, frame.bgr);
    }
    catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) {
      print_error ("%s: cannot write the image\n", image_path.c_str());
      return false;
    }
    print_info ("Wrote ");
    print_value ("%s", image_path.c_str());
    print_info ("\n");
  }
  return true;
}

bool
writeSequence (const plc::SyntheticScene& scene,
               plc::CameraPath path,
               int frames,
               const std::string& dir,
               const plc::MaskSpoiling* masks)
{
  TicToc tt;
  tt.tic();
  std::string error;
  if (!plc::writeSyntheticSequence (
          scene,
          plc::makeCameraPath (path, static_cast<std::size_t> (frames)),
          plc::syntheticDefaultIntrinsics(),
          dir,
          &error)) {
    print_error ("%s\n", error.c_str());
    return false;
  }
  const double ms = tt.toc();
  print_info ("Wrote ");
  print_value ("%s", dir.c_str());
  print_info (" [path %s: ", plc::cameraPathName (path).c_str());
  print_value ("%d", frames);
  print_info (" frames in ");
  print_value ("%g", ms);
  print_info (" ms, %g ms per frame]\n", ms / frames);
  if (masks) {
    plc::SyntheticMaskCounts counts;
    if (!plc::writeSyntheticMasks (dir, *masks, &counts, &error)) {
      print_error ("%s\n", error.c_str());
      return false;
    }
    print_info (
        "Wrote %zu instance masks (%s): %zu all zero, %zu frames without a mask file\n",
        counts.written,
        masks->describe().c_str(),
        counts.dropped,
        counts.missing);
  }
  return true;
}
} // namespace

/** `views in.pcd OUTDIR`: frame_views.h on a file. */
int
views (int argc, char** argv)
{
  const std::vector<int> pcds = parse_file_extension_argument (argc, argv, ".pcd");
  if (pcds.size() != 1 || argc < 4) {
    print_error ("views needs an input .pcd file and an output folder.\n");
    return -1;
  }
  const std::string in_path = argv[pcds[0]], dir = argv[3];
  int frames = 24;
  double extent = 0.3;
  std::string mask_spec;
  parse_argument (argc, argv, "-frames", frames);
  parse_argument (argc, argv, "-extent", extent);
  parse_argument (argc, argv, "-masks", mask_spec);
  if (frames < 1 || frames > 10000 || !(extent >= 0.0 && extent <= 10.0)) {
    print_error ("-frames 1..10000, -extent 0..10 m.\n");
    return -1;
  }
  plc::MaskSpoiling spoiling;
  std::string error;
  if (!mask_spec.empty() && !plc::parseMaskSpoiling (mask_spec, spoiling, &error)) {
    print_error ("-masks %s: %s\n", mask_spec.c_str(), error.c_str());
    return -1;
  }
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  plc::KeyframeFileInfo info;
  if (!plc::loadKeyframePCD (in_path, cloud, info, error)) {
    print_error ("%s\n", error.c_str());
    return -1;
  }
  TicToc tt;
  tt.tic();
  std::vector<float> z;
  for (const auto& p : cloud)
    if (pcl::isXYZFinite (p))
      z.push_back (std::abs (p.z));
  if (z.empty()) {
    print_error ("%s: no point has finite coordinates\n", in_path.c_str());
    return -1;
  }
  std::nth_element (z.begin(), z.begin() + z.size() / 2, z.end());
  plc::FrameViewsInfo written;
  if (!plc::writeOrganizedFrameViews (
          cloud,
          plc::makeFrameViewPath (
              static_cast<std::size_t> (frames), extent, z[z.size() / 2]),
          dir,
          &written,
          &error)) {
    print_error ("%s: %s\n", in_path.c_str(), error.c_str());
    return -1;
  }
  print_info ("Wrote ");
  print_value ("%s", dir.c_str());
  print_info (
      " [%zu views of %s along %g m in %g ms; %.0f %% of the pixels with depth]\n",
      written.frames,
      in_path.c_str(),
      extent,
      tt.toc(),
      100.0 * written.mean_coverage);
  if (!mask_spec.empty()) {
    plc::SyntheticMaskCounts counts;
    if (!plc::writeSyntheticMasks (dir, spoiling, &counts, &error)) {
      print_error ("%s\n", error.c_str());
      return -1;
    }
    print_info (
        "Wrote %zu instance masks (%s)\n", counts.written, spoiling.describe().c_str());
  }
  return 0;
}

/** `rewrite in.pcd out.pcd`: frame_fixtures.h on a file. */
int
rewrite (int argc, char** argv)
{
  const std::vector<int> pcds = parse_file_extension_argument (argc, argv, ".pcd");
  if (pcds.size() != 2) {
    print_error ("rewrite needs an input and an output .pcd file.\n");
    return -1;
  }
  const std::string in_path = argv[pcds[0]], out_path = argv[pcds[1]];
  plc::FrameFixtureOptions options;
  std::string convention = "keep";
  int seed = 1;
  parse_argument (argc, argv, "-convention", convention);
  parse_argument (argc, argv, "-walls", options.wall_distance);
  parse_argument (argc, argv, "-stereo", options.stereo_noise);
  parse_argument (argc, argv, "-seed", seed);
  options.seed = static_cast<unsigned> (seed);
  options.black = find_switch (argc, argv, "-black");
  options.unorganize = find_switch (argc, argv, "-unorganize");
  const bool strip = find_switch (argc, argv, "-strip_colour");
  const std::pair<const char*, plc::FixtureConvention> names[] = {
      {"keep", plc::FixtureConvention::Keep},
      {"identity", plc::FixtureConvention::Identity},
      {"viewpoint-x180", plc::FixtureConvention::ViewpointX180},
      {"negz", plc::FixtureConvention::NegativeZ},
      {"negz-mirror", plc::FixtureConvention::NegativeZMirror}};
  bool known = false;
  for (const auto& [name, c] : names)
    if (convention == name) {
      options.convention = c;
      known = true;
    }
  if (!known || !(options.wall_distance >= 0.0f) || !(options.stereo_noise >= 0.0f)) {
    print_error ("-convention keep|identity|viewpoint-x180|negz|negz-mirror, -walls >= "
                 "0, -stereo >= 0.\n");
    return -1;
  }
  pcl::PointCloud<pcl::PointXYZRGBL> cloud, out;
  plc::KeyframeFileInfo info;
  std::string error;
  if (!plc::loadKeyframePCD (in_path, cloud, info, error)) {
    print_error ("%s\n", error.c_str());
    return -1;
  }
  if (!plc::rewriteFrame (cloud, options, out, &error)) {
    print_error ("%s: %s\n", in_path.c_str(), error.c_str());
    return -1;
  }
  int rc = 0;
  if (strip) {
    pcl::PointCloud<pcl::PointXYZ> xyz;
    pcl::copyPointCloud (out, xyz);
    rc = pcl::io::savePCDFileBinaryCompressed (out_path, xyz);
  }
  else
    rc = pcl::io::savePCDFileBinaryCompressed (out_path, out);
  if (rc < 0) {
    print_error ("%s: cannot write\n", out_path.c_str());
    return -1;
  }
  print_info ("Wrote ");
  print_value ("%s", out_path.c_str());
  print_info (" (%u x %u points)\n", out.width, out.height);
  return 0;
}

namespace {
/** The options of keyframe and sequence modes. */
struct RenderOptions {
  std::string mode, target;
  int frames = 40, seed = 42;
  std::vector<plc::CameraPath> paths;
  std::string mask_spec;
  plc::MaskSpoiling spoiling;
};

/** -frames, -seed, -path and -masks; false after printing why. */
bool
parseRenderOptions (int argc, char** argv, RenderOptions& o)
{
  parse_argument (argc, argv, "-frames", o.frames);
  parse_argument (argc, argv, "-seed", o.seed);
  if (o.frames < 1) {
    print_error ("-frames must be at least 1.\n");
    return false;
  }
  if (o.seed < 0) {
    print_error ("-seed must be non-negative.\n");
    return false;
  }
  std::string path_name = o.mode == "keyframe" ? "sweep" : "all";
  parse_argument (argc, argv, "-path", path_name);
  plc::CameraPath one;
  if (path_name == "all" && o.mode == "sequence")
    o.paths = plc::allCameraPaths();
  else if (plc::parseCameraPath (path_name, one))
    o.paths.push_back (one);
  else {
    print_error ("Unknown path '%s': use sweep, orbit, dolly, topdown, approach%s.\n",
                 path_name.c_str(),
                 o.mode == "sequence" ? " or all" : "");
    return false;
  }
  parse_argument (argc, argv, "-masks", o.mask_spec);
  if (!o.mask_spec.empty()) {
    std::string error;
    if (o.mode != "sequence") {
      print_error ("-masks applies to sequence mode.\n");
      return false;
    }
    if (!plc::parseMaskSpoiling (o.mask_spec, o.spoiling, &error)) {
      print_error ("-masks: %s\n", error.c_str());
      return false;
    }
  }
  return true;
}

/** keyframe mode: one frame of the path as a labelled organized PCD. */
int
keyframeMode (int argc,
              char** argv,
              const RenderOptions& o,
              const plc::SyntheticScene& scene)
{
  if (fs::path (o.target).extension() != ".pcd") {
    print_error ("keyframe needs an output file ending in .pcd, got '%s'.\n",
                 o.target.c_str());
    return -1;
  }
  int frame_index = o.frames / 2;
  parse_argument (argc, argv, "-frame", frame_index);
  if (frame_index < 0 || frame_index >= o.frames) {
    print_error (
        "-frame must be in [0, %d) (the path has %d frames).\n", o.frames, o.frames);
    return -1;
  }
  std::string image_path;
  parse_argument (argc, argv, "-image", image_path);
  // Checked before rendering, so a typo in the folder fails at once and clearly.
  for (const std::string& file : {o.target, image_path}) {
    const fs::path parent = fs::path (file).parent_path();
    std::error_code ec;
    if (!file.empty() && !parent.empty() && !fs::is_directory (parent, ec)) {
      print_error ("%s: the output folder %s does not exist.\n",
                   file.c_str(),
                   parent.string().c_str());
      return -1;
    }
  }
  return writeKeyframe (
             scene, o.paths.front(), o.frames, frame_index, o.target, image_path)
             ? 0
             : -1;
}

/** sequence mode: the frames of each path P in OUTDIR/P. */
int
sequenceMode (const RenderOptions& o, const plc::SyntheticScene& scene)
{
  TicToc total;
  total.tic();
  for (plc::CameraPath p : o.paths) {
    // One rule for one path or all: the frames of path P go to OUTDIR/P.
    const std::string dir = (fs::path (o.target) / plc::cameraPathName (p)).string();
    if (!writeSequence (
            scene, p, o.frames, dir, o.mask_spec.empty() ? nullptr : &o.spoiling))
      return -1;
  }
  if (o.paths.size() > 1) {
    print_info ("Wrote %zu sequences in ", o.paths.size());
    print_value ("%g", total.toc());
    print_info (" ms\n");
  }
  return 0;
}
} // namespace

int
main (int argc, char** argv)
{
  print_info ("Render the synthetic tabletop scene with ground truth. For more "
              "information, use: %s -h\n",
              argv[0]);
  if (argc < 3 || find_switch (argc, argv, "-h")) {
    printHelp (argv[0]);
    return find_switch (argc, argv, "-h") ? 0 : -1; // help is not an error
  }
  RenderOptions o;
  o.mode = argv[1];
  o.target = argv[2];
  if (o.mode == "rewrite")
    return rewrite (argc, argv);
  if (o.mode == "views")
    return views (argc, argv);
  if (o.mode != "keyframe" && o.mode != "sequence") {
    print_error ("Unknown mode '%s': use keyframe, sequence, rewrite or views.\n",
                 o.mode.c_str());
    return -1;
  }
  if (!parseRenderOptions (argc, argv, o))
    return -1;
  const plc::SyntheticScene scene (static_cast<std::uint32_t> (o.seed));
  return o.mode == "keyframe" ? keyframeMode (argc, argv, o, scene)
                              : sequenceMode (o, scene);
}
