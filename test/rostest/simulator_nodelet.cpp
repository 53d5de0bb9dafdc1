// rostest of the LivoxSimulator nodelet: live topics, ground-truth alignment, latched image, TF, /clock, bad scenes.
#include <deque>
#include <iostream>
#include <mutex>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/CameraInfo.h>

#include "livox_surveillance/Correspondences.h"
#include "livox_surveillance/CustomMsg.h"

namespace
{
template <typename M>
struct Collector
{
  std::mutex mutex;
  std::deque<typename M::ConstPtr> messages;
  void cb(const typename M::ConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex);
    messages.push_back(m);
  }
  size_t size()
  {
    std::lock_guard<std::mutex> lock(mutex);
    return messages.size();
  }
};

bool waitFor(const std::function<bool()>& done, double seconds)
{
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    if (done())
      return true;
    ros::WallDuration(0.05).sleep();
  }
  return done();
}
}  // namespace

TEST(LivoxSimulator, PublishesDriverPacketsWithAlignedGroundTruth)
{
  ros::NodeHandle nh("sim");
  Collector<livox_surveillance::CustomMsg> lidar;
  Collector<sensor_msgs::PointCloud2> truth;
  ros::Subscriber s1 = nh.subscribe("livox/lidar", 100, &Collector<livox_surveillance::CustomMsg>::cb, &lidar);
  ros::Subscriber s2 = nh.subscribe("livox/ground_truth", 100, &Collector<sensor_msgs::PointCloud2>::cb, &truth);
  ASSERT_TRUE(waitFor([&] { return lidar.size() >= 30 && truth.size() >= 30; }, 60.0))
      << lidar.size() << " lidar packets, " << truth.size() << " ground-truth messages";
  std::lock_guard<std::mutex> l1(lidar.mutex), l2(truth.mutex);
  // Pair by stamp: the ground truth of each packet has the packet's stamp and its point count.
  size_t paired = 0;
  for (const auto& m : lidar.messages)
  {
    ASSERT_EQ(m->point_num, 24000u);
    ASSERT_EQ(m->header.frame_id, "livox_frame");
    EXPECT_EQ(m->header.stamp.toNSec(), m->timebase);
    for (size_t i = 1; i < m->points.size(); ++i)
      ASSERT_GT(m->points[i].offset_time, m->points[i - 1].offset_time);
    for (const auto& g : truth.messages)
      if (g->header.stamp == m->header.stamp)
      {
        ASSERT_EQ(g->width, m->point_num);
        ++paired;
      }
  }
  EXPECT_GE(paired, 25u);
  // Consecutive packets are 100 ms apart in scene time.
  for (size_t i = 1; i < lidar.messages.size(); ++i)
  {
    const double dt = (lidar.messages[i]->header.stamp - lidar.messages[i - 1]->header.stamp).toSec();
    EXPECT_NEAR(dt, 0.1, 1e-6) << "packet " << i;
  }
}

TEST(LivoxSimulator, LatchedBackgroundImageAndStaticTf)
{
  ros::NodeHandle nh("sim");
  Collector<sensor_msgs::Image> image;
  ros::Subscriber s = nh.subscribe("livox/background_range_image", 1, &Collector<sensor_msgs::Image>::cb, &image);
  ASSERT_TRUE(waitFor([&] { return image.size() >= 1; }, 30.0));
  EXPECT_EQ(image.messages.front()->encoding, "32FC1");
  EXPECT_EQ(image.messages.front()->width, 600u);
  EXPECT_EQ(image.messages.front()->height, 660u);
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  std::string error;
  EXPECT_TRUE(waitFor([&] { return buffer.canTransform("world", "livox_frame", ros::Time(0), &error); }, 20.0))
      << error;
}

TEST(LivoxSimulator, DrivesTheClockFasterThanRealTime)
{
  ASSERT_TRUE(waitFor([] { return !ros::Time::now().isZero(); }, 30.0)) << "no /clock";
  const ros::Time t0 = ros::Time::now();
  const ros::WallTime w0 = ros::WallTime::now();
  ros::WallDuration(3.0).sleep();
  const double rate = (ros::Time::now() - t0).toSec() / (ros::WallTime::now() - w0).toSec();
  EXPECT_NEAR(rate, 4.0, 0.6) << "speed:=4 must run the scene at 4x";
}

TEST(LivoxSimulator, BadSceneStartsNothing)
{
  ros::NodeHandle nh("bad");
  Collector<livox_surveillance::CustomMsg> lidar;
  ros::Subscriber s = nh.subscribe("livox/lidar", 10, &Collector<livox_surveillance::CustomMsg>::cb, &lidar);
  ros::WallDuration(5.0).sleep();
  EXPECT_EQ(s.getNumPublishers(), 0u) << "a simulator with a missing scene must not advertise";
  EXPECT_EQ(lidar.size(), 0u);
}

// What the registration needs, latched: the camera, its image, target correspondences, the survey
// reference in its own frame, the truth.
TEST(LivoxSimulator, CameraCorrespondencesReferenceAndTruth)
{
  ros::NodeHandle nh("sim");
  Collector<sensor_msgs::CameraInfo> info;
  Collector<sensor_msgs::Image> image;
  Collector<livox_surveillance::Correspondences> corr;
  Collector<sensor_msgs::PointCloud2> ref;
  Collector<geometry_msgs::TransformStamped> truth;
  ros::Subscriber a = nh.subscribe("camera/camera_info", 2, &Collector<sensor_msgs::CameraInfo>::cb, &info);
  ros::Subscriber b = nh.subscribe("camera/image", 2, &Collector<sensor_msgs::Image>::cb, &image);
  ros::Subscriber c =
      nh.subscribe("camera/correspondences", 2, &Collector<livox_surveillance::Correspondences>::cb, &corr);
  ros::Subscriber d = nh.subscribe("reference_cloud", 2, &Collector<sensor_msgs::PointCloud2>::cb, &ref);
  ros::Subscriber e = nh.subscribe("truth/camera_from_lidar", 2, &Collector<geometry_msgs::TransformStamped>::cb, &truth);
  ASSERT_TRUE(waitFor([&] { return info.size() && image.size() && corr.size() && ref.size() && truth.size(); }, 30.0))
      << info.size() << " " << image.size() << " " << corr.size() << " " << ref.size() << " " << truth.size();
  const auto& i = *info.messages.front();
  EXPECT_EQ(i.distortion_model, "plumb_bob");
  EXPECT_EQ(i.D.size(), 5u);
  EXPECT_EQ(i.width, 1280u);
  EXPECT_EQ(i.header.frame_id, "camera");
  const auto& img = *image.messages.front();
  EXPECT_EQ(img.width, i.width);
  EXPECT_EQ(img.encoding, "bgr8");
  const auto& k = *corr.messages.front();
  EXPECT_GE(k.correspondences.size(), 10u);
  EXPECT_EQ(k.header.frame_id, "livox_frame");
  EXPECT_EQ(k.camera_frame, "camera");
  const auto& r = *ref.messages.front();
  EXPECT_EQ(r.header.frame_id, "site");
  EXPECT_GT(static_cast<size_t>(r.width) * r.height, 50000u);
  EXPECT_EQ(truth.messages.front()->header.frame_id, "camera");
  EXPECT_EQ(truth.messages.front()->child_frame_id, "livox_frame");
}

// ~replay_period 0.5 s (5 packets): after the first loop the packets come again, point for point,
// their stamps moving on 100 ms per packet across every seam.
TEST(LivoxSimulator, ReplayLoopRepeatsThePacketsWithStampsMovingOn)
{
  ros::NodeHandle nh("replay");
  Collector<livox_surveillance::CustomMsg> lidar;
  ros::Subscriber s = nh.subscribe("livox/lidar", 100, &Collector<livox_surveillance::CustomMsg>::cb, &lidar);
  ASSERT_TRUE(waitFor([&] { return lidar.size() >= 17; }, 60.0)) << lidar.size() << " packets";
  std::lock_guard<std::mutex> lock(lidar.mutex);
  const auto& m = lidar.messages;
  for (size_t i = 1; i < m.size(); ++i)
  {
    EXPECT_EQ(m[i]->header.stamp.toNSec(), m[i]->timebase);
    EXPECT_EQ(m[i]->header.stamp.toNSec() - m[i - 1]->header.stamp.toNSec(), 100000000u) << "packet " << i;
  }
  size_t same = 0;
  for (size_t i = 0; i + 5 < m.size(); ++i)
  {
    ASSERT_EQ(m[i]->points.size(), m[i + 5]->points.size());
    bool equal = true;
    for (size_t j = 0; j < m[i]->points.size() && equal; ++j)
    {
      const auto &a = m[i]->points[j], &b = m[i + 5]->points[j];
      equal = a.x == b.x && a.y == b.y && a.z == b.z && a.offset_time == b.offset_time && a.tag == b.tag;
    }
    same += equal;
  }
  // The packets of the first loop differ from those of a second cast (the scene moves on), so
  // every pair 5 packets apart being equal shows the loop; the first loop may be before we subscribed.
  EXPECT_EQ(same, m.size() - 5);
}

// Bad camera, target, knock, replay or weather parameters (a share of 5; the wind given both ways): the simulator refuses to start (nothing advertised).
TEST(LivoxSimulator, BadParametersStartNothing)
{
  for (const char* ns : {"bad_matches", "bad_knock", "bad_replay", "bad_replay_knock", "bad_weather", "bad_wind"})
  {
    ros::NodeHandle nh(ns);
    Collector<livox_surveillance::CustomMsg> lidar;
    Collector<sensor_msgs::PointCloud2> reference;
    ros::Subscriber s = nh.subscribe("livox/lidar", 10, &Collector<livox_surveillance::CustomMsg>::cb, &lidar);
    ros::Subscriber r = nh.subscribe("reference_cloud", 1, &Collector<sensor_msgs::PointCloud2>::cb, &reference);
    ros::WallDuration(3.0).sleep();
    EXPECT_EQ(s.getNumPublishers(), 0u) << ns << ": a simulator with bad parameters must not advertise";
    EXPECT_EQ(r.getNumPublishers(), 0u) << ns;
  }
}

// Weather from the nodelet's parameters (rain_share 0.05, wind_scale 3 in ns rainy): the ground
// truth marks the drops (gt_instance kWeatherInstance, 65535) in about 5 % of the points; the
// simulator without weather parameters has none.
TEST(LivoxSimulator, WeatherFromParameters)
{
  auto weatherShare = [](const std::string& ns) {
    ros::NodeHandle nh(ns);
    Collector<sensor_msgs::PointCloud2> truth;
    ros::Subscriber s = nh.subscribe("livox/ground_truth", 100, &Collector<sensor_msgs::PointCloud2>::cb, &truth);
    EXPECT_TRUE(waitFor([&] { return truth.size() >= 10; }, 60.0)) << ns << ": " << truth.size() << " messages";
    std::lock_guard<std::mutex> lock(truth.mutex);
    size_t weather = 0, all = 0;
    for (const auto& m : truth.messages)
      for (sensor_msgs::PointCloud2ConstIterator<uint16_t> it(*m, "gt_instance"); it != it.end(); ++it, ++all)
        weather += *it == 65535;
    return all > 0 ? static_cast<double>(weather) / static_cast<double>(all) : -1.0;
  };
  const double rainy = weatherShare("rainy"), dry = weatherShare("sim");
  std::cout << "weather points in the ground truth: " << rainy << " with rain_share 0.05, " << dry << " without"
            << std::endl;
  EXPECT_GT(rainy, 0.02) << "rain_share 0.05";
  EXPECT_LT(rainy, 0.08);
  EXPECT_EQ(dry, 0.0);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "simulator_nodelet_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
