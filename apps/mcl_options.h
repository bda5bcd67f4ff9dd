/*
 * pcl_live_cluster - the command line of mcl (`graph.abc -o out -I X -te N -P
 * -S -R -pct`, `--abc -V -v -q` accepted), shared by pcl_live_cluster_mcl and
 * pcl_live_cluster_mcl_mpi so that both take and refuse the same arguments.
 */
#pragma once

#include <pcl_live_cluster/sequence/markov_clustering.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace plc_apps {
/** \brief What an mcl command line asks for. */
struct MclCommandLine {
  std::string input, output;
  /** -I, -P, -S, -R, -pct; -te goes to num_threads. */
  pcl::live_cluster::MarkovClusteringParameters params;
  bool quiet = false;
};

inline bool
parseMclDouble (const std::string& s, double& v)
{
  if (s.empty())
    return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtod (s.c_str(), &end);
  return errno == 0 && end && *end == '\0' && std::isfinite (v);
}

inline bool
parseMclInt (const std::string& s, int& v)
{
  if (s.empty())
    return false;
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol (s.c_str(), &end, 10);
  if (errno != 0 || !end || *end != '\0' || x < -2147483647L || x > 2147483647L)
    return false;
  v = static_cast<int> (x);
  return true;
}

/** \brief Parses argv[1..argc-1] into \a cl.
 * \return false with \a error (one line, no program name) on an unknown
 * option, a missing value, a value out of range, no input or no -o. */
inline bool
parseMclCommandLine (int argc, char** argv, MclCommandLine& cl, std::string& error)
{
  // Options that take a value; the first occurrence of each counts.
  const std::vector<std::string> valued = {
      "-o", "-I", "-te", "-P", "-S", "-R", "-pct", "-V", "-v"};
  const std::vector<std::string> switches = {"--abc", "-q"};
  std::vector<std::pair<std::string, std::string>> values;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (std::find (valued.begin(), valued.end(), a) != valued.end()) {
      if (i + 1 >= argc) {
        error = "option " + a + " needs a value";
        return false;
      }
      values.emplace_back (a, argv[++i]);
    }
    else if (std::find (switches.begin(), switches.end(), a) != switches.end())
      cl.quiet = cl.quiet || a == "-q";
    else if (a.size() > 1 && a[0] == '-') {
      error = "unknown option '" + a + "' (see --help)";
      return false;
    }
    else if (cl.input.empty())
      cl.input = a;
    else {
      error = "more than one input file given ('" + cl.input + "', '" + a + "')";
      return false;
    }
  }
  auto value = [&values] (const std::string& name, std::string& v) {
    for (const auto& [n, x] : values)
      if (n == name) {
        v = x;
        return true;
      }
    return false;
  };
  if (cl.input.empty()) {
    error = "no input graph file given (see --help)";
    return false;
  }
  if (!value ("-o", cl.output) || cl.output.empty()) {
    error = "no output file given: use -o FILE";
    return false;
  }
  auto& p = cl.params;
  std::string s;
  if (value ("-I", s) && (!parseMclDouble (s, p.inflation) || p.inflation <= 1.0))
    error = "-I expects a number > 1, got '" + s + "'";
  else if (value ("-te", s) && (!parseMclInt (s, p.num_threads) || p.num_threads < 1))
    error = "-te expects a thread count >= 1, got '" + s + "'";
  else if (value ("-P", s) && (!parseMclInt (s, p.prune_number) || p.prune_number < 1))
    error = "-P expects an integer >= 1, got '" + s + "'";
  else if (value ("-S", s) &&
           (!parseMclInt (s, p.select_number) || p.select_number < 1))
    error = "-S expects an integer >= 1, got '" + s + "'";
  else if (value ("-R", s) &&
           (!parseMclInt (s, p.recover_number) || p.recover_number < 0))
    error = "-R expects an integer >= 0, got '" + s + "'";
  if (!error.empty())
    return false;
  double pct = 90.0;
  if (value ("-pct", s) && (!parseMclDouble (s, pct) || pct < 0.0 || pct > 100.0)) {
    error = "-pct expects a percentage in [0, 100], got '" + s + "'";
    return false;
  }
  p.recover_percentage = pct / 100.0;
  return true;
}
} // namespace plc_apps
