/*
 * pcl_live_cluster - parameters of DepthEdgeTerm, the pairwise term of dense
 * (organized RGB-D) keyframes. The project's extension of Angeli & Davison,
 * BMVC 2010, section 2.1 (Eq. 2): the paper has no such term, so none of
 * these values is the paper's; each was chosen on the 45 mOSD learn scenes
 * (and, where stated, 40 synthetic hard tabletops), see DepthEdgeTerm's setters.
 */
#pragma once

namespace pcl {
namespace live_cluster {
/** \brief Parameters of DepthEdgeTerm (each setter of DepthEdgeTerm documents
 * its field at length). Depths are camera-frame z; fractions are of that depth. */
struct DepthEdgeTermParameters {
  /** Distance added to D of a cut pair (default 10, unitless like D). */
  float penalty = 10.0f;
  /** Spacing of the samples along a segment (default 5, pixels). */
  float sample_step = 5.0f;
  /** Largest number of samples per segment (default 48). */
  int max_samples = 48;
  /** How far behind the chord a sample may lie (default 0.005, fraction of
   * depth: 5 mm at 1 m). */
  float fold_tolerance = 0.005f;
  /** Largest depth change between consecutive samples (default 0.04, fraction
   * of depth; 0: off). */
  float depth_jump_ratio = 0.04f;
  /** Where the far side of a jump must lie for it to cut (default -1,
   * fraction of depth behind the chord: every jump cuts). */
  float jump_chord_tolerance = -1.0f;
  /** Samples without depth a segment may have before the pair is cut (default 5). */
  int max_invalid_samples = 5;
  /** Longest segment tested (default 0, pixels: all pairs). */
  float max_pixel_distance = 0.0f;
  /** Whether one-pixel holes between two samples of one surface are filled
   * (default true). */
  bool fill_holes = true;
  /** How far two opposite neighbours of a hole may differ for it to be filled
   * (default 0.02, fraction of depth). */
  float fill_agreement = 0.02f;
  /** Whether depth takes the median of its 3x3 window first (default false). */
  bool smooth_depth = false;
  /** Concavity test between the two features of a pair (default 0, degrees: off). */
  float concavity_angle = 0.0f;
  /** Tolerance of the occluder bridging (default 10, degrees; 0: off). */
  float occluder_bridge_angle = 10.0f;
  /** How far behind the chord the far side of a jump may lie for the bridging
   * to exempt it (default 0.002, fraction of depth). */
  float occluder_chord_tolerance = 0.002f;
  /** Half-size of a feature's normal window (default 5, pixels: 11 x 11). */
  int normal_radius = 5;
  /** How the fold tolerance follows the frame's depth noise (default 4,
   * multiple of the noise as a fraction of depth; 0: off). */
  float fold_noise_factor = 4.0f;
  /** Extends the occluder bridging to convex pairs (default 0, degrees: off). */
  float convex_bridge_angle = 0.0f;
  /** Features on one large plane (a table seen whole, a floor, a wall) are
   * never cut from each other: the share of a feature's same-depth window
   * that must lie on the plane (default 0.9, chosen on the even mOSD learn
   * scenes with walls; 0: off; DepthEdgeTerm::setPlaneJoinFraction). */
  float plane_join_fraction = 0.9f;
};
} // namespace live_cluster
} // namespace pcl
