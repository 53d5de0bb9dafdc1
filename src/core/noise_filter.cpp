// The segmenter's noise filters: DROR among the foreground candidates (PCL's FLANN k-d tree), the
// volume test (judged here on a sample, decided per object by the refinement) and the per-cell
// temporal persistence of foreground; see noise_filter.h and README "Weather".
//
// Why DROR runs on the foreground candidates only: a k-d tree over all 24,000 points of a frame
// costs milliseconds, over the few hundred candidates a fraction of one, and what must be judged
// is only whether a candidate has other candidates near it: a mid-air drop is alone, a person
// is not. The radius grows with range as the frame's point spacing does (Charron et al. 2018).
#include "livox_surveillance/noise_filter.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

namespace livox_surveillance
{

std::string NoiseFilterConfig::validate() const
{
  std::ostringstream e;
  auto bad = [](double v, double lo, double hi) { return !std::isfinite(v) || v < lo || v > hi; };
  if (tag_drop_spatial < 0 || tag_drop_spatial > 7)
    e << "tag_drop_spatial must be a mask of levels in [0, 7] (1 high, 2 moderate, 4 low), got " << tag_drop_spatial;
  else if (tag_drop_intensity < 0 || tag_drop_intensity > 7)
    e << "tag_drop_intensity must be a mask of levels in [0, 7] (1 high, 2 moderate, 4 low), got "
      << tag_drop_intensity;
  else if (bad(dror_alpha, 1e-5, 0.5))
    e << "dror_alpha must be in [1e-5, 0.5] rad, got " << dror_alpha;
  else if (bad(dror_beta, 0.1, 100.0))
    e << "dror_beta must be in [0.1, 100], got " << dror_beta;
  else if (bad(dror_min_radius, 0.001, 10.0))
    e << "dror_min_radius must be in [0.001, 10] m, got " << dror_min_radius;
  else if (dror_min_neighbours < 1 || dror_min_neighbours > 100)
    e << "dror_min_neighbours must be in [1, 100], got " << dror_min_neighbours;
  else if (bad(volume_radius, 0.01, 10.0))
    e << "volume_radius must be in [0.01, 10] m, got " << volume_radius;
  else if (bad(volume_thickness, 0.0, 10.0))
    e << "volume_thickness must be in [0, 10] m, got " << volume_thickness;
  else if (volume_min_neighbours < 3 || volume_min_neighbours > 1000)
    e << "volume_min_neighbours must be in [3, 1000], got " << volume_min_neighbours;
  else if (bad(volume_object_share, 0.0, 1.0))
    e << "volume_object_share must be in [0, 1], got " << volume_object_share;
  else if (volume_stride < 1 || volume_stride > 1000)
    e << "volume_stride must be in [1, 1000], got " << volume_stride;
  else if (persistence_cell < 1 || persistence_cell > 64)
    e << "persistence_cell must be in [1, 64] px, got " << persistence_cell;
  else if (bad(persistence_time, 0.001, 10.0))
    e << "persistence_time must be in [0.001, 10] s, got " << persistence_time;
  else if (bad(persistence_depth, 0.0, 100.0))
    e << "persistence_depth must be in [0, 100] m, got " << persistence_depth;
  else if (bad(visibility_warn, 0.0, 1.0))
    e << "visibility_warn must be in [0, 1], got " << visibility_warn;
  return e.str();
}

NoiseFilter::NoiseFilter(int width, int height) : width_(width), height_(height) {}

void NoiseFilter::reset()
{
  memory_.clear();
  cell_ = 0;
}

size_t NoiseFilter::apply(const NoiseFilterConfig& config, const std::vector<int32_t>& pixel_of_point,
                          const std::vector<float>& range, const uint8_t* data, uint32_t step, const XyzOffsets& xyz,
                          const std::vector<uint8_t>& labels, double stamp, std::vector<uint8_t>* noise)
{
  const size_t n = pixel_of_point.size();
  noise->assign(n, 0);
  candidates_.clear();
  for (size_t i = 0; i < n; ++i)
    if (pixel_of_point[i] >= 0 && labels[i])
      candidates_.push_back(static_cast<uint32_t>(i));
  size_t marked = 0;
  if ((config.dror || config.volume) && !candidates_.empty())
  {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->resize(candidates_.size());
    for (size_t k = 0; k < candidates_.size(); ++k)
    {
      const uint8_t* p = data + static_cast<size_t>(candidates_[k]) * step;
      (*cloud)[k] = pcl::PointXYZ(readAt<float>(p, xyz.x), readAt<float>(p, xyz.y), readAt<float>(p, xyz.z));
    }
    pcl::KdTreeFLANN<pcl::PointXYZ> tree(false);
    tree.setInputCloud(cloud);
    std::vector<int> idx;
    std::vector<float> d2;
    const unsigned int need = static_cast<unsigned int>(config.dror_min_neighbours) + 1;  // itself included
    for (size_t k = 0; config.dror && k < candidates_.size(); ++k)
    {
      const double r = std::max(config.dror_min_radius, config.dror_beta * config.dror_alpha * range[candidates_[k]]);
      if (static_cast<unsigned int>(tree.radiusSearch(static_cast<int>(k), r, idx, d2, need)) < need)
      {
        (*noise)[candidates_[k]] = kNoiseRemoved;
        ++marked;
      }
    }
    // Volume test: the spread of the neighbourhood across its flattest direction. A surface (a
    // person, a car) is thin there (range noise, body curvature); a dust or spray cloud is not.
    const double thick2 = config.volume_thickness * config.volume_thickness;
    // Every volume_stride-th candidate only (by hand: a plain stride over the candidates, which lie
    // in scan order, so the sample spreads over every object): the refinement decides per object
    // from the share of its judged points, and the radius searches are most of the filters' cost.
    const size_t stride = static_cast<size_t>(config.volume_stride);
    for (size_t k = 0; config.volume && k < candidates_.size(); k += stride)
    {
      if ((*noise)[candidates_[k]])
        continue;
      const int found = tree.radiusSearch(static_cast<int>(k), config.volume_radius, idx, d2, 32);
      if (found < config.volume_min_neighbours)
        continue;
      Eigen::Vector3f mean = Eigen::Vector3f::Zero();
      for (int j : idx)
        mean += (*cloud)[j].getVector3fMap();
      mean /= static_cast<float>(found);
      Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
      for (int j : idx)
      {
        const Eigen::Vector3f d = (*cloud)[j].getVector3fMap() - mean;
        cov += d * d.transpose();
      }
      cov /= static_cast<float>(found);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig;
      eig.computeDirect(cov, Eigen::EigenvaluesOnly);
      // Both outcomes are recorded: the refinement takes the share of the judged points per object.
      (*noise)[candidates_[k]] = eig.eigenvalues()(0) > thick2 ? kNoiseThick : kNoiseSurface;
    }
    // (Judged and removed point by point, the test left a cloud's thin rim as fragments: dust F1
    // 0.715 and 2.9 false objects per frame on the courtyard; a second pass for the rim gained
    // only 0.03 F1 for 0.3 more false objects. Judged per object by the refinement: 0.906 and
    // 0.33; README "Weather".)
  }
  if (config.persistence)
  {
    if (cell_ != config.persistence_cell || memory_.empty())
    {
      cell_ = config.persistence_cell;
      cells_x_ = (width_ + cell_ - 1) / cell_;
      cells_y_ = (height_ + cell_ - 1) / cell_;
      memory_.assign(static_cast<size_t>(cells_x_) * cells_y_, Memory());
    }
    const float depth = static_cast<float>(config.persistence_depth);
    for (uint32_t i : candidates_)
    {
      if ((*noise)[i] == kNoiseRemoved || (*noise)[i] == kNoiseThick)
        continue;
      const int cx = (pixel_of_point[i] % width_) / cell_, cy = (pixel_of_point[i] / width_) / cell_;
      bool seen = false;
      for (int y = std::max(0, cy - 1); y <= std::min(cells_y_ - 1, cy + 1) && !seen; ++y)
        for (int x = std::max(0, cx - 1); x <= std::min(cells_x_ - 1, cx + 1) && !seen; ++x)
        {
          const Memory& m = memory_[static_cast<size_t>(y) * cells_x_ + x];
          seen = m.time < stamp && m.time >= stamp - config.persistence_time && range[i] >= m.near - depth &&
                 range[i] <= m.far + depth;
        }
      if (!seen)
      {
        (*noise)[i] = kNoiseRemoved;
        ++marked;
      }
    }
    // Remember every candidate of this frame, filtered or not: a new object is confirmed by its
    // second frame, a drop is not (its cell stays empty next frame).
    for (uint32_t i : candidates_)
    {
      const int cx = (pixel_of_point[i] % width_) / cell_, cy = (pixel_of_point[i] / width_) / cell_;
      Memory& m = memory_[static_cast<size_t>(cy) * cells_x_ + cx];
      if (m.time != stamp)
      {
        m.time = stamp;
        m.near = m.far = range[i];
      }
      else
      {
        m.near = std::min(m.near, range[i]);
        m.far = std::max(m.far, range[i]);
      }
    }
  }
  return marked;
}

}  // namespace livox_surveillance
