// Spherical lattice presets, pixel <-> direction mapping and range-image projection.
#include "livox_surveillance/spherical_projection.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace livox_surveillance
{
namespace
{
constexpr double kDeg = M_PI / 180.0;
}  // namespace

LatticeSpec makeLattice(const std::string& name, double fov_az_deg, double fov_el_deg, int width, int height,
                        double az_center_deg, double el_center_deg)
{
  LatticeSpec s;
  s.name = name;
  s.azimuth_min = (az_center_deg - fov_az_deg / 2.0) * kDeg;
  s.azimuth_max = (az_center_deg + fov_az_deg / 2.0) * kDeg;
  s.elevation_min = (el_center_deg - fov_el_deg / 2.0) * kDeg;
  s.elevation_max = (el_center_deg + fov_el_deg / 2.0) * kDeg;
  s.width = width;
  s.height = height;
  return s;
}

std::vector<std::string> latticePresetNames()
{
  return {"avia", "horizon", "mid40", "mid70", "mid360", "hap"};
}

LatticeSpec latticePreset(const std::string& sensor)
{
  // Fields of view from Livox's data sheets, widened where real data reaches past them: the
  // real Horizon frames of the Livox lane-detection sample span up to 82.1 x 28.1 deg (data
  // sheet: 81.7 x 25.1), the official Mid-360 table -7.2..52.2 deg and the HAP table
  // 120.5 x 26.5 deg. The Avia keeps its nominal 70.4 x 77.2 deg (its table reaches +-35.31 deg
  // in azimuth: the few rows past +-35.2 deg are counted as outside, as they must be).
  if (sensor == "avia")
    return makeLattice(sensor, 70.4, 77.2, 600, 660);
  if (sensor == "horizon")
    return makeLattice(sensor, 83.7, 29.0, 712, 247);
  if (sensor == "mid40")
    return makeLattice(sensor, 38.4, 38.4, 326, 326);
  if (sensor == "mid70")
    return makeLattice(sensor, 70.4, 70.4, 600, 600);
  if (sensor == "mid360")
    return makeLattice(sensor, 360.0, 60.0, 1800, 300, 0.0, 22.5);
  if (sensor == "hap")
    return makeLattice(sensor, 122.0, 27.0, 1037, 230);
  std::ostringstream msg;
  msg << "unknown sensor preset '" << sensor << "'; known presets:";
  for (const auto& n : latticePresetNames())
    msg << " " << n;
  throw std::invalid_argument(msg.str());
}

std::string validateLattice(const LatticeSpec& s)
{
  std::ostringstream err;
  const double fov_az = (s.azimuth_max - s.azimuth_min) / kDeg;
  const double fov_el = (s.elevation_max - s.elevation_min) / kDeg;
  if (!std::isfinite(fov_az) || fov_az <= 0.0 || fov_az > 360.0 + 1e-9)
    err << "azimuth field of view must be in (0, 360] deg, got " << fov_az;
  else if (s.azimuth_min < -M_PI - 1e-9 || s.azimuth_max > M_PI + 1e-9)
    err << "azimuth range must lie within [-180, 180] deg, got [" << s.azimuth_min / kDeg << ", "
        << s.azimuth_max / kDeg << "]";
  else if (!std::isfinite(fov_el) || fov_el <= 0.0 || fov_el > 180.0 + 1e-9)
    err << "elevation field of view must be in (0, 180] deg, got " << fov_el;
  else if (s.elevation_min < -M_PI / 2 - 1e-9 || s.elevation_max > M_PI / 2 + 1e-9)
    err << "elevation range must lie within [-90, 90] deg, got [" << s.elevation_min / kDeg << ", "
        << s.elevation_max / kDeg << "]";
  else if (s.width < 1 || s.width > 20000)
    err << "lattice width must be in [1, 20000], got " << s.width;
  else if (s.height < 1 || s.height > 20000)
    err << "lattice height must be in [1, 20000], got " << s.height;
  else if (static_cast<int64_t>(s.width) * s.height > 50000000)
    err << "lattice of " << s.width << " x " << s.height << " pixels exceeds 50 million pixels";
  return err.str();
}

SphericalProjection::SphericalProjection(const LatticeSpec& spec)
  : spec_(spec)
  , az_scale_(spec.width / (spec.azimuth_max - spec.azimuth_min))
  , el_scale_(spec.height / (spec.elevation_max - spec.elevation_min))
  , az_min_(static_cast<float>(spec.azimuth_min))
  , az_max_(static_cast<float>(spec.azimuth_max))
  , el_min_(static_cast<float>(spec.elevation_min))
  , el_max_(static_cast<float>(spec.elevation_max))
  , az_scale_f_(static_cast<float>(az_scale_))
  , el_scale_f_(static_cast<float>(el_scale_))
{
  const std::string err = validateLattice(spec);
  if (!err.empty())
    throw std::invalid_argument("invalid lattice '" + spec.name + "': " + err);
}

void SphericalProjection::pixelToAngle(int col, int row, double* az, double* el) const
{
  *az = spec_.azimuth_max - (col + 0.5) / az_scale_;
  *el = spec_.elevation_max - (row + 0.5) / el_scale_;
}

Eigen::Vector3d SphericalProjection::pixelDirection(int col, int row) const
{
  double az, el;
  pixelToAngle(col, row, &az, &el);
  return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

namespace
{
template <typename GetXyz>
void projectImpl(const SphericalProjection& proj, size_t n, GetXyz get, RangeImage* out)
{
  out->range.create(proj.height(), proj.width(), CV_32FC1);
  out->range.setTo(std::numeric_limits<float>::quiet_NaN());
  out->pixel_of_point.assign(n, -1);
  out->projected = out->outside_fov = out->invalid = out->pixels_hit = 0;
  float* img = out->range.ptr<float>();
  for (size_t i = 0; i < n; ++i)
  {
    float x, y, z;
    get(i, &x, &y, &z);
    if (!isReturn(x, y, z))
    {
      ++out->invalid;
      continue;
    }
    const int32_t p = proj.pixelOf(x, y, z);
    if (p < 0)
    {
      ++out->outside_fov;
      continue;
    }
    out->pixel_of_point[i] = p;
    ++out->projected;
    const float d = std::sqrt(x * x + y * y + z * z);
    float& px = img[p];
    if (std::isnan(px))
    {
      px = d;
      ++out->pixels_hit;
    }
    else if (d < px)
      px = d;
  }
}
}  // namespace

void projectCloud(const SphericalProjection& proj, const PointBuffer& cloud, RangeImage* out)
{
  const XyzOffsets o = xyzOffsets(cloud.layout);
  projectImpl(proj, cloud.size(),
              [&](size_t i, float* x, float* y, float* z) {
                const uint8_t* p = cloud.point(i);
                *x = readAt<float>(p, o.x);
                *y = readAt<float>(p, o.y);
                *z = readAt<float>(p, o.z);
              },
              out);
}

void projectPoints(const SphericalProjection& proj, const std::vector<Eigen::Vector3f>& pts, RangeImage* out)
{
  projectImpl(proj, pts.size(),
              [&](size_t i, float* x, float* y, float* z) {
                *x = pts[i].x();
                *y = pts[i].y();
                *z = pts[i].z();
              },
              out);
}

void projectPixels(const SphericalProjection& proj, const uint8_t* data, size_t n, uint32_t step,
                   const XyzOffsets& xyz, std::vector<int32_t>* pixel_of_point, std::vector<float>* range)
{
  pixel_of_point->assign(n, -1);
  range->assign(n, 0.f);
  for (size_t i = 0; i < n; ++i)
  {
    const uint8_t* pt = data + i * step;
    const float x = readAt<float>(pt, xyz.x), y = readAt<float>(pt, xyz.y), z = readAt<float>(pt, xyz.z);
    if (!isReturn(x, y, z))
      continue;
    const int32_t p = proj.pixelOf(x, y, z);
    if (p < 0)
      continue;
    (*pixel_of_point)[i] = p;
    (*range)[i] = std::sqrt(x * x + y * y + z * z);
  }
}

void PixelPointIndex::build(const std::vector<int32_t>& pixel_of_point, int pixel_count)
{
  begin.assign(static_cast<size_t>(pixel_count) + 1, 0);
  size_t valid = 0;
  for (int32_t p : pixel_of_point)
    if (p >= 0)
    {
      ++begin[p + 1];
      ++valid;
    }
  for (int p = 0; p < pixel_count; ++p)
    begin[p + 1] += begin[p];
  points.resize(valid);
  std::vector<uint32_t> cursor(begin.begin(), begin.end() - 1);
  for (size_t i = 0; i < pixel_of_point.size(); ++i)
    if (pixel_of_point[i] >= 0)
      points[cursor[pixel_of_point[i]]++] = static_cast<uint32_t>(i);
}

}  // namespace livox_surveillance
