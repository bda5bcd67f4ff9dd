/*
 * pcl_live_cluster - palette for persistent cluster ids: PCL's Glasbey LUT,
 * without the colours the renders' backgrounds would swallow.
 */
#include <pcl/common/colors.h>

#include <pcl_live_cluster/visualization/cluster_palette.h>

#include <algorithm>
#include <vector>

namespace pcl {
namespace live_cluster {
namespace {
/** pcl::GlasbeyLUT (256 colours, each as far as possible from the ones
 * before it, so the low ids, the long-lived large clusters, get the most
 * distinct ones), without those lost on the dark map background or the
 * keyframe images: too dark (no channel above 150), too light (every
 * channel above 200) or grey like the unlabelled features (channels within
 * 60 of each other). */
const std::vector<PaletteColour>&
table ()
{
  static const std::vector<PaletteColour> colours = [] {
    std::vector<PaletteColour> out;
    for (std::size_t i = 0; i < pcl::GlasbeyLUT::size(); ++i) {
      const pcl::RGB c = pcl::GlasbeyLUT::at (i);
      const int high = std::max ({c.r, c.g, c.b}), low = std::min ({c.r, c.g, c.b});
      if (high < 150 || low > 200 || high - low < 60)
        continue;
      out.push_back ({c.r, c.g, c.b});
    }
    return out;
  }();
  return colours;
}
} // namespace

std::size_t
clusterPaletteTableSize ()
{
  return table().size();
}

PaletteColour
clusterColour (std::uint32_t id)
{
  if (id == kUnlabelled)
    return unlabelledColour();
  const auto& t = table();
  return t[id % t.size()];
}

PaletteColour
unlabelledColour ()
{
  return {128, 128, 128};
}

} // namespace live_cluster
} // namespace pcl
