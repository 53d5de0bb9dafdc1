// Tests of the structural validation of received clouds (each malformed case names its problem).
#include <gtest/gtest.h>

#include "livox_surveillance/point_buffer.h"

using namespace livox_surveillance;

namespace
{
CloudShape good(uint32_t n = 10)
{
  CloudShape s;
  s.layout.append("x", kFloat32);
  s.layout.append("y", kFloat32);
  s.layout.append("z", kFloat32);
  s.layout.append("intensity", kFloat32);
  s.width = n;
  s.height = 1;
  s.row_step = n * s.layout.point_step;
  s.data_size = s.row_step;
  return s;
}
}  // namespace

TEST(ValidateCloud, AcceptsAWellFormedCloud)
{
  EXPECT_EQ(validateCloud(good()), "");
  CloudShape padded = good();
  padded.height = 2;
  padded.width = 5;
  padded.row_step = 5 * padded.layout.point_step + 8;  // padded rows are legal
  padded.data_size = padded.row_step * 2;
  EXPECT_EQ(validateCloud(padded), "");
}

TEST(ValidateCloud, NamesEachProblem)
{
  CloudShape s = good();
  s.layout.fields.erase(s.layout.fields.begin() + 2);
  EXPECT_EQ(validateCloud(s), "missing field 'z'");

  s = good();
  s.layout.fields[0].datatype = kFloat64;
  EXPECT_NE(validateCloud(s).find("field 'x' must be FLOAT32"), std::string::npos);

  s = good();
  s.layout.fields[1].datatype = 42;
  EXPECT_NE(validateCloud(s).find("unknown datatype 42"), std::string::npos);

  s = good();
  s.layout.point_step = 12;
  s.row_step = s.width * 12;
  s.data_size = s.row_step;
  EXPECT_NE(validateCloud(s).find("point_step 12 is smaller than field 'intensity'"), std::string::npos);

  s = good();
  s.data_size -= 3;
  EXPECT_NE(validateCloud(s).find("data has"), std::string::npos);

  s = good();
  s.row_step = 7;
  EXPECT_NE(validateCloud(s).find("row_step 7"), std::string::npos);

  s = good();
  s.is_bigendian = true;
  EXPECT_NE(validateCloud(s).find("big-endian"), std::string::npos);

  s = good();
  s.layout.point_step = 0;
  EXPECT_NE(validateCloud(s), "");
}

TEST(PointLayout, AppendAlignsAndFinds)
{
  PointLayout l;
  l.append("a", kUint8);
  l.append("b", kFloat32);
  l.append("c", kFloat64);
  EXPECT_EQ(l.fields[1].offset, 4u);
  EXPECT_EQ(l.fields[2].offset, 8u);
  EXPECT_EQ(l.point_step, 16u);
  EXPECT_EQ(l.find("c"), 2);
  EXPECT_EQ(l.find("nope"), -1);
  EXPECT_EQ(fieldTypeSize(99), 0u);
  EXPECT_EQ(fieldTypeName(kUint16), "UINT16");
}
