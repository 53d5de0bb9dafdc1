// False objects and weather points for the bad-weather scores (weather_evaluation.h).
#include "livox_surveillance/weather_evaluation.h"

#include <cmath>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

namespace livox_surveillance
{

ObjectCount countObjects(const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz,
                         const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth, double tolerance,
                         double per_metre, size_t min_size)
{
  ObjectCount out;
  std::vector<uint32_t> fg;
  for (size_t i = 0; i < n; ++i)
    if (labels[i])
      fg.push_back(static_cast<uint32_t>(i));
  if (fg.empty())
    return out;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(fg.size());
  for (size_t k = 0; k < fg.size(); ++k)
  {
    const uint8_t* p = data + static_cast<size_t>(fg[k]) * step;
    (*cloud)[k] = pcl::PointXYZ(readAt<float>(p, xyz.x), readAt<float>(p, xyz.y), readAt<float>(p, xyz.z));
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree(false);
  tree.setInputCloud(cloud);
  // Region growing over the tree (by hand: PCL's EuclideanClusterExtraction has one fixed tolerance,
  // the refinement's grows with range).
  std::vector<uint8_t> done(fg.size(), 0);
  std::vector<int> queue, idx;
  std::vector<float> d2;
  for (size_t seed = 0; seed < fg.size(); ++seed)
  {
    if (done[seed])
      continue;
    queue.assign(1, static_cast<int>(seed));
    done[seed] = 1;
    bool real = false;
    for (size_t q = 0; q < queue.size(); ++q)
    {
      const int k = queue[q];
      real = real || truth[fg[k]] == 1;
      const pcl::PointXYZ& p = (*cloud)[k];
      const double r = tolerance + per_metre * std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      tree.radiusSearch(k, r, idx, d2);
      for (int j : idx)
        if (!done[j])
        {
          done[j] = 1;
          queue.push_back(j);
        }
    }
    if (queue.size() >= min_size)
    {
      ++out.clusters;
      out.false_clusters += !real;
    }
  }
  return out;
}

void WeatherScore::add(const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz,
                       const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth,
                       const std::vector<uint8_t>& weather)
{
  ++frames;
  for (size_t i = 0; i < n; ++i)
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
  const ObjectCount c = countObjects(data, n, step, xyz, labels, truth);
  clusters += c.clusters;
  false_clusters += c.false_clusters;
}

}  // namespace livox_surveillance
