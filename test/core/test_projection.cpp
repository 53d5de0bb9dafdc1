// Tests of the spherical lattice: presets, round trips, borders, range images, real Horizon frames.
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/spherical_projection.h"
#include "test_data.h"

using namespace livox_surveillance;

namespace
{
constexpr double kDeg = M_PI / 180.0;
}

TEST(Lattice, AviaPresetMatchesTheDataSheet)
{
  const LatticeSpec s = latticePreset("avia");
  EXPECT_EQ(s.width, 600);
  EXPECT_EQ(s.height, 660);
  EXPECT_NEAR((s.azimuth_max - s.azimuth_min) / kDeg, 70.4, 1e-9);
  EXPECT_NEAR((s.elevation_max - s.elevation_min) / kDeg, 77.2, 1e-9);
  EXPECT_NEAR(s.width / 70.4, 8.52, 0.01);
  EXPECT_NEAR(s.height / 77.2, 8.55, 0.01);
}

TEST(Lattice, EveryPresetIsValidAndUnknownNamesAreRefused)
{
  for (const std::string& name : latticePresetNames())
    EXPECT_EQ(validateLattice(latticePreset(name)), "") << name;
  try
  {
    latticePreset("velodyne");
    FAIL() << "an unknown preset must throw";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("velodyne"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("avia"), std::string::npos);
  }
}

TEST(Lattice, NonsenseGeometryIsRefusedWithTheBadValue)
{
  EXPECT_NE(validateLattice(makeLattice("x", 0.0, 10, 10, 10)).find("azimuth field of view"), std::string::npos);
  EXPECT_NE(validateLattice(makeLattice("x", 400.0, 10, 10, 10)).find("azimuth"), std::string::npos);
  EXPECT_NE(validateLattice(makeLattice("x", 10, -5, 10, 10)).find("elevation field of view"), std::string::npos);
  EXPECT_NE(validateLattice(makeLattice("x", 10, 10, 0, 10)).find("width"), std::string::npos);
  EXPECT_NE(validateLattice(makeLattice("x", 10, 10, 10, 100000)).find("height"), std::string::npos);
  EXPECT_NE(validateLattice(makeLattice("x", 10, 10, 15000, 15000)).find("50 million"), std::string::npos);
  EXPECT_NE(validateLattice(makeLattice("x", 10, std::numeric_limits<double>::quiet_NaN(), 10, 10)), "");
  EXPECT_THROW(SphericalProjection(makeLattice("x", 10, 10, -1, 10)), std::invalid_argument);
}

TEST(Projection, PixelDirectionPixelRoundTripOnEveryPreset)
{
  for (const std::string& name : latticePresetNames())
  {
    const SphericalProjection proj(latticePreset(name));
    for (int r = 0; r < proj.height(); ++r)
      for (int c = 0; c < proj.width(); ++c)
      {
        const Eigen::Vector3d d = proj.pixelDirection(c, r);
        ASSERT_NEAR(d.norm(), 1.0, 1e-12);
        int c2 = -1, r2 = -1;
        // Through the pixel centre at several ranges: always the same pixel.
        for (double range : {0.5, 7.0, 250.0})
        {
          const Eigen::Vector3d p = d * range;
          ASSERT_TRUE(proj.pointToPixel(p.x(), p.y(), p.z(), &c2, &r2)) << name << " " << c << "," << r;
          ASSERT_EQ(c2, c) << name;
          ASSERT_EQ(r2, r) << name;
        }
      }
  }
}

namespace
{
// Points along pixel centres, exactly along every column and row border (and one float step to
// either side of it), at several ranges, plus random directions over and around the field of view.
std::vector<Eigen::Vector3f> probePoints(const SphericalProjection& proj, std::mt19937* rng)
{
  const LatticeSpec& s = proj.spec();
  std::vector<Eigen::Vector3f> pts;
  auto add = [&](double az, double el) {
    for (float range : {0.5f, 7.f, 250.f})
    {
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      pts.push_back((d * range).cast<float>());
    }
  };
  const double daz = (s.azimuth_max - s.azimuth_min) / s.width, del = (s.elevation_max - s.elevation_min) / s.height;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int c = 0; c <= s.width; ++c)  // column borders, at random elevations
    for (int k = 0; k < 2; ++k)
    {
      const float az = static_cast<float>(s.azimuth_max - c * daz);
      const double el = s.elevation_min + u(*rng) * (s.elevation_max - s.elevation_min);
      for (float a : {std::nextafter(az, -10.f), az, std::nextafter(az, 10.f)})
        add(a, el);
    }
  for (int r = 0; r <= s.height; ++r)  // row borders, at random azimuths
    for (int k = 0; k < 2; ++k)
    {
      const float el = static_cast<float>(s.elevation_max - r * del);
      const double az = s.azimuth_min + u(*rng) * (s.azimuth_max - s.azimuth_min);
      for (float e : {std::nextafter(el, -10.f), el, std::nextafter(el, 10.f)})
        add(az, e);
    }
  for (int r = 0; r < s.height; r += 7)  // pixel centres
    for (int c = 0; c < s.width; c += 5)
    {
      double az, el;
      proj.pixelToAngle(c, r, &az, &el);
      add(az, el);
    }
  std::normal_distribution<float> g(0.f, 1.f);  // random directions, inside and outside
  for (int i = 0; i < 100000; ++i)
    pts.emplace_back(g(*rng) * 10.f, g(*rng) * 10.f, g(*rng) * 10.f);
  return pts;
}
}  // namespace

// The integrator's range image (projectCloud), the tools' per-point pixels (projectPixels),
// pointToPixel and the segmenter's model pixels are one projection: they agree on every point,
// including points exactly on pixel borders, on every preset.
TEST(Projection, EveryUserAgreesOnEveryPixelOfEveryPreset)
{
  std::mt19937 rng(8);
  for (const std::string& name : latticePresetNames())
  {
    const SphericalProjection proj(latticePreset(name));
    const std::vector<Eigen::Vector3f> pts = probePoints(proj, &rng);
    PointBuffer cloud;
    cloud.layout.append("x", kFloat32);
    cloud.layout.append("y", kFloat32);
    cloud.layout.append("z", kFloat32);
    cloud.data.resize(pts.size() * cloud.layout.point_step);
    for (size_t i = 0; i < pts.size(); ++i)
      std::memcpy(cloud.point(i), pts[i].data(), 12);

    RangeImage image;
    projectCloud(proj, cloud, &image);
    std::vector<int32_t> pixels;
    std::vector<float> range;
    projectPixels(proj, cloud.data.data(), cloud.size(), cloud.layout.point_step, xyzOffsets(cloud.layout), &pixels,
                  &range);
    // The weather filters take points out of the model (lastPixels() -1: removed as noise), and
    // these probes, scattered at random, are isolated noise to DROR: off, this test is about the
    // projection.
    SegmenterConfig config;
    config.noise.dror = config.noise.volume = config.noise.persistence = false;
    BackgroundSegmenter segmenter(proj.spec(), config);
    segmenter.segment(cloud, 0, "probe");
    const std::vector<int32_t>& model_pixels = segmenter.lastPixels();
    ASSERT_EQ(model_pixels.size(), pts.size());

    size_t inside = 0, borders_checked = 0;
    for (size_t i = 0; i < pts.size(); ++i)
    {
      int c = -1, r = -1;
      const int32_t p = proj.pointToPixel(pts[i].x(), pts[i].y(), pts[i].z(), &c, &r) ? r * proj.width() + c : -1;
      ASSERT_EQ(image.pixel_of_point[i], p) << name << " point " << i;
      ASSERT_EQ(pixels[i], p) << name << " point " << i;
      ASSERT_EQ(model_pixels[i], p) << name << " point " << i;
      inside += p >= 0;
      if (p >= 0)
      {
        ASSERT_LT(c, proj.width());
        ASSERT_LT(r, proj.height());
        ASSERT_FLOAT_EQ(range[i], pts[i].norm());
        ++borders_checked;
      }
    }
    EXPECT_GT(inside, pts.size() / 10) << name;
    EXPECT_GT(borders_checked, 0u);
  }
}

TEST(Projection, ImageOrientationIsLeftUp)
{
  const SphericalProjection proj(latticePreset("avia"));
  int c, r;
  ASSERT_TRUE(proj.pointToPixel(10.f, 0.f, 0.f, &c, &r));
  EXPECT_EQ(c, 300);
  EXPECT_EQ(r, 330);
  ASSERT_TRUE(proj.pointToPixel(10.f, 3.f, 0.f, &c, &r));  // +y is left
  EXPECT_LT(c, 300);
  ASSERT_TRUE(proj.pointToPixel(10.f, 0.f, 3.f, &c, &r));  // +z is up
  EXPECT_LT(r, 330);
}

TEST(Projection, FieldOfViewBordersAreInclusiveAndBeyondIsOutside)
{
  const LatticeSpec s = latticePreset("avia");
  const SphericalProjection proj(s);
  int c, r;
  ASSERT_TRUE(proj.angleToPixel(s.azimuth_max, 0.0, &c, &r));
  EXPECT_EQ(c, 0);
  ASSERT_TRUE(proj.angleToPixel(s.azimuth_min, 0.0, &c, &r));
  EXPECT_EQ(c, s.width - 1);
  ASSERT_TRUE(proj.angleToPixel(0.0, s.elevation_max, &c, &r));
  EXPECT_EQ(r, 0);
  ASSERT_TRUE(proj.angleToPixel(0.0, s.elevation_min, &c, &r));
  EXPECT_EQ(r, s.height - 1);
  // The projection works in float: one float step beyond a border is outside.
  const float inf = std::numeric_limits<float>::infinity();
  auto beyond = [&](double border, float direction) { return std::nextafter(static_cast<float>(border), direction); };
  EXPECT_FALSE(proj.angleToPixel(beyond(s.azimuth_max, inf), 0.0, &c, &r));
  EXPECT_FALSE(proj.angleToPixel(beyond(s.azimuth_min, -inf), 0.0, &c, &r));
  EXPECT_FALSE(proj.angleToPixel(0.0, beyond(s.elevation_max, inf), &c, &r));
  EXPECT_FALSE(proj.angleToPixel(0.0, beyond(s.elevation_min, -inf), &c, &r));
  // Behind the sensor must not wrap into the image.
  EXPECT_FALSE(proj.pointToPixel(-10.f, 0.f, 0.f, &c, &r));
  EXPECT_FALSE(proj.pointToPixel(0.f, 0.f, 0.f, &c, &r));
}

TEST(Projection, FullCircleLatticeCoversEveryAzimuth)
{
  const SphericalProjection proj(latticePreset("mid360"));
  int c, r;
  for (double az = -180.0; az <= 180.0; az += 0.25)
    ASSERT_TRUE(proj.angleToPixel(az * kDeg, 10 * kDeg, &c, &r)) << az;
  ASSERT_TRUE(proj.pointToPixel(-10.f, 0.f, 1.f, &c, &r));  // behind is inside for a 360 deg sensor
}

TEST(Projection, RangeImageKeepsNearestReturnAndCountsEverything)
{
  const SphericalProjection proj(latticePreset("avia"));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<Eigen::Vector3f> pts = {
      {10.f, 0.f, 0.f},   // pixel A, 10 m
      {5.f, 0.f, 0.f},    // pixel A, 5 m: nearer, wins
      {20.f, 0.f, 0.f},   // pixel A, 20 m
      {0.f, 0.f, 0.f},    // no return
      {nan, 1.f, 1.f},    // NaN
      {inf, 1.f, 1.f},    // Inf
      {-3.f, 0.f, 0.f},   // behind: outside
      {10.f, 2.f, 1.f},   // pixel B
  };
  RangeImage img;
  projectPoints(proj, pts, &img);
  EXPECT_EQ(img.invalid, 3u);
  EXPECT_EQ(img.outside_fov, 1u);
  EXPECT_EQ(img.projected, 4u);
  EXPECT_EQ(img.pixels_hit, 2u);
  ASSERT_EQ(img.pixel_of_point.size(), pts.size());
  const int a = img.pixel_of_point[0];
  EXPECT_EQ(img.pixel_of_point[1], a);
  EXPECT_EQ(img.pixel_of_point[2], a);
  for (int i : {3, 4, 5, 6})
    EXPECT_EQ(img.pixel_of_point[i], -1);
  EXPECT_FLOAT_EQ(img.range.ptr<float>()[a], 5.f);
  EXPECT_NEAR(img.range.ptr<float>()[img.pixel_of_point[7]], std::sqrt(105.f), 1e-5);
  int nan_pixels = 0;
  for (int p = 0; p < proj.pixelCount(); ++p)
    nan_pixels += std::isnan(img.range.ptr<float>()[p]);
  EXPECT_EQ(nan_pixels, proj.pixelCount() - 2);

  PixelPointIndex index;
  index.build(img.pixel_of_point, proj.pixelCount());
  ASSERT_EQ(index.begin[a + 1] - index.begin[a], 3u);
  EXPECT_EQ(index.points[index.begin[a]], 0u);  // input order within the pixel
  EXPECT_EQ(index.points[index.begin[a] + 1], 1u);
  EXPECT_EQ(index.points[index.begin[a] + 2], 2u);
  EXPECT_EQ(index.points.size(), 4u);
}

TEST(RealData, HorizonFramesProjectInsideTheHorizonLattice)
{
  const SphericalProjection proj(latticePreset("horizon"));
  // Lidar 1: the counts given by the data's README.
  const auto pts = livox_surveillance_test::readAsciiPcdXyz(
      livox_surveillance_test::dataFile("livox_lane_detection_test_data/lidar1_1589168946_0.pcd"));
  RangeImage img;
  projectPoints(proj, pts, &img);
  EXPECT_EQ(pts.size(), 23986u);
  EXPECT_EQ(img.invalid, 8619u);
  EXPECT_EQ(img.projected, 15367u);
  EXPECT_EQ(img.outside_fov, 0u);
  for (int n = 2; n <= 5; ++n)
  {
    const auto p = livox_surveillance_test::readAsciiPcdXyz(livox_surveillance_test::dataFile(
        "livox_lane_detection_test_data/lidar" + std::to_string(n) + "_1589168946_0.pcd"));
    projectPoints(proj, p, &img);
    EXPECT_EQ(img.outside_fov, 0u) << "lidar " << n;
    EXPECT_EQ(img.projected + img.invalid, p.size()) << "lidar " << n;
  }
}
