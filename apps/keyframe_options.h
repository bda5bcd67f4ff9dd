/*
 * The command-line options of the keyframe stage, shared by the programs that
 * run it (pcl_live_cluster_keyframe, _sequence, _eval).
 */
#pragma once

#include <pcl_live_cluster/keyframe_clustering.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <string>

namespace plc_apps
{
/** Help text of the options applyKeyframeOptions reads. */
inline const char*
keyframeOptionsHelp ()
{
  return "    -method M        : keyframe stage: paper (the paper's defaults) or sparse (sigma 0.15,\n"
         "                       level by merge cost 0.2; chosen on mOSD learn); default paper\n"
         "    -alpha A         : weight of geometry in Eq. 2 (default 10)\n"
         "    -beta B          : weight of the number of clusters in the AIC (default 5)\n"
         "    -sigma F         : sigma as a fraction of each distance's range (default 0.4)\n"
         "    -merge_cost F    : sparse mode: largest merge cost, fraction of the one-cluster residual (0.2)\n"
         "    -patch P         : patch side, pixels (default 15)\n"
         "    -bins N          : histogram bins per channel (default 16)\n";
}

/** Reads -method, -alpha, -beta, -sigma, -merge_cost, -patch and -bins into
  * \a kc (-method first, the others override it). \return false, after
  * printing why, on an invalid value. */
template <typename PointT> bool
applyKeyframeOptions (int argc, char** argv, pcl::live_cluster::KeyframeClustering<PointT>& kc)
{
  using namespace pcl::console;
  std::string method = "paper";
  parse_argument (argc, argv, "-method", method);
  if (method == "sparse")
    kc.useSparseMode ();
  else if (method != "paper")
  {
    print_error ("-method must be paper or sparse, not %s\n", method.c_str ());
    return false;
  }
  float alpha = kc.getAlpha (), sigma = kc.getSigmaFraction ();
  double beta = kc.getBeta (), merge_cost = kc.getMergeCostFraction ();
  int patch = kc.getPatchSize (), bins = kc.getBinsPerChannel ();
  parse_argument (argc, argv, "-alpha", alpha);
  parse_argument (argc, argv, "-beta", beta);
  parse_argument (argc, argv, "-sigma", sigma);
  parse_argument (argc, argv, "-merge_cost", merge_cost);
  parse_argument (argc, argv, "-patch", patch);
  parse_argument (argc, argv, "-bins", bins);
  if (!(alpha >= 0.0f) || !(beta >= 0.0) || !(sigma > 0.0f) || !(merge_cost >= 0.0) || patch < 1 || bins < 1 ||
      bins > 256)
  {
    print_error ("Invalid keyframe parameters: alpha >= 0, beta >= 0, sigma > 0, merge_cost >= 0, patch >= 1, "
                 "1 <= bins <= 256.\n");
    return false;
  }
  kc.setAlpha (alpha);
  kc.setBeta (beta);
  kc.setSigmaFraction (sigma);
  kc.setMergeCostFraction (merge_cost);
  kc.setPatchSize (patch);
  kc.setBinsPerChannel (bins);
  return true;
}
} // namespace plc_apps
