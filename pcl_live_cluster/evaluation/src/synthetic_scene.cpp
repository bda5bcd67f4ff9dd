/*
 * pcl_live_cluster - synthetic tabletop scene, ray-casting renderer, camera
 * paths and 7-Scenes writer (see synthetic_scene.h).
 */
#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include <pcl_live_cluster/evaluation/synthetic_scene.h>
#include <pcl_live_cluster/frontend/depth_degradation.h>
#include <pcl_live_cluster/frontend/rgbd_sequence.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <utility>

namespace fs = std::filesystem;

namespace pcl {
namespace live_cluster {
namespace {
constexpr double kPi = 3.14159265358979323846;
// Hits closer than this are ignored, so a shadow ray does not re-hit its own surface.
constexpr double kEpsilon = 1e-9;

bool
fail (std::string* error, const char* method, const std::string& message)
{
  PCL_ERROR ("[pcl::live_cluster::%s] %s\n", method, message.c_str());
  if (error)
    *error = message;
  return false;
}

// ------------------------------------------------------------ procedural noise

std::uint32_t
hash3 (std::int64_t x, std::int64_t y, std::uint32_t seed)
{
  // A 32-bit integer mix (lowbias32 style): cheap, well distributed, and the
  // same on every platform, which keeps the textures reproducible.
  std::uint32_t h = seed * 0x9E3779B9u;
  h ^= static_cast<std::uint32_t> (x) * 0x85EBCA6Bu;
  h = (h ^ (h >> 16)) * 0x7FEB352Du;
  h ^= static_cast<std::uint32_t> (y) * 0xC2B2AE35u;
  h = (h ^ (h >> 15)) * 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

/** Uniform in [0, 1) from a lattice hash. */
double
hash01 (std::int64_t x, std::int64_t y, std::uint32_t seed)
{
  return (hash3 (x, y, seed) >> 8) * (1.0 / 16777216.0);
}

/** Smooth value noise in [0, 1), unit lattice spacing. */
double
valueNoise (double x, double y, std::uint32_t seed)
{
  const double fx = std::floor (x), fy = std::floor (y);
  const auto ix = static_cast<std::int64_t> (fx), iy = static_cast<std::int64_t> (fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3.0 - 2.0 * tx);
  ty = ty * ty * (3.0 - 2.0 * ty);
  const double a = hash01 (ix, iy, seed), b = hash01 (ix + 1, iy, seed);
  const double c = hash01 (ix, iy + 1, seed), d = hash01 (ix + 1, iy + 1, seed);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

double
frac (double x)
{
  return x - std::floor (x);
}

std::int64_t
cell (double x)
{
  return static_cast<std::int64_t> (std::floor (x));
}

/** Texture colour of \a o at surface coordinates (u, v), metres. */
Eigen::Vector3d
pattern (const SyntheticObject& o, double u, double v, std::uint32_t seed)
{
  const double s = o.pattern_scale;
  const std::uint32_t sd = seed ^ (static_cast<std::uint32_t> (o.id) * 0x27D4EB2Fu);
  const Eigen::Vector3d& c1 = o.colour;
  const Eigen::Vector3d& c2 = o.colour2;
  switch (o.pattern) {
  case SyntheticPattern::Wood: {
    // Grain runs along u; rings are bent by low-frequency noise, and a fine
    // noise adds fibres. Kept low in contrast: the table should not dominate.
    const double bend = 1.6 * valueNoise (u * 3.0, v * 6.0, sd);
    const double ring = 0.5 + 0.5 * std::sin (2.0 * kPi * (v / s + bend));
    const double fibre = valueNoise (u * 40.0, v * 400.0, sd + 1u);
    const double w = std::clamp (0.75 * ring + 0.25 * fibre, 0.0, 1.0);
    return c1 + (c2 - c1) * w;
  }
  case SyntheticPattern::Plaid: {
    const bool bu = frac (u / s) < 0.3, bv = frac (v / s) < 0.3;
    if (bu && bv)
      return 0.55 * c2;
    return (bu || bv) ? c2 : c1;
  }
  case SyntheticPattern::Checks:
    return ((cell (u / s) + cell (v / s)) & 1) ? c2 : c1;
  case SyntheticPattern::Blobs: {
    const std::int64_t cu = cell (u / s), cv = cell (v / s);
    for (std::int64_t dv = -1; dv <= 1; ++dv)
      for (std::int64_t du = -1; du <= 1; ++du) {
        const std::int64_t x = cu + du, y = cv + dv;
        const double px = (x + hash01 (x, y, sd)) * s,
                     py = (y + hash01 (x, y, sd + 7u)) * s;
        const double r = (0.2 + 0.25 * hash01 (x, y, sd + 13u)) * s;
        if ((u - px) * (u - px) + (v - py) * (v - py) <= r * r)
          return (hash3 (x, y, sd + 21u) & 1u) ? c2 : 0.45 * c2;
      }
    return c1;
  }
  case SyntheticPattern::Text: {
    // Lines of pitch s, glyphs 0.6 s high on a 0.55 s pitch, random widths,
    // word gaps, and some glyphs with a notch (more corners, like letters).
    const std::int64_t line = cell (v / s);
    const double fv = frac (v / s);
    if (fv < 0.2 || fv > 0.8)
      return c1;
    const double pitch = 0.55 * s;
    const std::int64_t g = cell (u / pitch);
    const std::uint32_t h = hash3 (g, line, sd);
    if (h % 5u == 0u)
      return c1;
    const double width = 0.45 + 0.45 * ((h >> 8) & 255u) / 255.0;
    const double fu = frac (u / pitch);
    if (fu > width)
      return c1;
    if ((h >> 16) & 1u) {
      // Notch from the right edge at mid height, as in an "E" or "F".
      if (fv > 0.44 && fv < 0.56 && fu > 0.35 * width)
        return c1;
    }
    else if ((h >> 17) & 1u) {
      // Hole in the middle, as in an "O".
      if (fv > 0.38 && fv < 0.62 && fu > 0.3 * width && fu < 0.7 * width)
        return c1;
    }
    return c2;
  }
  case SyntheticPattern::Dots: {
    const double du = frac (u / s) - 0.5, dv = frac (v / s) - 0.5;
    return (du * du + dv * dv <= 0.32 * 0.32) ? c2 : c1;
  }
  case SyntheticPattern::Brick: {
    const double bw = 0.25, bh = 0.085, mortar = 0.012;
    const std::int64_t row = cell (v / bh);
    const double uu = u + ((row & 1) ? 0.5 * bw : 0.0);
    const std::int64_t col = cell (uu / bw);
    if (frac (v / bh) * bh < mortar || frac (uu / bw) * bw < mortar)
      return c2;
    const double tint = 0.9 + 0.2 * hash01 (col, row, sd) +
                        0.06 * (valueNoise (u * 60.0, v * 60.0, sd + 3u) - 0.5);
    return c1 * tint;
  }
  case SyntheticPattern::Tiles: {
    const double t = s, grout = 0.01;
    if (frac (u / t) * t < grout || frac (v / t) * t < grout)
      return c2;
    const double tint = 0.85 + 0.3 * hash01 (cell (u / t), cell (v / t), sd) +
                        0.08 * (valueNoise (u * 25.0, v * 25.0, sd + 5u) - 0.5);
    return c1 * tint;
  }
  }
  return c1;
}

// ------------------------------------------------------------ intersection

/** Local frame of an object: p_local = R(yaw)^T (p - centre). */
Eigen::Vector2d
yawCosSin (const SyntheticObject& o)
{
  return Eigen::Vector2d (std::cos (o.yaw), std::sin (o.yaw));
}

Eigen::Vector3d
toLocal (const SyntheticObject& o, const Eigen::Vector2d& cs, const Eigen::Vector3d& p)
{
  const double c = cs.x(), s = cs.y();
  const Eigen::Vector3d d = p - o.centre;
  return Eigen::Vector3d (c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
}

Eigen::Vector3d
dirToLocal (const Eigen::Vector2d& cs, const Eigen::Vector3d& d)
{
  const double c = cs.x(), s = cs.y();
  return Eigen::Vector3d (c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
}

Eigen::Vector3d
dirToWorld (const Eigen::Vector2d& cs, const Eigen::Vector3d& d)
{
  const double c = cs.x(), s = cs.y();
  return Eigen::Vector3d (c * d.x() - s * d.y(), s * d.x() + c * d.y(), d.z());
}

/** Nearest hit t > kEpsilon of a ray (local frame) with the solid; local normal out. */
bool
intersectLocal (const SyntheticObject& o,
                const Eigen::Vector3d& org,
                const Eigen::Vector3d& dir,
                double t_max,
                double& t_hit,
                Eigen::Vector3d& n)
{
  const Eigen::Vector3d h = 0.5 * o.size;
  switch (o.shape) {
  case SyntheticShape::Box: {
    double t0 = -std::numeric_limits<double>::infinity(),
           t1 = std::numeric_limits<double>::infinity();
    int axis = -1;
    for (int k = 0; k < 3; ++k) {
      if (std::abs (dir[k]) < 1e-15) {
        if (org[k] < -h[k] || org[k] > h[k])
          return false;
        continue;
      }
      double a = (-h[k] - org[k]) / dir[k], b = (h[k] - org[k]) / dir[k];
      if (a > b)
        std::swap (a, b);
      if (a > t0) {
        t0 = a;
        axis = k;
      }
      t1 = std::min (t1, b);
      if (t0 > t1)
        return false;
    }
    // Rays starting inside a solid see nothing of it: cameras are never inside.
    if (axis < 0 || t0 <= kEpsilon || t0 >= t_max)
      return false;
    t_hit = t0;
    n = Eigen::Vector3d::Zero();
    n[axis] = dir[axis] > 0.0 ? -1.0 : 1.0;
    return true;
  }
  case SyntheticShape::Cylinder: {
    const double r = h.x();
    bool found = false;
    double best = t_max;
    const double a = dir.x() * dir.x() + dir.y() * dir.y();
    if (a > 1e-18) {
      const double b = org.x() * dir.x() + org.y() * dir.y();
      const double c = org.x() * org.x() + org.y() * org.y() - r * r;
      const double disc = b * b - a * c;
      if (disc >= 0.0) {
        const double t = (-b - std::sqrt (disc)) / a;
        const double z = org.z() + t * dir.z();
        if (t > kEpsilon && t < best && std::abs (z) <= h.z()) {
          best = t;
          const Eigen::Vector3d p = org + t * dir;
          n = Eigen::Vector3d (p.x(), p.y(), 0.0) / r;
          found = true;
        }
      }
    }
    if (std::abs (dir.z()) > 1e-15) {
      const double zc = dir.z() > 0.0 ? -h.z() : h.z();
      const double t = (zc - org.z()) / dir.z();
      const Eigen::Vector3d p = org + t * dir;
      if (t > kEpsilon && t < best && p.x() * p.x() + p.y() * p.y() <= r * r) {
        best = t;
        n = Eigen::Vector3d (0.0, 0.0, zc > 0.0 ? 1.0 : -1.0);
        found = true;
      }
    }
    if (found)
      t_hit = best;
    return found;
  }
  case SyntheticShape::Sphere: {
    const double r = h.x();
    const double a = dir.squaredNorm();
    const double b = org.dot (dir);
    const double c = org.squaredNorm() - r * r;
    const double disc = b * b - a * c;
    if (disc < 0.0)
      return false;
    const double t = (-b - std::sqrt (disc)) / a;
    if (t <= kEpsilon || t >= t_max)
      return false;
    t_hit = t;
    n = (org + t * dir) / r;
    return true;
  }
  }
  return false;
}

/** Surface coordinates (metres) of a local surface point with local normal n. */
void
surfaceCoordinates (const SyntheticObject& o,
                    const Eigen::Vector3d& p,
                    const Eigen::Vector3d& n,
                    double& u,
                    double& v)
{
  switch (o.shape) {
  case SyntheticShape::Box: {
    // Offsetting each face keeps opposite faces from showing mirrored copies.
    if (std::abs (n.x()) > 0.5) {
      u = p.y() + (n.x() > 0 ? 0.0 : 0.37);
      v = -p.z();
    }
    else if (std::abs (n.y()) > 0.5) {
      u = p.x() + (n.y() > 0 ? 0.61 : 0.0);
      v = -p.z();
    }
    else {
      u = p.x() + (n.z() > 0 ? 0.0 : 0.23);
      v = p.y();
    }
    return;
  }
  case SyntheticShape::Cylinder: {
    if (std::abs (n.z()) > 0.5) {
      u = p.x() + 1.0;
      v = p.y();
    }
    else {
      u = 0.5 * o.size.x() * std::atan2 (p.y(), p.x());
      v = -p.z();
    }
    return;
  }
  case SyntheticShape::Sphere: {
    const double r = 0.5 * o.size.x();
    const Eigen::Vector3d q = p / r;
    u = r * std::atan2 (q.y(), q.x());
    v = r * std::asin (std::clamp (q.z(), -1.0, 1.0));
    return;
  }
  }
  u = v = 0.0;
}

Eigen::Vector3d
rgb (int r, int g, int b)
{
  return Eigen::Vector3d (r, g, b) / 255.0;
}

SyntheticObject
makeObject (int id,
            const std::string& name,
            SyntheticShape shape,
            const Eigen::Vector3d& centre,
            const Eigen::Vector3d& size,
            double yaw_deg,
            SyntheticPattern pat,
            const Eigen::Vector3d& c1,
            const Eigen::Vector3d& c2,
            const std::string& colour_name,
            double scale)
{
  SyntheticObject o;
  o.id = id;
  o.name = name;
  o.shape = shape;
  o.centre = centre;
  o.size = size;
  o.yaw = yaw_deg * kPi / 180.0;
  o.pattern = pat;
  o.colour = c1;
  o.colour2 = c2;
  o.colour_name = colour_name;
  o.pattern_scale = scale;
  return o;
}

const char*
shapeName (SyntheticShape s)
{
  switch (s) {
  case SyntheticShape::Box:
    return "box";
  case SyntheticShape::Cylinder:
    return "cylinder";
  case SyntheticShape::Sphere:
    return "sphere";
  }
  return "?";
}

const char*
patternName (SyntheticPattern p)
{
  switch (p) {
  case SyntheticPattern::Wood:
    return "wood";
  case SyntheticPattern::Plaid:
    return "plaid";
  case SyntheticPattern::Checks:
    return "checks";
  case SyntheticPattern::Blobs:
    return "blobs";
  case SyntheticPattern::Text:
    return "text";
  case SyntheticPattern::Dots:
    return "dots";
  case SyntheticPattern::Brick:
    return "brick";
  case SyntheticPattern::Tiles:
    return "tiles";
  }
  return "?";
}
} // namespace

PinholeIntrinsics
syntheticDefaultIntrinsics ()
{
  PinholeIntrinsics K;
  K.fx = 525.0;
  K.fy = 525.0;
  K.cx = 319.5;
  K.cy = 239.5;
  return K;
}

// ------------------------------------------------------------ scene

SyntheticScene::SyntheticScene (std::uint32_t seed) : seed_ (seed)
{
  using S = SyntheticShape;
  using P = SyntheticPattern;
  using V = Eigen::Vector3d;
  // Plan view (x right, y away from the cameras): a front row (can, ball), a
  // middle cube, the tin on the right, a back row (tall box, low box), so that
  // the objects lie at different depths and occlude each other only partly.
  objects_.push_back (makeObject (1,
                                  "table",
                                  S::Box,
                                  V (0.0, 0.0, -0.02),
                                  V (1.6, 1.0, 0.04),
                                  0.0,
                                  P::Wood,
                                  rgb (150, 112, 78),
                                  rgb (118, 84, 56),
                                  "brown_wood",
                                  0.045));
  objects_.push_back (makeObject (2,
                                  "red_box",
                                  S::Box,
                                  V (-0.30, 0.20, 0.12),
                                  V (0.14, 0.09, 0.24),
                                  20.0,
                                  P::Text,
                                  rgb (190, 32, 30),
                                  rgb (245, 236, 215),
                                  "red/white",
                                  0.03));
  objects_.push_back (makeObject (3,
                                  "blue_can",
                                  S::Cylinder,
                                  V (-0.15, -0.15, 0.065),
                                  V (0.09, 0.09, 0.13),
                                  0.0,
                                  P::Checks,
                                  rgb (30, 70, 190),
                                  rgb (235, 235, 240),
                                  "blue/white",
                                  0.02));
  objects_.push_back (makeObject (4,
                                  "green_box",
                                  S::Box,
                                  V (0.12, 0.24, 0.045),
                                  V (0.20, 0.16, 0.09),
                                  -15.0,
                                  P::Blobs,
                                  rgb (40, 150, 60),
                                  rgb (240, 220, 40),
                                  "green/yellow",
                                  0.035));
  objects_.push_back (makeObject (5,
                                  "yellow_tin",
                                  S::Cylinder,
                                  V (0.32, 0.0, 0.08),
                                  V (0.12, 0.12, 0.16),
                                  0.0,
                                  P::Text,
                                  rgb (240, 200, 40),
                                  rgb (25, 25, 30),
                                  "yellow/black",
                                  0.025));
  objects_.push_back (makeObject (6,
                                  "purple_ball",
                                  S::Sphere,
                                  V (0.10, -0.14, 0.07),
                                  V (0.14, 0.14, 0.14),
                                  0.0,
                                  P::Dots,
                                  rgb (130, 40, 160),
                                  rgb (250, 250, 250),
                                  "purple/white",
                                  0.025));
  objects_.push_back (makeObject (7,
                                  "orange_cube",
                                  S::Box,
                                  V (-0.03, 0.06, 0.055),
                                  V (0.11, 0.11, 0.11),
                                  35.0,
                                  P::Plaid,
                                  rgb (240, 130, 30),
                                  rgb (60, 40, 30),
                                  "orange/brown",
                                  0.025));
  objects_.push_back (makeObject (8,
                                  "wall",
                                  S::Box,
                                  V (0.0, 1.225, 0.5),
                                  V (6.0, 0.05, 2.6),
                                  0.0,
                                  P::Brick,
                                  rgb (184, 160, 142),
                                  rgb (214, 208, 196),
                                  "beige_brick",
                                  0.0));
  objects_.push_back (makeObject (9,
                                  "floor",
                                  S::Box,
                                  V (0.0, -0.9, -0.775),
                                  V (6.0, 4.2, 0.05),
                                  0.0,
                                  P::Tiles,
                                  rgb (96, 98, 104),
                                  rgb (60, 60, 62),
                                  "grey_tiles",
                                  0.4));
  for (const auto& o : objects_)
    yaw_cos_sin_.push_back (yawCosSin (o));
}

SyntheticScene::SyntheticScene (std::vector<SyntheticObject> objects,
                                std::uint32_t seed)
: objects_ (std::move (objects)), seed_ (seed)
{
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    if (objects_[k].id != static_cast<int> (k) + 1)
      PCL_ERROR ("[pcl::live_cluster::SyntheticScene] Object %zu has id %d, not %zu!\n",
                 k,
                 objects_[k].id,
                 k + 1);
    yaw_cos_sin_.push_back (yawCosSin (objects_[k]));
  }
}

const SyntheticObject*
SyntheticScene::object (int id) const
{
  if (id < 1 || static_cast<std::size_t> (id) > objects_.size())
    return nullptr;
  return &objects_[static_cast<std::size_t> (id - 1)];
}

std::vector<int>
SyntheticScene::tabletopObjectIds() const
{
  return {2, 3, 4, 5, 6, 7};
}

int
SyntheticScene::castRay (const Eigen::Vector3d& origin,
                         const Eigen::Vector3d& direction,
                         double& t,
                         Eigen::Vector3d* normal) const
{
  int id = 0;
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_n = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    const SyntheticObject& o = objects_[k];
    const Eigen::Vector2d& cs = yaw_cos_sin_[k];
    double th;
    Eigen::Vector3d n;
    if (intersectLocal (
            o, toLocal (o, cs, origin), dirToLocal (cs, direction), best, th, n)) {
      best = th;
      best_n = dirToWorld (cs, n);
      id = o.id;
    }
  }
  if (id != 0) {
    t = best;
    if (normal)
      *normal = best_n;
  }
  return id;
}

double
SyntheticScene::signedDistance (const SyntheticObject& o, const Eigen::Vector3d& point)
{
  const Eigen::Vector3d p = toLocal (o, yawCosSin (o), point);
  const Eigen::Vector3d h = 0.5 * o.size;
  switch (o.shape) {
  case SyntheticShape::Box: {
    const Eigen::Vector3d q = p.cwiseAbs() - h;
    return q.cwiseMax (0.0).norm() + std::min (q.maxCoeff(), 0.0);
  }
  case SyntheticShape::Cylinder: {
    const Eigen::Vector2d d (std::hypot (p.x(), p.y()) - h.x(),
                             std::abs (p.z()) - h.z());
    return d.cwiseMax (0.0).norm() + std::min (d.maxCoeff(), 0.0);
  }
  case SyntheticShape::Sphere:
    return p.norm() - h.x();
  }
  return std::numeric_limits<double>::infinity();
}

int
SyntheticScene::objectAt (const Eigen::Vector3d& point, double tolerance) const
{
  int id = 0;
  double best = tolerance;
  for (const auto& o : objects_) {
    const double d = std::abs (signedDistance (o, point));
    if (d <= best) {
      best = d;
      id = o.id;
    }
  }
  return id;
}

Eigen::Vector3d
SyntheticScene::albedo (const SyntheticObject& o, const Eigen::Vector3d& point) const
{
  const Eigen::Vector3d p = toLocal (o, yawCosSin (o), point);
  // The local normal decides the face; recover it from the nearest face.
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d h = 0.5 * o.size;
  if (o.shape == SyntheticShape::Box) {
    int axis = 0;
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      const double d = std::abs (std::abs (p[k]) - h[k]);
      if (d < best) {
        best = d;
        axis = k;
      }
    }
    n = Eigen::Vector3d::Zero();
    n[axis] = p[axis] >= 0.0 ? 1.0 : -1.0;
  }
  else if (o.shape == SyntheticShape::Cylinder) {
    const double side = std::abs (std::hypot (p.x(), p.y()) - h.x());
    const double cap = std::abs (std::abs (p.z()) - h.z());
    n = cap < side ? Eigen::Vector3d (0.0, 0.0, p.z() >= 0.0 ? 1.0 : -1.0)
                   : Eigen::Vector3d (p.x(), p.y(), 0.0);
  }
  double u, v;
  surfaceCoordinates (o, p, n, u, v);
  return pattern (o, u, v, seed_);
}

bool
SyntheticScene::render (const Eigen::Isometry3d& camera_to_world,
                        const PinholeIntrinsics& K,
                        SyntheticFrame& frame,
                        const SyntheticRenderOptions& options) const
{
  if (!K.valid())
    return fail (nullptr,
                 "SyntheticScene::render",
                 "invalid intrinsics (focal lengths must be positive)");
  if (options.width < 1 || options.height < 1)
    return fail (nullptr, "SyntheticScene::render", "image size must be positive");
  if (!camera_to_world.matrix().allFinite())
    return fail (
        nullptr, "SyntheticScene::render", "camera pose has non-finite values");
  const int W = options.width, H = options.height;
  frame.bgr.create (H, W, CV_8UC3);
  frame.depth.create (H, W, CV_32F);
  frame.labels.create (H, W, CV_32S);
  frame.camera_to_world = camera_to_world;
  frame.K = K;
  const Eigen::Matrix3d R = camera_to_world.linear();
  const Eigen::Vector3d origin = camera_to_world.translation();
  Eigen::Vector3d light = options.light_direction;
  if (light.norm() > 0.0)
    light.normalize();
  const double ambient = std::clamp (options.ambient, 0.0, 1.0);

  cv::parallel_for_ (cv::Range (0, H), [&] (const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      cv::Vec3b* colour = frame.bgr.ptr<cv::Vec3b> (v);
      float* depth = frame.depth.ptr<float> (v);
      std::int32_t* label = frame.labels.ptr<std::int32_t> (v);
      const double y = (v - K.cy) / K.fy;
      for (int u = 0; u < W; ++u) {
        // Unnormalised direction with camera-frame z = 1: the hit's t is its depth.
        const Eigen::Vector3d d = R * Eigen::Vector3d ((u - K.cx) / K.fx, y, 1.0);
        double t = 0.0;
        Eigen::Vector3d n;
        const int id = castRay (origin, d, t, &n);
        if (id == 0) {
          colour[u] = cv::Vec3b (0, 0, 0);
          depth[u] = 0.0f;
          label[u] = 0;
          continue;
        }
        const Eigen::Vector3d p = origin + t * d;
        const SyntheticObject& o = objects_[static_cast<std::size_t> (id - 1)];
        const Eigen::Vector2d& cs = yaw_cos_sin_[static_cast<std::size_t> (id - 1)];
        const Eigen::Vector3d n_local = dirToLocal (cs, n);
        double su, sv;
        surfaceCoordinates (o, toLocal (o, cs, p), n_local, su, sv);
        const Eigen::Vector3d a = pattern (o, su, sv, seed_);
        double lit = std::max (0.0, n.dot (light));
        if (lit > 0.0 && options.shadows) {
          double ts;
          if (castRay (p + 1e-6 * n, light, ts) != 0)
            lit = 0.0;
        }
        const Eigen::Vector3d c = a * (ambient + (1.0 - ambient) * lit);
        auto to8 = [] (double x) {
          return static_cast<std::uint8_t> (
              std::lround (std::clamp (x, 0.0, 1.0) * 255.0));
        };
        colour[u] = cv::Vec3b (to8 (c.z()), to8 (c.y()), to8 (c.x()));
        depth[u] = static_cast<float> (t);
        label[u] = id;
      }
    }
  });
  return true;
}

bool
SyntheticScene::writeDescription (const std::string& path, std::string* error) const
{
  std::ofstream out (path);
  if (!out)
    return fail (
        error, "SyntheticScene::writeDescription", path + ": cannot open for writing");
  out << "# pcl_live_cluster synthetic tabletop scene (texture seed " << seed_ << ")\n"
      << "# world frame: metres, Z up, table top at z = 0, cameras at negative y "
         "looking towards +y\n"
      << "# label 0 = no surface; sizes are full extents (cylinder: 2r 2r height; "
         "sphere: 2r 2r 2r)\n"
      << "# id shape name cx cy cz sx sy sz yaw_deg pattern colour\n";
  out << std::fixed << std::setprecision (4);
  for (const auto& o : objects_)
    out << o.id << " " << shapeName (o.shape) << " " << o.name << " " << o.centre.x()
        << " " << o.centre.y() << " " << o.centre.z() << " " << o.size.x() << " "
        << o.size.y() << " " << o.size.z() << " " << std::setprecision (2)
        << o.yaw * 180.0 / kPi << std::setprecision (4) << " "
        << patternName (o.pattern) << " " << o.colour_name << "\n";
  if (!out)
    return fail (error, "SyntheticScene::writeDescription", path + ": write failed");
  return true;
}

// ------------------------------------------------------------ camera paths

std::vector<CameraPath>
allCameraPaths ()
{
  return {CameraPath::Sweep,
          CameraPath::Orbit,
          CameraPath::Dolly,
          CameraPath::TopDown,
          CameraPath::Approach};
}

std::string
cameraPathName (CameraPath path)
{
  switch (path) {
  case CameraPath::Sweep:
    return "sweep";
  case CameraPath::Orbit:
    return "orbit";
  case CameraPath::Dolly:
    return "dolly";
  case CameraPath::TopDown:
    return "topdown";
  case CameraPath::Approach:
    return "approach";
  }
  return "?";
}

bool
parseCameraPath (const std::string& name, CameraPath& path)
{
  for (CameraPath p : allCameraPaths())
    if (cameraPathName (p) == name) {
      path = p;
      return true;
    }
  return false;
}

Eigen::Isometry3d
lookAt (const Eigen::Vector3d& eye,
        const Eigen::Vector3d& target,
        const Eigen::Vector3d& up)
{
  const Eigen::Vector3d forward = (target - eye).normalized();
  // Camera X right = forward x up, Y down = forward x right.
  const Eigen::Vector3d right = forward.cross (up).normalized();
  const Eigen::Vector3d down = forward.cross (right);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col (0) = right;
  T.linear().col (1) = down;
  T.linear().col (2) = forward;
  T.translation() = eye;
  return T;
}

std::vector<Eigen::Isometry3d>
makeCameraPath (CameraPath path, std::size_t frames)
{
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve (frames);
  const Eigen::Vector3d T = SyntheticScene::lookAtTarget();
  for (std::size_t i = 0; i < frames; ++i) {
    const double s =
        frames > 1 ? static_cast<double> (i) / static_cast<double> (frames - 1) : 0.0;
    Eigen::Vector3d eye, target = T;
    switch (path) {
    case CameraPath::Sweep:
      eye = Eigen::Vector3d (-0.55 + 1.1 * s, -0.85, 0.55);
      // The gaze follows the camera a little: a sweep, not a pan about one point.
      target.x() += 0.3 * eye.x();
      break;
    case CameraPath::Orbit: {
      const double a = (-55.0 + 110.0 * s) * kPi / 180.0;
      eye =
          Eigen::Vector3d (T.x() + 1.0 * std::sin (a), T.y() - 1.0 * std::cos (a), 0.6);
      break;
    }
    case CameraPath::Dolly: {
      const double d = 1.25 - 0.5 * std::sin (kPi * s);
      const double el = 30.0 * kPi / 180.0;
      eye = T + Eigen::Vector3d (0.15 * std::sin (2.0 * kPi * s),
                                 -d * std::cos (el),
                                 d * std::sin (el));
      target.x() += 0.5 * 0.15 * std::sin (2.0 * kPi * s);
      break;
    }
    case CameraPath::TopDown:
      eye = Eigen::Vector3d (-0.3 + 0.6 * s, -0.42, 1.0);
      target = Eigen::Vector3d (0.5 * eye.x(), T.y(), 0.0);
      break;
    case CameraPath::Approach: {
      const double d = 1.5 - 0.85 * s;
      const double el = 28.0 * kPi / 180.0;
      eye = T + Eigen::Vector3d (0.0, -d * std::cos (el), d * std::sin (el));
      break;
    }
    }
    poses.push_back (lookAt (eye, target));
  }
  return poses;
}

// ------------------------------------------------------------ conversion and output

void
syntheticFrameToCloud (const SyntheticFrame& frame,
                       pcl::PointCloud<pcl::PointXYZRGBL>& cloud)
{
  // Every positive depth is valid: the renderer has no range limit.
  depthImageToOrganizedCloud (frame.bgr,
                              frame.depth,
                              frame.K,
                              frame.camera_to_world,
                              std::numeric_limits<float>::min(),
                              std::numeric_limits<float>::infinity(),
                              cloud);
  for (int v = 0; v < frame.labels.rows; ++v)
    for (int u = 0; u < frame.labels.cols; ++u)
      cloud (static_cast<std::size_t> (u), static_cast<std::size_t> (v)).label =
          static_cast<std::uint32_t> (frame.labels.at<std::int32_t> (v, u));
}

bool
writeSyntheticIntrinsics (const std::string& path,
                          const PinholeIntrinsics& K,
                          std::string* error)
{
  std::ofstream out (path);
  if (!out)
    return fail (error, "writeSyntheticIntrinsics", path + ": cannot open for writing");
  out << std::setprecision (10) << K.fx << " 0 " << K.cx << "\n0 " << K.fy << " "
      << K.cy << "\n0 0 1\n";
  if (!out)
    return fail (error, "writeSyntheticIntrinsics", path + ": write failed");
  return true;
}

bool
writeSevenScenesFrame (const std::string& dir,
                       std::size_t index,
                       const SyntheticFrame& frame,
                       std::string* error)
{
  const char* method = "writeSevenScenesFrame";
  if (frame.bgr.empty() || frame.depth.type() != CV_32F ||
      frame.labels.type() != CV_32S || frame.depth.size() != frame.bgr.size() ||
      frame.labels.size() != frame.bgr.size())
    return fail (
        error, method, "frame is empty or its images have wrong types or sizes");
  char stem[32];
  std::snprintf (stem, sizeof (stem), "frame-%06zu", index);
  const std::string base = (fs::path (dir) / stem).string();

  cv::Mat depth_mm (frame.depth.size(), CV_16U), labels16 (frame.labels.size(), CV_16U);
  for (int v = 0; v < frame.depth.rows; ++v)
    for (int u = 0; u < frame.depth.cols; ++u) {
      const double z = frame.depth.at<float> (v, u);
      // 65535 is the 7-Scenes "invalid" value, so valid depths stop one below.
      depth_mm.at<std::uint16_t> (v, u) =
          z > 0.0 ? static_cast<std::uint16_t> (
                        std::clamp<long> (std::lround (z * 1000.0), 0L, 65534L))
                  : 0;
      labels16.at<std::uint16_t> (v, u) = static_cast<std::uint16_t> (
          std::clamp (frame.labels.at<std::int32_t> (v, u), 0, 65535));
    }
  const std::pair<std::string, const cv::Mat*> images[] = {
      {base + ".color.png", &frame.bgr},
      {base + ".depth.png", &depth_mm},
      {base + ".label.png", &labels16}};
  for (const auto& im : images) {
    bool ok = false;
    try {
      ok = cv::imwrite (im.first, *im.second);
    }
    catch (const cv::Exception& e) {
      return fail (error, method, im.first + ": cannot write (" + e.what() + ")");
    }
    if (!ok)
      return fail (error, method, im.first + ": cannot write");
  }
  std::ofstream pose (base + ".pose.txt");
  if (!pose)
    return fail (error, method, base + ".pose.txt: cannot open for writing");
  // 17 significant digits make the doubles round-trip exactly.
  pose << std::setprecision (17);
  const Eigen::Matrix4d m = frame.camera_to_world.matrix();
  for (int r = 0; r < 4; ++r)
    pose << m (r, 0) << " " << m (r, 1) << " " << m (r, 2) << " " << m (r, 3) << "\n";
  if (!pose)
    return fail (error, method, base + ".pose.txt: write failed");
  return true;
}

bool
writeSyntheticSequence (const SyntheticScene& scene,
                        const std::vector<Eigen::Isometry3d>& poses,
                        const PinholeIntrinsics& K,
                        const std::string& dir,
                        std::string* error,
                        const SyntheticRenderOptions& options)
{
  const char* method = "writeSyntheticSequence";
  std::error_code ec;
  fs::create_directories (dir, ec);
  if (ec || !fs::is_directory (dir))
    return fail (error,
                 method,
                 dir + ": cannot create the folder" +
                     (ec ? " (" + ec.message() + ")" : ""));
  if (!writeSyntheticIntrinsics (
          (fs::path (dir) / "camera-intrinsics.txt").string(), K, error) ||
      !scene.writeDescription ((fs::path (dir) / "scene.txt").string(), error))
    return false;
  SyntheticFrame frame;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!scene.render (poses[i], K, frame, options))
      return fail (error, method, "rendering frame " + std::to_string (i) + " failed");
    if (!writeSevenScenesFrame (dir, i, frame, error))
      return false;
  }
  return true;
}
} // namespace live_cluster
} // namespace pcl

// ------------------------------------------------------------ hard tabletops

namespace pcl {
namespace live_cluster {
namespace {
/** splitmix64: the same numbers on every platform (std::*_distribution are not). */
class PortableRandom {
public:
  explicit PortableRandom (std::uint64_t seed)
  : state_ (seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull)
  {}
  std::uint64_t
  next ()
  {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /** Uniform in [a, b). */
  double
  uniform (double a, double b)
  {
    return a + (b - a) * static_cast<double> (next() >> 11) * 0x1.0p-53;
  }
  /** Uniform integer in [a, b]. */
  int
  integer (int a, int b)
  {
    return a + static_cast<int> (next() % static_cast<std::uint64_t> (b - a + 1));
  }

private:
  std::uint64_t state_;
};

/** Footprint of an object on the table, for placement without overlap: a disc. */
struct Footprint {
  double x, y, r;
};

class HardTabletopBuilder {
public:
  explicit HardTabletopBuilder (std::uint32_t seed) : rng_ (seed)
  {
    SyntheticObject table = makeObject (1,
                                        "table",
                                        SyntheticShape::Box,
                                        Eigen::Vector3d (0.0, 0.2, -0.02),
                                        Eigen::Vector3d (2.0, 2.0, 0.04),
                                        0.0,
                                        SyntheticPattern::Wood,
                                        rgb (150, 112, 78),
                                        rgb (118, 84, 56),
                                        "brown_wood",
                                        0.045);
    // A random table colour: sometimes close to an object's.
    const double shade = rng_.uniform (0.6, 1.2);
    table.colour = (table.colour * shade).cwiseMin (1.0);
    table.colour2 = (table.colour2 * shade).cwiseMin (1.0);
    objects_.push_back (table);
  }

  /** A textured object of random pattern and colours. */
  SyntheticObject
  make (SyntheticShape shape,
        const Eigen::Vector3d& centre,
        const Eigen::Vector3d& size,
        double yaw_deg)
  {
    static const SyntheticPattern patterns[] = {SyntheticPattern::Plaid,
                                                SyntheticPattern::Checks,
                                                SyntheticPattern::Blobs,
                                                SyntheticPattern::Text,
                                                SyntheticPattern::Dots};
    const Eigen::Vector3d c1 (
        rng_.uniform (0.1, 0.95), rng_.uniform (0.1, 0.95), rng_.uniform (0.1, 0.95));
    const Eigen::Vector3d c2 (
        rng_.uniform (0.05, 1.0), rng_.uniform (0.05, 1.0), rng_.uniform (0.05, 1.0));
    const int id = static_cast<int> (objects_.size()) + 1;
    return makeObject (id,
                       "object" + std::to_string (id),
                       shape,
                       centre,
                       size,
                       yaw_deg,
                       patterns[rng_.integer (0, 4)],
                       c1,
                       c2,
                       "random",
                       rng_.uniform (0.015, 0.04));
  }

  void
  add (const SyntheticObject& o)
  {
    objects_.push_back (o);
  }

  /** A free spot on the table for a disc of radius \a r, or false. */
  bool
  place (double r, double& x, double& y, double gap = 0.01)
  {
    for (int attempt = 0; attempt < 200; ++attempt) {
      x = rng_.uniform (-0.35 + r, 0.35 - r);
      y = rng_.uniform (-0.05 + r, 0.45 - r);
      bool free = true;
      for (const auto& f : used_)
        free = free && std::hypot (f.x - x, f.y - y) >= f.r + r + gap;
      if (free) {
        used_.push_back ({x, y, r});
        return true;
      }
    }
    return false;
  }
  void
  reserve (double x, double y, double r)
  {
    used_.push_back ({x, y, r});
  }

  /** A random free object (box, cylinder or ball) standing on the table. */
  bool
  addFreeObject (double scale = 1.0)
  {
    const int shape = rng_.integer (0, 5);
    double x, y;
    if (shape <= 2) {
      const Eigen::Vector3d size (scale * rng_.uniform (0.05, 0.16),
                                  scale * rng_.uniform (0.05, 0.16),
                                  scale * rng_.uniform (0.04, 0.2));
      if (!place (0.5 * std::hypot (size.x(), size.y()), x, y))
        return false;
      add (make (SyntheticShape::Box,
                 Eigen::Vector3d (x, y, 0.5 * size.z()),
                 size,
                 rng_.uniform (-45.0, 45.0)));
    }
    else if (shape <= 4) {
      const double d = scale * rng_.uniform (0.05, 0.1),
                   hgt = scale * rng_.uniform (0.06, 0.2);
      if (!place (0.5 * d, x, y))
        return false;
      add (make (SyntheticShape::Cylinder,
                 Eigen::Vector3d (x, y, 0.5 * hgt),
                 Eigen::Vector3d (d, d, hgt),
                 0.0));
    }
    else {
      const double d = scale * rng_.uniform (0.05, 0.1);
      if (!place (0.5 * d, x, y))
        return false;
      add (make (SyntheticShape::Sphere,
                 Eigen::Vector3d (x, y, 0.5 * d),
                 Eigen::Vector3d (d, d, d),
                 0.0));
    }
    return true;
  }

  PortableRandom&
  rng ()
  {
    return rng_;
  }
  std::size_t
  objectCount () const
  {
    return objects_.size() - 1;
  }
  std::vector<SyntheticObject>
  take ()
  {
    return std::move (objects_);
  }

private:
  PortableRandom rng_;
  std::vector<SyntheticObject> objects_;
  std::vector<Footprint> used_;
};
} // namespace

std::vector<HardTabletopKind>
allHardTabletopKinds ()
{
  return {HardTabletopKind::Stacked,
          HardTabletopKind::Touching,
          HardTabletopKind::Occluded,
          HardTabletopKind::Cluttered};
}

std::string
hardTabletopKindName (HardTabletopKind kind)
{
  switch (kind) {
  case HardTabletopKind::Stacked:
    return "stacked";
  case HardTabletopKind::Touching:
    return "touching";
  case HardTabletopKind::Occluded:
    return "occluded";
  case HardTabletopKind::Cluttered:
    return "cluttered";
  }
  return "?";
}

SyntheticScene
makeHardTabletop (HardTabletopKind kind,
                  std::uint32_t seed,
                  Eigen::Isometry3d& camera_to_world)
{
  HardTabletopBuilder b (seed * 4u + static_cast<std::uint32_t> (kind));
  auto& rng = b.rng();
  using V = Eigen::Vector3d;
  // The camera: 0.7-1.0 m from the table centre, 35-55 degrees above it.
  const double distance = rng.uniform (0.7, 1.0),
               elevation = rng.uniform (35.0, 55.0) * kPi / 180.0;
  const double azimuth = rng.uniform (-20.0, 20.0) * kPi / 180.0;
  const V target (0.0, 0.2, 0.05);
  const V eye = target + distance * V (std::sin (azimuth) * std::cos (elevation),
                                       -std::cos (azimuth) * std::cos (elevation),
                                       std::sin (elevation));
  camera_to_world = lookAt (eye, target);
  switch (kind) {
  case HardTabletopKind::Stacked: {
    const int stacks = rng.integer (2, 4);
    for (int s = 0; s < stacks; ++s) {
      V size (rng.uniform (0.1, 0.2), rng.uniform (0.1, 0.2), rng.uniform (0.04, 0.12));
      double x, y;
      if (!b.place (0.5 * std::hypot (size.x(), size.y()), x, y))
        continue;
      double yaw = rng.uniform (-40.0, 40.0), z = 0.0;
      const int height = rng.integer (2, 3);
      for (int k = 0; k < height; ++k) {
        b.add (b.make (SyntheticShape::Box, V (x, y, z + 0.5 * size.z()), size, yaw));
        z += size.z();
        // The next box: smaller, shifted and turned a little, within the one below.
        const V next (size.x() * rng.uniform (0.5, 0.95),
                      size.y() * rng.uniform (0.5, 0.95),
                      rng.uniform (0.03, 0.1));
        x += 0.5 * (size.x() - next.x()) * rng.uniform (-0.8, 0.8);
        y += 0.5 * (size.y() - next.y()) * rng.uniform (-0.8, 0.8);
        yaw += rng.uniform (-10.0, 10.0);
        size = next;
      }
    }
    while (b.objectCount() < 5 || (b.objectCount() < 12 && rng.integer (0, 2) > 0))
      if (!b.addFreeObject())
        break;
    break;
  }
  case HardTabletopKind::Touching: {
    const int rows = rng.integer (2, 3);
    for (int r = 0; r < rows && b.objectCount() < 10; ++r) {
      // A row along x at depth y, objects side by side without a gap.
      const double y = 0.0 + 0.17 * r + rng.uniform (0.0, 0.03);
      double x = -0.3 + rng.uniform (0.0, 0.05);
      const int n = rng.integer (2, 4);
      for (int k = 0; k < n && b.objectCount() < 10; ++k) {
        if (rng.integer (0, 3) > 0) {
          const V size (rng.uniform (0.06, 0.14),
                        rng.uniform (0.08, 0.12),
                        rng.uniform (0.05, 0.2));
          b.add (b.make (SyntheticShape::Box,
                         V (x + 0.5 * size.x(), y, 0.5 * size.z()),
                         size,
                         0.0));
          x += size.x();
        }
        else {
          const double d = rng.uniform (0.06, 0.1), hgt = rng.uniform (0.06, 0.2);
          b.add (b.make (SyntheticShape::Cylinder,
                         V (x + 0.5 * d, y, 0.5 * hgt),
                         V (d, d, hgt),
                         0.0));
          x += d;
        }
      }
    }
    break;
  }
  case HardTabletopKind::Occluded: {
    // Objects in a back row, thin poles in front of them, between them and the camera.
    const int n = rng.integer (4, 7);
    std::vector<V> centres;
    for (int k = 0; k < n; ++k) {
      const V size (
          rng.uniform (0.07, 0.15), rng.uniform (0.06, 0.12), rng.uniform (0.06, 0.2));
      const double x = -0.3 + 0.6 * (k + 0.5) / n + rng.uniform (-0.02, 0.02),
                   y = 0.3 + rng.uniform (-0.05, 0.05);
      if (rng.integer (0, 2) > 0)
        b.add (b.make (SyntheticShape::Box,
                       V (x, y, 0.5 * size.z()),
                       V (std::min (size.x(), 0.55 / n), size.y(), size.z()),
                       rng.uniform (-20.0, 20.0)));
      else {
        const double d = std::min (size.x(), 0.55 / n);
        b.add (b.make (SyntheticShape::Cylinder,
                       V (x, y, 0.5 * size.z()),
                       V (d, d, size.z()),
                       0.0));
      }
      centres.push_back (V (x, y, 0.5 * size.z()));
    }
    const int poles = rng.integer (1, 2);
    for (int k = 0; k < poles; ++k) {
      // On the line of sight to an object's centre, 0.2-0.35 m in front of it.
      // Taller than the line of sight to the object's top there, so that it
      // splits the object from top to bottom in the image.
      const V c = centres[static_cast<std::size_t> (rng.integer (0, n - 1))];
      const double t = rng.uniform (0.2, 0.35) / (c - eye).head<2>().norm();
      const V at = c + t * (eye - c), top (c.x(), c.y(), 2.0 * c.z());
      const double w = rng.uniform (0.02, 0.04),
                   hgt = top.z() + t * (eye.z() - top.z()) + rng.uniform (0.03, 0.1);
      b.add (
          b.make (rng.integer (0, 1) ? SyntheticShape::Box : SyntheticShape::Cylinder,
                  V (at.x(), at.y(), 0.5 * hgt),
                  V (w, w, hgt),
                  rng.uniform (-45.0, 45.0)));
    }
    break;
  }
  case HardTabletopKind::Cluttered: {
    const int n = rng.integer (12, 20);
    for (int k = 0; k < n; ++k)
      b.addFreeObject (0.7);
    break;
  }
  }
  return SyntheticScene (b.take(), seed);
}

bool
renderHardTabletop (HardTabletopKind kind,
                    std::uint32_t seed,
                    pcl::PointCloud<pcl::PointXYZRGBL>& cloud,
                    const DepthDegradation& degradation,
                    std::string* error)
{
  Eigen::Isometry3d pose;
  const SyntheticScene scene = makeHardTabletop (kind, seed, pose);
  SyntheticFrame frame;
  if (!scene.render (pose, syntheticDefaultIntrinsics(), frame))
    return fail (error, "renderHardTabletop", "rendering failed");
  if (!degradation.empty())
    degradeDepth (frame.depth, degradation, seed);
  // mOSD's frame: the camera at the origin, the cloud in its frame.
  depthImageToOrganizedCloud (frame.bgr,
                              frame.depth,
                              frame.K,
                              Eigen::Isometry3d::Identity(),
                              std::numeric_limits<float>::min(),
                              std::numeric_limits<float>::infinity(),
                              cloud);
  for (int v = 0; v < frame.labels.rows; ++v)
    for (int u = 0; u < frame.labels.cols; ++u) {
      auto& p = cloud (static_cast<std::size_t> (u), static_cast<std::size_t> (v));
      const int id = frame.labels.at<std::int32_t> (v, u);
      p.label = !pcl::isXYZFinite (p) || id <= 0 ? 0u
                : id == 1                        ? 1u
                                                 : static_cast<std::uint32_t> (10 * id);
    }
  return true;
}
} // namespace live_cluster
} // namespace pcl
