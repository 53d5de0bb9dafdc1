// rostest of pipeline.launch sim:=false: a live driver's packets go through integrator and segmenter.
#include <map>
#include <mutex>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/simulator_messages.h"
#include "test_helpers.h"

using namespace livox_surveillance;

namespace
{
struct Received
{
  std::mutex m;
  std::map<uint64_t, uint32_t> frames, labeled;  // stamp (ns) -> points
  bool label_field = true;

  void onFrame(const sensor_msgs::PointCloud2::ConstPtr& c)
  {
    std::lock_guard<std::mutex> l(m);
    frames[c->header.stamp.toNSec()] = c->width * c->height;
  }
  void onLabeled(const sensor_msgs::PointCloud2::ConstPtr& c)
  {
    std::lock_guard<std::mutex> l(m);
    labeled[c->header.stamp.toNSec()] = c->width * c->height;
    bool found = false;
    for (const sensor_msgs::PointField& f : c->fields)
      found |= f.name == "label";
    label_field &= found;
  }
};
}  // namespace

TEST(PipelineLiveDriver, DriverPacketsAreIntegratedAndLabelled)
{
  ros::NodeHandle nh;
  Received rx;
  ros::Subscriber sf = nh.subscribe("/livox_surveillance/frames", 100, &Received::onFrame, &rx);
  ros::Subscriber sl = nh.subscribe("/livox_surveillance/labeled", 100, &Received::onLabeled, &rx);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  // sim:=false starts no simulator: nobody but this driver publishes lidar packets.
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  for (const ros::master::TopicInfo& t : topics)
    EXPECT_EQ(t.name.find("livox/lidar"), std::string::npos) << t.name << " is published by " << t.datatype;

  const SimulationSpec spec;  // the default: the courtyard on the built-in Avia rosette
  const std::unique_ptr<Simulator> sim = makeSimulator(spec);
  // A driver publisher: the type name livox_ros_driver/CustomMsg, our (identical) MD5 sum.
  topic_tools::ShapeShifter shape =
      livox_surveillance_test::asForeignType(livox_surveillance_test::makeCustom(0, 1), "livox_ros_driver/CustomMsg");
  ros::Publisher pub = shape.advertise(nh, "/livox/lidar", 20);
  const ros::WallTime wait_until = ros::WallTime::now() + ros::WallDuration(30.0);
  while (pub.getNumSubscribers() == 0 && ros::WallTime::now() < wait_until)
    ros::WallDuration(0.05).sleep();
  ASSERT_GT(pub.getNumSubscribers(), 0u) << "the integrator never subscribed to /livox/lidar";

  // 6 s of the simulated courtyard in real time, 10 packets per second.
  std::vector<SimPoint> points;
  const ros::WallTime t0 = ros::WallTime::now();
  const int64_t start_ns = static_cast<int64_t>(t0.toNSec());  // scene time 0 = now, as a live sensor
  const PacketSchedule schedule(*sim, spec.publish_freq, start_ns);
  size_t sent_points = 0;
  for (uint64_t k = 0; k < 60; ++k)
  {
    ros::WallTime::sleepUntil(t0 + ros::WallDuration(schedule.endNs(k) * 1e-9));  // the packet is complete
    const uint64_t first_point = schedule.firstPoint(k);
    sim->simulate(first_point, schedule.pointCount(k), &points);
    pub.publish(livox_surveillance_test::asForeignType(
        *toCustomMsg(points, *sim, first_point, start_ns, spec.frame_id), "livox_ros_driver/CustomMsg"));
    sent_points += points.size();
  }
  ros::WallDuration(1.5).sleep();

  std::lock_guard<std::mutex> l(rx.m);
  EXPECT_GE(rx.frames.size(), 55u) << "6 s of packets make 59-60 frames of 100 ms";
  EXPECT_GE(rx.labeled.size(), 55u);
  EXPECT_TRUE(rx.label_field);
  size_t frame_points = 0;
  for (const auto& f : rx.frames)
  {
    frame_points += f.second;
    const auto lab = rx.labeled.find(f.first);
    if (lab != rx.labeled.end())
    {
      EXPECT_EQ(lab->second, f.second) << "every point of frame " << f.first << " is labelled";
    }
  }
  // Frames hold the returns: the packets minus no-returns (the sky, the far end of the courtyard).
  EXPECT_GT(frame_points, sent_points / 2);
  EXPECT_LE(frame_points, sent_points);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_pipeline_live_driver");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
