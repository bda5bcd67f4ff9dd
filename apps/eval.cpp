/*
 * pcl_live_cluster_eval: scores keyframe clustering against ground truth.
 *
 *   pcl_live_cluster_eval mosd DIR [-json out.json] [options]
 *
 * For every organized labelled PointXYZRGBL scene in DIR (the mOSD format),
 * detects up to 300 features, clusters them, and scores the clusters against
 * the per-object labels at those features (ARI, NMI, clusters vs objects).
 */
#include <pcl_live_cluster/clustering_metrics.h>
#include <pcl_live_cluster/feature_detection.h>
#include <pcl_live_cluster/keyframe_clustering.h>
#include <pcl_live_cluster/keyframe_io.h>
#include <pcl_live_cluster/mosd.h>

#include <pcl/common/time.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>

using namespace pcl::console;
namespace plc = pcl::live_cluster;
namespace fs = std::filesystem;

namespace
{
struct Score
{
  double ari = 0.0, nmi = 0.0, clusters = 0.0, ms = 0.0;
};

struct SceneResult
{
  std::string name;
  int index = -1;
  std::size_t features = 0;
  int objects = 0;
  std::map<std::string, Score> scores;
};

Score
score (const std::vector<pcl::PointIndices>& clusters, const pcl::Indices& features,
       const std::map<pcl::index_t, std::int64_t>& truth, double ms)
{
  std::map<pcl::index_t, std::int64_t> predicted;
  for (std::size_t c = 0; c < clusters.size (); ++c)
    for (const auto idx : clusters[c].indices)
      predicted[idx] = static_cast<std::int64_t> (c);
  std::vector<std::int64_t> a, b;
  std::int64_t unclustered = -1;
  for (const auto idx : features)
  {
    a.push_back (truth.at (idx));
    const auto it = predicted.find (idx);
    b.push_back (it != predicted.end () ? it->second : unclustered--); // a feature left out is alone
  }
  Score s;
  s.ari = plc::adjustedRandIndex (a, b);
  s.nmi = plc::normalizedMutualInformation (a, b);
  s.clusters = static_cast<double> (clusters.size ());
  s.ms = ms;
  return s;
}

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s mosd DIR [options]\n", name);
  print_info ("  mosd DIR : every organized labelled PointXYZRGBL PCD in DIR (mOSD labels)\n"
              "  options:\n"
              "    -json FILE        : also write the results as JSON\n"
              "    -max_features N   : features detected per scene (default 300)\n"
              "    -alpha A -beta B -sigma F -patch P -bins N : KeyframeClustering parameters\n");
}

int
sceneIndex (const std::string& stem)
{
  std::smatch m;
  static const std::regex re ("([0-9]+)$");
  return std::regex_search (stem, m, re) ? std::stoi (m[1]) : -1;
}
} // namespace

int
main (int argc, char** argv)
{
  if (argc < 3 || find_switch (argc, argv, "-h") || std::string (argv[1]) != "mosd")
  {
    printHelp (argv[0]);
    return argc < 3 ? -1 : (find_switch (argc, argv, "-h") ? 0 : -1);
  }
  const fs::path dir = argv[2];
  if (!fs::is_directory (dir))
  {
    print_error ("%s: not a directory\n", dir.c_str ());
    return -1;
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator (dir))
    if (e.path ().extension () == ".pcd")
      files.push_back (e.path ());
  std::sort (files.begin (), files.end (), [] (const fs::path& a, const fs::path& b)
             {
               const int ia = sceneIndex (a.stem ().string ()), ib = sceneIndex (b.stem ().string ());
               return ia != ib ? ia < ib : a < b;
             });
  if (files.empty ())
  {
    print_error ("%s: no .pcd files\n", dir.c_str ());
    return -1;
  }

  plc::FeatureDetectionParameters detection;
  plc::KeyframeClustering<pcl::PointXYZRGBL> kc;
  float alpha = kc.getAlpha (), sigma = kc.getSigmaFraction ();
  double beta = kc.getBeta ();
  int patch = kc.getPatchSize (), bins = kc.getBinsPerChannel ();
  std::string json_path;
  parse_argument (argc, argv, "-max_features", detection.max_features);
  parse_argument (argc, argv, "-alpha", alpha);
  parse_argument (argc, argv, "-beta", beta);
  parse_argument (argc, argv, "-sigma", sigma);
  parse_argument (argc, argv, "-patch", patch);
  parse_argument (argc, argv, "-bins", bins);
  parse_argument (argc, argv, "-json", json_path);
  kc.setAlpha (alpha);
  kc.setBeta (beta);
  kc.setSigmaFraction (sigma);
  kc.setPatchSize (patch);
  kc.setBinsPerChannel (bins);
  detection.border = patch / 2;

  const std::vector<std::string> methods = {"paper", "paper-best-level"};
  std::vector<SceneResult> results;
  int failures = 0;
  print_info ("%-12s %5s %4s", "scene", "feat", "obj");
  for (const auto& m : methods)
    print_info (" | %-16s ARI   NMI   k    ms", m.c_str ());
  print_info ("\n");
  for (const auto& file : files)
  {
    pcl::PointCloud<pcl::PointXYZRGBL>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZRGBL>);
    plc::KeyframeFileInfo info;
    std::string error;
    if (!plc::loadKeyframePCD (file.string (), *cloud, info, error) || !info.has_label ||
        cloud->height <= 1)
    {
      print_error ("%s\n", error.empty () ? (file.string () + ": not an organized labelled cloud").c_str ()
                                          : error.c_str ());
      ++failures;
      continue;
    }
    SceneResult r;
    r.name = file.stem ().string ();
    r.index = sceneIndex (r.name);
    pcl::StopWatch sw;
    pcl::IndicesPtr features (new pcl::Indices (plc::detectOrganizedFeatures (*cloud, detection)));
    const double detect_ms = sw.getTime ();
    std::map<pcl::index_t, std::int64_t> truth;
    std::set<std::int64_t> objects;
    for (const auto idx : *features)
    {
      truth[idx] = plc::mosdObjectLabel ((*cloud)[idx].label);
      objects.insert (truth[idx]);
    }
    r.features = features->size ();
    r.objects = static_cast<int> (objects.size ());

    kc.setInputCloud (cloud);
    kc.setIndices (features);
    std::vector<pcl::PointIndices> clusters;
    kc.extract (clusters);
    r.scores["paper"] = score (clusters, *features, truth, detect_ms + kc.getTimings ().total_ms);
    // The best level of the same merge hierarchy, picked with the ground
    // truth: how much the AIC's level choice costs.
    Score best;
    best.ari = -1.0;
    for (std::size_t l = 0; l < kc.getAgglomeration ().levels.size (); ++l)
    {
      const Score s = score (kc.getClustersAtLevel (l), *features, truth, 0.0);
      if (s.ari > best.ari)
        best = s;
    }
    best.ms = r.scores["paper"].ms;
    r.scores["paper-best-level"] = best;

    print_info ("%-12s %5zu %4d", r.name.c_str (), r.features, r.objects);
    for (const auto& m : methods)
    {
      const Score& s = r.scores[m];
      print_info (" | %-16s %5.2f %5.2f %3.0f %5.1f", "", s.ari, s.nmi, s.clusters, s.ms);
    }
    print_info ("\n");
    results.push_back (r);
  }
  if (results.empty ())
    return -1;

  // Per category and overall means.
  std::map<std::string, std::vector<const SceneResult*>> groups;
  for (const auto& r : results)
  {
    groups[plc::mosdLearnCategory (r.index)].push_back (&r);
    groups["mean"].push_back (&r);
  }
  std::ofstream json;
  if (!json_path.empty ())
  {
    json.open (json_path);
    if (!json)
    {
      print_error ("%s: cannot write\n", json_path.c_str ());
      return -1;
    }
    json << "{\n  \"parameters\": {\"alpha\": " << alpha << ", \"beta\": " << beta << ", \"sigma\": " << sigma
         << ", \"patch\": " << patch << ", \"bins\": " << bins << ", \"max_features\": " << detection.max_features
         << "},\n  \"scenes\": [\n";
    for (std::size_t i = 0; i < results.size (); ++i)
    {
      const auto& r = results[i];
      json << "    {\"scene\": \"" << r.name << "\", \"category\": \"" << plc::mosdLearnCategory (r.index)
           << "\", \"features\": " << r.features << ", \"objects\": " << r.objects;
      for (const auto& m : methods)
      {
        const Score& s = r.scores.at (m);
        json << ", \"" << m << "\": {\"ari\": " << s.ari << ", \"nmi\": " << s.nmi << ", \"clusters\": "
             << s.clusters << ", \"ms\": " << s.ms << "}";
      }
      json << "}" << (i + 1 < results.size () ? "," : "") << "\n";
    }
    json << "  ],\n  \"summary\": {\n";
  }
  print_info ("\n%-18s %3s %5s", "category", "n", "obj");
  for (const auto& m : methods)
    print_info (" | %-16s ARI   NMI   k     ms", m.c_str ());
  print_info ("\n");
  std::size_t g = 0;
  for (const auto& [name, members] : groups)
  {
    double objects = 0.0;
    for (const auto* r : members)
      objects += r->objects;
    print_info ("%-18s %3zu %5.1f", name.c_str (), members.size (), objects / members.size ());
    if (json.is_open ())
      json << "    \"" << name << "\": {\"scenes\": " << members.size () << ", \"objects\": "
           << objects / members.size ();
    for (const auto& m : methods)
    {
      Score mean;
      for (const auto* r : members)
      {
        const Score& s = r->scores.at (m);
        mean.ari += s.ari / members.size ();
        mean.nmi += s.nmi / members.size ();
        mean.clusters += s.clusters / members.size ();
        mean.ms += s.ms / members.size ();
      }
      print_info (" | %-16s %5.2f %5.2f %5.1f %5.1f", "", mean.ari, mean.nmi, mean.clusters, mean.ms);
      if (json.is_open ())
        json << ", \"" << m << "\": {\"ari\": " << mean.ari << ", \"nmi\": " << mean.nmi << ", \"clusters\": "
             << mean.clusters << ", \"ms\": " << mean.ms << "}";
    }
    print_info ("\n");
    if (json.is_open ())
      json << "}" << (++g < groups.size () ? "," : "") << "\n";
  }
  if (json.is_open ())
    json << "  }\n}\n";
  return failures == 0 ? 0 : 1;
}
