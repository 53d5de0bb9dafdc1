// rostest of the BackgroundSegmenter nodelet's /diagnostics.
#include <map>
#include <mutex>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include "../core/synthetic_scene.h"
#include "livox_surveillance/ros/conversions.h"

using namespace livox_surveillance;

TEST(SegmenterDiagnostics, ReportRateCountsShareCoverageAndAutosave)
{
  ros::NodeHandle nh;
  std::mutex m;
  std::map<std::string, std::string> values;
  std::string frequency_message;
  ros::Subscriber sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 20, [&](const diagnostic_msgs::DiagnosticArrayConstPtr& a) {
        std::lock_guard<std::mutex> lock(m);
        for (const auto& s : a->status)
        {
          if (s.name.find("background_segmenter: background segmenter") != std::string::npos)
          {
            values.clear();
            for (const auto& kv : s.values)
              values[kv.key] = kv.value;
            values["summary"] = s.message;
          }
          if (s.name.find("background_segmenter: Frequency Status") != std::string::npos)
            frequency_message = s.message;
        }
      });
  ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>("frames", 20);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
  while (pub.getNumSubscribers() == 0 && ros::WallTime::now() < deadline)
    ros::WallDuration(0.05).sleep();
  ASSERT_GT(pub.getNumSubscribers(), 0u) << "the segmenter did not come up";

  // 3 s of 10 Hz frames, one of them malformed and one from another sensor.
  livox_surveillance_test::SyntheticScene scene{latticePreset("mid40")};
  for (int i = 0; i < 30; ++i)
  {
    std_msgs::Header h;
    h.stamp = ros::Time(1000.0 + 0.1 * i);
    h.frame_id = i == 20 ? "other_lidar" : "livox";
    sensor_msgs::PointCloud2Ptr msg = toCloudMsg(scene.frame(2000, {scene.pedestrian(6.f, -1.f + 0.1f * i)}), h);
    if (i == 10)
      msg->data.resize(msg->data.size() / 2);
    pub.publish(sensor_msgs::PointCloud2ConstPtr(msg));
    ros::WallDuration(0.1).sleep();
  }
  auto have = [&] {
    std::lock_guard<std::mutex> lock(m);
    return values.count("frames labelled") && values["frames labelled"] == "28";
  };
  while (!have() && ros::WallTime::now() < deadline + ros::WallDuration(5.0))
    ros::WallDuration(0.1).sleep();
  std::lock_guard<std::mutex> lock(m);
  std::string all;
  for (const auto& kv : values)
    all += kv.first + " = " + kv.second + "\n";
  ASSERT_TRUE(values.count("frames labelled")) << "no segmenter status on /diagnostics";
  EXPECT_EQ(values["frames labelled"], "28") << all;
  EXPECT_EQ(values["frames skipped"], "1") << all;
  EXPECT_EQ(values["frames malformed"], "1") << all;
  EXPECT_EQ(values["points per frame (last)"], "2000") << all;
  EXPECT_GT(std::stod(values["foreground share (%)"]), 0.0) << all;
  EXPECT_GT(std::stod(values["model coverage (%)"]), 1.0) << all;
  EXPECT_NE(values["autosave"].find("off"), std::string::npos) << all;
  EXPECT_TRUE(values.count("processing time (ms, last frame)")) << all;
  EXPECT_TRUE(values.count("visibility (last frame)")) << all;  // issue 11
  EXPECT_TRUE(values.count("tag filter: dropped (total)")) << all;
  EXPECT_TRUE(values.count("noise filter: removed (total)")) << all;
  EXPECT_FALSE(frequency_message.empty()) << "no frequency status";
}

// ~filter_enabled, the name of ~refinement_enabled before the rename, still switches it.
TEST(SegmenterParameters, OldRefinementNameIsStillRead)
{
  bool enabled = true;
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
  while (!ros::param::get("/background_segmenter/refinement_enabled", enabled) && ros::WallTime::now() < deadline)
    ros::WallDuration(0.1).sleep();
  ASSERT_TRUE(ros::param::has("/background_segmenter/refinement_enabled"));
  EXPECT_FALSE(enabled);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "segmenter_diagnostics_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const int r = RUN_ALL_TESTS();
  spinner.stop();
  return r;
}
