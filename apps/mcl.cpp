/*
 * pcl_live_cluster_mcl - Markov clustering of an abc graph file, a drop-in
 * for `mcl FILE --abc -I 2 -o OUT` (van Dongen's mcl 22-282) computed with
 * pcl::live_cluster::MarkovClustering (sequence clustering of Angeli &
 * Davison, BMVC 2010, section 2.2).
 */
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include "keep_freed_memory.h"
#include "mcl_options.h"
#include <pcl_live_cluster/io/abc_graph_io.h>
#include <pcl_live_cluster/sequence/markov_clustering.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {
const char* const kName = "pcl_live_cluster_mcl";

void
printHelp (const char* prog)
{
  print_info (
      stderr,
      "Markov clustering (MCL, van Dongen 2000) of a graph in abc format.\n"
      "Same partition as `mcl FILE --abc -I 2 -o OUT` (mcl 22-282).\n\n"
      "Usage: %s graph.abc -o clusters.txt [options]\n"
      "  graph.abc        lines 'label label weight', weights finite and >= 0\n"
      "  -o FILE          output: one cluster per line, labels tab-separated,\n"
      "                   largest cluster first (required)\n"
      "  -I X             inflation (default 2.0)\n"
      "  -te N            expansion threads (default 1; result does not depend on it)\n"
      "  -P N, -S N, -R N, -pct N   pruning / selection / recovery, as mcl (10000, "
      "1100, 1400, 90)\n"
      "  --abc            accepted for compatibility with mcl (always on)\n"
      "  -V X, -v X       accepted for compatibility with mcl (its verbosity; "
      "ignored)\n"
      "  -q               no progress output\n",
      prog);
}

int
fail (const std::string& message)
{
  print_error (stderr, "[%s] error: %s\n", kName, message.c_str());
  return 1;
}

int
run (int argc, char** argv)
{
  if (argc < 2 || find_switch (argc, argv, "-h") ||
      find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return argc < 2 ? 1 : 0;
  }

  plc_apps::MclCommandLine cl;
  std::string bad;
  if (!plc_apps::parseMclCommandLine (argc, argv, cl, bad))
    return fail (bad);
  const std::string& input = cl.input;
  const std::string& output = cl.output;
  const pcl::live_cluster::MarkovClusteringParameters& params = cl.params;
  const bool quiet = cl.quiet;

  TicToc total, step;
  total.tic();
  step.tic();
  pcl::live_cluster::AbcGraph graph;
  std::string error;
  if (!pcl::live_cluster::readAbcGraph (input, graph, error))
    return fail (error);
  const double read_ms = step.toc();
  if (!quiet)
    print_info (
        stderr,
        "[%s] read %s: %zu nodes, %zu edge lines, %lld stored edges in %.1f ms\n",
        kName,
        input.c_str(),
        graph.labels.size(),
        graph.num_edge_lines,
        static_cast<long long> (graph.adjacency.nonZeros()),
        read_ms);

  pcl::live_cluster::MarkovClustering mcl;
  mcl.setParameters (params);
  std::vector<std::vector<int>> clusters;
  step.tic();
  if (!mcl.cluster (graph.adjacency, clusters))
    return fail (input + ": MCL refused the graph (see the error above)");
  const double cluster_ms = step.toc();
  if (!quiet)
    print_info (
        stderr,
        "[%s] %zu clusters, %d iterations (inflation %g, %d thread(s)) in %.1f ms "
        "(set-up %.1f, iterations %.1f, interpretation %.1f)\n",
        kName,
        clusters.size(),
        mcl.getIterations(),
        params.inflation,
        params.num_threads,
        cluster_ms,
        1e3 * mcl.getSetupSeconds(),
        1e3 * mcl.getIterationSeconds(),
        1e3 * mcl.getInterpretSeconds());

  step.tic();
  if (!pcl::live_cluster::writeClusterFile (output, clusters, graph.labels, error))
    return fail (error);
  if (!quiet)
    print_info (stderr,
                "[%s] wrote %s in %.1f ms; total %.1f ms\n",
                kName,
                output.c_str(),
                step.toc(),
                total.toc());
  return 0;
}
} // namespace

int
main (int argc, char** argv)
{
  // The reader's and the set-up's arrays are freed before the iterations
  // allocate theirs: reused, their pages fault once.
  pcl_live_cluster_apps::keepFreedMemory();
  try {
    return run (argc, argv);
  }
  catch (const std::bad_alloc&) {
    return fail ("out of memory");
  }
  catch (const std::exception& e) {
    return fail (e.what());
  }
}
