// Scores for bad weather (issue 11): point F1, false objects per frame, weather points labelled foreground.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "livox_surveillance/evaluation.h"
#include "livox_surveillance/point_buffer.h"

namespace livox_surveillance
{

/// Objects of one frame: Euclidean clusters of the points labelled foreground.
struct ObjectCount
{
  size_t clusters = 0;        ///< clusters of at least min_size points
  size_t false_clusters = 0;  ///< of which none holds a point of a true object
};

/// @brief Clusters the foreground (@p labels 1) of @p n points (float32 x y z at @p xyz, @p step
/// bytes apart) as the refinement does (PCL k-d tree; neighbours within tolerance + per_metre x
/// range of the point) and counts the clusters with no point whose @p truth is 1.
ObjectCount countObjects(const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz,
                         const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth,
                         double tolerance = 0.5, double per_metre = 0.02, size_t min_size = 3);

/// Totals over the scored frames of one run.
struct WeatherScore
{
  Confusion points;             ///< foreground against truth, weather points included as negatives
  uint64_t frames = 0;
  uint64_t clusters = 0, false_clusters = 0;
  uint64_t weather_points = 0;  ///< points marked as weather in the truth (gt_instance kWeatherInstance)
  uint64_t weather_foreground = 0;  ///< of which labelled foreground

  /// @brief Adds one frame: @p weather per point (1 = a weather return), @p truth 0 / 1 /
  /// kTruthUnknown (left out).
  void add(const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz, const std::vector<uint8_t>& labels,
           const std::vector<uint8_t>& truth, const std::vector<uint8_t>& weather);
  double falseObjectsPerFrame() const { return frames ? static_cast<double>(false_clusters) / frames : 0.0; }
  double weatherForegroundShare() const
  {
    return weather_points ? static_cast<double>(weather_foreground) / weather_points : 0.0;
  }
};

}  // namespace livox_surveillance
