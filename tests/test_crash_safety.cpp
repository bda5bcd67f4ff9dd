// Crash safety and determinism of the sequence app: SIGKILL at random points
// of a run with -state, restart, and the final map equals an uninterrupted
// run's; the same input gives byte-identical outputs across runs and thread
// counts on the real kitchen sequence.
#include <pcl/io/pcd_io.h>

#include "test_support.h"
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <random>
#include <thread>

namespace fs = std::filesystem;

namespace {
// Starts `sh -c cmd` in its own process group; returns the pid.
pid_t
spawn (const std::string& cmd)
{
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid (0, 0);
    execl ("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*> (nullptr));
    _exit (127);
  }
  setpgid (pid, pid);
  return pid;
}

// A folder of sparse keyframe PCDs: three objects seen by a moving camera.
fs::path
writeKeyframes (const fs::path& dir, int count)
{
  fs::create_directories (dir);
  std::mt19937 rng (3);
  std::normal_distribution<float> blob (0.0f, 0.03f), noise (0.0f, 0.002f);
  std::uniform_real_distribution<float> u (0.0f, 1.0f);
  std::vector<Eigen::Vector3f> positions;
  for (int o = 0; o < 3; ++o)
    for (int k = 0; k < 60; ++k)
      positions.emplace_back (
          -0.4f + 0.4f * o + blob (rng), blob (rng), 2.0f + blob (rng));
  for (int f = 0; f < count; ++f) {
    pcl::PointCloud<pcl::PointXYZRGBL> cloud;
    for (std::size_t i = 0; i < positions.size(); ++i) {
      if (u (rng) > 0.7f)
        continue;
      pcl::PointXYZRGBL p;
      p.getVector3fMap() =
          positions[i] + Eigen::Vector3f (noise (rng), noise (rng), noise (rng));
      p.r = static_cast<std::uint8_t> (60 + 80 * (i / 60));
      p.g = 100;
      p.b = static_cast<std::uint8_t> (220 - 80 * (i / 60));
      p.label = static_cast<std::uint32_t> (i);
      cloud.push_back (p);
    }
    cloud.sensor_origin_ = Eigen::Vector4f (-0.3f + 0.04f * f, 0.0f, 0.0f, 1.0f);
    char name[32];
    std::snprintf (name, sizeof (name), "kf-%04d.pcd", f);
    pcl::io::savePCDFileBinary ((dir / name).string(), cloud);
  }
  return dir;
}
} // namespace

TEST (CrashSafety, SigkillAtRandomPointsThenResumeEqualsAnUninterruptedRun)
{
  const fs::path dir = plc_test::tempDir ("crash");
  const fs::path in = writeKeyframes (dir / "in", 16);
  const std::string app = plc_test::appDir() + "/pcl_live_cluster_sequence ";
  ASSERT_EQ (std::system ((app + in.string() + " -o " + (dir / "whole").string() +
                           " > /dev/null 2>&1")
                              .c_str()),
             0);

  const std::string ckpt = (dir / "state.ckpt").string();
  const std::string cmd = app + in.string() + " -o " + (dir / "killed").string() +
                          " -state " + ckpt + " > " + (dir / "log").string() + " 2>&1";
  // Each kill comes at a random moment after the run wrote a new checkpoint
  // (a fixed delay from the start would, on a loaded machine, kill every run
  // while it still loads its libraries, leaving nothing to resume).
  std::mt19937 rng (7);
  std::uniform_int_distribution<int> delay_ms (0, 40);
  int kills = 0, finished_early = 0;
  for (int attempt = 0; attempt < 12; ++attempt) {
    std::error_code ec;
    const auto before =
        fs::exists (ckpt) ? fs::last_write_time (ckpt, ec) : fs::file_time_type::min();
    const pid_t pid = spawn (cmd);
    int status = 0;
    bool exited = false;
    for (int wait = 0; wait < 12000 && !exited; ++wait) {
      if (fs::exists (ckpt, ec) && fs::last_write_time (ckpt, ec) != before && !ec)
        break;
      exited = waitpid (pid, &status, WNOHANG) == pid;
      std::this_thread::sleep_for (std::chrono::milliseconds (5));
    }
    if (!exited)
      std::this_thread::sleep_for (std::chrono::milliseconds (delay_ms (rng)));
    if (!exited && waitpid (pid, &status, WNOHANG) == 0) {
      kill (-pid, SIGKILL);
      waitpid (pid, &status, 0);
      ++kills;
    }
    else {
      ASSERT_TRUE (WIFEXITED (status) && WEXITSTATUS (status) == 0)
          << plc_test::readFile (dir / "log");
      ++finished_early;
      break;
    }
    // Whatever the moment of the kill, the checkpoint is complete or absent:
    // the restart below would refuse a torn one with an error.
  }
  EXPECT_GT (kills, 0) << "the kills must hit running processes";
  ASSERT_TRUE (fs::exists (ckpt))
      << "no kill came after the first checkpoint: nothing to resume";
  // Let the last restart run to the end.
  ASSERT_EQ (std::system (cmd.c_str()), 0) << plc_test::readFile (dir / "log");
  // It resumed: it says so and clusters only the keyframes the state lacks.
  const std::string log = plc_test::readFile (dir / "log");
  const std::size_t done_at = log.find (" keyframes already done");
  ASSERT_NE (done_at, std::string::npos) << log;
  const std::size_t number_at = log.rfind (' ', done_at - 1) + 1;
  const int done = std::stoi (log.substr (number_at, done_at - number_at));
  EXPECT_GE (done, 1) << log;
  std::size_t clustered = 0;
  for (std::size_t at = log.find ("[keyframe "); at != std::string::npos;
       at = log.find ("[keyframe ", at + 1))
    ++clustered;
  EXPECT_EQ (static_cast<int> (clustered), 16 - done) << log;
  EXPECT_EQ (plc_test::readFile (dir / "whole" / "map.pcd"),
             plc_test::readFile (dir / "killed" / "map.pcd"))
      << "after " << kills
      << " kills the final map differs from an uninterrupted run's";
  EXPECT_EQ (plc_test::readFile (dir / "whole" / "map_features.csv"),
             plc_test::readFile (dir / "killed" / "map_features.csv"));
  std::cout << kills << " kills, " << finished_early
            << " runs finished before their kill" << std::endl;
}

TEST (Determinism, KitchenOutputsAreByteIdenticalAcrossRunsAndThreadCounts)
{
  PLC_REQUIRE_SHARED_DATA (kitchen, "7scenes-kitchen");
  const fs::path dir = plc_test::tempDir ("determinism");
  const std::string app =
      plc_test::appDir() + "/pcl_live_cluster_sequence " + kitchen + " -o ";
  for (const char* run : {"a -te 1", "b -te 1", "c -te 2", "d -te 4"}) {
    const std::string name (run, 1);
    ASSERT_EQ (std::system ((app + (dir / name).string() + std::string (run + 1) +
                             " > /dev/null 2>&1")
                                .c_str()),
               0);
  }
  for (const char* name : {"b", "c", "d"}) {
    EXPECT_EQ (plc_test::readFile (dir / "a" / "map.pcd"),
               plc_test::readFile (dir / name / "map.pcd"))
        << name;
    EXPECT_EQ (plc_test::readFile (dir / "a" / "map_features.csv"),
               plc_test::readFile (dir / name / "map_features.csv"))
        << name;
    std::size_t keyframes = 0;
    for (const auto& e : fs::directory_iterator (dir / "a" / "keyframes")) {
      EXPECT_EQ (plc_test::readFile (e.path()),
                 plc_test::readFile (dir / name / "keyframes" / e.path().filename()))
          << name << " " << e.path().filename();
      ++keyframes;
    }
    EXPECT_EQ (keyframes, 7u) << "the kitchen has 7 keyframes";
    EXPECT_EQ (static_cast<std::size_t> (
                   std::distance (fs::directory_iterator (dir / name / "keyframes"),
                                  fs::directory_iterator())),
               keyframes)
        << name;
  }
  EXPECT_GT (fs::file_size (dir / "a" / "map.pcd"), 1000u);
}
