#include <pcl/console/print.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <pcl_live_cluster/evaluation/synthetic_masks.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <vector>

namespace pcl {
namespace live_cluster {
namespace fs = std::filesystem;

namespace {
/** splitmix64: the same draws on every platform. */
class Draws {
public:
  explicit Draws (std::uint64_t seed) : state_ (seed) {}
  std::uint64_t
  next ()
  {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /** Uniform in [0, 1). */
  double
  uniform ()
  {
    return static_cast<double> (next() >> 11) * (1.0 / 9007199254740992.0);
  }
  /** Uniform integer in [lo, hi]. */
  int
  between (int lo, int hi)
  {
    return lo + static_cast<int> (next() % static_cast<std::uint64_t> (hi - lo + 1));
  }

private:
  std::uint64_t state_;
};

bool
parseProbability (const std::string& text, double& p)
{
  try {
    std::size_t used = 0;
    p = std::stod (text, &used);
    return used == text.size() && p >= 0.0 && p <= 1.0;
  }
  catch (const std::exception&) {
    return false;
  }
}

/** The instances of \a mask (CV_32S) and their pixel counts. */
std::map<int, std::size_t>
instanceSizes (const cv::Mat& mask)
{
  std::map<int, std::size_t> sizes;
  for (int v = 0; v < mask.rows; ++v) {
    const int* row = mask.ptr<int> (v);
    for (int u = 0; u < mask.cols; ++u)
      if (row[u] != 0)
        ++sizes[row[u]];
  }
  return sizes;
}
} // namespace

std::string
MaskSpoiling::describe() const
{
  if (clean())
    return "clean (the true ids)";
  std::ostringstream s;
  const char* sep = "";
  const auto add = [&] (const char* name, double p) {
    if (p > 0.0) {
      s << sep << name << " " << p;
      sep = ", ";
    }
  };
  add ("split", split);
  add ("merge", merge);
  add ("drop", drop);
  add ("missing", missing);
  if (shuffle) {
    s << sep << "ids shuffled";
    sep = ", ";
  }
  if (border > 0)
    s << sep << "border +-" << border << " px";
  return s.str();
}

bool
parseMaskSpoiling (const std::string& spec, MaskSpoiling& spoiling, std::string* error)
{
  spoiling = MaskSpoiling();
  if (spec == "clean")
    return true;
  if (spec.empty()) {
    if (error)
      *error = "empty mask spoiling: use clean or split:P, merge:P, drop:P, missing:P, "
               "shuffle, border:N, seed:S "
               "joined by +";
    return false;
  }
  std::stringstream in (spec);
  for (std::string step; std::getline (in, step, '+');) {
    const std::size_t colon = step.find (':');
    const std::string name = step.substr (0, colon),
                      value = colon == std::string::npos ? "" : step.substr (colon + 1);
    bool ok = true;
    if (name == "split")
      ok = parseProbability (value, spoiling.split);
    else if (name == "merge")
      ok = parseProbability (value, spoiling.merge);
    else if (name == "drop")
      ok = parseProbability (value, spoiling.drop);
    else if (name == "missing")
      ok = parseProbability (value, spoiling.missing);
    else if (name == "shuffle")
      ok = colon == std::string::npos;
    else if (name == "border" || name == "seed") {
      try {
        std::size_t used = 0;
        const long n = std::stol (value, &used);
        ok = used == value.size() && n >= 0 &&
             (name == "seed" ? n <= 0xFFFFFFFFl : n <= 20);
        if (ok && name == "border")
          spoiling.border = static_cast<int> (n);
        else if (ok)
          spoiling.seed = static_cast<std::uint32_t> (n);
      }
      catch (const std::exception&) {
        ok = false;
      }
    }
    else
      ok = false;
    if (name == "shuffle" && ok)
      spoiling.shuffle = true;
    if (!ok) {
      if (error)
        *error = "bad mask spoiling step '" + step + "' in '" + spec +
                 "': use clean or split:P, merge:P, drop:P, missing:P (P in [0, 1]), "
                 "shuffle, border:N (0..20 px), "
                 "seed:S, joined by +";
      return false;
    }
  }
  return true;
}

bool
makeInstanceMask (const cv::Mat& labels,
                  const MaskSpoiling& spoiling,
                  std::size_t frame_index,
                  cv::Mat& mask)
{
  mask.release();
  cv::Mat work;
  if (labels.type() == CV_32SC1)
    work = labels.clone();
  else if (labels.type() == CV_16UC1)
    labels.convertTo (work, CV_32S);
  else
    return false;
  Draws draws (static_cast<std::uint64_t> (spoiling.seed) * 0x100000001B3ull +
               frame_index * 7919u + 1u);
  // The frame-level draws first, so that one frame's fate does not depend on
  // how many instances it has.
  const bool missing = draws.uniform() < spoiling.missing;
  const bool dropped = draws.uniform() < spoiling.drop;
  if (missing)
    return true;
  if (dropped) {
    mask = cv::Mat::zeros (labels.size(), CV_16UC1);
    return true;
  }
  const cv::Mat kernel3 = cv::getStructuringElement (cv::MORPH_RECT, cv::Size (3, 3));
  // Merge: each instance, with probability merge, joins the neighbour it
  // shares most border with (chains resolved by union-find).
  if (spoiling.merge > 0.0) {
    const auto sizes = instanceSizes (work);
    std::map<int, int> parent;
    for (const auto& e : sizes)
      parent[e.first] = e.first;
    const auto find = [&] (int a) {
      while (parent[a] != a)
        a = parent[a] = parent[parent[a]];
      return a;
    };
    for (const auto& e : sizes) {
      if (!(draws.uniform() < spoiling.merge))
        continue;
      cv::Mat binary = work == e.first, grown;
      cv::dilate (binary, grown, kernel3);
      std::map<int, std::size_t> shared;
      for (int v = 0; v < work.rows; ++v) {
        const int* row = work.ptr<int> (v);
        const std::uint8_t* g = grown.ptr<std::uint8_t> (v);
        for (int u = 0; u < work.cols; ++u)
          if (g[u] && row[u] != 0 && row[u] != e.first)
            ++shared[row[u]];
      }
      if (shared.empty())
        continue;
      const auto best = std::max_element (
          shared.begin(), shared.end(), [] (const auto& a, const auto& b) {
            return a.second < b.second;
          });
      parent[find (e.first)] = find (best->first);
    }
    for (int v = 0; v < work.rows; ++v) {
      int* row = work.ptr<int> (v);
      for (int u = 0; u < work.cols; ++u)
        if (row[u] != 0)
          row[u] = find (row[u]);
    }
  }
  // Split: along a random line through the centroid; the far side gets a new id.
  if (spoiling.split > 0.0) {
    const auto sizes = instanceSizes (work);
    int next_id = sizes.empty() ? 1 : sizes.rbegin()->first + 1;
    for (const auto& e : sizes) {
      const bool split = draws.uniform() < spoiling.split;
      const double angle = draws.uniform() * 3.14159265358979323846;
      if (!split || e.second < 2)
        continue;
      const cv::Moments m = cv::moments (work == e.first, true);
      if (m.m00 <= 0.0)
        continue;
      const double cu = m.m10 / m.m00, cv_ = m.m01 / m.m00, du = std::cos (angle),
                   dv = std::sin (angle);
      const int id = next_id++;
      for (int v = 0; v < work.rows; ++v) {
        int* row = work.ptr<int> (v);
        for (int u = 0; u < work.cols; ++u)
          if (row[u] == e.first && (u - cu) * du + (v - cv_) * dv > 0.0)
            row[u] = id;
      }
    }
  }
  // Border noise: erode to 0 or dilate over the neighbours, per instance.
  if (spoiling.border > 0) {
    const auto sizes = instanceSizes (work);
    for (const auto& e : sizes) {
      const int k = draws.between (-spoiling.border, spoiling.border);
      if (k == 0)
        continue;
      const cv::Mat kernel = cv::getStructuringElement (
          cv::MORPH_ELLIPSE, cv::Size (2 * std::abs (k) + 1, 2 * std::abs (k) + 1));
      cv::Mat binary = work == e.first, changed;
      if (k > 0) {
        cv::dilate (binary, changed, kernel);
        work.setTo (e.first, changed & ~binary);
      }
      else {
        cv::erode (binary, changed, kernel);
        work.setTo (0, binary & ~changed);
      }
    }
  }
  // Ids: as they are (clamped to 16 bits), or shuffled.
  std::map<int, int> id_of;
  {
    const auto sizes = instanceSizes (work);
    std::set<int> used;
    for (const auto& e : sizes) {
      int id = std::min (e.first, 65535);
      if (spoiling.shuffle)
        do
          id = draws.between (1, 65535);
        while (used.count (id));
      used.insert (id);
      id_of[e.first] = id;
    }
  }
  mask.create (work.size(), CV_16UC1);
  for (int v = 0; v < work.rows; ++v) {
    const int* row = work.ptr<int> (v);
    std::uint16_t* out = mask.ptr<std::uint16_t> (v);
    for (int u = 0; u < work.cols; ++u)
      out[u] = row[u] == 0 ? 0 : static_cast<std::uint16_t> (id_of[row[u]]);
  }
  return true;
}

bool
writeSyntheticMasks (const std::string& dir,
                     const MaskSpoiling& spoiling,
                     SyntheticMaskCounts* counts,
                     std::string* error)
{
  const auto fail = [&] (const std::string& message) {
    if (error)
      *error = message;
    PCL_ERROR ("[pcl::live_cluster::writeSyntheticMasks] %s\n", message.c_str());
    return false;
  };
  SyntheticMaskCounts c;
  std::vector<fs::path> labels;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator (dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind ("frame-", 0) == 0 && name.size() > 16 &&
        name.compare (name.size() - 10, 10, ".label.png") == 0)
      labels.push_back (e.path());
  }
  if (ec)
    return fail (dir + ": cannot list (" + ec.message() + ")");
  if (labels.empty())
    return fail (dir + ": no frame-XXXXXX.label.png (true ids) to make masks from");
  std::sort (labels.begin(), labels.end());
  for (const auto& path : labels) {
    const std::string name = path.filename().string();
    const std::string stem = name.substr (0, name.size() - 10);
    std::size_t number = 0;
    try {
      number = static_cast<std::size_t> (std::stoul (stem.substr (6)));
    }
    catch (const std::exception&) {
      return fail (path.string() + ": no frame number in the name");
    }
    const cv::Mat ids = cv::imread (path.string(), cv::IMREAD_UNCHANGED);
    cv::Mat mask;
    if (ids.empty() || !makeInstanceMask (ids, spoiling, number, mask))
      return fail (path.string() + ": unreadable, or not 16-bit single-channel ids");
    const fs::path out = path.parent_path() / (stem + ".mask.png");
    if (mask.empty()) {
      fs::remove (out, ec);
      ++c.missing;
      continue;
    }
    bool ok = false;
    try {
      ok = cv::imwrite (out.string(), mask);
    }
    catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok)
      return fail (out.string() + ": cannot write");
    ++c.written;
    c.dropped += cv::countNonZero (mask) == 0 ? 1 : 0;
  }
  if (counts)
    *counts = c;
  return true;
}
} // namespace live_cluster
} // namespace pcl
