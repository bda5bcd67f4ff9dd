/*
 * pcl_live_cluster_live: the live pipeline of Angeli & Davison, BMVC 2010, on
 * a camera: an OpenNI2 device through PCL's grabber interface, or a folder of
 * RGB-D frames replayed as a camera would give them. The same front end,
 * keyframe stage and background MCL as pcl_live_cluster_sequence, and the
 * same run output; frames the pipeline is too slow for are dropped (and
 * counted), never queued.
 *
 *   pcl_live_cluster_live -device openni2 -o OUTDIR [options]
 *   pcl_live_cluster_live DIR -o OUTDIR [-fps F] [options]
 */
#include <pcl/common/io.h>
#include <pcl/common/time.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>

#include "keep_freed_memory.h"
#include "keyframe_options.h"
#include "odometry_summary.h"
#include "run_rows.h"
#include <pcl_live_cluster/frontend/openni2_frame_stream.h>
#include <pcl_live_cluster/frontend/replay_frame_stream.h>
#include <pcl_live_cluster/frontend/rgbd_frame_stream.h>
#include <pcl_live_cluster/frontend/rgbd_keyframe_source.h>
#include <pcl_live_cluster/io/run_output.h>
#include <pcl_live_cluster/keyframe/extensions/lccp_keyframe_segmenter.h>
#include <pcl_live_cluster/sequence/live_clustering.h>
#include <pcl_live_cluster/visualization/headless_display.h>
#include <pcl_live_cluster/visualization/keyframe_overlay.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

using namespace pcl::console;
namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;
using PointT = pcl::PointXYZRGBL;

namespace {
/** Ctrl-C: the run stops at the next frame and still writes its map. A
 * second one a second later ends the program at once (one press can come
 * twice: timeout(1) signals the program and then its process group). */
std::atomic<bool> g_interrupted{false};
std::atomic<long long> g_interrupted_ns{0};

extern "C" void
onInterrupt (int)
{
  timespec ts{};
  clock_gettime (CLOCK_MONOTONIC, &ts); // async-signal-safe
  const long long now = ts.tv_sec * 1000000000LL + ts.tv_nsec;
  if (!g_interrupted.exchange (true)) {
    g_interrupted_ns = now;
    return;
  }
  if (now - g_interrupted_ns > 1000000000LL) {
    std::signal (SIGINT, SIG_DFL);
    std::raise (SIGINT);
  }
}

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s -device openni2 -o OUTDIR [options]\n"
               "       or: %s DIR -o OUTDIR [options]\n",
               name,
               name);
  print_info (
      "  -device openni2      : a connected OpenNI2 camera (Kinect, Xtion, ...) "
      "through "
      "PCL's OpenNI2Grabber;\n"
      "                         -device_id ID picks one (#N, a serial URI or an .oni "
      "file; default the first)\n"
      "  DIR                  : an RGB-D sequence folder (7-Scenes or TUM layout) "
      "replayed as a camera\n"
      "  OUTDIR: the run output of pcl_live_cluster_sequence (map.pcd, "
      "map_features.csv, keyframes/,\n"
      "          timings.csv, trajectory.csv, frontend.csv), and render/overlay-<stem>."
      "png (-png_every)\n"
      "  options:\n"
      "    -fps F               : DIR: replay at F frames/s (default: the folder's own "
      "rate, 7-Scenes 30);\n"
      "                           frames the pipeline is too slow for are dropped. 0: "
      "as fast as the\n"
      "                           pipeline goes, waiting for it (no frame dropped)\n"
      "    -max_frames N        : stop after N frames processed (default: the whole "
      "folder, or until\n"
      "                           q / Esc in the window or Ctrl-C: the map is still "
      "written)\n"
      "    -png_every N         : write the keyframe overlay every N keyframes "
      "(default 10 where no\n"
      "                           window opens, none beside a window unless given; 0: "
      "none)\n"
      "    -no_window           : no window even where a display exists\n"
      "    -schedule S          : latest (default: MCL on the newest graph, skipping "
      "states under load)\n"
      "                           or ordered (every keyframe's graph in order, "
      "reproducible)\n"
      "    -min_obs N           : keyframes a feature must be seen in for the global "
      "stage (default 2)\n"
      "    -I F                 : MCL inflation (default 2)\n"
      "    -max_features N      : features per keyframe (default 300)\n"
      "    -keyframe_motion T,R : new keyframe after T metres or R degrees (default "
      "0.05,5)\n"
      "%s"
      "    -odometry auto|on|off : camera poses by RGB-D odometry: for frames without "
      "one (auto,\n"
      "                           default), always (on), never (off: such frames are "
      "an error)\n"
      "    -delay_ms D          : (tests) wait D ms on every frame, a slow pipeline\n"
      "  The camera's frames have no pose: the front end estimates them with RGB-D\n"
      "  odometry (frames it refuses are skipped and counted, never given a made-up "
      "pose).\n",
      plc_apps::keyframeOptionsHelp());
}

/** The command line. */
struct LiveOptions {
  std::string device, device_id, input, out, schedule = "latest", motion,
                                             odometry = "auto";
  double fps = -1.0, inflation = 2.0;
  int max_frames = -1, png_every = -1, min_obs = 2, max_features = 300, delay_ms = 0;
  bool no_window = false;
};

bool
parseOptions (int argc, char** argv, LiveOptions& o)
{
  parse_argument (argc, argv, "-device", o.device);
  parse_argument (argc, argv, "-device_id", o.device_id);
  if (o.device.empty() && argv[1][0] != '-')
    o.input = argv[1];
  parse_argument (argc, argv, "-o", o.out);
  parse_argument (argc, argv, "-fps", o.fps);
  parse_argument (argc, argv, "-max_frames", o.max_frames);
  parse_argument (argc, argv, "-png_every", o.png_every);
  parse_argument (argc, argv, "-schedule", o.schedule);
  parse_argument (argc, argv, "-min_obs", o.min_obs);
  parse_argument (argc, argv, "-I", o.inflation);
  parse_argument (argc, argv, "-max_features", o.max_features);
  parse_argument (argc, argv, "-keyframe_motion", o.motion);
  parse_argument (argc, argv, "-delay_ms", o.delay_ms);
  parse_argument (argc, argv, "-odometry", o.odometry);
  o.no_window = find_switch (argc, argv, "-no_window");
  if (!o.device.empty() && o.device != "openni2") {
    print_error ("-device must be openni2, not %s\n", o.device.c_str());
    return false;
  }
  if (o.device.empty() == o.input.empty()) {
    print_error (
        "Need -device openni2 or an RGB-D sequence folder DIR (one of them).\n");
    return false;
  }
  if (o.out.empty()) {
    print_error ("Need -o OUTDIR.\n");
    return false;
  }
  if (o.odometry != "auto" && o.odometry != "on" && o.odometry != "off") {
    print_error ("-odometry needs auto, on or off, not %s\n", o.odometry.c_str());
    return false;
  }
  if (o.schedule != "ordered" && o.schedule != "latest") {
    print_error ("-schedule must be ordered or latest, not %s\n", o.schedule.c_str());
    return false;
  }
  if (o.min_obs < 0 || !(o.inflation > 1.0) || o.inflation > 100.0 ||
      o.max_features < 1 || o.delay_ms < 0 || !(o.fps >= 0.0 || o.fps == -1.0)) {
    print_error ("Invalid -min_obs (>= 0), -I (in (1, 100]), -max_features (>= 1), "
                 "-delay_ms (>= 0) or -fps (>= 0).\n");
    return false;
  }
  return true;
}

/** The stream as the run sees it: stops after -max_frames, and -delay_ms
 * (tests) makes the pipeline slow. Frames taken here are the ones processed. */
class RunStream : public plc::RgbdFrameStream {
public:
  RunStream (std::unique_ptr<plc::RgbdFrameStream> inner, int max_frames, int delay_ms)
  : inner_ (std::move (inner)), max_frames_ (max_frames), delay_ms_ (delay_ms)
  {}
  bool
  next (plc::RgbdFrame& frame, std::string* error) override
  {
    if (g_interrupted ||
        (max_frames_ >= 0 && processed_ >= static_cast<std::size_t> (max_frames_))) {
      inner_->stop();
      return false;
    }
    pcl::StopWatch wait;
    const bool got = inner_->next (frame, error);
    wait_ms_ += wait.getTime();
    if (!got)
      return false;
    ++processed_;
    if (delay_ms_ > 0)
      std::this_thread::sleep_for (std::chrono::milliseconds (delay_ms_));
    return true;
  }
  std::string
  describe () const override
  {
    return inner_->describe();
  }
  bool
  hasPoses () const override
  {
    return inner_->hasPoses();
  }
  std::string
  maskFile () const override
  {
    return inner_->maskFile();
  }
  std::size_t
  framesReceived () const override
  {
    return std::max (inner_->framesReceived(), processed_);
  }
  std::size_t
  framesDropped () const override
  {
    return inner_->framesDropped();
  }
  void
  stop () override
  {
    inner_->stop();
  }
  std::size_t
  processed () const
  {
    return processed_;
  }
  /** Time spent waiting for (or reading) frames, ms. */
  double
  waitMs () const
  {
    return wait_ms_;
  }

private:
  std::unique_ptr<plc::RgbdFrameStream> inner_;
  int max_frames_, delay_ms_;
  std::size_t processed_ = 0;
  double wait_ms_ = 0.0;
};

/** The device or the replay. nullptr after printing one line. */
std::unique_ptr<plc::RgbdFrameStream>
openStream (const LiveOptions& o)
{
  std::string error;
  if (!o.device.empty()) {
    auto camera = plc::OpenNI2FrameStream::open (o.device_id, &error);
    if (!camera)
      print_error ("%s\n", error.c_str());
    return camera;
  }
  auto seq = plc::RgbdSequence::open (o.input, &error);
  if (!seq) {
    print_error ("%s: not an RGB-D sequence (%s)\n", o.input.c_str(), error.c_str());
    return nullptr;
  }
  if (o.fps == 0.0)
    return std::make_unique<plc::RgbdSequenceStream> (std::move (seq));
  return std::make_unique<plc::ReplayFrameStream> (std::move (seq), o.fps);
}

/** Counters of a run, for the summary. */
struct LiveStats {
  std::size_t keyframes = 0, pngs = 0;
  double keyframe_ms = 0.0;
};

/** Everything a run holds. */
struct LiveRun {
  LiveOptions o;
  plc::LiveClustering<PointT> live;
  std::string method;
  bool organized = false;      ///< the keyframe stage needs the organized frame
  RunStream* stream = nullptr; ///< owned by source
  std::unique_ptr<plc::RgbdKeyframeSource> source;
  fs::path out;
  plc::RunOutputWriter output;
  bool window = false;
  LiveStats stats;
};

/** The keyframe stage (-method and its options; auto: dense, the frames
 * being organized RGB-D frames) and the global stage. */
bool
configurePipeline (int argc, char** argv, LiveRun& run)
{
  plc_apps::KeyframeMethod method = plc_apps::KeyframeMethod::Auto;
  if (!plc_apps::applyKeyframeOptions (
          argc, argv, run.live.keyframeClustering(), &method, true, false))
    return false;
  if (method == plc_apps::KeyframeMethod::Lccp) {
    auto lccp = std::make_shared<plc::LccpKeyframeSegmenter<PointT>>();
    if (!plc_apps::applyLccpOptions (argc, argv, *lccp))
      return false;
    run.live.setKeyframeSegmenter (lccp);
  }
  run.method = plc_apps::keyframeMethodName (method);
  run.organized = plc_apps::needsOrganizedCloud (method);
  run.live.setMinObservations (static_cast<unsigned int> (run.o.min_obs));
  plc::MarkovClusteringParameters mcl;
  mcl.inflation = run.o.inflation;
  run.live.setMarkovParameters (mcl);
  run.live.setSchedule (run.o.schedule == "latest"
                            ? plc::LiveClustering<PointT>::Schedule::Latest
                            : plc::LiveClustering<PointT>::Schedule::EveryKeyframe);
  return true;
}

/** The front end over the stream: -max_features, -keyframe_motion. */
bool
openSource (LiveRun& run, std::unique_ptr<plc::RgbdFrameStream> stream)
{
  plc::FeatureTrackerParameters params;
  params.max_features = run.o.max_features;
  if (!run.o.motion.empty()) {
    double t = 0.0, r = 0.0;
    char comma = 0;
    std::stringstream ss (run.o.motion);
    if (!(ss >> t >> comma >> r) || comma != ',' || !(t >= 0.0) || !(r >= 0.0)) {
      print_error ("-keyframe_motion needs T,R (metres, degrees), not %s\n",
                   run.o.motion.c_str());
      return false;
    }
    params.keyframe_translation = t;
    params.keyframe_rotation_deg = r;
  }
  auto wrapped = std::make_unique<RunStream> (
      std::move (stream), run.o.max_frames, run.o.delay_ms);
  run.stream = wrapped.get();
  // Frames without a pose (a camera, a folder without pose files) get theirs
  // from the front end's RGB-D odometry (RgbdKeyframeSource::OdometryMode::Auto).
  run.source = std::make_unique<plc::RgbdKeyframeSource> (
      std::move (wrapped), params, "", run.organized);
  using Mode = plc::RgbdKeyframeSource::OdometryMode;
  run.source->setOdometry (run.o.odometry == "on"    ? Mode::On
                           : run.o.odometry == "off" ? Mode::Off
                                                     : Mode::Auto);
  return true;
}

/** OUTDIR (keyframes/, render/), the row files, the global rows' callback. */
bool
prepareOutput (LiveRun& run)
{
  run.out = run.o.out;
  std::error_code ec;
  fs::create_directories (run.out / "keyframes", ec);
  if (!ec && run.o.png_every > 0)
    fs::create_directories (run.out / "render", ec);
  if (ec) {
    print_error ("%s: cannot create the output folder (%s)\n",
                 run.out.c_str(),
                 ec.message().c_str());
    return false;
  }
  std::string why;
  if (!run.output.open (run.out.string(), false, true, &why)) {
    print_error ("%s\n", why.c_str());
    return false;
  }
  plc_apps::writeGlobalRows (run.live, run.output);
  return true;
}

/** A window where a display exists ($DISPLAY set and a window opens), else
 * none: PNGs then (-png_every, default 10). */
void
chooseDisplay (LiveRun& run)
{
  const char* display = std::getenv ("DISPLAY");
  if (!run.o.no_window && display && *display &&
      plc::HeadlessDisplay::canOpen (display)) {
    try {
      cv::namedWindow ("pcl_live_cluster_live", cv::WINDOW_AUTOSIZE);
      run.window = true;
    }
    catch (const cv::Exception& e) {
      print_warn ("No window (%s): writing overlay PNGs instead\n", e.what());
    }
  }
  if (run.o.png_every < 0)
    run.o.png_every = run.window ? 0 : 10;
}

/** The keyframe's features in their keyframe clusters on its image (Figure
 * 1): shown in the window, written every -png_every keyframes. False when
 * the user closes the window (q, Esc) or a PNG cannot be written. */
bool
showKeyframe (LiveRun& run,
              const plc::Keyframe<PointT>& kf,
              const std::string& stem,
              const plc::KeyframeReport& report,
              bool& quit)
{
  const bool png = run.o.png_every > 0 && run.stats.keyframes % run.o.png_every == 0;
  if ((!run.window && !png) || kf.image.empty() || !kf.intrinsics.valid())
    return true;
  pcl::PointCloud<PointT> features;
  pcl::copyPointCloud (*kf.cloud, report.features, features);
  features.sensor_origin_ = kf.cloud->sensor_origin_;
  features.sensor_orientation_ = kf.cloud->sensor_orientation_;
  std::vector<std::uint32_t> labels (report.labels.size(), plc::kUnlabelled);
  for (std::size_t k = 0; k < report.labels.size(); ++k)
    if (report.labels[k] >= 0)
      labels[k] = static_cast<std::uint32_t> (report.labels[k]);
  const cv::Mat drawn = plc::drawClusteredFeatures (
      kf.image, plc::projectFeatures (features, kf.intrinsics), labels);
  if (run.window) {
    cv::imshow ("pcl_live_cluster_live", drawn);
    const int key = cv::waitKey (1);
    quit = key == 'q' || key == 27;
  }
  if (!png)
    return true;
  fs::create_directories (run.out / "render");
  const std::string file = (run.out / "render" / ("overlay-" + stem + ".png")).string();
  if (!cv::imwrite (file, drawn)) {
    print_error ("%s: cannot write\n", file.c_str());
    return false;
  }
  ++run.stats.pngs;
  return true;
}

/** A keyframe's rows: its camera, its features' clusters, its timing, the
 * front end's counters. */
bool
recordKeyframe (LiveRun& run,
                const plc::Keyframe<PointT>& kf,
                const std::string& stem,
                const plc::KeyframeReport& report)
{
  const std::size_t index = run.stats.keyframes;
  plc::TrajectoryRow pose;
  pose.keyframe = index;
  pose.frame = run.source->keyframeFrameName();
  pose.centre = kf.cloud->sensor_origin_.head<3>();
  pose.orientation = kf.cloud->sensor_orientation_;
  run.output.addTrajectory (pose);
  const std::string csv = (run.out / "keyframes" / (stem + ".csv")).string();
  std::string why;
  if (!plc::writeKeyframeLabels (csv, {report.ids, report.labels}, &why)) {
    print_error ("%s\n", why.c_str());
    return false;
  }
  run.output.addKeyframe (
      index, report.features.size(), report.clusters.size(), report.timings.total_ms);
  const plc::FrameStatistics& s = run.source->keyframeStatistics();
  run.output.addFrontend (plc_apps::frontendRow (
      index, run.source->keyframeFrameName(), report.features.size(), s));
  return true;
}

/** Every keyframe the front end selects until the stream ends, -max_frames,
 * or q / Esc in the window. False after printing why. */
bool
processFrames (LiveRun& run)
{
  for (bool quit = false; !quit;) {
    plc::Keyframe<PointT> kf;
    std::string stem, error;
    if (!run.source->next (kf, stem, &error)) {
      if (!error.empty()) {
        print_error ("%s\n", error.c_str());
        return false;
      }
      return true;
    }
    plc::KeyframeReport report;
    if (!run.live.addKeyframe (kf, &report)) {
      print_error ("keyframe %s: refused\n", stem.c_str());
      return false;
    }
    run.stats.keyframe_ms += report.timings.total_ms;
    if (!recordKeyframe (run, kf, stem, report) ||
        !showKeyframe (run, kf, stem, report, quit))
      return false;
    ++run.stats.keyframes;
    print_info ("[keyframe %zu] %s: %zu features, %zu clusters, %.1f ms (frames: %zu "
                "received, %zu dropped)\n",
                run.stats.keyframes - 1,
                run.source->keyframeFrameName().c_str(),
                report.features.size(),
                report.clusters.size(),
                report.timings.total_ms,
                run.stream->framesReceived(),
                run.stream->framesDropped());
  }
  run.stream->stop();
  return true;
}

/** The global stage's map (map.pcd, map_features.csv) after the last MCL
 * run. \a clusters: persistent clusters. False after printing why. */
bool
writeMap (LiveRun& run, std::size_t& features, std::size_t& clusters)
{
  run.live.flush();
  run.output.flush();
  const auto result = run.live.clusterLabels();
  const auto map = run.live.mapFeatures();
  pcl::PointCloud<PointT> cloud;
  if (!plc_apps::writeMapFiles (run.out, *result, map, cloud))
    return false;
  std::set<std::uint32_t> labels;
  for (const auto& p : cloud)
    labels.insert (p.label);
  features = cloud.size();
  clusters = labels.size();
  return true;
}

/** The run's last lines: what it did and how long it took. */
void
printSummary (const LiveRun& run, std::size_t features, std::size_t clusters, double ms)
{
  const std::size_t processed = run.stream->processed();
  print_info ("Done: frames ");
  print_value ("%zu", run.stream->framesReceived());
  print_info (" received, ");
  print_value ("%zu", processed);
  print_info (" processed, ");
  print_value ("%zu", run.stream->framesDropped());
  print_info (" dropped (the pipeline behind the source); ");
  print_value ("%zu", run.stats.keyframes);
  print_info (" keyframes (%.1f ms keyframe stage on average), ",
              run.stats.keyframes ? run.stats.keyframe_ms / run.stats.keyframes : 0.0);
  print_value ("%zu", features);
  print_info (" features in the global stage, ");
  print_value ("%zu", clusters);
  print_info (" persistent clusters; ");
  // The pipeline's own time per frame: without the time spent waiting for
  // the camera (or reading the folder).
  const double wait_ms = run.stream->waitMs();
  print_value ("%.1f", processed ? (ms - wait_ms) / processed : 0.0);
  print_info (
      " ms/frame (+ %.1f ms waiting for or reading frames), total %.1f ms\nWrote ",
      processed ? wait_ms / processed : 0.0,
      ms);
  print_value ("%s", run.out.c_str());
  print_info (" (map.pcd, map_features.csv, keyframes/, timings.csv, trajectory.csv, "
              "frontend.csv%s)\n",
              run.stats.pngs ? ", render/overlay-*.png" : "");
  plc_apps::printOdometry (run.source.get());
}
} // namespace

int
main (int argc, char** argv)
{
  print_info ("Live feature clustering on a camera or a replay. For more information, "
              "use: %s -h\n",
              argv[0]);
  if (argc < 2 || find_switch (argc, argv, "-h")) {
    printHelp (argv[0]);
    return argc < 2 ? -1 : 0;
  }
  pcl_live_cluster_apps::keepFreedMemory(); // the graph after every keyframe
  std::signal (SIGINT, onInterrupt);
  LiveRun run;
  if (!parseOptions (argc, argv, run.o) || !configurePipeline (argc, argv, run))
    return -1;
  auto stream = openStream (run.o);
  if (!stream)
    return 1;
  if (!openSource (run, std::move (stream)) || !prepareOutput (run))
    return -1;
  chooseDisplay (run);
  std::string shown = "overlay in a window";
  if (!run.window)
    shown = run.o.png_every > 0
                ? "overlay PNGs every " + std::to_string (run.o.png_every) +
                      " keyframes (no window)"
                : "no overlay (no window, -png_every 0)";
  print_info ("Input: %s; keyframe stage: %s; %s\n",
              run.source->describe().c_str(),
              run.method.c_str(),
              shown.c_str());
  pcl::StopWatch total;
  const bool ok = processFrames (run);
  if (run.window)
    cv::destroyAllWindows();
  std::size_t features = 0, clusters = 0;
  if (!writeMap (run, features, clusters))
    return -1;
  if (!ok)
    return 1;
  printSummary (run, features, clusters, total.getTime());
  if (features == 0) {
    print_error ("%s: no feature reached the global stage (%zu keyframes)\n",
                 run.source->describe().c_str(),
                 run.stats.keyframes);
    return 3;
  }
  return 0;
}
