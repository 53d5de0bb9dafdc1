// End to end through the offline tools: process_bag on PointCloud2 and CustomMsg bags, then evaluate.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "../core/synthetic_scene.h"
#include "../rostest/test_helpers.h"
#include "livox_surveillance/CustomMsg.h"
#include "livox_surveillance/SegmenterStats.h"
#include "livox_surveillance/ros/conversions.h"

using namespace livox_surveillance;
using livox_surveillance_test::Box;
using livox_surveillance_test::SyntheticScene;

namespace
{
// The tools are built beside this test binary (devel/lib/livox_surveillance).
std::string toolPath(const std::string& tool)
{
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  std::string self(buf, n > 0 ? n : 0);
  return self.substr(0, self.rfind('/') + 1) + tool;
}

std::string run(const std::string& cmd, int* status)
{
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  char line[4096];
  while (p && std::fgets(line, sizeof line, p))
    out += line;
  *status = p ? ::pclose(p) : -1;
  return out;
}

bool exists(const std::string& path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && st.st_size > 0;
}

std::vector<Box> walkers(const SyntheticScene& scene, int frame)
{
  const float s = frame * 0.1f;
  return {scene.pedestrian(7.f, -3.f + 0.6f * s), scene.pedestrian(9.f, 3.f - 0.5f * s)};
}

class SegmenterTools : public testing::Test
{
protected:
  void SetUp() override
  {
    char tmpl[] = "/tmp/livox_seg_tools_XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    std::ofstream(dir_ + "/params.yaml") << "sensor: mid40\nbackground_segmenter:\n  absorb_time: 20.0\n";
  }
  std::string dir_;
  SyntheticScene scene_{latticePreset("mid40")};
};
}  // namespace

TEST_F(SegmenterTools, ProcessBagAndEvaluateOnAPointCloud2Bag)
{
  // 12 s of 10 Hz PointCloud2 packets with a ground-truth column; pedestrians from 5 s on.
  {
    rosbag::Bag bag(dir_ + "/in.bag", rosbag::bagmode::Write);
    for (int i = 0; i < 120; ++i)
    {
      std_msgs::Header h;
      h.stamp = ros::Time(1700000000.0 + 0.1 * i + 0.05);
      h.frame_id = "livox_frame";
      PointBuffer b = scene_.frame(4000, i >= 50 ? walkers(scene_, i - 50) : std::vector<Box>{});
      bag.write("/livox/lidar", h.stamp, *toCloudMsg(std::move(b), h));
    }
  }
  int status = 0;
  std::string out = run(toolPath("process_bag") + " " + dir_ + "/in.bag " + dir_ + "/out.bag --quiet --params " +
                            dir_ + "/params.yaml",
                        &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("lattice 'mid40'"), std::string::npos) << out;

  rosbag::Bag bag(dir_ + "/out.bag", rosbag::bagmode::Read);
  size_t frames = 0, labeled = 0, stats = 0, fg_points = 0, bg_points = 0, labeled_points = 0, frame_points = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag))
  {
    if (m.getTopic() == "frames")
    {
      ++frames;
      frame_points += m.instantiate<sensor_msgs::PointCloud2>()->width;
    }
    else if (m.getTopic() == "labeled")
    {
      const auto c = m.instantiate<sensor_msgs::PointCloud2>();
      ++labeled;
      labeled_points += c->width;
      std::vector<std::string> names;
      for (const auto& f : c->fields)
        names.push_back(f.name);
      EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "intensity", "gt_label", "frame_time", "label",
                                                  "bg_evidence"}));
    }
    else if (m.getTopic() == "foreground")
      fg_points += m.instantiate<sensor_msgs::PointCloud2>()->width;
    else if (m.getTopic() == "background")
      bg_points += m.instantiate<sensor_msgs::PointCloud2>()->width;
    else if (m.getTopic() == "segmenter_stats")
      stats += m.instantiate<SegmenterStats>() != nullptr;
  }
  EXPECT_GE(frames, 118u);
  EXPECT_EQ(labeled, frames);
  EXPECT_EQ(stats, frames);
  EXPECT_EQ(labeled_points, frame_points);
  EXPECT_EQ(fg_points + bg_points, labeled_points);
  EXPECT_GT(fg_points, 1000u);

  out = run(toolPath("evaluate") + " " + dir_ + "/out.bag --warmup 6 --params " + dir_ + "/params.yaml --plots " +
                dir_ + "/eval --median-frames 40",
            &status);
  ASSERT_EQ(status, 0) << out;
  for (const char* method : {"MoG (this package)", "OpenCV MOG2", "static median"})
    EXPECT_NE(out.find(method), std::string::npos) << out;
  EXPECT_TRUE(exists(dir_ + "/eval.csv"));
  EXPECT_TRUE(exists(dir_ + "/eval_f1.png"));
  EXPECT_TRUE(exists(dir_ + "/eval_pr.png"));
  std::ifstream csv(dir_ + "/eval.csv");
  size_t rows = 0;
  for (std::string line; std::getline(csv, line);)
    ++rows;
  EXPECT_EQ(rows, frames + 1);  // header + one row per frame
  // The MoG row's F1 (5th number on its line) on this easy scene.
  std::istringstream table(out.substr(out.find("MoG (this package)") + 18));
  double precision, recall, f1;
  table >> precision >> recall >> f1;
  EXPECT_GT(f1, 0.8) << out;
}

TEST_F(SegmenterTools, ProcessBagAcceptsDriverCustomMsgBags)
{
  {
    rosbag::Bag bag(dir_ + "/custom.bag", rosbag::bagmode::Write);
    for (int i = 0; i < 30; ++i)
    {
      CustomMsg msg;
      msg.header.stamp = ros::Time(1700000000.0 + 0.1 * i);
      msg.header.frame_id = "livox_frame";
      msg.timebase = msg.header.stamp.toNSec();
      const PointBuffer b = scene_.frame(2400, {});
      for (size_t k = 0; k < b.size(); ++k)
      {
        CustomPoint p;
        p.offset_time = static_cast<uint32_t>(k * 100000000ull / b.size());
        p.x = readAt<float>(b.point(k), 0);
        p.y = readAt<float>(b.point(k), 4);
        p.z = readAt<float>(b.point(k), 8);
        p.reflectivity = 10;
        msg.points.push_back(p);
      }
      msg.point_num = msg.points.size();
      // Recorded under the real driver's type name, as a livox_ros_driver bag has it.
      bag.write("/livox/lidar", msg.header.stamp,
                livox_surveillance_test::asForeignType(msg, "livox_ros_driver/CustomMsg"));
    }
  }
  int status = 0;
  const std::string out = run(toolPath("process_bag") + " " + dir_ + "/custom.bag " + dir_ + "/custom_out.bag --quiet "
                                  "--params " + dir_ + "/params.yaml",
                              &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("livox_ros_driver/CustomMsg"), std::string::npos) << out;
  rosbag::Bag bag(dir_ + "/custom_out.bag", rosbag::bagmode::Read);
  rosbag::View labeled(bag, rosbag::TopicQuery("labeled"));
  EXPECT_GE(labeled.size(), 29u);
  const auto first = labeled.begin()->instantiate<sensor_msgs::PointCloud2>();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->fields.back().name, "bg_evidence");
  EXPECT_EQ(first->fields[first->fields.size() - 2].name, "label");
}

TEST_F(SegmenterTools, BadArgumentsFailWithAMessage)
{
  int status = 0;
  std::string out = run(toolPath("process_bag") + " " + dir_ + "/missing.bag " + dir_ + "/o.bag", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("missing.bag"), std::string::npos) << out;
  std::ofstream(dir_ + "/bad.yaml") << "absorb_time: -3\n";
  out = run(toolPath("process_bag") + " a.bag b.bag --params " + dir_ + "/bad.yaml", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("absorb_time"), std::string::npos) << out;
  std::ofstream(dir_ + "/unknown.yaml") << "absorb_tim: 3\n";
  out = run(toolPath("process_bag") + " a.bag b.bag --params " + dir_ + "/unknown.yaml", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("absorb_tim"), std::string::npos) << out;
  out = run(toolPath("evaluate") + " " + dir_ + "/missing.bag", &status);
  EXPECT_NE(status, 0);
}
