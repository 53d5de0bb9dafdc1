// rostest of the BackgroundSegmenter nodelet: outputs, field preservation, services, lazy outputs, bad input.
#include <unistd.h>

#include <atomic>
#include <mutex>

#include <gtest/gtest.h>
#include <nodelet/NodeletUnload.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>

#include "../core/synthetic_scene.h"
#include "livox_surveillance/SegmenterStats.h"
#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/ros/conversions.h"

using namespace livox_surveillance;

namespace
{
/// The segmenter's ~model_path: a name of this run only, given by the launch file.
std::string modelPath()
{
  std::string path;
  ros::param::get("/background_segmenter/model_path", path);
  return path;
}

template <typename M>
struct Latest
{
  std::mutex m;
  std::vector<boost::shared_ptr<const M>> all;
  void cb(const boost::shared_ptr<const M>& msg)
  {
    std::lock_guard<std::mutex> l(m);
    all.push_back(msg);
  }
  size_t size()
  {
    std::lock_guard<std::mutex> l(m);
    return all.size();
  }
  boost::shared_ptr<const M> last()
  {
    std::lock_guard<std::mutex> l(m);
    return all.empty() ? nullptr : all.back();
  }
};

class SegmenterNodelet : public testing::Test
{
protected:
  void SetUp() override
  {
    frames_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("frames", 20);
    labeled_sub_ = nh_.subscribe("labeled", 20, &Latest<sensor_msgs::PointCloud2>::cb, &labeled_);
    fg_sub_ = nh_.subscribe("foreground", 20, &Latest<sensor_msgs::PointCloud2>::cb, &fg_);
    bg_sub_ = nh_.subscribe("background", 20, &Latest<sensor_msgs::PointCloud2>::cb, &bg_);
    stats_sub_ = nh_.subscribe("segmenter_stats", 20, &Latest<SegmenterStats>::cb, &stats_);
    // Every output is built only for a subscriber: wait until all four are connected, or
    // a frame published at once goes out without the outputs not yet subscribed.
    ASSERT_TRUE(waitFor([&] {
      return frames_pub_.getNumSubscribers() > 0 && labeled_sub_.getNumPublishers() > 0 &&
             fg_sub_.getNumPublishers() > 0 && bg_sub_.getNumPublishers() > 0 && stats_sub_.getNumPublishers() > 0;
    }))
        << "the segmenter nodelet did not come up";
  }

  static bool waitFor(const std::function<bool()>& cond, double seconds = 10.0)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    while (ros::WallTime::now() < end)
    {
      if (cond())
        return true;
      ros::WallDuration(0.01).sleep();
    }
    return cond();
  }

  sensor_msgs::PointCloud2Ptr frameMsg(size_t n, int index, const std::string& frame_id = "livox")
  {
    PointBuffer b = scene_.frame(n, {});
    std_msgs::Header h;
    h.stamp = ros::Time(1000.0 + 0.1 * index);
    h.frame_id = frame_id;
    return toCloudMsg(std::move(b), h);
  }

  // The stores before the subscribers that write into them: members are destroyed in reverse, and
  // the AsyncSpinner's threads may still deliver a message until a subscriber is shut down.
  Latest<sensor_msgs::PointCloud2> labeled_, fg_, bg_;
  Latest<SegmenterStats> stats_;
  ros::NodeHandle nh_;
  livox_surveillance_test::SyntheticScene scene_{latticePreset("mid40")};
  ros::Publisher frames_pub_;
  ros::Subscriber labeled_sub_, fg_sub_, bg_sub_, stats_sub_;
};
}  // namespace

TEST_F(SegmenterNodelet, LabelsEveryPointKeepingAllFieldsInOrder)
{
  const sensor_msgs::PointCloud2Ptr in = frameMsg(3000, 0);
  const std::vector<uint8_t> in_data = in->data;
  const auto in_fields = in->fields;
  frames_pub_.publish(sensor_msgs::PointCloud2ConstPtr(in));
  ASSERT_TRUE(waitFor([&] { return labeled_.size() >= 1 && fg_.size() >= 1 && bg_.size() >= 1 && stats_.size() >= 1; }));
  const auto out = labeled_.last();
  ASSERT_EQ(out->width * out->height, 3000u);
  ASSERT_GE(out->fields.size(), in_fields.size() + 1);
  for (size_t k = 0; k < in_fields.size(); ++k)
  {
    EXPECT_EQ(out->fields[k].name, in_fields[k].name);
    EXPECT_EQ(out->fields[k].offset, in_fields[k].offset);
    EXPECT_EQ(out->fields[k].datatype, in_fields[k].datatype);
  }
  EXPECT_EQ(out->fields[in_fields.size()].name, "label");
  EXPECT_EQ(out->fields[in_fields.size()].datatype, sensor_msgs::PointField::UINT8);
  const uint32_t in_step = in_data.size() / 3000, label_off = out->fields[in_fields.size()].offset;
  size_t fg = 0;
  for (size_t i = 0; i < 3000; ++i)
  {
    ASSERT_EQ(std::memcmp(&out->data[i * out->point_step], &in_data[i * in_step], in_fields.back().offset + 1), 0)
        << "point " << i << " changed or moved";
    const uint8_t l = out->data[i * out->point_step + label_off];
    ASSERT_LE(l, 1);
    fg += l;
  }
  EXPECT_EQ(fg_.last()->width, fg);
  EXPECT_EQ(fg_.last()->width + bg_.last()->width, 3000u);
  EXPECT_EQ(stats_.last()->points, 3000u);
  EXPECT_EQ(stats_.last()->foreground, fg);
  EXPECT_FALSE(stats_.last()->skipped);
}

TEST_F(SegmenterNodelet, LazyDenseOutputsArriveOnlyWhenSubscribed)
{
  Latest<sensor_msgs::Image> images;
  Latest<sensor_msgs::PointCloud2> clouds;
  for (int i = 0; i < 5; ++i)
    frames_pub_.publish(frameMsg(3000, 10 + i));
  ASSERT_TRUE(waitFor([&] { return stats_.size() >= 5; }));
  ros::Subscriber is = nh_.subscribe("background_image", 5, &Latest<sensor_msgs::Image>::cb, &images);
  ros::Subscriber cs = nh_.subscribe("background_cloud", 5, &Latest<sensor_msgs::PointCloud2>::cb, &clouds);
  ASSERT_TRUE(waitFor([&] { return is.getNumPublishers() > 0 && cs.getNumPublishers() > 0; }));
  ros::WallDuration(0.3).sleep();
  for (int i = 0; i < 5 && (images.size() == 0 || clouds.size() == 0); ++i)
  {
    frames_pub_.publish(frameMsg(3000, 20 + i));
    waitFor([&] { return images.size() > 0 && clouds.size() > 0; }, 2.0);
  }
  ASSERT_GT(images.size(), 0u);
  ASSERT_GT(clouds.size(), 0u);
  EXPECT_EQ(images.last()->encoding, "32FC1");
  EXPECT_EQ(images.last()->width, 326u);
  EXPECT_EQ(images.last()->height, 326u);
  EXPECT_GT(clouds.last()->width, 1000u);  // the seen part of the lattice
}

TEST_F(SegmenterNodelet, SaveAndResetServices)
{
  for (int i = 0; i < 5; ++i)
    frames_pub_.publish(frameMsg(3000, 30 + i));
  ASSERT_TRUE(waitFor([&] { return stats_.size() >= 5; }));
  const std::string model = modelPath();
  ASSERT_FALSE(model.empty());
  ::unlink(model.c_str());
  std_srvs::Trigger save, reset;
  ASSERT_TRUE(ros::service::waitForService("background_segmenter/save_model", ros::Duration(10)));
  ASSERT_TRUE(ros::service::call("background_segmenter/save_model", save));
  EXPECT_TRUE(save.response.success) << save.response.message;
  EXPECT_EQ(::access(model.c_str(), R_OK), 0);
  BackgroundModel loaded(latticePreset("mid40"), BackgroundModelConfig());
  EXPECT_EQ(loaded.load(model), "");
  EXPECT_GT(loaded.coverage(), 0.01);

  ASSERT_TRUE(ros::service::call("background_segmenter/reset_model", reset));
  EXPECT_TRUE(reset.response.success);
  const size_t before = stats_.size();
  frames_pub_.publish(frameMsg(300, 40));
  ASSERT_TRUE(waitFor([&] { return stats_.size() > before; }));
  EXPECT_LT(stats_.last()->model_coverage, 100.0 * loaded.coverage()) << "reset did not forget the model";
}

TEST_F(SegmenterNodelet, MalformedAndForeignFramesGiveNoLabelsAndTheNodeletCarriesOn)
{
  const size_t labeled_before = labeled_.size();
  // No x field at all.
  sensor_msgs::PointCloud2Ptr bad = frameMsg(100, 50);
  bad->fields[0].name = "not_x";
  frames_pub_.publish(sensor_msgs::PointCloud2ConstPtr(bad));
  // Data shorter than width x point_step.
  sensor_msgs::PointCloud2Ptr shorter = frameMsg(100, 51);
  shorter->data.resize(shorter->data.size() / 2);
  frames_pub_.publish(sensor_msgs::PointCloud2ConstPtr(shorter));
  // Another sensor's frame id: skipped, reported in the stats.
  const size_t stats_before = stats_.size();
  frames_pub_.publish(frameMsg(100, 52, "some_other_lidar"));
  ASSERT_TRUE(waitFor([&] { return stats_.size() > stats_before; }));
  EXPECT_TRUE(stats_.last()->skipped);
  EXPECT_NE(stats_.last()->message.find("frame id"), std::string::npos) << stats_.last()->message;
  ros::WallDuration(0.3).sleep();
  EXPECT_EQ(labeled_.size(), labeled_before);
  // A good frame afterwards is labelled as usual.
  frames_pub_.publish(frameMsg(500, 53));
  ASSERT_TRUE(waitFor([&] { return labeled_.size() > labeled_before; }));
  EXPECT_EQ(labeled_.last()->width, 500u);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "background_segmenter_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int r = RUN_ALL_TESTS();
  // The segmenter saves its model when it is unloaded: unload it, then remove the file, so
  // that the run leaves nothing behind.
  nodelet::NodeletUnload unload;
  unload.request.name = "/background_segmenter";
  ros::service::call("/manager/unload_nodelet", unload);
  const std::string model = modelPath();
  if (!model.empty())
    ::unlink(model.c_str());
  spinner.stop();
  return r;
}
