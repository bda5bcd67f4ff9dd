/*
 * The run output rows that pcl_live_cluster_sequence and pcl_live_cluster_live
 * both write (io/run_output.h): a keyframe's frontend.csv row, the global
 * runs' timings.csv rows, and the map (map_features.csv, map.pcd).
 */
#pragma once

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <pcl_live_cluster/frontend/feature_tracker.h>
#include <pcl_live_cluster/io/run_output.h>
#include <pcl_live_cluster/sequence/live_clustering.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

namespace plc_apps {
/** A keyframe's row of frontend.csv from the front end's counters of its frame. */
inline pcl::live_cluster::FrontendRow
frontendRow (std::size_t keyframe,
             const std::string& frame,
             std::size_t features,
             const pcl::live_cluster::FrameStatistics& s)
{
  pcl::live_cluster::FrontendRow row;
  row.keyframe = keyframe;
  row.frame = frame;
  row.features = features;
  row.depth_valid_pct = std::lround (100.0 * s.depth_valid_fraction);
  row.tracks_in = s.tracks_in;
  row.lost_flow = s.lost_flow;
  row.lost_border = s.lost_border;
  row.lost_depth = s.lost_depth;
  row.lost_reprojection = s.lost_reprojection;
  row.lost_3d = s.lost_3d;
  row.detection_wanted = s.detection_wanted;
  row.detected = s.detected;
  row.corners = s.corners;
  row.corners_no_depth = s.corners_no_depth;
  row.corners_depth_step = s.corners_depth_step;
  row.corners_near_tracks = s.corners_near_tracks;
  return row;
}

/** Every result of \a live's global stage as a row of \a output's
 * timings.csv (called on the global stage's thread; the writer is
 * thread-safe). */
template <typename PointT>
void
writeGlobalRows (pcl::live_cluster::LiveClustering<PointT>& live,
                 pcl::live_cluster::RunOutputWriter& output)
{
  namespace plc = pcl::live_cluster;
  live.setResultCallback ([&output] (const plc::SequenceClusteringResult& r) {
    plc::TimingRow row;
    row.type = plc::TimingRow::Type::Global;
    row.keyframes = r.keyframes;
    row.features = r.features;
    row.edges = r.edges;
    row.clusters = r.clusters;
    row.ms = r.mcl_ms;
    row.graph_ms = r.graph_ms;
    row.stability = r.stability;
    output.addGlobal (row);
  });
}

/** The global stage's map in \a out: one point per feature of \a result
 * with its mean position, colour and persistent cluster (map.pcd, into
 * \a cloud too), and the same with the feature ids (map_features.csv), in
 * feature id order. False after printing which file could not be written. */
template <typename PointT>
bool
writeMapFiles (
    const std::filesystem::path& out,
    const pcl::live_cluster::SequenceClusteringResult& result,
    const std::unordered_map<std::uint64_t, pcl::live_cluster::MapFeature>& map,
    pcl::PointCloud<PointT>& cloud)
{
  namespace plc = pcl::live_cluster;
  std::vector<std::uint64_t> ids;
  for (const auto& e : result.labels)
    ids.push_back (e.first);
  std::sort (ids.begin(), ids.end());
  std::vector<plc::MapFeatureRow> rows;
  for (const auto id : ids) {
    const auto it = map.find (id);
    if (it == map.end())
      continue;
    PointT p;
    p.getVector3fMap() = it->second.position().template cast<float>();
    p.r = it->second.r;
    p.g = it->second.g;
    p.b = it->second.b;
    p.a = 255;
    p.label = result.labels.at (id);
    cloud.push_back (p);
    rows.push_back ({id, it->second.position(), p.label});
  }
  std::string why;
  if (!plc::writeMapFeatures ((out / "map_features.csv").string(), rows, &why)) {
    pcl::console::print_error ("%s\n", why.c_str());
    return false;
  }
  const std::string path = (out / "map.pcd").string();
  if ((cloud.empty() ? pcl::io::savePCDFileASCII (path, cloud)
                     : pcl::io::savePCDFileBinary (path, cloud)) < 0) {
    pcl::console::print_error ("%s: cannot write\n", path.c_str());
    return false;
  }
  return true;
}
} // namespace plc_apps
