/*
 * pcl_live_cluster - the programs' allocator policy.
 */
#pragma once

#if defined(__GLIBC__) || defined(__linux__)
#include <malloc.h>
#endif

namespace pcl_live_cluster_apps {
/** Keeps freed memory for reuse instead of returning it to the kernel. The
 * global stage builds a graph of several MiB and MCL's iterands after every
 * keyframe; returned to the kernel, each of their pages costs a fault when
 * touched again (on virtual machines several microseconds each: up to 100 ms
 * of a 20 ms graph build at 7 000 features). A process-wide policy, so the
 * programs set it, not the library. */
inline void
keepFreedMemory ()
{
#if defined(M_MMAP_THRESHOLD) && defined(M_TRIM_THRESHOLD)
  mallopt (M_MMAP_THRESHOLD, 32 << 20);
  mallopt (M_TRIM_THRESHOLD, 1 << 30);
#endif
}
} // namespace pcl_live_cluster_apps
