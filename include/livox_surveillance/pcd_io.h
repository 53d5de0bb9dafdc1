// Reading PCD files (ASCII and binary) into a core PointBuffer, tolerant of real-world headers.
#pragma once

#include <string>

#include "livox_surveillance/point_buffer.h"

namespace livox_surveillance
{

/// @brief Reads an ASCII or binary PCD file (v0.5 - v0.7) with its fields as they are.
/// Hand-written instead of pcl::io::loadPCDFile because real Livox files carry headers that PCL
/// refuses: the mlcc Mid-100 scene says WIDTH 0 HEIGHT 0 but POINTS 240887, and PCL 1.13 then loads
/// no points at all. This reader trusts POINTS when WIDTH x HEIGHT is 0 (and checks that the data
/// block really holds that many points). binary_compressed is not supported (clear error).
/// @throws std::runtime_error naming the file and the problem.
PointBuffer loadPcd(const std::string& path);

}  // namespace livox_surveillance
