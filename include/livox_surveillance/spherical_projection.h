// Spherical range-image lattice over a Livox field of view, and projection of clouds onto it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "livox_surveillance/point_buffer.h"

namespace livox_surveillance
{

/// A regular lattice in (azimuth, elevation). Sensor frame: x forward, y left, z up;
/// azimuth = atan2(y, x), elevation = atan2(z, hypot(x, y)). Column 0 is the leftmost
/// (largest azimuth), row 0 the top (largest elevation), as a camera image would show it.
struct LatticeSpec
{
  std::string name = "avia";
  double azimuth_min = 0.0;    ///< rad
  double azimuth_max = 0.0;    ///< rad
  double elevation_min = 0.0;  ///< rad
  double elevation_max = 0.0;  ///< rad
  int width = 0;
  int height = 0;

  bool operator==(const LatticeSpec& o) const
  {
    return azimuth_min == o.azimuth_min && azimuth_max == o.azimuth_max && elevation_min == o.elevation_min &&
           elevation_max == o.elevation_max && width == o.width && height == o.height;
  }
  bool operator!=(const LatticeSpec& o) const { return !(*this == o); }
};

/// @brief Lattice centred on the optical axis with the given full field of view in degrees.
LatticeSpec makeLattice(const std::string& name, double fov_azimuth_deg, double fov_elevation_deg, int width,
                        int height, double azimuth_center_deg = 0.0, double elevation_center_deg = 0.0);

/// @brief Field of view and lattice of a Livox sensor: avia, horizon, mid40, mid70, mid360, hap.
/// Lattices keep ~8.5 px/deg, except the 360 deg Mid-360 (5 px/deg) whose points are spread thinner.
/// @throws std::invalid_argument for an unknown name (the message lists the known ones).
LatticeSpec latticePreset(const std::string& sensor);

/// @brief Names accepted by latticePreset().
std::vector<std::string> latticePresetNames();

/// @brief Empty when the lattice is usable, else a message naming the bad value.
std::string validateLattice(const LatticeSpec& spec);

/// Maps directions to lattice pixels and back. Cheap to copy.
///
/// The one projection of the package: the integrator's range image, the segmenter's model pixels,
/// the evaluation's baselines and the tools all go through pixelOf() / pixelOfAngles(), so they
/// share the lattice to the last pixel (test_projection pins every user together). It works in
/// single precision: atan2f is about twice as fast as the double path, and its ~1e-7 rad error is
/// 1/10,000 of a pixel; the lattice bounds and scales are rounded to float once, here.
class SphericalProjection
{
public:
  explicit SphericalProjection(const LatticeSpec& spec);

  const LatticeSpec& spec() const { return spec_; }
  int width() const { return spec_.width; }
  int height() const { return spec_.height; }
  int pixelCount() const { return spec_.width * spec_.height; }

  /// @brief Pixel index (row * width + col) of an (azimuth, elevation) in rad, -1 outside the
  /// field of view. Both borders belong to it: azimuth_max maps to column 0, azimuth_min to
  /// width-1 (the far borders are inclusive: they belong to the last column / row).
  int32_t pixelOfAngles(float azimuth, float elevation) const
  {
    if (!(azimuth >= az_min_ && azimuth <= az_max_ && elevation >= el_min_ && elevation <= el_max_))
      return -1;  // NaN fails every comparison and lands here too
    const int c = std::min(static_cast<int>((az_max_ - azimuth) * az_scale_f_), spec_.width - 1);
    const int r = std::min(static_cast<int>((el_max_ - elevation) * el_scale_f_), spec_.height - 1);
    return r * spec_.width + c;
  }

  /// @brief Pixel index of a return (see isReturn(): call it first), -1 outside the field of view.
  int32_t pixelOf(float x, float y, float z) const
  {
    return pixelOfAngles(std::atan2(y, x), std::atan2(z, std::sqrt(x * x + y * y)));
  }

  /// @brief Pixel of an (azimuth, elevation) in rad; false outside the field of view (pixelOfAngles()).
  bool angleToPixel(double azimuth, double elevation, int* col, int* row) const
  {
    return split(pixelOfAngles(static_cast<float>(azimuth), static_cast<float>(elevation)), col, row);
  }

  /// @brief Pixel of a Cartesian point; false when it is outside the field of view or has zero range.
  bool pointToPixel(float x, float y, float z, int* col, int* row) const
  {
    if (x == 0.f && y == 0.f && z == 0.f)
      return false;
    return split(pixelOf(x, y, z), col, row);
  }

  /// @brief Azimuth and elevation (rad) of the centre of a pixel.
  void pixelToAngle(int col, int row, double* azimuth, double* elevation) const;

  /// @brief Unit direction through the centre of a pixel.
  Eigen::Vector3d pixelDirection(int col, int row) const;

private:
  bool split(int32_t p, int* col, int* row) const
  {
    if (p < 0)
      return false;
    *col = p % spec_.width;
    *row = p / spec_.width;
    return true;
  }

  LatticeSpec spec_;
  double az_scale_;  // columns per rad
  double el_scale_;  // rows per rad
  float az_min_, az_max_, el_min_, el_max_, az_scale_f_, el_scale_f_;  // the lattice in float
};

/// A frame projected onto the lattice.
struct RangeImage
{
  cv::Mat range;                      ///< CV_32FC1, metres, nearest return per pixel, NaN where empty
  std::vector<int32_t> pixel_of_point;  ///< row * width + col per input point, -1 when not projected
  size_t projected = 0;               ///< points that landed in a pixel
  size_t outside_fov = 0;             ///< valid points outside the field of view (counted, not wrapped)
  size_t invalid = 0;                 ///< no-return (0,0,0), NaN or Inf points
  size_t pixels_hit = 0;              ///< pixels with at least one return

  double occupancy() const { return range.total() ? static_cast<double>(pixels_hit) / range.total() : 0.0; }
};

/// @brief Projects every point of a cloud (float32 x, y, z as validated by validateCloud()).
void projectCloud(const SphericalProjection& proj, const PointBuffer& cloud, RangeImage* out);

/// @brief Projects raw xyz triplets (tests, simulator and tools).
void projectPoints(const SphericalProjection& proj, const std::vector<Eigen::Vector3f>& points, RangeImage* out);

/// @brief Pixel (-1 when not a return or outside the field of view) and range (0 when no pixel) of
/// each of the @p n points packed in @p data (float32 x, y, z at @p xyz, @p step bytes apart): the
/// per-point view of projectCloud() without the image, for the baselines and the tools.
void projectPixels(const SphericalProjection& proj, const uint8_t* data, size_t n, uint32_t step,
                   const XyzOffsets& xyz, std::vector<int32_t>* pixel_of_point, std::vector<float>* range);

/// From a pixel to the points that fell in it: the points of pixel p are
/// points[begin[p]] .. points[begin[p+1]-1], in input order (a counting sort of pixel_of_point).
/// Any per-point label in [0, count) groups the same way, negatives left out (the segmenter groups
/// the refinement's objects with it).
struct PixelPointIndex
{
  std::vector<uint32_t> begin;   ///< pixelCount + 1 entries
  std::vector<uint32_t> points;  ///< point indices grouped by pixel

  /// @brief Builds the index from RangeImage::pixel_of_point.
  void build(const std::vector<int32_t>& pixel_of_point, int pixel_count);
};

}  // namespace livox_surveillance
