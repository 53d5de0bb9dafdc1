// Tests of the driver-compatible messages, bag input under driver type names, and the shared
// driver-message -> frame path with malformed input.
#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>
#include <rosbag/bag.h>

#include "../core/temp_dir.h"
#include "../rostest/test_helpers.h"
#include "livox_surveillance/CustomMsg.h"
#include "livox_surveillance/CustomPoint.h"
#include "livox_surveillance/ros/bag_input.h"
#include "livox_surveillance/ros/frame_assembler.h"
#include "livox_surveillance/ros/serialized_check.h"

using namespace livox_surveillance;
using livox_surveillance_test::asForeignType;
using livox_surveillance_test::makeCloud;
using livox_surveillance_test::makeCustom;

namespace
{
constexpr uint64_t kT0 = 1700000000000000000ULL;  // a window border

AssemblerOptions options()
{
  return AssemblerOptions();
}
}  // namespace

TEST(Messages, Md5SumsAreTheLivoxDriversOwn)
{
  EXPECT_STREQ(ros::message_traits::MD5Sum<CustomMsg>::value(), "e4d6829bdfe657cb6c21a746c86b21a6");
  EXPECT_STREQ(ros::message_traits::MD5Sum<CustomPoint>::value(), "109a3cc548bb1f96626be89a5008bd6d");
}

class DriverBag : public ::testing::TestWithParam<std::string>
{
};

TEST_P(DriverBag, IsReadBackThroughTheIntegrator)
{
  const std::string type = GetParam();
  const std::string path = livox_surveillance_test::scratchDir() + "/" + type.substr(0, type.find('/')) + ".bag";
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (int k = 0; k < 30; ++k)  // 30 packets of 10 ms (1000 points, 10 us apart) = 300 ms
    {
      const CustomMsg m = makeCustom(kT0 + k * 10000000ULL, 1000, static_cast<float>(k));
      bag.write("/livox/lidar", m.header.stamp, asForeignType(m, type));
    }
  }
  LidarBagReader reader(path);
  EXPECT_EQ(reader.topic(), "/livox/lidar");
  EXPECT_EQ(reader.datatype(), type);
  EXPECT_TRUE(reader.isCustom());
  EXPECT_EQ(reader.size(), 30u);
  FrameAssembler assembler(options());
  std::vector<sensor_msgs::PointCloud2Ptr> frames;
  LidarBagReader::Packet packet;
  while (reader.next(&packet))
  {
    ASSERT_TRUE(packet.custom);
    auto r = assembler.add(*packet.custom);
    ASSERT_EQ(r.error, "");
    frames.insert(frames.end(), r.frames.begin(), r.frames.end());
  }
  for (auto& f : assembler.flush())
    frames.push_back(f);
  ASSERT_EQ(frames.size(), 3u);
  for (size_t f = 0; f < 3; ++f)
  {
    EXPECT_EQ(frames[f]->width, 10000u);
    EXPECT_EQ(frames[f]->header.stamp.toNSec(), kT0 + f * 100000000ULL);
    EXPECT_EQ(frames[f]->header.frame_id, "livox_frame");
    // Livox's own PointCloud2 fields, then frame_time.
    ASSERT_EQ(frames[f]->fields.size(), 7u);
    EXPECT_EQ(frames[f]->fields[3].name, "intensity");
    EXPECT_EQ(frames[f]->fields[6].name, "frame_time");
  }
  std::remove(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(TypeNames, DriverBag,
                         ::testing::Values("livox_ros_driver/CustomMsg", "livox_ros_driver2/CustomMsg",
                                           "livox_surveillance/CustomMsg"));

TEST(BagInput, RefusesMissingBagsTopicsAndTypes)
{
  EXPECT_THROW(LidarBagReader("/nonexistent.bag"), std::runtime_error);
  const std::string path = livox_surveillance_test::scratchDir() + "/bad.bag";
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    std_msgs::Header h;
    bag.write("/other", ros::Time(1), h);
  }
  try
  {
    LidarBagReader r(path);
    FAIL();
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find("no livox_ros_driver/CustomMsg"), std::string::npos);
  }
  try
  {
    LidarBagReader r(path, "/other");
    FAIL();
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find("std_msgs/Header"), std::string::npos);
  }
  EXPECT_THROW(LidarBagReader(path, "/missing"), std::runtime_error);
  std::remove(path.c_str());
}

TEST(Assembler, PointCloud2FieldsIncludingUnknownOnesSurvivePointByPoint)
{
  FrameAssembler a(options());
  const sensor_msgs::PointCloud2 in = makeCloud(kT0, 2500);  // 0.25 s at 10 kpts/s
  auto r = a.add(in);
  ASSERT_EQ(r.error, "");
  auto rest = a.flush();
  r.frames.insert(r.frames.end(), rest.begin(), rest.end());
  ASSERT_EQ(r.frames.size(), 3u);
  size_t k = 0;
  for (const auto& f : r.frames)
  {
    ASSERT_EQ(f->fields.size(), in.fields.size() + 1);
    for (size_t i = 0; i < f->width; ++i, ++k)
    {
      // Every input byte of the point is kept, in input order.
      ASSERT_EQ(std::memcmp(&f->data[i * f->point_step], &in.data[k * in.point_step], in.point_step), 0);
      ASSERT_EQ(f->data[i * f->point_step + 16], k % 3);
    }
  }
  EXPECT_EQ(k, 2500u);
}

TEST(Assembler, MalformedCloudsAreRefusedByNameAndTheNextGoodOneWorks)
{
  FrameAssembler a(options());
  struct Case
  {
    const char* expect;
    std::function<void(sensor_msgs::PointCloud2&)> spoil;
  };
  const std::vector<Case> cases = {
      {"missing field 'y'", [](sensor_msgs::PointCloud2& c) { c.fields.erase(c.fields.begin() + 1); }},
      {"field 'x' must be FLOAT32", [](sensor_msgs::PointCloud2& c) { c.fields[0].datatype = sensor_msgs::PointField::UINT16; }},
      {"point_step 8 is smaller", [](sensor_msgs::PointCloud2& c) { c.point_step = 8; c.row_step = c.width * 8; c.data.resize(c.row_step); }},
      {"data has", [](sensor_msgs::PointCloud2& c) { c.data.resize(c.data.size() - 5); }},
      {"row_step", [](sensor_msgs::PointCloud2& c) { c.row_step = 3; }},
      {"empty", [](sensor_msgs::PointCloud2& c) { c.width = 0; c.row_step = 0; c.data.clear(); }},
  };
  for (const Case& c : cases)
  {
    sensor_msgs::PointCloud2 bad = makeCloud(kT0, 3000);
    c.spoil(bad);
    const auto r = a.add(bad);
    EXPECT_NE(r.error.find(c.expect), std::string::npos) << "expected '" << c.expect << "', got '" << r.error << "'";
    EXPECT_TRUE(r.frames.empty());
  }
  EXPECT_EQ(a.rejectedMessages(), cases.size());
  EXPECT_EQ(a.integrator().stats().points_in, 0u);  // nothing of a refused message was taken
  const auto r = a.add(makeCloud(kT0, 1500));
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(r.frames.size(), 1u);
}

TEST(Assembler, HugeMessagesAreRefusedWithTheLimit)
{
  FrameAssembler a(options());
  const sensor_msgs::PointCloud2 huge = makeCloud(kT0, 2000000, 1e-7);
  const auto r = a.add(huge);
  EXPECT_NE(r.error.find("2000000 points"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("max_points_per_message"), std::string::npos);
  EXPECT_TRUE(r.frames.empty());
  AssemblerOptions big;
  big.max_points_per_message = 3000000;
  FrameAssembler b(big);
  const auto ok = b.add(huge);  // raised on purpose: accepted, in 2 frames
  EXPECT_EQ(ok.error, "");
  EXPECT_EQ(ok.frames.size() + b.flush().size(), 2u);
  CustomMsg m = makeCustom(kT0, 10);
  m.points.resize(1000001);
  EXPECT_NE(a.add(m).error.find("max_points_per_message"), std::string::npos);
}

TEST(Assembler, PaddedRowsAreCompacted)
{
  sensor_msgs::PointCloud2 c = makeCloud(kT0, 1000);
  // Same points as 10 rows of 100 with 4 bytes of padding per row.
  sensor_msgs::PointCloud2 p = c;
  p.height = 10;
  p.width = 100;
  p.row_step = 100 * c.point_step + 4;
  p.data.assign(p.row_step * 10, 0xAB);
  for (int r = 0; r < 10; ++r)
    std::memcpy(&p.data[r * p.row_step], &c.data[r * 100 * c.point_step], 100 * c.point_step);
  FrameAssembler a(options());
  auto r = a.add(p);
  ASSERT_EQ(r.error, "");
  auto f = a.flush();
  ASSERT_EQ(f.size(), 1u);
  ASSERT_EQ(f[0]->width, 1000u);
  for (size_t i = 0; i < 1000; ++i)
    ASSERT_EQ(std::memcmp(&f[0]->data[i * f[0]->point_step], &c.data[i * c.point_step], c.point_step), 0);
}

TEST(Assembler, BadOptionsAreRefused)
{
  AssemblerOptions o;
  o.integrator.window = 0;
  EXPECT_THROW(FrameAssembler{o}, std::invalid_argument);
  o = AssemblerOptions();
  o.max_points_per_message = 0;
  EXPECT_THROW(FrameAssembler{o}, std::invalid_argument);
}

TEST(Assembler, CustomMsgWithTimesRosTimeCannotHoldIsRefusedAndTheStreamGoesOn)
{
  FrameAssembler a(options());
  ASSERT_EQ(a.add(makeCustom(kT0, 100)).error, "");
  // What a glitching PTP/GPS time source sends: 2^63 ns (ended the manager with "Time is out of
  // dual 32-bit range"), 2^64 - 1 (taken as a jump back of 1.7e9 s), just past 2106, and times
  // that ros::Time holds but no live sensor can have next to this stream (two days ahead, 1970).
  struct Case
  {
    uint64_t timebase;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {1ULL << 63, "past what ros::Time can hold"},
      {~0ULL, "beyond int64"},
      {static_cast<uint64_t>(kMaxTimeNs) + 1, "2106-02-07"},
      {static_cast<uint64_t>(kMaxTimeNs) - 1000, "ros::Time holds"},  // its last point passes the limit
      {kT0 + 2 * 86400 * 1000000000ULL, "max_time_jump"},
      {0, "max_time_jump"},
  };
  for (const Case& c : cases)
  {
    CustomMsg bad = makeCustom(kT0, 100, 1000.f);
    bad.timebase = c.timebase;
    const auto r = a.add(bad);
    EXPECT_NE(r.error.find(c.expect), std::string::npos) << c.timebase << ": expected '" << c.expect << "', got '"
                                                         << r.error << "'";
    EXPECT_TRUE(r.frames.empty());
  }
  CustomMsg mismatch = makeCustom(kT0, 100, 1000.f);
  mismatch.point_num = 1000000;
  EXPECT_NE(a.add(mismatch).error.find("point_num 1000000 but carries 100"), std::string::npos);
  EXPECT_EQ(a.rejectedMessages(), cases.size() + 1);
  EXPECT_EQ(a.integrator().stats().refused_packets, 3u);  // the last three got to the integrator
  EXPECT_EQ(a.rejectedForTime(), 6u);

  // The next packets are served as if nothing had come between, with valid stamps.
  const auto r = a.add(makeCustom(kT0 + 100000000ULL, 100));
  EXPECT_EQ(r.error, "");
  std::vector<sensor_msgs::PointCloud2Ptr> frames = r.frames;
  for (const auto& f : a.flush())
    frames.push_back(f);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0]->header.stamp.toNSec(), kT0);
  EXPECT_EQ(frames[0]->width, 100u);
  EXPECT_EQ(frames[1]->header.stamp.toNSec(), kT0 + 100000000ULL);
  for (const auto& f : frames)
    for (uint32_t i = 0; i < f->width; ++i)
      EXPECT_LT(readAt<float>(&f->data[i * f->point_step], 0), 1000.f) << "a refused packet's point reached a frame";
}

TEST(Assembler, PointCloud2WithNanOrHugeTimeFieldIsRefused)
{
  FrameAssembler a(options());
  for (const float bad : {NAN, INFINITY, 3e9f, -2e9f})
  {
    sensor_msgs::PointCloud2 c = makeCloud(kT0, 100);
    writeAt<float>(&c.data[7 * c.point_step], 12, bad);  // the FLOAT32 "time" of point 7
    const auto r = a.add(c);
    EXPECT_NE(r.error.find("point 7 of 100"), std::string::npos) << bad << ": " << r.error;
  }
  EXPECT_EQ(a.add(makeCloud(kT0, 100)).error, "");
}

TEST(Conversions, FromNsNeverThrows)
{
  EXPECT_EQ(fromNs(-5).toNSec(), 0u);
  EXPECT_EQ(fromNs(std::numeric_limits<int64_t>::max()).toNSec(), static_cast<uint64_t>(kMaxTimeNs));
  EXPECT_EQ(fromNs(kMaxTimeNs).sec, 4294967295u);
  EXPECT_EQ(fromNs(1700000000123456789LL).nsec, 123456789u);
}

namespace
{
template <class M>
std::vector<uint8_t> serialized(const M& m)
{
  std::vector<uint8_t> buf(ros::serialization::serializationLength(m));
  ros::serialization::OStream out(buf.data(), buf.size());
  ros::serialization::serialize(out, m);
  return buf;
}
}  // namespace

// A record of a few bytes that declares 2^32 - 1 points would make roscpp's deserializer
// allocate ~80 GB before it noticed: the declared lengths are checked first.
TEST(SerializedCheck, DeclaredLengthsAreCheckedBeforeDeserializing)
{
  const CustomMsg good = makeCustom(kT0, 50);
  std::vector<uint8_t> buf = serialized(good);
  CustomMsg out;
  EXPECT_EQ(deserializeChecked(buf.data(), buf.size(), &out), "");
  EXPECT_EQ(out.points.size(), 50u);
  // Every cut of the message is refused with a message, never thrown or allocated for.
  for (size_t cut = 0; cut < buf.size(); cut += 7)
    EXPECT_NE(deserializeChecked(buf.data(), cut, &out), "") << cut;
  // The points array's length is the last u32 before the points.
  const size_t len_at = buf.size() - 50 * 19 - 4;
  const uint32_t huge = 0xFFFFFFFFu;
  std::memcpy(&buf[len_at], &huge, 4);
  const std::string err = deserializeChecked(buf.data(), buf.size(), &out);
  EXPECT_NE(err.find("points declares 4294967295 elements of 19 bytes"), std::string::npos) << err;

  const sensor_msgs::PointCloud2 cloud = makeCloud(kT0, 40);
  std::vector<uint8_t> cbuf = serialized(cloud);
  sensor_msgs::PointCloud2 cout_;
  EXPECT_EQ(deserializeChecked(cbuf.data(), cbuf.size(), &cout_), "");
  EXPECT_EQ(cout_.width, 40u);
  for (size_t cut = 0; cut < cbuf.size(); cut += 11)
    EXPECT_NE(deserializeChecked(cbuf.data(), cut, &cout_), "") << cut;
  const size_t data_len_at = cbuf.size() - 1 - cloud.data.size() - 4;  // then data, then is_dense
  std::memcpy(&cbuf[data_len_at], &huge, 4);
  EXPECT_NE(deserializeChecked(cbuf.data(), cbuf.size(), &cout_).find("data declares 4294967295"), std::string::npos);
  // A frame_id that claims the rest of the world.
  std::vector<uint8_t> fbuf = serialized(cloud);
  std::memcpy(&fbuf[12], &huge, 4);
  EXPECT_NE(deserializeChecked(fbuf.data(), fbuf.size(), &cout_).find("frame_id declares"), std::string::npos);
}
