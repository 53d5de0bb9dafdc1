// Tests of the .npy reader and of the official Avia pattern's coverage of the Avia lattice.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <unistd.h>
#include <fstream>

#include <gtest/gtest.h>

#include "livox_surveillance/scan_pattern.h"
#include "livox_surveillance/spherical_projection.h"
#include "temp_dir.h"
#include "test_data.h"

using namespace livox_surveillance;
using livox_surveillance_test::dataFile;

namespace
{
ScanPattern avia()
{
  return loadScanPatternNpy({dataFile("scan_patterns/avia_part1of2.npy"), dataFile("scan_patterns/avia_part2of2.npy")},
                            240000.0);
}

/// Occupancy of the lattice after the first @p rows of the pattern hit a unit sphere.
double occupancy(const ScanPattern& p, size_t rows, const SphericalProjection& proj)
{
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(rows);
  for (size_t i = 0; i < rows; ++i)
  {
    const float az = p.azimuth[i], el = p.elevation[i];
    pts.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  }
  RangeImage img;
  projectPoints(proj, pts, &img);
  return img.occupancy();
}

std::string writeTemp(const std::string& bytes)
{
  static const livox_surveillance_test::TempDir dir("livox_npy");  // removed at exit
  static int count = 0;
  const std::string name = dir.file(std::to_string(count++) + ".npy");
  std::ofstream(name, std::ios::binary) << bytes;
  return name;
}

std::string npyHeader(const std::string& dict)
{
  std::string h = dict;
  while ((10 + h.size() + 1) % 64 != 0)
    h += ' ';
  h += '\n';
  std::string out = "\x93NUMPY";
  out += char(1);
  out += char(0);
  out += char(h.size() & 0xff);
  out += char(h.size() >> 8);
  return out + h;
}
}  // namespace

TEST(Npy, ReadsTheOfficialAviaTable)
{
  const ScanPattern p = avia();
  ASSERT_EQ(p.size(), 960000u);
  float az_min = 1e9, az_max = -1e9, el_min = 1e9, el_max = -1e9;
  for (size_t i = 0; i < p.size(); ++i)
  {
    az_min = std::min(az_min, p.azimuth[i]);
    az_max = std::max(az_max, p.azimuth[i]);
    el_min = std::min(el_min, p.elevation[i]);
    el_max = std::max(el_max, p.elevation[i]);
  }
  // The data README: azimuth within +-35.3 deg, elevation within +-38.6 deg.
  EXPECT_NEAR(az_max * 180 / M_PI, 35.3, 0.05);
  EXPECT_NEAR(az_min * 180 / M_PI, -35.3, 0.05);
  EXPECT_NEAR(el_max * 180 / M_PI, 38.6, 0.05);
  EXPECT_NEAR(el_min * 180 / M_PI, -38.6, 0.05);
}

TEST(Npy, ReadsWhatNumpyWritesAndRefusesTheRest)
{
  std::string body(6 * sizeof(float), '\0');
  const float v[6] = {1, 2, 3, 4, 5, 6};
  std::memcpy(&body[0], v, sizeof(v));
  const std::string good = writeTemp(npyHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }") + body);
  const NpyArray a = loadNpyFloat32(good);
  EXPECT_EQ(a.rows, 3u);
  EXPECT_EQ(a.cols, 2u);
  EXPECT_EQ(a.values[5], 6.f);

  auto message = [](const std::string& path) {
    try
    {
      loadNpyFloat32(path);
    }
    catch (const std::runtime_error& e)
    {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("/nonexistent/x.npy").find("cannot open"), std::string::npos);
  EXPECT_NE(message(writeTemp("not numpy at all")).find("bad magic"), std::string::npos);
  EXPECT_NE(message(writeTemp(npyHeader("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }") + body))
                .find("float32"),
            std::string::npos);
  EXPECT_NE(message(writeTemp(npyHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (30, 2), }") + body))
                .find("truncated"),
            std::string::npos);
  EXPECT_NE(message(writeTemp(npyHeader("{'descr': '<f4', 'fortran_order': True, 'shape': (3, 2), }") + body))
                .find("Fortran"),
            std::string::npos);
  EXPECT_THROW(loadScanPatternNpy({good}, 0.0), std::runtime_error);

  // The header's shape is checked against the file's size before anything is allocated
  // (10^12 rows would be 8 TB): the message names the file and both sizes.
  const std::string huge =
      writeTemp(npyHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (1000000000000, 2), }") + body);
  const std::string m = message(huge);
  EXPECT_NE(m.find(huge), std::string::npos) << m;
  EXPECT_NE(m.find("1000000000000 x 2"), std::string::npos) << m;
  EXPECT_NE(m.find("24 bytes"), std::string::npos) << m;
  EXPECT_NE(message(writeTemp(npyHeader("{'descr': '<f4', 'fortran_order': False, 'shape': "
                                        "(99999999999999999999999, 2), }") +
                              body))
                .find("implausibly large"),
            std::string::npos);
  EXPECT_NE(message(writeTemp(npyHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (4000000000, "
                                        "4000000000), }") +
                              body))
                .find("holds 24 bytes"),
            std::string::npos);
}

TEST(Npy, ScanPatternsOutsideRadiansAreRefusedNamingTheRow)
{
  auto pattern = [](float az, float el) {
    std::string body(4 * sizeof(float), '\0');
    const float v[4] = {0.1f, 0.2f, az, el};
    std::memcpy(&body[0], v, sizeof(v));
    return writeTemp(npyHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }") + body);
  };
  EXPECT_EQ(loadScanPatternNpy({pattern(-3.1f, 1.5f)}, 240000.0).azimuth.size(), 2u);
  for (const auto& bad : {std::make_pair(1e30f, 0.f), std::make_pair(0.f, 1e30f), std::make_pair(NAN, 0.f),
                          std::make_pair(0.f, INFINITY), std::make_pair(35.f, 0.f), std::make_pair(0.f, 2.f)})
  {
    const std::string path = pattern(bad.first, bad.second);
    try
    {
      loadScanPatternNpy({path}, 240000.0);
      ADD_FAILURE() << "accepted azimuth " << bad.first << ", elevation " << bad.second;
    }
    catch (const std::runtime_error& e)
    {
      EXPECT_NE(std::string(e.what()).find(path + ": row 1"), std::string::npos) << e.what();
    }
  }
}

TEST(RealData, AviaTableOccupancyOfTheAviaLattice)
{
  // The data README measured 5.8 % after 100 ms and 40.6 % after 1 s on 600 x 660 over 70.4 x 77.2 deg.
  const ScanPattern p = avia();
  const SphericalProjection proj(latticePreset("avia"));
  EXPECT_NEAR(100.0 * occupancy(p, 24000, proj), 5.8, 0.5);
  EXPECT_NEAR(100.0 * occupancy(p, 240000, proj), 40.6, 0.5);
}
