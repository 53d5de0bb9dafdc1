// Proves zero-copy delivery: a nodelet in the integrator's manager receives the published objects.
#include <gtest/gtest.h>
#include <std_msgs/UInt32MultiArray.h>

#include "ros_test_utils.h"
#include "test_helpers.h"

using namespace livox_surveillance_test;

TEST(ZeroCopy, FramesReachANodeletInTheSameManagerAsThePublishedObject)
{
  ros::NodeHandle nh;
  std_msgs::UInt32MultiArrayConstPtr report;
  ros::Subscriber sub = nh.subscribe<std_msgs::UInt32MultiArray>(
      "/zero_copy_report", 10, [&](const std_msgs::UInt32MultiArrayConstPtr& m) { report = m; });
  // An out-of-process subscriber too: the manager must still hand its own nodelets the object.
  size_t remote_frames = 0;
  ros::Subscriber frames = nh.subscribe<sensor_msgs::PointCloud2>(
      "/frames", 50, [&](const sensor_msgs::PointCloud2ConstPtr&) { ++remote_frames; });
  ros::Publisher pub = nh.advertise<livox_surveillance::CustomMsg>("/livox/lidar", 200);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && frames.getNumPublishers() > 0; }, 30.0));
  const uint64_t t0 = 1700000000000000000ULL;
  for (int k = 0; k < 130; ++k)  // 1.3 s of 10 ms packets: 12 finished frames
  {
    pub.publish(makeCustom(t0 + k * 10000000ULL, 2400));
    ros::WallDuration(0.003).sleep();
    ros::spinOnce();
  }
  ASSERT_TRUE(waitFor([&] { return report && report->data[0] >= 12 && report->data[1] == report->data[0]; }, 20.0))
      << "announced " << (report ? report->data[0] : 0) << ", matched " << (report ? report->data[1] : 0);
  EXPECT_EQ(report->data[1], report->data[0]);
  EXPECT_GE(remote_frames, 12u);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "zero_copy_test");
  return RUN_ALL_TESTS();
}
