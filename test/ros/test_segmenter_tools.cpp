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
#include "../core/temp_dir.h"
#include "tool_runner.h"
#include "../rostest/test_helpers.h"
#include "livox_surveillance/CustomMsg.h"
#include "livox_surveillance/SegmenterStats.h"
#include "livox_surveillance/ros/conversions.h"

using namespace livox_surveillance;
using livox_surveillance_test::Box;
using livox_surveillance_test::SyntheticScene;

using livox_surveillance_test::run;
using livox_surveillance_test::toolPath;

namespace
{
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
    std::ofstream(dir_ + "/params.yaml") << "sensor: mid40\nbackground_segmenter:\n  absorb_time: 20.0\n";
  }
  const livox_surveillance_test::TempDir tmp_{"livox_seg_tools"};  // removed with its bags
  const std::string dir_ = tmp_.path();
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

namespace
{
// The table rows of evaluate's output for the scene of the bags called out.bag.
std::vector<std::string> tableRows(const std::string& out)
{
  std::vector<std::string> rows;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    for (const char* method : {"MoG (this package)", "OpenCV MOG2", "static median"})
      if (line.rfind("out ", 0) == 0 && line.find(method) != std::string::npos)
        rows.push_back(line);
  return rows;
}
}  // namespace

// CustomMsg has no room for ground truth: the simulator sends it on livox/ground_truth, and
// process_bag joins it into the points. Scored that way, a CustomMsg bag must give exactly the
// figures of the same simulation recorded as PointCloud2 with the truth inside every point.
TEST_F(SegmenterTools, CustomMsgBagsAreScoredThroughTheGroundTruthCompanion)
{
  int status = 0;
  for (const char* format : {"custom", "pointcloud2"})
  {
    const std::string d = dir_ + "/" + format;
    ::mkdir(d.c_str(), 0755);
    const std::string out = run(toolPath("simulate_bag") + " --scene courtyard --duration 8 --format " + format +
                                    " " + d + "/sim.bag",
                                &status);
    ASSERT_EQ(status, 0) << out;
  }
  std::string out = run(toolPath("process_bag") + " " + dir_ + "/custom/sim.bag " + dir_ + "/custom/out.bag --quiet",
                        &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("joining ground truth from /livox/ground_truth"), std::string::npos) << out;
  EXPECT_EQ(out.find("had no ground truth"), std::string::npos) << out;
  out = run(toolPath("process_bag") + " " + dir_ + "/pointcloud2/sim.bag " + dir_ + "/pointcloud2/out.bag --quiet",
            &status);
  ASSERT_EQ(status, 0) << out;

  const std::string eval = " --warmup 3 --median-frames 20 --plots ";
  const std::string custom = run(toolPath("evaluate") + " " + dir_ + "/custom/out.bag" + eval + dir_ + "/c", &status);
  ASSERT_EQ(status, 0) << custom;
  const std::string cloud = run(toolPath("evaluate") + " " + dir_ + "/pointcloud2/out.bag" + eval + dir_ + "/p",
                                &status);
  ASSERT_EQ(status, 0) << cloud;
  const std::vector<std::string> rows = tableRows(custom);
  ASSERT_EQ(rows.size(), 3u) << custom;
  EXPECT_EQ(rows, tableRows(cloud)) << custom << "\n---\n" << cloud;

  // The joined truth is the companion's, point by point, in the labelled output.
  {
    rosbag::Bag bag(dir_ + "/custom/out.bag", rosbag::bagmode::Read);
    rosbag::View labeled(bag, rosbag::TopicQuery("labeled"));
    ASSERT_GT(labeled.size(), 70u);
    size_t fg = 0, points = 0;
    for (const rosbag::MessageInstance& m : labeled)
    {
      const auto c = m.instantiate<sensor_msgs::PointCloud2>();
      const PointLayout layout = layoutOf(*c);
      const int gi = layout.find("gt_label"), ii = layout.find("gt_instance");
      ASSERT_GE(gi, 0);
      ASSERT_GE(ii, 0);
      for (size_t k = 0; k < c->width; ++k)
      {
        const uint8_t* p = c->data.data() + k * c->point_step;
        const uint8_t g = p[layout.fields[gi].offset];
        ASSERT_LE(g, 1) << "frame " << points;
        // Foreground points belong to an object instance, background points to none.
        EXPECT_EQ(g == 1, readAt<uint16_t>(p, layout.fields[ii].offset) != 0);
        fg += g;
      }
      points += c->width;
    }
    EXPECT_GT(fg, 1000u) << "pedestrians walk in the courtyard";
  }

  // A bag whose companion lost one message: that packet's truth is unknown (255) and left out,
  // the rest is scored, and process_bag says how many packets had none.
  {
    rosbag::Bag in(dir_ + "/custom/sim.bag", rosbag::bagmode::Read);
    rosbag::Bag cut(dir_ + "/custom/cut.bag", rosbag::bagmode::Write);
    int gt = 0;
    for (const rosbag::MessageInstance& m : rosbag::View(in))
      if (m.getTopic() != "/livox/ground_truth" || ++gt != 40)
        cut.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
  }
  out = run(toolPath("process_bag") + " " + dir_ + "/custom/cut.bag " + dir_ + "/custom/cut_out.bag --quiet", &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("1 of 80 packets had no ground truth"), std::string::npos) << out;
  out = run(toolPath("evaluate") + " " + dir_ + "/custom/cut_out.bag" + eval + dir_ + "/cut", &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("MoG (this package)"), std::string::npos) << out;

  // A companion topic that is not a PointCloud2 is refused by name.
  out = run(toolPath("process_bag") + " " + dir_ + "/custom/sim.bag " + dir_ + "/custom/x.bag --quiet --gt-topic " +
                "/livox/ground_truth_objects",
            &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("/livox/ground_truth_objects"), std::string::npos) << out;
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

namespace
{
CustomMsg sceneCustom(SyntheticScene& scene, uint64_t timebase, float first_x = 0.f)
{
  CustomMsg msg;
  msg.header.stamp.fromNSec(timebase);
  msg.header.frame_id = "livox_frame";
  msg.timebase = timebase;
  const PointBuffer b = scene.frame(2400, {});
  for (size_t k = 0; k < b.size(); ++k)
  {
    CustomPoint p;
    p.offset_time = static_cast<uint32_t>(k * 100000000ull / b.size());
    p.x = readAt<float>(b.point(k), 0) + first_x;
    p.y = readAt<float>(b.point(k), 4);
    p.z = readAt<float>(b.point(k), 8);
    p.reflectivity = 10;
    msg.points.push_back(p);
  }
  msg.point_num = msg.points.size();
  return msg;
}

/// The first half of the message's bytes under the driver's type: its declared point count
/// runs past the end of the record.
topic_tools::ShapeShifter truncated(const CustomMsg& msg)
{
  const uint32_t size = ros::serialization::serializationLength(msg);
  std::vector<uint8_t> buf(size);
  ros::serialization::OStream out(buf.data(), size);
  ros::serialization::serialize(out, msg);
  topic_tools::ShapeShifter ss;
  ss.morph(ros::message_traits::MD5Sum<CustomMsg>::value(), "livox_ros_driver/CustomMsg",
           ros::message_traits::Definition<CustomMsg>::value(), "");
  ros::serialization::IStream in(buf.data(), size / 2);
  ss.read(in);
  return ss;
}
}  // namespace

// One bad packet in a recording must not lose the rest of it (issue 7: a timebase of 2^63 ended
// process_bag with "Tried to insert a message with time less than ros::TIME_MIN").
TEST_F(SegmenterTools, ProcessBagSkipsBadPacketsCountsThemAndWritesTheRest)
{
  const std::string in = dir_ + "/glitch.bag";
  size_t bad = 0;
  {
    rosbag::Bag bag(in, rosbag::bagmode::Write);
    for (int i = 0; i < 40; ++i)
    {
      const uint64_t t = 1700000000000000000ULL + i * 100000000ULL;
      CustomMsg msg = sceneCustom(scene_, t);
      const ros::Time when = msg.header.stamp;
      bag.write("/livox/lidar", when, livox_surveillance_test::asForeignType(msg, "livox_ros_driver/CustomMsg"));
      if (i % 10 != 5)
        continue;
      // Between two good packets: each glitch a driver can send, recorded at a valid bag time.
      for (const uint64_t glitch : {1ULL << 63, ~0ULL, t + 3 * 86400ULL * 1000000000ULL})
      {
        CustomMsg g = sceneCustom(scene_, t, 1000.f);
        g.timebase = glitch;
        bag.write("/livox/lidar", when, livox_surveillance_test::asForeignType(g, "livox_ros_driver/CustomMsg"));
        ++bad;
      }
      CustomMsg wrong_count = sceneCustom(scene_, t, 1000.f);
      wrong_count.point_num = 7;
      bag.write("/livox/lidar", when, livox_surveillance_test::asForeignType(wrong_count, "livox_ros_driver/CustomMsg"));
      ++bad;
      // A message cut short inside its record: it cannot be deserialised.
      bag.write("/livox/lidar", when, truncated(msg));
      ++bad;
    }
  }
  int status = 0;
  const std::string out =
      run(toolPath("process_bag") + " " + in + " " + dir_ + "/glitch_out.bag --quiet --params " + dir_ + "/params.yaml",
          &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("past what ros::Time can hold"), std::string::npos) << out;
  EXPECT_NE(out.find("max_time_jump"), std::string::npos) << out;
  EXPECT_NE(out.find("point_num 7"), std::string::npos) << out;
  EXPECT_NE(out.find("cannot be read"), std::string::npos) << out;
  EXPECT_NE(out.find(std::to_string(40 + bad) + " messages read, " + std::to_string(bad) + " refused (12 for their times)"),
            std::string::npos)
      << out;
  rosbag::Bag bag(dir_ + "/glitch_out.bag", rosbag::bagmode::Read);
  rosbag::View labeled(bag, rosbag::TopicQuery("labeled"));
  EXPECT_GE(labeled.size(), 39u) << "every good packet after the glitches was processed";
  ros::Time last;
  for (const rosbag::MessageInstance& m : labeled)
  {
    const auto c = m.instantiate<sensor_msgs::PointCloud2>();
    ASSERT_TRUE(c);
    EXPECT_GE(c->header.stamp.toSec(), 1700000000.0 - 1e-6);
    EXPECT_LT(c->header.stamp.toSec(), 1700000004.1);
    EXPECT_GE(c->header.stamp, last);
    last = c->header.stamp;
    for (uint32_t k = 0; k < c->width; ++k)
      ASSERT_LT(readAt<float>(&c->data[k * c->point_step], 0), 500.f) << "a refused packet's point was labelled";
  }
}

// A sensor clock that counts from power-on stamps its first frame 0, before ros::TIME_MIN.
TEST_F(SegmenterTools, ProcessBagWritesFramesStampedAtTimeZero)
{
  const std::string in = dir_ + "/boot.bag";
  {
    rosbag::Bag bag(in, rosbag::bagmode::Write);
    for (int i = 0; i < 12; ++i)
    {
      const CustomMsg msg = sceneCustom(scene_, 20000000ULL + i * 100000000ULL);  // 20 ms after boot
      bag.write("/livox/lidar", msg.header.stamp, msg);
    }
  }
  int status = 0;
  const std::string out = run(toolPath("process_bag") + " " + in + " " + dir_ + "/boot_out.bag --quiet", &status);
  ASSERT_EQ(status, 0) << out;
  rosbag::Bag bag(dir_ + "/boot_out.bag", rosbag::bagmode::Read);
  rosbag::View frames(bag, rosbag::TopicQuery("frames"));
  ASSERT_GE(frames.size(), 12u);
  const auto first = frames.begin()->instantiate<sensor_msgs::PointCloud2>();
  EXPECT_EQ(first->header.stamp.toNSec(), 0u) << "the frame keeps its own stamp";
}
