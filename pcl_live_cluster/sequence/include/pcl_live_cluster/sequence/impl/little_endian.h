/*
 * pcl_live_cluster - little-endian field writing and (bounds-checked) reading
 * for the checkpoint formats: the one codec of the accumulator, association
 * map, cluster id and live pipeline states.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

namespace pcl {
namespace live_cluster {
namespace detail {
/** \brief Writes \a v (an integer or a double) little-endian to p[0, sizeof (T)). */
template <typename T>
void
storeLE (std::uint8_t* p, T v)
{
  std::uint64_t x = 0;
  if constexpr (std::is_floating_point_v<T>) {
    static_assert (sizeof (T) == 8, "doubles only");
    std::memcpy (&x, &v, 8);
  }
  else
    x = static_cast<std::uint64_t> (v);
  for (std::size_t i = 0; i < sizeof (T); ++i)
    p[i] = static_cast<std::uint8_t> (x >> (8 * i));
}

/** \brief Reads the little-endian \a T (an integer or a double) at p[0, sizeof (T)). */
template <typename T>
T
loadLE (const std::uint8_t* p)
{
  std::uint64_t x = 0;
  for (std::size_t i = 0; i < sizeof (T); ++i)
    x |= static_cast<std::uint64_t> (p[i]) << (8 * i);
  T v;
  if constexpr (std::is_floating_point_v<T>) {
    static_assert (sizeof (T) == 8, "doubles only");
    std::memcpy (&v, &x, 8);
  }
  else
    v = static_cast<T> (x);
  return v;
}

/** \brief Appends \a v (an integer or a double) little-endian to \a out. */
template <typename T>
void
putLE (std::vector<std::uint8_t>& out, T v)
{
  const std::size_t at = out.size();
  out.resize (at + sizeof (T));
  storeLE (out.data() + at, v);
}

/** \brief Reads a little-endian \a v at \a pos of data[0, size); false (and
 * \a pos unchanged) when it would read past the end. */
template <typename T>
bool
getLE (const std::uint8_t* data, std::size_t size, std::size_t& pos, T& v)
{
  if (pos > size || size - pos < sizeof (T))
    return false;
  v = loadLE<T> (data + pos);
  pos += sizeof (T);
  return true;
}
} // namespace detail
} // namespace live_cluster
} // namespace pcl
