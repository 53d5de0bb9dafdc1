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

#include "range_check.h"

namespace livox_surveillance
{
using validation::outOfRange;

std::string NoiseFilterConfig::validate() const
{
  std::ostringstream e;
  if (tag_drop_spatial < 0 || tag_drop_spatial > 7)
    e << "tag_drop_spatial must be a mask of levels in [0, 7] (1 high, 2 moderate, 4 low), got " << tag_drop_spatial;
  else if (tag_drop_intensity < 0 || tag_drop_intensity > 7)
    e << "tag_drop_intensity must be a mask of levels in [0, 7] (1 high, 2 moderate, 4 low), got "
      << tag_drop_intensity;
  else if (outOfRange(dror_alpha, 1e-5, 0.5))
    e << "dror_alpha must be in [1e-5, 0.5] rad, got " << dror_alpha;
  else if (outOfRange(dror_beta, 0.1, 100.0))
    e << "dror_beta must be in [0.1, 100], got " << dror_beta;
  else if (outOfRange(dror_min_radius, 0.001, 10.0))
    e << "dror_min_radius must be in [0.001, 10] m, got " << dror_min_radius;
  else if (dror_min_neighbours < 1 || dror_min_neighbours > 100)
    e << "dror_min_neighbours must be in [1, 100], got " << dror_min_neighbours;
  else if (outOfRange(volume_radius, 0.01, 10.0))
    e << "volume_radius must be in [0.01, 10] m, got " << volume_radius;
  else if (outOfRange(volume_thickness, 0.0, 10.0))
    e << "volume_thickness must be in [0, 10] m, got " << volume_thickness;
  else if (volume_min_neighbours < 3 || volume_min_neighbours > 1000)
    e << "volume_min_neighbours must be in [3, 1000], got " << volume_min_neighbours;
  else if (outOfRange(volume_object_share, 0.0, 1.0))
    e << "volume_object_share must be in [0, 1], got " << volume_object_share;
  else if (volume_core_neighbours < 0 || volume_core_neighbours > 1000)
    e << "volume_core_neighbours must be in [0, 1000] (0: off), got " << volume_core_neighbours;
  else if (volume_stride < 1 || volume_stride > 1000)
    e << "volume_stride must be in [1, 1000], got " << volume_stride;
  else if (persistence_cell < 1 || persistence_cell > 64)
    e << "persistence_cell must be in [1, 64] px, got " << persistence_cell;
  else if (outOfRange(persistence_time, 0.001, 10.0))
    e << "persistence_time must be in [0.001, 10] s, got " << persistence_time;
  else if (outOfRange(persistence_depth, 0.0, 100.0))
    e << "persistence_depth must be in [0, 100] m, got " << persistence_depth;
  else if (outOfRange(visibility_warn, 0.0, 1.0))
    e << "visibility_warn must be in [0, 1], got " << visibility_warn;
  return e.str();
}

namespace
{
constexpr int kGridCell = 8;      // px per side of a cell of the candidates' grid
constexpr int kVolumeNearest = 32;  // the volume test's neighbourhood: the nearest 32 within volume_radius
constexpr int kVolumeSpheres = 4;   // the volume test's search spheres: volume_radius / 8, / 4, / 2, and itself
constexpr int kMarginPx = 2;      // window margin: the pixel a direction falls in (1) and float rounding (1)

// Whether the volume test judges point @p i of the frame, one in @p stride (by hand: a
// multiplicative hash of the point's index, Knuth's 2654435761). The sample is a property of the
// point, not of its place among the candidates: it was every stride-th candidate, so a point
// relabelled anywhere earlier in the frame (a leaf the sway match explained) shifted the sample
// of every object after it, and on the courtyard's dust (seed 1) that flipped the per-object
// decision of whole dust clouds in single frames (F1 0.894; every candidate judged: 0.905).
inline bool volumeSample(uint32_t i, size_t stride)
{
  return stride <= 1 || ((static_cast<uint32_t>(i * 2654435761u) >> 16) % stride) == 0;
}

// The squared distance as FLANN's L2_Simple<float> adds it up (x, y, z in order, in float), so a
// neighbour exactly at the radius is decided the same way by the grid and by the k-d tree.
inline float squaredDistance(float ax, float ay, float az, float bx, float by, float bz)
{
  const float dx = ax - bx, dy = ay - by, dz = az - bz;
  float s = 0.f;
  s += dx * dx;
  s += dy * dy;
  s += dz * dz;
  return s;
}

// The volume test's judgement of one neighbourhood of @p n points (@p at(j) the j-th), for both
// neighbour searches: inside a volume when its spread across its flattest direction (the smallest
// eigenvalue of the covariance) is above @p thick2 (squared metres).
template <typename PointAt>
bool insideVolume(int n, const PointAt& at, double thick2)
{
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  for (int j = 0; j < n; ++j)
    mean += at(j);
  mean /= static_cast<float>(n);
  Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
  for (int j = 0; j < n; ++j)
  {
    const Eigen::Vector3f d = at(j) - mean;
    cov += d * d.transpose();
  }
  cov /= static_cast<float>(n);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig;
  eig.computeDirect(cov, Eigen::EigenvaluesOnly);
  return eig.eigenvalues()(0) > thick2;
}
}  // namespace

NoiseFilter::NoiseFilter(const LatticeSpec& lattice)
  : width_(lattice.width)
  , height_(lattice.height)
  , az_max_(lattice.azimuth_max)
  , el_max_(lattice.elevation_max)
  , az_scale_(lattice.width / (lattice.azimuth_max - lattice.azimuth_min))
  , el_scale_(lattice.height / (lattice.elevation_max - lattice.elevation_min))
  , wraps_(lattice.azimuth_max - lattice.azimuth_min > 2.0 * M_PI - 2.0 / (lattice.width / (lattice.azimuth_max - lattice.azimuth_min)))
  , grid_x_((lattice.width + kGridCell - 1) / kGridCell)
  , grid_y_((lattice.height + kGridCell - 1) / kGridCell)
  , grid_begin_(static_cast<size_t>(grid_x_) * grid_y_ + 1, 0)
{
}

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
    marked = config.kdtree_reference ? kdtreeTests(config, range, data, step, xyz, noise)
                                     : gridTests(config, pixel_of_point, range, data, step, xyz, noise);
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

size_t NoiseFilter::kdtreeTests(const NoiseFilterConfig& config, const std::vector<float>& range, const uint8_t* data,
                                uint32_t step, const XyzOffsets& xyz, std::vector<uint8_t>* noise)
{
  size_t marked = 0;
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
  // One candidate in volume_stride only (volumeSample()): the refinement decides per object from
  // the share of its judged points, and the radius searches are most of the filters' cost.
  const size_t stride = static_cast<size_t>(config.volume_stride);
  for (size_t k = 0; config.volume && k < candidates_.size(); ++k)
  {
    if ((*noise)[candidates_[k]] || !volumeSample(candidates_[k], stride))
      continue;
    const int found = tree.radiusSearch(static_cast<int>(k), config.volume_radius, idx, d2, kVolumeNearest);
    if (found < config.volume_min_neighbours)
      continue;
    const auto at = [&](int j) -> Eigen::Vector3f { return (*cloud)[idx[j]].getVector3fMap(); };
    // Both outcomes are recorded: the refinement takes the share of the judged points per object.
    (*noise)[candidates_[k]] = insideVolume(found, at, thick2) ? kNoiseThick : kNoiseSurface;
  }
  // (Judged and removed point by point, the test left a cloud's thin rim as fragments: dust F1
  // 0.715 and 2.9 false objects per frame on the courtyard; a second pass for the rim gained
  // only 0.03 F1 for 0.3 more false objects. Judged per object by the refinement: 0.906 and
  // 0.33; README "Weather".)

  return marked;
}

void NoiseFilter::window(uint32_t k, double radius, int* cy0, int* cy1, int* cx0, int* cx1) const
{
  // A point q within radius r of a candidate p at range d > r is seen within the angle
  // t = asin(r / d) of p's direction. Its elevation then differs by at most t, and by the haversine
  // formula, hav(t) = hav(d_el) + cos(el_p) cos(el_q) hav(d_az), its azimuth by at most
  // 2 asin(sqrt(hav(t) / (cos(el_p) cos(el_q)))), with |el_q| <= |el_p| + t. The window is
  // widened by kMarginPx for the pixel a direction falls in and for float rounding; a window
  // larger than needed only costs time (every point in it is tested by its distance).
  const int row = cand_row_[k], col = cand_col_[k];
  const double d = range_of_[k];
  *cy0 = 0, *cy1 = grid_y_ - 1, *cx0 = 0, *cx1 = grid_x_ - 1;
  if (!(radius < d))
    return;  // the sphere holds the sensor: any direction
  const double t = std::asin(radius / d);
  const int dr = static_cast<int>(std::ceil(t * el_scale_)) + kMarginPx;
  *cy0 = std::max(0, row - dr) / kGridCell;
  *cy1 = std::min(height_ - 1, row + dr) / kGridCell;
  // |elevation| of p at most that of its row's farther border (with the margin); |.| is convex.
  const double e_top = el_max_ - (row - kMarginPx) / el_scale_, e_bottom = el_max_ - (row + 1 + kMarginPx) / el_scale_;
  const double el_p = std::max(std::fabs(e_top), std::fabs(e_bottom)), el_q = el_p + t;
  if (el_q >= 0.5 * M_PI)
    return;
  const double s = std::sin(0.5 * t);
  const double hav = s * s / (std::cos(el_p) * std::cos(el_q));
  if (hav >= 1.0)
    return;
  const int dc = static_cast<int>(std::ceil(2.0 * std::asin(std::sqrt(hav)) * az_scale_)) + kMarginPx;
  if (wraps_ && (col - dc < 0 || col + dc >= width_))
    return;  // across the seam of a 360 deg lattice: every column (a superset, simply)
  *cx0 = std::max(0, col - dc) / kGridCell;
  *cx1 = std::min(width_ - 1, col + dc) / kGridCell;
}

size_t NoiseFilter::gridTests(const NoiseFilterConfig& config, const std::vector<int32_t>& pixel_of_point,
                              const std::vector<float>& range, const uint8_t* data, uint32_t step,
                              const XyzOffsets& xyz, std::vector<uint8_t>* noise)
{
  // by hand: a neighbour search in the lattice instead of a k-d tree. The candidates are a few
  // hundred to a few thousand points, sparse in a 600 x 660 lattice, and the lattice already is
  // a spatial index: the candidates within r of one at range d lie in a small window of pixels
  // around it (window()). Bucketing them into kGridCell-px cells is one counting sort; DROR then
  // counts neighbours only up to dror_min_neighbours + 1 and stops (FLANN, through PCL, keeps the
  // nearest max_nn, allocates per query and needs its tree built each frame; nanoflann, whose
  // radius search can stop at a count, is not a Debian package). Same marks as kdtreeTests(): a
  // neighbour counts when its squared distance, added up as FLANN does, is below r^2 in float.
  const size_t m = candidates_.size();
  const size_t cells = static_cast<size_t>(grid_x_) * grid_y_;
  std::fill(grid_begin_.begin(), grid_begin_.end(), 0u);
  cand_row_.resize(m);
  cand_col_.resize(m);
  cand_slot_.resize(m);
  range_of_.resize(m);
  for (size_t k = 0; k < m; ++k)
  {
    const int32_t p = pixel_of_point[candidates_[k]];
    cand_row_[k] = p / width_;
    cand_col_[k] = p % width_;
    range_of_[k] = range[candidates_[k]];
    ++grid_begin_[(cand_row_[k] / kGridCell) * grid_x_ + cand_col_[k] / kGridCell + 1];
  }
  for (size_t c = 0; c < cells; ++c)
    grid_begin_[c + 1] += grid_begin_[c];
  grid_points_.resize(m);
  for (size_t k = 0; k < m; ++k)
  {
    const size_t c = static_cast<size_t>(cand_row_[k] / kGridCell) * grid_x_ + cand_col_[k] / kGridCell;
    // grid_begin_[c] runs ahead while filling; it is put back below.
    const uint32_t slot = grid_begin_[c]++;
    const uint8_t* p = data + static_cast<size_t>(candidates_[k]) * step;
    grid_points_[slot] = GridPoint{readAt<float>(p, xyz.x), readAt<float>(p, xyz.y), readAt<float>(p, xyz.z),
                                   static_cast<uint32_t>(k)};
    cand_slot_[k] = slot;
  }
  for (size_t c = cells; c > 0; --c)
    grid_begin_[c] = grid_begin_[c - 1];
  grid_begin_[0] = 0;

  size_t marked = 0;
  const unsigned int need = static_cast<unsigned int>(config.dror_min_neighbours) + 1;  // itself included
  for (size_t k = 0; config.dror && k < m; ++k)
  {
    const double r = std::max(config.dror_min_radius, config.dror_beta * config.dror_alpha * range_of_[k]);
    const float r2 = static_cast<float>(r * r);
    const GridPoint& q = grid_points_[cand_slot_[k]];
    int cy0, cy1, cx0, cx1;
    window(static_cast<uint32_t>(k), r, &cy0, &cy1, &cx0, &cx1);
    unsigned int found = 0;
    // The own cell first: a point of an object finds its neighbours there and stops.
    const size_t own = static_cast<size_t>(cand_row_[k] / kGridCell) * grid_x_ + cand_col_[k] / kGridCell;
    for (uint32_t j = grid_begin_[own]; j < grid_begin_[own + 1] && found < need; ++j)
      found += squaredDistance(q.x, q.y, q.z, grid_points_[j].x, grid_points_[j].y, grid_points_[j].z) < r2;
    for (int cy = cy0; cy <= cy1 && found < need; ++cy)
      for (int cx = cx0; cx <= cx1 && found < need; ++cx)
      {
        const size_t c = static_cast<size_t>(cy) * grid_x_ + cx;
        if (c == own)
          continue;
        for (uint32_t j = grid_begin_[c]; j < grid_begin_[c + 1] && found < need; ++j)
          found += squaredDistance(q.x, q.y, q.z, grid_points_[j].x, grid_points_[j].y, grid_points_[j].z) < r2;
      }
    if (found < need)
    {
      (*noise)[candidates_[k]] = kNoiseRemoved;
      ++marked;
    }
  }
  // Volume test, as kdtreeTests(): the nearest kVolumeNearest candidates within volume_radius.
  const double thick2 = config.volume_thickness * config.volume_thickness;
  const float vr2 = static_cast<float>(config.volume_radius * config.volume_radius);
  const size_t stride = static_cast<size_t>(config.volume_stride);
  for (size_t k = 0; config.volume && k < m; ++k)
  {
    if ((*noise)[candidates_[k]] || !volumeSample(candidates_[k], stride))
      continue;
    const GridPoint& q = grid_points_[cand_slot_[k]];
    // The nearest kVolumeNearest within volume_radius. Where the whole window holds many
    // candidates (a dense surface near the sensor: a bus at 5 m gives thousands, and the 0.6 m
    // window there is over 100 px wide) they are searched in growing spheres: when a sphere of
    // radius s < volume_radius already holds kVolumeNearest candidates, every farther one lies
    // outside it, so those nearest are the same as over the whole radius. Where the window holds
    // few (most frames: a few hundred candidates in all) it is scanned once, as spheres would
    // only add scans.
    int wy0, wy1, wx0, wx1;  // the whole window
    window(static_cast<uint32_t>(k), config.volume_radius, &wy0, &wy1, &wx0, &wx1);
    size_t in_window = 0;
    for (int cy = wy0; cy <= wy1; ++cy)
    {
      const size_t row = static_cast<size_t>(cy) * grid_x_;
      in_window += grid_begin_[row + wx1 + 1] - grid_begin_[row + wx0];  // (a row's cells are contiguous)
    }
    // The first sphere is the smallest expected to hold 2 x kVolumeNearest when the window's
    // candidates spread over a surface (a sphere of half the radius: a quarter of them).
    int sphere = kVolumeSpheres - 1;
    while (sphere > 0 && (in_window >> (2 * (kVolumeSpheres - sphere))) >= 2 * kVolumeNearest)
      --sphere;
    double s = config.volume_radius / static_cast<double>(1 << (kVolumeSpheres - 1 - sphere));
    for (; sphere < kVolumeSpheres; ++sphere, s *= 2.0)
    {
      const bool last = sphere == kVolumeSpheres - 1;
      const float s2 = last ? vr2 : static_cast<float>(s * s);
      int cy0 = wy0, cy1 = wy1, cx0 = wx0, cx1 = wx1;
      if (!last)
        window(static_cast<uint32_t>(k), s, &cy0, &cy1, &cx0, &cx1);
      near_.clear();
      for (int cy = cy0; cy <= cy1; ++cy)
        for (int cx = cx0; cx <= cx1; ++cx)
        {
          const size_t c = static_cast<size_t>(cy) * grid_x_ + cx;
          for (uint32_t j = grid_begin_[c]; j < grid_begin_[c + 1]; ++j)
          {
            const float d2 = squaredDistance(q.x, q.y, q.z, grid_points_[j].x, grid_points_[j].y, grid_points_[j].z);
            if (d2 < s2)
              near_.emplace_back(d2, j);
          }
        }
      if (near_.size() >= static_cast<size_t>(kVolumeNearest))
        break;
    }
    if (near_.size() > static_cast<size_t>(kVolumeNearest))
    {
      std::nth_element(near_.begin(), near_.begin() + (kVolumeNearest - 1), near_.end());
      near_.resize(kVolumeNearest);
    }
    const int found = static_cast<int>(near_.size());
    if (found < config.volume_min_neighbours)
      continue;
    const auto at = [&](int j) -> Eigen::Vector3f {
      const GridPoint& g = grid_points_[near_[j].second];
      return Eigen::Vector3f(g.x, g.y, g.z);
    };
    (*noise)[candidates_[k]] = insideVolume(found, at, thick2) ? kNoiseThick : kNoiseSurface;
  }
  return marked;
}

}  // namespace livox_surveillance
