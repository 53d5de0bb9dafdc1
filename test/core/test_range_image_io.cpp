// The range-image TIFF reader of interpolate_background (loadRangeImage): round trip, and every
// kind of bad file refused with a message naming the file, before any pixel is allocated.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "livox_surveillance/background_interpolation.h"
#include "temp_dir.h"

using namespace livox_surveillance;

namespace
{
// A minimal uncompressed little-endian single-strip TIFF (as test/fuzz/make_seeds.py writes),
// with whatever size, sample layout and pixel bytes a test wants, true or not.
std::string handMadeTiff(uint32_t width, uint32_t height, uint16_t bits, uint16_t samples, uint16_t format,
                         const std::string& pixels)
{
  struct Tag
  {
    uint16_t tag, type;
    uint32_t value;
  };
  const uint32_t data_offset = 8 + 2 + 12 * 10 + 4;
  const std::vector<Tag> tags = {{256, 4, width}, {257, 4, height}, {258, 3, bits},       {259, 3, 1},
                                 {262, 3, 1},     {273, 4, data_offset}, {277, 3, samples}, {278, 4, height},
                                 {279, 4, static_cast<uint32_t>(pixels.size())}, {339, 3, format}};
  std::string out("II*\0", 4);
  auto put = [&](const void* p, size_t n) { out.append(static_cast<const char*>(p), n); };
  const uint32_t ifd = 8;
  put(&ifd, 4);
  const uint16_t n = static_cast<uint16_t>(tags.size());
  put(&n, 2);
  for (const Tag& t : tags)
  {
    const uint32_t count = 1;
    put(&t.tag, 2);
    put(&t.type, 2);
    put(&count, 4);
    if (t.type == 3)
    {
      const uint16_t v = static_cast<uint16_t>(t.value), pad = 0;
      put(&v, 2);
      put(&pad, 2);
    }
    else
      put(&t.value, 4);
  }
  const uint32_t next = 0;
  put(&next, 4);
  return out + pixels;
}

std::string floats(const std::vector<float>& v) { return std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4); }

// The message of the refusal of @p path, or "" when it was read.
std::string refusal(const std::string& path)
{
  try
  {
    loadRangeImage(path);
  }
  catch (const std::runtime_error& e)
  {
    return e.what();
  }
  return "";
}

class RangeImageFile : public ::testing::Test
{
protected:
  std::string write(const std::string& name, const std::string& bytes)
  {
    const std::string path = dir_.file(name);
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  livox_surveillance_test::TempDir dir_{"test_range_image_io"};
};
}  // namespace

TEST_F(RangeImageFile, WhatCvImwriteWritesReadsBackBitIdentical)
{
  cv::Mat range(60, 80, CV_32FC1);
  for (int r = 0; r < range.rows; ++r)
    for (int c = 0; c < range.cols; ++c)
      range.at<float>(r, c) = (r * 7 + c) % 11 == 0 ? std::numeric_limits<float>::quiet_NaN() : 3.25f + r + 0.01f * c;
  const std::string path = dir_.file("range.tiff");
  ASSERT_TRUE(cv::imwrite(path, range));
  const cv::Mat back = loadRangeImage(path);
  ASSERT_EQ(back.type(), CV_32FC1);
  ASSERT_EQ(back.size(), range.size());
  EXPECT_EQ(std::memcmp(back.data, range.data, range.total() * 4), 0);
}

TEST_F(RangeImageFile, AHandMadeFloatTiffReads)
{
  std::vector<float> v(8 * 6);
  for (size_t i = 0; i < v.size(); ++i)
    v[i] = 10.0f + static_cast<float>(i);
  const cv::Mat m = loadRangeImage(write("hand.tiff", handMadeTiff(8, 6, 32, 1, 3, floats(v))));
  ASSERT_EQ(m.size(), cv::Size(8, 6));
  EXPECT_FLOAT_EQ(m.at<float>(5, 7), 57.0f);
}

// A header claiming a huge lattice, in a file of 200 bytes: refused from the header alone
// (OpenCV would allocate up to 2^30 pixels, 4 GiB of floats, before finding the data missing).
TEST_F(RangeImageFile, AHeaderClaimingAHugeImageIsRefusedBeforeAnyAllocation)
{
  for (const auto& size : std::vector<std::pair<uint32_t, uint32_t>>{{60000, 60000}, {16384, 16384}, {1, 20000}, {4294967295u, 1}})
  {
    const std::string path = write("huge.tiff", handMadeTiff(size.first, size.second, 32, 1, 3, floats({1, 2, 3})));
    const std::string e = refusal(path);
    EXPECT_NE(e.find(path), std::string::npos) << e;
    EXPECT_NE(e.find("more than a range image may have"), std::string::npos) << size.first << " x " << size.second << ": " << e;
  }
}

TEST_F(RangeImageFile, BadFilesAreRefusedByName)
{
  const std::vector<float> px(8 * 6, 5.0f);
  struct Case
  {
    std::string name, bytes, expect;
  };
  const std::vector<Case> cases = {
      {"empty.tiff", "", "not a TIFF file"},
      {"text.tiff", "not an image\n", "not a TIFF file"},
      {"png.tiff", std::string("\x89PNG\r\n\x1a\n", 8) + std::string(40, '\0'), "not a TIFF file"},
      {"magic_only.tiff", std::string("II*\0", 4), "not a readable TIFF"},
      {"bad_ifd.tiff", std::string("II*\0\xff\xff\xff\x7f", 8), "not a readable TIFF"},
      {"no_pixels.tiff", handMadeTiff(0, 6, 32, 1, 3, floats(px)), "not a readable TIFF"},  // libtiff refuses a width 0
      {"u16.tiff", handMadeTiff(8, 6, 16, 1, 1, floats(px)), "not a range image"},
      {"int32.tiff", handMadeTiff(8, 6, 32, 1, 2, floats(px)), "not a range image"},
      {"three_floats.tiff", handMadeTiff(8, 6, 32, 3, 3, floats(px)), "not a range image"},
      // The header promises 8 x 6 floats, the file holds 3 of them.
      {"truncated.tiff", handMadeTiff(8, 6, 32, 1, 3, floats({1, 2, 3})), "cannot decode"},
  };
  for (const Case& c : cases)
  {
    const std::string path = write(c.name, c.bytes);
    const std::string e = refusal(path);
    EXPECT_NE(e.find(path), std::string::npos) << c.name << ": " << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.name << ": " << e;
  }
  const std::string missing = refusal(dir_.file("missing.tiff"));
  EXPECT_NE(missing.find("cannot read the file"), std::string::npos) << missing;
}
