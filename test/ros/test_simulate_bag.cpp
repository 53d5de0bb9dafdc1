// Tests of the simulator's ROS output: packet timing, ground-truth alignment, and simulate_bag bags
// (determinism, driver MD5s, counts, round trip through the frame assembler).
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../core/temp_dir.h"
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <ros/package.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>

#include "livox_surveillance/ros/frame_assembler.h"
#include "livox_surveillance/ros/simulator_messages.h"

using namespace livox_surveillance;

namespace
{
// livox_ros_driver's CustomMsg MD5 (rosmsg md5 livox_ros_driver/CustomMsg).
const char* kDriverMd5 = "e4d6829bdfe657cb6c21a746c86b21a6";

// simulate_bag lives beside this test binary in devel/lib/livox_surveillance.
std::string toolPath()
{
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  std::string self(buf, n > 0 ? n : 0);
  return self.substr(0, self.rfind('/')) + "/simulate_bag";
}

std::string makeBag(const std::string& name, const std::string& args)
{
  const std::string out = livox_surveillance_test::scratchDir() + "/" + name + ".bag";
  const std::string cmd = toolPath() + " --quiet " + args + " " + out + " > /dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return out;
}

std::string bytes(const std::string& path)
{
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::unique_ptr<Simulator> courtyard(uint64_t seed = 1)
{
  SimulationSpec spec;
  spec.options.seed = seed;
  return makeSimulator(spec);
}
}  // namespace

TEST(SimulatorMessages, PacketTimingMatchesThePointRate)
{
  const auto sim = courtyard();
  const int64_t start = 1700000000LL * 1000000000LL;
  const PacketSchedule schedule(*sim, 10.0, start);
  std::vector<SimPoint> points;
  int64_t previous_last = -1;
  for (uint64_t k = 0; k < 15; ++k)
  {
    const uint64_t first = schedule.firstPoint(k);
    ASSERT_EQ(schedule.pointCount(k), 24000u) << "packet " << k;
    sim->simulate(first, schedule.pointCount(k), &points);
    const CustomMsgPtr msg = toCustomMsg(points, *sim, first, start, "livox_frame");
    ASSERT_EQ(msg->point_num, msg->points.size());
    EXPECT_EQ(msg->header.stamp.toNSec(), msg->timebase);
    EXPECT_EQ(static_cast<int64_t>(msg->timebase), start + static_cast<int64_t>(k) * 100000000LL);
    for (size_t i = 1; i < msg->points.size(); ++i)
    {
      ASSERT_GT(msg->points[i].offset_time, msg->points[i - 1].offset_time) << "packet " << k << " point " << i;
      // 240,000 points/s: 4166.7 ns apart, rounded to whole ns.
      ASSERT_NEAR(static_cast<double>(msg->points[i].offset_time), i * 1e9 / 240000.0, 1.0);
    }
    // Packets join seamlessly: the next packet's first point is one point period after this one's last.
    const int64_t first_t = static_cast<int64_t>(msg->timebase);
    if (previous_last >= 0)
    {
      EXPECT_NEAR(static_cast<double>(first_t - previous_last), 1e9 / 240000.0, 1.0);
    }
    previous_last = first_t + msg->points.back().offset_time;
  }
}

TEST(SimulatorMessages, GroundTruthIsAlignedPointByPoint)
{
  const auto sim = courtyard();
  std::vector<SimPoint> points;
  const uint64_t first = sim->firstIndexAt(20000000000LL);
  sim->simulate(first, 24000, &points);
  const CustomMsgPtr msg = toCustomMsg(points, *sim, first, 0, "livox_frame");
  const sensor_msgs::PointCloud2Ptr gt = toGroundTruthMsg(points, msg->header);
  ASSERT_EQ(gt->width, msg->point_num);
  EXPECT_EQ(gt->header.stamp, msg->header.stamp);
  ASSERT_EQ(gt->fields.size(), 2u);
  EXPECT_EQ(gt->fields[0].name, "gt_label");
  EXPECT_EQ(gt->fields[1].name, "gt_instance");
  size_t fg = 0;
  for (size_t i = 0; i < points.size(); ++i)
  {
    ASSERT_EQ(gt->data[4 * i], points[i].label);
    ASSERT_EQ(readAt<uint16_t>(&gt->data[4 * i], 2), points[i].instance);
    fg += points[i].label;
  }
  EXPECT_GT(fg, 0u) << "20 s into the courtyard someone is in view";

  const sensor_msgs::PointCloud2Ptr cloud = toLidarCloudMsg(points, *sim, first, 0, "livox_frame");
  ASSERT_EQ(cloud->width, points.size());
  for (size_t i = 0; i < points.size(); ++i)
  {
    const uint8_t* p = &cloud->data[i * cloud->point_step];
    ASSERT_EQ(readAt<float>(p, 0), points[i].x);
    ASSERT_EQ(p[18], points[i].label);
    ASSERT_EQ(readAt<uint16_t>(p, 20), points[i].instance);
    ASSERT_EQ(readAt<uint32_t>(p, 24), msg->points[i].offset_time);
  }
}

TEST(SimulateBag, SameSeedSameBytes)
{
  const std::string a = makeBag("seed_a", "--duration 1.5 --seed 5");
  const std::string b = makeBag("seed_b", "--duration 1.5 --seed 5");
  const std::string c = makeBag("seed_c", "--duration 1.5 --seed 6");
  const std::string ba = bytes(a);
  ASSERT_GT(ba.size(), 1000000u);
  EXPECT_TRUE(ba == bytes(b)) << "two runs with seed 5 differ";
  EXPECT_FALSE(ba == bytes(c)) << "seeds 5 and 6 gave the same bag";
}

TEST(SimulateBag, RoundTripDriverTypesAndCounts)
{
  const std::string path = makeBag("round_trip", "--duration 2");
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  std::map<std::string, size_t> count;
  std::map<std::string, std::string> md5, type;
  for (const rosbag::ConnectionInfo* c : rosbag::View(bag).getConnections())
  {
    md5[c->topic] = c->md5sum;
    type[c->topic] = c->datatype;
  }
  EXPECT_EQ(md5["/livox/lidar"], kDriverMd5);
  EXPECT_EQ(type["/livox/lidar"], "livox_ros_driver/CustomMsg");
  EXPECT_EQ(std::string(ros::message_traits::MD5Sum<CustomMsg>::value()), kDriverMd5);
  EXPECT_EQ(type["/livox/ground_truth"], "sensor_msgs/PointCloud2");
  EXPECT_EQ(type["/livox/background_range_image"], "sensor_msgs/Image");
  EXPECT_EQ(type["/tf_static"], "tf2_msgs/TFMessage");

  AssemblerOptions options;
  FrameAssembler assembler(options);
  std::vector<uint32_t> lidar_points, truth_points;
  size_t frames = 0, frame_points = 0, valid_points = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag))
  {
    ++count[m.getTopic()];
    if (m.getTopic() == "/livox/lidar")
    {
      const CustomMsg::ConstPtr msg = m.instantiate<CustomMsg>();
      ASSERT_TRUE(msg);
      lidar_points.push_back(msg->point_num);
      EXPECT_EQ(m.getTime(), msg->header.stamp);
      for (const CustomPoint& p : msg->points)
        valid_points += !(p.x == 0 && p.y == 0 && p.z == 0);
      const FrameAssembler::Result r = assembler.add(*msg);
      ASSERT_EQ(r.error, "");
      for (const auto& f : r.frames)
      {
        ++frames;
        frame_points += f->width;
      }
    }
    else if (m.getTopic() == "/livox/ground_truth")
      truth_points.push_back(m.instantiate<sensor_msgs::PointCloud2>()->width);
    else if (m.getTopic() == "/livox/background_range_image")
    {
      const sensor_msgs::Image::ConstPtr img = m.instantiate<sensor_msgs::Image>();
      EXPECT_EQ(img->encoding, "32FC1");
      EXPECT_EQ(img->width, 600u);
      EXPECT_EQ(img->height, 660u);
    }
    else if (m.getTopic() == "/tf_static")
    {
      const tf2_msgs::TFMessage::ConstPtr tf = m.instantiate<tf2_msgs::TFMessage>();
      ASSERT_EQ(tf->transforms.size(), 1u);
      EXPECT_EQ(tf->transforms[0].child_frame_id, "livox_frame");
      EXPECT_NEAR(tf->transforms[0].transform.translation.z, 1.5, 1e-9);
    }
  }
  for (const auto& f : assembler.flush())
  {
    ++frames;
    frame_points += f->width;
  }
  EXPECT_EQ(count["/livox/lidar"], 20u);
  EXPECT_EQ(count["/livox/ground_truth"], 20u);
  EXPECT_EQ(count["/livox/ground_truth_objects"], 20u);
  EXPECT_EQ(count["/livox/background_range_image"], 1u);
  EXPECT_EQ(count["/tf_static"], 1u);
  EXPECT_EQ(lidar_points, truth_points);
  for (uint32_t n : lidar_points)
    EXPECT_EQ(n, 24000u);
  EXPECT_EQ(frames, 20u);
  EXPECT_EQ(frame_points, valid_points) << "every valid point reaches a frame; no-returns are dropped there";
}

TEST(SimulateBag, PointCloud2FormatCarriesGroundTruthIntoFrames)
{
  const std::string path = makeBag("pc2", "--duration 1 --format pointcloud2");
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  AssemblerOptions options;
  FrameAssembler assembler(options);
  size_t messages = 0, fg = 0;
  std::vector<sensor_msgs::PointCloud2Ptr> frames;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/livox/lidar")))
  {
    const sensor_msgs::PointCloud2::ConstPtr msg = m.instantiate<sensor_msgs::PointCloud2>();
    ASSERT_TRUE(msg);
    ++messages;
    ASSERT_EQ(msg->width, 24000u);
    FrameAssembler::Result r = assembler.add(*msg);
    ASSERT_EQ(r.error, "");
    frames.insert(frames.end(), r.frames.begin(), r.frames.end());
  }
  EXPECT_EQ(messages, 10u);
  for (const auto& f : assembler.flush())
    frames.push_back(f);
  ASSERT_EQ(frames.size(), 10u) << "frames are cut by offset_time, one per 100 ms";
  int label = -1;
  for (size_t i = 0; i < frames[5]->fields.size(); ++i)
    if (frames[5]->fields[i].name == "gt_label")
      label = static_cast<int>(i);
  ASSERT_GE(label, 0) << "the integrator must keep the gt_label field";
  for (const auto& f : frames)
    for (size_t i = 0; i < f->width; ++i)
      fg += f->data[i * f->point_step + f->fields[label].offset];
  EXPECT_GT(fg, 0u);
}

TEST(SimulateBag, BadArgumentsFailClearly)
{
  const std::string tool = toolPath();
  const std::string out = " " + livox_surveillance_test::scratchDir() + "/x.bag 2> /dev/null";
  EXPECT_EQ(std::system((tool + " --help > /dev/null").c_str()), 0);
  EXPECT_NE(std::system((tool + " --scene no_such_scene" + out).c_str()), 0);
  EXPECT_NE(std::system((tool + " --duration -1" + out).c_str()), 0);
  EXPECT_NE(std::system((tool + " --format xyz" + out).c_str()), 0);
  EXPECT_NE(std::system((tool + " --start-time 1e300" + out).c_str()), 0);
  EXPECT_NE(std::system((tool + " --duration 1 /no/such/dir/x.bag 2> /dev/null").c_str()), 0);
  EXPECT_NE(std::system((tool + " 2> /dev/null").c_str()), 0);
}

// A scan-pattern table whose header claims 10^12 rows, or angles of 1e30 rad: a message naming
// the file and the problem, exit 1, never std::bad_alloc (issue 7).
TEST(SimulateBag, CorruptScanPatternTablesAreNamed)
{
  auto npy = [](const std::string& name, const std::string& shape, const std::vector<float>& values) {
    std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape + ", }";
    while ((10 + dict.size() + 1) % 64 != 0)
      dict += ' ';
    dict += '\n';
    std::string bytes = std::string("\x93NUMPY\x01\x00", 8) + char(dict.size() & 0xff) + char(dict.size() >> 8) + dict;
    bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
    const std::string path = livox_surveillance_test::scratchDir() + "/" + name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  };
  const std::string huge = npy("huge.npy", "(1000000000000, 2)", {0.1f, 0.2f, 0.3f, 0.4f});
  const std::string wild = npy("wild.npy", "(2, 2)", {0.1f, 0.2f, 1e30f, 0.4f});
  for (const auto& c : {std::make_pair(huge, std::string("claims 1000000000000 x 2")),
                        std::make_pair(wild, std::string("row 1 has azimuth"))})
  {
    const std::string log = livox_surveillance_test::scratchDir() + "/err.txt";
    const std::string cmd = toolPath() + " --quiet --duration 1 --scan-pattern " + c.first + " " +
                            livox_surveillance_test::scratchDir() + "/never.bag 2> " + log;
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 1);
    const std::string err = bytes(log);
    EXPECT_NE(err.find(c.first), std::string::npos) << err;
    EXPECT_NE(err.find(c.second), std::string::npos) << err;
    EXPECT_EQ(err.find("bad_alloc"), std::string::npos) << err;
  }
}
