/*
 * pcl_live_cluster - the files a run of pcl_live_cluster_sequence leaves in its
 * output folder, written and read back by one piece of code: map_features.csv,
 * keyframes/<stem>.csv, timings.csv, trajectory.csv and frontend.csv (map.pcd
 * is a keyframe PCD: keyframe_io.h; the --abc graph: abc_graph_io.h).
 *
 * Every reader follows the project's I/O convention: false with a message in
 * \a error naming the file (and the line, for a bad row); rows are checked
 * cell by cell (csv_line.h), so a truncated row or a bad number is refused.
 */
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <fstream>
#include <mutex>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief One row of map_features.csv: a feature of the global stage with its
 * mean world position and persistent cluster id. */
struct MapFeatureRow {
  std::uint64_t id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::uint32_t cluster = 0;
};

/** \brief Writes map_features.csv ("feature_id,x,y,z,cluster", 9 digits). */
bool
writeMapFeatures (const std::string& path,
                  const std::vector<MapFeatureRow>& rows,
                  std::string* error = nullptr);

/** \brief Reads map_features.csv into \a rows (in file order). */
bool
readMapFeatures (const std::string& path,
                 std::vector<MapFeatureRow>& rows,
                 std::string* error = nullptr);

/** \brief keyframes/<stem>.csv: each feature of one keyframe with its keyframe
 * cluster (-1: the keyframe stage left it unclustered). */
struct KeyframeLabels {
  std::vector<std::uint64_t> ids;
  std::vector<int> labels;
};

/** \brief Writes one keyframes/<stem>.csv ("feature_id,cluster"); \a ids and
 * \a labels have the same size. */
bool
writeKeyframeLabels (const std::string& path,
                     const KeyframeLabels& keyframe,
                     std::string* error = nullptr);

/** \brief Reads one keyframes/<stem>.csv. */
bool
readKeyframeLabels (const std::string& path,
                    KeyframeLabels& keyframe,
                    std::string* error = nullptr);

/** \brief The keyframes/<stem>.csv files of the run in \a run_dir, in name
 * (i.e. keyframe) order; empty when it has no keyframes/ folder. */
std::vector<std::string>
keyframeLabelFiles (const std::string& run_dir);

/** \brief Reads every keyframes/<stem>.csv of \a run_dir, in name order. */
bool
readKeyframeLabelsFolder (const std::string& run_dir,
                          std::vector<KeyframeLabels>& keyframes,
                          std::string* error = nullptr);

/** \brief One row of timings.csv: a keyframe (its keyframe stage) or a run of
 * the global stage (MCL over the co-occurrence graph). Keyframe rows leave
 * edges, graph_ms and stability empty and count one keyframe. */
struct TimingRow {
  enum class Type { Keyframe, Global };
  Type type = Type::Keyframe;
  std::size_t index = 0;     ///< keyframe index, or the global run's
  std::size_t keyframes = 1; ///< keyframes the result includes
  std::size_t features = 0;
  std::size_t edges = 0; ///< global rows only
  std::size_t clusters = 0;
  double ms = 0.0;        ///< keyframe stage, or MCL
  double graph_ms = 0.0;  ///< global rows: copying the graph out
  double stability = 1.0; ///< global rows: share of features keeping their id
};

/** \brief Reads timings.csv into \a rows (in file order). */
bool
readTimings (const std::string& path,
             std::vector<TimingRow>& rows,
             std::string* error = nullptr);

/** \brief Global rows in timings.csv (0 when it cannot be opened), counted
 * by their first cell only: a run killed while writing may have left half a
 * row, and the resumed run continues the global index after the whole ones. */
std::size_t
countGlobalTimingRows (const std::string& path);

/** \brief One row of trajectory.csv (keyframe,frame,tx,ty,tz,qw,qx,qy,qz):
 * the camera of a keyframe (centre and camera-to-world rotation, the keyframe
 * PCD's VIEWPOINT) and the name of its source frame (e.g. frame-000300; "-"
 * where the input has no frames, e.g. keyframe PCDs). Files written before
 * the frame column (keyframe,tx,...) are read with \a frame empty. */
struct TrajectoryRow {
  std::size_t keyframe = 0;
  std::string frame;
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
};

/** \brief Reads trajectory.csv into \a rows (in file order). */
bool
readTrajectoryRows (const std::string& path,
                    std::vector<TrajectoryRow>& rows,
                    std::string* error = nullptr);

/** \brief One row of frontend.csv (RGB-D input): why a keyframe has the
 * features it has, the front end's counters at its frame (FrameStatistics). */
struct FrontendRow {
  std::size_t keyframe = 0;
  std::string frame; ///< the sequence's frame name
  std::size_t features = 0;
  long depth_valid_pct = 0; ///< rounded percentage of pixels with valid depth
  std::size_t tracks_in = 0, lost_flow = 0, lost_border = 0, lost_depth = 0,
              lost_reprojection = 0, lost_3d = 0, detection_wanted = 0, detected = 0,
              corners = 0, corners_no_depth = 0, corners_depth_step = 0,
              corners_near_tracks = 0;
};

/** \brief Reads frontend.csv into \a rows (in file order). */
bool
readFrontend (const std::string& path,
              std::vector<FrontendRow>& rows,
              std::string* error = nullptr);

/** \brief The row-by-row files of a run as it goes: timings.csv,
 * trajectory.csv and (RGB-D input) frontend.csv (a resumed run appends to
 * them). Each row is flushed as it is written, so that a run killed between
 * keyframes leaves whole rows for the one that resumes it. */
class RunOutputWriter {
public:
  /** \brief Opens the files in \a dir (which must exist): truncated and given
   * their header line, or appended to when \a resume. \a frontend: also
   * frontend.csv. False (with "<file>: cannot write") if timings.csv cannot
   * be opened. */
  bool
  open (const std::string& dir,
        bool resume,
        bool frontend,
        std::string* error = nullptr);

  /** \brief A keyframe's row of timings.csv. Thread-safe with addGlobal. */
  void
  addKeyframe (std::size_t index,
               std::size_t features,
               std::size_t clusters,
               double ms);

  /** \brief A global run's row of timings.csv, numbered after the global rows
   * already in the file (resume). Thread-safe: the global stage calls it from
   * its own thread. \a row.index is ignored. */
  void
  addGlobal (const TimingRow& row);

  /** \brief A keyframe's camera in trajectory.csv (flushed). */
  void
  addTrajectory (const TrajectoryRow& row);

  /** \brief A keyframe's row of frontend.csv (flushed). */
  void
  addFrontend (const FrontendRow& row);

  /** \brief Flushes timings.csv and trajectory.csv (before they are read back). */
  void
  flush ();

private:
  std::mutex timings_mutex_;
  std::ofstream timings_, trajectory_, frontend_;
  bool trajectory_frame_ = true; // the file has the frame column
  std::size_t global_runs_ = 0;
};

} // namespace live_cluster
} // namespace pcl
