// False objects and weather points for the bad-weather scores (weather_evaluation.h).
#include "livox_surveillance/weather_evaluation.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace livox_surveillance
{

ObjectCount countObjects(const std::vector<int32_t>& object_of_point, size_t objects,
                         const std::vector<uint8_t>& truth)
{
  if (object_of_point.size() != truth.size())
    throw std::invalid_argument("countObjects: " + std::to_string(object_of_point.size()) + " object ids for " +
                                std::to_string(truth.size()) + " points");
  std::vector<uint8_t> real(objects, 0);
  for (size_t i = 0; i < object_of_point.size(); ++i)
  {
    const int32_t o = object_of_point[i];
    if (o < 0)
      continue;
    if (static_cast<size_t>(o) >= objects)
      throw std::invalid_argument("countObjects: object id " + std::to_string(o) + " of point " + std::to_string(i) +
                                  " is not below the object count " + std::to_string(objects));
    real[o] |= truth[i] == 1;
  }
  ObjectCount out;
  out.clusters = objects;
  for (uint8_t r : real)
    out.false_clusters += !r;
  return out;
}

ObjectCount countObjects(const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz,
                         const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth,
                         const RefinementConfig& refinement)
{
  std::vector<uint32_t> fg;
  std::vector<float> range(n, 0.f);
  for (size_t i = 0; i < n; ++i)
    if (labels[i])
    {
      const uint8_t* p = data + i * step;
      const float x = readAt<float>(p, xyz.x), y = readAt<float>(p, xyz.y), z = readAt<float>(p, xyz.z);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        continue;
      fg.push_back(static_cast<uint32_t>(i));
      range[i] = std::sqrt(x * x + y * y + z * z);
    }
  std::vector<int32_t> cluster_of;
  const size_t objects = clusterPoints(refinement, fg, range, data, step, xyz, &cluster_of);
  std::vector<int32_t> object_of_point(n, -1);
  for (size_t j = 0; j < fg.size(); ++j)
    object_of_point[fg[j]] = cluster_of[j];
  return countObjects(object_of_point, objects, truth);
}

void WeatherScore::addPoints(const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth,
                             const std::vector<uint8_t>& weather)
{
  ++frames;
  for (size_t i = 0; i < truth.size(); ++i)
  {
    if (truth[i] == kTruthUnknown)
      continue;
    points.add(labels[i] != 0, truth[i] == 1);
    if (weather[i])
    {
      ++weather_points;
      weather_foreground += labels[i] != 0;
    }
  }
}

void WeatherScore::add(const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth,
                       const std::vector<uint8_t>& weather, const std::vector<int32_t>& object_of_point,
                       size_t objects)
{
  addPoints(labels, truth, weather);
  const ObjectCount c = countObjects(object_of_point, objects, truth);
  clusters += c.clusters;
  false_clusters += c.false_clusters;
}

void WeatherScore::add(const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz,
                       const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth,
                       const std::vector<uint8_t>& weather, const RefinementConfig& refinement)
{
  addPoints(labels, truth, weather);
  const ObjectCount c = countObjects(data, n, step, xyz, labels, truth, refinement);
  clusters += c.clusters;
  false_clusters += c.false_clusters;
}

}  // namespace livox_surveillance
