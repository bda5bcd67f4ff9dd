/*
 * pcl_live_cluster_eval: scores keyframe clustering against ground truth,
 * next to PCL's own segmentation methods on the same features.
 *
 *   pcl_live_cluster_eval mosd DIR [-json out.json] [-methods a,b,...] [options]
 *
 * For every organized labelled PointXYZRGBL scene in DIR (the mOSD format),
 * detects up to 300 features, clusters them with every selected method, and
 * scores the clusters against the per-object labels at those features (ARI,
 * NMI, clusters holding features vs objects). The time of a method includes
 * the feature detection, so that all rows pay for the same front end.
 *
 * Methods: paper (KeyframeClustering, paper defaults) and paper-best-level;
 * dense (KeyframeClustering + DepthEdgeTerm) and dense-best-level; on the
 * features only: euclidean (EuclideanClusterExtraction), conditional
 * (ConditionalEuclideanClustering with a colour condition); on the dense
 * cloud, each feature taking its point's segment: plane-euclidean
 * (SACSegmentation + EuclideanClusterExtraction), region-growing
 * (RegionGrowingRGB), lccp (LccpKeyframeSegmenter: supervoxels + LCCP).
 */
#include <pcl/common/angles.h>
#include <pcl/common/io.h>
#include <pcl/common/point_tests.h>
#include <pcl/common/time.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/conditional_euclidean_clustering.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/region_growing_rgb.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/ModelCoefficients.h>

#include "keyframe_options.h"
#include <pcl_live_cluster/evaluation/clustering_metrics.h>
#include <pcl_live_cluster/evaluation/mosd.h>
#include <pcl_live_cluster/evaluation/sequence_evaluation.h>
#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/depth_degradation.h>
#include <pcl_live_cluster/frontend/feature_detection.h>
#include <pcl_live_cluster/frontend/organized_projection.h>
#include <pcl_live_cluster/frontend/whole_frame.h>
#include <pcl_live_cluster/io/keyframe_io.h>
#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>
#include <pcl_live_cluster/keyframe/extensions/lccp_keyframe_segmenter.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>

using namespace pcl::console;
namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace {
using PointT = pcl::PointXYZRGBL;
using Cloud = pcl::PointCloud<PointT>;

struct Score {
  double ari = 0.0, nmi = 0.0, clusters = 0.0, ms = 0.0;
};

struct SceneResult {
  std::string name;
  int index = -1;
  std::size_t features = 0;
  int objects = 0;
  std::map<std::string, Score> scores;
  bool synthetic = false;
  std::string category,
      content; ///< category reported; category by content (mosdContentCategory)
};

Score
score (const std::vector<pcl::PointIndices>& clusters,
       const pcl::Indices& features,
       const std::map<pcl::index_t, std::int64_t>& truth,
       double ms)
{
  std::map<pcl::index_t, std::int64_t> predicted;
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto idx : clusters[c].indices)
      predicted[idx] = static_cast<std::int64_t> (c);
  std::vector<std::int64_t> a, b;
  std::int64_t unclustered = -1;
  std::set<std::int64_t> used;
  for (const auto idx : features) {
    a.push_back (truth.at (idx));
    const auto it = predicted.find (idx);
    b.push_back (it != predicted.end() ? it->second
                                       : unclustered--); // a feature left out is alone
    used.insert (b.back());
  }
  Score s;
  s.ari = plc::adjustedRandIndex (a, b);
  s.nmi = plc::normalizedMutualInformation (a, b);
  // Clusters that hold features (dense methods also have segments without any).
  s.clusters = static_cast<double> (used.size());
  s.ms = ms;
  return s;
}

/** Groups the features by the label of their point (label < 0: alone). With
 * \a width > 0 (organized), a feature whose point has no label takes the most
 * common label of the (2 radius + 1)^2 pixels around it, if any: corner
 * features often sit on points without a normal or a region. */
std::vector<pcl::PointIndices>
featuresBySegment (const pcl::Indices& features,
                   const std::vector<int>& point_label,
                   int width = 0,
                   int radius = 3)
{
  std::map<int, pcl::PointIndices> by;
  std::vector<pcl::PointIndices> out;
  const int height = width > 0 ? static_cast<int> (point_label.size()) / width : 0;
  for (const auto idx : features) {
    int l = point_label[static_cast<std::size_t> (idx)];
    if (l < 0 && width > 0) {
      std::map<int, int> votes;
      const int u0 = static_cast<int> (idx) % width,
                v0 = static_cast<int> (idx) / width;
      for (int v = std::max (0, v0 - radius); v <= std::min (height - 1, v0 + radius);
           ++v)
        for (int u = std::max (0, u0 - radius); u <= std::min (width - 1, u0 + radius);
             ++u)
          if (point_label[static_cast<std::size_t> (v) * width + u] >= 0)
            ++votes[point_label[static_cast<std::size_t> (v) * width + u]];
      int best = 0;
      for (const auto& [label, n] : votes)
        if (n > best) {
          best = n;
          l = label;
        }
    }
    if (l < 0) {
      out.emplace_back();
      out.back().indices.push_back (idx);
    }
    else
      by[l].indices.push_back (idx);
  }
  for (auto& kv : by)
    out.push_back (std::move (kv.second));
  return out;
}

/** Labels every point with the index of its cluster (others -1). */
std::vector<int>
labelsFromClusters (std::size_t points,
                    const std::vector<pcl::PointIndices>& clusters,
                    int first = 0)
{
  std::vector<int> label (points, -1);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto idx : clusters[c].indices)
      label[static_cast<std::size_t> (idx)] = first + static_cast<int> (c);
  return label;
}

struct Parameters {
  // feature-only
  float ec_tolerance = 0.05f;
  float cec_tolerance = 0.05f;
  float cec_colour = 60.0f;
  // dense
  float pe_plane = 0.01f;
  float pe_tolerance = 0.01f;
  int pe_min_size = 1;
  float rg_distance = 0.01f;
  // RegionGrowingRGB: chosen on 9 learn scenes (every fifth): the normal test
  // at 3 degrees is what separates objects from the table; colour (10/10
  // before) alone leaks across blurred borders and splits textured boxes.
  // Then on 9 others (learn2, 7, ..., 42): the colour tests (40/40 before:
  // 0.65 on all 45) cost more than they give, so 255 turns them off (0.715);
  // the normal test stays sharp (2.75 / 3.25 degrees: 0.59 / 0.70 on those 9
  // against 0.74 at 3).
  float rg_point_colour = 255.0f;
  float rg_region_colour = 255.0f;
  int rg_min_size = 600;
  int rg_neighbours = 30;
  float rg_smoothness = 3.0f; // degrees; 0: no normal test
  float rg_curvature = 10.0f; // high: no point is kept from seeding by its curvature
  float rg_normal_smoothing = 10.0f,
        rg_depth_change = 0.02f; // IntegralImageNormalEstimation
  float lccp_voxel = 0.0075f, lccp_seed = 0.03f, lccp_concavity = 20.0f,
        lccp_smoothness = 0.1f;
  int lccp_min_size = 3;
  // dense mode of KeyframeClustering
  float dense_alpha = 10.0f, dense_sigma = 0.4f;
  double dense_beta = 5.0;
  plc::LevelSelection dense_level = plc::LevelSelection::Association;
  double dense_association = 0.5, dense_small = 0.02;
  plc::DepthEdgeTerm<PointT> edges;
  // sparse mode of KeyframeClustering (useSparseMode defaults; -sparse_* options)
  float sparse_alpha = 0.0f, sparse_sigma = 0.0f;
  plc::LevelSelection sparse_level = plc::LevelSelection::MergeCost;
  double sparse_beta = 5.0, sparse_merge_cost = 0.2, sparse_association = 0.1,
         sparse_small = 0.0;
};

/** The level choice of \a level with its threshold(s), for the method descriptions. */
std::string
describeLevel (plc::LevelSelection level,
               double beta,
               double merge_cost,
               double association,
               double small)
{
  char buf[160];
  if (level == plc::LevelSelection::Association)
    std::snprintf (buf,
                   sizeof buf,
                   "merges of association >= %g (clusters < %g of the features: any)",
                   association,
                   small);
  else if (level == plc::LevelSelection::Aic)
    std::snprintf (buf, sizeof buf, "AIC beta %g", beta);
  else if (level == plc::LevelSelection::CostliestMerge)
    std::snprintf (buf,
                   sizeof buf,
                   "before the costliest merge or a merge of association < %g",
                   association);
  else if (level == plc::LevelSelection::PointCost)
    std::snprintf (buf,
                   sizeof buf,
                   "before the first merge raising the residual by > %g per point "
                   "(smaller side >= %g of "
                   "the features)",
                   merge_cost,
                   small);
  else
    std::snprintf (buf, sizeof buf, "merge cost %g", merge_cost);
  return buf;
}

std::string
describe (const std::string& m,
          const Parameters& p,
          float alpha,
          double beta,
          float sigma,
          int patch,
          int bins)
{
  char buf[768];
  if (m == "sparse") {
    std::snprintf (buf,
                   sizeof buf,
                   "KeyframeClustering sparse mode: alpha %g, sigma %g, level: %s (no "
                   "depth between features)",
                   p.sparse_alpha,
                   p.sparse_sigma,
                   describeLevel (p.sparse_level,
                                  p.sparse_beta,
                                  p.sparse_merge_cost,
                                  p.sparse_association,
                                  p.sparse_small)
                       .c_str());
    return buf;
  }
  if (m == "paper" || m == "paper-best-level")
    std::snprintf (buf,
                   sizeof buf,
                   "alpha %g, beta %g, sigma %g, patch %d, bins %d%s",
                   alpha,
                   beta,
                   sigma,
                   patch,
                   bins,
                   m == "paper"
                       ? ""
                       : "; level of the merge hierarchy picked with the ground truth");
  else if (m == "dense-best-level")
    std::snprintf (buf,
                   sizeof buf,
                   "dense, level of the merge hierarchy picked with the ground truth");
  else if (m == "dense") {
    char level[160];
    if (p.dense_level == plc::LevelSelection::Association)
      std::snprintf (level,
                     sizeof level,
                     "merges of association >= %g (clusters < %g of the features: any)",
                     p.dense_association,
                     p.dense_small);
    else if (p.dense_level == plc::LevelSelection::Aic)
      std::snprintf (level, sizeof level, "AIC beta %g", p.dense_beta);
    else
      std::snprintf (level, sizeof level, "merge cost");
    std::snprintf (
        buf,
        sizeof buf,
        "alpha %g, sigma %g, level: %s + DepthEdgeTerm (penalty %g, step %g px, <= %d "
        "samples, fold %g, "
        "jump %g (far side %g behind chord), invalid <= %d, max %g px, concavity %g "
        "deg, occluder bridge %g deg, normal radius %d px, fold noise factor %g)",
        p.dense_alpha,
        p.dense_sigma,
        level,
        p.edges.getPenalty(),
        p.edges.getSampleStep(),
        p.edges.getMaxSamples(),
        p.edges.getFoldTolerance(),
        p.edges.getDepthJumpRatio(),
        p.edges.getJumpChordTolerance(),
        p.edges.getMaxInvalidSamples(),
        p.edges.getMaxPixelDistance(),
        p.edges.getConcavityAngle(),
        p.edges.getOccluderBridgeAngle(),
        p.edges.getNormalRadius(),
        p.edges.getFoldNoiseFactor());
  }
  else if (m == "euclidean")
    std::snprintf (
        buf,
        sizeof buf,
        "EuclideanClusterExtraction on the features, tolerance %g m, min size 1",
        p.ec_tolerance);
  else if (m == "conditional")
    std::snprintf (buf,
                   sizeof buf,
                   "ConditionalEuclideanClustering on the features, tolerance %g m, "
                   "|patch-mean RGB difference| < %g",
                   p.cec_tolerance,
                   p.cec_colour);
  else if (m == "plane-euclidean")
    std::snprintf (buf,
                   sizeof buf,
                   "SACSegmentation plane RANSAC %g m, then EuclideanClusterExtraction "
                   "%g m (min size %d) on the rest",
                   p.pe_plane,
                   p.pe_tolerance,
                   p.pe_min_size);
  else if (m == "region-growing")
    std::snprintf (buf,
                   sizeof buf,
                   "RegionGrowingRGB, distance %g m, point colour %g, region colour "
                   "%g, min size %d, %d neighbours, "
                   "normal test %g deg (0: off; IntegralImageNormalEstimation, "
                   "smoothing %g px, depth change %g), "
                   "curvature %g; a feature outside every region takes the majority "
                   "region of its 7x7 pixels",
                   p.rg_distance,
                   p.rg_point_colour,
                   p.rg_region_colour,
                   p.rg_min_size,
                   p.rg_neighbours,
                   p.rg_smoothness,
                   p.rg_normal_smoothing,
                   p.rg_depth_change,
                   p.rg_curvature);
  else if (m == "lccp")
    std::snprintf (buf,
                   sizeof buf,
                   "SupervoxelClustering voxel %g m, seed %g m, single camera "
                   "transform + LCCPSegmentation "
                   "concavity %g deg, smoothness %g, sanity check, min segment %d",
                   p.lccp_voxel,
                   p.lccp_seed,
                   p.lccp_concavity,
                   p.lccp_smoothness,
                   p.lccp_min_size);
  else
    buf[0] = '\0';
  return buf;
}

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s mosd DIR [options] | sequence RESULT_DIR [RESULT_DIR "
               "...] TRUTH [-json f] [-match m]\n",
               name);
  print_info (
      "  sequence: scores pcl_live_cluster_sequence output folders against the objects "
      "of the synthetic\n"
      "            scene TRUTH (a pcl_live_cluster_synthetic sequence folder): "
      "persistent and single-keyframe\n"
      "            ARI/NMI, id stability, and the agreement of every two runs on "
      "features matched within\n"
      "            -match metres (default 0.01)\n"
      "  mosd DIR : every organized labelled PointXYZRGBL PCD in DIR (mOSD labels)\n"
      "  options:\n"
      "  mosd - ...: no files, only the -synthetic scenes\n"
      "    -json FILE        : also write the results as JSON\n"
      "    -per_point        : also score every labelled point: sparse and dense "
      "spread to the points as\n"
      "                        pcl_live_cluster_keyframe -label_all does, lccp by its "
      "segments\n"
      "    -categories FILE|content : per-category rows by FILE (lines \"SCENE "
      "CATEGORY\", SCENE a file\n"
      "                        stem, a range test0-15 or a regex; scenes it does not "
      "name: by content) or by the\n"
      "                        scenes' labels (content: 5+ objects,\n"
      "                        stacked, occluded, apart; mosdSceneContent); default: "
      "learnN by the learn\n"
      "                        split's ranges, any other scene by content\n"
      "    -synthetic N      : also N generated hard tabletops (5-20 objects, "
      "stacked/touching boxes, occluders,\n"
      "                        clutter; kinds in turn), scored apart (rows 'syn ...')\n"
      "    -synthetic_seed S : seed of the first generated scene (default 1; scene k: "
      "S + k)\n"
      "    -synthetic_depth D: their depth degradation (default "
      "noise:0.0028+blobs:0.05, z^2 noise and\n"
      "                        holes at borders; none: exact depth)\n"
      "    -methods a,b,...  : of paper (with paper-best-level), sparse, dense (with "
      "dense-best-level), euclidean,\n"
      "                        conditional, plane-euclidean, region-growing, lccp "
      "(default: all)\n"
      "    -max_features N   : features detected per scene (default 300)\n"
      "    -intrinsics fx,fy,cx,cy [-size WxH] : re-project unorganized scenes (NaNs "
      "removed) into the\n"
      "                        organized grid of these intrinsics (default size "
      "640x480) instead of\n"
      "                        refusing them\n"
      "    -alpha A -beta B -sigma F -patch P -bins N : KeyframeClustering parameters "
      "(paper rows)\n"
      "    -dense_alpha A -dense_beta B -dense_sigma F : KeyframeClustering parameters "
      "of the dense row\n"
      "    -dense_penalty D -dense_step PX -dense_samples N -dense_fold F -dense_jump "
      "F -dense_jump_chord F\n"
      "    -dense_invalid N -dense_maxpx PX -dense_fill 0|1 -dense_smooth 0|1 "
      "-dense_concavity DEG\n"
      "    -dense_bridge DEG -dense_normal_radius PX -dense_fold_noise K "
      "-dense_convex_bridge DEG :\n"
      "                        DepthEdgeTerm parameters of the\n"
      "                        dense row\n"
      "    -dense_plane F    : dense row: features on one large plane are not cut "
      "(default 0.9;\n"
      "                        0: off; DepthEdgeTerm::setPlaneJoinFraction)\n"
      "    -dense_merge_cost F : dense row: choose the level by merge cost F instead "
      "of the AIC\n"
      "    -dense_assoc F    : dense row: merge while a pair of clusters has "
      "association >= F (default 0.5)\n"
      "    -dense_small F    : dense row: clusters under F of the features merge "
      "regardless (default 0.02)\n"
      "    -dense_aic        : dense row: choose the level by the AIC with -dense_beta "
      "(default 40) instead\n"
      "    -sparse_alpha A -sparse_sigma F : KeyframeClustering parameters of the "
      "sparse row (default:\n"
      "                        useSparseMode)\n"
      "    -sparse_sigma_geom G : sparse row: sigma_Geom itself, a fraction of depth, "
      "instead of\n"
      "                        -sparse_sigma of the range of dGeom (default 0, the "
      "range)\n"
      "    -sparse_select aic|cost|assoc|costliest|pointcost -sparse_threshold F "
      "-sparse_small F -sparse_beta B :\n"
      "                        level choice of the sparse row (threshold: merge cost "
      "fraction for cost,\n"
      "                        association for assoc and costliest, rise per point for "
      "pointcost)\n"
      "    -sparse_dump_levels FILE : write every level of each sparse hierarchy (k, "
      "residual, AIC, linkage,\n"
      "                        association, chosen or not, ARI) to FILE\n"
      "    -dump_levels FILE : write every level of each dense hierarchy (k, residual, "
      "AIC, linkage,\n"
      "                        association, uncut share of the merged pairs, ARI) to "
      "FILE\n"
      "    -ec_tol M -cec_tol M -cec_colour C : feature-only baselines\n"
      "    -pe_plane M -pe_tol M -pe_min N : plane removal + Euclidean clustering\n"
      "    -rg_dist M -rg_pcol C -rg_rcol C -rg_min N -rg_k N -rg_smooth DEG -rg_curv "
      "C : RegionGrowingRGB\n"
      "    -rg_nsmooth PX -rg_depth_change F : its IntegralImageNormalEstimation "
      "(defaults 10, 0.02)\n"
      "    -lccp_voxel M -lccp_seed M -lccp_concavity DEG -lccp_smooth S -lccp_min N : "
      "supervoxels + LCCP\n");
}

int
sceneIndex (const std::string& stem)
{
  std::smatch m;
  static const std::regex re ("([0-9]+)$");
  return std::regex_search (stem, m, re) ? std::stoi (m[1]) : -1;
}

/** The mean colour of the patch x patch window around each feature (finite points). */
pcl::PointCloud<pcl::PointXYZRGB>::Ptr
patchMeanColours (const Cloud& cloud, const pcl::Indices& features, int patch)
{
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr out (new pcl::PointCloud<pcl::PointXYZRGB>);
  const int w = static_cast<int> (cloud.width), h = static_cast<int> (cloud.height),
            r = patch / 2;
  for (const auto idx : features) {
    const PointT& p = cloud[idx];
    const int u0 = static_cast<int> (idx) % w, v0 = static_cast<int> (idx) / w;
    double sum[3] = {0, 0, 0};
    int count = 0;
    for (int v = std::max (0, v0 - r); v <= std::min (h - 1, v0 + r); ++v)
      for (int u = std::max (0, u0 - r); u <= std::min (w - 1, u0 + r); ++u) {
        const PointT& q = cloud (u, v);
        sum[0] += q.r;
        sum[1] += q.g;
        sum[2] += q.b;
        ++count;
      }
    pcl::PointXYZRGB f;
    f.getVector3fMap() = p.getVector3fMap();
    f.r = static_cast<std::uint8_t> (sum[0] / count + 0.5);
    f.g = static_cast<std::uint8_t> (sum[1] / count + 0.5);
    f.b = static_cast<std::uint8_t> (sum[2] / count + 0.5);
    out->push_back (f);
  }
  return out;
}

/** -per_point: ARI over every finite point with an mOSD label (label != 0)
 * of \a point_label (< 0: a point left out, alone) against the objects. */
double
perPointAri (const Cloud& cloud, const std::vector<int>& point_label)
{
  std::vector<std::int64_t> truth, found;
  for (std::size_t i = 0; i < cloud.size() && i < point_label.size(); ++i)
    if (cloud[i].label != 0 && pcl::isXYZFinite (cloud[i])) {
      truth.push_back (plc::mosdObjectLabel (cloud[i].label));
      found.push_back (point_label[i] >= 0 ? point_label[i]
                                           : -2 - static_cast<std::int64_t> (i));
    }
  return truth.empty() ? 0.0 : plc::adjustedRandIndex (truth, found);
}

/** Reads a -categories file: one "SCENE CATEGORY..." per line ('#' comments),
 * SCENE a scene's file stem, a range "PREFIXa-b" (e.g. test0-15: the stems
 * test0 .. test15) or a regular expression (ECMAScript, whole stem). */
bool
readCategoryRules (const std::string& path,
                   std::vector<std::pair<std::regex, std::string>>& rules,
                   std::string& error)
{
  std::ifstream in (path);
  if (!in) {
    error = path + ": cannot read";
    return false;
  }
  std::string line;
  int number = 0;
  static const std::regex range ("^([^0-9]*)([0-9]+)-([0-9]+)$");
  while (std::getline (in, line)) {
    ++number;
    if (line.empty() || line[0] == '#')
      continue;
    std::istringstream ss (line);
    std::string scene, category, word;
    ss >> scene;
    while (ss >> word)
      category += (category.empty() ? "" : " ") + word;
    if (scene.empty())
      continue;
    if (category.empty()) {
      error =
          path + ":" + std::to_string (number) + ": no category after '" + scene + "'";
      return false;
    }
    std::smatch m;
    std::string pattern;
    if (std::regex_match (scene, m, range)) {
      const int a = std::stoi (m[2]), b = std::stoi (m[3]);
      pattern = std::regex_replace (
                    m[1].str(), std::regex ("[.^$|()\\[\\]{}*+?\\\\]"), "\\$&") +
                "(";
      for (int k = a; k <= b; ++k)
        pattern += (k > a ? "|" : "") + std::to_string (k);
      pattern += ")";
    }
    else
      pattern = scene;
    try {
      rules.emplace_back (std::regex (pattern), category);
    }
    catch (const std::regex_error&) {
      error = path + ":" + std::to_string (number) + ": '" + scene +
              "' is not a stem, range or regex";
      return false;
    }
  }
  if (rules.empty()) {
    error = path + ": no categories";
    return false;
  }
  return true;
}

/** Maps clusters of positions in \a features back to cloud indices. */
std::vector<pcl::PointIndices>
toCloudIndices (const std::vector<pcl::PointIndices>& clusters,
                const pcl::Indices& features)
{
  std::vector<pcl::PointIndices> out (clusters.size());
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto i : clusters[c].indices)
      out[c].indices.push_back (features[static_cast<std::size_t> (i)]);
  return out;
}
} // namespace

/** `sequence RESULT_DIR [RESULT_DIR ...] TRUTH`: scores finished runs of
 * pcl_live_cluster_sequence against a synthetic scene's objects, their id
 * stability, and (several runs of the scene with different motions) their
 * agreement on shared features, the paper's consistency claim (Figure 3). */
int
evaluateSequences (int argc, char** argv)
{
  std::vector<std::string> positional;
  std::string json_path;
  double tolerance = 0.01;
  parse_argument (argc, argv, "-json", json_path);
  parse_argument (argc, argv, "-match", tolerance);
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-json" || a == "-match")
      ++i;
    else
      positional.push_back (a);
  }
  if (positional.size() < 2) {
    print_error ("Syntax is: %s sequence RESULT_DIR [RESULT_DIR ...] TRUTH [-json f] "
                 "[-match metres]\n",
                 argv[0]);
    return -1;
  }
  const fs::path truth_dir = positional.back();
  positional.pop_back();
  if (!fs::exists (truth_dir / "scene.txt")) {
    print_error ("%s: no scene.txt: TRUTH must be a sequence written by "
                 "pcl_live_cluster_synthetic\n",
                 truth_dir.c_str());
    return -1;
  }
  // The synthetic scene's geometry does not depend on its texture seed, so the
  // default scene gives the object at any 3D point.
  const plc::SyntheticScene scene;
  const plc::TruthFunction truth = [&scene] (const Eigen::Vector3d& p) {
    return scene.objectAt (p, 0.02);
  };
  std::vector<plc::SequenceRunResult> runs (positional.size());
  std::vector<plc::SequenceScore> scores;
  print_info ("%-28s %6s %7s %6s %9s %8s %9s %9s\n",
              "run",
              "feat",
              "ARI",
              "NMI",
              "clusters",
              "kf ARI",
              "stability",
              "IoU>=0.8");
  for (std::size_t r = 0; r < positional.size(); ++r) {
    std::string error;
    if (!plc::loadSequenceRun (positional[r], runs[r], error)) {
      print_error ("%s\n", error.c_str());
      return -1;
    }
    scores.push_back (plc::scoreSequenceRun (runs[r], truth));
    const auto& s = scores.back();
    print_info ("%-28s %6zu %7.3f %6.3f %4zu / %-3zu %8.3f %9.3f %5zu / %zu\n",
                positional[r].c_str(),
                s.features,
                s.ari,
                s.nmi,
                s.clusters,
                s.objects,
                s.keyframe_ari,
                s.mean_stability,
                s.objects_recovered,
                s.objects_scored);
  }
  std::vector<std::tuple<std::size_t, std::size_t, double, std::size_t>> agreement;
  for (std::size_t a = 0; a < runs.size(); ++a)
    for (std::size_t b = a + 1; b < runs.size(); ++b) {
      std::size_t shared = 0;
      const double ari = plc::crossRunAgreement (runs[a], runs[b], tolerance, &shared);
      agreement.emplace_back (a, b, ari, shared);
      print_info ("agreement %s ~ %s: ARI %.3f on %zu shared features\n",
                  positional[a].c_str(),
                  positional[b].c_str(),
                  ari,
                  shared);
    }
  if (!json_path.empty()) {
    std::ofstream json (json_path);
    json << "{\n  \"runs\": [\n";
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const auto& s = scores[r];
      json << "    {\"dir\": \"" << positional[r] << "\", \"features\": " << s.features
           << ", \"ari\": " << s.ari << ", \"nmi\": " << s.nmi
           << ", \"clusters\": " << s.clusters << ", \"objects\": " << s.objects
           << ", \"keyframe_ari\": " << s.keyframe_ari
           << ", \"stability\": " << s.mean_stability
           << ", \"mean_best_iou\": " << s.mean_best_iou
           << ", \"objects_scored\": " << s.objects_scored
           << ", \"objects_recovered\": " << s.objects_recovered << "}"
           << (r + 1 < runs.size() ? "," : "") << "\n";
    }
    json << "  ],\n  \"agreement\": [\n";
    for (std::size_t i = 0; i < agreement.size(); ++i) {
      const auto& [a, b, ari, shared] = agreement[i];
      json << "    {\"a\": " << a << ", \"b\": " << b << ", \"ari\": " << ari
           << ", \"shared\": " << shared << "}" << (i + 1 < agreement.size() ? "," : "")
           << "\n";
    }
    json << "  ]\n}\n";
    if (!json) {
      print_error ("%s: cannot write\n", json_path.c_str());
      return -1;
    }
  }
  return 0;
}

int
main (int argc, char** argv)
{
  if (argc >= 2 && std::string (argv[1]) == "sequence" &&
      !find_switch (argc, argv, "-h"))
    return evaluateSequences (argc, argv);
  if (argc < 3 || find_switch (argc, argv, "-h") || std::string (argv[1]) != "mosd") {
    printHelp (argv[0]);
    return find_switch (argc, argv, "-h") ? 0 : -1; // help is not an error
  }
  const fs::path dir = argv[2];
  std::vector<fs::path> files;
  if (dir != "-") {
    if (!fs::is_directory (dir)) {
      print_error ("%s: not a directory\n", dir.c_str());
      return -1;
    }
    for (const auto& e : fs::directory_iterator (dir))
      if (e.path().extension() == ".pcd")
        files.push_back (e.path());
  }
  std::sort (files.begin(), files.end(), [] (const fs::path& a, const fs::path& b) {
    const int ia = sceneIndex (a.stem().string()), ib = sceneIndex (b.stem().string());
    return ia != ib ? ia < ib : a < b;
  });
  // Categories of the scenes (-categories FILE | content): per-category rows
  // for any split.
  std::string categories_arg;
  parse_argument (argc, argv, "-categories", categories_arg);
  std::vector<std::pair<std::regex, std::string>> category_rules;
  if (!categories_arg.empty() && categories_arg != "content") {
    std::string error;
    if (!readCategoryRules (categories_arg, category_rules, error)) {
      print_error ("-categories: %s\n", error.c_str());
      return -1;
    }
  }
  int synthetic_scenes = 0;
  std::uint32_t synthetic_seed = 1;
  std::string synthetic_degradation = "noise:0.0028+blobs:0.05";
  parse_argument (argc, argv, "-synthetic", synthetic_scenes);
  parse_argument (argc, argv, "-synthetic_seed", synthetic_seed);
  parse_argument (argc, argv, "-synthetic_depth", synthetic_degradation);
  plc::DepthDegradation synthetic_depth;
  if (synthetic_scenes > 0 && synthetic_degradation != "none") {
    std::string error;
    if (!plc::parseDepthDegradation (synthetic_degradation, synthetic_depth, &error)) {
      print_error ("-synthetic_depth: %s\n", error.c_str());
      return -1;
    }
  }
  if (files.empty() && synthetic_scenes <= 0) {
    print_error ("%s: no .pcd files\n", dir.c_str());
    return -1;
  }
  struct SceneSource {
    std::string name;
    bool synthetic = false;
    fs::path file;
    int kind = 0; // synthetic: its plc::HardTabletopKind
    std::uint32_t seed = 0;
  };
  std::vector<SceneSource> sources;
  for (const auto& f : files)
    sources.push_back ({f.stem().string(), false, f, 0, 0});
  for (int k = 0; k < synthetic_scenes; ++k) {
    const auto kind = plc::allHardTabletopKinds()[static_cast<std::size_t> (k) %
                                                  plc::allHardTabletopKinds().size()];
    SceneSource s;
    s.seed = synthetic_seed + static_cast<std::uint32_t> (k);
    s.name = "syn-" + plc::hardTabletopKindName (kind) + "-" + std::to_string (s.seed);
    s.synthetic = true;
    s.kind = static_cast<int> (kind);
    sources.push_back (s);
  }

  plc::FeatureDetectionParameters detection;
  plc::KeyframeClustering<PointT> kc;
  float alpha = kc.getAlpha(), sigma = kc.getSigmaFraction();
  double beta = kc.getBeta();
  int patch = kc.getPatchSize(), bins = kc.getBinsPerChannel();
  std::string json_path, methods_arg;
  parse_argument (argc, argv, "-max_features", detection.max_features);
  plc_apps::ReprojectionOptions reprojection;
  if (!plc_apps::parseReprojectionOptions (argc, argv, reprojection))
    return -1;
  const plc::PinholeIntrinsics& reproject_K = reprojection.K;
  const int reproject_width = reprojection.width,
            reproject_height = reprojection.height;
  parse_argument (argc, argv, "-alpha", alpha);
  parse_argument (argc, argv, "-beta", beta);
  parse_argument (argc, argv, "-sigma", sigma);
  parse_argument (argc, argv, "-patch", patch);
  parse_argument (argc, argv, "-bins", bins);
  parse_argument (argc, argv, "-json", json_path);
  parse_argument (argc, argv, "-methods", methods_arg);
  kc.setAlpha (alpha);
  kc.setBeta (beta);
  kc.setSigmaFraction (sigma);
  kc.setPatchSize (patch);
  kc.setBinsPerChannel (bins);
  detection.border = patch / 2;

  // Parameters of the other methods: the defaults are the ones chosen on the
  // learn scenes (README), the options serve to re-run that choice.
  Parameters p;
  // Dense mode: the parameters chosen on learn (depth_edge_term.h).
  const plc::DenseModeParameters dense_defaults;
  p.dense_alpha = dense_defaults.alpha;
  p.dense_beta = dense_defaults.beta;
  p.dense_sigma = dense_defaults.sigma_fraction;
  parse_argument (argc, argv, "-ec_tol", p.ec_tolerance);
  parse_argument (argc, argv, "-cec_tol", p.cec_tolerance);
  parse_argument (argc, argv, "-cec_colour", p.cec_colour);
  parse_argument (argc, argv, "-pe_plane", p.pe_plane);
  parse_argument (argc, argv, "-pe_tol", p.pe_tolerance);
  parse_argument (argc, argv, "-pe_min", p.pe_min_size);
  parse_argument (argc, argv, "-rg_dist", p.rg_distance);
  parse_argument (argc, argv, "-rg_pcol", p.rg_point_colour);
  parse_argument (argc, argv, "-rg_rcol", p.rg_region_colour);
  parse_argument (argc, argv, "-rg_min", p.rg_min_size);
  parse_argument (argc, argv, "-rg_k", p.rg_neighbours);
  parse_argument (argc, argv, "-rg_smooth", p.rg_smoothness);
  parse_argument (argc, argv, "-rg_curv", p.rg_curvature);
  parse_argument (argc, argv, "-rg_nsmooth", p.rg_normal_smoothing);
  parse_argument (argc, argv, "-rg_depth_change", p.rg_depth_change);
  parse_argument (argc, argv, "-lccp_voxel", p.lccp_voxel);
  parse_argument (argc, argv, "-lccp_seed", p.lccp_seed);
  parse_argument (argc, argv, "-lccp_concavity", p.lccp_concavity);
  parse_argument (argc, argv, "-lccp_smooth", p.lccp_smoothness);
  parse_argument (argc, argv, "-lccp_min", p.lccp_min_size);
  parse_argument (argc, argv, "-dense_alpha", p.dense_alpha);
  parse_argument (argc, argv, "-dense_beta", p.dense_beta);
  parse_argument (argc, argv, "-dense_sigma", p.dense_sigma);
  {
    float penalty = p.edges.getPenalty(), step = p.edges.getSampleStep(),
          fold = p.edges.getFoldTolerance(), jump = p.edges.getDepthJumpRatio(),
          maxpx = p.edges.getMaxPixelDistance(),
          jump_chord = p.edges.getJumpChordTolerance();
    int samples = p.edges.getMaxSamples(), invalid = p.edges.getMaxInvalidSamples();
    float concavity = p.edges.getConcavityAngle();
    int normal_radius = p.edges.getNormalRadius();
    float bridge = p.edges.getOccluderBridgeAngle(),
          fold_noise = p.edges.getFoldNoiseFactor();
    parse_argument (argc, argv, "-dense_fold_noise", fold_noise);
    float plane_join = p.edges.getPlaneJoinFraction();
    parse_argument (argc, argv, "-dense_plane", plane_join);
    p.edges.setPlaneJoinFraction (plane_join);
    float convex_bridge = p.edges.getConvexBridgeAngle();
    parse_argument (argc, argv, "-dense_convex_bridge", convex_bridge);
    p.edges.setConvexBridgeAngle (convex_bridge);
    p.edges.setFoldNoiseFactor (fold_noise);
    parse_argument (argc, argv, "-dense_bridge", bridge);
    p.edges.setOccluderBridgeAngle (bridge);
    parse_argument (argc, argv, "-dense_concavity", concavity);
    parse_argument (argc, argv, "-dense_normal_radius", normal_radius);
    p.edges.setConcavityAngle (concavity);
    p.edges.setNormalRadius (normal_radius);
    parse_argument (argc, argv, "-dense_penalty", penalty);
    parse_argument (argc, argv, "-dense_step", step);
    parse_argument (argc, argv, "-dense_samples", samples);
    parse_argument (argc, argv, "-dense_fold", fold);
    parse_argument (argc, argv, "-dense_jump", jump);
    parse_argument (argc, argv, "-dense_jump_chord", jump_chord);
    parse_argument (argc, argv, "-dense_invalid", invalid);
    parse_argument (argc, argv, "-dense_maxpx", maxpx);
    int fill = p.edges.getFillHoles() ? 1 : 0,
        smooth = p.edges.getSmoothDepth() ? 1 : 0;
    parse_argument (argc, argv, "-dense_fill", fill);
    parse_argument (argc, argv, "-dense_smooth", smooth);
    p.edges.setFillHoles (fill != 0);
    p.edges.setSmoothDepth (smooth != 0);
    p.edges.setPenalty (penalty);
    p.edges.setSampleStep (step);
    p.edges.setMaxSamples (samples);
    p.edges.setFoldTolerance (fold);
    p.edges.setDepthJumpRatio (jump);
    p.edges.setJumpChordTolerance (jump_chord);
    p.edges.setMaxInvalidSamples (invalid);
    p.edges.setMaxPixelDistance (maxpx);
  }

  const std::vector<std::string> all = {"paper",
                                        "paper-best-level",
                                        "sparse",
                                        "dense",
                                        "dense-best-level",
                                        "euclidean",
                                        "conditional",
                                        "plane-euclidean",
                                        "region-growing",
                                        "lccp"};
  std::vector<std::string> methods;
  if (methods_arg.empty())
    methods = all;
  else {
    std::set<std::string> asked;
    std::stringstream ss (methods_arg);
    for (std::string m; std::getline (ss, m, ',');) {
      if (std::find (all.begin(), all.end(), m) == all.end()) {
        print_error ("-methods: unknown method '%s'\n", m.c_str());
        return -1;
      }
      asked.insert (m);
    }
    if (asked.count ("paper"))
      asked.insert ("paper-best-level"); // one run gives both rows
    if (asked.count ("paper-best-level"))
      asked.insert ("paper");
    if (asked.count ("dense"))
      asked.insert ("dense-best-level");
    if (asked.count ("dense-best-level"))
      asked.insert ("dense");
    for (const auto& m : all)
      if (asked.count (m))
        methods.push_back (m);
  }
  const auto wants = [&methods] (const std::string& m) {
    return std::find (methods.begin(), methods.end(), m) != methods.end();
  };

  // Sparse mode: features and image only (KeyframeClustering::useSparseMode).
  plc::KeyframeClustering<PointT> sparse;
  sparse.useSparseMode();
  sparse.setPatchSize (patch);
  sparse.setBinsPerChannel (bins);
  {
    float sparse_alpha = sparse.getAlpha(), sparse_sigma = sparse.getSigmaFraction(),
          sparse_sigma_geom = sparse.getGeometrySigma();
    double sparse_beta = sparse.getBeta(), threshold = -1.0,
           small = sparse.getSmallClusterFraction();
    std::string select;
    parse_argument (argc, argv, "-sparse_alpha", sparse_alpha);
    parse_argument (argc, argv, "-sparse_sigma", sparse_sigma);
    parse_argument (argc, argv, "-sparse_sigma_geom", sparse_sigma_geom);
    parse_argument (argc, argv, "-sparse_beta", sparse_beta);
    parse_argument (argc, argv, "-sparse_select", select);
    parse_argument (argc, argv, "-sparse_threshold", threshold);
    parse_argument (argc, argv, "-sparse_small", small);
    sparse.setAlpha (sparse_alpha);
    sparse.setSigmaFraction (sparse_sigma);
    sparse.setGeometrySigma (sparse_sigma_geom);
    sparse.setBeta (sparse_beta);
    sparse.setSmallClusterFraction (small);
    if (select == "aic")
      sparse.setLevelSelection (plc::LevelSelection::Aic);
    else if (select == "cost")
      sparse.setLevelSelection (plc::LevelSelection::MergeCost);
    else if (select == "assoc")
      sparse.setLevelSelection (plc::LevelSelection::Association);
    else if (select == "costliest")
      sparse.setLevelSelection (plc::LevelSelection::CostliestMerge);
    else if (select == "pointcost")
      sparse.setLevelSelection (plc::LevelSelection::PointCost);
    else if (!select.empty()) {
      print_error ("-sparse_select: unknown level choice '%s' (aic, cost, assoc, "
                   "costliest, pointcost)\n",
                   select.c_str());
      return -1;
    }
    if (threshold >= 0.0 &&
        sparse.getLevelSelection() == plc::LevelSelection::MergeCost)
      sparse.setMergeCostFraction (threshold);
    else if (threshold >= 0.0 &&
             (sparse.getLevelSelection() == plc::LevelSelection::Association ||
              sparse.getLevelSelection() == plc::LevelSelection::CostliestMerge))
      sparse.setMinAssociation (threshold);
    else if (threshold >= 0.0 &&
             sparse.getLevelSelection() == plc::LevelSelection::PointCost)
      sparse.setPointCost (threshold);
    p.sparse_alpha = sparse.getAlpha();
    p.sparse_sigma = sparse.getSigmaFraction();
    p.sparse_level = sparse.getLevelSelection();
    p.sparse_beta = sparse.getBeta();
    p.sparse_merge_cost = sparse.getLevelSelection() == plc::LevelSelection::PointCost
                              ? sparse.getPointCost()
                              : sparse.getMergeCostFraction();
    p.sparse_association = sparse.getMinAssociation();
    p.sparse_small = sparse.getSmallClusterFraction();
  }
  std::string sparse_levels_path;
  parse_argument (argc, argv, "-sparse_dump_levels", sparse_levels_path);
  std::ofstream sparse_levels_out;
  if (!sparse_levels_path.empty()) {
    sparse_levels_out.open (sparse_levels_path);
    sparse_levels_out << "scene level k residual aic linkage association chosen ari\n";
  }
  plc::KeyframeClustering<PointT> dense;
  dense.setAlpha (p.dense_alpha);
  dense.setBeta (p.dense_beta);
  dense.setSigmaFraction (p.dense_sigma);
  dense.setPatchSize (patch);
  dense.setBinsPerChannel (bins);
  dense.setPairwiseTerm (
      [&p] (const Cloud& c, const pcl::Indices& f, Eigen::Ref<Eigen::MatrixXf> d) {
        p.edges.apply (c, f, d);
      });
  // Level choice of dense mode (DenseModeParameters): MinMaxCut merges while
  // the merged clusters' association is at least -dense_assoc; -dense_aic
  // brings back the AIC with -dense_beta (the previous dense mode).
  dense.setLevelSelection (dense_defaults.level_selection);
  dense.setMinAssociation (dense_defaults.min_association);
  dense.setSmallClusterFraction (dense_defaults.small_cluster_fraction);
  double dense_merge_cost = -1.0, dense_association = -1.0, dense_small = -1.0;
  parse_argument (argc, argv, "-dense_merge_cost", dense_merge_cost);
  parse_argument (argc, argv, "-dense_assoc", dense_association);
  parse_argument (argc, argv, "-dense_small", dense_small);
  if (find_switch (argc, argv, "-dense_aic"))
    dense.setLevelSelection (plc::LevelSelection::Aic);
  if (dense_merge_cost >= 0.0) {
    dense.setLevelSelection (plc::LevelSelection::MergeCost);
    dense.setMergeCostFraction (dense_merge_cost);
  }
  if (dense_association >= 0.0) {
    dense.setLevelSelection (plc::LevelSelection::Association);
    dense.setMinAssociation (dense_association);
  }
  if (dense_small >= 0.0)
    dense.setSmallClusterFraction (dense_small);
  p.dense_level = dense.getLevelSelection();
  p.dense_association = dense.getMinAssociation();
  p.dense_small = dense.getSmallClusterFraction();
  // Diagnostics: every level of each dense hierarchy, to study level choices.
  std::string levels_path;
  parse_argument (argc, argv, "-dump_levels", levels_path);
  std::ofstream levels_out;
  if (!levels_path.empty()) {
    levels_out.open (levels_path);
    levels_out << "scene level k residual aic linkage association uncut ari\n";
  }

  print_info ("Methods (time = feature detection + method, per scene):\n");
  for (const auto& m : methods)
    print_info ("  %-16s %s\n",
                m.c_str(),
                describe (m, p, alpha, beta, sigma, patch, bins).c_str());

  std::vector<SceneResult> results;
  int failures = 0;
  const bool per_point = find_switch (argc, argv, "-per_point");
  std::map<std::string, std::vector<double>>
      point_ari; // -per_point, per method and scene
  print_info ("%-12s %5s %4s", "scene", "feat", "obj");
  for (const auto& m : methods)
    print_info (" | %-16s ARI   NMI   k    ms", m.c_str());
  print_info ("\n");
  for (const auto& source : sources) {
    const fs::path& file = source.file;
    Cloud::Ptr cloud (new Cloud);
    plc::KeyframeFileInfo info;
    std::string error;
    bool loaded = false;
    if (source.synthetic) {
      loaded =
          plc::renderHardTabletop (static_cast<plc::HardTabletopKind> (source.kind),
                                   source.seed,
                                   *cloud,
                                   synthetic_depth,
                                   &error);
      info.has_label = true;
    }
    else
      loaded = plc::loadKeyframePCD (file.string(), *cloud, info, error);
    if (loaded && info.has_label && cloud->height <= 1 && reproject_K.valid()) {
      // A scene stored without its NaN points: back into its camera's grid.
      if (plc::reprojectToOrganized (
              *cloud, reproject_K, reproject_width, reproject_height, *cloud, &error) <
          0)
        error = file.string() + ": " + error;
    }
    if (!loaded || !info.has_label || cloud->height <= 1) {
      print_error ("%s\n",
                   error.empty()
                       ? (file.string() + ": not an organized labelled cloud").c_str()
                       : error.c_str());
      ++failures;
      continue;
    }
    SceneResult r;
    r.name = source.name;
    r.index = sceneIndex (r.name);
    r.synthetic = source.synthetic;
    r.content = plc::mosdContentCategory (plc::mosdSceneContent (*cloud));
    r.category = r.content;
    if (source.synthetic)
      r.category = "syn " + plc::hardTabletopKindName (
                                static_cast<plc::HardTabletopKind> (source.kind));
    else if (!category_rules.empty()) {
      for (const auto& [re, category] : category_rules)
        if (std::regex_match (r.name, re)) {
          r.category = category;
          break;
        }
    }
    else if (categories_arg.empty() && r.name.rfind ("learn", 0) == 0 &&
             plc::mosdLearnCategory (r.index) != "other")
      r.category =
          plc::mosdLearnCategory (r.index); // the learn split's documented ranges
    pcl::StopWatch sw;
    pcl::IndicesPtr features (
        new pcl::Indices (plc::detectOrganizedFeatures (*cloud, detection)));
    const double detect_ms = sw.getTime();
    std::map<pcl::index_t, std::int64_t> truth;
    std::set<std::int64_t> objects;
    for (const auto idx : *features) {
      truth[idx] = plc::mosdObjectLabel ((*cloud)[idx].label);
      objects.insert (truth[idx]);
    }
    r.features = features->size();
    r.objects = static_cast<int> (objects.size());
    pcl::IndicesPtr finite (new pcl::Indices);
    for (std::size_t i = 0; i < cloud->size(); ++i)
      if (pcl::isXYZFinite ((*cloud)[i]))
        finite->push_back (static_cast<pcl::index_t> (i));

    if (wants ("paper")) {
      kc.setInputCloud (cloud);
      kc.setIndices (features);
      std::vector<pcl::PointIndices> clusters;
      kc.extract (clusters);
      r.scores["paper"] =
          score (clusters, *features, truth, detect_ms + kc.getTimings().total_ms);
      // The best level of the same merge hierarchy, picked with the ground
      // truth: how much the AIC's level choice costs.
      Score best;
      best.ari = -1.0;
      for (std::size_t l = 0; l < kc.getAgglomeration().levels.size(); ++l) {
        const Score s = score (kc.getClustersAtLevel (l), *features, truth, 0.0);
        if (s.ari > best.ari)
          best = s;
      }
      best.ms = r.scores["paper"].ms;
      r.scores["paper-best-level"] = best;
    }
    if (wants ("sparse")) {
      sparse.setInputCloud (cloud);
      sparse.setIndices (features);
      std::vector<pcl::PointIndices> clusters;
      sparse.extract (clusters);
      r.scores["sparse"] =
          score (clusters, *features, truth, detect_ms + sparse.getTimings().total_ms);
      if (per_point)
        point_ari["sparse"].push_back (
            perPointAri (*cloud, plc::labelEveryPoint (*cloud, clusters)));
      if (sparse_levels_out.is_open()) {
        const auto& agglomeration = sparse.getAgglomeration();
        for (std::size_t l = 0; l < agglomeration.levels.size(); ++l) {
          const auto& level = agglomeration.levels[l];
          sparse_levels_out
              << r.name << ' ' << l << ' ' << level.num_clusters << ' '
              << level.residual << ' ' << level.aic << ' ' << level.linkage << ' '
              << level.association << ' ' << (l == agglomeration.chosen_level) << ' '
              << score (sparse.getClustersAtLevel (l), *features, truth, 0.0).ari
              << '\n';
        }
      }
    }
    if (wants ("dense")) {
      dense.setInputCloud (cloud);
      dense.setIndices (features);
      std::vector<pcl::PointIndices> clusters;
      dense.extract (clusters);
      r.scores["dense"] =
          score (clusters, *features, truth, detect_ms + dense.getTimings().total_ms);
      if (per_point) {
        point_ari["dense"].push_back (
            perPointAri (*cloud, plc::labelEveryPoint (*cloud, clusters)));
        print_info (
            "%s: dense per point %.3f\n", r.name.c_str(), point_ari["dense"].back());
      }
      Score best;
      best.ari = -1.0;
      const auto& agglomeration = dense.getAgglomeration();
      const auto d = dense.getDistanceMatrix();
      std::vector<int> parent (
          agglomeration.levels.empty()
              ? 0u
              : static_cast<std::size_t> (agglomeration.levels.front().num_clusters));
      for (std::size_t c = 0; c < parent.size(); ++c)
        parent[c] = static_cast<int> (c);
      for (std::size_t l = 0; l < agglomeration.levels.size(); ++l) {
        const Score s = score (dense.getClustersAtLevel (l), *features, truth, 0.0);
        if (s.ari > best.ari)
          best = s;
        if (!levels_out.is_open())
          continue;
        // Share of the pairs between the two clusters merged into level l
        // that the depth-edge term left uncut.
        double uncut = 0.0;
        if (l > 0) {
          const auto [a, b] = agglomeration.merges[l - 1];
          std::size_t pairs = 0, kept = 0;
          for (std::size_t i = 0; i < agglomeration.initial_labels.size(); ++i)
            if (parent[static_cast<std::size_t> (agglomeration.initial_labels[i])] == a)
              for (std::size_t j = 0; j < agglomeration.initial_labels.size(); ++j)
                if (parent[static_cast<std::size_t> (
                        agglomeration.initial_labels[j])] == b) {
                  ++pairs;
                  kept += d (static_cast<Eigen::Index> (i),
                             static_cast<Eigen::Index> (j)) < p.edges.getPenalty();
                }
          uncut = pairs > 0 ? static_cast<double> (kept) / static_cast<double> (pairs)
                            : 0.0;
          for (int& q : parent)
            if (q == b)
              q = a;
        }
        const auto& level = agglomeration.levels[l];
        levels_out << r.name << ' ' << l << ' ' << level.num_clusters << ' '
                   << level.residual << ' ' << level.aic << ' ' << level.linkage << ' '
                   << level.association << ' ' << uncut << ' ' << s.ari << '\n';
      }
      best.ms = r.scores["dense"].ms;
      r.scores["dense-best-level"] = best;
    }
    if (wants ("euclidean")) {
      sw.reset();
      // On a cloud of the features alone: the kd-tree then holds 300 points.
      Cloud::Ptr fc (new Cloud);
      pcl::copyPointCloud (*cloud, *features, *fc);
      pcl::EuclideanClusterExtraction<PointT> ec;
      ec.setClusterTolerance (p.ec_tolerance);
      ec.setMinClusterSize (1);
      ec.setMaxClusterSize (std::numeric_limits<int>::max());
      ec.setInputCloud (fc);
      std::vector<pcl::PointIndices> clusters;
      ec.extract (clusters);
      r.scores["euclidean"] = score (toCloudIndices (clusters, *features),
                                     *features,
                                     truth,
                                     detect_ms + sw.getTime());
    }
    if (wants ("conditional")) {
      sw.reset();
      const auto fc = patchMeanColours (*cloud, *features, patch);
      const float colour_sq = p.cec_colour * p.cec_colour;
      pcl::ConditionalEuclideanClustering<pcl::PointXYZRGB> cec;
      cec.setInputCloud (fc);
      cec.setClusterTolerance (p.cec_tolerance);
      cec.setMinClusterSize (1);
      cec.setMaxClusterSize (std::numeric_limits<int>::max());
      cec.setConditionFunction (
          [colour_sq] (const pcl::PointXYZRGB& a, const pcl::PointXYZRGB& b, float) {
            const float dr = static_cast<float> (a.r) - b.r,
                        dg = static_cast<float> (a.g) - b.g,
                        db = static_cast<float> (a.b) - b.b;
            return dr * dr + dg * dg + db * db < colour_sq;
          });
      std::vector<pcl::PointIndices> clusters;
      cec.segment (clusters);
      r.scores["conditional"] = score (toCloudIndices (clusters, *features),
                                       *features,
                                       truth,
                                       detect_ms + sw.getTime());
    }
    if (wants ("plane-euclidean")) {
      sw.reset();
      pcl::SACSegmentation<PointT> sac;
      sac.setOptimizeCoefficients (true);
      sac.setModelType (pcl::SACMODEL_PLANE);
      sac.setMethodType (pcl::SAC_RANSAC);
      sac.setDistanceThreshold (p.pe_plane);
      sac.setInputCloud (cloud);
      sac.setIndices (finite);
      pcl::PointIndices plane;
      pcl::ModelCoefficients coefficients;
      sac.segment (plane, coefficients);
      std::vector<int> label (cloud->size(), -1);
      for (const auto idx : plane.indices)
        label[static_cast<std::size_t> (idx)] = 0; // the table
      pcl::IndicesPtr rest (new pcl::Indices);
      for (const auto idx : *finite)
        if (label[static_cast<std::size_t> (idx)] != 0)
          rest->push_back (idx);
      pcl::EuclideanClusterExtraction<PointT> ec;
      ec.setClusterTolerance (p.pe_tolerance);
      ec.setMinClusterSize (p.pe_min_size);
      ec.setMaxClusterSize (std::numeric_limits<int>::max());
      ec.setInputCloud (cloud);
      ec.setIndices (rest);
      std::vector<pcl::PointIndices> objects_found;
      ec.extract (objects_found);
      for (std::size_t c = 0; c < objects_found.size(); ++c)
        for (const auto idx : objects_found[c].indices)
          label[static_cast<std::size_t> (idx)] = 1 + static_cast<int> (c);
      r.scores["plane-euclidean"] = score (featuresBySegment (*features, label),
                                           *features,
                                           truth,
                                           detect_ms + sw.getTime());
    }
    if (wants ("region-growing")) {
      sw.reset();
      pcl::search::KdTree<PointT>::Ptr tree (new pcl::search::KdTree<PointT>);
      pcl::RegionGrowingRGB<PointT> rg;
      rg.setInputCloud (cloud);
      rg.setIndices (finite);
      rg.setSearchMethod (tree);
      rg.setDistanceThreshold (p.rg_distance);
      rg.setPointColorThreshold (p.rg_point_colour);
      rg.setRegionColorThreshold (p.rg_region_colour);
      rg.setMinClusterSize (p.rg_min_size);
      rg.setNumberOfNeighbours (static_cast<unsigned int> (p.rg_neighbours));
      pcl::PointCloud<pcl::Normal>::Ptr normals (new pcl::PointCloud<pcl::Normal>);
      pcl::IndicesPtr with_normal (new pcl::Indices);
      if (p.rg_smoothness > 0.0f) {
        // Organized normals (integral images): fast, and region growing then
        // also stops at folds, not only at colour changes.
        pcl::IntegralImageNormalEstimation<PointT, pcl::Normal> ne;
        ne.setNormalEstimationMethod (ne.AVERAGE_3D_GRADIENT);
        ne.setMaxDepthChangeFactor (p.rg_depth_change);
        ne.setNormalSmoothingSize (p.rg_normal_smoothing);
        ne.setInputCloud (cloud);
        ne.compute (*normals);
        for (const auto idx : *finite)
          if (pcl::isNormalFinite ((*normals)[idx]))
            with_normal->push_back (idx);
        rg.setIndices (with_normal);
        rg.setInputNormals (normals);
        rg.setNormalTestFlag (true);
        rg.setSmoothnessThreshold (pcl::deg2rad (p.rg_smoothness));
        rg.setCurvatureTestFlag (true);
        rg.setCurvatureThreshold (p.rg_curvature);
      }
      std::vector<pcl::PointIndices> regions;
      rg.extract (regions);
      r.scores["region-growing"] =
          score (featuresBySegment (*features,
                                    labelsFromClusters (cloud->size(), regions),
                                    static_cast<int> (cloud->width)),
                 *features,
                 truth,
                 detect_ms + sw.getTime());
    }
    if (wants ("lccp")) {
      plc::LccpKeyframeSegmenter<PointT> lccp;
      lccp.setVoxelResolution (p.lccp_voxel);
      lccp.setSeedResolution (p.lccp_seed);
      lccp.setConcavityTolerance (p.lccp_concavity);
      lccp.setSmoothnessThreshold (p.lccp_smoothness);
      lccp.setMinSegmentSize (static_cast<std::uint32_t> (p.lccp_min_size));
      lccp.setInputCloud (cloud);
      lccp.setIndices (features);
      std::vector<pcl::PointIndices> clusters;
      lccp.extract (clusters);
      r.scores["lccp"] =
          score (clusters, *features, truth, detect_ms + lccp.getTimings().total_ms);
      if (per_point) {
        std::vector<int> segment (lccp.getPointLabels().begin(),
                                  lccp.getPointLabels().end());
        for (auto& l : segment)
          l = l == 0 ? -1 : l;
        point_ari["lccp"].push_back (perPointAri (*cloud, segment));
      }
    }

    print_info ("%-12s %5zu %4d", r.name.c_str(), r.features, r.objects);
    for (const auto& m : methods) {
      const Score& s = r.scores[m];
      print_info (
          " | %-16s %5.2f %5.2f %3.0f %5.1f", "", s.ari, s.nmi, s.clusters, s.ms);
    }
    print_info ("\n");
    results.push_back (r);
  }
  if (results.empty())
    return -1;

  // Per category and overall means.
  std::map<std::string, std::vector<const SceneResult*>> groups;
  for (const auto& r : results) {
    groups[r.category].push_back (&r);
    groups[r.synthetic ? "syn mean" : "mean"].push_back (&r);
  }
  // Report order: the mOSD categories, their mean, the synthetic ones, theirs.
  std::vector<std::string> order;
  for (const bool synthetic : {false, true}) {
    for (const auto& [name, members] : groups)
      if (name != "mean" && name != "syn mean" &&
          members.front()->synthetic == synthetic)
        order.push_back (name);
    if (groups.count (synthetic ? "syn mean" : "mean"))
      order.push_back (synthetic ? "syn mean" : "mean");
  }
  std::map<std::string, std::map<std::string, Score>> means;
  std::map<std::string, double> mean_objects;
  for (const auto& [name, members] : groups) {
    double objects = 0.0;
    for (const auto* r : members)
      objects += r->objects;
    mean_objects[name] = objects / members.size();
    for (const auto& m : methods) {
      Score mean;
      for (const auto* r : members) {
        const Score& s = r->scores.at (m);
        mean.ari += s.ari / members.size();
        mean.nmi += s.nmi / members.size();
        mean.clusters += s.clusters / members.size();
        mean.ms += s.ms / members.size();
      }
      means[name][m] = mean;
    }
  }

  std::ofstream json;
  if (!json_path.empty()) {
    json.open (json_path);
    if (!json) {
      print_error ("%s: cannot write\n", json_path.c_str());
      return -1;
    }
    json << "{\n  \"parameters\": {\"alpha\": " << alpha << ", \"beta\": " << beta
         << ", \"sigma\": " << sigma << ", \"patch\": " << patch
         << ", \"bins\": " << bins << ", \"max_features\": " << detection.max_features
         << "},\n  \"methods\": {";
    for (std::size_t i = 0; i < methods.size(); ++i)
      json << (i ? ", " : "") << "\"" << methods[i] << "\": \""
           << describe (methods[i], p, alpha, beta, sigma, patch, bins) << "\"";
    json << "},\n  \"scenes\": [\n";
    for (std::size_t i = 0; i < results.size(); ++i) {
      const auto& r = results[i];
      json << "    {\"scene\": \"" << r.name << "\", \"category\": \"" << r.category
           << "\", \"content\": \"" << r.content
           << "\", \"synthetic\": " << (r.synthetic ? "true" : "false")
           << ", \"features\": " << r.features << ", \"objects\": " << r.objects;
      for (const auto& m : methods) {
        const Score& s = r.scores.at (m);
        json << ", \"" << m << "\": {\"ari\": " << s.ari << ", \"nmi\": " << s.nmi
             << ", \"clusters\": " << s.clusters << ", \"ms\": " << s.ms << "}";
      }
      json << "}" << (i + 1 < results.size() ? "," : "") << "\n";
    }
    json << "  ],\n  \"summary\": {\n";
  }
  print_info ("\n%-18s %3s %5s", "category", "n", "obj");
  for (const auto& m : methods)
    print_info (" | %-16s ARI   NMI   k     ms", m.c_str());
  print_info ("\n");
  std::size_t g = 0;
  for (const auto& name : order) {
    const auto& members = groups[name];
    print_info ("%-18s %3zu %5.1f", name.c_str(), members.size(), mean_objects[name]);
    if (json.is_open())
      json << "    \"" << name << "\": {\"scenes\": " << members.size()
           << ", \"objects\": " << mean_objects[name];
    for (const auto& m : methods) {
      const Score& mean = means[name][m];
      print_info (" | %-16s %5.2f %5.2f %5.1f %5.1f",
                  "",
                  mean.ari,
                  mean.nmi,
                  mean.clusters,
                  mean.ms);
      if (json.is_open())
        json << ", \"" << m << "\": {\"ari\": " << mean.ari << ", \"nmi\": " << mean.nmi
             << ", \"clusters\": " << mean.clusters << ", \"ms\": " << mean.ms << "}";
    }
    print_info ("\n");
    if (json.is_open())
      json << "}" << (++g < groups.size() ? "," : "") << "\n";
  }
  if (json.is_open())
    json << "  }\n}\n";

  // README-ready tables: one row per method.
  for (const std::string mean : {"mean", "syn mean"}) {
    if (!groups.count (mean))
      continue;
    print_info ("\n%s: | method | ARI | NMI | clusters (objects %.1f) | ms "
                "|\n|---|---|---|---|---|\n",
                mean == "mean" ? "scenes of DIR" : "synthetic scenes",
                mean_objects[mean]);
    for (const auto& m : methods) {
      const Score& s = means[mean][m];
      print_info ("| %s | %.2f | %.2f | %.1f | %.1f |\n",
                  m.c_str(),
                  s.ari,
                  s.nmi,
                  s.clusters,
                  s.ms);
    }
  }
  print_info ("\nARI per category:\n| method |");
  for (const auto& name : order)
    print_info (" %s (%zu) |", name.c_str(), groups[name].size());
  print_info ("\n|---|");
  for (std::size_t i = 0; i < order.size(); ++i)
    print_info ("---|");
  print_info ("\n");
  for (const auto& m : methods) {
    print_info ("| %s |", m.c_str());
    for (const auto& name : order)
      print_info (" %.3f |", means[name][m].ari);
    print_info ("\n");
  }
  if (per_point) {
    print_info ("\nPer point (-per_point: every point with an mOSD label) vs per "
                "feature, mean ARI:\n"
                "| method | per point | per feature |\n|---|---|---|\n");
    for (const auto& [m, values] : point_ari) {
      double mean = 0.0;
      for (const double v : values)
        mean += v / static_cast<double> (values.size());
      print_info ("| %s | %.3f | %.3f |\n", m.c_str(), mean, means["mean"][m].ari);
    }
  }
  if (wants ("dense") && wants ("lccp"))
    for (const std::string mean : {"mean", "syn mean"})
      if (groups.count (mean))
        print_info ("%s: dense / lccp time per scene %.1f / %.1f ms = %.3f\n",
                    mean.c_str(),
                    means[mean]["dense"].ms,
                    means[mean]["lccp"].ms,
                    means[mean]["dense"].ms / means[mean]["lccp"].ms);
  // The categories read from the labels (any split) against the reported ones.
  std::map<std::string, std::map<std::string, int>> agreement;
  for (const auto& r : results)
    if (!r.synthetic)
      ++agreement[r.category][r.content];
  if (!agreement.empty() && categories_arg != "content") {
    print_info ("\nScenes per category by content (mosdSceneContent) in each reported "
                "category:\n");
    for (const auto& [category, contents] : agreement) {
      print_info ("  %-18s:", category.c_str());
      for (const auto& [content, n] : contents)
        print_info (" %s %d;", content.c_str(), n);
      print_info ("\n");
    }
  }
  return failures == 0 ? 0 : 1;
}
