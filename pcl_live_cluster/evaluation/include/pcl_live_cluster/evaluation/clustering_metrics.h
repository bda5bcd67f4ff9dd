/*
 * pcl_live_cluster - agreement between two labellings of the same items:
 * how clusterings are scored against ground truth and against each other.
 */
#pragma once

#include <cstdint>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief Adjusted Rand index (Hubert & Arabie 1985) of two labellings of
 * the same items (any integer labels): 1 for identical partitions, about 0
 * for independent ones. Two single-cluster labellings give 1. */
double
adjustedRandIndex (const std::vector<std::int64_t>& a,
                   const std::vector<std::int64_t>& b);

/** \brief Normalised mutual information with the arithmetic-mean
 * normalisation, I(a, b) / ((H(a) + H(b)) / 2), in [0, 1]; 1 when both
 * labellings have a single cluster. */
double
normalizedMutualInformation (const std::vector<std::int64_t>& a,
                             const std::vector<std::int64_t>& b);

/** \brief adjustedRandIndex of two partitions given as clusters of ids,
 * over \a ids (an id in no cluster of a partition counts as a cluster of its
 * own label -1 there), e.g. an incremental and a from-scratch MCL result. */
double
adjustedRandIndex (const std::vector<std::vector<std::uint64_t>>& a,
                   const std::vector<std::vector<std::uint64_t>>& b,
                   const std::vector<std::uint64_t>& ids);

} // namespace live_cluster
} // namespace pcl
