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

/** \brief Number of hand-picked colours used for the ids 0 .. size - 1. */
std::size_t
clusterPaletteTableSize ();

/** \brief The colour of persistent cluster id \a id.
 *
 * A pure function of \a id, so the same id has the same colour in every frame
 * and every run. Ids below clusterPaletteTableSize() come from a fixed table
 * of well-separated, medium-to-light colours (legible on dark and on white
 * backgrounds, none near grey); larger ids step the hue by the golden ratio
 * from a hash of the id, with saturation and value varied by the same hash.
 */
PaletteColour
clusterColour (std::uint32_t id);

/** \brief The colour for features without a cluster (neutral grey). */
PaletteColour
unlabelledColour ();

/** \brief Label value meaning "no cluster" (the largest 32-bit id). */
constexpr std::uint32_t kUnlabelled = 0xFFFFFFFFu;

} // namespace live_cluster
} // namespace pcl
