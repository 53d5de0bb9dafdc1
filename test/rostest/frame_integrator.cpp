// Nodelet-level tests of the frame integrator: driver type names, field pass-through, malformed
// input, range images and time jumps, against the nodelets launched by frame_integrator.test.
#include <cmath>

#include <map>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/Image.h>

#include "ros_test_utils.h"
#include "test_helpers.h"

using namespace livox_surveillance_test;

namespace
{
struct Frames
{
  std::vector<sensor_msgs::PointCloud2ConstPtr> got;
  std::mutex mutex;
  void cb(const sensor_msgs::PointCloud2ConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex);
    got.push_back(m);
  }
  size_t size()
  {
    std::lock_guard<std::mutex> lock(mutex);
    return got.size();
  }
  /// The frame stamped @p ns, or null. Frames left open by an earlier test may come first.
  sensor_msgs::PointCloud2ConstPtr stamped(uint64_t ns)
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& f : got)
      if (f->header.stamp.toNSec() == ns)
        return f;
    return nullptr;
  }
};

uint64_t base(int test)  // each test gets its own, later, stretch of time
{
  return 1700000000000000000ULL + static_cast<uint64_t>(test) * 100000000000ULL;
}

ros::NodeHandle* nh;
}  // namespace

TEST(FrameIntegratorNodelet, AcceptsCustomMsgPublishedUnderTheDriversTypeName)
{
  Frames frames;
  ros::Subscriber sub = nh->subscribe("/frames", 50, &Frames::cb, &frames);
  const livox_surveillance::CustomMsg first = makeCustom(base(1), 1000);
  topic_tools::ShapeShifter probe = asForeignType(first, "livox_ros_driver/CustomMsg");
  ros::Publisher pub = probe.advertise(*nh, "/livox/lidar", 100);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }, 20.0));
  for (int k = 0; k < 30; ++k)  // 300 ms in 10 ms packets
  {
    pub.publish(asForeignType(makeCustom(base(1) + k * 10000000ULL, 1000, k), "livox_ros_driver/CustomMsg"));
    ros::WallDuration(0.002).sleep();
  }
  ASSERT_TRUE(waitFor([&] { return frames.stamped(base(1) + 100000000ULL) != nullptr; }, 10.0)) << frames.size();
  for (uint64_t f = 0; f < 2; ++f)
  {
    const auto frame = frames.stamped(base(1) + f * 100000000ULL);
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->width, 10000u);
    EXPECT_EQ(frame->header.frame_id, "livox_frame");
  }
}

TEST(FrameIntegratorNodelet, PointCloud2FieldsPassThroughPointByPoint)
{
  Frames frames;
  ros::Subscriber sub = nh->subscribe("/pc2/frames", 50, &Frames::cb, &frames);
  ros::Publisher pub = nh->advertise<sensor_msgs::PointCloud2>("/pc2/livox/lidar", 10);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }, 20.0));
  const sensor_msgs::PointCloud2 in = makeCloud(base(2), 2500);  // 250 ms
  pub.publish(in);
  ASSERT_TRUE(waitFor([&] { return frames.stamped(base(2) + 100000000ULL) != nullptr; }, 10.0));
  size_t k = 0;
  for (uint64_t f = 0; f < 2; ++f)
  {
    const auto& out = *frames.stamped(base(2) + f * 100000000ULL);
    ASSERT_EQ(out.fields.size(), in.fields.size() + 1);
    EXPECT_EQ(out.fields[4].name, "gt_label");
    EXPECT_EQ(out.fields.back().name, "frame_time");
    for (size_t i = 0; i < out.width; ++i, ++k)
      ASSERT_EQ(std::memcmp(&out.data[i * out.point_step], &in.data[k * in.point_step], in.point_step), 0);
  }
  EXPECT_EQ(k, 2000u);
}

TEST(FrameIntegratorNodelet, MalformedCloudsGetAnErrorAndTheNodeletKeepsServing)
{
  RosoutLog log(*nh);
  Frames frames;
  ros::Subscriber sub = nh->subscribe("/pc2/frames", 50, &Frames::cb, &frames);
  ros::Publisher pub = nh->advertise<sensor_msgs::PointCloud2>("/pc2/livox/lidar", 10);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && log.connected(); }, 20.0));
  struct Case
  {
    const char* expect;
    std::function<void(sensor_msgs::PointCloud2&)> spoil;
  };
  const std::vector<Case> cases = {
      {"missing field 'z'", [](sensor_msgs::PointCloud2& c) { c.fields.erase(c.fields.begin() + 2); }},
      {"field 'y' must be FLOAT32", [](sensor_msgs::PointCloud2& c) { c.fields[1].datatype = 8; }},
      {"point_step 10 is smaller", [](sensor_msgs::PointCloud2& c) { c.point_step = 10; c.row_step = 10 * c.width; c.data.resize(c.row_step); }},
      {"data has", [](sensor_msgs::PointCloud2& c) { c.data.resize(c.data.size() / 2); }},
      {"row_step 5 is smaller", [](sensor_msgs::PointCloud2& c) { c.row_step = 5; }},
      {"cloud is empty", [](sensor_msgs::PointCloud2& c) { c.width = 0; c.row_step = 0; c.data.clear(); }},
      {"2000000 points", [](sensor_msgs::PointCloud2& c) { c = makeCloud(base(3), 2000000, 1e-7); }},
  };
  for (const Case& c : cases)
  {
    sensor_msgs::PointCloud2 bad = makeCloud(base(3), 3000);  // would make 2 frames if accepted
    c.spoil(bad);
    pub.publish(bad);
    EXPECT_TRUE(log.waitFor(c.expect, rosgraph_msgs::Log::ERROR, 10.0)) << c.expect << "\n" << log.dump();
    ros::WallDuration(1.1).sleep();  // the error is throttled to one a second
  }
  // The frame left open by the previous test is the only thing that may have come out.
  EXPECT_FALSE(frames.stamped(base(3)));
  pub.publish(makeCloud(base(3) + 1000000000ULL, 2500));
  EXPECT_TRUE(waitFor([&] { return frames.stamped(base(3) + 1100000000ULL) != nullptr; }, 10.0));
}

TEST(FrameIntegratorNodelet, RangeImageIsThe32FC1ProjectionOfTheFrame)
{
  sensor_msgs::ImageConstPtr image;
  ros::Subscriber sub = nh->subscribe<sensor_msgs::Image>("/range_image", 5, [&](const sensor_msgs::ImageConstPtr& m) {
    if (m->header.stamp.toNSec() == base(4))
      image = m;
  });
  const livox_surveillance::CustomMsg first = makeCustom(base(4), 1000);
  ros::Publisher pub = nh->advertise<livox_surveillance::CustomMsg>("/livox/lidar", 100);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }, 20.0));
  for (int k = 0; k < 12; ++k)
  {
    livox_surveillance::CustomMsg m = makeCustom(base(4) + k * 10000000ULL, 1000, 3.f);
    for (auto& p : m.points)
      p.x = 5.f;  // every point at (5, 0.5, -0.25): one pixel
    pub.publish(m);
  }
  ASSERT_TRUE(waitFor([&] { return image != nullptr; }, 10.0));
  const auto& img = *image;
  EXPECT_EQ(img.encoding, "32FC1");
  EXPECT_EQ(img.width, 600u);
  EXPECT_EQ(img.height, 660u);
  EXPECT_EQ(img.header.stamp.toNSec(), base(4));
  const float* px = reinterpret_cast<const float*>(img.data.data());
  size_t finite = 0;
  for (size_t i = 0; i < img.width * img.height; ++i)
    if (std::isfinite(px[i]))
    {
      ++finite;
      EXPECT_NEAR(px[i], std::sqrt(25.f + 0.25f + 0.0625f), 1e-5);
    }
    else
      ASSERT_TRUE(std::isnan(px[i]));
  EXPECT_EQ(finite, 1u);
}

TEST(FrameIntegratorNodelet, BackwardTimeJumpWarnsResetsAndKeepsGoing)
{
  RosoutLog log(*nh);
  Frames frames;
  ros::Subscriber sub = nh->subscribe("/frames", 50, &Frames::cb, &frames);
  ros::Publisher pub = nh->advertise<livox_surveillance::CustomMsg>("/livox/lidar", 100);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && log.connected(); }, 20.0));
  for (int k = 0; k < 25; ++k)
    pub.publish(makeCustom(base(6) + k * 10000000ULL, 100));
  ASSERT_TRUE(waitFor([&] { return frames.stamped(base(6) + 100000000ULL) != nullptr; }, 10.0));
  const uint64_t back = base(5);  // 100 s earlier: a bag looping
  for (int k = 0; k < 25; ++k)
    pub.publish(makeCustom(back + k * 10000000ULL, 100));
  EXPECT_TRUE(log.waitFor("time jumped back", rosgraph_msgs::Log::WARN, 10.0)) << log.dump();
  ASSERT_TRUE(waitFor([&] { return frames.stamped(back + 100000000ULL) != nullptr; }, 10.0)) << frames.size();
  // Nothing lost: the frame open at the jump came out too, then the new stream's frames.
  ASSERT_TRUE(frames.stamped(base(6) + 200000000ULL));
  EXPECT_EQ(frames.stamped(base(6) + 200000000ULL)->width, 500u);
  ASSERT_TRUE(frames.stamped(back));
  EXPECT_EQ(frames.stamped(back)->width, 1000u);
  EXPECT_EQ(frames.stamped(back + 100000000ULL)->width, 1000u);
}

TEST(FrameIntegratorNodelet, DiagnosticsReportRateCountsAndDrops)
{
  std::map<std::string, std::string> values;
  std::mutex m;
  ros::Subscriber sub = nh->subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 20, [&](const diagnostic_msgs::DiagnosticArrayConstPtr& a) {
        std::lock_guard<std::mutex> lock(m);
        for (const auto& s : a->status)
          if (s.name.find("frame_integrator: frame integrator") != std::string::npos &&
              s.name.find("pc2") == std::string::npos)
            for (const auto& kv : s.values)
              values[kv.key] = kv.value;
      });
  ros::Publisher pub = nh->advertise<livox_surveillance::CustomMsg>("/livox/lidar", 100);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0; }, 20.0));
  for (int k = 0; k < 20; ++k)
  {
    livox_surveillance::CustomMsg msg = makeCustom(base(7) + k * 10000000ULL, 100);
    msg.points[0].x = msg.points[0].y = msg.points[0].z = 0.f;  // one no-return per packet
    pub.publish(msg);
  }
  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> lock(m);
        auto it = values.find("dropped: no-return/NaN/Inf");
        return it != values.end() && std::stoul(it->second) >= 20;
      },
      15.0));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_GE(std::stoul(values["frames"]), 1u);
  EXPECT_GT(std::stoul(values["points in"]), 0u);
  EXPECT_TRUE(values.count("dropped: late"));
  EXPECT_TRUE(values.count("time-jump resets"));
  EXPECT_TRUE(values.count("points per frame (last)"));
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "frame_integrator_test");
  ros::NodeHandle handle;
  nh = &handle;
  return RUN_ALL_TESTS();
}
