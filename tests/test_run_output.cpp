// The run output reader/writer (io/run_output.h): what pcl_live_cluster_sequence
// writes into its output folder, read back by the evaluation, render and bench.
#include "test_support.h"
#include <pcl_live_cluster/io/run_output.h>

#include <fstream>

namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace {
void
writeText (const fs::path& path, const std::string& text)
{
  std::ofstream out (path);
  out << text;
}

/** \a read on \a path fails with a message naming the file and \a where. */
template <typename Read>
void
expectRefused (Read read, const fs::path& path, const std::string& where)
{
  std::string error;
  EXPECT_FALSE (read (path.string(), &error)) << path;
  EXPECT_NE (error.find (path.string() + where), std::string::npos)
      << "expected '" << path.string() + where << "' in: " << error;
}
} // namespace

TEST (RunOutput, MapFeaturesRoundTripInTheSequenceProgramsFormat)
{
  const fs::path dir = plc_test::tempDir ("run_output_map");
  const std::vector<plc::MapFeatureRow> rows = {
      {7, Eigen::Vector3d (0.123456789012, -1.5, 2.0), 3},
      {18446744073709551615ull, Eigen::Vector3d (1e-7, 0.0, 123.25), 0}};
  std::string error;
  ASSERT_TRUE (
      plc::writeMapFeatures ((dir / "map_features.csv").string(), rows, &error))
      << error;
  // Nine significant digits, as the app has always written them.
  EXPECT_EQ (plc_test::readFile (dir / "map_features.csv"),
             "feature_id,x,y,z,cluster\n7,0.123456789,-1.5,2,3\n"
             "18446744073709551615,1e-07,0,123.25,0\n");
  std::vector<plc::MapFeatureRow> back;
  ASSERT_TRUE (plc::readMapFeatures ((dir / "map_features.csv").string(), back, &error))
      << error;
  ASSERT_EQ (back.size(), 2u);
  EXPECT_EQ (back[0].id, 7u);
  EXPECT_NEAR (back[0].position.x(), 0.123456789, 1e-12);
  EXPECT_EQ (back[0].position.y(), -1.5);
  EXPECT_EQ (back[0].cluster, 3u);
  EXPECT_EQ (back[1].id, 18446744073709551615ull); // above 2^53: not via a double
  EXPECT_EQ (back[1].position.z(), 123.25);
  EXPECT_EQ (back[1].cluster, 0u);
}

TEST (RunOutput, KeyframeLabelsRoundTripInNameOrder)
{
  const fs::path dir = plc_test::tempDir ("run_output_keyframes");
  fs::create_directories (dir / "keyframes");
  const plc::KeyframeLabels a{{5, 6, 7}, {0, -1, 2}}, b{{9}, {4}};
  std::string error;
  // Written out of order: read back by name.
  ASSERT_TRUE (plc::writeKeyframeLabels ((dir / "keyframes" / "kf1.csv").string(), b));
  ASSERT_TRUE (plc::writeKeyframeLabels ((dir / "keyframes" / "kf0.csv").string(), a));
  writeText (dir / "keyframes" / "notes.txt", "not a keyframe");
  EXPECT_EQ (plc_test::readFile (dir / "keyframes" / "kf0.csv"),
             "feature_id,cluster\n5,0\n6,-1\n7,2\n");
  std::vector<plc::KeyframeLabels> back;
  ASSERT_TRUE (plc::readKeyframeLabelsFolder (dir.string(), back, &error)) << error;
  ASSERT_EQ (back.size(), 2u);
  EXPECT_EQ (back[0].ids, a.ids);
  EXPECT_EQ (back[0].labels, a.labels);
  EXPECT_EQ (back[1].ids, b.ids);
  EXPECT_EQ (back[1].labels, b.labels);
  // A folder without keyframes/ has none.
  EXPECT_TRUE (plc::readKeyframeLabelsFolder ((dir / "keyframes").string(), back));
  EXPECT_TRUE (back.empty());
  // Ids and labels of different lengths are refused before anything is written.
  EXPECT_FALSE (plc::writeKeyframeLabels (
      (dir / "keyframes" / "bad.csv").string(), {{1, 2}, {0}}, &error));
  EXPECT_NE (error.find ("2 ids but 1 labels"), std::string::npos) << error;
  EXPECT_FALSE (fs::exists (dir / "keyframes" / "bad.csv"));
}

TEST (RunOutput, WriterRowsRoundTripAndAResumedRunAddsRows)
{
  const fs::path dir = plc_test::tempDir ("run_output_writer");
  std::string error;
  {
    plc::RunOutputWriter w;
    ASSERT_TRUE (w.open (dir.string(), false, true, &error)) << error;
    w.addKeyframe (0, 300, 4, 12.5);
    plc::TimingRow g;
    g.keyframes = 1;
    g.features = 250;
    g.edges = 1000;
    g.clusters = 5;
    g.ms = 3.25;
    g.graph_ms = 0.5;
    g.stability = 0.875;
    g.index = 99; // ignored: the writer numbers the global rows
    w.addGlobal (g);
    plc::TrajectoryRow t;
    t.keyframe = 0;
    t.frame = "frame-000300";
    t.centre = Eigen::Vector3f (0.1f, 0.2f, 0.3f);
    t.orientation = Eigen::Quaternionf (0.5f, 0.5f, -0.5f, 0.5f);
    w.addTrajectory (t);
    plc::FrontendRow f;
    f.keyframe = 0;
    f.frame = "frame-000000";
    f.features = 300;
    f.depth_valid_pct = 97;
    f.tracks_in = 1;
    f.corners_near_tracks = 12;
    w.addFrontend (f);
  }
  EXPECT_EQ (plc_test::readFile (dir / "timings.csv"),
             "type,index,keyframes,features,edges,clusters,ms,graph_ms,stability\n"
             "keyframe,0,1,300,,4,12.5,,\nglobal,0,1,250,1000,5,3.25,0.5,0.875\n");
  EXPECT_EQ (plc_test::readFile (dir / "trajectory.csv"),
             "keyframe,frame,tx,ty,tz,qw,qx,qy,qz\n0,frame-000300,0.100000001,"
             "0.200000003,0.300000012,0.5,0.5,-0.5,0.5\n");
  {
    std::vector<plc::TrajectoryRow> rows;
    ASSERT_TRUE (
        plc::readTrajectoryRows ((dir / "trajectory.csv").string(), rows, &error))
        << error;
    ASSERT_EQ (rows.size(), 1u);
    EXPECT_EQ (rows[0].frame, "frame-000300");
    EXPECT_FLOAT_EQ (rows[0].centre.y(), 0.2f);
    // A file of before the frame column is still read.
    writeText (dir / "tr_old.csv", "keyframe,tx,ty,tz,qw,qx,qy,qz\n3,1,2,3,1,0,0,0\n");
    ASSERT_TRUE (plc::readTrajectoryRows ((dir / "tr_old.csv").string(), rows, &error))
        << error;
    ASSERT_EQ (rows.size(), 1u);
    EXPECT_EQ (rows[0].keyframe, 3u);
    EXPECT_TRUE (rows[0].frame.empty());
    EXPECT_FLOAT_EQ (rows[0].centre.z(), 3.0f);
  }
  {
    // A resumed run appends and continues the global index.
    plc::RunOutputWriter w;
    ASSERT_TRUE (w.open (dir.string(), true, true, &error)) << error;
    w.addKeyframe (1, 280, 3, 11.0);
    plc::TimingRow g;
    g.keyframes = 2;
    w.addGlobal (g);
  }
  std::vector<plc::TimingRow> timings;
  ASSERT_TRUE (plc::readTimings ((dir / "timings.csv").string(), timings, &error))
      << error;
  ASSERT_EQ (timings.size(), 4u);
  EXPECT_EQ (timings[0].type, plc::TimingRow::Type::Keyframe);
  EXPECT_EQ (timings[0].features, 300u);
  EXPECT_EQ (timings[0].clusters, 4u);
  EXPECT_EQ (timings[0].ms, 12.5);
  EXPECT_EQ (timings[1].type, plc::TimingRow::Type::Global);
  EXPECT_EQ (timings[1].edges, 1000u);
  EXPECT_EQ (timings[1].graph_ms, 0.5);
  EXPECT_EQ (timings[1].stability, 0.875);
  EXPECT_EQ (timings[2].index, 1u);
  EXPECT_EQ (timings[3].type, plc::TimingRow::Type::Global);
  EXPECT_EQ (timings[3].index, 1u);
  EXPECT_EQ (timings[3].keyframes, 2u);
  EXPECT_EQ (plc::countGlobalTimingRows ((dir / "timings.csv").string()), 2u);

  std::vector<plc::TrajectoryRow> poses;
  ASSERT_TRUE (
      plc::readTrajectoryRows ((dir / "trajectory.csv").string(), poses, &error))
      << error;
  ASSERT_EQ (poses.size(), 1u);
  EXPECT_EQ (poses[0].centre, Eigen::Vector3f (0.1f, 0.2f, 0.3f));
  EXPECT_EQ (poses[0].orientation.coeffs(),
             Eigen::Quaternionf (0.5f, 0.5f, -0.5f, 0.5f).coeffs());

  std::vector<plc::FrontendRow> frontend;
  ASSERT_TRUE (plc::readFrontend ((dir / "frontend.csv").string(), frontend, &error))
      << error;
  ASSERT_EQ (frontend.size(), 1u);
  EXPECT_EQ (frontend[0].frame, "frame-000000");
  EXPECT_EQ (frontend[0].features, 300u);
  EXPECT_EQ (frontend[0].depth_valid_pct, 97);
  EXPECT_EQ (frontend[0].tracks_in, 1u);
  EXPECT_EQ (frontend[0].corners_near_tracks, 12u);

  // No frontend.csv unless asked; a folder that is not there cannot be written.
  const fs::path other = plc_test::tempDir ("run_output_writer_sparse");
  {
    plc::RunOutputWriter w;
    ASSERT_TRUE (w.open (other.string(), false, false, &error)) << error;
  }
  EXPECT_FALSE (fs::exists (other / "frontend.csv"));
  plc::RunOutputWriter w;
  EXPECT_FALSE (w.open ((other / "missing").string(), false, false, &error));
  EXPECT_NE (
      error.find ((other / "missing" / "timings.csv").string() + ": cannot write"),
      std::string::npos)
      << error;
  EXPECT_FALSE (plc::writeMapFeatures (
      (other / "missing" / "map_features.csv").string(), {}, &error));
  EXPECT_NE (error.find ("map_features.csv: cannot write"), std::string::npos) << error;
}

TEST (RunOutput, HalfAGlobalRowOfAKilledRunIsNotCounted)
{
  const fs::path dir = plc_test::tempDir ("run_output_killed");
  writeText (dir / "timings.csv",
             "type,index,keyframes,features,edges,clusters,ms,graph_ms,stability\n"
             "global,0,1,4,2,2,1,0.1,1\nglobal,1,2,4,2,2,1,0.1,0.5\nglob");
  EXPECT_EQ (plc::countGlobalTimingRows ((dir / "timings.csv").string()), 2u);
  EXPECT_EQ (plc::countGlobalTimingRows ((dir / "none.csv").string()), 0u);
}

TEST (RunOutput, BadFilesAreRefusedWithTheFileAndLine)
{
  const fs::path dir = plc_test::tempDir ("run_output_bad");
  const auto map = [] (const std::string& p, std::string* e) {
    std::vector<plc::MapFeatureRow> rows;
    return plc::readMapFeatures (p, rows, e);
  };
  const auto keyframe = [] (const std::string& p, std::string* e) {
    plc::KeyframeLabels kf;
    return plc::readKeyframeLabels (p, kf, e);
  };
  const auto timings = [] (const std::string& p, std::string* e) {
    std::vector<plc::TimingRow> rows;
    return plc::readTimings (p, rows, e);
  };
  const auto trajectory = [] (const std::string& p, std::string* e) {
    std::vector<plc::TrajectoryRow> rows;
    return plc::readTrajectoryRows (p, rows, e);
  };
  const auto frontend = [] (const std::string& p, std::string* e) {
    std::vector<plc::FrontendRow> rows;
    return plc::readFrontend (p, rows, e);
  };
  const std::string frontend_header =
      "keyframe,frame,features,depth_valid_pct,tracks_in,lost_flow,lost_border,lost_"
      "depth,lost_reprojection,lost_3d,detection_wanted,detected,corners,corners_no_"
      "depth,corners_depth_step,corners_near_tracks\n";
  const std::string timings_header =
      "type,index,keyframes,features,edges,clusters,ms,graph_ms,stability\n";

  // Missing.
  expectRefused (map, dir / "none.csv", ": cannot open");
  expectRefused (keyframe, dir / "none.csv", ": cannot open");
  expectRefused (timings, dir / "none.csv", ": cannot open");
  expectRefused (trajectory, dir / "none.csv", ": cannot open");
  expectRefused (frontend, dir / "none.csv", ": cannot open");

  // Empty, or another file's header.
  writeText (dir / "empty.csv", "");
  expectRefused (map, dir / "empty.csv", ":1: expected the header feature_id,x,y,z");
  writeText (dir / "other.csv", "feature_id,cluster\n1,2\n");
  expectRefused (map, dir / "other.csv", ":1:");
  expectRefused (timings, dir / "other.csv", ":1:");

  // Truncated: a row cut short.
  writeText (dir / "map_cut.csv", "feature_id,x,y,z,cluster\n1,0,0,0,1\n2,0.5,0.");
  expectRefused (map, dir / "map_cut.csv", ":3: expected feature_id,x,y,z,cluster");
  writeText (dir / "kf_cut.csv", "feature_id,cluster\n1,0\n2,1\n3");
  expectRefused (keyframe, dir / "kf_cut.csv", ":4:");
  writeText (dir / "t_cut.csv",
             timings_header + "keyframe,0,1,300,,4,12.5,,\nglobal,0,1");
  expectRefused (timings, dir / "t_cut.csv", ":3:");
  writeText (dir / "tr_cut.csv", "keyframe,tx,ty,tz,qw,qx,qy,qz\n0,1,2,3,1,0,0");
  expectRefused (trajectory, dir / "tr_cut.csv", ":2:");
  writeText (dir / "f_cut.csv", frontend_header + "0,frame-0,300,97,0,0,0,0,0,0,0,300");
  expectRefused (frontend, dir / "f_cut.csv", ":2:");

  // A bad number.
  writeText (dir / "map_nan.csv", "feature_id,x,y,z,cluster\n1,0,nan,0,1\n");
  expectRefused (map, dir / "map_nan.csv", ":2:");
  writeText (dir / "map_id.csv", "feature_id,x,y,z,cluster\n-1,0,0,0,1\n");
  expectRefused (map, dir / "map_id.csv", ":2:");
  writeText (dir / "kf_label.csv", "feature_id,cluster\n1,0\n2,1.5\n");
  expectRefused (keyframe, dir / "kf_label.csv", ":3: expected feature_id,cluster");
  writeText (dir / "t_ms.csv", timings_header + "keyframe,0,1,300,,4,fast,,\n");
  expectRefused (timings, dir / "t_ms.csv", ":2:");
  // A keyframe row has no graph: an edge count there is not a timings.csv row.
  writeText (dir / "t_edges.csv", timings_header + "keyframe,0,1,300,7,4,12.5,,\n");
  expectRefused (timings, dir / "t_edges.csv", ":2:");
  writeText (dir / "t_type.csv", timings_header + "local,0,1,300,,4,12.5,,\n");
  expectRefused (timings, dir / "t_type.csv", ":2:");
  writeText (dir / "tr_bad.csv", "keyframe,tx,ty,tz,qw,qx,qy,qz\n0,1,2,3,1,0,0,x\n");
  expectRefused (trajectory, dir / "tr_bad.csv", ":2:");
  writeText (dir / "f_bad.csv",
             frontend_header + "0,frame-0,300,97,0,0,0,0,0,0,0,300,1,2,3,-4\n");
  expectRefused (frontend, dir / "f_bad.csv", ":2:");

  // A keyframe file that is bad makes the whole folder unreadable, naming it.
  fs::create_directories (dir / "run" / "keyframes");
  writeText (dir / "run" / "keyframes" / "a.csv", "feature_id,cluster\n1,0\n");
  writeText (dir / "run" / "keyframes" / "b.csv", "feature_id,cluster\n1,zero\n");
  std::vector<plc::KeyframeLabels> kfs;
  std::string error;
  EXPECT_FALSE (plc::readKeyframeLabelsFolder ((dir / "run").string(), kfs, &error));
  EXPECT_NE (error.find ("b.csv:2:"), std::string::npos) << error;
  // Files edited on Windows (CRLF) read as the same rows.
  writeText (dir / "crlf.csv", "feature_id,cluster\r\n1,0\r\n");
  plc::KeyframeLabels kf;
  EXPECT_TRUE (plc::readKeyframeLabels ((dir / "crlf.csv").string(), kf, &error))
      << error;
  EXPECT_EQ (kf.labels, std::vector<int> ({0}));
}
