/*
 * pcl_live_cluster - the label scheme of the modified Object Segmentation
 * Database (mOSD; Richtsfeld et al., relabelled by S. Alexandrov), as used in
 * PointCloudLibrary/data segmentation/mOSD.
 */
#pragma once

#include <cstdint>
#include <string>

namespace pcl
{
namespace live_cluster
{
/** \brief Per-object ground truth of an mOSD point label: 0 (invalid point)
  * stays 0, 1..9 (parts of the supporting table) become 1, every other label
  * L becomes L / 10 (20..29 -> object 2, 30..39 -> object 3, ...). */
inline std::uint32_t
mosdObjectLabel (std::uint32_t label)
{
  if (label == 0)
    return 0;
  return label < 10 ? 1 : label / 10;
}

/** \brief Category of learn scene \a index of the mOSD learn split:
  * 0-16 boxes, 17-24 stacked boxes, 25-32 occluded objects, 33-44 cylindric
  * objects; "other" outside that range. */
inline std::string
mosdLearnCategory (int index)
{
  if (index < 0)
    return "other";
  if (index <= 16)
    return "boxes";
  if (index <= 24)
    return "stacked boxes";
  if (index <= 32)
    return "occluded objects";
  if (index <= 44)
    return "cylindric objects";
  return "other";
}
} // namespace live_cluster
} // namespace pcl
