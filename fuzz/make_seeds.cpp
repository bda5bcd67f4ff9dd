// Writes the seed corpora of fuzz/corpus/ with the library itself:
//   fuzz_make_seeds OUTPUT_DIR   (creates OUTPUT_DIR/<target>/...)
#include <pcl/io/pcd_io.h>

#include <pcl_live_cluster/sequence/cooccurrence_accumulator.h>
#include <pcl_live_cluster/sequence/live_clustering.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;
using Cloud = pcl::PointCloud<pcl::PointXYZRGBL>;

namespace {
Cloud::Ptr
sparseCloud (std::mt19937& rng, int n, std::uint32_t first_label)
{
  std::normal_distribution<float> blob (0.0f, 0.03f);
  Cloud::Ptr cloud (new Cloud);
  for (int i = 0; i < n; ++i) {
    const int o = i % 3;
    pcl::PointXYZRGBL p;
    p.x = -0.4f + 0.4f * o + blob (rng);
    p.y = blob (rng);
    p.z = 2.0f + blob (rng);
    p.r = static_cast<std::uint8_t> (o == 0 ? 200 : 40);
    p.g = static_cast<std::uint8_t> (o == 1 ? 180 : 50);
    p.b = static_cast<std::uint8_t> (o == 2 ? 210 : 60);
    p.label = first_label + static_cast<std::uint32_t> (i);
    cloud->push_back (p);
  }
  cloud->sensor_origin_ = Eigen::Vector4f (0.1f, -0.2f, 0.3f, 0.0f);
  cloud->sensor_orientation_ =
      Eigen::Quaternionf (Eigen::AngleAxisf (0.3f, Eigen::Vector3f::UnitY()));
  return cloud;
}
} // namespace

int
main (int argc, char** argv)
{
  if (argc != 2) {
    std::fprintf (stderr, "usage: %s OUTPUT_DIR\n", argv[0]);
    return 2;
  }
  const fs::path out (argv[1]);
  for (const char* t : {"fuzz_keyframe_pcd", "fuzz_abc_graph", "fuzz_checkpoint"})
    fs::create_directories (out / t);
  std::mt19937 rng (7);

  // Keyframe PCDs: sparse with label (ascii, binary, binary_compressed), organized 4x3.
  const fs::path pcd = out / "fuzz_keyframe_pcd";
  const Cloud::Ptr sparse = sparseCloud (rng, 12, 100);
  pcl::io::savePCDFileASCII ((pcd / "sparse_label_ascii.pcd").string(), *sparse);
  pcl::io::savePCDFileBinary ((pcd / "sparse_label_binary.pcd").string(), *sparse);
  pcl::io::savePCDFileBinaryCompressed (
      (pcd / "sparse_label_binary_compressed.pcd").string(), *sparse);
  Cloud organized;
  organized.width = 4;
  organized.height = 3;
  organized.is_dense = false;
  organized.resize (12);
  for (std::uint32_t r = 0; r < 3; ++r)
    for (std::uint32_t c = 0; c < 4; ++c) {
      auto& p = organized.at (c, r);
      p.x = 0.1f * static_cast<float> (c);
      p.y = 0.1f * static_cast<float> (r);
      p.z = 1.0f + 0.05f * static_cast<float> (c);
      p.r = static_cast<std::uint8_t> (60 * c);
      p.g = static_cast<std::uint8_t> (80 * r);
      p.b = 128;
      p.label = 0;
    }
  organized.at (3, 2).x = organized.at (3, 2).y = organized.at (3, 2).z =
      std::numeric_limits<float>::quiet_NaN();
  pcl::io::savePCDFileASCII ((pcd / "organized_4x3_ascii.pcd").string(), organized);
  pcl::io::savePCDFileBinary ((pcd / "organized_4x3_binary.pcd").string(), organized);
  {
    pcl::PointCloud<pcl::PointXYZ> xyz;
    for (const auto& p : *sparse)
      xyz.push_back (pcl::PointXYZ (p.x, p.y, p.z));
    pcl::io::savePCDFileASCII ((pcd / "xyz_only_ascii.pcd").string(), xyz);
  }

  // Checkpoints: an accumulator alone and the live pipeline after 3 keyframes.
  const fs::path ck = out / "fuzz_checkpoint";
  using Live = plc::LiveClustering<pcl::PointXYZRGBL>;
  {
    Live live;
    live.setSchedule (Live::Schedule::EveryKeyframe);
    for (int k = 0; k < 3; ++k) {
      plc::Keyframe<pcl::PointXYZRGBL> kf;
      const Cloud::Ptr cloud =
          sparseCloud (rng, 9, 100 + static_cast<std::uint32_t> (k));
      cloud->sensor_origin_ = Eigen::Vector4f (0, 0, 0, 1);
      cloud->sensor_orientation_ = Eigen::Quaternionf::Identity();
      kf.cloud = cloud;
      live.addKeyframe (kf);
    }
    live.flush();
    std::string error;
    if (!live.saveState ((ck / "live_3_keyframes.ckpt").string(), &error)) {
      std::fprintf (stderr, "%s\n", error.c_str());
      return 1;
    }
    Live empty;
    if (!empty.saveState ((ck / "live_empty.ckpt").string(), &error))
      return 1;
  }
  {
    plc::CooccurrenceAccumulator acc;
    acc.addKeyframe (std::vector<std::uint64_t>{1, 2, 3}, std::vector<int>{0, 0, 1});
    acc.addKeyframe (std::vector<std::uint64_t>{2, 3, 4}, std::vector<int>{0, 1, 1});
    acc.setUserBlob ({'h', 'i'});
    std::string error;
    if (!acc.save ((ck / "accumulator_2_keyframes.ckpt").string(), &error))
      return 1;
  }
  return 0;
}
