// rostest: a simulated driver with faults through the running integrator and segmenter; every
// anomaly counted in /diagnostics and every frame accounted for.
#include <map>
#include <mutex>
#include <random>
#include <string>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/ros/simulator_messages.h"
#include "ros_test_utils.h"

using namespace livox_surveillance;
using livox_surveillance_test::waitFor;

namespace
{
constexpr int64_t kStart = 1700000000000000000LL;  // a multiple of the 100 ms window

struct Diagnostics
{
  std::mutex m;
  std::map<std::string, std::string> integrator, segmenter;
  long get(std::map<std::string, std::string>& of, const std::string& key)
  {
    std::lock_guard<std::mutex> lock(m);
    return of.count(key) ? std::stol(of[key]) : -1;
  }
};
}  // namespace

TEST(PipelineFaults, LossDuplicatesReorderingRestartAndABurstAreAllCounted)
{
  ros::NodeHandle nh;
  Diagnostics d;
  ros::Subscriber diag = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 50, [&d](const diagnostic_msgs::DiagnosticArrayConstPtr& a) {
        for (const auto& s : a->status)
        {
          std::map<std::string, std::string>* into = nullptr;
          if (s.name.find("frame_integrator: frame integrator") != std::string::npos)
            into = &d.integrator;
          else if (s.name.find("background_segmenter: background segmenter") != std::string::npos)
            into = &d.segmenter;
          if (!into)
            continue;
          std::lock_guard<std::mutex> lock(d.m);
          into->clear();
          for (const auto& kv : s.values)
            (*into)[kv.key] = kv.value;
        }
      });
  int labelled = 0;
  std::mutex lm;
  ros::Subscriber labeled = nh.subscribe<sensor_msgs::PointCloud2>("/labeled", 500,
                                                                   [&](const sensor_msgs::PointCloud2ConstPtr&) {
                                                                     std::lock_guard<std::mutex> lock(lm);
                                                                     ++labelled;
                                                                   });
  ros::Publisher pub = nh.advertise<CustomMsg>("/livox/lidar", 500);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && labeled.getNumPublishers() > 0; }, 30.0));

  SimulationSpec spec;
  spec.scene = LIVOX_PACKAGE_DIR "/scenes/courtyard.yaml";
  spec.start_ns = kStart;
  std::unique_ptr<Simulator> sim = makeSimulator(spec);
  const PacketSchedule schedule(*sim, 10.0, kStart);  // 100 ms packets: one per frame
  std::vector<SimPoint> points;
  auto packet = [&](uint64_t k, int64_t shift_ns) {
    sim->simulate(schedule.firstPoint(k), schedule.pointCount(k), &points);
    CustomMsgPtr m = toCustomMsg(points, *sim, schedule.firstPoint(k), kStart + shift_ns, "livox_frame");
    return m;
  };

  std::mt19937 rng(5);
  std::bernoulli_distribution lose(0.05);
  uint64_t lost = 0, duplicates = 0, reordered = 0;
  uint64_t k = 0;
  // 6 s at 10 Hz: 5 % lost, every 13th packet sent twice, one pair swapped.
  for (; k < 60; ++k)
  {
    if (k == 30)
    {
      pub.publish(packet(k + 1, 0));
      pub.publish(packet(k, 0));
      ++reordered;
      ++k;
    }
    else if (k > 0 && k < 59 && lose(rng))
      ++lost;
    else
    {
      CustomMsgPtr m = packet(k, 0);
      pub.publish(m);
      if (k % 13 == 6)
        pub.publish(m), ++duplicates;
    }
    waitFor([] { return false; }, 0.1);
  }
  ASSERT_GE(lost, 1u);
  // The burst: 10x the normal rate for 2 s, 200 packets (20 s of stream) at 100 per second,
  // made beforehand so that simulating them does not slow the burst down.
  std::vector<CustomMsgPtr> burst;
  for (uint64_t j = k; j < k + 200; ++j)
    burst.push_back(packet(j, 0));
  const ros::WallTime burst_start = ros::WallTime::now();
  for (size_t j = 0; j < burst.size(); ++j, ++k)
  {
    pub.publish(burst[j]);
    const ros::WallTime next = burst_start + ros::WallDuration(0.01 * (j + 1));
    waitFor([&] { return ros::WallTime::now() >= next; }, 0.02);
  }
  burst.clear();
  // The driver restarts: its clock begins again 100 s earlier; 3 s of it at 10 Hz.
  const int64_t back = -100000000000LL;
  for (const uint64_t end = k + 30; k < end; ++k)
  {
    pub.publish(packet(k, back));
    waitFor([] { return false; }, 0.1);
  }
  const uint64_t sent_packets = k;  // distinct packets of the stream
  waitFor([] { return false; }, 2.5);  // the last diagnostics

  const long frames = d.get(d.integrator, "frames");
  const long missing = d.get(d.integrator, "missing packets (estimated from the gaps)");
  const std::string all_integrator = [&] {
    std::lock_guard<std::mutex> lock(d.m);
    std::string s;
    for (const auto& kv : d.integrator)
      s += kv.first + " = " + kv.second + "\n";
    for (const auto& kv : d.segmenter)
      s += "segmenter " + kv.first + " = " + kv.second + "\n";
    return s;
  }();
  ASSERT_GE(frames, 0) << "no integrator diagnostics";
  EXPECT_EQ(d.get(d.integrator, "duplicate packets (refused)"), static_cast<long>(duplicates)) << all_integrator;
  EXPECT_EQ(d.get(d.integrator, "out-of-order packets"), static_cast<long>(reordered)) << all_integrator;
  EXPECT_EQ(d.get(d.integrator, "time-jump resets"), 1) << all_integrator;
  // The lost packets, and any the integrator's queue dropped in the burst, are missing packets;
  // with one packet per window every packet is a frame or a missing one (the last frame is still
  // open, and the reordered pair lost the overtaken packet's points as late).
  EXPECT_GE(missing, static_cast<long>(lost)) << all_integrator;
  EXPECT_EQ(frames + missing + 1 + static_cast<long>(reordered), static_cast<long>(sent_packets)) << all_integrator;
  // Every frame the integrator made was labelled, or counted as missed by the segmenter.
  const long seg_labelled = d.get(d.segmenter, "frames labelled");
  const long seg_missed = d.get(d.segmenter, "frames missed (gaps in header.seq)");
  EXPECT_EQ(seg_labelled + seg_missed + d.get(d.segmenter, "frames skipped"), frames) << all_integrator;
  std::lock_guard<std::mutex> lock(lm);
  EXPECT_EQ(labelled, seg_labelled);  // nothing lost between the segmenter and this subscriber
  std::printf("pipeline_faults: %lu packets, %lu lost on purpose, %ld missing counted, %lu duplicates, "
              "%lu reordered; %ld frames, %ld labelled, %ld missed by the segmenter\n",
              static_cast<unsigned long>(sent_packets), static_cast<unsigned long>(lost), missing,
              static_cast<unsigned long>(duplicates), static_cast<unsigned long>(reordered), frames, seg_labelled,
              seg_missed);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "pipeline_faults_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
