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
#include <memory>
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
      "                        KeyframeClusteringParameters::sparse ())\n"
      "    -sparse_sigma_geom G : sparse row: sigma_Geom itself, a fraction of depth, "
      "instead of\n"
      "                        -sparse_sigma of the range of dGeom (default 0, the "
      "range)\n"
      "    -sparse_geom_knn K -sparse_geom_quantile Q -sparse_geom_factor F "
      "-sparse_geom_local 0|1 :\n"
      "                        sparse row: sigma_Geom = F x the Q quantile of each "
      "feature's dGeom to\n"
      "                        its K-th nearest feature (local 1: one such sigma per "
      "feature; K 0: off)\n"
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

// ---------------------------------------------------------------- methods
// The registry: one entry per method (a row or two of the tables), holding
// what it runs and parsing its own flags. Every entry parses its flags even
// when -methods leaves it out, so a bad flag fails whatever -methods says.

/** The KeyframeClustering parameters of the paper rows (-alpha ... -bins),
 * which the other keyframe-stage rows share (patch, bins) and the JSON lists. */
struct SharedParameters {
  float alpha = 0.0f, sigma = 0.0f;
  double beta = 0.0;
  int patch = 0, bins = 0;
};

/** One scene as every method sees it: the organized cloud, its features
 * (detected once, for all methods) and each feature's object. */
struct SceneInput {
  std::string name;
  Cloud::Ptr cloud;
  pcl::IndicesPtr features, finite;
  std::map<pcl::index_t, std::int64_t> truth;
  double detect_ms = 0.0; ///< every row's time includes the feature detection
};

/** -per_point: per method and scene, the ARI over every labelled point. */
using PointAri = std::map<std::string, std::vector<double>>;

class Method {
public:
  virtual ~Method() = default;
  /** The rows it adds (the first is its name in -methods; one run gives all). */
  virtual std::vector<std::string>
  rows () const = 0;
  /** Its flags; false after printing why. */
  virtual bool
  parse (int /*argc*/, char** /*argv*/, const SharedParameters& /*shared*/)
  {
    return true;
  }
  /** What \a row runs, with its parameters (the header and the JSON). */
  virtual std::string
  describe (const std::string& row) const = 0;
  /** Clusters the features of \a scene and adds its rows' scores to \a r;
   * \a point_ari: null without -per_point. */
  virtual void
  run (const SceneInput& scene, SceneResult& r, PointAri* point_ari) = 0;
};

/** The best level of a merge hierarchy, picked with the ground truth: how much
 * the level choice costs. */
Score
bestLevel (const plc::KeyframeClustering<PointT>& kc, const SceneInput& s)
{
  Score best;
  best.ari = -1.0;
  for (std::size_t l = 0; l < kc.getAgglomeration().levels.size(); ++l) {
    const Score level = score (kc.getClustersAtLevel (l), *s.features, s.truth, 0.0);
    if (level.ari > best.ari)
      best = level;
  }
  return best;
}

/** paper, paper-best-level: KeyframeClustering with the paper's parameters. */
class PaperMethod : public Method {
public:
  std::vector<std::string>
  rows () const override
  {
    return {"paper", "paper-best-level"};
  }
  bool
  parse (int, char**, const SharedParameters& shared) override
  {
    shared_ = shared;
    kc_.setAlpha (shared.alpha);
    kc_.setBeta (shared.beta);
    kc_.setSigmaFraction (shared.sigma);
    kc_.setPatchSize (shared.patch);
    kc_.setBinsPerChannel (shared.bins);
    return true;
  }
  std::string
  describe (const std::string& row) const override
  {
    char buf[768];
    std::snprintf (buf,
                   sizeof buf,
                   "alpha %g, beta %g, sigma %g, patch %d, bins %d%s",
                   shared_.alpha,
                   shared_.beta,
                   shared_.sigma,
                   shared_.patch,
                   shared_.bins,
                   row == "paper"
                       ? ""
                       : "; level of the merge hierarchy picked with the ground truth");
    return buf;
  }
  void
  run (const SceneInput& s, SceneResult& r, PointAri*) override
  {
    kc_.setInputCloud (s.cloud);
    kc_.setIndices (s.features);
    std::vector<pcl::PointIndices> clusters;
    kc_.extract (clusters);
    r.scores["paper"] =
        score (clusters, *s.features, s.truth, s.detect_ms + kc_.getTimings().total_ms);
    Score best = bestLevel (kc_, s);
    best.ms = r.scores["paper"].ms;
    r.scores["paper-best-level"] = best;
  }

private:
  SharedParameters shared_;
  plc::KeyframeClustering<PointT> kc_;
};

/** sparse: KeyframeClusteringParameters::sparse () (features and image only). */
class SparseMethod : public Method {
public:
  std::vector<std::string>
  rows () const override
  {
    return {"sparse"};
  }
  bool
  parse (int argc, char** argv, const SharedParameters& shared) override
  {
    kc_.setParameters (plc::KeyframeClusteringParameters::sparse());
    kc_.setPatchSize (shared.patch);
    kc_.setBinsPerChannel (shared.bins);
    float alpha = kc_.getAlpha(), sigma = kc_.getSigmaFraction(),
          sigma_geom = kc_.getGeometrySigma();
    double beta = kc_.getBeta(), threshold = -1.0,
           small = kc_.getSmallClusterFraction();
    std::string select;
    parse_argument (argc, argv, "-sparse_alpha", alpha);
    parse_argument (argc, argv, "-sparse_sigma", sigma);
    parse_argument (argc, argv, "-sparse_sigma_geom", sigma_geom);
    kc_.setGeometrySigma (sigma_geom);
    {
      const plc::KeyframeClusteringParameters& p = kc_.getParameters();
      int knn = p.geom_neighbours, local = p.geom_local_scale ? 1 : 0;
      float quantile = p.geom_neighbour_quantile, factor = p.geom_neighbour_factor;
      parse_argument (argc, argv, "-sparse_geom_knn", knn);
      parse_argument (argc, argv, "-sparse_geom_quantile", quantile);
      parse_argument (argc, argv, "-sparse_geom_factor", factor);
      parse_argument (argc, argv, "-sparse_geom_local", local);
      kc_.setGeometryNeighbourScale (knn, quantile, factor, local != 0);
    }
    parse_argument (argc, argv, "-sparse_beta", beta);
    parse_argument (argc, argv, "-sparse_select", select);
    parse_argument (argc, argv, "-sparse_threshold", threshold);
    parse_argument (argc, argv, "-sparse_small", small);
    kc_.setAlpha (alpha);
    kc_.setSigmaFraction (sigma);
    kc_.setBeta (beta);
    kc_.setSmallClusterFraction (small);
    if (!select.empty() && !setLevel (select))
      return false;
    const plc::LevelSelection level = kc_.getLevelSelection();
    if (threshold >= 0.0 && level == plc::LevelSelection::MergeCost)
      kc_.setMergeCostFraction (threshold);
    else if (threshold >= 0.0 && (level == plc::LevelSelection::Association ||
                                  level == plc::LevelSelection::CostliestMerge))
      kc_.setMinAssociation (threshold);
    else if (threshold >= 0.0 && level == plc::LevelSelection::PointCost)
      kc_.setPointCost (threshold);
    std::string levels_path;
    parse_argument (argc, argv, "-sparse_dump_levels", levels_path);
    if (!levels_path.empty()) {
      levels_out_.open (levels_path);
      levels_out_ << "scene level k residual aic linkage association chosen ari merged "
                     "smaller\n";
    }
    return true;
  }
  std::string
  describe (const std::string&) const override
  {
    const plc::LevelSelection level = kc_.getLevelSelection();
    const double merge_cost = level == plc::LevelSelection::PointCost
                                  ? kc_.getPointCost()
                                  : kc_.getMergeCostFraction();
    char buf[768];
    std::snprintf (buf,
                   sizeof buf,
                   "KeyframeClustering sparse mode: alpha %g, sigma %g, level: %s (no "
                   "depth between features)",
                   kc_.getAlpha(),
                   kc_.getSigmaFraction(),
                   describeLevel (level,
                                  kc_.getBeta(),
                                  merge_cost,
                                  kc_.getMinAssociation(),
                                  kc_.getSmallClusterFraction())
                       .c_str());
    return buf;
  }
  void
  run (const SceneInput& s, SceneResult& r, PointAri* point_ari) override
  {
    kc_.setInputCloud (s.cloud);
    kc_.setIndices (s.features);
    std::vector<pcl::PointIndices> clusters;
    kc_.extract (clusters);
    r.scores["sparse"] =
        score (clusters, *s.features, s.truth, s.detect_ms + kc_.getTimings().total_ms);
    if (point_ari)
      (*point_ari)["sparse"].push_back (
          perPointAri (*s.cloud, plc::labelEveryPoint (*s.cloud, clusters)));
    if (!levels_out_.is_open())
      return;
    const auto& agglomeration = kc_.getAgglomeration();
    for (std::size_t l = 0; l < agglomeration.levels.size(); ++l) {
      const auto& level = agglomeration.levels[l];
      levels_out_ << r.name << ' ' << l << ' ' << level.num_clusters << ' '
                  << level.residual << ' ' << level.aic << ' ' << level.linkage << ' '
                  << level.association << ' ' << (l == agglomeration.chosen_level)
                  << ' '
                  << score (kc_.getClustersAtLevel (l), *s.features, s.truth, 0.0).ari
                  << ' ' << level.merged_size << ' ' << level.smaller_size << '\n';
    }
  }

private:
  /** -sparse_select. */
  bool
  setLevel (const std::string& select)
  {
    static const std::map<std::string, plc::LevelSelection> choices = {
        {"aic", plc::LevelSelection::Aic},
        {"cost", plc::LevelSelection::MergeCost},
        {"assoc", plc::LevelSelection::Association},
        {"costliest", plc::LevelSelection::CostliestMerge},
        {"pointcost", plc::LevelSelection::PointCost}};
    const auto it = choices.find (select);
    if (it == choices.end()) {
      print_error ("-sparse_select: unknown level choice '%s' (aic, cost, assoc, "
                   "costliest, pointcost)\n",
                   select.c_str());
      return false;
    }
    kc_.setLevelSelection (it->second);
    return true;
  }

  plc::KeyframeClustering<PointT> kc_;
  std::ofstream levels_out_; ///< -sparse_dump_levels
};

/** dense, dense-best-level: KeyframeClustering + DepthEdgeTerm. */
class DenseMethod : public Method {
public:
  std::vector<std::string>
  rows () const override
  {
    return {"dense", "dense-best-level"};
  }
  bool
  parse (int argc, char** argv, const SharedParameters& shared) override
  {
    // Dense mode: the parameters chosen on learn (depth_edge_term.h).
    const auto defaults = plc::KeyframeClusteringParameters::dense();
    alpha_ = defaults.alpha;
    sigma_ = defaults.sigma_fraction;
    beta_ = defaults.beta;
    parse_argument (argc, argv, "-dense_alpha", alpha_);
    parse_argument (argc, argv, "-dense_beta", beta_);
    parse_argument (argc, argv, "-dense_sigma", sigma_);
    parseEdgeOptions (argc, argv);
    // The dense preset, its depth-edge term run by KeyframeClustering itself,
    // with the options read above.
    plc::KeyframeClusteringParameters p = defaults;
    p.alpha = alpha_;
    p.beta = beta_;
    p.sigma_fraction = sigma_;
    p.patch_size = shared.patch;
    p.bins_per_channel = shared.bins;
    p.depth_edge = edges_.getParameters();
    kc_.setParameters (p);
    // Level choice of dense mode (KeyframeClusteringParameters::dense ()): MinMaxCut
    // merges while the merged clusters' association is at least -dense_assoc;
    // -dense_aic brings back the AIC with -dense_beta (the previous dense mode).
    kc_.setLevelSelection (defaults.level_selection);
    kc_.setMinAssociation (defaults.min_association);
    kc_.setSmallClusterFraction (defaults.small_cluster_fraction);
    double merge_cost = -1.0, association = -1.0, small = -1.0;
    parse_argument (argc, argv, "-dense_merge_cost", merge_cost);
    parse_argument (argc, argv, "-dense_assoc", association);
    parse_argument (argc, argv, "-dense_small", small);
    if (find_switch (argc, argv, "-dense_aic"))
      kc_.setLevelSelection (plc::LevelSelection::Aic);
    if (merge_cost >= 0.0) {
      kc_.setLevelSelection (plc::LevelSelection::MergeCost);
      kc_.setMergeCostFraction (merge_cost);
    }
    if (association >= 0.0) {
      kc_.setLevelSelection (plc::LevelSelection::Association);
      kc_.setMinAssociation (association);
    }
    if (small >= 0.0)
      kc_.setSmallClusterFraction (small);
    // Diagnostics: every level of each dense hierarchy, to study level choices.
    std::string levels_path;
    parse_argument (argc, argv, "-dump_levels", levels_path);
    if (!levels_path.empty()) {
      levels_out_.open (levels_path);
      levels_out_ << "scene level k residual aic linkage association uncut ari\n";
    }
    return true;
  }
  std::string
  describe (const std::string& row) const override
  {
    if (row == "dense-best-level")
      return "dense, level of the merge hierarchy picked with the ground truth";
    char level[160];
    if (kc_.getLevelSelection() == plc::LevelSelection::Association)
      std::snprintf (level,
                     sizeof level,
                     "merges of association >= %g (clusters < %g of the features: any)",
                     kc_.getMinAssociation(),
                     kc_.getSmallClusterFraction());
    else if (kc_.getLevelSelection() == plc::LevelSelection::Aic)
      std::snprintf (level, sizeof level, "AIC beta %g", beta_);
    else
      std::snprintf (level, sizeof level, "merge cost");
    char buf[768];
    std::snprintf (
        buf,
        sizeof buf,
        "alpha %g, sigma %g, level: %s + DepthEdgeTerm (penalty %g, step %g px, <= %d "
        "samples, fold %g, "
        "jump %g (far side %g behind chord), invalid <= %d, max %g px, concavity %g "
        "deg, occluder bridge %g deg, normal radius %d px, fold noise factor %g)",
        alpha_,
        sigma_,
        level,
        edges_.getPenalty(),
        edges_.getSampleStep(),
        edges_.getMaxSamples(),
        edges_.getFoldTolerance(),
        edges_.getDepthJumpRatio(),
        edges_.getJumpChordTolerance(),
        edges_.getMaxInvalidSamples(),
        edges_.getMaxPixelDistance(),
        edges_.getConcavityAngle(),
        edges_.getOccluderBridgeAngle(),
        edges_.getNormalRadius(),
        edges_.getFoldNoiseFactor());
    return buf;
  }
  void
  run (const SceneInput& s, SceneResult& r, PointAri* point_ari) override
  {
    kc_.setInputCloud (s.cloud);
    kc_.setIndices (s.features);
    std::vector<pcl::PointIndices> clusters;
    kc_.extract (clusters);
    r.scores["dense"] =
        score (clusters, *s.features, s.truth, s.detect_ms + kc_.getTimings().total_ms);
    if (point_ari) {
      (*point_ari)["dense"].push_back (
          perPointAri (*s.cloud, plc::labelEveryPoint (*s.cloud, clusters)));
      print_info (
          "%s: dense per point %.3f\n", r.name.c_str(), (*point_ari)["dense"].back());
    }
    Score best = bestLevel (kc_, s);
    if (levels_out_.is_open())
      dumpLevels (s, r.name);
    best.ms = r.scores["dense"].ms;
    r.scores["dense-best-level"] = best;
  }

private:
  /** -dense_penalty ... -dense_convex_bridge: the DepthEdgeTerm. */
  void
  parseEdgeOptions (int argc, char** argv)
  {
    float penalty = edges_.getPenalty(), step = edges_.getSampleStep(),
          fold = edges_.getFoldTolerance(), jump = edges_.getDepthJumpRatio(),
          maxpx = edges_.getMaxPixelDistance(),
          jump_chord = edges_.getJumpChordTolerance();
    int samples = edges_.getMaxSamples(), invalid = edges_.getMaxInvalidSamples();
    float concavity = edges_.getConcavityAngle();
    int normal_radius = edges_.getNormalRadius();
    float bridge = edges_.getOccluderBridgeAngle(),
          fold_noise = edges_.getFoldNoiseFactor();
    parse_argument (argc, argv, "-dense_fold_noise", fold_noise);
    float plane_join = edges_.getPlaneJoinFraction();
    parse_argument (argc, argv, "-dense_plane", plane_join);
    edges_.setPlaneJoinFraction (plane_join);
    float convex_bridge = edges_.getConvexBridgeAngle();
    parse_argument (argc, argv, "-dense_convex_bridge", convex_bridge);
    edges_.setConvexBridgeAngle (convex_bridge);
    edges_.setFoldNoiseFactor (fold_noise);
    parse_argument (argc, argv, "-dense_bridge", bridge);
    edges_.setOccluderBridgeAngle (bridge);
    parse_argument (argc, argv, "-dense_concavity", concavity);
    parse_argument (argc, argv, "-dense_normal_radius", normal_radius);
    edges_.setConcavityAngle (concavity);
    edges_.setNormalRadius (normal_radius);
    parse_argument (argc, argv, "-dense_penalty", penalty);
    parse_argument (argc, argv, "-dense_step", step);
    parse_argument (argc, argv, "-dense_samples", samples);
    parse_argument (argc, argv, "-dense_fold", fold);
    parse_argument (argc, argv, "-dense_jump", jump);
    parse_argument (argc, argv, "-dense_jump_chord", jump_chord);
    parse_argument (argc, argv, "-dense_invalid", invalid);
    parse_argument (argc, argv, "-dense_maxpx", maxpx);
    int fill = edges_.getFillHoles() ? 1 : 0, smooth = edges_.getSmoothDepth() ? 1 : 0;
    parse_argument (argc, argv, "-dense_fill", fill);
    parse_argument (argc, argv, "-dense_smooth", smooth);
    edges_.setFillHoles (fill != 0);
    edges_.setSmoothDepth (smooth != 0);
    edges_.setPenalty (penalty);
    edges_.setSampleStep (step);
    edges_.setMaxSamples (samples);
    edges_.setFoldTolerance (fold);
    edges_.setDepthJumpRatio (jump);
    edges_.setJumpChordTolerance (jump_chord);
    edges_.setMaxInvalidSamples (invalid);
    edges_.setMaxPixelDistance (maxpx);
  }

  /** -dump_levels: every level of the hierarchy, with the share of the pairs
   * between the two clusters merged into it that the depth-edge term left uncut. */
  void
  dumpLevels (const SceneInput& s, const std::string& name)
  {
    const auto& agglomeration = kc_.getAgglomeration();
    const auto d = kc_.getDistanceMatrix();
    const auto& initial = agglomeration.initial_labels;
    std::vector<int> parent (
        agglomeration.levels.empty()
            ? 0u
            : static_cast<std::size_t> (agglomeration.levels.front().num_clusters));
    for (std::size_t c = 0; c < parent.size(); ++c)
      parent[c] = static_cast<int> (c);
    for (std::size_t l = 0; l < agglomeration.levels.size(); ++l) {
      const Score level_score =
          score (kc_.getClustersAtLevel (l), *s.features, s.truth, 0.0);
      double uncut = 0.0;
      if (l > 0) {
        const auto [a, b] = agglomeration.merges[l - 1];
        std::size_t pairs = 0, kept = 0;
        for (std::size_t i = 0; i < initial.size(); ++i)
          if (parent[static_cast<std::size_t> (initial[i])] == a)
            for (std::size_t j = 0; j < initial.size(); ++j)
              if (parent[static_cast<std::size_t> (initial[j])] == b) {
                ++pairs;
                kept += d (static_cast<Eigen::Index> (i),
                           static_cast<Eigen::Index> (j)) < edges_.getPenalty();
              }
        uncut =
            pairs > 0 ? static_cast<double> (kept) / static_cast<double> (pairs) : 0.0;
        for (int& q : parent)
          if (q == b)
            q = a;
      }
      const auto& level = agglomeration.levels[l];
      levels_out_ << name << ' ' << l << ' ' << level.num_clusters << ' '
                  << level.residual << ' ' << level.aic << ' ' << level.linkage << ' '
                  << level.association << ' ' << uncut << ' ' << level_score.ari
                  << '\n';
    }
  }

  float alpha_ = 0.0f, sigma_ = 0.0f; ///< as given (the description)
  double beta_ = 0.0;
  plc::DepthEdgeTerm<PointT> edges_;
  plc::KeyframeClustering<PointT> kc_;
  std::ofstream levels_out_; ///< -dump_levels
};

/** euclidean: EuclideanClusterExtraction on the features alone. */
class EuclideanMethod : public Method {
public:
  std::vector<std::string>
  rows () const override
  {
    return {"euclidean"};
  }
  bool
  parse (int argc, char** argv, const SharedParameters&) override
  {
    parse_argument (argc, argv, "-ec_tol", tolerance_);
    return true;
  }
  std::string
  describe (const std::string&) const override
  {
    char buf[256];
    std::snprintf (
        buf,
        sizeof buf,
        "EuclideanClusterExtraction on the features, tolerance %g m, min size 1",
        tolerance_);
    return buf;
  }
  void
  run (const SceneInput& s, SceneResult& r, PointAri*) override
  {
    pcl::StopWatch sw;
    // On a cloud of the features alone: the kd-tree then holds 300 points.
    Cloud::Ptr fc (new Cloud);
    pcl::copyPointCloud (*s.cloud, *s.features, *fc);
    pcl::EuclideanClusterExtraction<PointT> ec;
    ec.setClusterTolerance (tolerance_);
    ec.setMinClusterSize (1);
    ec.setMaxClusterSize (std::numeric_limits<int>::max());
    ec.setInputCloud (fc);
    std::vector<pcl::PointIndices> clusters;
    ec.extract (clusters);
    r.scores["euclidean"] = score (toCloudIndices (clusters, *s.features),
                                   *s.features,
                                   s.truth,
                                   s.detect_ms + sw.getTime());
  }

private:
  float tolerance_ = 0.05f;
};

/** conditional: ConditionalEuclideanClustering on the features, with a
 * condition on their patches' mean colours. */
class ConditionalMethod : public Method {
public:
  std::vector<std::string>
  rows () const override
  {
    return {"conditional"};
  }
  bool
  parse (int argc, char** argv, const SharedParameters& shared) override
  {
    patch_ = shared.patch;
    parse_argument (argc, argv, "-cec_tol", tolerance_);
    parse_argument (argc, argv, "-cec_colour", colour_);
    return true;
  }
  std::string
  describe (const std::string&) const override
  {
    char buf[256];
    std::snprintf (buf,
                   sizeof buf,
                   "ConditionalEuclideanClustering on the features, tolerance %g m, "
                   "|patch-mean RGB difference| < %g",
                   tolerance_,
                   colour_);
    return buf;
  }
  void
  run (const SceneInput& s, SceneResult& r, PointAri*) override
  {
    pcl::StopWatch sw;
    const auto fc = patchMeanColours (*s.cloud, *s.features, patch_);
    const float colour_sq = colour_ * colour_;
    pcl::ConditionalEuclideanClustering<pcl::PointXYZRGB> cec;
    cec.setInputCloud (fc);
    cec.setClusterTolerance (tolerance_);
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
    r.scores["conditional"] = score (toCloudIndices (clusters, *s.features),
                                     *s.features,
                                     s.truth,
                                     s.detect_ms + sw.getTime());
  }

private:
  int patch_ = 0;
  float tolerance_ = 0.05f, colour_ = 60.0f;
};

/** plane-euclidean: the table plane by RANSAC, Euclidean clusters of the rest;
 * each feature takes its point's segment. */
class PlaneEuclideanMethod : public Method {
public:
  std::vector<std::string>
  rows () const override
  {
    return {"plane-euclidean"};
  }
  bool
  parse (int argc, char** argv, const SharedParameters&) override
  {
    parse_argument (argc, argv, "-pe_plane", plane_);
    parse_argument (argc, argv, "-pe_tol", tolerance_);
    parse_argument (argc, argv, "-pe_min", min_size_);
    return true;
  }
  std::string
  describe (const std::string&) const override
  {
    char buf[256];
    std::snprintf (buf,
                   sizeof buf,
                   "SACSegmentation plane RANSAC %g m, then EuclideanClusterExtraction "
                   "%g m (min size %d) on the rest",
                   plane_,
                   tolerance_,
                   min_size_);
    return buf;
  }
  void
  run (const SceneInput& s, SceneResult& r, PointAri*) override
  {
    pcl::StopWatch sw;
    pcl::SACSegmentation<PointT> sac;
    sac.setOptimizeCoefficients (true);
    sac.setModelType (pcl::SACMODEL_PLANE);
    sac.setMethodType (pcl::SAC_RANSAC);
    sac.setDistanceThreshold (plane_);
    sac.setInputCloud (s.cloud);
    sac.setIndices (s.finite);
    pcl::PointIndices plane;
    pcl::ModelCoefficients coefficients;
    sac.segment (plane, coefficients);
    std::vector<int> label (s.cloud->size(), -1);
    for (const auto idx : plane.indices)
      label[static_cast<std::size_t> (idx)] = 0; // the table
    pcl::IndicesPtr rest (new pcl::Indices);
    for (const auto idx : *s.finite)
      if (label[static_cast<std::size_t> (idx)] != 0)
        rest->push_back (idx);
    pcl::EuclideanClusterExtraction<PointT> ec;
    ec.setClusterTolerance (tolerance_);
    ec.setMinClusterSize (min_size_);
    ec.setMaxClusterSize (std::numeric_limits<int>::max());
    ec.setInputCloud (s.cloud);
    ec.setIndices (rest);
    std::vector<pcl::PointIndices> objects_found;
    ec.extract (objects_found);
    for (std::size_t c = 0; c < objects_found.size(); ++c)
      for (const auto idx : objects_found[c].indices)
        label[static_cast<std::size_t> (idx)] = 1 + static_cast<int> (c);
    r.scores["plane-euclidean"] = score (featuresBySegment (*s.features, label),
                                         *s.features,
                                         s.truth,
                                         s.detect_ms + sw.getTime());
  }

private:
  float plane_ = 0.01f, tolerance_ = 0.01f;
  int min_size_ = 1;
};

/** region-growing: RegionGrowingRGB on the dense cloud; each feature takes its
 * point's region (or its neighbourhood's majority). */
class RegionGrowingMethod : public Method {
public:
  std::vector<std::string>
  rows () const override
  {
    return {"region-growing"};
  }
  bool
  parse (int argc, char** argv, const SharedParameters&) override
  {
    parse_argument (argc, argv, "-rg_dist", distance_);
    parse_argument (argc, argv, "-rg_pcol", point_colour_);
    parse_argument (argc, argv, "-rg_rcol", region_colour_);
    parse_argument (argc, argv, "-rg_min", min_size_);
    parse_argument (argc, argv, "-rg_k", neighbours_);
    parse_argument (argc, argv, "-rg_smooth", smoothness_);
    parse_argument (argc, argv, "-rg_curv", curvature_);
    parse_argument (argc, argv, "-rg_nsmooth", normal_smoothing_);
    parse_argument (argc, argv, "-rg_depth_change", depth_change_);
    return true;
  }
  std::string
  describe (const std::string&) const override
  {
    char buf[768];
    std::snprintf (buf,
                   sizeof buf,
                   "RegionGrowingRGB, distance %g m, point colour %g, region colour "
                   "%g, min size %d, %d neighbours, "
                   "normal test %g deg (0: off; IntegralImageNormalEstimation, "
                   "smoothing %g px, depth change %g), "
                   "curvature %g; a feature outside every region takes the majority "
                   "region of its 7x7 pixels",
                   distance_,
                   point_colour_,
                   region_colour_,
                   min_size_,
                   neighbours_,
                   smoothness_,
                   normal_smoothing_,
                   depth_change_,
                   curvature_);
    return buf;
  }
  void
  run (const SceneInput& s, SceneResult& r, PointAri*) override
  {
    pcl::StopWatch sw;
    pcl::search::KdTree<PointT>::Ptr tree (new pcl::search::KdTree<PointT>);
    pcl::RegionGrowingRGB<PointT> rg;
    rg.setInputCloud (s.cloud);
    rg.setIndices (s.finite);
    rg.setSearchMethod (tree);
    rg.setDistanceThreshold (distance_);
    rg.setPointColorThreshold (point_colour_);
    rg.setRegionColorThreshold (region_colour_);
    rg.setMinClusterSize (min_size_);
    rg.setNumberOfNeighbours (static_cast<unsigned int> (neighbours_));
    pcl::PointCloud<pcl::Normal>::Ptr normals (new pcl::PointCloud<pcl::Normal>);
    pcl::IndicesPtr with_normal (new pcl::Indices);
    if (smoothness_ > 0.0f) {
      // Organized normals (integral images): fast, and region growing then
      // also stops at folds, not only at colour changes.
      pcl::IntegralImageNormalEstimation<PointT, pcl::Normal> ne;
      ne.setNormalEstimationMethod (ne.AVERAGE_3D_GRADIENT);
      ne.setMaxDepthChangeFactor (depth_change_);
      ne.setNormalSmoothingSize (normal_smoothing_);
      ne.setInputCloud (s.cloud);
      ne.compute (*normals);
      for (const auto idx : *s.finite)
        if (pcl::isNormalFinite ((*normals)[idx]))
          with_normal->push_back (idx);
      rg.setIndices (with_normal);
      rg.setInputNormals (normals);
      rg.setNormalTestFlag (true);
      rg.setSmoothnessThreshold (pcl::deg2rad (smoothness_));
      rg.setCurvatureTestFlag (true);
      rg.setCurvatureThreshold (curvature_);
    }
    std::vector<pcl::PointIndices> regions;
    rg.extract (regions);
    r.scores["region-growing"] =
        score (featuresBySegment (*s.features,
                                  labelsFromClusters (s.cloud->size(), regions),
                                  static_cast<int> (s.cloud->width)),
               *s.features,
               s.truth,
               s.detect_ms + sw.getTime());
  }

private:
  float distance_ = 0.01f;
  // Chosen on 9 learn scenes (every fifth): the normal test at 3 degrees is
  // what separates objects from the table; colour (10/10 before) alone leaks
  // across blurred borders and splits textured boxes. Then on 9 others
  // (learn2, 7, ..., 42): the colour tests (40/40 before: 0.65 on all 45)
  // cost more than they give, so 255 turns them off (0.715); the normal test
  // stays sharp (2.75 / 3.25 degrees: 0.59 / 0.70 on those 9 against 0.74 at 3).
  float point_colour_ = 255.0f, region_colour_ = 255.0f;
  int min_size_ = 600, neighbours_ = 30;
  float smoothness_ = 3.0f; // degrees; 0: no normal test
  float curvature_ = 10.0f; // high: no point is kept from seeding by its curvature
  float normal_smoothing_ = 10.0f,
        depth_change_ = 0.02f; // IntegralImageNormalEstimation
};

/** lccp: LccpKeyframeSegmenter (supervoxels + LCCP) on the dense cloud. */
class LccpMethod : public Method {
public:
  std::vector<std::string>
  rows () const override
  {
    return {"lccp"};
  }
  bool
  parse (int argc, char** argv, const SharedParameters&) override
  {
    parse_argument (argc, argv, "-lccp_voxel", voxel_);
    parse_argument (argc, argv, "-lccp_seed", seed_);
    parse_argument (argc, argv, "-lccp_concavity", concavity_);
    parse_argument (argc, argv, "-lccp_smooth", smoothness_);
    parse_argument (argc, argv, "-lccp_min", min_size_);
    return true;
  }
  std::string
  describe (const std::string&) const override
  {
    char buf[512];
    std::snprintf (buf,
                   sizeof buf,
                   "SupervoxelClustering voxel %g m, seed %g m, single camera "
                   "transform + LCCPSegmentation "
                   "concavity %g deg, smoothness %g, sanity check, min segment %d",
                   voxel_,
                   seed_,
                   concavity_,
                   smoothness_,
                   min_size_);
    return buf;
  }
  void
  run (const SceneInput& s, SceneResult& r, PointAri* point_ari) override
  {
    plc::LccpKeyframeSegmenter<PointT> lccp;
    lccp.setVoxelResolution (voxel_);
    lccp.setSeedResolution (seed_);
    lccp.setConcavityTolerance (concavity_);
    lccp.setSmoothnessThreshold (smoothness_);
    lccp.setMinSegmentSize (static_cast<std::uint32_t> (min_size_));
    lccp.setInputCloud (s.cloud);
    lccp.setIndices (s.features);
    std::vector<pcl::PointIndices> clusters;
    lccp.extract (clusters);
    r.scores["lccp"] = score (
        clusters, *s.features, s.truth, s.detect_ms + lccp.getTimings().total_ms);
    if (point_ari) {
      std::vector<int> segment (lccp.getPointLabels().begin(),
                                lccp.getPointLabels().end());
      for (auto& l : segment)
        l = l == 0 ? -1 : l;
      (*point_ari)["lccp"].push_back (perPointAri (*s.cloud, segment));
    }
  }

private:
  float voxel_ = 0.0075f, seed_ = 0.03f, concavity_ = 20.0f, smoothness_ = 0.1f;
  int min_size_ = 3;
};

/** Every method, in the order of the tables' rows (and of the runs per scene). */
std::vector<std::unique_ptr<Method>>
makeRegistry ()
{
  std::vector<std::unique_ptr<Method>> registry;
  registry.push_back (std::make_unique<PaperMethod>());
  registry.push_back (std::make_unique<SparseMethod>());
  registry.push_back (std::make_unique<DenseMethod>());
  registry.push_back (std::make_unique<EuclideanMethod>());
  registry.push_back (std::make_unique<ConditionalMethod>());
  registry.push_back (std::make_unique<PlaneEuclideanMethod>());
  registry.push_back (std::make_unique<RegionGrowingMethod>());
  registry.push_back (std::make_unique<LccpMethod>());
  return registry;
}

/** The registry's entries that -methods selects (any of an entry's rows
 * selects it: one run gives all its rows; empty: all). False after printing
 * why on an unknown name. */
bool
selectMethods (const std::string& methods_arg,
               const std::vector<std::unique_ptr<Method>>& registry,
               std::vector<Method*>& selected)
{
  std::set<std::string> asked;
  std::stringstream ss (methods_arg);
  for (std::string m; std::getline (ss, m, ',');) {
    const bool known = std::any_of (registry.begin(), registry.end(), [&m] (auto& e) {
      const auto rows = e->rows();
      return std::find (rows.begin(), rows.end(), m) != rows.end();
    });
    if (!known) {
      print_error ("-methods: unknown method '%s'\n", m.c_str());
      return false;
    }
    asked.insert (m);
  }
  for (const auto& e : registry) {
    const auto rows = e->rows();
    if (methods_arg.empty() || std::any_of (rows.begin(), rows.end(), [&] (auto& r) {
          return asked.count (r) > 0;
        }))
      selected.push_back (e.get());
  }
  return true;
}

// ---------------------------------------------------------------- sequence

/** `sequence RESULT_DIR ... TRUTH`'s command line. */
struct SequenceOptions {
  std::vector<std::string> runs; ///< RESULT_DIRs
  fs::path truth_dir;
  std::string json_path;
  double tolerance = 0.01; ///< -match
};

bool
parseSequenceOptions (int argc, char** argv, SequenceOptions& o)
{
  parse_argument (argc, argv, "-json", o.json_path);
  parse_argument (argc, argv, "-match", o.tolerance);
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-json" || a == "-match")
      ++i;
    else
      o.runs.push_back (a);
  }
  if (o.runs.size() < 2) {
    print_error ("Syntax is: %s sequence RESULT_DIR [RESULT_DIR ...] TRUTH [-json f] "
                 "[-match metres]\n",
                 argv[0]);
    return false;
  }
  o.truth_dir = o.runs.back();
  o.runs.pop_back();
  if (!fs::exists (o.truth_dir / "scene.txt")) {
    print_error ("%s: no scene.txt: TRUTH must be a sequence written by "
                 "pcl_live_cluster_synthetic\n",
                 o.truth_dir.c_str());
    return false;
  }
  return true;
}

/** Two runs' agreement on their shared features. */
struct RunAgreement {
  std::size_t a = 0, b = 0;
  double ari = 0.0;
  std::size_t shared = 0;
};

bool
writeSequenceJson (const SequenceOptions& o,
                   const std::vector<plc::SequenceScore>& scores,
                   const std::vector<RunAgreement>& agreement)
{
  std::ofstream json (o.json_path);
  json << "{\n  \"runs\": [\n";
  for (std::size_t r = 0; r < scores.size(); ++r) {
    const auto& s = scores[r];
    json << "    {\"dir\": \"" << o.runs[r] << "\", \"features\": " << s.features
         << ", \"ari\": " << s.ari << ", \"nmi\": " << s.nmi
         << ", \"clusters\": " << s.clusters << ", \"objects\": " << s.objects
         << ", \"keyframe_ari\": " << s.keyframe_ari
         << ", \"stability\": " << s.mean_stability
         << ", \"mean_best_iou\": " << s.mean_best_iou
         << ", \"objects_scored\": " << s.objects_scored
         << ", \"objects_recovered\": " << s.objects_recovered << "}"
         << (r + 1 < scores.size() ? "," : "") << "\n";
  }
  json << "  ],\n  \"agreement\": [\n";
  for (std::size_t i = 0; i < agreement.size(); ++i) {
    const auto& g = agreement[i];
    json << "    {\"a\": " << g.a << ", \"b\": " << g.b << ", \"ari\": " << g.ari
         << ", \"shared\": " << g.shared << "}" << (i + 1 < agreement.size() ? "," : "")
         << "\n";
  }
  json << "  ]\n}\n";
  if (!json) {
    print_error ("%s: cannot write\n", o.json_path.c_str());
    return false;
  }
  return true;
}

/** `sequence RESULT_DIR [RESULT_DIR ...] TRUTH`: scores finished runs of
 * pcl_live_cluster_sequence against a synthetic scene's objects, their id
 * stability, and (several runs of the scene with different motions) their
 * agreement on shared features, the paper's consistency claim (Figure 3). */
int
evaluateSequences (int argc, char** argv)
{
  SequenceOptions o;
  if (!parseSequenceOptions (argc, argv, o))
    return -1;
  // The synthetic scene's geometry does not depend on its texture seed, so the
  // default scene gives the object at any 3D point.
  const plc::SyntheticScene scene;
  const plc::TruthFunction truth = [&scene] (const Eigen::Vector3d& p) {
    return scene.objectAt (p, 0.02);
  };
  std::vector<plc::SequenceRunResult> runs (o.runs.size());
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
  for (std::size_t r = 0; r < o.runs.size(); ++r) {
    std::string error;
    if (!plc::loadSequenceRun (o.runs[r], runs[r], &error)) {
      print_error ("%s\n", error.c_str());
      return -1;
    }
    scores.push_back (plc::scoreSequenceRun (runs[r], truth));
    const auto& s = scores.back();
    print_info ("%-28s %6zu %7.3f %6.3f %4zu / %-3zu %8.3f %9.3f %5zu / %zu\n",
                o.runs[r].c_str(),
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
  std::vector<RunAgreement> agreement;
  for (std::size_t a = 0; a < runs.size(); ++a)
    for (std::size_t b = a + 1; b < runs.size(); ++b) {
      RunAgreement g{a, b, 0.0, 0};
      g.ari = plc::crossRunAgreement (runs[a], runs[b], o.tolerance, &g.shared);
      agreement.push_back (g);
      print_info ("agreement %s ~ %s: ARI %.3f on %zu shared features\n",
                  o.runs[a].c_str(),
                  o.runs[b].c_str(),
                  g.ari,
                  g.shared);
    }
  if (!o.json_path.empty() && !writeSequenceJson (o, scores, agreement))
    return -1;
  return 0;
}

// ---------------------------------------------------------------- mosd

/** A scene to score: an mOSD file, or a generated hard tabletop. */
struct SceneSource {
  std::string name;
  bool synthetic = false;
  fs::path file;
  int kind = 0; // synthetic: its plc::HardTabletopKind
  std::uint32_t seed = 0;
};

/** `mosd DIR`'s command line, but for the methods' own flags. */
struct MosdOptions {
  std::vector<SceneSource> sources;
  std::string categories_arg; ///< -categories
  std::vector<std::pair<std::regex, std::string>> category_rules;
  plc::DepthDegradation synthetic_depth;
  plc::FeatureDetectionParameters detection;
  plc_apps::ReprojectionOptions reprojection;
  SharedParameters shared;
  std::string json_path, methods_arg;
  bool per_point = false;
};

/** DIR's PCDs in scene order, then the -synthetic scenes. */
bool
listScenes (int argc, char** argv, MosdOptions& o)
{
  const fs::path dir = argv[2];
  std::vector<fs::path> files;
  if (dir != "-") {
    if (!fs::is_directory (dir)) {
      print_error ("%s: not a directory\n", dir.c_str());
      return false;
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
  parse_argument (argc, argv, "-categories", o.categories_arg);
  if (!o.categories_arg.empty() && o.categories_arg != "content") {
    std::string error;
    if (!readCategoryRules (o.categories_arg, o.category_rules, error)) {
      print_error ("-categories: %s\n", error.c_str());
      return false;
    }
  }
  int synthetic_scenes = 0;
  std::uint32_t synthetic_seed = 1;
  std::string synthetic_degradation = "noise:0.0028+blobs:0.05";
  parse_argument (argc, argv, "-synthetic", synthetic_scenes);
  parse_argument (argc, argv, "-synthetic_seed", synthetic_seed);
  parse_argument (argc, argv, "-synthetic_depth", synthetic_degradation);
  if (synthetic_scenes > 0 && synthetic_degradation != "none") {
    std::string error;
    if (!plc::parseDepthDegradation (
            synthetic_degradation, o.synthetic_depth, &error)) {
      print_error ("-synthetic_depth: %s\n", error.c_str());
      return false;
    }
  }
  if (files.empty() && synthetic_scenes <= 0) {
    print_error ("%s: no .pcd files\n", dir.c_str());
    return false;
  }
  for (const auto& f : files)
    o.sources.push_back ({f.stem().string(), false, f, 0, 0});
  const auto& kinds = plc::allHardTabletopKinds();
  for (int k = 0; k < synthetic_scenes; ++k) {
    const auto kind = kinds[static_cast<std::size_t> (k) % kinds.size()];
    SceneSource s;
    s.seed = synthetic_seed + static_cast<std::uint32_t> (k);
    s.name = "syn-" + plc::hardTabletopKindName (kind) + "-" + std::to_string (s.seed);
    s.synthetic = true;
    s.kind = static_cast<int> (kind);
    o.sources.push_back (s);
  }
  return true;
}

bool
parseMosdOptions (int argc, char** argv, MosdOptions& o)
{
  if (!listScenes (argc, argv, o))
    return false;
  const plc::KeyframeClustering<PointT> paper;
  SharedParameters& s = o.shared;
  s.alpha = paper.getAlpha();
  s.sigma = paper.getSigmaFraction();
  s.beta = paper.getBeta();
  s.patch = paper.getPatchSize();
  s.bins = paper.getBinsPerChannel();
  parse_argument (argc, argv, "-max_features", o.detection.max_features);
  if (!plc_apps::parseReprojectionOptions (argc, argv, o.reprojection))
    return false;
  parse_argument (argc, argv, "-alpha", s.alpha);
  parse_argument (argc, argv, "-beta", s.beta);
  parse_argument (argc, argv, "-sigma", s.sigma);
  parse_argument (argc, argv, "-patch", s.patch);
  parse_argument (argc, argv, "-bins", s.bins);
  parse_argument (argc, argv, "-json", o.json_path);
  parse_argument (argc, argv, "-methods", o.methods_arg);
  o.detection.border = s.patch / 2;
  o.per_point = find_switch (argc, argv, "-per_point");
  return true;
}

/** Loads (or renders) \a source as an organized labelled cloud; false after
 * printing why. */
bool
loadScene (const SceneSource& source, const MosdOptions& o, Cloud& cloud)
{
  plc::KeyframeFileInfo info;
  std::string error;
  bool loaded = false;
  if (source.synthetic) {
    loaded = plc::renderHardTabletop (static_cast<plc::HardTabletopKind> (source.kind),
                                      source.seed,
                                      cloud,
                                      o.synthetic_depth,
                                      &error);
    info.has_label = true;
  }
  else
    loaded = plc::loadKeyframePCD (source.file.string(), cloud, info, error);
  const auto& rp = o.reprojection;
  if (loaded && info.has_label && cloud.height <= 1 && rp.K.valid()) {
    // A scene stored without its NaN points: back into its camera's grid.
    if (plc::reprojectToOrganized (cloud, rp.K, rp.width, rp.height, cloud, &error) < 0)
      error = source.file.string() + ": " + error;
  }
  if (!loaded || !info.has_label || cloud.height <= 1) {
    print_error (
        "%s\n",
        error.empty()
            ? (source.file.string() + ": not an organized labelled cloud").c_str()
            : error.c_str());
    return false;
  }
  return true;
}

/** The category a scene is reported under: a -categories rule, the learn
 * split's documented ranges, else its content. */
std::string
sceneCategory (const SceneSource& source, const SceneResult& r, const MosdOptions& o)
{
  if (source.synthetic)
    return "syn " +
           plc::hardTabletopKindName (static_cast<plc::HardTabletopKind> (source.kind));
  if (!o.category_rules.empty()) {
    for (const auto& [re, category] : o.category_rules)
      if (std::regex_match (r.name, re))
        return category;
    return r.content;
  }
  if (o.categories_arg.empty() && r.name.rfind ("learn", 0) == 0 &&
      plc::mosdLearnCategory (r.index) != "other")
    return plc::mosdLearnCategory (r.index);
  return r.content;
}

/** The features of a loaded scene, each with its object, and its finite points. */
SceneInput
prepareScene (const std::string& name,
              const Cloud::Ptr& cloud,
              const plc::FeatureDetectionParameters& detection)
{
  SceneInput s;
  s.name = name;
  s.cloud = cloud;
  pcl::StopWatch sw;
  s.features.reset (
      new pcl::Indices (plc::detectOrganizedFeatures (*cloud, detection)));
  s.detect_ms = sw.getTime();
  for (const auto idx : *s.features)
    s.truth[idx] = plc::mosdObjectLabel ((*cloud)[idx].label);
  s.finite.reset (new pcl::Indices);
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (pcl::isXYZFinite ((*cloud)[i]))
      s.finite->push_back (static_cast<pcl::index_t> (i));
  return s;
}

/** The selected methods' rows, in table order. */
std::vector<std::string>
rowsOf (const std::vector<Method*>& methods)
{
  std::vector<std::string> rows;
  for (const auto* m : methods)
    for (const auto& r : m->rows())
      rows.push_back (r);
  return rows;
}

/** Runs every selected method on every scene, printing a row per scene.
 * \return the scenes that could not be loaded. */
int
evaluateScenes (const MosdOptions& o,
                const std::vector<Method*>& methods,
                std::vector<SceneResult>& results,
                PointAri& point_ari)
{
  const auto rows = rowsOf (methods);
  int failures = 0;
  print_info ("%-12s %5s %4s", "scene", "feat", "obj");
  for (const auto& m : rows)
    print_info (" | %-16s ARI   NMI   k    ms", m.c_str());
  print_info ("\n");
  for (const auto& source : o.sources) {
    Cloud::Ptr cloud (new Cloud);
    if (!loadScene (source, o, *cloud)) {
      ++failures;
      continue;
    }
    SceneResult r;
    r.name = source.name;
    r.index = sceneIndex (r.name);
    r.synthetic = source.synthetic;
    r.content = plc::mosdContentCategory (plc::mosdSceneContent (*cloud));
    r.category = sceneCategory (source, r, o);
    const SceneInput scene = prepareScene (r.name, cloud, o.detection);
    std::set<std::int64_t> objects;
    for (const auto& e : scene.truth)
      objects.insert (e.second);
    r.features = scene.features->size();
    r.objects = static_cast<int> (objects.size());
    for (auto* m : methods)
      m->run (scene, r, o.per_point ? &point_ari : nullptr);
    print_info ("%-12s %5zu %4d", r.name.c_str(), r.features, r.objects);
    for (const auto& m : rows) {
      const Score& s = r.scores[m];
      print_info (
          " | %-16s %5.2f %5.2f %3.0f %5.1f", "", s.ari, s.nmi, s.clusters, s.ms);
    }
    print_info ("\n");
    results.push_back (r);
  }
  return failures;
}

/** The scenes grouped by category (and the means over mOSD and synthetic
 * scenes), with each group's mean scores per row. */
struct Summary {
  std::map<std::string, std::vector<const SceneResult*>> groups;
  /** Report order: the mOSD categories, their mean, the synthetic ones, theirs. */
  std::vector<std::string> order;
  std::map<std::string, std::map<std::string, Score>> means;
  std::map<std::string, double> mean_objects;
};

Summary
summarise (const std::vector<SceneResult>& results,
           const std::vector<std::string>& rows)
{
  Summary s;
  for (const auto& r : results) {
    s.groups[r.category].push_back (&r);
    s.groups[r.synthetic ? "syn mean" : "mean"].push_back (&r);
  }
  for (const bool synthetic : {false, true}) {
    for (const auto& [name, members] : s.groups)
      if (name != "mean" && name != "syn mean" &&
          members.front()->synthetic == synthetic)
        s.order.push_back (name);
    if (s.groups.count (synthetic ? "syn mean" : "mean"))
      s.order.push_back (synthetic ? "syn mean" : "mean");
  }
  for (const auto& [name, members] : s.groups) {
    double objects = 0.0;
    for (const auto* r : members)
      objects += r->objects;
    s.mean_objects[name] = objects / members.size();
    for (const auto& m : rows) {
      Score mean;
      for (const auto* r : members) {
        const Score& x = r->scores.at (m);
        mean.ari += x.ari / members.size();
        mean.nmi += x.nmi / members.size();
        mean.clusters += x.clusters / members.size();
        mean.ms += x.ms / members.size();
      }
      s.means[name][m] = mean;
    }
  }
  return s;
}

/** -json: parameters, methods, every scene and the summary. */
bool
writeMosdJson (const MosdOptions& o,
               const std::vector<Method*>& methods,
               const std::vector<SceneResult>& results,
               Summary& summary)
{
  std::ofstream json (o.json_path);
  if (!json) {
    print_error ("%s: cannot write\n", o.json_path.c_str());
    return false;
  }
  const SharedParameters& p = o.shared;
  json << "{\n  \"parameters\": {\"alpha\": " << p.alpha << ", \"beta\": " << p.beta
       << ", \"sigma\": " << p.sigma << ", \"patch\": " << p.patch
       << ", \"bins\": " << p.bins << ", \"max_features\": " << o.detection.max_features
       << "},\n  \"methods\": {";
  bool first = true;
  for (const auto* m : methods)
    for (const auto& row : m->rows()) {
      json << (first ? "" : ", ") << "\"" << row << "\": \"" << m->describe (row)
           << "\"";
      first = false;
    }
  const auto rows = rowsOf (methods);
  json << "},\n  \"scenes\": [\n";
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    json << "    {\"scene\": \"" << r.name << "\", \"category\": \"" << r.category
         << "\", \"content\": \"" << r.content
         << "\", \"synthetic\": " << (r.synthetic ? "true" : "false")
         << ", \"features\": " << r.features << ", \"objects\": " << r.objects;
    for (const auto& m : rows) {
      const Score& s = r.scores.at (m);
      json << ", \"" << m << "\": {\"ari\": " << s.ari << ", \"nmi\": " << s.nmi
           << ", \"clusters\": " << s.clusters << ", \"ms\": " << s.ms << "}";
    }
    json << "}" << (i + 1 < results.size() ? "," : "") << "\n";
  }
  json << "  ],\n  \"summary\": {\n";
  std::size_t g = 0;
  for (const auto& name : summary.order) {
    json << "    \"" << name << "\": {\"scenes\": " << summary.groups[name].size()
         << ", \"objects\": " << summary.mean_objects[name];
    for (const auto& m : rows) {
      const Score& mean = summary.means[name][m];
      json << ", \"" << m << "\": {\"ari\": " << mean.ari << ", \"nmi\": " << mean.nmi
           << ", \"clusters\": " << mean.clusters << ", \"ms\": " << mean.ms << "}";
    }
    json << "}" << (++g < summary.groups.size() ? "," : "") << "\n";
  }
  json << "  }\n}\n";
  return true;
}

/** The per-category means, and README-ready tables of the means. */
void
printSummary (const std::vector<std::string>& rows, Summary& s)
{
  print_info ("\n%-18s %3s %5s", "category", "n", "obj");
  for (const auto& m : rows)
    print_info (" | %-16s ARI   NMI   k     ms", m.c_str());
  print_info ("\n");
  for (const auto& name : s.order) {
    print_info (
        "%-18s %3zu %5.1f", name.c_str(), s.groups[name].size(), s.mean_objects[name]);
    for (const auto& m : rows) {
      const Score& mean = s.means[name][m];
      print_info (" | %-16s %5.2f %5.2f %5.1f %5.1f",
                  "",
                  mean.ari,
                  mean.nmi,
                  mean.clusters,
                  mean.ms);
    }
    print_info ("\n");
  }
  // README-ready tables: one row per method.
  for (const std::string mean : {"mean", "syn mean"}) {
    if (!s.groups.count (mean))
      continue;
    print_info ("\n%s: | method | ARI | NMI | clusters (objects %.1f) | ms "
                "|\n|---|---|---|---|---|\n",
                mean == "mean" ? "scenes of DIR" : "synthetic scenes",
                s.mean_objects[mean]);
    for (const auto& m : rows) {
      const Score& x = s.means[mean][m];
      print_info ("| %s | %.2f | %.2f | %.1f | %.1f |\n",
                  m.c_str(),
                  x.ari,
                  x.nmi,
                  x.clusters,
                  x.ms);
    }
  }
  print_info ("\nARI per category:\n| method |");
  for (const auto& name : s.order)
    print_info (" %s (%zu) |", name.c_str(), s.groups[name].size());
  print_info ("\n|---|");
  for (std::size_t i = 0; i < s.order.size(); ++i)
    print_info ("---|");
  print_info ("\n");
  for (const auto& m : rows) {
    print_info ("| %s |", m.c_str());
    for (const auto& name : s.order)
      print_info (" %.3f |", s.means[name][m].ari);
    print_info ("\n");
  }
}

/** -per_point's table, dense against lccp time, and the categories read from
 * the labels (any split) against the reported ones. */
void
printDiagnostics (const MosdOptions& o,
                  const std::vector<std::string>& rows,
                  const std::vector<SceneResult>& results,
                  const PointAri& point_ari,
                  Summary& s)
{
  if (o.per_point) {
    print_info ("\nPer point (-per_point: every point with an mOSD label) vs per "
                "feature, mean ARI:\n"
                "| method | per point | per feature |\n|---|---|---|\n");
    for (const auto& [m, values] : point_ari) {
      double mean = 0.0;
      for (const double v : values)
        mean += v / static_cast<double> (values.size());
      print_info ("| %s | %.3f | %.3f |\n", m.c_str(), mean, s.means["mean"][m].ari);
    }
  }
  const auto wants = [&rows] (const std::string& m) {
    return std::find (rows.begin(), rows.end(), m) != rows.end();
  };
  if (wants ("dense") && wants ("lccp"))
    for (const std::string mean : {"mean", "syn mean"})
      if (s.groups.count (mean))
        print_info ("%s: dense / lccp time per scene %.1f / %.1f ms = %.3f\n",
                    mean.c_str(),
                    s.means[mean]["dense"].ms,
                    s.means[mean]["lccp"].ms,
                    s.means[mean]["dense"].ms / s.means[mean]["lccp"].ms);
  std::map<std::string, std::map<std::string, int>> agreement;
  for (const auto& r : results)
    if (!r.synthetic)
      ++agreement[r.category][r.content];
  if (!agreement.empty() && o.categories_arg != "content") {
    print_info ("\nScenes per category by content (mosdSceneContent) in each reported "
                "category:\n");
    for (const auto& [category, contents] : agreement) {
      print_info ("  %-18s:", category.c_str());
      for (const auto& [content, n] : contents)
        print_info (" %s %d;", content.c_str(), n);
      print_info ("\n");
    }
  }
}

/** `mosd DIR`: every selected method on every scene, scored per feature. */
int
evaluateMosd (int argc, char** argv)
{
  MosdOptions o;
  if (!parseMosdOptions (argc, argv, o))
    return -1;
  const auto registry = makeRegistry();
  std::vector<Method*> methods;
  if (!selectMethods (o.methods_arg, registry, methods))
    return -1;
  for (const auto& m : registry)
    if (!m->parse (argc, argv, o.shared))
      return -1;
  print_info ("Methods (time = feature detection + method, per scene):\n");
  for (const auto* m : methods)
    for (const auto& row : m->rows())
      print_info ("  %-16s %s\n", row.c_str(), m->describe (row).c_str());
  std::vector<SceneResult> results;
  PointAri point_ari;
  const int failures = evaluateScenes (o, methods, results, point_ari);
  if (results.empty())
    return -1;
  const auto rows = rowsOf (methods);
  Summary summary = summarise (results, rows);
  if (!o.json_path.empty() && !writeMosdJson (o, methods, results, summary))
    return -1;
  printSummary (rows, summary);
  printDiagnostics (o, rows, results, point_ari, summary);
  return failures == 0 ? 0 : 1;
}
} // namespace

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
  return evaluateMosd (argc, argv);
}
