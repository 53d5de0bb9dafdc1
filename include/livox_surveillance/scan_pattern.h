// Livox scan-pattern tables (the official per-point firing directions) and the .npy reader for them.
#pragma once

#include <string>
#include <vector>

namespace livox_surveillance
{

/// A 2-D float32 array read from a NumPy .npy file, row-major.
struct NpyArray
{
  std::vector<float> values;
  size_t rows = 0;
  size_t cols = 0;
};

/// @brief Reads a little-endian float32 C-order .npy file of one or two dimensions.
/// Hand-written because none of the project's dependencies reads .npy; it accepts exactly
/// what NumPy's np.save writes for such arrays (format 1.0, 2.0 and 3.0 headers).
/// @throws std::runtime_error naming the file and the problem (missing, truncated, other dtype).
NpyArray loadNpyFloat32(const std::string& path);

/// Firing directions of a scan pattern, in firing order.
struct ScanPattern
{
  std::vector<float> azimuth;    ///< rad
  std::vector<float> elevation;  ///< rad
  double point_rate = 240000.0;  ///< points per second

  size_t size() const { return azimuth.size(); }
};

/// @brief Loads an official Livox pattern table given as one or more .npy parts (columns
/// azimuth, elevation in rad), concatenated in the given order.
ScanPattern loadScanPatternNpy(const std::vector<std::string>& parts, double point_rate);

}  // namespace livox_surveillance
