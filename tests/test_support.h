// Helpers shared by the gtest suites.
#pragma once

#include <gtest/gtest.h>

#include <pcl_live_cluster/io/abc_graph_io.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

namespace plc_test {
/** True when running in CI (CI=true): real data must then be present. */
inline bool
inCI ()
{
  const char* ci = std::getenv ("CI");
  return ci && std::string (ci) == "true";
}

/** ../shared/data/<sub>, or "" when absent. A test that reads it must be in
 * the realdata tier of tests/CMakeLists.txt (the sanitizer trees skip that
 * tier): under ctest any other tier fails here. */
inline std::string
sharedData (const std::string& sub)
{
  const char* tier = std::getenv ("PLC_TEST_TIER");
  if (tier && std::string (tier) != "realdata")
    ADD_FAILURE() << "this test reads ../shared/data/" << sub
                  << " but its ctest tier is '" << tier
                  << "': add it to PLC_REALDATA_TESTS in tests/CMakeLists.txt";
  const std::filesystem::path p = std::filesystem::path (PLC_SHARED_DATA) / sub;
  return std::filesystem::exists (p) ? p.string() : std::string();
}

/** Directory of the built apps. */
inline std::string
appDir ()
{
  const char* d = std::getenv ("PLC_APP_DIR");
  return d ? d : std::string (PLC_BINARY_DIR) + "/apps";
}

/** The whole content of a file, bytes as they are ("" when unreadable). */
inline std::string
readFile (const std::filesystem::path& p)
{
  std::ifstream in (p, std::ios::binary);
  return std::string ((std::istreambuf_iterator<char> (in)),
                      std::istreambuf_iterator<char>());
}

/** Runs a shell \a command with stdout and stderr to \a log; its exit code,
 * or -1 when a signal ended it. */
inline int
runLogged (const std::string& command, const std::filesystem::path& log)
{
  const int rc = std::system ((command + " > " + log.string() + " 2>&1").c_str());
  return WIFEXITED (rc) ? WEXITSTATUS (rc) : -1;
}

/** Runs the built app \a app (e.g. "pcl_live_cluster_keyframe") with \a args,
 * after \a env_prefix (e.g. "env -u DISPLAY"); as runLogged. */
inline int
runApp (const std::string& app,
        const std::string& args,
        const std::filesystem::path& log,
        const std::string& env_prefix = "")
{
  return runLogged ((env_prefix.empty() ? "" : env_prefix + " ") + appDir() + "/" +
                        app + " " + args,
                    log);
}

/** A fresh temporary directory for one test. */
inline std::filesystem::path
tempDir (const std::string& name)
{
  const auto p = std::filesystem::temp_directory_path() /
                 ("plc_test_" + name + "_" + std::to_string (::getpid()));
  std::filesystem::remove_all (p);
  std::filesystem::create_directories (p);
  return p;
}
/** Scratch folders of this test program (scratchDir), removed when it ends. */
inline std::vector<std::filesystem::path>&
scratchFolders ()
{
  static std::vector<std::filesystem::path> folders;
  return folders;
}

/** Removes the scratch folders after the last test (a global environment,
 * registered once per program before main). */
struct ScratchCleanup : ::testing::Environment {
  void
  TearDown () override
  {
    std::error_code ec;
    for (const auto& p : scratchFolders())
      std::filesystem::remove_all (p, ec);
  }
};
inline ::testing::Environment* const scratch_cleanup =
    ::testing::AddGlobalTestEnvironment (new ScratchCleanup);

/** A fresh, empty folder for the running test,
 * temp/<prefix>_<pid>_<test>_<name>, removed when the test program ends. */
inline std::filesystem::path
scratchDir (const std::string& prefix, const std::string& name)
{
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path p = std::filesystem::temp_directory_path() /
                            (prefix + "_" + std::to_string (::getpid()) + "_" +
                             (info ? info->name() : "none") + "_" + name);
  std::filesystem::remove_all (p);
  std::filesystem::create_directories (p);
  scratchFolders().push_back (p);
  return p;
}

/** Runs the reference `mcl --abc -I 2` and pcl_live_cluster_mcl on the same
 * abc graph and expects the same set of clusters. Fails in CI without mcl,
 * records a skip elsewhere. */
inline void
expectSameClustersAsMcl (const std::string& abc)
{
  if (std::system ("command -v mcl > /dev/null 2>&1") != 0) {
    if (inCI())
      ADD_FAILURE() << "CI=true but the mcl program is not installed";
    else // recorded: the test shows as skipped, not as passed (the rest of it still
         // runs)
      GTEST_SKIP() << "the mcl program is not installed: the comparison with the "
                      "reference mcl is skipped";
    return;
  }
  ASSERT_EQ (std::system (("mcl " + abc + " --abc -I 2 -te 1 -o " + abc +
                           ".mcl -V all 2> /dev/null")
                              .c_str()),
             0);
  ASSERT_EQ (std::system ((appDir() + "/pcl_live_cluster_mcl " + abc + " -o " + abc +
                           ".ours -I 2 -q 2> /dev/null")
                              .c_str()),
             0);
  std::vector<std::vector<std::string>> theirs, ours;
  std::string error;
  ASSERT_TRUE (pcl::live_cluster::readClusterFile (abc + ".mcl", theirs, error))
      << error;
  ASSERT_TRUE (pcl::live_cluster::readClusterFile (abc + ".ours", ours, error))
      << error;
  std::set<std::set<std::string>> a, b;
  for (const auto& c : theirs)
    a.emplace (c.begin(), c.end());
  for (const auto& c : ours)
    b.emplace (c.begin(), c.end());
  EXPECT_EQ (a, b) << "our MCL differs from mcl on " << abc;
  EXPECT_GT (a.size(), 1u);
}
} // namespace plc_test

/** Skips the test when ../shared/data/<sub> is absent, but fails in CI. */
#define PLC_REQUIRE_SHARED_DATA(var, sub)                                              \
  const std::string var = plc_test::sharedData (sub);                                  \
  if (var.empty()) {                                                                   \
    if (plc_test::inCI())                                                              \
      FAIL() << "CI=true but " << PLC_SHARED_DATA << "/" << sub << " is missing";      \
    GTEST_SKIP() << PLC_SHARED_DATA << "/" << sub                                      \
                 << " is absent: real-data test skipped";                              \
  }
