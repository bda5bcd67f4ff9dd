/*
 * pcl_live_cluster - persistent feature ids (64-bit) and the id meaning none.
 */
#pragma once

#include <cstdint>
#include <limits>

namespace pcl {
namespace live_cluster {
/** \brief Feature id meaning "no feature" (e.g. a NaN point that
 * FeatureAssociation could not identify). CooccurrenceAccumulator treats a
 * feature with this id as skipped. */
constexpr std::uint64_t INVALID_FEATURE_ID = std::numeric_limits<std::uint64_t>::max();
} // namespace live_cluster
} // namespace pcl
