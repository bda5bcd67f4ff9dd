// Bad-input rows "image and cloud size mismatch" and "wrong point type": the
// library refuses, the keyframe app names the file and exits non-zero.
#include <pcl/io/pcd_io.h>
#include <pcl/PCLPointCloud2.h>

#include <opencv2/imgcodecs.hpp>

#include "test_support.h"
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/keyframe.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>

#include <algorithm>
#include <cstring>
#include <fstream>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace {
// An organized 64x48 RGB-D-like frame: two coloured planes at 1 m and 2 m,
// camera at the origin looking down +z.
pcl::PointCloud<pcl::PointXYZRGBL>::Ptr
organizedFrame ()
{
  pcl::PointCloud<pcl::PointXYZRGBL>::Ptr cloud (
      new pcl::PointCloud<pcl::PointXYZRGBL> (64, 48));
  const double f = 60.0, cx = 31.5, cy = 23.5;
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      auto& p = cloud->at (u, v);
      const bool left = u < 32;
      const float z = left ? 1.0f : 2.0f;
      p.x = static_cast<float> ((u - cx) / f * z);
      p.y = static_cast<float> ((v - cy) / f * z);
      p.z = z;
      p.r = left ? 220 : 30;
      p.g = left ? 30 : 40;
      p.b = left ? 30 : 230;
      p.label = static_cast<std::uint32_t> (v * 64 + u);
    }
  return cloud;
}

pcl::IndicesPtr
gridFeatures ()
{
  pcl::IndicesPtr idx (new pcl::Indices);
  for (int v = 10; v < 40; v += 6)
    for (int u = 8; u < 60; u += 6)
      idx->push_back (v * 64 + u);
  return idx;
}

void
writeText (const fs::path& p, const std::string& text)
{
  std::ofstream out (p);
  out << text;
}

std::string
pcdText (const std::string& fields,
         const std::string& sizes,
         const std::string& types,
         const std::string& rows)
{
  std::string count;
  for (std::size_t i = 0;
       i <= static_cast<std::size_t> (std::count (fields.begin(), fields.end(), ' '));
       ++i)
    count += " 1";
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + sizes + "\nTYPE " +
         types + "\nCOUNT" + count +
         "\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n" + rows;
}

// A binary PCD of two points x y z COLOUR label, COLOUR of the given name and type.
void
writeColourPcd (const fs::path& p,
                const std::string& colour_name,
                std::uint8_t colour_type,
                std::uint32_t packed)
{
  pcl::PCLPointCloud2 blob;
  const char* names[] = {"x", "y", "z", colour_name.c_str(), "label"};
  const std::uint8_t types[] = {pcl::PCLPointField::FLOAT32,
                                pcl::PCLPointField::FLOAT32,
                                pcl::PCLPointField::FLOAT32,
                                colour_type,
                                pcl::PCLPointField::UINT32};
  for (int i = 0; i < 5; ++i) {
    pcl::PCLPointField f;
    f.name = names[i];
    f.offset = static_cast<std::uint32_t> (4 * i);
    f.datatype = types[i];
    f.count = 1;
    blob.fields.push_back (f);
  }
  blob.width = 2;
  blob.height = 1;
  blob.point_step = 20;
  blob.row_step = 40;
  blob.is_dense = true;
  blob.data.resize (40);
  for (std::uint32_t i = 0; i < 2; ++i) {
    const float xyz[3] = {0.5f - i, 0.25f, 1.0f + i};
    const std::uint32_t label = 11 + i;
    std::memcpy (&blob.data[20 * i], xyz, 12);
    std::memcpy (&blob.data[20 * i + 12], &packed, 4);
    std::memcpy (&blob.data[20 * i + 16], &label, 4);
  }
  pcl::PCDWriter writer;
  ASSERT_EQ (writer.writeBinary (p.string(), blob), 0);
}
} // namespace

TEST (KeyframeImageCheck, SizesTypesAndIntrinsics)
{
  const auto cloud = organizedFrame();
  const plc::PinholeIntrinsics k{60.0, 60.0, 31.5, 23.5};
  std::string problem;
  EXPECT_TRUE (plc::checkKeyframeImage (*cloud, cv::Mat(), k, &problem))
      << "no image is fine";
  EXPECT_TRUE (plc::checkKeyframeImage (
      *cloud, cv::Mat (48, 64, CV_8UC3, cv::Scalar::all (9)), k, &problem));
  EXPECT_TRUE (problem.empty());

  EXPECT_FALSE (
      plc::checkKeyframeImage (*cloud, cv::Mat (24, 32, CV_8UC3), k, &problem));
  EXPECT_NE (problem.find ("32x24"), std::string::npos) << problem;
  EXPECT_NE (problem.find ("64x48"), std::string::npos) << problem;

  EXPECT_FALSE (
      plc::checkKeyframeImage (*cloud, cv::Mat (48, 64, CV_8UC1), k, &problem));
  EXPECT_NE (problem.find ("not 8-bit BGR"), std::string::npos) << problem;
  EXPECT_FALSE (
      plc::checkKeyframeImage (*cloud, cv::Mat (48, 64, CV_16UC3), k, &problem));

  EXPECT_FALSE (plc::checkKeyframeImage (
      *cloud, cv::Mat (48, 64, CV_8UC3), plc::PinholeIntrinsics(), &problem));
  EXPECT_NE (problem.find ("intrinsics"), std::string::npos) << problem;

  // A sparse cloud has no pixel grid: any image size goes with it.
  pcl::PointCloud<pcl::PointXYZRGBL> sparse;
  sparse.push_back (cloud->at (10, 10));
  EXPECT_TRUE (plc::checkKeyframeImage (sparse, cv::Mat (24, 32, CV_8UC3), k, &problem))
      << problem;
}

TEST (KeyframeImageCheck, ClusteringRefusesAMismatchedImageAndKeepsWorkingAfterwards)
{
  const auto cloud = organizedFrame();
  plc::KeyframeClustering<pcl::PointXYZRGBL> kc;
  kc.setInputCloud (cloud);
  kc.setIndices (gridFeatures());
  const plc::PinholeIntrinsics k{60.0, 60.0, 31.5, 23.5};
  std::vector<pcl::PointIndices> clusters;

  kc.setImage (cv::Mat (24, 32, CV_8UC3, cv::Scalar::all (100)), k);
  kc.extract (clusters);
  EXPECT_TRUE (clusters.empty()) << "a half-size image describes the wrong pixels";

  kc.setImage (cv::Mat (48, 64, CV_8UC1, cv::Scalar::all (100)), k);
  kc.extract (clusters);
  EXPECT_TRUE (clusters.empty()) << "a grey image is not what the histograms read";

  cv::Mat bgr (48, 64, CV_8UC3);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      const auto& p = cloud->at (u, v);
      bgr.at<cv::Vec3b> (v, u) = cv::Vec3b (p.b, p.g, p.r);
    }
  kc.setImage (bgr, k);
  kc.extract (clusters);
  ASSERT_GE (clusters.size(), 2u) << "two planes of different colour and depth";
  EXPECT_EQ (kc.getAppearanceSource(), plc::AppearanceSource::Image);
}

TEST (KeyframeImageCheck, KeyframeAppNamesTheImageAndBothSizes)
{
  const auto dir = plc_test::tempDir ("kf_image_size");
  const auto pcd = dir / "frame.pcd";
  ASSERT_EQ (pcl::io::savePCDFileBinary (pcd.string(), *organizedFrame()), 0);
  const auto small = dir / "small.png";
  ASSERT_TRUE (
      cv::imwrite (small.string(), cv::Mat (24, 32, CV_8UC3, cv::Scalar (10, 20, 30))));
  const auto log = dir / "log.txt";
  EXPECT_NE (plc_test::runApp ("pcl_live_cluster_keyframe",
                               pcd.string() + " " + (dir / "out.pcd").string() +
                                   " -image " + small.string() +
                                   " -intrinsics 60,60,31.5,23.5",
                               log),
             0);
  const std::string text = plc_test::readFile (log);
  EXPECT_NE (text.find ("small.png"), std::string::npos) << text;
  EXPECT_NE (text.find ("32x24"), std::string::npos) << text;
  EXPECT_NE (text.find ("64x48"), std::string::npos) << text;
  EXPECT_FALSE (fs::exists (dir / "out.pcd"));
  fs::remove_all (dir);
}

TEST (KeyframePointType, FieldsOfTheWrongTypeAreRefusedNotZeroed)
{
  const auto dir = plc_test::tempDir ("kf_point_type");
  struct Case {
    std::string name, fields, sizes, types, rows, expect;
  };
  const std::vector<Case> bad = {
      {"double_xyz.pcd",
       "x y z",
       "8 8 8",
       "F F F",
       "0.5 0.25 1\n-0.5 0.25 2\n",
       "field 'x' is TYPE F, SIZE 8"},
      {"int_xyz.pcd",
       "x y z",
       "4 4 4",
       "I I I",
       "1 2 3\n4 5 6\n",
       "field 'x' is TYPE I, SIZE 4"},
      {"short_label.pcd",
       "x y z label",
       "4 4 4 2",
       "F F F U",
       "0.5 0.25 1 7\n-0.5 0.25 2 8\n",
       "field 'label' is TYPE U, SIZE 2"},
      {"byte_rgb.pcd",
       "x y z rgb",
       "4 4 4 1",
       "F F F U",
       "0.5 0.25 1 7\n-0.5 0.25 2 8\n",
       "field 'rgb'"},
      {"float_rgba.pcd",
       "x y z rgba",
       "4 4 4 4",
       "F F F F",
       "0.5 0.25 1 7\n-0.5 0.25 2 8\n",
       "field 'rgba'"},
  };
  for (const auto& c : bad) {
    const auto p = dir / c.name;
    writeText (p, pcdText (c.fields, c.sizes, c.types, c.rows));
    pcl::PointCloud<pcl::PointXYZRGBL> cloud;
    plc::KeyframeFileInfo info;
    std::string error;
    EXPECT_FALSE (plc::loadKeyframePCD (p.string(), cloud, info, error)) << c.name;
    EXPECT_NE (error.find (c.name), std::string::npos) << error;
    EXPECT_NE (error.find (c.expect), std::string::npos) << error;
    const auto log = dir / "log.txt";
    EXPECT_NE (plc_test::runApp ("pcl_live_cluster_keyframe",
                                 p.string() + " " + (dir / "out.pcd").string(),
                                 log),
               0)
        << c.name;
    EXPECT_NE (plc_test::readFile (log).find (c.expect), std::string::npos)
        << plc_test::readFile (log);
  }

  // Both ways PCL writes colour load it: float-packed rgb and uint32 rgba.
  const std::uint32_t packed = (255u << 24) | (200u << 16) | (100u << 8) | 50u;
  for (const auto& [name, type] :
       {std::make_pair (std::string ("rgb"), pcl::PCLPointField::FLOAT32),
        std::make_pair (std::string ("rgba"), pcl::PCLPointField::UINT32)}) {
    const auto p = dir / ("colour_" + name + ".pcd");
    writeColourPcd (p, name, type, packed);
    pcl::PointCloud<pcl::PointXYZRGBL> cloud;
    plc::KeyframeFileInfo info;
    std::string error;
    ASSERT_TRUE (plc::loadKeyframePCD (p.string(), cloud, info, error))
        << name << ": " << error;
    ASSERT_EQ (cloud.size(), 2u);
    EXPECT_TRUE (info.has_colour);
    EXPECT_EQ (cloud[1].r, 200) << name;
    EXPECT_EQ (cloud[1].g, 100) << name;
    EXPECT_EQ (cloud[1].b, 50) << name;
    EXPECT_EQ (cloud[1].label, 12u) << name;
    EXPECT_FLOAT_EQ (cloud[1].z, 2.0f);
  }
  fs::remove_all (dir);
}
