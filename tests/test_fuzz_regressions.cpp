// Regression inputs found by the libFuzzer targets of fuzz/: every file of
// fuzz/regressions/<target>/ (and every seed of fuzz/corpus/<target>/) goes
// through the very function the fuzz target runs (fuzz/fuzz_targets.h); it
// must not crash and must be refused or give a valid result.
#include "test_support.h"

#include "../fuzz/fuzz_targets.h"

#include <pcl/console/print.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace fs = std::filesystem;

namespace
{
using TargetFn = int (*) (const std::uint8_t*, std::size_t);

std::vector<fs::path>
inputsOf (const std::string& kind, const std::string& target)
{
  std::vector<fs::path> files;
  const fs::path dir = fs::path (PLC_SOURCE_DIR) / "fuzz" / kind / target;
  if (!fs::is_directory (dir))
    return files;
  for (const auto& e : fs::directory_iterator (dir))
    if (e.is_regular_file () && e.path ().filename () != "README.md")
      files.push_back (e.path ());
  std::sort (files.begin (), files.end ());
  return files;
}

// Runs every input of both folders; returns how many were accepted.
std::size_t
runAll (const std::string& target, TargetFn fn, std::size_t& count)
{
  pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
  std::size_t accepted = 0;
  count = 0;
  for (const char* kind : {"regressions", "corpus"})
    for (const auto& file : inputsOf (kind, target))
    {
      std::ifstream in (file, std::ios::binary);
      const std::vector<std::uint8_t> bytes ((std::istreambuf_iterator<char> (in)), std::istreambuf_iterator<char> ());
      SCOPED_TRACE (file.string ());
      const int r = fn (bytes.data (), bytes.size ());
      EXPECT_GE (r, 0) << file << ": accepted, but the result is invalid";
      accepted += r > 0 ? 1u : 0u;
      std::printf ("%s %s\n", r > 0 ? "accepted" : r == 0 ? "refused " : "INVALID ", file.string ().c_str ());
      ++count;
    }
  return accepted;
}
} // namespace

TEST (FuzzRegressions, KeyframePcd)
{
  std::size_t n = 0;
  const std::size_t accepted = runAll ("fuzz_keyframe_pcd", &plc_fuzz::keyframePcd, n);
  EXPECT_GT (n, 0u) << "no input under fuzz/corpus or fuzz/regressions";
  EXPECT_GT (accepted, 0u) << "the valid seed PCDs must load";
}

TEST (FuzzRegressions, AbcGraph)
{
  std::size_t n = 0;
  const std::size_t accepted = runAll ("fuzz_abc_graph", &plc_fuzz::abcGraph, n);
  EXPECT_GT (n, 0u);
  EXPECT_GT (accepted, 0u);
}

TEST (FuzzRegressions, Checkpoint)
{
  std::size_t n = 0;
  const std::size_t accepted = runAll ("fuzz_checkpoint", &plc_fuzz::checkpoint, n);
  EXPECT_GT (n, 0u);
  EXPECT_GT (accepted, 0u) << "the checkpoints written by the library must load";
}
