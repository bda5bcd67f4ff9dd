// Explicit instantiations of LiveClustering (other point types: define
// PCL_NO_PRECOMPILE before including the header) and its thread priority.
#include <pcl_live_cluster/keyframe/impl/keyframe_clustering.hpp>
#include <pcl_live_cluster/sequence/impl/feature_association.hpp>
#include <pcl_live_cluster/sequence/impl/live_clustering.hpp>
#include <pcl_live_cluster/sequence/live_clustering.h>
#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace pcl {
namespace live_cluster {
namespace detail {
bool
yieldToForegroundThreads ()
{
#if defined(__linux__)
  // On Linux each thread has its own nice value (setpriority (2)).
  const auto tid = static_cast<id_t> (syscall (SYS_gettid));
  return setpriority (PRIO_PROCESS, tid, 19) == 0;
#else
  return false;
#endif
}
} // namespace detail
} // namespace live_cluster
} // namespace pcl

PCL_INSTANTIATE_LiveClustering (pcl::PointXYZRGB)
    PCL_INSTANTIATE_LiveClustering (pcl::PointXYZRGBA)
        PCL_INSTANTIATE_LiveClustering (pcl::PointXYZRGBL)
