// Range-gated label vote over valid pixels and PCL Euclidean clustering of the foreground.
#include "livox_surveillance/spatial_refinement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/octree/octree_pointcloud_pointvector.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

namespace livox_surveillance
{
namespace
{
// A box at most @p width long along the sensor's x and y: a person, or a person merged with a
// planter (TrackMemory::handover_width and beside_width).
bool personSized(const Eigen::AlignedBox3f& box, float width)
{
  return box.sizes().head<2>().maxCoeff() <= width;
}

// m along the sensor's z: an object whose box lies this far above a person's box of a frame or two
// before is no part of the person (nobody rises a metre in 0.2 s); a crown's fragment over a
// walker under the crown is (TrackMemory::beside_width), and its chain does not confirm one (a
// walker hidden under the crown). Not tuned: the fragments found had their centres 3.4 m and
// 2.3 m above the walkers'.
constexpr float kAbovePerson = 1.f;

// TrackMemory::handover_gap's multiple for a track whose last object was reported while near a
// swaying surface (a person walking through foliage's reach). The foliage in front hides a
// different part of such a person from frame to frame, so their box jumps by more than one
// tolerance: 0.97 m down at 18 m range (one tolerance 0.86 m), 1.0 m at 6 m (0.62 m) in the traces of
// docs/strong_sway.md "Handovers from a person near foliage"; the crown's fragment that took the
// track of a walker hidden under the crown lay 3.2 m from the walker's box (one tolerance 1.0 m).
// Only 1 and 2 were run.
constexpr float kNearHandoverGap = 2.f;

// Solid cores inside a volume (NoiseFilterConfig::volume_core_neighbours). A dust cloud seen by a
// lidar is as dense in angle as a surface (every ray through it returns), but its returns along
// one line of sight spread over the cloud's depth (the extinction length, 0.7 m in the simulator's
// burst); a body inside or touching it returns from one range along its lines of sight. A point is
// on a solid surface when, of the cloud's points within kCoreAngle of its line of sight and within
// kCoreColumn of its range, at least volume_core_neighbours and at least kCoreShare lie within
// kCoreDepth of its range. Measured on the points of the courtyard's dust burst that the volume
// test dropped (seed 7, 150 frames, a person walking through it), offline: 59 % of the person's
// points pass, 0.015 % of the dust's (README "A person in the dust"). Not tuned further:
// kCoreAngle is the clustering's 0.02 m per metre, kCoreDepth 2.5 sigma of the Avia's 2 cm range
// noise, kCoreColumn the burst's depth and more.
constexpr float kCoreAngle = 0.02f;   // rad
constexpr float kCoreDepth = 0.05f;   // m
constexpr float kCoreColumn = 2.f;    // m
constexpr float kCoreShare = 0.5f;
// The core's points grow by the cloud's points within half of kCoreAngle across the line of sight
// and kCoreDepth x 2 along it of a core point: the body's edges, seen obliquely, have their
// neighbours at other ranges (the same points, offline: 59 % -> 81 % of the person's points, 5 ->
// 10 of 125,563 dust points).
constexpr float kCoreGrowAngle = 0.5f * kCoreAngle;
constexpr float kCoreGrowDepth = 2.f * kCoreDepth;

// Marks in @p solid (one per entry of @p points) the points of one volume cluster that lie on a
// solid surface inside it (2), and those near them (kCoreGrow*: 1); 0 for the rest. FLANN's k-d tree over the points'
// directions: the neighbourhood is a cone around the line of sight, which no library query offers
// with a depth test, so the counting along the cone is by hand.
void solidCore(const std::vector<uint32_t>& points, const std::vector<float>& range, const uint8_t* data,
               uint32_t step, const XyzOffsets& xyz, int min_neighbours, std::vector<uint8_t>* solid)
{
  solid->assign(points.size(), 0);
  pcl::PointCloud<pcl::PointXYZ>::Ptr dirs(new pcl::PointCloud<pcl::PointXYZ>);
  dirs->resize(points.size());
  for (size_t j = 0; j < points.size(); ++j)
  {
    const uint8_t* pt = data + static_cast<size_t>(points[j]) * step;
    const float r = std::max(range[points[j]], 1e-3f);
    (*dirs)[j] =
        pcl::PointXYZ(readAt<float>(pt, xyz.x) / r, readAt<float>(pt, xyz.y) / r, readAt<float>(pt, xyz.z) / r);
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree(false);  // unsorted: counts, not order
  tree.setInputCloud(dirs);
  pcl::Indices near;
  std::vector<float> d2;
  for (size_t j = 0; j < points.size(); ++j)
  {
    tree.radiusSearch((*dirs)[j], kCoreAngle, near, d2);
    const float r = range[points[j]];
    int slab = 0, column = 0;
    for (const auto k : near)
    {
      const float d = std::fabs(range[points[k]] - r);
      if (static_cast<size_t>(k) == j || d >= kCoreColumn)
        continue;
      ++column;
      slab += d < kCoreDepth;
    }
    if (slab >= min_neighbours && slab >= kCoreShare * column)
      (*solid)[j] = 2;
  }
  for (size_t j = 0; j < points.size(); ++j)
  {
    if ((*solid)[j] != 2)
      continue;
    tree.radiusSearch((*dirs)[j], kCoreGrowAngle, near, d2);
    for (const auto k : near)
      if ((*solid)[k] == 0 && std::fabs(range[points[k]] - range[points[j]]) < kCoreGrowDepth)
        (*solid)[k] = 1;
  }
}
}  // namespace

std::string RefinementConfig::validate() const
{
  std::ostringstream e;
  if (vote_radius < 0 || vote_radius > 10)
    e << "vote_radius must be in [0, 10] px, got " << vote_radius;
  else if (!std::isfinite(vote_depth) || vote_depth < 0.0)
    e << "vote_depth must be >= 0 m, got " << vote_depth;
  else if (!std::isfinite(vote_depth_per_metre) || vote_depth_per_metre < 0.0 || vote_depth_per_metre > 1.0)
    e << "vote_depth_per_metre must be in [0, 1], got " << vote_depth_per_metre;
  else if (!std::isfinite(vote_ratio) || vote_ratio < 0.0 || vote_ratio >= 1.0)
    e << "vote_ratio must be in [0, 1), got " << vote_ratio;
  else if (min_support < 1 || min_support > 1000)
    e << "min_support must be in [1, 1000], got " << min_support;
  else if (!std::isfinite(cluster_tolerance) || cluster_tolerance <= 0.0 || cluster_tolerance > 100.0)
    e << "cluster_tolerance must be in (0, 100] m, got " << cluster_tolerance;
  else if (!std::isfinite(cluster_tolerance_per_metre) || cluster_tolerance_per_metre < 0.0 ||
           cluster_tolerance_per_metre > 1.0)
    e << "cluster_tolerance_per_metre must be in [0, 1], got " << cluster_tolerance_per_metre;
  else if (min_cluster_size < 1 || min_cluster_size > 100000)
    e << "min_cluster_size must be in [1, 100000], got " << min_cluster_size;
  else if (confirm_hits < 1 || confirm_hits > 100)
    e << "confirm_hits must be in [1, 100] (1: every object reported at once), got " << confirm_hits;
  else if (!std::isfinite(confirm_time) || confirm_time < 0.001 || confirm_time > 10.0)
    e << "confirm_time must be in [0.001, 10] s, got " << confirm_time;
  else if (!std::isfinite(confirm_speed) || confirm_speed < 0.0 || confirm_speed > 1000.0)
    e << "confirm_speed must be in [0, 1000] m/s, got " << confirm_speed;
  else if (!std::isfinite(track_smoothing) || track_smoothing <= 0.0 || track_smoothing > 1.0)
    e << "track_smoothing must be in (0, 1] (1: tracks associated from the last box centre), got " << track_smoothing;
  return e.str();
}

SpatialRefinement::SpatialRefinement(int width, int height)
  : width_(width)
  , height_(height)
  , cells_(static_cast<size_t>(width) * height)
{
}

RefinementReport SpatialRefinement::apply(const RefinementConfig& config, const std::vector<int32_t>& pixel_of_point,
                                  const std::vector<float>& range, const std::vector<int32_t>& touched,
                                  const uint8_t* data, uint32_t step, const XyzOffsets& xyz,
                                  std::vector<uint8_t>* labels, const std::vector<uint8_t>* volume,
                                  double volume_share, int volume_cores)
{
  RefinementReport report;
  cluster_of_point_.clear();
  if (!config.enabled)
    return report;
  std::vector<uint8_t>& lab = *labels;
  const size_t n = pixel_of_point.size();
  vote(config, pixel_of_point, range, touched, lab);
  cluster_of_point_.assign(n, -1);
  if (config.cluster)
    report.clusters =
        cluster(config, pixel_of_point, range, data, step, xyz, volume, volume_share, volume_cores, &report);
  for (size_t i = 0; i < n; ++i)
  {
    if (voted_[i] == lab[i])
      continue;
    if (voted_[i])
      ++report.added;
    else
      ++report.removed;
    lab[i] = voted_[i];
  }
  return report;
}

void SpatialRefinement::vote(const RefinementConfig& config, const std::vector<int32_t>& pixel_of_point,
                         const std::vector<float>& range, const std::vector<int32_t>& touched,
                         const std::vector<uint8_t>& lab)
{
  const size_t n = pixel_of_point.size();
  // Per-pixel tallies of this frame (one 8-byte cell per pixel, so a window is a few
  // cache lines), then the range-gated vote. Only points that can change need a vote: foreground
  // points, and background points within the window of some foreground pixel (marked below);
  // with ~5 % foreground that skips most of the frame.
  for (size_t i = 0; i < n; ++i)
  {
    const int32_t p = pixel_of_point[i];
    if (p < 0)
      continue;
    Cell& c = cells_[p];
    if (c.total == UINT16_MAX)
      continue;  // a pathological pile-up in one pixel: its share is already decided
    ++c.total;
    c.fg += lab[i];
    c.near = std::min(c.near, range[i]);
  }
  const int r = config.vote_radius;
  for (int32_t p : touched)
    if (cells_[p].fg > 0)
    {
      const int row = p / width_, col = p % width_;
      for (int y = std::max(0, row - r); y <= std::min(height_ - 1, row + r); ++y)
        for (int x = std::max(0, col - r); x <= std::min(width_ - 1, col + r); ++x)
        {
          Cell& c = cells_[y * width_ + x];
          if (c.total > 0)
            c.near_fg = 1;
        }
    }
  voted_.assign(lab.begin(), lab.end());
  for (size_t i = 0; i < n; ++i)
  {
    const int32_t p = pixel_of_point[i];
    if (p < 0 || !cells_[p].near_fg)
      continue;  // no foreground in reach: the vote would be unanimous background
    const float d = range[i];
    const float tol = static_cast<float>(config.vote_depth + config.vote_depth_per_metre * d);
    const int row = p / width_, col = p % width_;
    int votes = 0, fg_votes = 0;
    for (int y = std::max(0, row - r); y <= std::min(height_ - 1, row + r); ++y)
    {
      const Cell* line = &cells_[y * width_];
      for (int x = std::max(0, col - r); x <= std::min(width_ - 1, col + r); ++x)
      {
        const Cell& c = line[x];
        if (c.total == 0 || std::fabs(c.near - d) > tol)
          continue;
        votes += c.total;
        fg_votes += c.fg;
      }
    }
    // The point's own pixel always passes the gate unless a nearer return shares it; count the
    // point itself so that it is never judged by an empty vote.
    if (std::fabs(cells_[p].near - d) > tol)
    {
      ++votes;
      fg_votes += lab[i];
    }
    voted_[i] = votes >= config.min_support && fg_votes > config.vote_ratio * votes ? 1 : 0;
  }
  for (int32_t p : touched)
    cells_[p] = Cell();

}

size_t SpatialRefinement::cluster(const RefinementConfig& config, const std::vector<int32_t>& pixel_of_point,
                              const std::vector<float>& range, const uint8_t* data, uint32_t step,
                              const XyzOffsets& xyz, const std::vector<uint8_t>* volume, double volume_share,
                              int volume_cores, RefinementReport* report)
{
  const size_t n = pixel_of_point.size();
  // Euclidean clusters of the voted foreground; small ones are noise.
  fg_points_.clear();
  for (size_t i = 0; i < n; ++i)
    if (voted_[i] && pixel_of_point[i] >= 0)
      fg_points_.push_back(static_cast<uint32_t>(i));
  size_t kept = clusterPoints(config, fg_points_, range, data, step, xyz, &fg_cluster_);
  if (volume && volume->size() == n && kept > 0)
  {
    // The volume test judged per object: a dust or spray cloud is one cluster most of whose points
    // lie inside a volume, while a person or a car has such points only at corners and limbs.
    // Removing those points one by one (as before) left the cloud's thin rim as several false
    // objects and cut the corners of cars; dropping or keeping whole clusters does neither.
    cluster_size_.assign(kept, 0);
    cluster_judged_.assign(kept, 0);
    cluster_volume_.assign(kept, 0);
    for (size_t j = 0; j < fg_points_.size(); ++j)
      if (fg_cluster_[j] >= 0)
      {
        const uint8_t v = (*volume)[fg_points_[j]];
        ++cluster_size_[fg_cluster_[j]];
        cluster_judged_[fg_cluster_[j]] += v == kVolumeInside || v == kVolumeSurface;
        cluster_volume_[fg_cluster_[j]] += v == kVolumeInside;
      }
    renumber_.assign(kept, -1);
    int32_t next = 0;
    for (size_t c = 0; c < kept; ++c)
      if (cluster_volume_[c] > 0 && cluster_volume_[c] > volume_share * cluster_judged_[c])
      {
        ++report->volume_objects;
        report->volume_points += cluster_size_[c];
      }
      else
        renumber_[c] = next++;
    for (int32_t& c : fg_cluster_)
      if (c >= 0)
        c = renumber_[c] >= 0 ? renumber_[c] : kDroppedVolume - c;  // a dropped volume: its old id for now
    if (volume_cores > 0 && report->volume_objects > 0)
      next = keepSolidCores(config, range, data, step, xyz, volume_cores, kept, next, report);
    for (int32_t& c : fg_cluster_)
      if (c <= kDroppedVolume)
        c = kVolumeObject;
    kept = static_cast<size_t>(next);
  }
  for (size_t j = 0; j < fg_points_.size(); ++j)
  {
    voted_[fg_points_[j]] = fg_cluster_[j] >= 0;
    cluster_of_point_[fg_points_[j]] = fg_cluster_[j];  // kVolumeObject for a dropped volume
  }
  return kept;
}

int32_t SpatialRefinement::keepSolidCores(const RefinementConfig& config, const std::vector<float>& range,
                                          const uint8_t* data, uint32_t step, const XyzOffsets& xyz,
                                          int min_neighbours, size_t clusters, int32_t next, RefinementReport* report)
{
  // The points of each dropped volume, as indices into fg_points_ (fg_cluster_ holds
  // kDroppedVolume - its id), then each volume's solid core clustered as the refinement clusters:
  // a person walking through a dust burst was dropped with it, frame after frame.
  // A core is kept with twice min_neighbours points or more: a surface, not one point and the
  // few around it (the dust's densest spots give such cores of 3-8 points, frame after frame).
  RefinementConfig core_config = config;
  core_config.min_cluster_size = std::max(config.min_cluster_size, 2 * min_neighbours);
  core_members_.resize(std::max(core_members_.size(), clusters));
  for (size_t c = 0; c < clusters; ++c)
    core_members_[c].clear();
  for (size_t j = 0; j < fg_points_.size(); ++j)
    if (fg_cluster_[j] <= kDroppedVolume)
      core_members_[static_cast<size_t>(kDroppedVolume - fg_cluster_[j])].push_back(static_cast<uint32_t>(j));
  for (size_t c = 0; c < clusters; ++c)
  {
    const std::vector<uint32_t>& members = core_members_[c];
    if (members.empty())
      continue;
    core_points_.resize(members.size());
    for (size_t m = 0; m < members.size(); ++m)
      core_points_[m] = fg_points_[members[m]];
    solidCore(core_points_, range, data, step, xyz, min_neighbours, &core_solid_);
    core_index_.clear();
    core_cloud_.clear();
    for (size_t m = 0; m < members.size(); ++m)
      if (core_solid_[m])
      {
        core_index_.push_back(members[m]);
        core_cloud_.push_back(core_points_[m]);
      }
    if (core_cloud_.size() < static_cast<size_t>(core_config.min_cluster_size))
      continue;
    const size_t cores = clusterPoints(core_config, core_cloud_, range, data, step, xyz, &core_cluster_);
    for (size_t m = 0; m < core_cloud_.size(); ++m)
      if (core_cluster_[m] >= 0)
      {
        fg_cluster_[core_index_[m]] = next + core_cluster_[m];
        --report->volume_points;
        ++report->volume_core_points;
      }
    report->volume_cores += cores;
    next += static_cast<int32_t>(cores);
  }
  return next;
}

size_t SpatialRefinement::dropClusters(const std::vector<uint8_t>& drop, int32_t mark, std::vector<uint8_t>* labels,
                                       RefinementReport* report)
{
  const size_t kept = report->clusters;
  if (drop.size() != kept)
    return 0;
  renumber_.assign(kept, -1);
  int32_t next = 0;
  for (size_t c = 0; c < kept; ++c)
    if (!drop[c])
      renumber_[c] = next++;
  if (static_cast<size_t>(next) == kept)
    return 0;
  size_t points = 0;
  for (size_t i = 0; i < cluster_of_point_.size(); ++i)
  {
    int32_t& c = cluster_of_point_[i];
    if (c < 0)
      continue;
    c = renumber_[c] >= 0 ? renumber_[c] : mark;
    if (c == mark)
    {
      (*labels)[i] = 0;
      ++points;
    }
  }
  report->clusters = static_cast<size_t>(next);
  return points;
}

void SpatialRefinement::confirm(const RefinementConfig& config, double stamp, const std::vector<float>& range,
                                const uint8_t* data, uint32_t step, const XyzOffsets& xyz,
                                std::vector<uint8_t>* labels, RefinementReport* report,
                                const std::vector<uint8_t>* near_sway, const TrackMemory& track_memory)
{
  hits_.clear();
  chains_.clear();
  reported_.clear();
  if (config.confirm_hits <= 1 || !config.enabled || !config.cluster)
  {
    forgetObjects();
    return;
  }
  // A time that does not go forward (a looped bag, a restarted driver): the earlier objects are
  // not this scene's past, so nothing is confirmed by them.
  if (!std::isfinite(stamp) || !(stamp > last_stamp_))
  {
    memory_.clear();
    ended_.clear();
  }
  last_stamp_ = std::isfinite(stamp) ? stamp : -std::numeric_limits<double>::infinity();
  const double oldest = stamp - config.confirm_time - 1e-6;  // (a frame exactly confirm_time ago counts)
  const bool flicker = track_memory.flicker_time > 0.0;
  if (flicker)
  {
    // A track ends when its last object leaves the memory without having been continued. A short
    // one counts when it was partly near a swaying surface in some frame; a longer one when it was
    // near in most of them (TrackMemory::flicker_long_share): a person walking past a tree is not.
    const float long_share = track_memory.flicker_long_share;
    for (const Seen& s : memory_)
      if (s.stamp < oldest && !s.continued &&
          (s.track < track_memory.flicker_young ? s.ever_near : long_share > 0.f && s.sway_share > long_share))
        ended_.push_back(s);
    const double forget = stamp - track_memory.flicker_time;
    ended_.erase(std::remove_if(ended_.begin(), ended_.end(), [&](const Seen& s) { return s.stamp < forget; }),
                 ended_.end());
    if (ended_.size() > kMaxEndedTracks)
    {
      std::nth_element(ended_.begin(), ended_.begin() + kMaxEndedTracks, ended_.end(),
                       [](const Seen& a, const Seen& b) { return a.stamp > b.stamp; });
      ended_.resize(kMaxEndedTracks);
    }
  }
  else
    ended_.clear();
  memory_.erase(std::remove_if(memory_.begin(), memory_.end(), [&](const Seen& s) { return s.stamp < oldest; }),
                memory_.end());
  // This frame's objects: box and nearest range (one pass over their points).
  const size_t kept = report->clusters;
  current_.assign(kept, Seen());
  for (Seen& c : current_)
  {
    c.near = std::numeric_limits<float>::infinity();
    c.stamp = stamp;
  }
  const size_t n = cluster_of_point_.size();
  for (size_t i = 0; i < n; ++i)
  {
    const int32_t c = cluster_of_point_[i];
    if (c < 0)
      continue;
    const uint8_t* pt = data + i * step;
    current_[c].box.extend(Eigen::Vector3f(readAt<float>(pt, xyz.x), readAt<float>(pt, xyz.y), readAt<float>(pt, xyz.z)));
    current_[c].near = std::min(current_[c].near, range[i]);
    ++current_[c].points;
  }
  // Each object continues the longest chain among the earlier objects within its gate. By hand: a
  // sweep over the earlier boxes sorted by their lower x bound (Eigen's AlignedBox gives the box
  // distance), so a frame of thousands of noise clusters costs n log n, not n^2.
  std::sort(memory_.begin(), memory_.end(),
            [](const Seen& a, const Seen& b) { return a.box.min().x() < b.box.min().x(); });
  float widest = 0.f;
  for (const Seen& s : memory_)
    widest = std::max(widest, s.box.sizes().x());
  const float t = static_cast<float>(config.cluster_tolerance), k = static_cast<float>(config.cluster_tolerance_per_metre);
  drop_.assign(kept, 0);
  pairs_.clear();
  for (size_t c = 0; c < kept; ++c)
  {
    Seen& cur = current_[c];
    const float tolerance = t + k * cur.near;
    const float reach = static_cast<float>(config.confirm_speed * config.confirm_time) + tolerance;
    const float lo = cur.box.min().x() - reach - widest, hi = cur.box.max().x() + reach;
    auto it = std::lower_bound(memory_.begin(), memory_.end(), lo,
                               [](const Seen& s, float x) { return s.box.min().x() < x; });
    int best = 0;
    for (; it != memory_.end() && it->box.min().x() <= hi; ++it)
    {
      const float gate = static_cast<float>(config.confirm_speed * (stamp - it->stamp)) + tolerance;
      if (cur.box.squaredExteriorDistance(it->box) > gate * gate)
        continue;
      best = std::max(best, it->hits);
      pairs_.push_back({(cur.box.center() - it->box.center()).squaredNorm(),
                        (cur.box.center() - it->centre).squaredNorm(), static_cast<uint32_t>(c),
                        static_cast<uint32_t>(it - memory_.begin())});
    }
    cur.hits = std::min(best + 1, kMaxHits);  // the chain's length: how long the object has been followed
    drop_[c] = cur.hits < config.confirm_hits;
  }
  // The tracks (what the foliage test reads): unlike the chains above, which an object may share
  // with any neighbour in its gate (a leaf beside a walker continues the walker's chain, and a
  // canopy's fragments pass the longest chain among them on), each earlier object is continued by
  // one object at most, the nearest to the track's centre first (greedy one-to-one association, by
  // hand), so a track's history is one object's. The track's centre is smoothed over its objects
  // (TrackMemory::centre_smoothing): a box merged with a neighbour for a frame does not drag the
  // track onto the neighbour (docs/strong_sway.md "Track centres"). An object near a swaying
  // surface whose box lies apart from a track's last object that was not
  // (TrackMemory::handover_gap) is not that object: a canopy's
  // fragment in the gate of a person just hidden behind the canopy (docs/strong_sway.md "Track handovers"); nor
  // is one near or partly near whose box lies beyond twice that gap from a person-sized last object
  // confirmed and not dropped as foliage while near: a crown's fragment 3 m above and beside a
  // walker hidden under the crown (docs/strong_sway.md "Handovers from a person near foliage"); so
  // is one only partly near whose box lies apart from a person-sized last object: the fragment of
  // street's planter or of a crown above the pavement, judged at the edge of its sway record, that
  // took over the track of a person hidden behind it (docs/strong_sway.md "Partly near handovers"). Nor is one
  // near with far fewer points than a person-sized last object (TrackMemory::handover_shrink):
  // the fragment left in a hidden person's place, or the planter's part when a walker who merged
  // with the planter splits from it (docs/strong_sway.md "Smaller near parts"). Nor is an object no
  // larger than a takeover seen through a person's place that was dropped as foliage: more of the
  // foliage behind a hidden person (docs/strong_sway.md "Takeovers seen through a person's place").
  std::sort(pairs_.begin(), pairs_.end(), [](const Pair& x, const Pair& y) { return x.d2 < y.d2; });
  nearest_.assign(kept, -1);
  for (const Pair& q : pairs_)
    if (nearest_[q.current] < 0)
      nearest_[q.current] = static_cast<int32_t>(q.earlier);
  const float smoothing = std::min(1.f, std::max(0.f, track_memory.centre_smoothing));  // (validated by the caller)
  if (smoothing < 1.f)  // (at 1 the track's centre is its last box's: the order above already)
    std::sort(pairs_.begin(), pairs_.end(), [](const Pair& x, const Pair& y) { return x.d2_track < y.d2_track; });
  taken_.assign(kept, 0);
  const bool handover = (track_memory.handover_gap > 0.f || track_memory.handover_shrink > 0.f) && near_sway &&
                        near_sway->size() == kept;
  for (const Pair& q : pairs_)
  {
    Seen& from = memory_[q.earlier];
    if (taken_[q.current] || from.continued)
      continue;
    if (from.seen_through_dropped && current_[q.current].points <= from.points)
      continue;  // more of the foliage seen through a hidden person's place: a track of its own
    const uint8_t judged = handover ? (*near_sway)[q.current] : static_cast<uint8_t>(kNotNearSway);
    // A track whose last object was near a swaying surface and not reported (dropped as foliage, or
    // never confirmed) is the foliage's own, and its fragments jump about the swing. One whose last
    // object was near but reported (or held) is a person walking through foliage's reach: held to
    // the gap as well, twice over, and only when person-sized.
    const bool foliage_track = from.sway_now && from.hidden;
    if (judged != kNotNearSway && !foliage_track)
    {
      const Seen& cur = current_[q.current];
      const bool near = judged == kNearSway;
      const bool person_sized = personSized(from.box, track_memory.handover_width);
      const float gap =
          track_memory.handover_gap * (t + k * cur.near) * (from.sway_now ? kNearHandoverGap : 1.f);
      if (track_memory.handover_gap > 0.f && (person_sized || (near && !from.sway_now)) &&
          cur.box.squaredExteriorDistance(from.box) > gap * gap)
        continue;  // not the same object: a track handover (TrackMemory::handover_gap)
      if (!from.sway_now && near && person_sized &&
          static_cast<float>(cur.points) < track_memory.handover_shrink * static_cast<float>(from.points))
        continue;  // what is left of foliage where the person was (TrackMemory::handover_shrink)
    }
    taken_[q.current] = 1;
    from.continued = true;
    Seen& cur = current_[q.current];
    // A takeover seen through a person's place: an object near or partly near a swaying surface
    // that continues a person-sized track whose last object was not near, no smaller than that
    // object, its nearest return beyond that object's by more than the handovers' gap (a walker
    // moves 0.14 m a frame): what showed where the person was hidden, the planter behind a walker
    // who went into its reach. If it is dropped as foliage (recordVerdicts()), an object no larger
    // does not continue it: more of the foliage, on a track of its own, judged as a young one (a
    // person who merges with it again grows). docs/strong_sway.md "Takeovers seen through a
    // person's place".
    cur.seen_through = judged != kNotNearSway && !from.sway_now && track_memory.handover_gap > 0.f &&
                       cur.points >= from.points &&
                       cur.near > from.near + track_memory.handover_gap * (t + k * from.near) &&
                       personSized(from.box, track_memory.handover_width);
    cur.track = std::min(from.track + 1, kMaxHits);
    cur.centre = smoothing < 1.f ? Eigen::Vector3f(from.centre + smoothing * (cur.box.center() - from.centre))
                                 : Eigen::Vector3f(cur.box.center());
    cur.near_before = from.sway_now;
    cur.points_before = from.points;
    cur.hidden_before = from.hidden && (from.track == 1 || from.hidden_before);
    cur.foliage_before = from.foliage || from.sway_now || from.foliage_before;
    judge(near_sway, q.current, &cur);
    cur.ever_near = from.ever_near || cur.partly_near;
    cur.sway_frames = std::min(from.sway_frames + (cur.sway_now ? 1 : 0), kMaxHits);
    const float rate = std::max(1.f / static_cast<float>(cur.track),
                                1.f / static_cast<float>(std::max(1, track_memory.sway_memory)));
    cur.sway_share = from.sway_share + rate * ((cur.sway_now ? 1.f : 0.f) - from.sway_share);
  }
  // The chains a new track may be confirmed by beside a person (TrackMemory::beside_width): those
  // of the earlier objects in its gate that no object of this frame (or a frame since) continues.
  const bool beside = track_memory.beside_width > 0.f && track_memory.handover_shrink > 0.f && near_sway &&
                      near_sway->size() == kept;
  if (beside)
  {
    free_hits_.assign(kept, 0);
    for (const Pair& q : pairs_)
    {
      const Seen& e = memory_[q.earlier];
      // (Nor does the chain of a person-sized object the new one lies a metre above: a crown's
      // fragment over a walker hidden under the crown this frame, docs/strong_sway.md "Above a
      // hidden person".)
      if (!e.continued && !(current_[q.current].box.min().z() > e.box.max().z() + kAbovePerson &&
                            personSized(e.box, track_memory.beside_width)))
        free_hits_[q.current] = std::max(free_hits_[q.current], e.hits);
    }
  }
  pairs_.clear();
  for (size_t c = 0; c < kept; ++c)
    if (!taken_[c])  // a new track
    {
      Seen& cur = current_[c];
      cur.track = 1;
      cur.centre = cur.box.center();
      judge(near_sway, c, &cur);
      cur.ever_near = cur.partly_near;
      cur.sway_frames = cur.sway_now ? 1 : 0;
      cur.sway_share = cur.sway_now ? 1.f : 0.f;
      cur.split_share = nearest_[c] >= 0 ? memory_[nearest_[c]].sway_share : 0.f;
      cur.split_points = nearest_[c] >= 0 ? memory_[nearest_[c]].points : 0u;
    }
  if (flicker && !ended_.empty())
    countFlicker(config, track_memory);
  // New beside a person: a new track where foliage ended, with far fewer points than the
  // person-sized object nearest to it in its gate, or lying above it, which another object of this
  // frame continues, was not seen before; nor was one whose longest chain in its gate was not
  // confirmed itself (new beside a new object: a crown's fragment a frame after another showed
  // 3 m away, which a third continues). Only a chain no object continues confirms it
  // (TrackMemory::beside_width).
  if (beside)
    for (size_t c = 0; c < kept; ++c)
    {
      Seen& cur = current_[c];
      if (taken_[c] || drop_[c] || nearest_[c] < 0 || cur.flicker < 1)
        continue;
      const Seen& person = memory_[nearest_[c]];
      const bool beside_person =
          personSized(person.box, track_memory.beside_width) &&
          (static_cast<float>(cur.points) < track_memory.handover_shrink * static_cast<float>(person.points) ||
           cur.box.min().z() > person.box.max().z() + kAbovePerson);
      const bool beside_new = cur.hits <= config.confirm_hits;
      if (!beside_person && !beside_new)
        continue;
      if (free_hits_[c] + 1 < config.confirm_hits)
      {
        cur.hits = free_hits_[c] + 1;  // its own chain: it starts one
        drop_[c] = 1;
      }
    }
  report->unconfirmed_points += dropClusters(drop_, kUnconfirmedObject, labels, report);
  hits_.clear();
  for (size_t c = 0; c < kept; ++c)
    if (!drop_[c])
    {
      current_[c].hidden = false;  // reported, unless recordVerdicts() says otherwise
      reported_.push_back(static_cast<uint32_t>(memory_.size() + c));  // (where the insert below puts it)
      const Seen& s = current_[c];
      hits_.push_back(s.hits);
      ObjectChain oc;
      oc.hits = s.hits;
      oc.track = s.track;
      oc.sway_frames = s.sway_frames;
      oc.sway_share = s.sway_share;
      oc.sway_now = s.sway_now;
      oc.partly_near = s.partly_near;
      oc.flicker = s.flicker;
      oc.split_share = s.split_share;
      oc.near_before = s.near_before;
      oc.hidden_before = s.hidden_before;
      oc.foliage_before = s.foliage_before;
      oc.points = s.points;
      oc.points_before = s.points_before;
      oc.split_points = s.split_points;
      chains_.push_back(oc);
    }
  report->unconfirmed = kept - report->clusters;
  memory_.insert(memory_.end(), current_.begin(), current_.end());
}

void SpatialRefinement::recordVerdicts(const std::vector<uint8_t>& verdicts)
{
  if (verdicts.size() != reported_.size())
    return;
  for (size_t j = 0; j < verdicts.size(); ++j)
  {
    Seen& s = memory_[reported_[j]];
    s.foliage = verdicts[j] == kFoliageObject;
    s.hidden = s.foliage;
    // A takeover seen through a person's place, dropped as foliage: what is no larger does not
    // continue it (confirm()).
    s.seen_through_dropped = s.foliage && s.seen_through;
  }
}

void SpatialRefinement::judge(const std::vector<uint8_t>* near_sway, size_t c, Seen* s)
{
  const uint8_t v = near_sway && near_sway->size() == current_.size() ? (*near_sway)[c]
                                                                      : static_cast<uint8_t>(kNotNearSway);
  s->sway_now = v == kNearSway;
  s->partly_near = v == kNearSway || v == kPartlyNearSway;
}

void SpatialRefinement::countFlicker(const RefinementConfig& config, const TrackMemory& memory)
{
  // The ended boxes' centres in a FLANN k-d tree (up to kMaxEndedTracks of them: a sweep along one
  // axis, as the chain search does, degrades to all pairs when the boxes line up across it, e.g. a
  // wall of noise clusters at one range). A box within the tolerance of the current one has its
  // centre within the tolerance plus both half diagonals; the box distance decides.
  pcl::PointCloud<pcl::PointXYZ>::Ptr centres(new pcl::PointCloud<pcl::PointXYZ>);
  centres->reserve(ended_.size());
  float widest = 0.f;
  for (const Seen& s : ended_)
  {
    const Eigen::Vector3f c = s.box.center();
    centres->push_back(pcl::PointXYZ(c.x(), c.y(), c.z()));
    widest = std::max(widest, 0.5f * s.box.diagonal().norm());
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree(false);  // unsorted: only the set matters
  tree.setInputCloud(centres);
  pcl::Indices found;
  std::vector<float> d2;
  const float t = static_cast<float>(config.cluster_tolerance), k = static_cast<float>(config.cluster_tolerance_per_metre);
  // Within the swing, not only the tolerance: a canopy swinging 0.5 m leaves this swing's fragment
  // up to a swing away from where the last one ended (docs/strong_sway.md "Within the swing").
  const float reach = std::isfinite(memory.flicker_reach) ? std::max(0.f, memory.flicker_reach) : 0.f;
  for (Seen& cur : current_)
  {
    if (cur.track >= memory.flicker_young)
      continue;
    const float tolerance = t + k * cur.near + reach;
    const Eigen::Vector3f c = cur.box.center();
    const double radius = tolerance + widest + 0.5f * cur.box.diagonal().norm();
    tree.radiusSearch(pcl::PointXYZ(c.x(), c.y(), c.z()), radius, found, d2);
    for (const auto j : found)
      cur.flicker += cur.box.squaredExteriorDistance(ended_[j].box) <= tolerance * tolerance;
  }
}

size_t clusterPoints(const RefinementConfig& config, const std::vector<uint32_t>& points,
                     const std::vector<float>& range, const uint8_t* data, uint32_t step, const XyzOffsets& xyz,
                     std::vector<int32_t>* cluster_of)
{
  cluster_of->assign(points.size(), -1);
  if (points.empty())
    return 0;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(points.size());
  // Range-adaptive tolerance with plain PCL: each point is scaled towards the sensor by
  // 1 / (1 + r k / t), so a fixed tolerance t in the scaled cloud is t + k r metres across the
  // line of sight at range r. Points of a distant object are as dense in angle as those of a
  // near one, hence sparser in metres: a fixed metric tolerance either drops far objects or
  // makes near ones cost a radius search over the whole object per point.
  const float t = static_cast<float>(config.cluster_tolerance);
  const float k = static_cast<float>(config.cluster_tolerance_per_metre);
  for (size_t j = 0; j < points.size(); ++j)
  {
    const uint8_t* pt = data + static_cast<size_t>(points[j]) * step;
    const float scale = 1.f / (1.f + range[points[j]] * k / t);
    (*cloud)[j] = pcl::PointXYZ(readAt<float>(pt, xyz.x) * scale, readAt<float>(pt, xyz.y) * scale,
                                readAt<float>(pt, xyz.z) * scale);
  }
  // Dense objects (a bus at 10 m gives thousands of foreground points) make every radius
  // search return hundreds of neighbours, so the cost grows with the square of the density.
  // Points sharing an octree leaf of side t / kLeafDivisor lie within 0.58 t of each other:
  // PCL clusters one centroid per leaf, and every point takes its leaf's cluster (sizes still
  // count points). A search then meets a bounded number of leaves whatever the density, and a
  // cluster border moves by at most the leaf diagonal.
  constexpr float kLeafDivisor = 3.f;
  pcl::octree::OctreePointCloudPointVector<pcl::PointXYZ> octree(t / kLeafDivisor);
  octree.setInputCloud(cloud);
  octree.addPointsFromInputCloud();
  pcl::PointCloud<pcl::PointXYZ>::Ptr centroids(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int32_t> leaf_of(points.size(), -1);
  std::vector<uint32_t> leaf_size;
  pcl::Indices members;
  for (auto it = octree.leaf_depth_begin(); it != octree.leaf_depth_end(); ++it)
  {
    members.clear();
    it.getLeafContainer().getPointIndices(members);
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    for (const auto j : members)
    {
      c += (*cloud)[j].getVector3fMap();
      leaf_of[j] = static_cast<int32_t>(centroids->size());
    }
    c /= static_cast<float>(members.size());
    centroids->push_back(pcl::PointXYZ(c.x(), c.y(), c.z()));
    leaf_size.push_back(static_cast<uint32_t>(members.size()));
  }
  // Unsorted radius searches: clustering needs neighbour sets, not their order.
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>(false));
  tree->setInputCloud(centroids);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(config.cluster_tolerance);
  ec.setMinClusterSize(1);  // the minimum counts points, not leaves: applied below
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(centroids);
  ec.extract(clusters);
  std::vector<int32_t> leaf_cluster(centroids->size(), -1);
  int32_t kept = 0;
  for (const pcl::PointIndices& c : clusters)
  {
    size_t count = 0;
    for (const auto l : c.indices)
      count += leaf_size[l];
    if (count < static_cast<size_t>(config.min_cluster_size))
      continue;
    for (const auto l : c.indices)
      leaf_cluster[l] = kept;
    ++kept;
  }
  for (size_t j = 0; j < points.size(); ++j)
    (*cluster_of)[j] = leaf_of[j] >= 0 ? leaf_cluster[leaf_of[j]] : -1;
  return static_cast<size_t>(kept);
}

}  // namespace livox_surveillance
