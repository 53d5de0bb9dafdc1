// Tests of scan sources: the official Avia table, Livox CSV tables, looping, and the built-in rosette.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "temp_dir.h"

#include "livox_surveillance/scan_pattern.h"
#include "livox_surveillance/spherical_projection.h"
#include "test_data.h"

using namespace livox_surveillance;
using livox_surveillance_test::dataFile;

namespace
{
struct Coverage
{
  double occupancy = 0.0;     // fraction of lattice pixels hit
  double centre_to_left = 0;  // hits per pixel in the central 50x50 over those of the leftmost 50 columns
};

Coverage coverage(const ScanSource& scan, size_t n)
{
  const SphericalProjection proj(latticePreset("avia"));
  const int w = proj.width(), h = proj.height();
  std::vector<uint32_t> hits(proj.pixelCount(), 0);
  for (size_t i = 0; i < n; ++i)
  {
    float az, el;
    uint8_t line;
    scan.direction(i, &az, &el, &line);
    int c, r;
    if (proj.angleToPixel(az, el, &c, &r))
      ++hits[r * w + c];
  }
  Coverage cov;
  size_t occupied = 0;
  double centre = 0, left = 0;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
    {
      const uint32_t v = hits[r * w + c];
      occupied += v > 0;
      if (c < 50)
        left += v;
      if (std::abs(c - w / 2 + 0.5) < 25 && std::abs(r - h / 2 + 0.5) < 25)
        centre += v;
    }
  cov.occupancy = static_cast<double>(occupied) / proj.pixelCount();
  cov.centre_to_left = (centre / 2500.0) / std::max(left / (50.0 * h), 1e-9);
  return cov;
}

ScanSource aviaTable()
{
  const std::vector<std::string> parts = {dataFile("scan_patterns/avia_part1of2.npy"),
                                          dataFile("scan_patterns/avia_part2of2.npy")};
  return ScanSource::fromTable(loadScanPatternNpy(parts, sensorPointRate("avia")), sensorBeams("avia"));
}

std::string tempPath(const std::string& name)
{
  return livox_surveillance_test::scratchDir() + "/" + name;
}
}  // namespace

TEST(ScanSource, OfficialAviaTableMatchesTheDataReadme)
{
  const ScanSource table = aviaTable();
  ASSERT_EQ(table.tableSize(), 960000u);
  const Coverage c100 = coverage(table, 24000), c1000 = coverage(table, 240000);
  EXPECT_NEAR(c100.occupancy, 0.058, 0.002);
  EXPECT_NEAR(c1000.occupancy, 0.406, 0.002);
  EXPECT_NEAR(c1000.centre_to_left, 17.0, 1.5);
}

TEST(ScanSource, RosetteModelMatchesTheOfficialAviaTable)
{
  const ScanSource table = aviaTable();
  const ScanSource model = ScanSource::fromModel(RosetteModel::avia());
  EXPECT_EQ(model.beams(), 6);
  EXPECT_DOUBLE_EQ(model.pointRate(), 240000.0);
  for (size_t n : {24000u, 240000u})
  {
    const Coverage t = coverage(table, n), m = coverage(model, n);
    std::printf("%zu points: occupancy table %.2f %%, model %.2f %%; centre/left hits per pixel table %.1f, model %.1f\n",
                n, 100 * t.occupancy, 100 * m.occupancy, t.centre_to_left, m.centre_to_left);
    EXPECT_NEAR(m.occupancy / t.occupancy, 1.0, 0.10) << n << " points: model " << m.occupancy << " table "
                                                      << t.occupancy;
    const double ratio = m.centre_to_left / t.centre_to_left;
    EXPECT_GT(ratio, 1.0 / 1.5) << n << " points: centre/left model " << m.centre_to_left << " table "
                                << t.centre_to_left;
    EXPECT_LT(ratio, 1.5) << n << " points: centre/left model " << m.centre_to_left << " table "
                          << t.centre_to_left;
  }
}

TEST(ScanSource, RosetteIsNonRepetitiveOverAFrame)
{
  // Consecutive 100 ms frames must light different pixels (what makes NRCS integrate).
  const ScanSource model = ScanSource::fromModel(RosetteModel::avia());
  const SphericalProjection proj(latticePreset("avia"));
  std::vector<uint8_t> a(proj.pixelCount(), 0);
  size_t same = 0, total = 0;
  for (size_t i = 0; i < 48000; ++i)
  {
    float az, el;
    uint8_t line;
    model.direction(i, &az, &el, &line);
    EXPECT_EQ(line, i % 6);
    int c, r;
    if (!proj.angleToPixel(az, el, &c, &r))
      continue;
    if (i < 24000)
      a[r * proj.width() + c] = 1;
    else
    {
      same += a[r * proj.width() + c];
      ++total;
    }
  }
  EXPECT_LT(static_cast<double>(same) / total, 0.5);
}

TEST(ScanSource, TableLoopsWhenItEnds)
{
  ScanPattern p;
  p.azimuth = {0.1f, 0.2f, 0.3f};
  p.elevation = {-0.1f, -0.2f, -0.3f};
  p.point_rate = 100.0;
  const ScanSource s = ScanSource::fromTable(p, 1);
  float az, el;
  uint8_t line;
  s.direction(7, &az, &el, &line);
  EXPECT_FLOAT_EQ(az, 0.2f);
  EXPECT_FLOAT_EQ(el, -0.2f);
  EXPECT_THROW(ScanSource::fromTable(ScanPattern(), 1), std::invalid_argument);
  EXPECT_THROW(ScanSource::fromTable(p, 0), std::invalid_argument);
}

TEST(ScanSource, PointRatesOfTheSensors)
{
  EXPECT_EQ(sensorPointRate("avia"), 240000.0);
  EXPECT_EQ(sensorPointRate("horizon"), 240000.0);
  EXPECT_EQ(sensorPointRate("mid40"), 100000.0);
  EXPECT_EQ(sensorPointRate("mid70"), 100000.0);
  EXPECT_EQ(sensorPointRate("mid360"), 200000.0);
  EXPECT_EQ(sensorPointRate("hap"), 452000.0);
  EXPECT_THROW(sensorPointRate("velodyne"), std::invalid_argument);
}

TEST(ScanSource, LivoxCsvTable)
{
  const std::string path = tempPath("pattern.csv");
  {
    std::ofstream f(path);
    f << "Time/s,Azimuth/deg,Zenith/deg\n0.0,10.0,80.0\n0.00001,-20.0,95.5\n";
  }
  const ScanPattern p = loadScanPattern({path}, 100000.0);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR(p.azimuth[0], 10.0 * M_PI / 180, 1e-6);
  EXPECT_NEAR(p.elevation[0], 10.0 * M_PI / 180, 1e-6);
  EXPECT_NEAR(p.azimuth[1], -20.0 * M_PI / 180, 1e-6);
  EXPECT_NEAR(p.elevation[1], -5.5 * M_PI / 180, 1e-6);
  EXPECT_EQ(p.point_rate, 100000.0);
  // Windows line ends and padded cells, as spreadsheets write them.
  {
    std::ofstream f(path);
    f << "Time/s,Azimuth/deg,Zenith/deg\r\n 0.0 ,10.0\t,80.0\r\n";
  }
  const ScanPattern q = loadScanPattern({path}, 100000.0);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_NEAR(q.azimuth[0], 10.0 * M_PI / 180, 1e-6);
}

TEST(ScanSource, BadCsvNamesFileAndLine)
{
  const std::string path = tempPath("bad.csv");
  {
    std::ofstream f(path);
    f << "Time/s,Azimuth/deg,Zenith/deg\n0.0,10.0,80.0\n0.1,abc,80\n";
  }
  try
  {
    loadScanPatternCsv(path, 1000.0);
    FAIL() << "a bad row was accepted";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find(path + ":3"), std::string::npos) << e.what();
  }
  for (const char* cell : {"nan", "inf", "1e999", "1.5x", ""})
  {
    {
      std::ofstream f(path);
      f << "Time/s,Azimuth/deg,Zenith/deg\n0.0,10.0,80.0\n0.1," << cell << ",80\n";
    }
    try
    {
      loadScanPatternCsv(path, 1000.0);
      ADD_FAILURE() << "an azimuth of '" << cell << "' was accepted";
    }
    catch (const std::runtime_error& e)
    {
      EXPECT_NE(std::string(e.what()).find(path + ":3"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(loadScanPatternCsv(tempPath("does_not_exist.csv"), 1000.0), std::runtime_error);
  EXPECT_THROW(loadScanPattern({tempPath("x.txt")}, 1000.0), std::runtime_error);
  // Angles outside a sphere are a table in other units or a corrupt file, not a pattern.
  {
    std::ofstream f(path);
    f << "Time/s,Azimuth/deg,Zenith/deg\n0.0,10.0,80.0\n0.1,1e30,80\n";
  }
  try
  {
    loadScanPatternCsv(path, 1000.0);
    FAIL() << "an azimuth of 1e30 deg was accepted";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find(path + ":3: azimuth"), std::string::npos) << e.what();
  }
}
