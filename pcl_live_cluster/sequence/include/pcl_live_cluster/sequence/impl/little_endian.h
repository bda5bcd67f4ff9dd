/*
 * pcl_live_cluster - little-endian field writing and bounds-checked reading
 * for the checkpoint formats.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

namespace pcl
{
namespace live_cluster
{
namespace detail
{
/** \brief Appends \a v (an integer or a double) little-endian to \a out. */
template <typename T> void
putLE (std::vector<std::uint8_t>& out, T v)
{
  std::uint64_t x = 0;
  if constexpr (std::is_floating_point_v<T>)
  {
    static_assert (sizeof (T) == 8, "doubles only");
    std::memcpy (&x, &v, 8);
  }
  else
    x = static_cast<std::uint64_t> (v);
  for (std::size_t i = 0; i < sizeof (T); ++i)
    out.push_back (static_cast<std::uint8_t> (x >> (8 * i)));
}

/** \brief Reads a little-endian \a v at \a pos of data[0, size); false (and
  * \a pos unchanged) when it would read past the end. */
template <typename T> bool
getLE (const std::uint8_t* data, std::size_t size, std::size_t& pos, T& v)
{
  if (pos > size || size - pos < sizeof (T))
    return false;
  std::uint64_t x = 0;
  for (std::size_t i = 0; i < sizeof (T); ++i)
    x |= static_cast<std::uint64_t> (data[pos + i]) << (8 * i);
  if constexpr (std::is_floating_point_v<T>)
    std::memcpy (&v, &x, 8);
  else
    v = static_cast<T> (x);
  pos += sizeof (T);
  return true;
}
} // namespace detail
} // namespace live_cluster
} // namespace pcl
