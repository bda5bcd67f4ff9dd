// libFuzzer target keyframe_pcd: see plc_fuzz::keyframePcd in fuzz_targets.h.
#include <pcl/console/print.h>

#include "fuzz_targets.h"

extern "C" int
LLVMFuzzerInitialize (int*, char***)
{
  pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
  return 0;
}

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  if (plc_fuzz::keyframePcd (data, size) < 0)
    __builtin_trap(); // accepted, but the result is invalid
  return 0;
}
