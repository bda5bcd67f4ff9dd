// Helpers shared by the gtest suites.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace plc_test
{
/** True when running in CI (CI=true): real data must then be present. */
inline bool
inCI ()
{
  const char* ci = std::getenv ("CI");
  return ci && std::string (ci) == "true";
}

/** ../shared/data/<sub>, or "" when absent. */
inline std::string
sharedData (const std::string& sub)
{
  const std::filesystem::path p = std::filesystem::path (PLC_SHARED_DATA) / sub;
  return std::filesystem::exists (p) ? p.string () : std::string ();
}

/** Directory of the built apps. */
inline std::string
appDir ()
{
  const char* d = std::getenv ("PLC_APP_DIR");
  return d ? d : std::string (PLC_BINARY_DIR) + "/apps";
}

/** A fresh temporary directory for one test. */
inline std::filesystem::path
tempDir (const std::string& name)
{
  const auto p = std::filesystem::temp_directory_path () / ("plc_test_" + name + "_" + std::to_string (::getpid ()));
  std::filesystem::remove_all (p);
  std::filesystem::create_directories (p);
  return p;
}
} // namespace plc_test

/** Skips the test when ../shared/data/<sub> is absent, but fails in CI. */
#define PLC_REQUIRE_SHARED_DATA(var, sub)                                                     \
  const std::string var = plc_test::sharedData (sub);                                        \
  if (var.empty ())                                                                           \
  {                                                                                           \
    if (plc_test::inCI ())                                                                    \
      FAIL () << "CI=true but " << PLC_SHARED_DATA << "/" << sub << " is missing";            \
    GTEST_SKIP () << PLC_SHARED_DATA << "/" << sub << " is absent: real-data test skipped";  \
  }
