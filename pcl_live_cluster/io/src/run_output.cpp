#include <pcl_live_cluster/io/csv_line.h>
#include <pcl_live_cluster/io/run_output.h>

#include <algorithm>
#include <climits>
#include <filesystem>

namespace pcl {
namespace live_cluster {
namespace fs = std::filesystem;

namespace {
const char* const kMapHeader = "feature_id,x,y,z,cluster";
const char* const kKeyframeHeader = "feature_id,cluster";
const char* const kTimingsHeader =
    "type,index,keyframes,features,edges,clusters,ms,graph_ms,stability";
const char* const kTrajectoryHeader = "keyframe,frame,tx,ty,tz,qw,qx,qy,qz";
/** trajectory.csv before the frame column: still read. */
const char* const kTrajectoryHeaderWithoutFrame = "keyframe,tx,ty,tz,qw,qx,qy,qz";

/** The first line of \a path ("" when it cannot be read). */
std::string
firstLine (const std::string& path)
{
  std::ifstream in (path);
  std::string line;
  std::getline (in, line);
  return line;
}
const char* const kFrontendHeader =
    "keyframe,frame,features,depth_valid_pct,tracks_in,lost_flow,lost_border,lost_"
    "depth,lost_reprojection,lost_3d,detection_wanted,detected,corners,corners_no_"
    "depth,corners_depth_step,corners_near_tracks";

bool
fail (std::string* error, const std::string& message)
{
  if (error)
    *error = message;
  return false;
}

/** Reads \a path: its first line must be \a header, every other line is given
 * as cells to \a parse, which says whether the row is what \a expected says. */
template <typename Parse>
bool
readRows (const std::string& path,
          const std::string& header,
          Parse parse,
          std::string* error)
{
  std::ifstream in (path);
  if (!in)
    return fail (error, path + ": cannot open");
  std::string line;
  if (!std::getline (in, line) || splitCsvLine (line) != splitCsvLine (header))
    return fail (error, path + ":1: expected the header " + header);
  for (std::size_t number = 2; std::getline (in, line); ++number)
    if (!parse (splitCsvLine (line)))
      return fail (error,
                   path + ":" + std::to_string (number) + ": expected " + header);
  if (in.bad())
    return fail (error, path + ": read error");
  return true;
}

/** A whole integer cell in [INT_MIN, INT_MAX] (a keyframe cluster, -1 included). */
bool
parseInt (const std::string& cell, int& value)
{
  double v = 0.0;
  if (!parseCsvNumber (cell, v) ||
      v != static_cast<double> (static_cast<long long> (v)) || v < INT_MIN ||
      v > INT_MAX)
    return false;
  value = static_cast<int> (v);
  return true;
}

bool
parseCsvCount (const std::string& cell, std::size_t& value)
{
  std::uint64_t v = 0;
  if (!parseCsvId (cell, v))
    return false;
  value = static_cast<std::size_t> (v);
  return true;
}

bool
parseFloat (const std::string& cell, float& value)
{
  double v = 0.0;
  if (!parseCsvNumber (cell, v))
    return false;
  value = static_cast<float> (v);
  return true;
}

bool
openForWriting (std::ofstream& out, const std::string& path, std::string* error)
{
  out.open (path);
  return out ? true : fail (error, path + ": cannot write");
}

bool
finishWriting (std::ofstream& out, const std::string& path, std::string* error)
{
  out.close();
  return out ? true : fail (error, path + ": cannot write");
}
} // namespace

bool
writeMapFeatures (const std::string& path,
                  const std::vector<MapFeatureRow>& rows,
                  std::string* error)
{
  std::ofstream csv;
  if (!openForWriting (csv, path, error))
    return false;
  csv << kMapHeader << "\n";
  csv.precision (9);
  for (const auto& r : rows)
    csv << r.id << "," << r.position.x() << "," << r.position.y() << ","
        << r.position.z() << "," << r.cluster << "\n";
  return finishWriting (csv, path, error);
}

bool
readMapFeatures (const std::string& path,
                 std::vector<MapFeatureRow>& rows,
                 std::string* error)
{
  rows.clear();
  return readRows (
      path,
      kMapHeader,
      [&rows] (const std::vector<std::string>& f) {
        MapFeatureRow r;
        std::uint64_t cluster = 0;
        if (f.size() != 5 || !parseCsvId (f[0], r.id) ||
            !parseCsvNumber (f[1], r.position.x()) ||
            !parseCsvNumber (f[2], r.position.y()) ||
            !parseCsvNumber (f[3], r.position.z()) || !parseCsvId (f[4], cluster) ||
            cluster > UINT32_MAX)
          return false;
        r.cluster = static_cast<std::uint32_t> (cluster);
        rows.push_back (r);
        return true;
      },
      error);
}

bool
writeKeyframeLabels (const std::string& path,
                     const KeyframeLabels& keyframe,
                     std::string* error)
{
  if (keyframe.ids.size() != keyframe.labels.size())
    return fail (error,
                 path + ": " + std::to_string (keyframe.ids.size()) + " ids but " +
                     std::to_string (keyframe.labels.size()) + " labels");
  std::ofstream csv;
  if (!openForWriting (csv, path, error))
    return false;
  csv << kKeyframeHeader << "\n";
  for (std::size_t k = 0; k < keyframe.ids.size(); ++k)
    csv << keyframe.ids[k] << "," << keyframe.labels[k] << "\n";
  return finishWriting (csv, path, error);
}

bool
readKeyframeLabels (const std::string& path,
                    KeyframeLabels& keyframe,
                    std::string* error)
{
  keyframe = KeyframeLabels();
  return readRows (
      path,
      kKeyframeHeader,
      [&keyframe] (const std::vector<std::string>& f) {
        std::uint64_t id = 0;
        int label = 0;
        if (f.size() != 2 || !parseCsvId (f[0], id) || !parseInt (f[1], label))
          return false;
        keyframe.ids.push_back (id);
        keyframe.labels.push_back (label);
        return true;
      },
      error);
}

std::vector<std::string>
keyframeLabelFiles (const std::string& run_dir)
{
  std::vector<std::string> files;
  const fs::path dir = fs::path (run_dir) / "keyframes";
  std::error_code ec;
  if (!fs::is_directory (dir, ec))
    return files;
  for (const auto& e : fs::directory_iterator (dir, ec))
    if (e.path().extension() == ".csv")
      files.push_back (e.path().string());
  std::sort (files.begin(), files.end());
  return files;
}

bool
readKeyframeLabelsFolder (const std::string& run_dir,
                          std::vector<KeyframeLabels>& keyframes,
                          std::string* error)
{
  keyframes.clear();
  for (const auto& file : keyframeLabelFiles (run_dir)) {
    keyframes.emplace_back();
    if (!readKeyframeLabels (file, keyframes.back(), error))
      return false;
  }
  return true;
}

bool
readTimings (const std::string& path, std::vector<TimingRow>& rows, std::string* error)
{
  rows.clear();
  return readRows (
      path,
      kTimingsHeader,
      [&rows] (const std::vector<std::string>& f) {
        TimingRow r;
        if (f.size() != 9 || (f[0] != "keyframe" && f[0] != "global"))
          return false;
        r.type = f[0] == "global" ? TimingRow::Type::Global : TimingRow::Type::Keyframe;
        const bool global = r.type == TimingRow::Type::Global;
        if (!parseCsvCount (f[1], r.index) || !parseCsvCount (f[2], r.keyframes) ||
            !parseCsvCount (f[3], r.features) || !parseCsvCount (f[5], r.clusters) ||
            !parseCsvNumber (f[6], r.ms))
          return false;
        // Keyframe rows have no graph: their edges, graph_ms, stability are empty.
        if (global ? !parseCsvCount (f[4], r.edges) ||
                         !parseCsvNumber (f[7], r.graph_ms) ||
                         !parseCsvNumber (f[8], r.stability)
                   : !f[4].empty() || !f[7].empty() || !f[8].empty())
          return false;
        rows.push_back (r);
        return true;
      },
      error);
}

std::size_t
countGlobalTimingRows (const std::string& path)
{
  std::ifstream in (path);
  std::size_t n = 0;
  for (std::string line; std::getline (in, line);)
    n += line.rfind ("global,", 0) == 0 ? 1 : 0;
  return n;
}

bool
readTrajectoryRows (const std::string& path,
                    std::vector<TrajectoryRow>& rows,
                    std::string* error)
{
  rows.clear();
  const bool with_frame =
      splitCsvLine (firstLine (path)) != splitCsvLine (kTrajectoryHeaderWithoutFrame);
  return readRows (
      path,
      with_frame ? kTrajectoryHeader : kTrajectoryHeaderWithoutFrame,
      [&rows, with_frame] (const std::vector<std::string>& f) {
        TrajectoryRow r;
        float w, x, y, z;
        const std::size_t o = with_frame ? 1 : 0;
        if (f.size() != 8 + o || !parseCsvCount (f[0], r.keyframe) ||
            (with_frame && f[1].empty()) || !parseFloat (f[1 + o], r.centre.x()) ||
            !parseFloat (f[2 + o], r.centre.y()) ||
            !parseFloat (f[3 + o], r.centre.z()) || !parseFloat (f[4 + o], w) ||
            !parseFloat (f[5 + o], x) || !parseFloat (f[6 + o], y) ||
            !parseFloat (f[7 + o], z))
          return false;
        if (with_frame)
          r.frame = f[1];
        r.orientation = Eigen::Quaternionf (w, x, y, z);
        rows.push_back (r);
        return true;
      },
      error);
}

bool
readFrontend (const std::string& path,
              std::vector<FrontendRow>& rows,
              std::string* error)
{
  rows.clear();
  return readRows (
      path,
      kFrontendHeader,
      [&rows] (const std::vector<std::string>& f) {
        FrontendRow r;
        int pct = 0;
        if (f.size() != 16 || !parseCsvCount (f[0], r.keyframe) || f[1].empty() ||
            !parseCsvCount (f[2], r.features) || !parseInt (f[3], pct))
          return false;
        r.frame = f[1];
        r.depth_valid_pct = pct;
        std::size_t* const counters[] = {&r.tracks_in,
                                         &r.lost_flow,
                                         &r.lost_border,
                                         &r.lost_depth,
                                         &r.lost_reprojection,
                                         &r.lost_3d,
                                         &r.detection_wanted,
                                         &r.detected,
                                         &r.corners,
                                         &r.corners_no_depth,
                                         &r.corners_depth_step,
                                         &r.corners_near_tracks};
        for (std::size_t k = 0; k < 12; ++k)
          if (!parseCsvCount (f[4 + k], *counters[k]))
            return false;
        rows.push_back (r);
        return true;
      },
      error);
}

bool
RunOutputWriter::open (const std::string& dir,
                       bool resume,
                       bool frontend,
                       std::string* error)
{
  const auto mode = resume ? std::ios::app : std::ios::trunc;
  const fs::path out = dir;
  timings_.open ((out / "timings.csv").string(), mode);
  if (!timings_)
    return fail (error, (out / "timings.csv").string() + ": cannot write");
  if (!resume)
    timings_ << kTimingsHeader << "\n";
  if (frontend) {
    frontend_.open ((out / "frontend.csv").string(), mode);
    if (!resume)
      frontend_ << kFrontendHeader << "\n";
  }
  // A resumed run of before the frame column goes on without it.
  trajectory_frame_ =
      !resume || splitCsvLine (firstLine ((out / "trajectory.csv").string())) !=
                     splitCsvLine (kTrajectoryHeaderWithoutFrame);
  trajectory_.open ((out / "trajectory.csv").string(), mode);
  if (!resume)
    trajectory_ << kTrajectoryHeader << "\n";
  trajectory_.precision (9);
  // A resumed run continues the global rows' index where the stopped run left it.
  global_runs_ = resume ? countGlobalTimingRows ((out / "timings.csv").string()) : 0;
  return true;
}

void
RunOutputWriter::addKeyframe (std::size_t index,
                              std::size_t features,
                              std::size_t clusters,
                              double ms)
{
  std::lock_guard<std::mutex> lock (timings_mutex_);
  timings_ << "keyframe," << index << ",1," << features << ",," << clusters << "," << ms
           << ",,\n"
           << std::flush;
}

void
RunOutputWriter::addGlobal (const TimingRow& r)
{
  std::lock_guard<std::mutex> lock (timings_mutex_);
  timings_ << "global," << global_runs_++ << "," << r.keyframes << "," << r.features
           << "," << r.edges << "," << r.clusters << "," << r.ms << "," << r.graph_ms
           << "," << r.stability << "\n"
           << std::flush;
}

void
RunOutputWriter::addTrajectory (const TrajectoryRow& r)
{
  const Eigen::Quaternionf& q = r.orientation;
  trajectory_ << r.keyframe << ",";
  if (trajectory_frame_)
    trajectory_ << (r.frame.empty() ? "-" : r.frame) << ",";
  trajectory_ << r.centre[0] << "," << r.centre[1] << "," << r.centre[2] << "," << q.w()
              << "," << q.x() << "," << q.y() << "," << q.z() << "\n"
              << std::flush;
}

void
RunOutputWriter::addFrontend (const FrontendRow& r)
{
  frontend_ << r.keyframe << "," << r.frame << "," << r.features << ","
            << r.depth_valid_pct << "," << r.tracks_in << "," << r.lost_flow << ","
            << r.lost_border << "," << r.lost_depth << "," << r.lost_reprojection << ","
            << r.lost_3d << "," << r.detection_wanted << "," << r.detected << ","
            << r.corners << "," << r.corners_no_depth << "," << r.corners_depth_step
            << "," << r.corners_near_tracks << "\n"
            << std::flush;
}

void
RunOutputWriter::flush()
{
  std::lock_guard<std::mutex> lock (timings_mutex_);
  trajectory_.flush();
  timings_.flush();
}

} // namespace live_cluster
} // namespace pcl
