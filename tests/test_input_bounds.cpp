// Bad input is refused at once: every file input of the README's bad-input
// table and every input of fuzz/regressions/ is refused (or, for the rows that
// only warn, accepted) within 1 s of CPU time and 64 MB of peak memory above the
// baseline of the process that loads it (issue 18: a 281-byte PCD took 25 s
// and 5.5 GB before it was refused).
//
// Each case runs in a child forked from this single-threaded process, so that
// its peak resident size (getrusage ru_maxrss, which only grows) is its own:
// the child reads its baseline first, loads, reads the peak again and sends
// both, with its CPU time (not wall time: the machines are shared), through a
// pipe. The parent kills a child that runs
// for more than 20 s or grows past 1 GB, so that a regression fails the test
// instead of the machine.
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <gtest/gtest-spi.h>

#include <opencv2/imgcodecs.hpp>

#include "../fuzz/fuzz_targets.h"
#include "test_support.h"
#include <pcl_live_cluster/frontend/rgbd_sequence.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <ctime>
#include <functional>
#include <set>
#include <thread>

namespace fs = std::filesystem;
namespace plc = pcl::live_cluster;

namespace {
constexpr double kMaxSeconds = 1.0;
constexpr long kMaxPeakKb = 64 * 1024;

enum class Expect { Refused, Accepted };

struct Case {
  std::string what; // the README row (or the regression file)
  Expect expect;
  std::string phrase;                      // the refusal must say this ("" = anything)
  std::function<bool (std::string&)> load; // true = accepted; error on refusal
};

// What a child sends back.
struct Report {
  int accepted;
  double seconds;
  long peak_kb; // ru_maxrss growth over the child's baseline
  char error[768];
};

long
maxRssKb ()
{
  rusage u{};
  ::getrusage (RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

/** CPU time of this process, all its threads: what a load costs, whatever
 * else the machine runs. */
double
cpuSeconds ()
{
  timespec t{};
  ::clock_gettime (CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double> (t.tv_sec) + 1e-9 * static_cast<double> (t.tv_nsec);
}

long
currentRssKb (pid_t pid)
{
  std::ifstream in ("/proc/" + std::to_string (pid) + "/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * (::sysconf (_SC_PAGESIZE) / 1024);
}

std::size_t
threadsOfThisProcess ()
{
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator ("/proc/self/task"))
    ++n;
  return n;
}

void
runBounded (const Case& c, Report* report = nullptr)
{
  SCOPED_TRACE (c.what);
  // fork () copies only the calling thread: a lock held by another would stay
  // held in the child.
  ASSERT_EQ (threadsOfThisProcess(), 1u)
      << "the cases must be forked from a single-threaded process";
  int fds[2];
  ASSERT_EQ (::pipe (fds), 0);
  std::fflush (nullptr);
  const pid_t pid = ::fork();
  ASSERT_GE (pid, 0);
  if (pid == 0) {
    ::close (fds[0]);
    pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
    Report r{};
    std::string error;
    const long base = maxRssKb();
    const double t0 = cpuSeconds();
    r.accepted = c.load (error) ? 1 : 0;
    r.seconds = cpuSeconds() - t0;
    r.peak_kb = maxRssKb() - base;
    std::strncpy (r.error, error.c_str(), sizeof (r.error) - 1);
    const bool sent =
        ::write (fds[1], &r, sizeof (r)) == static_cast<ssize_t> (sizeof (r));
    ::_exit (sent ? 0 : 3); // no atexit handlers: the parent's state is not ours
  }
  ::close (fds[1]);
  int status = 0;
  std::string killed;
  const auto start = std::chrono::steady_clock::now();
  while (::waitpid (pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds (20))
      killed = "still running after 20 s";
    else if (currentRssKb (pid) > 1024 * 1024)
      killed = "resident size above 1 GB";
    if (!killed.empty()) {
      ::kill (pid, SIGKILL);
      ::waitpid (pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for (std::chrono::milliseconds (2));
  }
  Report r{};
  const ssize_t got = ::read (fds[0], &r, sizeof (r));
  ::close (fds[0]);
  ASSERT_TRUE (killed.empty()) << c.what << ": killed, " << killed;
  ASSERT_TRUE (WIFEXITED (status) && WEXITSTATUS (status) == 0 &&
               got == static_cast<ssize_t> (sizeof (r)))
      << c.what << ": the child crashed (status " << status << ")";
  if (report)
    *report = r;
  std::printf ("%-8s %6.3f s CPU %6ld kB  %s%s%s\n",
               r.accepted ? "accepted" : "refused",
               r.seconds,
               r.peak_kb,
               c.what.c_str(),
               r.error[0] ? ": " : "",
               r.error);
  if (c.expect == Expect::Refused) {
    EXPECT_EQ (r.accepted, 0) << c.what << ": accepted";
    EXPECT_NE (std::string (r.error).find (c.phrase), std::string::npos)
        << c.what << ": " << r.error;
  }
  else
    EXPECT_EQ (r.accepted, 1) << c.what << ": refused: " << r.error;
  EXPECT_LE (r.seconds, kMaxSeconds) << c.what;
  EXPECT_LE (r.peak_kb, kMaxPeakKb)
      << c.what << ": peak resident size grew by " << r.peak_kb << " kB";
}

void
writeBytes (const fs::path& p, const std::string& bytes)
{
  std::ofstream (p, std::ios::binary) << bytes;
}

std::function<bool (std::string&)>
keyframe (const fs::path& p)
{
  return [p] (std::string& error) {
    pcl::PointCloud<pcl::PointXYZRGBL> cloud;
    plc::KeyframeFileInfo info;
    return plc::loadKeyframePCD (p.string(), cloud, info, error);
  };
}

std::function<bool (std::string&)>
abcGraph (const fs::path& p)
{
  return [p] (std::string& error) {
    plc::AbcGraph g;
    return plc::readAbcGraph (p.string(), g, error);
  };
}

std::function<bool (std::string&)>
checkpoint (const fs::path& p)
{
  return [p] (std::string& error) {
    plc::CooccurrenceAccumulator acc;
    return acc.load (p.string(), &error);
  };
}

std::function<bool (std::string&)>
liveState (const fs::path& p)
{
  return [p] (std::string& error) {
    plc::LiveClustering<pcl::PointXYZRGBL> live;
    return live.loadState (p.string(), &error);
  };
}

// Accepted when the folder opens and every frame reads.
std::function<bool (std::string&)>
rgbdFolder (const fs::path& dir)
{
  return [dir] (std::string& error) {
    const auto seq = plc::RgbdSequence::open (dir.string(), &error);
    if (!seq)
      return false;
    plc::RgbdFrame frame;
    for (std::size_t i = 0; i < seq->size(); ++i)
      if (!seq->read (i, frame, &error))
        return false;
    return true;
  };
}

std::string
pcdHeader (const std::string& fields,
           const std::string& size,
           const std::string& type,
           int points,
           const std::string& data,
           const std::string& viewpoint = "0 0 0 1 0 0 0")
{
  std::string count;
  for (std::size_t i = 0, n = std::count (fields.begin(), fields.end(), ' ') + 1; i < n;
       ++i)
    count += i ? " 1" : "1";
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " +
         type + "\nCOUNT " + count + "\nWIDTH " + std::to_string (points) +
         "\nHEIGHT 1\nVIEWPOINT " + viewpoint + "\nPOINTS " + std::to_string (points) +
         "\nDATA " + data + "\n";
}

std::string
asciiPoints (int n, int values)
{
  std::string s;
  for (int i = 0; i < n; ++i) {
    for (int v = 0; v < values; ++v)
      s += (v ? " " : "") + std::to_string (v == 2 ? 1 + i : i % 3);
    s += "\n";
  }
  return s;
}

// A PNG of one IHDR, a few bytes of IDAT and IEND: a header announcing
// width x height pixels with almost no data.
std::string
pngHeaderOnly (std::uint32_t width,
               std::uint32_t height,
               std::uint8_t bit_depth,
               std::uint8_t colour_type)
{
  auto be32 = [] (std::uint32_t v) {
    return std::string{static_cast<char> (v >> 24),
                       static_cast<char> (v >> 16),
                       static_cast<char> (v >> 8),
                       static_cast<char> (v)};
  };
  auto chunk = [&be32] (const std::string& type, const std::string& data) {
    const std::string body = type + data;
    return be32 (static_cast<std::uint32_t> (data.size())) + body +
           be32 (plc_fuzz::crc32 (reinterpret_cast<const std::uint8_t*> (body.data()),
                                  body.size()));
  };
  const std::string ihdr =
      be32 (width) + be32 (height) +
      std::string{
          static_cast<char> (bit_depth), static_cast<char> (colour_type), 0, 0, 0};
  return std::string ("\x89PNG\r\n\x1a\n", 8) + chunk ("IHDR", ihdr) +
         chunk ("IDAT", std::string ("\x78\x9c\x01\x02", 4)) + chunk ("IEND", "");
}

/** The file inputs of the README's bad-input table, written to \a dir. */
std::vector<Case>
badInputTable (const fs::path& dir)
{
  std::vector<Case> cases;
  const std::string xyzl = "x y z label";
  // missing PCD, not a PCD, garbage header
  cases.push_back (
      {"missing PCD", Expect::Refused, "no such file", keyframe (dir / "missing.pcd")});
  writeBytes (dir / "text.pcd", "this is not a point cloud\n");
  cases.push_back (
      {"not a PCD", Expect::Refused, "not a PCD file", keyframe (dir / "text.pcd")});
  std::string garbage;
  for (int i = 0; i < 4096; ++i)
    garbage += static_cast<char> ((i * 2654435761u) >> 13);
  writeBytes (dir / "garbage.pcd", garbage);
  cases.push_back ({"garbage PCD",
                    Expect::Refused,
                    "not a PCD file",
                    keyframe (dir / "garbage.pcd")});
  writeBytes (dir / "no_fields.pcd",
              "VERSION 0.7\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  cases.push_back ({"PCD header without FIELDS",
                    Expect::Refused,
                    "FIELDS",
                    keyframe (dir / "no_fields.pcd")});
  // The header checked against the file size (issue 18).
  writeBytes (dir / "huge_binary.pcd",
              pcdHeader (xyzl, "4 4 4 4", "F F F U", 200000000, "binary") +
                  std::string (64, '\0'));
  cases.push_back ({"binary PCD announcing 200 M points",
                    Expect::Refused,
                    "POINTS 200000000",
                    keyframe (dir / "huge_binary.pcd")});
  writeBytes (dir / "huge_ascii.pcd",
              pcdHeader (xyzl, "4 4 4 4", "F F F U", 200000000, "ascii") +
                  asciiPoints (3, 4));
  cases.push_back ({"ascii PCD announcing 200 M points",
                    Expect::Refused,
                    "POINTS 200000000",
                    keyframe (dir / "huge_ascii.pcd")});
  writeBytes (dir / "lines_ascii.pcd",
              pcdHeader (xyzl, "4 4 4 4", "F F F U", 100, "ascii") +
                  std::string (2000, ' ') + "\n" + asciiPoints (3, 4));
  cases.push_back ({"ascii PCD with fewer lines than POINTS",
                    Expect::Refused,
                    "lines",
                    keyframe (dir / "lines_ascii.pcd")});
  std::string huge_count =
      pcdHeader (xyzl, "4 4 4 4", "F F F U", 1, "ascii") + "1 2 3 4\n";
  huge_count.replace (huge_count.find ("COUNT 1 1 1 1"), 13, "COUNT 1 1 1 16000000");
  writeBytes (dir / "huge_count.pcd", huge_count);
  cases.push_back ({"PCD with a huge COUNT",
                    Expect::Refused,
                    "POINTS 1",
                    keyframe (dir / "huge_count.pcd")});
  writeBytes (dir / "garbled_points.pcd", [&] {
    std::string h = pcdHeader (xyzl, "4 4 4 4", "F F F U", 2, "ascii");
    return h.replace (h.find ("WIDTH"), 0, "POINTSX 300000000\n") + asciiPoints (2, 4);
  }());
  cases.push_back ({"PCD with a garbled POINTS keyword",
                    Expect::Refused,
                    "POINTS",
                    keyframe (dir / "garbled_points.pcd")});
  // PCL splits " SIZE 4 4 4" into 5 tokens but reads 3 numbers from it.
  std::string blank =
      pcdHeader ("x y z", "4 4 4", "F F F", 2, "ascii") + asciiPoints (2, 3);
  blank.replace (blank.find ("FIELDS"), 0, " ");
  blank.replace (blank.find ("SIZE"), 0, " ");
  writeBytes (dir / "leading_blank.pcd", blank);
  cases.push_back ({"PCD header line with a leading blank",
                    Expect::Refused,
                    "stray blank",
                    keyframe (dir / "leading_blank.pcd")});
  // truncated binary PCD
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  for (int i = 0; i < 1000; ++i) {
    pcl::PointXYZRGBL p;
    p.x = 0.001f * static_cast<float> (i);
    p.y = 0.0f;
    p.z = 1.0f;
    p.rgba = 0xff808080u;
    p.label = static_cast<std::uint32_t> (i);
    cloud.push_back (p);
  }
  pcl::io::savePCDFileBinary ((dir / "good.pcd").string(), cloud);
  pcl::io::savePCDFileBinaryCompressed ((dir / "good_compressed.pcd").string(), cloud);
  const std::string good = plc_test::readFile (dir / "good.pcd");
  writeBytes (dir / "truncated.pcd", good.substr (0, good.size() - 1000));
  cases.push_back ({"truncated binary PCD",
                    Expect::Refused,
                    "truncated binary data",
                    keyframe (dir / "truncated.pcd")});
  std::string compressed = plc_test::readFile (dir / "good_compressed.pcd");
  const std::size_t data_at = compressed.find ("binary_compressed\n") + 18;
  compressed[data_at + 7] = '\x7f'; // uncompressed size ~2 GB
  writeBytes (dir / "compressed_size.pcd", compressed);
  cases.push_back ({"binary_compressed PCD with a huge uncompressed size",
                    Expect::Refused,
                    "compressed",
                    keyframe (dir / "compressed_size.pcd")});
  // PCD without x y z; fields of the wrong type
  writeBytes (dir / "no_xyz.pcd",
              pcdHeader ("a b c", "4 4 4", "F F F", 3, "ascii") + asciiPoints (3, 3));
  cases.push_back ({"PCD without x y z",
                    Expect::Refused,
                    "no x, y, z",
                    keyframe (dir / "no_xyz.pcd")});
  writeBytes (dir / "double_x.pcd",
              pcdHeader (xyzl, "8 4 4 4", "F F F U", 3, "ascii") + asciiPoints (3, 4));
  cases.push_back ({"PCD field of the wrong type",
                    Expect::Refused,
                    "field 'x'",
                    keyframe (dir / "double_x.pcd")});
  // PCD without rgb, zero VIEWPOINT: warned, accepted
  writeBytes (dir / "no_rgb.pcd",
              pcdHeader (xyzl, "4 4 4 4", "F F F U", 3, "ascii", "0 0 0 0 0 0 0") +
                  asciiPoints (3, 4));
  cases.push_back ({"PCD without rgb, zero VIEWPOINT",
                    Expect::Accepted,
                    "",
                    keyframe (dir / "no_rgb.pcd")});
  cases.push_back ({"valid binary_compressed PCD",
                    Expect::Accepted,
                    "",
                    keyframe (dir / "good_compressed.pcd")});
  // .abc: 2 fields, non-numeric, NaN, negative weight, empty
  const std::pair<const char*, const char*> abc[] = {{"two_fields", "a b\n"},
                                                     {"non_numeric", "a b x\n"},
                                                     {"nan", "a b nan\n"},
                                                     {"negative", "a b -1\n"},
                                                     {"empty", ""}};
  for (const auto& [name, text] : abc) {
    writeBytes (dir / (std::string (name) + ".abc"), text);
    cases.push_back ({std::string (".abc ") + name,
                      Expect::Refused,
                      name + std::string (".abc"),
                      abcGraph (dir / (std::string (name) + ".abc"))});
  }
  // checkpoint truncated, bit-flipped, other magic, garbage
  const std::string ckpt =
      plc_test::readFile (fs::path (PLC_SOURCE_DIR) /
                          "fuzz/corpus/fuzz_checkpoint/accumulator_2_keyframes.ckpt");
  const std::string live = plc_test::readFile (
      fs::path (PLC_SOURCE_DIR) / "fuzz/corpus/fuzz_checkpoint/live_3_keyframes.ckpt");
  std::string flipped = ckpt, magic = ckpt, huge = ckpt;
  flipped[ckpt.size() / 2] ^= 0x10;
  magic[0] ^= 0x01;
  huge[23] = '\x7f'; // payload size ~2^63
  const std::pair<const char*, std::string> ckpts[] = {
      {"truncated", ckpt.substr (0, ckpt.size() / 2)},
      {"bit_flipped", flipped},
      {"other_magic", magic},
      {"huge_payload_size", huge},
      {"garbage", garbage}};
  for (const auto& [name, bytes] : ckpts) {
    const fs::path p = dir / (std::string (name) + ".ckpt");
    writeBytes (p, bytes);
    cases.push_back ({std::string ("checkpoint ") + name,
                      Expect::Refused,
                      "checkpoint",
                      checkpoint (p)});
    cases.push_back ({std::string ("live state ") + name,
                      Expect::Refused,
                      name + std::string (".ckpt"),
                      liveState (p)});
  }
  writeBytes (dir / "live.ckpt", live.substr (0, live.size() - 7));
  cases.push_back ({"live state (of LiveClustering) truncated",
                    Expect::Refused,
                    "live.ckpt",
                    liveState (dir / "live.ckpt")});
  // RGB-D folder: missing or wrong-size images, bad pose file, no intrinsics;
  // input folder missing, empty
  auto sevenScenes = [&dir] (const std::string& name) {
    const fs::path d = dir / name;
    fs::create_directories (d);
    writeBytes (d / "camera-intrinsics.txt", "585 0 320\n0 585 240\n0 0 1\n");
    for (int n = 0; n < 2; ++n) {
      const std::string stem = "frame-00000" + std::to_string (n);
      cv::imwrite ((d / (stem + ".color.png")).string(),
                   cv::Mat (6, 8, CV_8UC3, cv::Scalar (10, 20, 30)));
      cv::imwrite ((d / (stem + ".depth.png")).string(),
                   cv::Mat (6, 8, CV_16UC1, cv::Scalar (1000)));
      writeBytes (d / (stem + ".pose.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    }
    return d;
  };
  cases.push_back ({"RGB-D folder (valid)",
                    Expect::Accepted,
                    "",
                    rgbdFolder (sevenScenes ("rgbd_good"))});
  fs::remove (sevenScenes ("rgbd_missing") / "frame-000001.depth.png");
  cases.push_back ({"RGB-D missing image",
                    Expect::Refused,
                    "does not exist",
                    rgbdFolder (dir / "rgbd_missing")});
  cv::imwrite ((sevenScenes ("rgbd_size") / "frame-000001.depth.png").string(),
               cv::Mat (5, 7, CV_16UC1, cv::Scalar (1)));
  cases.push_back ({"RGB-D wrong-size image",
                    Expect::Refused,
                    "7x5",
                    rgbdFolder (dir / "rgbd_size")});
  writeBytes (sevenScenes ("rgbd_huge_depth") / "frame-000001.depth.png",
              pngHeaderOnly (60000, 60000, 16, 0));
  cases.push_back ({"RGB-D depth PNG announcing 60000x60000",
                    Expect::Refused,
                    "60000x60000",
                    rgbdFolder (dir / "rgbd_huge_depth")});
  writeBytes (sevenScenes ("rgbd_huge_colour") / "frame-000000.color.png",
              pngHeaderOnly (60000, 60000, 8, 6));
  cases.push_back ({"RGB-D colour PNG announcing 60000x60000",
                    Expect::Refused,
                    "60000x60000",
                    rgbdFolder (dir / "rgbd_huge_colour")});
  writeBytes (sevenScenes ("rgbd_pose") / "frame-000001.pose.txt",
              "1 0 0\nnot a pose\n");
  cases.push_back (
      {"RGB-D bad pose file", Expect::Refused, "pose", rgbdFolder (dir / "rgbd_pose")});
  fs::remove (sevenScenes ("rgbd_no_k") / "camera-intrinsics.txt");
  cases.push_back ({"RGB-D folder without intrinsics",
                    Expect::Refused,
                    "intrinsics",
                    rgbdFolder (dir / "rgbd_no_k")});
  cases.push_back ({"input folder missing",
                    Expect::Refused,
                    "",
                    rgbdFolder (dir / "no_such_folder")});
  fs::create_directories (dir / "empty_folder");
  cases.push_back (
      {"input folder empty", Expect::Refused, "", rgbdFolder (dir / "empty_folder")});
  return cases;
}

using TargetFn = int (*) (const std::uint8_t*, std::size_t);

/** The inputs of fuzz/regressions/<target>/, through the fuzz target's own
 * function; they must all be refused but the valid ones (those the table of
 * test_fuzz_regressions.cpp expects accepted), which must load, and all
 * within the bounds. */
std::vector<Case>
regressionInputs (const std::string& target, TargetFn fn)
{
  std::vector<Case> cases;
  const fs::path folder = fs::path (PLC_SOURCE_DIR) / "fuzz" / "regressions" / target;
  if (!fs::is_directory (folder))
    return cases;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator (folder))
    if (e.is_regular_file())
      files.push_back (e.path());
  std::sort (files.begin(), files.end());
  for (const auto& f : files) {
    // Valid inputs that once misled a loader (test_fuzz_regressions.cpp).
    static const std::set<std::string> valid = {
        "fuzz_abc_graph/nul_byte_in_label.abc",
        "fuzz_abc_graph/only_self_loops.abc",
        "fuzz_abc_graph/weight_1e60_beyond_float.abc"};
    const std::string name = target + "/" + f.filename().string();
    cases.push_back ({name,
                      valid.count (name) ? Expect::Accepted : Expect::Refused,
                      "",
                      [f, fn] (std::string& error) {
                        const std::string bytes = plc_test::readFile (f);
                        const int r =
                            fn (reinterpret_cast<const std::uint8_t*> (bytes.data()),
                                bytes.size());
                        if (r < 0)
                          error = "accepted, but the result is invalid";
                        return r != 0;
                      }});
  }
  return cases;
}
} // namespace

// The measurement itself: a child that touches 96 MB reports it, so a loader
// that did the same would fail the bound.
TEST (InputBounds, PeakMemoryOfTheChildIsMeasured)
{
  Report r{};
  const Case hog{"touches 96 MB", Expect::Accepted, "", [] (std::string&) {
                   std::vector<char> big (96u << 20);
                   for (std::size_t i = 0; i < big.size(); i += 4096)
                     big[i] = 1;
                   return big[4096] == 1;
                 }};
  ::testing::TestPartResultArray failures;
  {
    ::testing::ScopedFakeTestPartResultReporter capture (
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD,
        &failures);
    runBounded (hog, &r);
  }
  EXPECT_GE (r.peak_kb, 90 * 1024) << "the child's peak resident size was not measured";
  ASSERT_EQ (failures.size(), 1) << "exactly the memory bound must fail";
  EXPECT_NE (std::string (failures.GetTestPartResult (0).message())
                 .find ("peak resident size grew"),
             std::string::npos);
}

TEST (InputBounds, BadInputTableRowsAreRefusedAtOnce)
{
  const fs::path dir = plc_test::tempDir ("input_bounds");
  pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
  const auto cases = badInputTable (dir);
  for (const auto& c : cases)
    runBounded (c);
  fs::remove_all (dir);
}

TEST (InputBounds, FuzzRegressionInputsAreRefusedAtOnce)
{
  std::size_t n = 0;
  for (const auto& [target, fn] :
       {std::pair<std::string, TargetFn>{"fuzz_keyframe_pcd", &plc_fuzz::keyframePcd},
        {"fuzz_abc_graph", &plc_fuzz::abcGraph},
        {"fuzz_checkpoint", &plc_fuzz::checkpoint}})
    for (const auto& c : regressionInputs (target, fn)) {
      runBounded (c);
      ++n;
    }
  EXPECT_GT (n, 0u) << "no input under fuzz/regressions";
}
