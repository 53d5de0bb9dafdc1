// rostest: the segmenter's model save fails (the disk is full: a file-size limit stops the write);
// the error is clear, the previous model file is intact and frames go on being labelled.
#include <fstream>
#include <iterator>
#include <mutex>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>

#include "../core/synthetic_scene.h"
#include "../core/temp_dir.h"
#include "livox_surveillance/background_model.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/spherical_projection.h"
#include "ros_test_utils.h"

using namespace livox_surveillance;
using livox_surveillance_test::TempDir;
using livox_surveillance_test::waitFor;

namespace
{
std::string readAll(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}
}  // namespace

TEST(SegmenterSaveFaults, SaveToAFullDiskFailsClearlyKeepsThePreviousModelAndLabellingGoesOn)
{
  ros::NodeHandle nh;
  TempDir dir("livox_save_faults");
  const std::string model = dir.file("model.bin");
  {
    // The previous model: a few learnt pixels, written by this process (no limit here).
    BackgroundModel previous(latticePreset("mid40"), BackgroundModelConfig());
    previous.advanceClock(1.0);
    const float r = 7.f;
    for (int p = 0; p < 500; ++p)
      previous.update(p, &r, 1);
    ASSERT_EQ(previous.save(model), "");
  }
  const std::string before = readAll(model);
  nh.setParam("/background_segmenter/model_path", model);
  nh.setParam("/background_segmenter/sensor", "mid40");
  nh.setParam("/background_segmenter/autosave_interval", 1.0);
  ASSERT_TRUE(livox_surveillance_test::loadNodelet("/manager", "/background_segmenter",
                                                   "livox_surveillance/BackgroundSegmenter"));
  std::mutex m;
  int labelled = 0;
  ros::Subscriber sub = nh.subscribe<sensor_msgs::PointCloud2>("/labeled", 50,
                                                               [&](const sensor_msgs::PointCloud2ConstPtr&) {
                                                                 std::lock_guard<std::mutex> lock(m);
                                                                 ++labelled;
                                                               });
  ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>("/frames", 20);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }, 20.0));
  livox_surveillance_test::SyntheticScene scene{latticePreset("mid40")};
  int sent = 0;
  auto send = [&](int n) {
    for (int i = 0; i < n; ++i, ++sent)
    {
      std_msgs::Header h;
      h.stamp = ros::Time(1000.0 + 0.1 * sent);
      h.frame_id = "livox";
      pub.publish(sensor_msgs::PointCloud2ConstPtr(toCloudMsg(scene.frame(2000, {}), h)));
      waitFor([] { return false; }, 0.1);
    }
  };
  send(20);

  std_srvs::Trigger save;
  ASSERT_TRUE(ros::service::call("/background_segmenter/save_model", save));
  EXPECT_FALSE(save.response.success);
  EXPECT_NE(save.response.message.find("cannot write " + model + ".tmp."), std::string::npos) << save.response.message;
  EXPECT_NE(save.response.message.find("File too large"), std::string::npos) << save.response.message;
  EXPECT_EQ(readAll(model), before) << "the previous model file was changed";

  // The manager lives and the segmenter labels on (autosaves failing every second meanwhile).
  int at = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    at = labelled;
  }
  send(20);
  EXPECT_TRUE(waitFor([&] { std::lock_guard<std::mutex> lock(m); return labelled >= at + 15; }, 10.0))
      << "labelled " << labelled << " before " << at;
  EXPECT_EQ(readAll(model), before);
  EXPECT_GT(livox_surveillance_test::pidOf("/manager"), 0);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "segmenter_save_faults_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
