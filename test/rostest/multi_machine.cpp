// rostest of pipeline_split.launch: the sensor host's and the server's halves in two managers
// (two processes); the labelled output crosses between them intact, and what crosses is measured.
#include <unistd.h>

#include <cstdio>
#include <map>
#include <mutex>
#include <string>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <topic_tools/shape_shifter.h>

#include "livox_surveillance/InterpolatorStats.h"
#include "livox_surveillance/SegmenterStats.h"
#include "ros_test_utils.h"

using livox_surveillance_test::pidOf;
using livox_surveillance_test::waitFor;

namespace
{
const std::string kNs = "/livox_surveillance/";

}  // namespace

TEST(MultiMachine, TheTwoHalvesRunInTwoProcessesAndLabelledFramesCrossIntact)
{
  ros::NodeHandle nh;
  int sensor_pid = 0, server_pid = 0;
  ASSERT_TRUE(waitFor([&] {
    sensor_pid = pidOf(kNs + "sensor_manager");
    server_pid = pidOf(kNs + "server_manager");
    return sensor_pid > 0 && server_pid > 0;
  }, 30.0)) << "the two managers did not come up";
  EXPECT_NE(sensor_pid, server_pid);
  EXPECT_NE(sensor_pid, getpid());

  // The labelled frames as the server receives them, checked against the segmenter's own per-frame
  // statistics (sent separately): same points, same foreground count, every label 0 or 1.
  std::mutex m;
  std::map<ros::Time, sensor_msgs::PointCloud2ConstPtr> frames;
  std::map<ros::Time, livox_surveillance::SegmenterStatsConstPtr> stats;
  int interpolated = 0, interpolator_images = 0;
  ros::Subscriber labeled_sub = nh.subscribe<sensor_msgs::PointCloud2>(
      kNs + "labeled", 50, [&](const sensor_msgs::PointCloud2ConstPtr& c) {
        std::lock_guard<std::mutex> lock(m);
        frames[c->header.stamp] = c;
      });
  ros::Subscriber stats_sub = nh.subscribe<livox_surveillance::SegmenterStats>(
      kNs + "segmenter_stats", 50, [&](const livox_surveillance::SegmenterStatsConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        stats[s->header.stamp] = s;
      });
  // The server's outputs: asking for them makes the interpolator subscribe to the sensor host's
  // dense background and labelled frames.
  ros::Subscriber interp_sub = nh.subscribe<livox_surveillance::InterpolatorStats>(
      kNs + "interpolated/stats", 5, [&](const livox_surveillance::InterpolatorStatsConstPtr&) {
        std::lock_guard<std::mutex> lock(m);
        ++interpolated;
      });
  ros::Subscriber interp_image_sub = nh.subscribe<sensor_msgs::Image>(
      kNs + "interpolated/background_image", 1, [&](const sensor_msgs::ImageConstPtr& i) {
        std::lock_guard<std::mutex> lock(m);
        interpolator_images += i->encoding == "32FC1" && i->width == 600 && i->height == 660 &&
                               i->data.size() == size_t(600) * 660 * 4;
      });
  ASSERT_TRUE(waitFor([&] {
    std::lock_guard<std::mutex> lock(m);
    return frames.size() >= 30 && interpolated >= 3;
  }, 60.0)) << "frames " << frames.size() << ", interpolator updates " << interpolated;

  std::lock_guard<std::mutex> lock(m);
  EXPECT_GE(interpolator_images, 3);
  int compared = 0;
  for (const auto& f : frames)
  {
    const auto s = stats.find(f.first);
    if (s == stats.end())
      continue;
    const sensor_msgs::PointCloud2& c = *f.second;
    ASSERT_EQ(c.data.size(), size_t(c.width) * c.height * c.point_step);
    EXPECT_EQ(c.width * c.height, s->second->points);
    uint32_t label_offset = UINT32_MAX;
    for (const auto& field : c.fields)
      if (field.name == "label" && field.datatype == sensor_msgs::PointField::UINT8)
        label_offset = field.offset;
    ASSERT_NE(label_offset, UINT32_MAX) << "no uint8 label field";
    uint32_t foreground = 0, bad = 0;
    for (size_t i = 0; i < size_t(c.width) * c.height; ++i)
    {
      const uint8_t l = c.data[i * c.point_step + label_offset];
      foreground += l == 1;
      bad += l > 1;
    }
    EXPECT_EQ(bad, 0u);
    EXPECT_EQ(foreground, s->second->foreground) << "frame at " << f.first;
    ++compared;
  }
  EXPECT_GE(compared, 20);
}

// What crosses between the halves, measured by counting serialized bytes for 10 s on each topic
// the server (interpolation, registration, rviz) subscribes to. Printed for the README.
TEST(MultiMachine, BandwidthOfTheTopicsThatCross)
{
  ros::NodeHandle nh;
  const char* topics[] = {"labeled", "background_image", "foreground", "background_cloud", "segmenter_stats",
                          "livox/ground_truth_objects", "/diagnostics", "/tf_static"};
  std::mutex m;
  std::map<std::string, std::pair<uint64_t, uint64_t>> bytes;  // topic -> messages, bytes
  std::vector<ros::Subscriber> subs;
  for (const char* t : topics)
  {
    const std::string name = t[0] == '/' ? std::string(t) : kNs + t;
    subs.push_back(nh.subscribe<topic_tools::ShapeShifter>(name, 200, [&m, &bytes, name](
                                                                          const topic_tools::ShapeShifter::ConstPtr& msg) {
      std::lock_guard<std::mutex> lock(m);
      ++bytes[name].first;
      bytes[name].second += msg->size();
    }));
  }
  waitFor([] { return false; }, 3.0);  // connections made, lazy outputs started
  {
    std::lock_guard<std::mutex> lock(m);
    bytes.clear();
  }
  const ros::WallTime t0 = ros::WallTime::now();
  waitFor([] { return false; }, 10.0);
  const double elapsed = (ros::WallTime::now() - t0).toSec();
  std::lock_guard<std::mutex> lock(m);
  std::printf("multi_machine: bandwidth over %.1f s\n", elapsed);
  for (const char* t : topics)
  {
    const std::string name = t[0] == '/' ? std::string(t) : kNs + t;
    const auto& b = bytes[name];
    std::printf("multi_machine:   %-48s %6.1f msgs/s %9.3f MB/s\n", name.c_str(), b.first / elapsed,
                b.second / elapsed / 1e6);
  }
  EXPECT_GT(bytes[kNs + "labeled"].second, 0u);
  EXPECT_GT(bytes[kNs + "background_image"].second, 0u);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "multi_machine_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
