/*
 * pcl_live_cluster - the front end's error convention in one place (not
 * installed): a PCL_ERROR prefixed with the method, and the message for the
 * caller's optional std::string* error.
 */
#pragma once

#include <pcl/console/print.h>

#include <string>

namespace pcl {
namespace live_cluster {
namespace detail {
/** PCL_ERROR "[pcl::live_cluster::METHOD] MESSAGE", *error = MESSAGE; false. */
inline bool
fail (std::string* error, const char* method, const std::string& message)
{
  PCL_ERROR ("[pcl::live_cluster::%s] %s\n", method, message.c_str());
  if (error)
    *error = message;
  return false;
}
} // namespace detail
} // namespace live_cluster
} // namespace pcl
