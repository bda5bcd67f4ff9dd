/*
 * pcl_live_cluster_sequence: the live pipeline of Angeli & Davison, BMVC 2010,
 * over a whole sequence: keyframe clustering, co-occurrence accumulation and
 * background MCL with persistent cluster ids.
 *
 *   pcl_live_cluster_sequence INPUT -o OUTDIR [-state file.ckpt] [options]
 *
 * INPUT is a folder of keyframe PCDs (sparse PointXYZRGBL, label = feature id,
 * viewpoint = camera pose; optional <stem>.png + <stem>.intrinsics.txt), or a
 * posed RGB-D sequence (7-Scenes or TUM layout) that the front end turns into
 * keyframes. -method auto|paper|sparse|dense|lccp|masks picks the keyframe stage
 * (auto, the default: dense on organized keyframes, i.e. RGB-D sequences and
 * organized PCDs, sparse on sparse ones); dense and lccp run on the organized
 * RGB-D frame of each keyframe, built from its depth image and dropped after
 * the keyframe stage; masks takes each feature's cluster from a per-frame
 * instance mask of a 2D segmenter (<frame>.mask.png beside each frame). A run
 * whose map ends empty exits with status 3 and the reason.
 */
#include <pcl/common/io.h>
#include <pcl/common/time.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <opencv2/imgcodecs.hpp>

#include "keep_freed_memory.h"
#include "keyframe_options.h"
#include "odometry_summary.h"
#include "run_rows.h"
#include <pcl_live_cluster/frontend/depth_degradation.h>
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/frontend/feature_tracker.h>
#include <pcl_live_cluster/frontend/mask_keyframe_segmenter.h>
#include <pcl_live_cluster/frontend/organized_projection.h>
#include <pcl_live_cluster/frontend/rgbd_keyframe_source.h>
#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/io/run_output.h>
#include <pcl_live_cluster/sequence/live_clustering.h>
#include <pcl_live_cluster/visualization/headless_display.h>
#include <pcl_live_cluster/visualization/keyframe_overlay.h>
#include <pcl_live_cluster/visualization/map_render.h>
#include <pcl_live_cluster/visualization/map_surroundings.h>
#include <pcl_live_cluster/visualization/overlay_video.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <unordered_map>

using namespace pcl::console;
namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;
using PointT = pcl::PointXYZRGBL;

namespace {
void
printHelp (const char* name)
{
  print_error ("Syntax is: %s INPUT -o OUTDIR [options]\n", name);
  print_info (
      "  INPUT: a folder of keyframe PCDs in name order (PointXYZRGBL, label = feature "
      "id, viewpoint =\n"
      "         camera pose; optional <stem>.png with <stem>.intrinsics.txt or "
      "intrinsics.txt), or a posed\n"
      "         RGB-D sequence folder (7-Scenes or TUM RGB-D layout)\n"
      "  OUTDIR: gets map.pcd (one point per feature in the global stage, label = "
      "persistent cluster id),\n"
      "          map_features.csv (feature_id,x,y,z,cluster), keyframes/<stem>.csv "
      "(feature_id,cluster per\n"
      "          keyframe; -1 = skipped), timings.csv and, for RGB-D input, "
      "frontend.csv (per keyframe:\n"
      "          depth coverage, tracks lost per reason, corners refused for want of "
      "depth or on depth\n"
      "          edges). A run that puts no feature in the global stage exits with "
      "status 3 and the reason\n"
      "  options:\n"
      "    -state FILE          : resume from FILE if it exists, checkpoint to it "
      "after every keyframe\n"
      "    -schedule S          : ordered (default: every keyframe's graph clustered "
      "in order, reproducible)\n"
      "                           or latest (live: MCL on the newest graph, skipping "
      "states under load)\n"
      "    -global G            : auto (default: incremental with -schedule latest, "
      "full with ordered),\n"
      "                           full (MCL on the whole graph every run) or "
      "incremental (only the\n"
      "                           region the new keyframes changed, the whole graph "
      "every -refresh N)\n"
      "    -refresh N           : keyframes between from-scratch runs of the "
      "incremental update (default 20)\n"
      "    -min_obs N           : keyframes a feature must be seen in for the global "
      "stage (default 2)\n"
      "    -I F                 : MCL inflation (default 2)\n"
      "    -te N                : MCL expansion threads (default 1; the result does "
      "not depend on it)\n"
      "%s"
      "    -method masks        : (this program) the keyframe stage from per-frame "
      "instance masks of a 2D\n"
      "                           segmenter: a 16-bit PNG beside each frame (7-Scenes "
      "frame-XXXXXX.mask.png,\n"
      "                           TUM rgb/T.mask.png, keyframe PCDs <stem>.mask.png; 0 "
      "= no instance, ids\n"
      "                           arbitrary per frame); each feature takes its pixel's "
      "instance, instance 0\n"
      "                           leaves it unclustered (-1 in keyframes/<stem>.csv); "
      "a keyframe whose mask\n"
      "                           is missing, unreadable, not 16-bit or of another "
      "size is skipped (all its\n"
      "                           features unclustered) with a warning naming the "
      "file; none usable: exit 3\n"
      "    -mask_border R       : masks: a feature takes its pixel's instance only "
      "when the (2R+1)^2 window\n"
      "                           around it agrees, else it is unclustered (default 0: "
      "the pixel alone;\n"
      "                           2 helps split or shifted masks, harms where "
      "neighbours get merged)\n"
      "    -mask_agreement F    : masks: share of that window that must have the "
      "instance (default 1)\n"
      "    -max_features N      : features per keyframe of an RGB-D sequence (default "
      "300)\n"
      "    -keyframe_motion T,R : new RGB-D keyframe after T metres or R degrees "
      "(default 0.05,5)\n"
      "    -intrinsics fx,fy,cx,cy [-size WxH] : keyframe PCDs that are single views "
      "without their NaN\n"
      "                           points are re-projected into the organized grid of "
      "these intrinsics\n"
      "                           (default 640x480); organized PCDs get features "
      "detected on their image\n"
      "    -write_keyframes DIR : also write the RGB-D keyframes as PCD + PNG "
      "(re-readable as INPUT)\n"
      "    -odometry auto|on|off : RGB-D input: estimate the camera poses "
      "(RgbdOdometry);\n"
      "                           auto (default): where the sequence has none; on: "
      "always,\n"
      "                           with the ATE against the sequence's poses; off: "
      "never\n"
      "                           (a sequence without poses is then an error)\n"
      "    -degrade SPEC        : RGB-D input: degrade each depth image as real "
      "sensors do, for testing;\n"
      "                           SPEC is STEP[+STEP...] of grid:N (every Nth row and "
      "column without\n"
      "                           depth), dropout:P, blobs:P (holes on P of the "
      "depth-edge pixels),\n"
      "                           noise:C (sigma C z^2, m), quantise:Q (m), "
      "shift:DX,DY (pixels)\n"
      "    -export_abc FILE     : write the final co-occurrence graph in mcl's --abc "
      "format\n"
      "    -stop_after N        : stop after N keyframes of this run (with -state: "
      "resume later)\n"
      "    -render              : also write OUTDIR/render/: map.png (VTK, under a "
      "private Xvfb without\n"
      "                           DISPLAY), timings.png, and per keyframe with an "
      "image overlay-<stem>.png\n"
      "                           and stages-<stem>.png (medoid-shift modes beside "
      "merged clusters)\n"
      "    -render_every N      : overlays for every Nth keyframe only (default 1)\n"
      "    -video FILE.avi      : also write the keyframe overlays as a video (MJPG, "
      "5 frames/s)\n",
      plc_apps::keyframeOptionsHelp());
}

/** Yields keyframes from a folder of PCDs or from an RGB-D sequence. */
class KeyframeSource {
public:
  virtual ~KeyframeSource() = default;
  /** Next keyframe; false at the end; \a error set on failure. \a skip: the
   * caller will not use it (resuming), so skip what can be skipped. */
  virtual bool
  next (plc::Keyframe<PointT>& kf,
        std::string& stem,
        bool skip,
        std::string& error) = 0;
  virtual std::string
  describe () const = 0;
  virtual bool
  hasIds () const
  {
    return true;
  }
  /** Where the instance mask of the last keyframe would be (-method masks). */
  virtual std::string
  maskFile () const = 0;
};

/** What a keyframe source must produce for the keyframe stage. */
struct SourceNeeds {
  /** The organized RGB-D frame as the keyframe cloud (dense, lccp). */
  bool organized = false;
  /** -method, for messages. */
  std::string method;
};

class PcdFolderSource : public KeyframeSource {
public:
  PcdFolderSource (const fs::path& dir,
                   const SourceNeeds& needs,
                   const plc::PinholeIntrinsics& reproject_K,
                   int reproject_width,
                   int reproject_height,
                   const plc::FeatureDetectionParameters& detection)
  : dir_ (dir)
  , needs_ (needs)
  , reproject_K_ (reproject_K)
  , reproject_width_ (reproject_width)
  , reproject_height_ (reproject_height)
  , detection_ (detection)
  {
    for (const auto& e : fs::directory_iterator (dir))
      if (e.is_regular_file() && e.path().extension() == ".pcd")
        files_.push_back (e.path());
    std::sort (files_.begin(), files_.end());
  }
  bool
  empty () const
  {
    return files_.empty();
  }
  std::string
  describe () const override
  {
    return std::to_string (files_.size()) + " keyframe PCDs";
  }
  bool
  hasIds () const override
  {
    return has_ids_;
  }
  std::string
  maskFile () const override
  {
    return mask_file_;
  }

  bool
  next (plc::Keyframe<PointT>& kf,
        std::string& stem,
        bool skip,
        std::string& error) override
  {
    if (next_ >= files_.size())
      return false;
    const fs::path file = files_[next_++];
    stem = file.stem().string();
    mask_file_ = (dir_ / (stem + ".mask.png")).string();
    kf = plc::Keyframe<PointT>();
    if (skip)
      return true;
    pcl::PointCloud<PointT>::Ptr cloud (new pcl::PointCloud<PointT>);
    plc::KeyframeFileInfo info;
    if (!plc::loadKeyframePCD (file.string(), *cloud, info, error))
      return false;
    for (const auto& w : info.warnings)
      print_warn ("%s\n", w.c_str());
    if (reproject_K_.valid() && !plc::isOrganizedKeyframeCloud (*cloud)) {
      // One view stored without its NaN points: back into its camera's grid.
      std::string why;
      if (plc::reprojectToOrganized (
              *cloud, reproject_K_, reproject_width_, reproject_height_, *cloud, &why) <
          0) {
        error = file.string() + ": " + why;
        return false;
      }
    }
    if (needs_.organized && !plc::isOrganizedKeyframeCloud (*cloud)) {
      error = file.string() + ": not organized (" + std::to_string (cloud->width) +
              " x " + std::to_string (cloud->height) + " points): -method " +
              needs_.method +
              " needs the organized RGB-D frame of each keyframe; give the RGB-D "
              "sequence folder instead, or "
              "use -method paper or sparse";
      return false;
    }
    if (plc::isOrganizedKeyframeCloud (*cloud)) {
      plc_apps::correctOrganizedViewpoint (*cloud, file);
      // A whole RGB-D frame: features detected on its image; its labels (if
      // any) are not feature ids, so ids come from association with the map.
      kf.indices.reset (
          new pcl::Indices (plc::detectOrganizedFeatures (*cloud, detection_)));
      if (kf.indices->empty())
        print_warn ("%s: no feature detected on the %ux%u frame (no corner where there "
                    "is depth)\n",
                    file.c_str(),
                    cloud->width,
                    cloud->height);
      if (has_ids_)
        print_info ("%s: organized frame: features detected on its image, ids from 3D "
                    "association with the map\n",
                    file.c_str());
      has_ids_ = false;
    }
    else if (!info.has_label) {
      if (has_ids_)
        print_warn (
            "%s: no label field: feature ids come from 3D association with the map\n",
            file.c_str());
      has_ids_ = false;
    }
    kf.cloud = cloud;
    return attachImage (kf, stem, file, error);
  }

private:
  /** <stem>.png with <stem>.intrinsics.txt or intrinsics.txt: the keyframe's
   * image, which its patches are read from (else its points' colours). */
  bool
  attachImage (plc::Keyframe<PointT>& kf,
               const std::string& stem,
               const fs::path& file,
               std::string& error) const
  {
    const fs::path png = dir_ / (stem + ".png");
    if (!fs::exists (png))
      return true;
    plc::PinholeIntrinsics K;
    std::string why;
    const fs::path own = dir_ / (stem + ".intrinsics.txt"),
                   shared = dir_ / "intrinsics.txt";
    const bool have_k =
        (fs::exists (own) && plc::readIntrinsicsFile (own.string(), K, &why)) ||
        (fs::exists (shared) && plc::readIntrinsicsFile (shared.string(), K, &why));
    cv::Mat image = cv::imread (png.string(), cv::IMREAD_COLOR);
    if (image.empty())
      print_warn ("%s: unreadable image; using point colours\n", png.c_str());
    else if (!have_k)
      print_warn ("%s: no %s.intrinsics.txt or intrinsics.txt%s; using point colours\n",
                  png.c_str(),
                  stem.c_str(),
                  why.empty() ? "" : (" (" + why + ")").c_str());
    else {
      std::string problem;
      if (!plc::checkKeyframeImage (*kf.cloud, image, K, &problem)) {
        error = png.string() + " for " + file.string() + ": " + problem;
        return false;
      }
      kf.image = image;
      kf.intrinsics = K;
    }
    return true;
  }

  fs::path dir_;
  SourceNeeds needs_;
  plc::PinholeIntrinsics reproject_K_;
  int reproject_width_ = 640, reproject_height_ = 480;
  plc::FeatureDetectionParameters detection_;
  std::vector<fs::path> files_;
  std::size_t next_ = 0;
  bool has_ids_ = true;
  std::string mask_file_;
};

/** The front end's RGB-D -> keyframe source (frontend component) as the
 * app's keyframe source. */
class RgbdSource : public KeyframeSource {
public:
  RgbdSource (std::unique_ptr<plc::RgbdSequence> seq,
              const plc::FeatureTrackerParameters& params,
              const std::string& write_dir,
              const SourceNeeds& needs,
              const plc::DepthDegradation& degradation,
              plc::RgbdKeyframeSource::OdometryMode odometry)
  : source_ (std::move (seq), params, write_dir, needs.organized, degradation)
  {
    source_.setOdometry (odometry);
  }
  std::string
  describe () const override
  {
    return source_.describe();
  }
  std::string
  maskFile () const override
  {
    return source_.keyframeMaskFile();
  }
  bool
  next (plc::Keyframe<PointT>& kf,
        std::string& stem,
        bool /*skip: tracking must run anyway*/,
        std::string& error) override
  {
    return source_.next (kf, stem, &error);
  }
  /** Its counters: frames read and refused, timings of the last keyframe. */
  const plc::RgbdKeyframeSource&
  frontEnd () const
  {
    return source_;
  }

private:
  plc::RgbdKeyframeSource source_;
};

/** True when the first keyframe PCD of \a dir is an organized cloud (what
 * -method auto needs to know before the keyframe stage is set up). */
bool
firstPcdIsOrganized (const fs::path& dir)
{
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator (dir))
    if (e.is_regular_file() && e.path().extension() == ".pcd")
      files.push_back (e.path());
  if (files.empty())
    return false;
  std::sort (files.begin(), files.end());
  pcl::PointCloud<PointT> cloud;
  plc::KeyframeFileInfo info;
  std::string error;
  // An unreadable file is reported when the source reads it.
  return plc::loadKeyframePCD (files.front().string(), cloud, info, error) &&
         plc::isOrganizedKeyframeCloud (cloud);
}
/** The command line but for the keyframe stage's options (keyframe_options.h)
 * and the input's (parsed where the input is opened). */
struct RunOptions {
  fs::path input;
  std::string out_text, state, schedule = "ordered", write_dir, abc_path, motion;
  int min_obs = 2, stop_after = -1, threads = 1;
  double inflation = 2.0;
  std::string global_update = "auto";
  int refresh = 20;
  bool render = false;
  int render_every = 1;
  std::string video; ///< -video FILE.avi
};

bool
parseRunOptions (int argc, char** argv, RunOptions& o)
{
  o.input = argv[1];
  parse_argument (argc, argv, "-o", o.out_text);
  parse_argument (argc, argv, "-state", o.state);
  parse_argument (argc, argv, "-schedule", o.schedule);
  parse_argument (argc, argv, "-write_keyframes", o.write_dir);
  parse_argument (argc, argv, "-export_abc", o.abc_path);
  parse_argument (argc, argv, "-keyframe_motion", o.motion);
  if (o.out_text.empty()) {
    print_error ("Need -o OUTDIR.\n");
    return false;
  }
  if (o.schedule != "ordered" && o.schedule != "latest") {
    print_error ("-schedule must be ordered or latest, not %s\n", o.schedule.c_str());
    return false;
  }
  parse_argument (argc, argv, "-min_obs", o.min_obs);
  parse_argument (argc, argv, "-stop_after", o.stop_after);
  parse_argument (argc, argv, "-I", o.inflation);
  parse_argument (argc, argv, "-te", o.threads);
  parse_argument (argc, argv, "-global", o.global_update);
  parse_argument (argc, argv, "-refresh", o.refresh);
  if (o.global_update != "auto" && o.global_update != "full" &&
      o.global_update != "incremental") {
    print_error ("-global must be auto, full or incremental, not %s\n",
                 o.global_update.c_str());
    return false;
  }
  if (o.refresh < 0) {
    print_error ("-refresh must be >= 0, not %d\n", o.refresh);
    return false;
  }
  if (o.threads < 1 || o.threads > 64) {
    print_error ("-te must be in [1, 64].\n");
    return false;
  }
  if (o.min_obs < 0 || !(o.inflation > 1.0) || o.inflation > 100.0) {
    print_error ("Invalid -min_obs (>= 0) or -I (in (1, 100]).\n");
    return false;
  }
  return true;
}

/** Counters of a run, for the progress lines, the summary and the reason an
 * empty map gives. */
struct RunStats {
  std::size_t index = 0, added = 0, features_in_keyframes = 0;
  double keyframe_ms = 0.0, organized_ms = 0.0;
  std::string last_shortfall;
  bool stopped_early = false; // -stop_after: an empty map may still fill on resume
  // -method masks: keyframes with a usable mask, skipped ones (the last reason),
  // and the features left unclustered (instance 0, off the mask, border rule).
  std::size_t masks_used = 0, masks_skipped = 0, mask_features = 0, mask_unassigned = 0,
              mask_border = 0;
  std::string last_mask_problem;
};

/** Everything a run holds: the pipeline, its input and its output. */
struct Run {
  RunOptions o;
  plc::LiveClustering<PointT> live;
  std::shared_ptr<plc::MaskKeyframeSegmenter<PointT>> masks; ///< -method masks
  SourceNeeds needs;
  plc_apps::ReprojectionOptions reprojection;
  std::unique_ptr<KeyframeSource> source;
  const plc::RgbdKeyframeSource* rgbd_source = nullptr; ///< RGB-D input
  fs::path out;
  std::size_t resume = 0; ///< keyframes the -state file already has
  plc::RunOutputWriter output;
  RunStats stats;
  plc::MapSurroundings surroundings; ///< -render: the keyframes' points
  plc::OverlayVideo video;           ///< -video
};

/** The keyframe stage: -method and its options, for the input's kind of
 * keyframes. */
bool
configureKeyframeStage (int argc, char** argv, Run& run)
{
  const fs::path& input = run.o.input;
  if (!fs::is_directory (input)) {
    print_error ("%s: not a folder\n", input.c_str());
    return false;
  }
  // -method auto: dense on organized keyframes (an RGB-D sequence, a folder of
  // organized PCDs), sparse on sparse keyframe PCDs.
  bool has_pcds = false;
  for (const auto& e : fs::directory_iterator (input))
    has_pcds = has_pcds || (e.is_regular_file() && e.path().extension() == ".pcd");
  // -intrinsics: keyframe PCDs that are single views without their NaN
  // points are re-projected into the organized grid of these intrinsics.
  if (!plc_apps::parseReprojectionOptions (argc, argv, run.reprojection))
    return false;
  const bool organized_keyframes =
      !has_pcds || run.reprojection.K.valid() || firstPcdIsOrganized (input);
  plc_apps::KeyframeMethod method = plc_apps::KeyframeMethod::Auto;
  if (!plc_apps::applyKeyframeOptions (argc,
                                       argv,
                                       run.live.keyframeClustering(),
                                       &method,
                                       organized_keyframes,
                                       true))
    return false;
  // -method masks: the keyframe's clusters from its frame's instance mask.
  if (method == plc_apps::KeyframeMethod::Masks) {
    run.masks = std::make_shared<plc::MaskKeyframeSegmenter<PointT>>();
    int border = run.masks->getBorderRadius();
    float agreement = run.masks->getMinAgreement();
    parse_argument (argc, argv, "-mask_border", border);
    parse_argument (argc, argv, "-mask_agreement", agreement);
    if (border < 0 || border > 50 || !(agreement > 0.0f) || agreement > 1.0f) {
      print_error ("Invalid mask parameters: 0 <= -mask_border <= 50, 0 < "
                   "-mask_agreement <= 1.\n");
      return false;
    }
    run.masks->setBorderRadius (border);
    run.masks->setMinAgreement (agreement);
    run.live.setKeyframeSegmenter (run.masks);
  }
  if (method == plc_apps::KeyframeMethod::Lccp) {
    auto lccp = std::make_shared<plc::LccpKeyframeSegmenter<PointT>>();
    if (!plc_apps::applyLccpOptions (argc, argv, *lccp))
      return false;
    run.live.setKeyframeSegmenter (lccp);
  }
  run.needs.organized = plc_apps::needsOrganizedCloud (method);
  run.needs.method = plc_apps::keyframeMethodName (method);
  return true;
}

/** The global stage: co-occurrence over -min_obs keyframes, MCL, its schedule. */
void
configureGlobalStage (Run& run)
{
  const RunOptions& o = run.o;
  auto& live = run.live;
  live.setMinObservations (static_cast<unsigned int> (o.min_obs));
  plc::MarkovClusteringParameters mcl;
  mcl.inflation = o.inflation;
  mcl.num_threads = o.threads;
  live.setMarkovParameters (mcl);
  live.setSchedule (o.schedule == "latest"
                        ? plc::LiveClustering<PointT>::Schedule::Latest
                        : plc::LiveClustering<PointT>::Schedule::EveryKeyframe);
  using GlobalUpdate = typename plc::LiveClustering<PointT>::GlobalUpdate;
  live.setGlobalUpdate (o.global_update == "full"          ? GlobalUpdate::Full
                        : o.global_update == "incremental" ? GlobalUpdate::Incremental
                                                           : GlobalUpdate::Automatic);
  live.setFullRefreshInterval (static_cast<std::size_t> (o.refresh));
}

/** The front end over a posed RGB-D sequence: -max_features,
 * -keyframe_motion, -write_keyframes, -degrade. */
std::unique_ptr<RgbdSource>
openRgbdSource (int argc, char** argv, const Run& run)
{
  const RunOptions& o = run.o;
  std::string error;
  auto seq = plc::RgbdSequence::open (o.input.string(), &error);
  if (!seq) {
    print_error ("%s: neither keyframe PCDs nor an RGB-D sequence (%s)\n",
                 o.input.c_str(),
                 error.c_str());
    return nullptr;
  }
  plc::FeatureTrackerParameters params;
  parse_argument (argc, argv, "-max_features", params.max_features);
  if (!o.motion.empty()) {
    double t = 0.0, r = 0.0;
    char comma = 0;
    std::stringstream ss (o.motion);
    if (!(ss >> t >> comma >> r) || comma != ',' || !(t >= 0.0) || !(r >= 0.0)) {
      print_error ("-keyframe_motion needs T,R (metres, degrees), not %s\n",
                   o.motion.c_str());
      return nullptr;
    }
    params.keyframe_translation = t;
    params.keyframe_rotation_deg = r;
  }
  if (!o.write_dir.empty())
    fs::create_directories (o.write_dir);
  plc::DepthDegradation degradation;
  std::string degrade;
  parse_argument (argc, argv, "-degrade", degrade);
  if (!degrade.empty() && !plc::parseDepthDegradation (degrade, degradation, &error)) {
    print_error ("-degrade: %s\n", error.c_str());
    return nullptr;
  }
  if (!degradation.empty())
    print_info ("Depth degraded as %s (a sensor-realism test)\n",
                degradation.describe().c_str());
  std::string odometry = "auto";
  parse_argument (argc, argv, "-odometry", odometry);
  using Mode = plc::RgbdKeyframeSource::OdometryMode;
  Mode mode = Mode::Auto;
  if (odometry == "on")
    mode = Mode::On;
  else if (odometry == "off")
    mode = Mode::Off;
  else if (odometry != "auto") {
    print_error ("-odometry needs auto, on or off, not %s\n", odometry.c_str());
    return nullptr;
  }
  if (!seq->hasPoses() && mode == Mode::Off) {
    print_error ("%s: the sequence has no poses (no frame-*.pose.txt / "
                 "groundtruth.txt) and -odometry is off\n",
                 o.input.c_str());
    return nullptr;
  }
  if (mode == Mode::On || !seq->hasPoses())
    print_info ("Camera poses: RGB-D odometry (%s)\n",
                seq->hasPoses() ? "-odometry on; the sequence's poses kept for the ATE"
                                : "the sequence has none");
  return std::make_unique<RgbdSource> (
      std::move (seq), params, o.write_dir, run.needs, degradation, mode);
}

/** The input: a folder of keyframe PCDs, else an RGB-D sequence. */
bool
openSource (int argc, char** argv, Run& run)
{
  plc::FeatureDetectionParameters detection; // organized PCD frames
  parse_argument (argc, argv, "-max_features", detection.max_features);
  detection.border = run.live.keyframeClustering().getPatchSize() / 2;
  const auto& rp = run.reprojection;
  auto pcds = std::make_unique<PcdFolderSource> (
      run.o.input, run.needs, rp.K, rp.width, rp.height, detection);
  if (!pcds->empty()) {
    if (find_argument (argc, argv, "-degrade") >= 0) {
      print_error (
          "-degrade applies to RGB-D sequences; %s is a folder of keyframe PCDs\n",
          run.o.input.c_str());
      return false;
    }
    run.source = std::move (pcds);
    return true;
  }
  auto rgbd = openRgbdSource (argc, argv, run);
  if (!rgbd)
    return false;
  run.rgbd_source = &rgbd->frontEnd();
  run.source = std::move (rgbd);
  return true;
}

/** OUTDIR (and OUTDIR/render), then the -state file if there is one. */
bool
prepareOutput (Run& run)
{
  run.out = run.o.out_text;
  std::error_code ec;
  fs::create_directories (run.out / "keyframes", ec);
  if (run.o.render && !ec)
    fs::create_directories (run.out / "render", ec);
  if (ec) {
    print_error ("%s: cannot create the output folder (%s)\n",
                 run.out.c_str(),
                 ec.message().c_str());
    return false;
  }
  const std::string& state = run.o.state;
  if (!state.empty() && fs::exists (state)) {
    std::string error;
    if (!run.live.loadState (state, &error)) {
      print_error ("%s\n", error.c_str());
      return false;
    }
    run.resume = run.live.keyframesAdded();
    print_info ("Resuming from ");
    print_value ("%s", state.c_str());
    print_info (": %zu keyframes already done\n", run.resume);
  }
  std::string why;
  if (!run.output.open (run.out.string(), run.resume > 0, run.rgbd_source, &why)) {
    print_error ("%s\n", why.c_str());
    return false;
  }
  plc_apps::writeGlobalRows (run.live, run.output);
  return true;
}

/** -method masks: gives the segmenter the instance mask of \a kf's frame (an
 * all-zero one when it has none usable). \a skipped: it had none. False after
 * printing why when the keyframe has no pixel for its features. */
bool
setKeyframeMask (Run& run,
                 const plc::Keyframe<PointT>& kf,
                 const std::string& stem,
                 bool& skipped)
{
  // The mask must have the frame's size: the organized grid, else the image.
  int width = -1, height = -1;
  if (plc::isOrganizedKeyframeCloud (*kf.cloud)) {
    width = static_cast<int> (kf.cloud->width);
    height = static_cast<int> (kf.cloud->height);
  }
  else if (!kf.image.empty()) {
    width = kf.image.cols;
    height = kf.image.rows;
  }
  else if (!kf.intrinsics.valid()) {
    print_error ("keyframe %s: -method masks needs each feature's pixel: an organized "
                 "keyframe, or a sparse one "
                 "with its image and intrinsics (<stem>.png + <stem>.intrinsics.txt)\n",
                 stem.c_str());
    return false;
  }
  cv::Mat mask;
  std::string problem;
  const std::string file = run.source->maskFile();
  skipped = false;
  if (!plc::readInstanceMask (file, width, height, mask, &problem)) {
    // A frame without a usable mask adds nothing: all its features unclustered.
    print_warn (
        "[keyframe %zu] %s: %s; keyframe skipped (its features left unclustered)\n",
        run.stats.index,
        stem.c_str(),
        problem.c_str());
    run.stats.last_mask_problem = problem;
    ++run.stats.masks_skipped;
    skipped = true;
    mask = cv::Mat::zeros (std::max (height, 1), std::max (width, 1), CV_16UC1);
  }
  else
    ++run.stats.masks_used;
  run.masks->setMask (mask, file);
  return true;
}

/** RGB-D input: the keyframe's row of frontend.csv, and a warning when it has
 * few features (the paper's keyframes have ~300). */
void
recordFrontEnd (Run& run, const plc::KeyframeReport& report)
{
  constexpr std::size_t kFewFeatures = 100;
  const plc::RgbdKeyframeSource& rgbd = *run.rgbd_source;
  run.stats.organized_ms += rgbd.organizedMs();
  const plc::FrameStatistics& fs_ = rgbd.keyframeStatistics();
  const std::size_t n = report.features.size();
  run.output.addFrontend (
      plc_apps::frontendRow (run.stats.index, rgbd.keyframeFrameName(), n, fs_));
  if (n < kFewFeatures) {
    const std::string why = fs_.shortfallReason();
    print_warn ("[keyframe %zu] %s: only %zu features%s%s\n",
                run.stats.index,
                rgbd.keyframeFrameName().c_str(),
                n,
                why.empty() ? "" : ": ",
                why.c_str());
    run.stats.last_shortfall = rgbd.keyframeFrameName() + ": " + std::to_string (n) +
                               " features" + (why.empty() ? "" : ": " + why);
  }
}

/** -render: Figure 1 for one keyframe, its features in their clusters, and the
 * medoid-shift modes beside the merged clusters. */
bool
renderKeyframe (Run& run,
                const plc::Keyframe<PointT>& kf,
                const std::string& stem,
                const plc::KeyframeReport& report)
{
  pcl::PointCloud<PointT> features;
  pcl::copyPointCloud (*kf.cloud, report.features, features);
  features.sensor_origin_ = kf.cloud->sensor_origin_;
  features.sensor_orientation_ = kf.cloud->sensor_orientation_;
  const auto pixels = plc::projectFeatures (features, kf.intrinsics);
  std::vector<std::uint32_t> merged (report.labels.size(), plc::kUnlabelled);
  for (std::size_t k = 0; k < report.labels.size(); ++k)
    if (report.labels[k] >= 0)
      merged[k] = static_cast<std::uint32_t> (report.labels[k]);
  std::unordered_map<pcl::index_t, std::uint32_t> mode_of;
  // Without medoid-shift (lccp), the left panel shows the segments too.
  const auto& modes = run.live.getKeyframeSegmenter()
                          ? report.clusters
                          : run.live.keyframeClustering().getMedoidShiftClusters();
  for (std::size_t c = 0; c < modes.size(); ++c)
    for (const auto i : modes[c].indices)
      mode_of[i] = static_cast<std::uint32_t> (c);
  std::vector<std::uint32_t> mode_labels (report.features.size(), plc::kUnlabelled);
  for (std::size_t k = 0; k < report.features.size(); ++k) {
    const auto it = mode_of.find (report.features[k]);
    if (it != mode_of.end())
      mode_labels[k] = it->second;
  }
  const cv::Mat drawn = plc::drawClusteredFeatures (kf.image, pixels, merged);
  std::string why;
  if (!run.o.video.empty() && !run.video.addFrame (drawn, &why)) {
    print_error ("%s\n", why.c_str());
    return false;
  }
  if (!run.o.render)
    return true;
  const std::string overlay =
      (run.out / "render" / ("overlay-" + stem + ".png")).string();
  const std::string stages =
      (run.out / "render" / ("stages-" + stem + ".png")).string();
  if (!cv::imwrite (overlay, drawn) ||
      !cv::imwrite (
          stages, plc::drawClusteringStages (kf.image, pixels, mode_labels, merged))) {
    print_error ("%s: cannot write\n", overlay.c_str());
    return false;
  }
  return true;
}

/** A keyframe's rows: its camera, its features' clusters, its timing. */
bool
recordKeyframe (Run& run,
                const plc::Keyframe<PointT>& kf,
                const std::string& stem,
                const plc::KeyframeReport& report)
{
  plc::TrajectoryRow pose;
  pose.keyframe = run.stats.index;
  if (run.rgbd_source)
    pose.frame = run.rgbd_source->keyframeFrameName();
  else
    pose.frame = stem;
  pose.centre = kf.cloud->sensor_origin_.head<3>();
  pose.orientation = kf.cloud->sensor_orientation_;
  run.output.addTrajectory (pose);
  const std::string csv = (run.out / "keyframes" / (stem + ".csv")).string();
  std::string why;
  if (!plc::writeKeyframeLabels (csv, {report.ids, report.labels}, &why)) {
    print_error ("%s\n", why.c_str());
    return false;
  }
  run.output.addKeyframe (run.stats.index,
                          report.features.size(),
                          report.clusters.size(),
                          report.timings.total_ms);
  return true;
}

/** One keyframe through the pipeline, its files and its progress line. */
bool
processKeyframe (Run& run, const plc::Keyframe<PointT>& kf, const std::string& stem)
{
  RunStats& st = run.stats;
  if (!run.source->hasIds())
    run.live.setIdSource (plc::LiveClustering<PointT>::IdSource::Association);
  bool mask_skipped = false;
  if (run.masks && !setKeyframeMask (run, kf, stem, mask_skipped))
    return false;
  plc::KeyframeReport report;
  if (!run.live.addKeyframe (kf, &report)) {
    print_error ("keyframe %s: refused\n", stem.c_str());
    return false;
  }
  st.keyframe_ms += report.timings.total_ms;
  if (run.masks && !mask_skipped) {
    st.mask_features += report.features.size();
    st.mask_unassigned += run.masks->getUnassignedCount();
    st.mask_border += run.masks->getBorderSkippedCount();
  }
  if (run.rgbd_source)
    recordFrontEnd (run, report);
  st.features_in_keyframes += report.features.size();
  if (!recordKeyframe (run, kf, stem, report))
    return false;
  if ((run.o.render || !run.o.video.empty()) && !kf.image.empty() &&
      kf.intrinsics.valid() &&
      st.index % static_cast<std::size_t> (run.o.render_every) == 0 &&
      !renderKeyframe (run, kf, stem, report))
    return false;
  if (run.o.render)
    run.surroundings.add (*kf.cloud);
  const auto latest = run.live.clusterLabels();
  print_info ("[keyframe %zu] %s: ", st.index, stem.c_str());
  print_value ("%zu", report.features.size());
  print_info (" features, ");
  print_value ("%zu", report.clusters.size());
  print_info (
      " clusters, %.1f ms | global (%zu keyframes): %zu features, %zu clusters\n",
      report.timings.total_ms,
      latest->keyframes,
      latest->features,
      latest->clusters);
  return true;
}

/** Every keyframe of the input (those the -state file has: skipped), a
 * checkpoint after each. False after printing why. */
bool
processKeyframes (Run& run)
{
  RunStats& st = run.stats;
  for (;;) {
    plc::Keyframe<PointT> kf;
    std::string stem, error;
    const bool skip = st.index < run.resume;
    if (!run.source->next (kf, stem, skip, error)) {
      if (!error.empty()) {
        print_error ("%s\n", error.c_str());
        return false;
      }
      break;
    }
    if (skip) {
      ++st.index;
      continue;
    }
    if (!processKeyframe (run, kf, stem))
      return false;
    ++st.index;
    ++st.added;
    if (!run.o.state.empty()) {
      std::string why;
      if (!run.live.saveState (run.o.state, &why)) {
        print_error ("%s\n", why.c_str());
        return false;
      }
    }
    if (run.o.stop_after >= 0 &&
        st.added >= static_cast<std::size_t> (run.o.stop_after)) {
      print_info ("Stopping after %zu keyframes (-stop_after)\n", st.added);
      st.stopped_early = true;
      break;
    }
  }
  if (st.index < run.resume) {
    print_error ("%s: the state has %zu keyframes but the input only %zu\n",
                 run.o.state.c_str(),
                 run.resume,
                 st.index);
    return false;
  }
  return true;
}

/** The global stage's map: one point per feature with its persistent cluster
 * id (map.pcd), the same with feature ids (map_features.csv), and -export_abc. */
bool
writeMap (Run& run,
          const plc::SequenceClusteringResult& result,
          const std::unordered_map<std::uint64_t, plc::MapFeature>& map,
          pcl::PointCloud<PointT>& cloud)
{
  if (!plc_apps::writeMapFiles (run.out, result, map, cloud))
    return false;
  if (!run.o.abc_path.empty()) {
    std::ofstream abc (run.o.abc_path);
    if (!abc || !plc::writeAbc (run.live.graph(), abc)) {
      print_error ("%s: cannot write\n", run.o.abc_path.c_str());
      return false;
    }
  }
  return true;
}

/** -render: the map with the camera path, and the timing plot. */
bool
renderRun (Run& run, const pcl::PointCloud<PointT>& cloud)
{
  pcl::StopWatch sw;
  run.output.flush();
  std::vector<plc::KeyframePose> poses;
  std::string why;
  if (!plc::readTrajectory (run.out.string(), poses, &why))
    print_warn ("%s; rendering the map without the camera path\n", why.c_str());
  const std::string map_png = (run.out / "render" / "map.png").string();
  // The keyframes' points around the clusters, kept for pcl_live_cluster_render.
  plc::MapRenderOptions options;
  options.surroundings = run.surroundings.cloud();
  const std::string around = (run.out / "render" / "surroundings.pcd").string();
  if (!options.surroundings->empty() &&
      pcl::io::savePCDFileBinaryCompressed (around, *options.surroundings) != 0) {
    print_error ("%s: cannot write\n", around.c_str());
    return false;
  }
  if (!plc::renderMap (cloud, poses, options, map_png, &why) ||
      !plc::writeTimingPlot ((run.out / "timings.csv").string(),
                             (run.out / "render" / "timings.png").string(),
                             cv::Size (1400, 560),
                             &why)) {
    print_error ("render: %s\n", why.c_str());
    return false;
  }
  print_info ("Rendered ");
  print_value ("%s", (run.out / "render").c_str());
  print_info (" (map, timing plot%s) in %.0f ms\n",
              run.stats.added ? ", keyframe overlays" : "",
              sw.getTime());
  return true;
}

/** Why no feature reached the global stage. */
std::string
emptyMapReason (const Run& run, std::size_t features_seen)
{
  const RunStats& st = run.stats;
  const plc::RgbdKeyframeSource* rgbd = run.rgbd_source;
  if (st.index == 0 && rgbd && rgbd->framesRefused() == rgbd->framesRead())
    return "every frame was refused by the front end (last: " + rgbd->lastRefusal() +
           ")";
  if (st.index == 0)
    return "the input gave no keyframe";
  if (st.added > 0 && st.features_in_keyframes == 0) {
    std::string why = "no keyframe has a feature";
    if (rgbd &&
        rgbd->framesWithoutDepth() == rgbd->framesRead() - rgbd->framesRefused())
      why += ": no frame has valid depth (every depth pixel is 0 or outside the "
             "depth range)";
    else if (!st.last_shortfall.empty())
      why += " (" + st.last_shortfall + ")";
    return why;
  }
  return std::to_string (features_seen) + " features seen, none in at least " +
         std::to_string (run.o.min_obs) +
         " keyframes (-min_obs): " + std::to_string (st.index) + " keyframe(s) in all" +
         (st.last_shortfall.empty() ? "" : "; " + st.last_shortfall);
}

/** The run's last line(s): what it did and where it wrote it. */
void
printSummary (const Run& run,
              std::size_t features_seen,
              std::size_t in_global_stage,
              std::size_t clusters,
              double flush_ms,
              double total_ms)
{
  const RunStats& st = run.stats;
  print_info ("Done: ");
  print_value ("%zu", st.added);
  print_info (" keyframes this run (%.1f ms keyframe stage on average",
              st.added ? st.keyframe_ms / st.added : 0.0);
  if (run.needs.organized)
    print_info (", %s, + %.1f ms to build each organized frame",
                run.needs.method.c_str(),
                st.added ? st.organized_ms / st.added : 0.0);
  print_info ("), ");
  print_value ("%zu", features_seen);
  print_info (" features seen, ");
  print_value ("%zu", in_global_stage);
  print_info (" in the global stage, ");
  print_value ("%zu", clusters);
  print_info (" persistent clusters; waited %.1f ms for the last global run; total ",
              flush_ms);
  print_value ("%.1f", total_ms);
  print_info (" ms\nWrote ");
  print_value ("%s", (run.out / "map.pcd").c_str());
  print_info (
      ", %s, %s\n", (run.out / "keyframes").c_str(), (run.out / "timings.csv").c_str());
  plc_apps::printOdometry (run.rgbd_source);
  if (!run.masks)
    return;
  // Skipped keyframes are counted here, each was named in a warning.
  print_info ("Masks: ");
  print_value ("%zu", st.masks_used);
  print_info (" keyframes with a usable mask, ");
  print_value ("%zu", st.masks_skipped);
  print_info (" skipped (mask missing or bad%s%s); of the %zu features with a mask, "
              "%zu on no instance and %zu on "
              "a mask border (-mask_border %d) left unclustered\n",
              st.masks_skipped ? "; last: " : "",
              st.masks_skipped ? st.last_mask_problem.c_str() : "",
              st.mask_features,
              st.mask_unassigned,
              st.mask_border,
              run.masks->getBorderRadius());
}

/** After the last keyframe: the last global run, the map, the renders, the
 * summary. \return the exit status. */
int
finishRun (Run& run, const pcl::StopWatch& total)
{
  const RunStats& st = run.stats;
  // -stop_after with -state: the map may still fill when the run resumes.
  const bool will_resume = st.stopped_early && !run.o.state.empty();
  if (run.masks && st.masks_used == 0 && st.added > 0 && !will_resume) {
    run.live.flush();
    print_error ("%s: -method masks: no keyframe has a usable instance mask (%zu "
                 "keyframes skipped; last: %s)\n",
                 run.o.input.c_str(),
                 st.masks_skipped,
                 st.last_mask_problem.c_str());
    return 3;
  }
  pcl::StopWatch flush_watch;
  run.live.flush();
  const double flush_ms = flush_watch.getTime();
  const auto result = run.live.clusterLabels();
  const auto map = run.live.mapFeatures();
  pcl::PointCloud<PointT> cloud;
  if (!writeMap (run, *result, map, cloud))
    return -1;
  if (run.o.render && !renderRun (run, cloud))
    return -1;
  if (!run.o.video.empty()) {
    run.video.close();
    if (run.video.frames() == 0 && !will_resume) {
      print_error ("%s: -video: no keyframe has an image with intrinsics to draw on; "
                   "no video written\n",
                   run.o.video.c_str());
      return 3;
    }
    print_info ("Wrote ");
    print_value ("%s", run.o.video.c_str());
    print_info (" (%zu keyframe overlays)\n", run.video.frames());
  }
  std::set<std::uint32_t> labels;
  for (const auto& e : result->labels)
    labels.insert (e.second);
  if (cloud.empty() && !will_resume) {
    // An empty map is a failure, not a result: say why and exit non-zero.
    print_error ("%s: no feature reached the global stage, no persistent cluster: %s. "
                 "Wrote %s (empty)\n",
                 run.o.input.c_str(),
                 emptyMapReason (run, map.size()).c_str(),
                 (run.out / "map.pcd").c_str());
    return 3;
  }
  printSummary (
      run, map.size(), cloud.size(), labels.size(), flush_ms, total.getTime());
  return 0;
}
} // namespace

int
main (int argc, char** argv)
{
  print_info (
      "Live feature clustering over a sequence. For more information, use: %s -h\n",
      argv[0]);
  if (argc < 2 || find_switch (argc, argv, "-h")) {
    printHelp (argv[0]);
    return argc < 2 ? -1 : 0;
  }
  pcl_live_cluster_apps::keepFreedMemory(); // the graph after every keyframe
  Run run;
  if (!parseRunOptions (argc, argv, run.o) || !configureKeyframeStage (argc, argv, run))
    return -1;
  configureGlobalStage (run);
  if (!openSource (argc, argv, run))
    return -1;
  run.o.render = find_switch (argc, argv, "-render");
  std::string why;
  parse_argument (argc, argv, "-render_every", run.o.render_every);
  if (run.o.render_every < 1) {
    print_error ("-render_every must be >= 1.\n");
    return -1;
  }
  parse_argument (argc, argv, "-video", run.o.video);
  if (!run.o.video.empty() && !run.video.open (run.o.video, 5.0, &why)) {
    print_error ("%s\n", why.c_str());
    return -1;
  }
  // Secure a display before the run, so that a machine without one fails at
  // once with advice rather than after the whole sequence.
  plc::HeadlessDisplay display;
  if (run.o.render && !display.ensure (&why)) {
    print_error ("%s\n", why.c_str());
    return 2;
  }
  if (!prepareOutput (run))
    return -1;
  print_info ("Input: %s, %s; keyframe stage: %s\n",
              run.o.input.c_str(),
              run.source->describe().c_str(),
              run.needs.method.c_str());
  pcl::StopWatch total;
  if (!processKeyframes (run))
    return -1;
  return finishRun (run, total);
}
