/*
 * pcl_live_cluster - palette for persistent cluster ids.
 */
#include <pcl_live_cluster/visualization/cluster_palette.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace pcl {
namespace live_cluster {
namespace {
// Trubetskoy's "20 distinct colours" without navy, maroon, black and white
// (lost on a dark or a white background), plus azure, hot pink, jade, rust
// and periwinkle; every pair is more than 40 apart in RGB. The most distinct
// colours come first, since the low ids are the long-lived, large clusters.
constexpr std::array<PaletteColour, 21> kTable = {{
    {230, 25, 75},   // red
    {60, 180, 75},   // green
    {255, 225, 25},  // yellow
    {67, 99, 216},   // blue
    {245, 130, 49},  // orange
    {145, 30, 180},  // purple
    {66, 212, 244},  // cyan
    {240, 50, 230},  // magenta
    {191, 239, 69},  // lime
    {250, 190, 212}, // pink
    {70, 153, 144},  // teal
    {220, 190, 255}, // lavender
    {154, 99, 36},   // brown
    {255, 250, 200}, // beige
    {170, 255, 195}, // mint
    {128, 128, 0},   // olive
    {0, 130, 200},   // azure
    {255, 105, 180}, // hot pink
    {0, 190, 160},   // jade
    {200, 80, 40},   // rust
    {140, 160, 255}, // periwinkle
}};

/** 32-bit integer hash (Wang / Jenkins mix): spreads consecutive ids. */
std::uint32_t
mix (std::uint32_t x)
{
  x = (x ^ 61u) ^ (x >> 16);
  x *= 9u;
  x ^= x >> 4;
  x *= 0x27d4eb2du;
  x ^= x >> 15;
  return x;
}

PaletteColour
hsv (double h, double s, double v)
{
  // h in [0, 1); standard sector conversion.
  const double hh = (h - std::floor (h)) * 6.0;
  const int sector = static_cast<int> (hh) % 6;
  const double f = hh - std::floor (hh);
  const double p = v * (1.0 - s), q = v * (1.0 - s * f), t = v * (1.0 - s * (1.0 - f));
  double r = v, g = t, b = p;
  switch (sector) {
  case 0:
    r = v;
    g = t;
    b = p;
    break;
  case 1:
    r = q;
    g = v;
    b = p;
    break;
  case 2:
    r = p;
    g = v;
    b = t;
    break;
  case 3:
    r = p;
    g = q;
    b = v;
    break;
  case 4:
    r = t;
    g = p;
    b = v;
    break;
  default:
    r = v;
    g = p;
    b = q;
    break;
  }
  const auto byte = [] (double c) {
    return static_cast<std::uint8_t> (
        std::lround (std::min (1.0, std::max (0.0, c)) * 255.0));
  };
  return {byte (r), byte (g), byte (b)};
}
} // namespace

std::size_t
clusterPaletteTableSize ()
{
  return kTable.size();
}

PaletteColour
clusterColour (std::uint32_t id)
{
  if (id == kUnlabelled)
    return unlabelledColour();
  if (id < kTable.size())
    return kTable[id];
  const std::uint32_t h = mix (id);
  constexpr double golden = 0.6180339887498949;
  // Golden-ratio steps over the id keep neighbouring ids apart in hue; the
  // hash offset and the hashed saturation / value separate ids whose hues
  // nearly coincide.
  const double hue =
      static_cast<double> (id) * golden + static_cast<double> (h & 0xFFu) / 2048.0;
  const double sat = 0.55 + 0.40 * static_cast<double> ((h >> 8) & 0xFFu) / 255.0;
  const double val = 0.75 + 0.25 * static_cast<double> ((h >> 16) & 0xFFu) / 255.0;
  return hsv (hue, sat, val);
}

PaletteColour
unlabelledColour ()
{
  return {128, 128, 128};
}

} // namespace live_cluster
} // namespace pcl
