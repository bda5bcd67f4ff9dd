/*
 * pcl_live_cluster - the one reader of a line of the CSV files the sequence
 * app writes (map_features.csv, keyframes/<stem>.csv, timings.csv,
 * trajectory.csv) and the evaluation, overlay and render code read back.
 */
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace pcl {
namespace live_cluster {
/** \brief The cells of one CSV line, split at commas. No quoting: no cell of
 * these files holds a comma. A trailing '\\r' (a file edited on Windows) is
 * dropped; empty cells, a trailing one included, are kept, so a row has as
 * many cells as commas + 1. */
inline std::vector<std::string>
splitCsvLine (const std::string& line)
{
  std::size_t end = line.size();
  if (end > 0 && line[end - 1] == '\r')
    --end;
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find (',', start);
    if (comma == std::string::npos || comma >= end) {
      cells.push_back (line.substr (start, end - start));
      return cells;
    }
    cells.push_back (line.substr (start, comma - start));
    start = comma + 1;
  }
}

/** \brief True when \a cell is one whole finite number (no trailing text, not
 * empty, not nan or inf); \a value is then that number. */
inline bool
parseCsvNumber (const std::string& cell, double& value)
{
  if (cell.empty())
    return false;
  char* end = nullptr;
  value = std::strtod (cell.c_str(), &end);
  return end == cell.c_str() + cell.size() && std::isfinite (value);
}
/** \brief True when \a cell is one whole unsigned decimal integer that fits in
 * 64 bits (a feature id: ids above 2^53 would lose digits as a double). */
inline bool
parseCsvId (const std::string& cell, std::uint64_t& value)
{
  if (cell.empty() || cell[0] < '0' || cell[0] > '9')
    return false;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull (cell.c_str(), &end, 10);
  if (errno == ERANGE || end != cell.c_str() + cell.size())
    return false;
  value = static_cast<std::uint64_t> (v);
  return true;
}

} // namespace live_cluster
} // namespace pcl
