// Weather and sensor noise in the segmenter (issue 11): the firmware's tag filter, a filter for the
// noise the firmware does not flag, and the visibility figure.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "livox_surveillance/point_buffer.h"
#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{

struct NoiseFilterConfig
{
  /// Tag filter: drop a point whose confidence level in bits 0-1 (spatial) / 2-3 (intensity) is in
  /// the mask: bit 0 = level 01 (high), bit 1 = 10 (moderate), bit 2 = 11 (low confidence of noise).
  bool tag_filter = true;
  int tag_drop_spatial = 3;    ///< high and moderate (README "Weather": measured)
  int tag_drop_intensity = 1;  ///< high only: the firmware marks far dim returns "moderate" (10)
  /// DROR (Charron et al. 2018) on the foreground candidates: a candidate with fewer than
  /// dror_min_neighbours other candidates within max(dror_min_radius, dror_beta x range x
  /// dror_alpha) is noise.
  bool dror = true;
  double dror_alpha = 0.01;      ///< rad, point spacing of a 100 ms NRCS frame (not the lattice pitch)
  double dror_beta = 3.0;
  double dror_min_radius = 0.1;  ///< m
  /// 3, not 2: measured on courtyard and city_center (README "Weather"), it halves the dry false
  /// objects (small clusters of sparse far returns) at F1 within 0.002; 4 costs far objects points.
  int dror_min_neighbours = 3;
  /// Volume test (after DROR): a candidate whose candidate neighbours within volume_radius fill a
  /// volume (the smallest principal spread exceeds volume_thickness) is inside a cloud of dust,
  /// spray or fog, not on a surface. Judged per object: the refinement drops an object (a kept
  /// cluster) when more than volume_object_share of its points are such points, and keeps all of
  /// it otherwise (with the refinement or its clustering off: every such point is removed).
  bool volume = true;
  double volume_radius = 0.6;      ///< m
  double volume_thickness = 0.1;   ///< m, 1 sigma across the local surface
  int volume_min_neighbours = 5;   ///< fewer neighbours: not judged
  double volume_object_share = 0.5;  ///< an object with more of its judged points inside a volume is dust
  /// Solid cores (with the refinement's clustering): inside an object dropped as a volume, the
  /// points with at least this many of its others within 0.02 rad of their line of sight and 5 cm
  /// of their range, half or more of those within 0.02 rad and 2 m, lie on a solid surface (a
  /// person walking through a dust burst, which returns from one range along each line of sight
  /// where the cloud's returns spread over its depth); clustered again, they are kept as objects.
  /// 0: off (the whole object is dropped).
  int volume_core_neighbours = 6;
  /// Judge one candidate in volume_stride only (1: all), chosen by a hash of its point index (not
  /// by its place among the candidates, which other points' labels shift): the decision is per
  /// object, from the share of its judged points, which a sample estimates at a fraction of the cost.
  int volume_stride = 4;
  /// Temporal persistence: a candidate without foreground at a similar range in its or a
  /// neighbouring cell (persistence_cell px) within persistence_time s is noise.
  bool persistence = false;
  int persistence_cell = 8;        ///< px
  double persistence_time = 0.25;  ///< s
  double persistence_depth = 1.0;  ///< m
  double visibility_warn = 0.5;    ///< WARN when the visibility figure drops below (0: never)
  /// Not a tunable (no parameter name): DROR and the volume test through PCL's FLANN k-d tree, as
  /// before issue 11's speed work, instead of the lattice grid. Kept as the reference the grid is
  /// checked against (test_weather_filters, benchmark_segmenter): both give the same marks.
  bool kdtree_reference = false;

  /// @brief Empty when usable, else a message naming the bad value.
  std::string validate() const;
};

/// @brief True when the tag filter of @p config drops a point tagged @p tag (reserved bits 6-7 are
/// ignored: the caller counts them).
inline bool tagDropped(const NoiseFilterConfig& config, uint8_t tag)
{
  const int s = tag & 3, i = (tag >> 2) & 3;
  return (s && (config.tag_drop_spatial >> (s - 1) & 1)) || (i && (config.tag_drop_intensity >> (i - 1) & 1));
}

/// Values of NoiseFilter::apply()'s mask.
constexpr uint8_t kNoiseNone = 0;
constexpr uint8_t kNoiseRemoved = 1;  ///< DROR or persistence: removed from the frame at once
constexpr uint8_t kNoiseThick = 2;    ///< inside a volume (volume test): judged per object by the refinement
constexpr uint8_t kNoiseSurface = 3;  ///< judged by the volume test and on a surface (counts for its object)
// (kVolumeInside and kVolumeSurface of spatial_refinement.h are the same values.)

/// Per-frame removal of unflagged noise among the foreground candidates. Keeps its per-cell
/// memory of foreground between frames (persistence).
class NoiseFilter
{
public:
  explicit NoiseFilter(const LatticeSpec& lattice);

  /// @brief Marks in @p noise (resized to the points) the candidates (labels == 1 with
  /// pixel_of_point >= 0) that the enabled tests reject: kNoiseRemoved (DROR, persistence) or
  /// kNoiseThick (volume test), then remembers this frame's candidates.
  /// @return the number marked kNoiseRemoved.
  size_t apply(const NoiseFilterConfig& config, const std::vector<int32_t>& pixel_of_point,
               const std::vector<float>& range, const uint8_t* data, uint32_t step, const XyzOffsets& xyz,
               const std::vector<uint8_t>& labels, double stamp, std::vector<uint8_t>* noise);
  void reset();

private:
  /// DROR and the volume test with PCL's k-d tree (NoiseFilterConfig::kdtree_reference).
  size_t kdtreeTests(const NoiseFilterConfig& config, const std::vector<float>& range, const uint8_t* data,
                     uint32_t step, const XyzOffsets& xyz, std::vector<uint8_t>* noise);
  /// The same marks from the candidates bucketed in the lattice (the default).
  size_t gridTests(const NoiseFilterConfig& config, const std::vector<int32_t>& pixel_of_point,
                   const std::vector<float>& range, const uint8_t* data, uint32_t step, const XyzOffsets& xyz,
                   std::vector<uint8_t>* noise);
  /// Cell range of the grid that holds every candidate within @p radius of candidate @p k (a superset).
  void window(uint32_t k, double radius, int* cy0, int* cy1, int* cx0, int* cx1) const;

  int width_, height_, cells_x_ = 0, cells_y_ = 0, cell_ = 0;
  // The lattice, for the angular window of a radius (gridTests()).
  double az_max_, el_max_, az_scale_, el_scale_;
  bool wraps_;  // 360 deg lattice: the first and the last column are neighbours
  int grid_x_, grid_y_;  // grid cells across and down (kGridCell px each)
  struct GridPoint
  {
    float x, y, z;
    uint32_t k;  // index into candidates_
  };
  std::vector<uint32_t> grid_begin_;  // per cell + 1: first entry of grid_points_
  std::vector<GridPoint> grid_points_;
  std::vector<int32_t> cand_row_, cand_col_;  // lattice pixel of each candidate
  std::vector<uint32_t> cand_slot_;           // entry of each candidate in grid_points_
  std::vector<float> range_of_;               // range of each candidate
  std::vector<std::pair<float, uint32_t>> near_;  // volume test: (squared distance, entry) within the radius
  struct Memory
  {
    double time = -1e300;
    float near = 0.f, far = 0.f;  // range span of the cell's last foreground
  };
  std::vector<Memory> memory_;
  std::vector<uint32_t> candidates_;
};

}  // namespace livox_surveillance
