// Regression inputs found by the libFuzzer targets of fuzz/: every file of
// fuzz/regressions/<target>/ (and every seed of fuzz/corpus/<target>/) goes
// through the very function the fuzz target runs (fuzz/fuzz_targets.h); it
// must not crash and must be refused or give a valid result.
#include <pcl/console/print.h>

#include "../fuzz/fuzz_targets.h"
#include "test_support.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

namespace fs = std::filesystem;

namespace {
using TargetFn = int (*) (const std::uint8_t*, std::size_t);

std::vector<fs::path>
inputsOf (const std::string& kind, const std::string& target)
{
  std::vector<fs::path> files;
  const fs::path dir = fs::path (PLC_SOURCE_DIR) / "fuzz" / kind / target;
  if (!fs::is_directory (dir))
    return files;
  for (const auto& e : fs::directory_iterator (dir))
    if (e.is_regular_file() && e.path().filename() != "README.md")
      files.push_back (e.path());
  std::sort (files.begin(), files.end());
  return files;
}

enum class Outcome { Refused = 0, Accepted = 1 };

// Runs every input of both folders; returns how many were accepted. A
// regression input has a known outcome, \a expected (its file name -> the
// outcome); one missing from the table fails. The seeds may go either way but
// must never give an invalid result.
std::size_t
runAll (const std::string& target,
        TargetFn fn,
        std::size_t& count,
        const std::map<std::string, Outcome>& expected)
{
  pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
  std::size_t accepted = 0, regressions = 0;
  count = 0;
  for (const char* kind : {"regressions", "corpus"})
    for (const auto& file : inputsOf (kind, target)) {
      std::ifstream in (file, std::ios::binary);
      const std::vector<std::uint8_t> bytes ((std::istreambuf_iterator<char> (in)),
                                             std::istreambuf_iterator<char>());
      SCOPED_TRACE (file.string());
      const int r = fn (bytes.data(), bytes.size());
      EXPECT_GE (r, 0) << file << ": accepted, but the result is invalid";
      accepted += r > 0 ? 1u : 0u;
      std::printf ("%s %s\n",
                   r > 0    ? "accepted"
                   : r == 0 ? "refused "
                            : "INVALID ",
                   file.string().c_str());
      if (std::string (kind) == "regressions") {
        ++regressions;
        const auto e = expected.find (file.filename().string());
        if (e == expected.end())
          ADD_FAILURE()
              << file
              << ": a regression input without its expected outcome in this test";
        else
          EXPECT_EQ (r, static_cast<int> (e->second))
              << file << ": expected "
              << (e->second == Outcome::Accepted ? "accepted" : "refused");
      }
      ++count;
    }
  EXPECT_EQ (regressions, expected.size())
      << "a regression input of the table is missing under fuzz/regressions/" << target;
  return accepted;
}
} // namespace

TEST (FuzzRegressions, KeyframePcd)
{
  // Each crashed or misled the loader once; all are malformed and refused.
  const std::map<std::string, Outcome> expected = {
      {"compressed_huge_uncompressed_size.pcd", Outcome::Refused},
      {"field_size_zero_overflow.pcd", Outcome::Refused},
      {"garbled_points_keyword_5gb.pcd", Outcome::Refused},
      {"huge_count_allocation.pcd", Outcome::Refused},
      {"repeated_fields_ascii_heap_write.pcd", Outcome::Refused},
      {"zero_points_missing_type_line.pcd", Outcome::Refused},
  };
  std::size_t n = 0;
  const std::size_t accepted =
      runAll ("fuzz_keyframe_pcd", &plc_fuzz::keyframePcd, n, expected);
  EXPECT_GT (n, expected.size()) << "no seed under fuzz/corpus";
  EXPECT_GT (accepted, 0u) << "the valid seed PCDs must load";
}

TEST (FuzzRegressions, AbcGraph)
{
  const std::map<std::string, Outcome> expected = {
      {"empty.abc", Outcome::Refused},       // no edge
      {"four_fields.abc", Outcome::Refused}, // a line is "a b [weight]"
      {"nul_byte_in_label.abc",
       Outcome::Accepted}, // a label is any run of non-blank bytes
      {"only_self_loops.abc", Outcome::Accepted}, // two nodes, each its own cluster
      {"weight_1e60_beyond_float.abc",
       Outcome::Accepted}, // infinite in single precision: scaled, a partition
      {"weight_inf.abc", Outcome::Refused},              // not a finite weight
      {"weight_overflow_1e400.abc", Outcome::Refused},   // out of range
      {"weight_trailing_garbage.abc", Outcome::Refused}, // "1.5x" is not a number
  };
  std::size_t n = 0;
  const std::size_t accepted =
      runAll ("fuzz_abc_graph", &plc_fuzz::abcGraph, n, expected);
  EXPECT_GT (n, expected.size()) << "no seed under fuzz/corpus";
  EXPECT_GT (accepted, 0u);
}

TEST (FuzzRegressions, Checkpoint)
{
  // Damaged copies of the seed checkpoints: the CRC-32 or the header refuses
  // each as it is, and with the CRC repaired (see plc_fuzz::checkpoint) the
  // structure checks refuse it.
  const std::map<std::string, Outcome> expected = {
      {"accumulator_feature_count_2e62.ckpt", Outcome::Refused},
      {"accumulator_payload_bit_flip.ckpt", Outcome::Refused},
      {"accumulator_payload_size_2e60.ckpt", Outcome::Refused},
      {"accumulator_version_99.ckpt", Outcome::Refused},
      {"live_truncated_half.ckpt", Outcome::Refused},
  };
  std::size_t n = 0;
  const std::size_t accepted =
      runAll ("fuzz_checkpoint", &plc_fuzz::checkpoint, n, expected);
  EXPECT_GT (n, expected.size()) << "no seed under fuzz/corpus";
  EXPECT_GT (accepted, 0u) << "the checkpoints written by the library must load";
}
