// Spatial refinement of per-point foreground labels for sparse lidar frames.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "livox_surveillance/point_buffer.h"

namespace livox_surveillance
{

struct RefinementConfig
{
  bool enabled = true;
  int vote_radius = 2;          ///< px, half size of the vote window
  double vote_depth = 0.4;      ///< m, neighbours vote only when this close in range ...
  double vote_depth_per_metre = 0.02;  ///< ... plus this per metre of range
  double vote_ratio = 0.3;      ///< foreground when more than this share of the votes is foreground
  int min_support = 1;          ///< fewer voting returns than this: the point is isolated -> background
  bool cluster = true;          ///< PCL Euclidean clustering of the voted foreground
  double cluster_tolerance = 0.5;  ///< m across the line of sight at range 0 ...
  double cluster_tolerance_per_metre = 0.02;  ///< ... plus this per metre of range
  int min_cluster_size = 3;     ///< smaller foreground clusters become background

  /// @brief Empty when usable, else a message naming the bad value.
  std::string validate() const;
};

struct RefinementReport
{
  size_t removed = 0;  ///< foreground points turned background
  size_t added = 0;    ///< background points turned foreground
  size_t clusters = 0; ///< foreground clusters kept (objects in the frame); 0 when clustering is off
};

/// Refines labels in two steps chosen for frames that hit only ~6 % of the lattice:
///
/// 1. A vote over *valid* pixels: each point takes the majority label of the returns in its
///    (2r+1)^2 window that lie at a similar range. Empty pixels do not vote. Binary morphology
///    (cv::erode / cv::dilate) would treat the 94 % empty pixels as background and erase every
///    object, or, run on a "valid" mask, join returns across depth edges; the range-gated vote is
///    what morphology does on a dense image, restricted to the measurements that exist. It removes
///    isolated false foreground and fills background holes inside objects.
/// 2. PCL Euclidean clustering of the remaining foreground in 3-D with a minimum cluster size and a
///    tolerance that grows with range (see apply()),
///    which removes small groups of false foreground that survived the vote because they are
///    locally dense in the image but isolated in space.
///
/// Per-pixel scratch is cleared only where the frame wrote: no pass over the whole lattice.
class SpatialRefinement
{
public:
  SpatialRefinement(int width, int height);

  /// @brief Refines @p labels (1 foreground) of the points whose lattice pixel is @p pixel_of_point
  /// (-1 = not projected: left as is) and range @p range; @p touched lists each hit pixel once.
  /// xyz are read from @p data with @p step and @p xyz for the clustering step.
  RefinementReport apply(const RefinementConfig& config, const std::vector<int32_t>& pixel_of_point,
                     const std::vector<float>& range, const std::vector<int32_t>& touched, const uint8_t* data,
                     uint32_t step, const XyzOffsets& xyz, std::vector<uint8_t>* labels);

private:
  /// Step 1: the range-gated vote of every point that can change; the result in voted_.
  void vote(const RefinementConfig& config, const std::vector<int32_t>& pixel_of_point,
            const std::vector<float>& range, const std::vector<int32_t>& touched, const std::vector<uint8_t>& labels);
  /// Step 2: drops the voted foreground clusters under min_cluster_size points from voted_.
  /// @return the clusters kept.
  size_t cluster(const RefinementConfig& config, const std::vector<int32_t>& pixel_of_point,
                 const std::vector<float>& range, const uint8_t* data, uint32_t step, const XyzOffsets& xyz);

  int width_, height_;
  struct Cell
  {
    float near = std::numeric_limits<float>::infinity();  // nearest return in the pixel
    uint16_t total = 0;                                    // returns in the pixel
    uint16_t fg = 0;                                       // of which foreground
    uint8_t near_fg = 0;                                   // a foreground pixel is within the vote window
  };
  std::vector<Cell> cells_;
  std::vector<uint8_t> voted_;
  std::vector<uint32_t> fg_points_;
  std::vector<int32_t> leaf_of_;     // per foreground point: its octree leaf (clustering step)
  std::vector<uint32_t> leaf_size_;  // per leaf: its points
  std::vector<uint8_t> leaf_kept_;   // per leaf: its cluster is large enough
};

}  // namespace livox_surveillance
