// rostest: bad driver packets and bad frames sent into the running pipeline kill nothing (issue 7).
#include <atomic>
#include <cmath>
#include <mutex>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/CustomMsg.h"
#include "livox_surveillance/ros/conversions.h"
#include "ros_test_utils.h"
#include "test_helpers.h"

using namespace livox_surveillance;

namespace
{
constexpr float kBadX = 1000.f;  // every point of a bad packet is marked by its x

struct Watch
{
  std::mutex m;
  std::vector<ros::WallTime> labeled;
  std::atomic<bool> bad_point_seen{false};
  uint64_t rejected = 0, bad_times = 0;
  std::string integrator_summary;

  void onLabeled(const sensor_msgs::PointCloud2::ConstPtr& c)
  {
    for (uint32_t i = 0; i < c->width * c->height; ++i)
      if (readAt<float>(&c->data[i * c->point_step], 0) >= kBadX - 1.f)
        bad_point_seen = true;
    std::lock_guard<std::mutex> l(m);
    labeled.push_back(ros::WallTime::now());
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& d)
  {
    std::lock_guard<std::mutex> l(m);
    for (const auto& s : d->status)
    {
      if (s.name.find("frame integrator") == std::string::npos)
        continue;
      integrator_summary = s.message;
      for (const auto& kv : s.values)
      {
        if (kv.key == "rejected messages")
          rejected = std::stoull(kv.value);
        else if (kv.key == "rejected messages: bad times")
          bad_times = std::stoull(kv.value);
      }
    }
  }
  size_t labeledSince(const ros::WallTime& t)
  {
    std::lock_guard<std::mutex> l(m);
    size_t n = 0;
    for (const ros::WallTime& w : labeled)
      n += w >= t;
    return n;
  }
};

CustomMsg packet(uint64_t timebase, size_t n)
{
  CustomMsg m = livox_surveillance_test::makeCustom(0, n, kBadX);
  m.header.stamp = ros::Time::now();  // the header is fine; the point times are what is wrong
  m.timebase = timebase;
  return m;
}
}  // namespace

TEST(PipelineBadPackets, ManagerSurvivesAndLabelledFramesGoOnAt10Hz)
{
  ros::NodeHandle nh;
  Watch w;
  ros::Subscriber sl = nh.subscribe("/livox_surveillance/labeled", 50, &Watch::onLabeled, &w);
  ros::Subscriber sd = nh.subscribe("/diagnostics", 50, &Watch::onDiagnostics, &w);
  ros::Publisher lidar = nh.advertise<CustomMsg>("/livox_surveillance/livox/lidar", 50);
  ros::Publisher frames = nh.advertise<sensor_msgs::PointCloud2>("/livox_surveillance/frames", 10);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  ASSERT_TRUE(livox_surveillance_test::waitFor([&] { return w.labeledSince(ros::WallTime(0)) >= 20; }, 60.0))
      << "the pipeline never produced labelled frames";
  ASSERT_TRUE(livox_surveillance_test::waitFor(
      [&] { return lidar.getNumSubscribers() > 0 && frames.getNumSubscribers() > 0; }, 20.0));

  const uint64_t now = ros::WallTime::now().toNSec();
  std::vector<CustomMsg> bad;
  bad.push_back(packet(1ULL << 63, 500));                                  // ended the manager before
  bad.push_back(packet(~0ULL, 500));                                       // a "jump back" of 1.7e9 s before
  bad.push_back(packet(static_cast<uint64_t>(kMaxTimeNs) - 1000, 500));    // its points pass 2106
  bad.push_back(packet(now + 2 * 86400ULL * 1000000000ULL, 500));          // two days ahead
  bad.push_back(packet(1000000000ULL, 500));                               // 1970
  CustomMsg count = packet(now, 500);
  count.point_num = 1u << 31;                                              // declares more than it holds
  bad.push_back(count);
  bad.push_back(packet(now, 1000001));                                     // over max_points_per_message
  const size_t refused = bad.size();
  CustomMsg junk = packet(now, 500);                                       // NaN points: dropped, counted
  for (auto& p : junk.points)
    p.x = p.y = p.z = NAN;
  bad.push_back(junk);
  bad.push_back(packet(now, 0));                                           // empty
  // Three rounds, between the simulator's own packets.
  for (int round = 0; round < 3; ++round)
    for (const CustomMsg& m : bad)
    {
      lidar.publish(m);
      ros::WallDuration(0.03).sleep();
    }
  // Bad frames straight into the segmenter: a missing coordinate, a 'label' field of another type.
  sensor_msgs::PointCloud2 no_y = livox_surveillance_test::makeCloud(now, 100);
  no_y.fields.erase(no_y.fields.begin() + 1);
  frames.publish(no_y);
  sensor_msgs::PointCloud2 label = livox_surveillance_test::makeCloud(now, 100);
  label.fields.back().name = "label";
  label.fields.back().datatype = sensor_msgs::PointField::FLOAT64;
  frames.publish(label);

  // After the storm: 5 s of labelled frames at 10 Hz.
  ros::WallDuration(1.0).sleep();
  const ros::WallTime from = ros::WallTime::now();
  ros::WallDuration(5.0).sleep();
  const size_t after = w.labeledSince(from);
  EXPECT_GE(after, 45u) << "labelled frames in the 5 s after the bad packets (10 Hz expected)";
  EXPECT_LE(after, 56u);
  EXPECT_FALSE(w.bad_point_seen) << "a point of a refused packet was labelled";

  // The manager is alive and the integrator's diagnostics counted every refusal.
  std::vector<std::string> nodes;
  ASSERT_TRUE(ros::master::getNodes(nodes));
  EXPECT_NE(std::find(nodes.begin(), nodes.end(), "/livox_surveillance/livox_manager"), nodes.end());
  ASSERT_TRUE(livox_surveillance_test::waitFor(
      [&] {
        std::lock_guard<std::mutex> l(w.m);
        return w.rejected >= 3 * refused;
      },
      10.0))
      << "diagnostics counted " << w.rejected << " rejected messages, expected " << 3 * refused;
  std::lock_guard<std::mutex> l(w.m);
  EXPECT_EQ(w.rejected, 3 * refused);
  EXPECT_EQ(w.bad_times, 3u * 5u) << "2^63, 2^64-1, 2106, two days ahead and 1970 are refused for their times";
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_pipeline_bad_packets");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
