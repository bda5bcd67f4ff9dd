/*
 * The command-line options of the keyframe stage, shared by the programs that
 * run it (pcl_live_cluster_keyframe, _sequence, _eval).
 */
#pragma once

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <pcl_live_cluster/frontend/organized_projection.h>
#include <pcl_live_cluster/frontend/whole_frame.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>
#include <pcl_live_cluster/keyframe/extensions/lccp_keyframe_segmenter.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>

#include <string>

namespace plc_apps {
/** The keyframe stages the programs offer (-method). */
enum class KeyframeMethod {
  Auto, ///< the best the project has for the input: Dense on organized RGB-D keyframes,
        ///< else Sparse
  Paper,  ///< KeyframeClustering with the paper's defaults (section 2.1)
  Sparse, ///< KeyframeClusteringParameters::sparse ()
  Dense,  ///< KeyframeClusteringParameters::dense (): organized keyframes only
  Lccp,   ///< LccpKeyframeSegmenter (supervoxels + LCCP): organized keyframes only
  Masks ///< MaskKeyframeSegmenter (per-frame instance masks): pcl_live_cluster_sequence
        ///< only
};

inline const char*
keyframeMethodName (KeyframeMethod method)
{
  switch (method) {
  case KeyframeMethod::Sparse:
    return "sparse";
  case KeyframeMethod::Dense:
    return "dense";
  case KeyframeMethod::Lccp:
    return "lccp";
  case KeyframeMethod::Masks:
    return "masks";
  case KeyframeMethod::Auto:
    return "auto";
  default:
    return "paper";
  }
}

/** True for the methods that need the organized RGB-D frame of a keyframe. */
inline bool
needsOrganizedCloud (KeyframeMethod method)
{
  return method == KeyframeMethod::Dense || method == KeyframeMethod::Lccp;
}

/** Reads -method (default auto); masks only when \a allow_masks (the
 * programs that read per-frame masks). \return false, after printing why,
 * on an unknown name. */
inline bool
parseKeyframeMethod (int argc,
                     char** argv,
                     KeyframeMethod& method,
                     bool allow_masks = false)
{
  std::string name = "auto";
  pcl::console::parse_argument (argc, argv, "-method", name);
  for (const auto m : {KeyframeMethod::Auto,
                       KeyframeMethod::Paper,
                       KeyframeMethod::Sparse,
                       KeyframeMethod::Dense,
                       KeyframeMethod::Lccp,
                       KeyframeMethod::Masks})
    if (name == keyframeMethodName (m) && (m != KeyframeMethod::Masks || allow_masks)) {
      method = m;
      return true;
    }
  pcl::console::print_error (
      "-method must be auto, paper, sparse, dense%s or lccp, not %s\n",
      allow_masks ? ", masks" : "",
      name.c_str());
  return false;
}

/** What -method auto means for an input: dense mode where the keyframes are
 * organized RGB-D frames (the surface between features is known), sparse
 * mode where they are sparse feature clouds. Other methods are kept. */
inline KeyframeMethod
resolveKeyframeMethod (KeyframeMethod method, bool organized_keyframes)
{
  if (method != KeyframeMethod::Auto)
    return method;
  return organized_keyframes ? KeyframeMethod::Dense : KeyframeMethod::Sparse;
}

/** Help text of the options applyKeyframeOptions and applyLccpOptions read. */
inline const char*
keyframeOptionsHelp ()
{
  return "    -method M        : keyframe stage: auto (default: dense on organized "
         "RGB-D keyframes, sparse\n"
         "                       on sparse ones: the best of the project for the "
         "input), paper (the\n"
         "                       paper's defaults, its faithful reproduction), sparse "
         "(sigma 0.175,\n"
         "                       merging stops before the costliest merge or at "
         "association 1e-5;\n"
         "                       chosen on mOSD learn), dense (alpha 1, sigma\n"
         "                       1.5, depth-edge term on the organized RGB-D frame, "
         "merging stops at\n"
         "                       association 0.5 instead of the AIC) or\n"
         "                       lccp (PCL supervoxels + LCCP on the organized frame, "
         "each feature\n"
         "                       taking its point's segment); dense and lccp need "
         "organized keyframes\n"
         "                       (an RGB-D sequence or an organized PCD)\n"
         "    -lccp_voxel V    : lccp: supervoxel voxel size, m (default 0.0075)\n"
         "    -lccp_seed S     : lccp: supervoxel seed size, m (default 0.03)\n"
         "    -lccp_concavity D: lccp: concavity tolerance, degrees (default 20)\n"
         "    -alpha A         : weight of geometry in Eq. 2 (by -method: paper and "
         "sparse 10, dense 1)\n"
         "    -beta B          : weight of the number of clusters in the AIC (paper "
         "only: 5)\n"
         "    -sigma F         : sigma as a fraction of each distance's range (by "
         "-method: paper 0.4,\n"
         "                       sparse 0.175, dense 1.5)\n"
         "    -sigma_geom G    : sigma of dGeom itself, a fraction of depth, instead "
         "of "
         "-sigma of its\n"
         "                       range (default 0, i.e. the range; 0.1 holds sparse "
         "mode on whole frames)\n"
         "    -geom_knn K -geom_quantile Q -geom_factor F -geom_local 0|1 :\n"
         "                       sigma of dGeom = F x the Q quantile of each feature's "
         "dGeom to its K-th\n"
         "                       nearest feature (local 1: one per feature; K 0, the "
         "default: off)\n"
         "    -min_association F: sparse and dense: association below which merging "
         "stops (by -method:\n"
         "                       sparse 1e-5, dense 0.5)\n"
         "    -patch P         : patch side, pixels (default 15)\n"
         "    -bins N          : histogram bins per channel (default 16)\n";
}

/** Reads -method, -alpha, -beta, -sigma, -min_association, -patch and -bins into
 * \a kc (-method first, the others override it; sparse and dense: the
 * presets of KeyframeClusteringParameters). -method auto becomes dense or sparse by
 * \a organized_keyframes (resolveKeyframeMethod). \a method (optional)
 * receives the method applied. \return false, after printing why, on an
 * invalid value. \a allow_masks: -method masks is accepted (the caller
 * sets the MaskKeyframeSegmenter). */
template <typename PointT>
bool
applyKeyframeOptions (int argc,
                      char** argv,
                      pcl::live_cluster::KeyframeClustering<PointT>& kc,
                      KeyframeMethod* method_out = nullptr,
                      bool organized_keyframes = false,
                      bool allow_masks = false)
{
  using namespace pcl::console;
  KeyframeMethod method = KeyframeMethod::Auto;
  if (!parseKeyframeMethod (argc, argv, method, allow_masks))
    return false;
  method = resolveKeyframeMethod (method, organized_keyframes);
  if (method_out)
    *method_out = method;
  if (method == KeyframeMethod::Sparse)
    kc.setParameters (pcl::live_cluster::KeyframeClusteringParameters::sparse());
  else if (method == KeyframeMethod::Dense)
    kc.setParameters (pcl::live_cluster::KeyframeClusteringParameters::dense());
  float alpha = kc.getAlpha(), sigma = kc.getSigmaFraction(),
        sigma_geom = kc.getGeometrySigma();
  double beta = kc.getBeta(), min_association = kc.getMinAssociation();
  int patch = kc.getPatchSize(), bins = kc.getBinsPerChannel();
  parse_argument (argc, argv, "-alpha", alpha);
  parse_argument (argc, argv, "-beta", beta);
  parse_argument (argc, argv, "-sigma", sigma);
  parse_argument (argc, argv, "-sigma_geom", sigma_geom);
  const pcl::live_cluster::KeyframeClusteringParameters& current = kc.getParameters();
  int knn = current.geom_neighbours, local = current.geom_local_scale ? 1 : 0;
  float quantile = current.geom_neighbour_quantile,
        factor = current.geom_neighbour_factor;
  parse_argument (argc, argv, "-geom_knn", knn);
  parse_argument (argc, argv, "-geom_quantile", quantile);
  parse_argument (argc, argv, "-geom_factor", factor);
  parse_argument (argc, argv, "-geom_local", local);
  parse_argument (argc, argv, "-min_association", min_association);
  parse_argument (argc, argv, "-patch", patch);
  parse_argument (argc, argv, "-bins", bins);
  if (!(alpha >= 0.0f) || !(beta >= 0.0) || !(sigma > 0.0f) || !(sigma_geom >= 0.0f) ||
      knn < 0 || !(quantile >= 0.0f) || !(quantile <= 1.0f) || !(factor > 0.0f) ||
      !(min_association >= 0.0) || patch < 1 || bins < 1 || bins > 256) {
    print_error ("Invalid keyframe parameters: alpha >= 0, beta >= 0, sigma > 0, "
                 "sigma_geom >= 0, geom_knn >= 0, 0 <= geom_quantile <= 1, "
                 "geom_factor > 0, "
                 "min_association >= 0, patch >= 1, "
                 "1 <= bins <= 256.\n");
    return false;
  }
  kc.setAlpha (alpha);
  kc.setBeta (beta);
  kc.setSigmaFraction (sigma);
  kc.setGeometrySigma (sigma_geom);
  kc.setGeometryNeighbourScale (knn, quantile, factor, local != 0);
  kc.setMinAssociation (min_association);
  kc.setPatchSize (patch);
  kc.setBinsPerChannel (bins);
  return true;
}

/** Reads -lccp_voxel, -lccp_seed and -lccp_concavity into \a lccp. \return
 * false, after printing why, on an invalid value. */
template <typename PointT>
bool
applyLccpOptions (int argc,
                  char** argv,
                  pcl::live_cluster::LccpKeyframeSegmenter<PointT>& lccp)
{
  using namespace pcl::console;
  float voxel = lccp.getVoxelResolution(), seed = lccp.getSeedResolution(),
        concavity = lccp.getConcavityTolerance();
  parse_argument (argc, argv, "-lccp_voxel", voxel);
  parse_argument (argc, argv, "-lccp_seed", seed);
  parse_argument (argc, argv, "-lccp_concavity", concavity);
  if (!(voxel > 0.0f) || !(seed > voxel) || !(concavity >= 0.0f) ||
      !(concavity <= 180.0f)) {
    print_error ("Invalid LCCP parameters: -lccp_voxel > 0, -lccp_seed > -lccp_voxel, "
                 "0 <= -lccp_concavity <= 180.\n");
    return false;
  }
  lccp.setVoxelResolution (voxel);
  lccp.setSeedResolution (seed);
  lccp.setConcavityTolerance (concavity);
  return true;
}
/** The grid unorganized single views are re-projected into (-intrinsics, -size). */
struct ReprojectionOptions {
  pcl::live_cluster::PinholeIntrinsics K; ///< invalid: no re-projection
  int width = 640, height = 480;
};

/** Reads -intrinsics fx,fy,cx,cy and -size WxH (default 640x480). \return
 * false, after printing why, on an invalid value. */
inline bool
parseReprojectionOptions (int argc, char** argv, ReprojectionOptions& options)
{
  std::string k_text, size_text;
  pcl::console::parse_argument (argc, argv, "-intrinsics", k_text);
  pcl::console::parse_argument (argc, argv, "-size", size_text);
  if ((!k_text.empty() && !pcl::live_cluster::parseIntrinsics (k_text, options.K)) ||
      (!size_text.empty() &&
       !pcl::live_cluster::parseImageSize (size_text, options.width, options.height))) {
    pcl::console::print_error (
        "-intrinsics needs fx,fy,cx,cy (positive focal lengths), -size WxH.\n");
    return false;
  }
  return true;
}

/** The grid of an organized keyframe fixes each point's pixel: a VIEWPOINT
 * under which the points lie behind the camera or off their cells is
 * replaced by the convention that explains the grid
 * (resolveOrganizedViewpoint), said in one line naming \a file.
 * \return true when the viewpoint was replaced. */
template <typename PointT>
bool
correctOrganizedViewpoint (pcl::PointCloud<PointT>& cloud, const std::string& file)
{
  const auto viewpoint = pcl::live_cluster::resolveOrganizedViewpoint (cloud);
  if (!viewpoint.message.empty())
    pcl::console::print_warn ("%s: %s\n", file.c_str(), viewpoint.message.c_str());
  if (!viewpoint.changed)
    return false;
  cloud.sensor_origin_ = viewpoint.origin;
  cloud.sensor_orientation_ = viewpoint.orientation;
  return true;
}
} // namespace plc_apps
