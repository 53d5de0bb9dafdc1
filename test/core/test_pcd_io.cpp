// PCD reader: real Livox files (including the malformed-header one PCL refuses) and broken files.
#include <cmath>
#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

#include "temp_dir.h"

#include "test_data.h"

#include "livox_surveillance/pcd_io.h"

using namespace livox_surveillance;

namespace
{
using livox_surveillance_test::dataDir;
}  // namespace

TEST(PcdIo, MalformedHeaderTrustsPoints)
{
  const std::string path = dataDir() + "/mlcc_scene2_mid100middle_10.pcd";
  ASSERT_TRUE(std::ifstream(path).good()) << "real data missing: " << path;
  const PointBuffer b = loadPcd(path);
  ASSERT_EQ(b.size(), 240887u);
  ASSERT_EQ(b.layout.fields.size(), 4u);
  EXPECT_EQ(b.layout.fields[3].name, "intensity");
  // A static scene within the Mid-40 circle (+-19.2 deg nominal, +-19.8 deg measured in this file).
  size_t inside = 0;
  for (size_t i = 0; i < b.size(); ++i)
  {
    const float x = readAt<float>(b.point(i), 0), y = readAt<float>(b.point(i), 4), z = readAt<float>(b.point(i), 8);
    inside += x > 0.f && std::hypot(y, z) / x < std::tan(20.0 * M_PI / 180.0);
  }
  EXPECT_GT(inside, 0.99 * b.size());
}

TEST(PcdIo, AsciiFrame)
{
  const std::string path = dataDir() + "/livox_lane_detection_test_data/lidar1_1589168946_0.pcd";
  ASSERT_TRUE(std::ifstream(path).good()) << "real data missing: " << path;
  const PointBuffer b = loadPcd(path);
  ASSERT_EQ(b.size(), 23986u);
  EXPECT_FLOAT_EQ(readAt<float>(b.point(0), 0), 19.003f);
  EXPECT_FLOAT_EQ(readAt<float>(b.point(0), 12), 3.f);
}

TEST(PcdIo, BrokenFilesThrowNamingTheProblem)
{
  const std::string dir = livox_surveillance_test::scratchDir();
  auto expectError = [&](const std::string& body, const std::string& words) {
    const std::string path = dir + "/broken.pcd";
    std::ofstream(path, std::ios::binary) << body;
    try
    {
      loadPcd(path);
      ADD_FAILURE() << "accepted: " << words;
    }
    catch (const std::runtime_error& e)
    {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  expectError(head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n" + std::string(12, '\0'), "binary data holds 1");
  expectError(head + "WIDTH 2\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n", "disagrees");
  expectError(head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n", "ends after 1");
  expectError(head + "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary_compressed\n", "not supported");
  expectError("VERSION 0.7\nFIELDS x y\nSIZE 4\n", "no DATA");
  // Sizes claimed by the header are checked against the file before anything is allocated
  // (10^10 points would be 120 GB): a clear error, no std::bad_alloc.
  expectError(head + "WIDTH 10000000000\nHEIGHT 1\nPOINTS 10000000000\nDATA binary\n" + std::string(12, '\0'),
              "more than this reader takes");
  expectError(head + "WIDTH 900000000\nHEIGHT 1\nPOINTS 900000000\nDATA binary\n" + std::string(24, '\0'),
              "room for at most 2");
  expectError(head + "WIDTH 0\nHEIGHT 0\nPOINTS 900000000\nDATA ascii\n1 2 3\n", "room for at most 2");
  expectError(head + "WIDTH 4294967296\nHEIGHT 4294967296\nPOINTS 1\nDATA binary\n", "more than this reader takes");
  expectError("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 100000000\nWIDTH 1\nHEIGHT 1\nDATA binary\n",
              "COUNT 100000000");
  EXPECT_THROW(loadPcd(dir + "/does_not_exist.pcd"), std::runtime_error);
}
