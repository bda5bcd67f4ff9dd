// The bodies of the libFuzzer targets of fuzz/, shared with
// tests/test_fuzz_regressions.cpp so that the regression inputs go through
// exactly the code the fuzzers ran. Each function returns
//   0  the input was refused (an error message is fine),
//   1  the input was accepted and the result is valid,
//  -1  the input was accepted but the result is invalid (a bug).
#pragma once

#include <pcl_live_cluster/io/abc_graph_io.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>
#include <pcl_live_cluster/sequence/cooccurrence_accumulator.h>
#include <pcl_live_cluster/sequence/live_clustering.h>
#include <pcl_live_cluster/sequence/markov_clustering.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace plc_fuzz {
namespace plc = pcl::live_cluster;

/** Writes the bytes to a per-process temporary file (the same path for every
 * call with this suffix) and returns its path, "" on failure. The process id
 * is zero-padded: a path of the same length in every run keeps the coverage
 * of the string code that copies it, and so a fixed-seed run, reproducible.
 * In /dev/shm where there is one: the checkpoint target saves twice per input
 * with two fsyncs each, about 30 ms on a disk and nothing on tmpfs. */
inline std::string
writeTempFile (const std::uint8_t* data, std::size_t size, const char* suffix)
{
  static const std::string dir = ::access ("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  char pid[16];
  std::snprintf (pid, sizeof (pid), "%010ld", static_cast<long> (::getpid()));
  const std::string path = dir + "/plc_fuzz_" + pid + suffix;
  std::FILE* f = std::fopen (path.c_str(), "wb");
  if (!f)
    return {};
  const bool ok = size == 0 || std::fwrite (data, 1, size, f) == size;
  std::fclose (f);
  return ok ? path : std::string();
}

/** loadKeyframePCD, then KeyframeClustering on at most the first 200 points. */
inline int
keyframePcd (const std::uint8_t* data, std::size_t size)
{
  const std::string path = writeTempFile (data, size, ".pcd");
  if (path.empty())
    return 0;
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  plc::KeyframeFileInfo info;
  std::string error;
  const bool loaded = plc::loadKeyframePCD (path, cloud, info, error);
  std::remove (path.c_str());
  if (!loaded)
    return 0;

  constexpr std::size_t max_points = 200;
  pcl::PointCloud<pcl::PointXYZRGBL>::Ptr input (
      new pcl::PointCloud<pcl::PointXYZRGBL>);
  if (cloud.size() <= max_points)
    *input = cloud;
  else {
    input->points.assign (cloud.points.begin(), cloud.points.begin() + max_points);
    input->width = static_cast<std::uint32_t> (max_points);
    input->height = 1;
    input->is_dense = false;
    input->sensor_origin_ = cloud.sensor_origin_;
    input->sensor_orientation_ = cloud.sensor_orientation_;
  }
  plc::KeyframeClustering<pcl::PointXYZRGBL> kc;
  kc.setInputCloud (input);
  std::vector<pcl::PointIndices> clusters;
  kc.extract (clusters);
  for (const auto& c : clusters)
    for (const auto i : c.indices)
      if (i < 0 || static_cast<std::size_t> (i) >= input->size())
        return -1;
  return 1;
}

/** parseAbcGraph, then MarkovClustering (at most 200 iterations) on graphs
 * of at most 200 nodes. */
inline int
abcGraph (const std::uint8_t* data, std::size_t size)
{
  const std::string text (reinterpret_cast<const char*> (data), size);
  plc::AbcGraph graph;
  std::string error;
  if (!plc::parseAbcGraph (text, "fuzz", graph, error))
    return 0;
  if (graph.labels.size() != static_cast<std::size_t> (graph.adjacency.rows()) ||
      graph.adjacency.rows() != graph.adjacency.cols())
    return -1;
  if (graph.labels.size() > 200)
    return 1;

  plc::MarkovClustering mcl;
  plc::MarkovClusteringParameters params;
  params.max_iterations = 200;
  mcl.setParameters (params);
  std::vector<std::vector<int>> clusters;
  if (!mcl.cluster (graph.adjacency, clusters))
    return 1; // e.g. no convergence within 200 iterations
  // A valid result is a partition of the nodes.
  std::vector<char> seen (graph.labels.size(), 0);
  for (const auto& c : clusters)
    for (const int i : c) {
      if (i < 0 || static_cast<std::size_t> (i) >= seen.size() ||
          seen[static_cast<std::size_t> (i)])
        return -1;
      seen[static_cast<std::size_t> (i)] = 1;
    }
  for (const char s : seen)
    if (!s)
      return -1;
  return 1;
}

/** CRC-32 as the checkpoint trailer has it (zlib's). */
inline std::uint32_t
crc32 (const std::uint8_t* p, std::size_t n)
{
  return static_cast<std::uint32_t> (::crc32_z (0, p, n));
}

/** CooccurrenceAccumulator::load and LiveClustering<PointXYZRGBL>::loadState,
 * first on the bytes as they are, then (inputs of at least 24 bytes) on the
 * bytes with the header's payload size set to size - 24 and a correct CRC-32
 * appended, so that the fuzzer reaches the structure checks behind the CRC.
 * A loaded state is valid when it survives a round trip: saved again and
 * reloaded it is the same state (the accumulator) or loads again with the
 * same keyframe count (the live pipeline). */
inline int
checkpoint (const std::uint8_t* data, std::size_t size)
{
  // LiveClustering owns a worker thread: one instance per process.
  static auto* live = new plc::LiveClustering<pcl::PointXYZRGBL>();
  // 0 refused by both, 1 accepted and valid, -1 accepted but invalid.
  auto once = [] (const std::uint8_t* bytes, std::size_t n) {
    const std::string path = writeTempFile (bytes, n, ".ckpt");
    if (path.empty())
      return 0;
    const std::string again = path + ".again";
    std::string error;
    int result = 0;
    plc::CooccurrenceAccumulator acc;
    if (acc.load (path, &error)) {
      plc::CooccurrenceAccumulator reloaded;
      result = acc.save (again, &error) && reloaded.load (again, &error) &&
                       reloaded.sameState (acc)
                   ? 1
                   : -1;
      std::remove (again.c_str());
    }
    error.clear();
    if (live->loadState (path, &error)) {
      const std::size_t keyframes = live->keyframesAdded();
      const bool round_trip = live->saveState (again, &error) &&
                              live->loadState (again, &error) &&
                              live->keyframesAdded() == keyframes;
      std::remove (again.c_str());
      result = round_trip && result >= 0 ? 1 : -1;
    }
    std::remove (path.c_str());
    return result;
  };
  int result = once (data, size);
  if (size >= 24 && result >= 0) {
    std::vector<std::uint8_t> fixed (data, data + size);
    const std::uint64_t payload = size - 24;
    for (int k = 0; k < 8; ++k)
      fixed[16 + static_cast<std::size_t> (k)] =
          static_cast<std::uint8_t> (payload >> (8 * k));
    const std::uint32_t crc = crc32 (fixed.data(), fixed.size());
    for (int k = 0; k < 4; ++k)
      fixed.push_back (static_cast<std::uint8_t> (crc >> (8 * k)));
    const int fixed_result = once (fixed.data(), fixed.size());
    result = fixed_result < 0 ? -1 : std::max (result, fixed_result);
  }
  return result;
}
} // namespace plc_fuzz
