/*
 * pcl_live_cluster - implementation of KeyframeClustering (Angeli & Davison,
 * BMVC 2010, section 2.1).
 */
#pragma once

#include <pcl/common/point_tests.h>
#include <pcl/common/time.h>
#include <pcl/console/print.h>

#include <pcl_live_cluster/keyframe/extensions/depth_edge_term.h>
#include <pcl_live_cluster/keyframe/keyframe_clustering.h>
#include <pcl_live_cluster/keyframe/relative_distance.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

namespace pcl {
namespace live_cluster {
template <typename PointT>
bool
KeyframeClustering<PointT>::extract (std::vector<pcl::PointIndices>& clusters)
{
  clusters.clear();
  medoid_shift_clusters_.clear();
  features_.clear();
  skipped_.clear();
  patch_fallbacks_ = 0;
  scales_ = SimilarityScales();
  medoid_shift_ = MedoidShiftResult();
  agglomeration_ = AgglomerationResult();
  timings_ = KeyframeClusteringTimings();

  if (!initCompute()) {
    PCL_ERROR ("[pcl::live_cluster::%s::extract] No input cloud given!\n",
               getClassName().c_str());
    return false;
  }
  const HistogramParameters histogram = params_.histogram();
  const SimilarityParameters similarity_params = params_.similarity();
  const LevelSelectionParameters selection = params_.selection();
  if (!histogram.valid() || !(params_.sigma_fraction > 0.0f) ||
      !(params_.sigma_geom >= 0.0f) || !std::isfinite (params_.sigma_geom) ||
      params_.geom_neighbours < 0 || !(params_.geom_neighbour_quantile >= 0.0f) ||
      !(params_.geom_neighbour_quantile <= 1.0f) ||
      !(params_.geom_neighbour_factor > 0.0f) ||
      !std::isfinite (params_.geom_neighbour_factor) || !(params_.alpha >= 0.0f) ||
      !std::isfinite (params_.beta) || !(params_.merge_cost_fraction >= 0.0) ||
      !std::isfinite (params_.min_association) ||
      !(params_.small_cluster_fraction >= 0.0) ||
      !(params_.small_cluster_fraction <= 1.0)) {
    PCL_ERROR ("[pcl::live_cluster::%s::extract] Invalid parameters (patch %d, bins "
               "%d, sigma %g, sigma_geom %g, neighbours %d quantile %g factor %g, "
               "alpha %g, beta %g, merge cost %g, min association %g, small cluster "
               "fraction %g)!\n",
               getClassName().c_str(),
               params_.patch_size,
               params_.bins_per_channel,
               params_.sigma_fraction,
               params_.sigma_geom,
               params_.geom_neighbours,
               params_.geom_neighbour_quantile,
               params_.geom_neighbour_factor,
               params_.alpha,
               params_.beta,
               params_.merge_cost_fraction,
               params_.min_association,
               params_.small_cluster_fraction);
    deinitCompute();
    return false;
  }
  for (const auto idx : *indices_)
    if (idx < 0 || static_cast<std::size_t> (idx) >= input_->size()) {
      PCL_ERROR ("[pcl::live_cluster::%s::extract] Index %d is outside the cloud of "
                 "%zu points!\n",
                 getClassName().c_str(),
                 static_cast<int> (idx),
                 input_->size());
      deinitCompute();
      return false;
    }
  std::string image_problem;
  if (!checkKeyframeImage (*input_, image_, intrinsics_, &image_problem)) {
    PCL_ERROR ("[pcl::live_cluster::%s::extract] Unusable keyframe image: %s!\n",
               getClassName().c_str(),
               image_problem.c_str());
    deinitCompute();
    return false;
  }
  if (indices_->size() > params_.max_features) {
    PCL_ERROR ("[pcl::live_cluster::%s::extract] %zu features exceed the limit of %zu "
               "(the pairwise "
               "matrices grow with the square); raise setMaxFeatures or subsample!\n",
               getClassName().c_str(),
               indices_->size(),
               params_.max_features);
    deinitCompute();
    return false;
  }

  pcl::StopWatch total;
  pcl::StopWatch step;

  // Canonical order, so that a permutation of the same features gives the
  // same matrices and the same clusters.
  for (const auto idx : *indices_)
    (pcl::isXYZFinite ((*input_)[idx]) ? features_ : skipped_).push_back (idx);
  const auto key = [this] (pcl::index_t idx) {
    const PointT& p = (*input_)[idx];
    return std::make_tuple (p.x, p.y, p.z, p.r, p.g, p.b, idx);
  };
  std::sort (features_.begin(),
             features_.end(),
             [&key] (pcl::index_t a, pcl::index_t b) { return key (a) < key (b); });
  features_.erase (std::unique (features_.begin(), features_.end()), features_.end());
  const std::size_t n = features_.size();
  if (n == 0) {
    deinitCompute();
    return true;
  }

  HistogramMatrix hists;
  computeHistograms (hists, histogram);
  timings_.histograms_ms = step.getTime();

  step.reset();
  Eigen::Matrix3Xf points (3, static_cast<Eigen::Index> (n));
  for (std::size_t i = 0; i < n; ++i)
    points.col (static_cast<Eigen::Index> (i)) =
        (*input_)[features_[i]].getVector3fMap();
  const Eigen::Vector3f centre = input_->sensor_origin_.template head<3>();
  auto scratch = squareView (scratch_buf_, n);
  auto distance = squareView (distance_buf_, n);
  auto similarity = squareView (similarity_buf_, n);
  chiSquaredDistanceMatrix (hists, scratch);
  relativeSquaredDistanceMatrix (points, centre, distance);
  scales_ = computePairwiseSimilarity (
      scratch, distance, similarity_params, distance, similarity);
  if (params_.use_depth_edges) {
    // Not shared with a copy of this object: the term keeps per-cloud buffers.
    if (!depth_edge_term_ || depth_edge_term_.use_count() > 1)
      depth_edge_term_ = std::make_shared<DepthEdgeTerm<PointT>>();
    depth_edge_term_->setParameters (params_.depth_edge);
    depth_edge_term_->apply (*input_, features_, distance);
  }
  if (pairwise_term_)
    pairwise_term_ (*input_, features_, distance);
  if (params_.use_depth_edges || pairwise_term_)
    similarityFromDistance (distance, similarity);
  timings_.distances_ms = step.getTime();

  step.reset();
  medoid_shift_ = medoidShift (distance, similarity, scratch);
  medoid_shift_clusters_ = toPointIndices (medoid_shift_.labels);
  timings_.medoid_shift_ms = step.getTime();

  step.reset();
  agglomeration_ = agglomerateMinMaxCut (similarity,
                                         distance,
                                         medoid_shift_.labels,
                                         static_cast<int> (medoid_shift_.modes.size()),
                                         selection);
  clusters = toPointIndices (agglomeration_.labels);
  timings_.agglomeration_ms = step.getTime();
  timings_.total_ms = total.getTime();
  deinitCompute();
  return true;
}

template <typename PointT>
void
KeyframeClustering<PointT>::computeHistograms (HistogramMatrix& hists,
                                               const HistogramParameters& histogram)
{
  const std::size_t n = features_.size();
  hists = HistogramMatrix::Zero (static_cast<Eigen::Index> (n), histogram.size());
  const bool organized =
      input_->height > 1 && input_->width * input_->height == input_->size();
  if (!image_.empty() && image_.type() == CV_8UC3 && intrinsics_.valid())
    source_ = AppearanceSource::Image;
  else if (organized)
    source_ = AppearanceSource::OrganizedCloud;
  else
    source_ = AppearanceSource::PointColour;

  // World to camera: the viewpoint is the camera-to-world pose.
  const Eigen::Matrix3f world_to_camera =
      input_->sensor_orientation_.toRotationMatrix().transpose();
  const Eigen::Vector3f centre = input_->sensor_origin_.template head<3>();
  const int width = static_cast<int> (input_->width),
            height = static_cast<int> (input_->height);
  for (std::size_t i = 0; i < n; ++i) {
    const PointT& p = (*input_)[features_[i]];
    float* h = hists.row (static_cast<Eigen::Index> (i)).data();
    int counted = 0;
    if (source_ == AppearanceSource::Image) {
      const Eigen::Vector3f pc = world_to_camera * (p.getVector3fMap() - centre);
      if (pc.z() > 0.0f) {
        const double u = intrinsics_.fx * pc.x() / pc.z() + intrinsics_.cx;
        const double v = intrinsics_.fy * pc.y() / pc.z() + intrinsics_.cy;
        // Far outside the image: no pixel of the patch can be inside.
        if (std::abs (u) < 1e6 && std::abs (v) < 1e6)
          counted = accumulateImagePatch (image_,
                                          static_cast<int> (std::lround (u)),
                                          static_cast<int> (std::lround (v)),
                                          histogram,
                                          h);
      }
      if (counted == 0)
        ++patch_fallbacks_;
    }
    else if (source_ == AppearanceSource::OrganizedCloud) {
      const int idx = static_cast<int> (features_[i]);
      counted = accumulatePatch (
          idx % width,
          idx / width,
          width,
          height,
          histogram,
          [this,
           width] (int x, int y, std::uint8_t& r, std::uint8_t& g, std::uint8_t& b) {
            const PointT& q = (*input_)[static_cast<std::size_t> (y) * width + x];
            r = q.r;
            g = q.g;
            b = q.b;
          },
          h);
    }
    if (counted == 0)
      accumulateColour (p.r, p.g, p.b, histogram, h);
  }
  normalizeHistograms (hists);
}

template <typename PointT>
bool
KeyframeClustering<PointT>::segmentKeyframe (const Keyframe<PointT>& keyframe,
                                             const pcl::IndicesPtr& features,
                                             std::vector<pcl::PointIndices>& clusters)
{
  this->setInputCloud (keyframe.cloud);
  this->setIndices (features);
  if (!keyframe.image.empty())
    setImage (keyframe.image, keyframe.intrinsics);
  else
    clearImage();
  return extract (clusters);
}

template <typename PointT>
std::vector<pcl::PointIndices>
KeyframeClustering<PointT>::toPointIndices (const std::vector<int>& labels) const
{
  const int k =
      labels.empty() ? 0 : *std::max_element (labels.begin(), labels.end()) + 1;
  std::vector<pcl::PointIndices> out (static_cast<std::size_t> (k));
  for (std::size_t i = 0; i < labels.size(); ++i)
    out[static_cast<std::size_t> (labels[i])].indices.push_back (features_[i]);
  for (auto& c : out) {
    std::sort (c.indices.begin(), c.indices.end());
    c.header = input_->header;
  }
  std::sort (out.begin(),
             out.end(),
             [] (const pcl::PointIndices& a, const pcl::PointIndices& b) {
               if (a.indices.size() != b.indices.size())
                 return a.indices.size() > b.indices.size();
               return a.indices.front() < b.indices.front();
             });
  return out;
}

template <typename PointT>
std::vector<pcl::PointIndices>
KeyframeClustering<PointT>::getClustersAtLevel (std::size_t level) const
{
  if (agglomeration_.levels.empty())
    return {};
  return toPointIndices (agglomeration_.labelsAtLevel (
      std::min (level, agglomeration_.levels.size() - 1)));
}
} // namespace live_cluster
} // namespace pcl

#define PCL_INSTANTIATE_KeyframeClustering(T)                                          \
  template class pcl::live_cluster::KeyframeClustering<T>;
