// Scores for bad weather (issue 11): point F1, false objects per frame, weather points labelled foreground.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "livox_surveillance/evaluation.h"
#include "livox_surveillance/point_buffer.h"
#include "livox_surveillance/spatial_refinement.h"

namespace livox_surveillance
{

/// Objects of one frame: the refinement's kept clusters (what the segmenter reports and publishes
/// as SegmentationResult::refinement.clusters).
struct ObjectCount
{
  size_t clusters = 0;        ///< objects
  size_t false_clusters = 0;  ///< of which none holds a point of a true object
};

/// @brief Counts the objects given per point (@p object_of_point: 0 .. @p objects - 1, -1 for no
/// object; BackgroundSegmenter::lastClusters()) and those of them holding no point whose @p truth
/// is 1. @throws std::invalid_argument when the sizes differ or an id is out of range.
ObjectCount countObjects(const std::vector<int32_t>& object_of_point, size_t objects,
                         const std::vector<uint8_t>& truth);

/// @brief For labelled clouds without the segmenter at hand (recorded bags): clusters the
/// foreground (@p labels 1) of @p n points (float32 x y z at @p xyz, @p step bytes apart) with the
/// refinement's own clustering (clusterPoints(), @p refinement's tolerance and minimum size) and
/// counts as countObjects() above. The final foreground is what the refinement kept, so this gives
/// its objects up to the placement of the octree's leaf grid (anchored at the cloud's bounding box).
ObjectCount countObjects(const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz,
                         const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth,
                         const RefinementConfig& refinement = RefinementConfig());

/// Totals over the scored frames of one run.
struct WeatherScore
{
  Confusion points;             ///< foreground against truth, weather points included as negatives
  uint64_t frames = 0;
  uint64_t clusters = 0, false_clusters = 0;
  uint64_t weather_points = 0;  ///< points marked as weather in the truth (gt_instance kWeatherInstance)
  uint64_t weather_foreground = 0;  ///< of which labelled foreground

  /// @brief Adds one frame: @p weather per point (1 = a weather return), @p truth 0 / 1 /
  /// kTruthUnknown (left out); the objects are @p object_of_point / @p objects (the segmenter's
  /// lastClusters() and refinement.clusters).
  void add(const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth, const std::vector<uint8_t>& weather,
           const std::vector<int32_t>& object_of_point, size_t objects);
  /// @brief The same for a labelled cloud: objects re-clustered with @p refinement (countObjects()).
  void add(const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz, const std::vector<uint8_t>& labels,
           const std::vector<uint8_t>& truth, const std::vector<uint8_t>& weather,
           const RefinementConfig& refinement = RefinementConfig());
  double falseObjectsPerFrame() const { return frames ? static_cast<double>(false_clusters) / frames : 0.0; }
  double weatherForegroundShare() const
  {
    return weather_points ? static_cast<double>(weather_foreground) / weather_points : 0.0;
  }

private:
  void addPoints(const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth,
                 const std::vector<uint8_t>& weather);
};

}  // namespace livox_surveillance
