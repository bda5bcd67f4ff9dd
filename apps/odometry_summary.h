/*
 * The odometry's line of a program's summary, shared by pcl_live_cluster_sequence
 * and pcl_live_cluster_live.
 */
#pragma once

#include <pcl/console/print.h>

#include <pcl_live_cluster/frontend/rgbd_keyframe_source.h>
#include <pcl_live_cluster/frontend/rgbd_odometry.h>

#include <vector>

namespace plc_apps {
/** The odometry's line of the summary: frames tracked, refused and
 * re-anchored, and the ATE where the sequence has poses. */
inline void
printOdometry (const pcl::live_cluster::RgbdKeyframeSource* rgbd)
{
  namespace plc = pcl::live_cluster;
  using pcl::console::print_info;
  using pcl::console::print_value;
  if (!rgbd || !rgbd->odometry())
    return;
  const plc::RgbdOdometry& odometry = *rgbd->odometry();
  print_info ("Odometry: ");
  print_value ("%zu", odometry.framesTracked() - odometry.framesRefused());
  print_info (" frames tracked, ");
  print_value ("%zu", odometry.framesRefused());
  print_info (" refused (skipped%s%s), ",
              odometry.framesRefused() ? "; last: " : "",
              odometry.framesRefused() ? rgbd->lastRefusal().c_str() : "");
  print_value ("%zu", odometry.framesReanchored());
  print_info (" re-anchored, %zu odometry keyframes", odometry.keyframes());
  std::vector<Eigen::Isometry3d> estimated, truth;
  for (const auto& e : rgbd->trajectory())
    if (e.has_truth) {
      estimated.push_back (e.pose);
      truth.push_back (e.truth);
    }
  if (estimated.size() >= 3 && estimated.size() == rgbd->trajectory().size()) {
    double worst = 0.0;
    const double ate = plc::absoluteTrajectoryError (estimated, truth, &worst);
    print_info ("; ATE against the sequence's poses ");
    print_value ("%.2f", 100.0 * ate);
    print_info (
        " cm RMSE (max %.2f cm) over %zu frames", 100.0 * worst, estimated.size());
  }
  print_info ("\n");
}
} // namespace plc_apps
