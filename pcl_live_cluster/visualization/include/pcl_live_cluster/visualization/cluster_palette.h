/*
 * pcl_live_cluster - a fixed palette for persistent cluster ids, shared by the
 * 3D map renders and the keyframe overlays so a cluster looks the same in both.
 */
#pragma once

#include <cstddef>
#include <cstdint>

namespace pcl {
namespace live_cluster {
/** \brief An 8-bit RGB colour. */
struct PaletteColour {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;

  bool
  operator== (const PaletteColour& o) const
  {
    return r == o.r && g == o.g && b == o.b;
  }
  bool
  operator!= (const PaletteColour& o) const
  {
    return !(*this == o);
  }
};

/** \brief Number of colours of the palette: pcl::GlasbeyLUT without the
 * entries too dark, too light or too grey to show on the renders. */
std::size_t
clusterPaletteTableSize ();

/** \brief The colour of persistent cluster id \a id: entry id modulo
 * clusterPaletteTableSize() of the palette, in Glasbey's order (the most
 * distinct colours first), so the same id has the same colour in every frame,
 * run and picture. */
PaletteColour
clusterColour (std::uint32_t id);

/** \brief The colour for features without a cluster (neutral grey). */
PaletteColour
unlabelledColour ();

/** \brief Label value meaning "no cluster" (the largest 32-bit id). */
constexpr std::uint32_t kUnlabelled = 0xFFFFFFFFu;

} // namespace live_cluster
} // namespace pcl
