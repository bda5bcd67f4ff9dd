/*
 * pcl_live_cluster - implementation of DepthEdgeTerm.
 *
 * The walk is organised for speed (tens of thousands of pairs per keyframe)
 * but makes exactly the float operations of the plain walk restated in
 * tests/test_depth_edge_term.cpp, so that both cut the same pairs: tables hold
 * the values of the divisions per pair and per sample, rounding is
 * std::lround restated, four samples are tested at once, and the depth of a
 * pixel is computed when a segment first reaches it.
 */
#pragma once

#include <pcl/common/angles.h>
#include <pcl/common/centroid.h>
#include <pcl/common/eigen.h>
#include <pcl/common/point_tests.h>
#include <pcl/common/time.h>
#include <pcl/console/print.h>

#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace pcl {
namespace live_cluster {
namespace detail {
/** Marks a pixel of DepthEdgeTerm's depth image whose depth is not computed yet. */
constexpr float kUnknownDepth = -1.0f;
/** Pixels whose depth is computed together (a cache line of the depth image). */
constexpr int kDepthBlock = 16;
/** Samples tested together (an SSE register). */
constexpr int kSampleChunk = 4;
/** Numbers of intervals up to this have their fractions k / intervals tabled. */
constexpr int kMaxTabledIntervals = 1024;

/** \brief std::lround of \a x >= 0 (as sample positions are), exactly, without
 * the libm call: the fraction x - trunc (x) is exact in float. */
inline int
roundNonNegative (float x)
{
  const int i = static_cast<int> (x);
  return x - static_cast<float> (i) >= 0.5f ? i + 1 : i;
}

#if defined(__SSE2__)
/** \brief roundNonNegative of four floats. */
inline __m128i
roundNonNegative (__m128 x)
{
  const __m128i i = _mm_cvttps_epi32 (x);
  const __m128 up =
      _mm_cmpge_ps (_mm_sub_ps (x, _mm_cvtepi32_ps (i)), _mm_set1_ps (0.5f));
  return _mm_sub_epi32 (i, _mm_castps_si128 (up)); // up is -1 where rounding up
}

/** \brief The low 32 bits of the products of four ints (SSE2 has no pmulld). */
inline __m128i
multiplyLow (__m128i a, __m128i b)
{
  const __m128i even = _mm_mul_epu32 (a, b);
  const __m128i odd = _mm_mul_epu32 (_mm_srli_si128 (a, 4), _mm_srli_si128 (b, 4));
  return _mm_unpacklo_epi32 (_mm_shuffle_epi32 (even, _MM_SHUFFLE (0, 0, 2, 0)),
                             _mm_shuffle_epi32 (odd, _MM_SHUFFLE (0, 0, 2, 0)));
}

/** \brief The lanes of \a x moved up by one, \a first in lane 0. */
inline __m128
shiftIn (__m128 x, float first)
{
  return _mm_move_ss (_mm_castsi128_ps (_mm_slli_si128 (_mm_castps_si128 (x), 4)),
                      _mm_set_ss (first));
}

/** \brief Lane 3 of \a x. */
inline float
lastLane (__m128 x)
{
  return _mm_cvtss_f32 (_mm_shuffle_ps (x, x, _MM_SHUFFLE (3, 3, 3, 3)));
}
#endif

/** \brief Length of the fraction row of \a intervals: k = 0 .. intervals - 1,
 * then copies of the last fraction up to the end of the last chunk of
 * samples (k = 1 .. intervals - 1 in chunks of kSampleChunk). */
inline int
fractionRowLength (int intervals)
{
  return 1 + (intervals - 2 + kSampleChunk) / kSampleChunk * kSampleChunk;
}

inline void
fillFractionRow (int intervals, float* row)
{
  for (int k = 0; k < intervals; ++k)
    row[k] = static_cast<float> (k) / static_cast<float> (intervals);
  std::fill (row + intervals, row + fractionRowLength (intervals), row[intervals - 1]);
}
} // namespace detail

template <typename PointT>
bool
DepthEdgeTerm<PointT>::prepare (const PointCloud& cloud, const char* caller)
{
  if (cloud.height <= 1 || cloud.width * cloud.height != cloud.size()) {
    PCL_ERROR ("[pcl::live_cluster::DepthEdgeTerm::%s] The cloud is not organized: no "
               "depth image!\n",
               caller);
    return false;
  }
  if (cloud.size() > static_cast<std::size_t> (std::numeric_limits<int>::max())) {
    PCL_ERROR (
        "[pcl::live_cluster::DepthEdgeTerm::%s] The cloud has more than 2^31 points!\n",
        caller);
    return false;
  }
  cloud_ = &cloud;
  width_ = static_cast<int> (cloud.width);
  height_ = static_cast<int> (cloud.height);
  // Depth along the optical axis: the third row of world-to-camera.
  axis_ = cloud.sensor_orientation_.toRotationMatrix().col (2);
  offset_ = axis_.dot (cloud.sensor_origin_.template head<3>());
  axis_is_z_ = axis_ == Eigen::Vector3f::UnitZ();
  // Nothing computed for this cloud yet: reset the blocks the last one needed.
  if (depth_.size() != cloud.size()) {
    depth_.assign (cloud.size(), detail::kUnknownDepth);
    filled_.clear();
  }
  for (const int begin : filled_)
    std::fill_n (depth_.begin() + begin,
                 std::min<std::size_t> (detail::kDepthBlock, depth_.size() - begin),
                 detail::kUnknownDepth);
  filled_.clear();

  const int extent = std::max (width_, height_);
  if (extent != table_extent_ || params_.sample_step != table_step_ ||
      params_.max_samples != table_max_samples_) {
    table_extent_ = 0; // incomplete until the end
    intervals_.resize (static_cast<std::size_t> (extent));
    fraction_row_.resize (static_cast<std::size_t> (extent));
    reciprocal_.resize (2 * static_cast<std::size_t> (extent) - 1);
    for (int length = 0; length < extent; ++length) {
      const int intervals =
          std::min (std::max (static_cast<int> (std::ceil (static_cast<float> (length) /
                                                           params_.sample_step)),
                              2),
                    params_.max_samples);
      intervals_[length] = intervals;
      fraction_row_[length] = length >= 2 && intervals <= detail::kMaxTabledIntervals
                                  ? fractionRow (intervals)
                                  : -1;
    }
    for (int d = 1 - extent; d < extent; ++d)
      reciprocal_[d + extent - 1] = 1.0f / static_cast<float> (d);
    table_extent_ = extent;
    table_step_ = params_.sample_step;
    table_max_samples_ = params_.max_samples;
  }
  return true;
}

template <typename PointT>
void
DepthEdgeTerm<PointT>::fillDepthBlock (int index)
{
  const int begin = index / detail::kDepthBlock * detail::kDepthBlock;
  const int end =
      std::min (begin + detail::kDepthBlock, static_cast<int> (depth_.size()));
  filled_.push_back (begin); // before the writes, so that prepare always resets them
#if defined(__GNUC__)
  // The block's points are a few cache lines, rarely cached: ask for all at once.
  for (const char* p = reinterpret_cast<const char*> (&(*cloud_)[begin]);
       p <= reinterpret_cast<const char*> (&(*cloud_)[end - 1]);
       p += 64)
    __builtin_prefetch (p);
#endif
  for (int i = begin; i < end; ++i) {
    float depth = pointDepth ((*cloud_)[i]);
    const int u = i % width_, v = i / width_;
    auto at = [this, u, v] (int du, int dv) {
      return u + du < 0 || u + du >= width_ || v + dv < 0 || v + dv >= height_
                 ? std::numeric_limits<float>::quiet_NaN()
                 : pointDepth ((*cloud_)[(v + dv) * width_ + u + du]);
    };
    if (!(depth > 0.0f) && params_.fill_holes) {
      // A one-pixel hole between two samples of one surface takes their
      // mean: depth registered to colour by forward warping leaves rows and
      // columns of such holes over two thirds of the pixels, which are not
      // edges. Of the four pairs of opposite neighbours (horizontal,
      // vertical, diagonals) the one that agrees best is used, if it agrees
      // within getFillAgreement () x depth; a hole between two surfaces stays a hole.
      static constexpr int pairs[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
      float best = std::numeric_limits<float>::infinity();
      for (const auto& d : pairs) {
        const float a = at (d[0], d[1]), b = at (-d[0], -d[1]);
        if (!(a > 0.0f) || !(b > 0.0f))
          continue;
        const float spread = std::abs (a - b);
        if (spread <= params_.fill_agreement * std::min (a, b) && spread < best) {
          best = spread;
          depth = 0.5f * (a + b);
        }
      }
    }
    else if (depth > 0.0f && params_.smooth_depth) {
      // The median of the valid depths of the 3x3 window: removes the noise
      // of single samples, keeps edges.
      float z[9];
      int n = 0;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const float d = du == 0 && dv == 0 ? depth : at (du, dv);
          if (d > 0.0f)
            z[n++] = d;
        }
      for (int a = 1; a < n; ++a) // insertion sort of at most 9 values
        for (int b = a; b > 0 && z[b - 1] > z[b]; --b)
          std::swap (z[b - 1], z[b]);
      depth = n % 2 ? z[n / 2] : 0.5f * (z[n / 2 - 1] + z[n / 2]);
    }
    depth_[i] = depth;
  }
}

template <typename PointT>
float
DepthEdgeTerm<PointT>::pointDepth (const PointT& p) const
{
  if (!pcl::isXYZFinite (p))
    return std::numeric_limits<float>::quiet_NaN();
  // Along z the dot product is p.z exactly: the other terms are +-0.
  const float z = (axis_is_z_ ? p.z : axis_.dot (p.getVector3fMap())) - offset_;
  // An infinite depth fails the same tests as NaN: store one invalid value.
  return z > 0.0f && std::isfinite (z) ? z : std::numeric_limits<float>::quiet_NaN();
}

template <typename PointT>
float
DepthEdgeTerm<PointT>::depthAt (int index)
{
  if (depth_[index] == detail::kUnknownDepth)
    fillDepthBlock (index);
  return depth_[index];
}

template <typename PointT>
int
DepthEdgeTerm<PointT>::fractionRow (int intervals)
{
  if (fraction_offset_.size() <= static_cast<std::size_t> (intervals))
    fraction_offset_.resize (static_cast<std::size_t> (intervals) + 1, -1);
  if (fraction_offset_[intervals] < 0) {
    const std::size_t offset = fractions_.size();
    fractions_.resize (offset + detail::fractionRowLength (intervals));
    detail::fillFractionRow (intervals, fractions_.data() + offset);
    fraction_offset_[intervals] = static_cast<int> (offset);
  }
  return fraction_offset_[intervals];
}

template <typename PointT>
bool
DepthEdgeTerm<PointT>::cutsSegment (const Endpoint& a, const Endpoint& b)
{
  const int du_pixels = b.u - a.u, dv_pixels = b.v - a.v;
  const int length = std::max (std::abs (du_pixels), std::abs (dv_pixels));
  if (length < 2)
    return false; // neighbouring pixels: nothing between them
  const int intervals = intervals_[length];
  const int row = fraction_row_[length];
  const float* fractions = fractions_.data() + std::max (row, 0);
  if (row < 0) {
    fraction_scratch_.resize (
        static_cast<std::size_t> (detail::fractionRowLength (intervals)));
    detail::fillFractionRow (intervals, fraction_scratch_.data());
    fractions = fraction_scratch_.data();
  }
  const float du = static_cast<float> (du_pixels), dv = static_cast<float> (dv_pixels);
  const float fua = static_cast<float> (a.u), fva = static_cast<float> (a.v);
  const float inv_a = a.inv_z, inv_step = b.inv_z - a.inv_z;
  // The chord's depth is interpolated along the longer of u and v.
  const bool along_u = std::abs (du_pixels) >= std::abs (dv_pixels);
  const int w0 = along_u ? a.u : a.v;
  const float inv_dw =
      reciprocal_[(along_u ? du_pixels : dv_pixels) + table_extent_ - 1];
  const float fold_limit = 1.0f + params_.fold_tolerance,
              jump_limit = 1.0f + params_.jump_chord_tolerance;
  const float jump_ratio = params_.depth_jump_ratio;
  const bool jumps = jump_ratio > 0.0f;
  const float* const depth = depth_.data();
  int invalid = 0;
  float previous = a.z, previous_inv_chord = inv_a;
  // The samples go in chunks: the pixels of a chunk are found before any of
  // their depths is read, so that the reads overlap, and a chunk whose samples
  // all have depth is tested at once. The lanes past the last sample repeat
  // it, which adds no cut (no jump from a sample to itself) and leaves it as
  // the previous sample.
  constexpr int chunk = detail::kSampleChunk;
#if defined(__SSE2__)
  const __m128 fua4 = _mm_set1_ps (fua), fva4 = _mm_set1_ps (fva),
               du4 = _mm_set1_ps (du), dv4 = _mm_set1_ps (dv);
  const __m128 inv_dw4 = _mm_set1_ps (inv_dw), inv_a4 = _mm_set1_ps (inv_a),
               inv_step4 = _mm_set1_ps (inv_step);
  const __m128 fold_limit4 = _mm_set1_ps (fold_limit),
               jump_limit4 = _mm_set1_ps (jump_limit);
  const __m128 jump_ratio4 = _mm_set1_ps (jump_ratio), zero4 = _mm_setzero_ps();
  const __m128 abs_mask4 = _mm_castsi128_ps (_mm_set1_epi32 (0x7fffffff));
  const __m128i width4 = _mm_set1_epi32 (width_), w04 = _mm_set1_epi32 (w0);
#endif
  for (int k0 = 1; k0 < intervals; k0 += chunk) {
    alignas (16) int index[chunk];
    alignas (16) float along[chunk], z[chunk];
#if defined(__SSE2__)
    const __m128 t = _mm_loadu_ps (fractions + k0);
    const __m128i u = detail::roundNonNegative (_mm_add_ps (fua4, _mm_mul_ps (t, du4)));
    const __m128i v = detail::roundNonNegative (_mm_add_ps (fva4, _mm_mul_ps (t, dv4)));
    _mm_store_si128 (reinterpret_cast<__m128i*> (index),
                     _mm_add_epi32 (detail::multiplyLow (v, width4), u));
    // t taken from the rounded pixel, so that the chord comparison is exact.
    const __m128 along4 =
        _mm_mul_ps (_mm_cvtepi32_ps (_mm_sub_epi32 (along_u ? u : v, w04)), inv_dw4);
    __m128 z4 = _mm_setr_ps (
        depth[index[0]], depth[index[1]], depth[index[2]], depth[index[3]]);
    bool valid = _mm_movemask_ps (_mm_cmpgt_ps (z4, zero4)) == 0xf;
#else
    bool valid = true;
    for (int c = 0; c < chunk; ++c) {
      const float t = fractions[k0 + c];
      const int u = detail::roundNonNegative (fua + t * du),
                v = detail::roundNonNegative (fva + t * dv);
      index[c] = v * width_ + u;
      // t taken from the rounded pixel, so that the chord comparison is exact.
      along[c] = static_cast<float> ((along_u ? u : v) - w0) * inv_dw;
      z[c] = depth[index[c]];
      valid = valid && z[c] > 0.0f;
    }
#endif
    if (!valid) {
      // Pixels reached for the first time, or without depth.
      valid = true;
      for (int c = 0; c < chunk; ++c) {
        z[c] = depthAt (index[c]);
        valid = valid && z[c] > 0.0f;
      }
#if defined(__SSE2__)
      z4 = _mm_load_ps (z);
      _mm_store_ps (along, along4);
#endif
    }
    if (!valid) {
      // Holes: one sample at a time, the previous sample being the last one
      // with depth.
      for (int c = 0; c < std::min (chunk, intervals - k0); ++c) {
        if (!(z[c] > 0.0f)) {
          if (++invalid > params_.max_invalid_samples)
            return true;
          continue;
        }
        // The chord's depth at this pixel (1/z is linear along a projected line).
        const float inv_chord = inv_a + along[c] * inv_step;
        if (z[c] * inv_chord >
            fold_limit) // z - chord > tolerance x chord, without a division
          return true;
        // A jump whose far side lies (even slightly) behind the chord: the segment
        // leaves the features' surface. A jump whose far side stays on the chord
        // is an occluder in front of one object, which must not split it.
        if (jumps &&
            std::abs (z[c] - previous) > jump_ratio * std::min (z[c], previous) &&
            (z[c] > previous ? z[c] * inv_chord : previous * previous_inv_chord) >
                jump_limit)
          return true;
        previous = z[c];
        previous_inv_chord = inv_chord;
      }
      continue;
    }
    // The same tests for the whole chunk, each sample against its predecessor.
#if defined(__SSE2__)
    const __m128 inv_chord4 = _mm_add_ps (inv_a4, _mm_mul_ps (along4, inv_step4));
    __m128 cut4 = _mm_cmpgt_ps (_mm_mul_ps (z4, inv_chord4), fold_limit4);
    if (jumps) {
      const __m128 prev4 = detail::shiftIn (z4, previous);
      const __m128 prev_inv_chord4 = detail::shiftIn (inv_chord4, previous_inv_chord);
      const __m128 jump =
          _mm_cmpgt_ps (_mm_and_ps (_mm_sub_ps (z4, prev4), abs_mask4),
                        _mm_mul_ps (jump_ratio4, _mm_min_ps (z4, prev4)));
      const __m128 farther = _mm_cmpgt_ps (z4, prev4);
      const __m128 far_side =
          _mm_or_ps (_mm_and_ps (farther, _mm_mul_ps (z4, inv_chord4)),
                     _mm_andnot_ps (farther, _mm_mul_ps (prev4, prev_inv_chord4)));
      cut4 = _mm_or_ps (cut4, _mm_and_ps (jump, _mm_cmpgt_ps (far_side, jump_limit4)));
    }
    if (_mm_movemask_ps (cut4))
      return true;
    previous = detail::lastLane (z4);
    previous_inv_chord = detail::lastLane (inv_chord4);
#else
    bool cut = false;
    for (int c = 0; c < chunk; ++c) {
      const float inv_chord = inv_a + along[c] * inv_step;
      cut = cut || z[c] * inv_chord > fold_limit ||
            (jumps &&
             std::abs (z[c] - previous) > jump_ratio * std::min (z[c], previous) &&
             (z[c] > previous ? z[c] * inv_chord : previous * previous_inv_chord) >
                 jump_limit);
      previous = z[c];
      previous_inv_chord = inv_chord;
    }
    if (cut)
      return true;
#endif
  }
  // The last step, to b (which lies on the chord).
  return jumps && std::abs (b.z - previous) > jump_ratio * std::min (b.z, previous) &&
         (b.z > previous ? 1.0f : previous * previous_inv_chord) > jump_limit;
}

template <typename PointT>
bool
DepthEdgeTerm<PointT>::featureNormal (int index, Eigen::Vector3f& normal, float* rms)
{
  const int u0 = index % width_, v0 = index / width_;
  const float z0 = depthAt (index);
  if (!(z0 > 0.0f))
    return false;
  const float tolerance =
      (params_.depth_jump_ratio > 0.0f ? params_.depth_jump_ratio : 0.04f) * z0;
  window_.clear();
  for (int v = std::max (v0 - params_.normal_radius, 0);
       v <= std::min (v0 + params_.normal_radius, height_ - 1);
       ++v)
    for (int u = std::max (u0 - params_.normal_radius, 0);
         u <= std::min (u0 + params_.normal_radius, width_ - 1);
         ++u) {
      const int i = v * width_ + u;
      if (pcl::isXYZFinite ((*cloud_)[i]) &&
          std::abs (pointDepth ((*cloud_)[i]) - z0) <= tolerance)
        window_.push_back (i);
    }
  if (window_.size() < 6)
    return false;
  Eigen::Matrix3f covariance;
  Eigen::Vector4f centroid;
  if (pcl::computeMeanAndCovarianceMatrix (*cloud_, window_, covariance, centroid) < 6)
    return false;
  float eigen_value;
  pcl::eigen33 (covariance, eigen_value, normal);
  if (!normal.allFinite())
    return false;
  if (rms)
    *rms = std::sqrt (std::max (eigen_value, 0.0f));
  // Towards the camera: the viewpoint is the cloud's sensor origin.
  const Eigen::Vector3f to_camera =
      cloud_->sensor_origin_.template head<3>() - (*cloud_)[index].getVector3fMap();
  if (normal.dot (to_camera) < 0.0f)
    normal = -normal;
  return true;
}

template <typename PointT>
void
DepthEdgeTerm<PointT>::apply (const PointCloud& cloud,
                              const pcl::Indices& features,
                              Eigen::Ref<Eigen::MatrixXf> distance)
{
  stats_ = DepthEdgeStatistics();
  pcl::StopWatch sw;
  const auto n = static_cast<Eigen::Index> (features.size());
  if (distance.rows() != n || distance.cols() != n) {
    PCL_ERROR ("[pcl::live_cluster::DepthEdgeTerm::apply] %zu features for a %ld x %ld "
               "distance matrix!\n",
               features.size(),
               static_cast<long> (distance.rows()),
               static_cast<long> (distance.cols()));
    return;
  }
  if (!(params_.sample_step > 0.0f) || params_.max_samples < 2 ||
      !(params_.fold_tolerance >= 0.0f) || !(params_.penalty >= 0.0f) ||
      !std::isfinite (params_.penalty)) {
    PCL_ERROR ("[pcl::live_cluster::DepthEdgeTerm::apply] Invalid parameters (step %g, "
               "samples %d, fold %g, "
               "penalty %g)!\n",
               params_.sample_step,
               params_.max_samples,
               params_.fold_tolerance,
               params_.penalty);
    return;
  }
  if (!prepare (cloud, "apply"))
    return;
  for (const auto i : features)
    if (i < 0 || static_cast<std::size_t> (i) >= cloud.size()) {
      PCL_ERROR ("[pcl::live_cluster::DepthEdgeTerm::apply] Feature index %ld outside "
                 "the cloud!\n",
                 static_cast<long> (i));
      cloud_ = nullptr;
      return;
    }
  std::vector<Endpoint> ends (features.size());
  for (std::size_t i = 0; i < features.size(); ++i) {
    const int index = static_cast<int> (features[i]);
    const float z = depthAt (index);
    ends[i] = {index % width_, index / width_, z, 1.0f / z};
  }
  const float max_sq = params_.max_pixel_distance > 0.0f
                           ? params_.max_pixel_distance * params_.max_pixel_distance
                           : std::numeric_limits<float>::infinity();
  const bool concavity = params_.concavity_angle > 0.0f,
             bridging = params_.occluder_bridge_angle > 0.0f;
  const bool follow_noise = params_.fold_noise_factor > 0.0f;
  if (concavity || bridging || follow_noise) {
    normals_.resize (features.size());
    positions_.resize (features.size());
    has_normal_.assign (features.size(), 0);
    std::vector<float> noise;
    for (std::size_t i = 0; i < features.size(); ++i) {
      positions_[i] = cloud[features[i]].getVector3fMap();
      float rms = 0.0f;
      has_normal_[i] =
          featureNormal (static_cast<int> (features[i]), normals_[i], &rms) ? 1 : 0;
      if (has_normal_[i] && follow_noise)
        noise.push_back (rms / (ends[i].z * ends[i].z));
    }
    if (follow_noise && !noise.empty()) {
      // The lower quartile: corners and edges fit their planes worse.
      auto quartile = noise.begin() + static_cast<std::ptrdiff_t> (noise.size() / 4);
      std::nth_element (noise.begin(), quartile, noise.end());
      stats_.noise_coefficient = *quartile;
    }
  }
  // Features on one large plane (a table seen whole, a floor, a wall) stay
  // together: see setPlaneJoinFraction().
  feature_plane_.assign (features.size(), -1);
  if (params_.plane_join_fraction > 0.0f) {
    // RANSAC scores on 4000 points, not 20000 as for the every-point
    // labelling: a plane of 10 % of the frame still holds about 400 of
    // them, and the term stays a few ms.
    const auto planes = findLargePlanes (cloud, 0.01f, 0.1, 4, 4000);
    stats_.planes = planes.size();
    std::vector<int> plane_of (cloud.size(), -1);
    for (std::size_t p = 0; p < planes.size(); ++p)
      for (const auto i : planes[p])
        plane_of[i] = static_cast<int> (p);
    const int r = params_.normal_radius;
    for (std::size_t k = 0; k < features.size(); ++k) {
      const int index = static_cast<int> (features[k]);
      const int plane = plane_of[static_cast<std::size_t> (index)];
      const float z = ends[k].z;
      if (plane < 0 || !std::isfinite (z))
        continue;
      const int u = ends[k].u, v = ends[k].v;
      int in = 0, all = 0;
      for (int y = std::max (0, v - r); y <= std::min (height_ - 1, v + r); ++y)
        for (int x = std::max (0, u - r); x <= std::min (width_ - 1, u + r); ++x) {
          const int i = y * width_ + x;
          const float zi = depthAt (i);
          if (!std::isfinite (zi) ||
              std::abs (zi - z) >
                  (params_.depth_jump_ratio > 0.0f ? params_.depth_jump_ratio : 0.04f) *
                      z)
            continue; // another surface than the feature's
          ++all;
          in += plane_of[static_cast<std::size_t> (i)] == plane ? 1 : 0;
        }
      if (all > 0 && in >= params_.plane_join_fraction * all) {
        feature_plane_[k] = plane;
        ++stats_.on_plane;
      }
    }
  }
  const float fold_tolerance = params_.fold_tolerance,
              noise_fold = params_.fold_noise_factor * stats_.noise_coefficient;
  const float sin_concavity = std::sin (pcl::deg2rad (params_.concavity_angle));
  const float sin_bridge = std::sin (pcl::deg2rad (params_.occluder_bridge_angle));
  const float cos_bridge = std::cos (pcl::deg2rad (params_.occluder_bridge_angle));
  const float cos_convex = std::cos (pcl::deg2rad (params_.convex_bridge_angle));
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) {
      ++stats_.pairs;
      if (!std::isfinite (ends[i].z) || !std::isfinite (ends[j].z))
        continue; // a feature behind the camera: nothing to test against
      const float du = static_cast<float> (ends[j].u - ends[i].u),
                  dv = static_cast<float> (ends[j].v - ends[i].v);
      if (du * du + dv * dv > max_sq)
        continue;
      if (feature_plane_[i] >= 0 && feature_plane_[i] == feature_plane_[j]) {
        ++stats_.coplanar;
        continue;
      }
      ++stats_.sampled;
      if (noise_fold > 0.0f)
        params_.fold_tolerance =
            std::max (fold_tolerance, noise_fold * std::max (ends[i].z, ends[j].z));
      bool cut = cutsSegment (ends[i], ends[j]);
      const bool normals = (concavity || bridging) && has_normal_[i] && has_normal_[j];
      if (cut && bridging && normals) {
        // Both features on one plane, the segment maybe crossing an occluder:
        // walk again with the jumps to something in front of the chord exempt.
        const Eigen::Vector3f d = positions_[j] - positions_[i];
        const float limit = sin_bridge * d.norm();
        const bool coplanar = normals_[i].dot (normals_[j]) > cos_bridge &&
                              std::abs (normals_[i].dot (d)) < limit &&
                              std::abs (normals_[j].dot (d)) < limit;
        const bool convex = params_.convex_bridge_angle > 0.0f &&
                            normals_[i].dot (normals_[j]) > cos_convex &&
                            normals_[i].dot (d) < limit && -normals_[j].dot (d) < limit;
        if (coplanar || convex) {
          const float saved = params_.jump_chord_tolerance;
          params_.jump_chord_tolerance =
              std::max (saved, params_.occluder_chord_tolerance);
          cut = cutsSegment (ends[i], ends[j]);
          params_.jump_chord_tolerance = saved;
          stats_.bridged += cut ? 0 : 1;
        }
      }
      if (!cut && concavity && normals) {
        // LCCP's convexity criterion between the two features: each lies in
        // front of the other's tangent plane by more than the angle.
        const Eigen::Vector3f d = positions_[j] - positions_[i];
        const float limit = sin_concavity * d.norm();
        cut = normals_[i].dot (d) > limit && -normals_[j].dot (d) > limit;
        stats_.concave += cut ? 1 : 0;
      }
      if (cut) {
        ++stats_.cut;
        distance (i, j) += params_.penalty;
        distance (j, i) += params_.penalty;
      }
    }
  params_.fold_tolerance = fold_tolerance;
  cloud_ = nullptr;
  stats_.ms = sw.getTime();
}

template <typename PointT>
bool
DepthEdgeTerm<PointT>::separates (const PointCloud& cloud,
                                  pcl::index_t a,
                                  pcl::index_t b)
{
  if (!prepare (cloud, "separates"))
    return false;
  if (a < 0 || b < 0 || static_cast<std::size_t> (a) >= cloud.size() ||
      static_cast<std::size_t> (b) >= cloud.size()) {
    PCL_ERROR (
        "[pcl::live_cluster::DepthEdgeTerm::separates] Index outside the cloud!\n");
    cloud_ = nullptr;
    return false;
  }
  const float za = depthAt (static_cast<int> (a)), zb = depthAt (static_cast<int> (b));
  bool cut = false;
  if (std::isfinite (za) && std::isfinite (zb))
    cut = cutsSegment (
        {static_cast<int> (a) % width_, static_cast<int> (a) / width_, za, 1.0f / za},
        {static_cast<int> (b) % width_, static_cast<int> (b) / width_, zb, 1.0f / zb});
  cloud_ = nullptr;
  return cut;
}
} // namespace live_cluster
} // namespace pcl

#define PCL_INSTANTIATE_DepthEdgeTerm(T)                                               \
  template class pcl::live_cluster::DepthEdgeTerm<T>;
