// Faults of the driver's packet stream through the FrameAssembler (the nodelet's and the tools'
// one path to frames): packets lost, duplicated, out of order, a driver restart, a looping bag.
// Frames must stay what the packets that did arrive make, and every anomaly must be counted.
#include <algorithm>
#include <cstring>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "livox_surveillance/ros/frame_assembler.h"
#include "livox_surveillance/ros/simulator_messages.h"

using namespace livox_surveillance;

namespace
{
constexpr int64_t kStart = 1700000000000000000LL;  // a multiple of the 100 ms window
constexpr double kFreq = 50.0;                      // 20 ms packets: 5 per frame
constexpr int kPerFrame = 5;

// A point by its coordinates' bits: enough to tell the simulator's points apart.
using Key = std::tuple<uint32_t, uint32_t, uint32_t>;

Key keyOf(float x, float y, float z)
{
  uint32_t a, b, c;
  std::memcpy(&a, &x, 4), std::memcpy(&b, &y, 4), std::memcpy(&c, &z, 4);
  return Key(a, b, c);
}

// The simulated courtyard cut into the driver's packets, made once for every test.
const std::vector<CustomMsgPtr>& packets()
{
  static std::vector<CustomMsgPtr> all;
  if (all.empty())
  {
    SimulationSpec spec;
    spec.scene = LIVOX_PACKAGE_DIR "/scenes/courtyard.yaml";
    spec.publish_freq = kFreq;
    spec.start_ns = kStart;
    std::unique_ptr<Simulator> sim = makeSimulator(spec);
    const PacketSchedule schedule(*sim, kFreq, kStart);
    std::vector<SimPoint> points;
    for (uint64_t k = 0; k < 150; ++k)  // 3 s
    {
      sim->simulate(schedule.firstPoint(k), schedule.pointCount(k), &points);
      all.push_back(toCustomMsg(points, *sim, schedule.firstPoint(k), kStart, "livox_frame"));
    }
  }
  return all;
}

std::set<Key> keysOf(const CustomMsg& m)
{
  std::set<Key> keys;
  for (const CustomPoint& p : m.points)
    if (p.x != 0.0f || p.y != 0.0f || p.z != 0.0f)
      keys.insert(keyOf(p.x, p.y, p.z));
  return keys;
}

struct FaultRun
{
  std::map<int64_t, std::set<Key>> frames;  // by stamp (ns)
  std::vector<sensor_msgs::PointCloud2Ptr> messages;
  IntegratorStats stats;
};

FaultRun feed(const std::vector<CustomMsgPtr>& stream)
{
  FrameAssembler assembler{AssemblerOptions()};
  FaultRun run;
  auto take = [&run](std::vector<sensor_msgs::PointCloud2Ptr>& frames) {
    for (const sensor_msgs::PointCloud2Ptr& f : frames)
    {
      std::set<Key>& keys = run.frames[static_cast<int64_t>(f->header.stamp.toNSec())];
      for (size_t i = 0; i < f->width; ++i)
      {
        float xyz[3];
        std::memcpy(xyz, &f->data[i * f->point_step], sizeof(xyz));  // x y z lead the Livox layout
        keys.insert(keyOf(xyz[0], xyz[1], xyz[2]));
      }
      run.messages.push_back(f);
    }
  };
  for (const CustomMsgPtr& m : stream)
  {
    FrameAssembler::Result r = assembler.add(*m);
    EXPECT_TRUE(r.error.empty()) << r.error;
    take(r.frames);
  }
  std::vector<sensor_msgs::PointCloud2Ptr> last = assembler.flush();
  take(last);
  run.stats = assembler.integrator().stats();
  return run;
}

const FaultRun& clean()
{
  static const FaultRun run = feed(packets());
  return run;
}

int64_t windowOf(uint64_t packet) { return kStart + static_cast<int64_t>(packet / kPerFrame) * 100000000LL; }
}  // namespace

TEST(Faults, CleanStreamHasNoAnomalies)
{
  const FaultRun& r = clean();
  EXPECT_EQ(r.frames.size(), packets().size() / kPerFrame);
  EXPECT_EQ(r.stats.gaps, 0u);
  EXPECT_EQ(r.stats.missing_packets, 0u);
  EXPECT_EQ(r.stats.duplicate_packets, 0u);
  EXPECT_EQ(r.stats.out_of_order_packets, 0u);
  EXPECT_EQ(r.stats.dropped_late, 0u);
  EXPECT_EQ(r.stats.resets, 0u);
}

TEST(Faults, FivePercentOfPacketsLostAreCountedAndTheOtherFramesStayExact)
{
  std::mt19937 rng(12);
  std::bernoulli_distribution lose(0.05);
  std::vector<CustomMsgPtr> stream;
  std::map<int64_t, std::set<Key>> lost_keys;
  uint64_t lost = 0, runs = 0;
  bool in_run = false;
  for (size_t k = 0; k < packets().size(); ++k)
  {
    // The first and the last packet are kept: a loss shows only between two packets that arrived.
    if (k > 0 && k + 1 < packets().size() && lose(rng))
    {
      ++lost;
      runs += in_run ? 0 : 1;
      in_run = true;
      const std::set<Key> keys = keysOf(*packets()[k]);
      lost_keys[windowOf(k)].insert(keys.begin(), keys.end());
      continue;
    }
    in_run = false;
    stream.push_back(packets()[k]);
  }
  ASSERT_GE(lost, 4u);  // the seed gives a handful; the test is meaningless without
  const FaultRun r = feed(stream);
  EXPECT_EQ(r.stats.missing_packets, lost);
  EXPECT_EQ(r.stats.gaps, runs);
  EXPECT_NEAR(r.stats.missing_ns * 1e-9, lost / kFreq, 0.001);
  EXPECT_EQ(r.stats.duplicate_packets + r.stats.out_of_order_packets + r.stats.dropped_late, 0u);
  // Each frame holds exactly the points of its window that arrived.
  for (const auto& f : clean().frames)
  {
    std::set<Key> expected;
    std::set_difference(f.second.begin(), f.second.end(), lost_keys[f.first].begin(), lost_keys[f.first].end(),
                        std::inserter(expected, expected.end()));
    if (expected.empty())
      EXPECT_EQ(r.frames.count(f.first), 0u);
    else
      EXPECT_EQ(r.frames.at(f.first), expected) << "frame at " << f.first;
  }
}

TEST(Faults, DuplicatedPacketsAreRefusedAndCountedAndFramesAreByteIdentical)
{
  std::vector<CustomMsgPtr> stream;
  uint64_t duplicates = 0;
  for (size_t k = 0; k < packets().size(); ++k)
  {
    stream.push_back(packets()[k]);
    if (k % 7 == 3)  // resent at once
      stream.push_back(packets()[k]), ++duplicates;
    if (k % 11 == 5 && k >= 3)  // resent a few packets later (the network held a copy)
      stream.push_back(packets()[k - 3]), ++duplicates;
  }
  const FaultRun r = feed(stream);
  EXPECT_EQ(r.stats.duplicate_packets, duplicates);
  EXPECT_EQ(r.stats.missing_packets + r.stats.out_of_order_packets + r.stats.dropped_late, 0u);
  ASSERT_EQ(r.messages.size(), clean().messages.size());
  for (size_t i = 0; i < r.messages.size(); ++i)
  {
    EXPECT_EQ(r.messages[i]->header.stamp, clean().messages[i]->header.stamp);
    EXPECT_TRUE(r.messages[i]->data == clean().messages[i]->data) << "frame " << i;
  }
}

TEST(Faults, PacketsOutOfOrderWithinAFrameLoseNothingAcrossAFrameBorderAreCountedLate)
{
  std::vector<CustomMsgPtr> stream(packets().begin(), packets().end());
  // Swap packets 5j+1 and 5j+2 (the same window) for every third frame, and once 5j+4 with
  // 5(j+1) (across a border: the later packet closes the window the earlier one belongs to).
  uint64_t swaps = 0;
  for (size_t j = 0; j + 1 < packets().size() / kPerFrame; j += 3)
    std::swap(stream[kPerFrame * j + 1], stream[kPerFrame * j + 2]), ++swaps;
  const size_t across = kPerFrame * 10 + 4;
  std::swap(stream[across], stream[across + 1]);
  const FaultRun r = feed(stream);
  EXPECT_EQ(r.stats.out_of_order_packets, swaps + 1);
  // The overtaken packets arrived: nothing is missing, no gap is left open.
  EXPECT_EQ(r.stats.missing_packets, 0u);
  EXPECT_EQ(r.stats.gaps, 0u);
  EXPECT_EQ(r.stats.missing_ns, 0);
  const std::set<Key> late = keysOf(*packets()[across]);
  EXPECT_EQ(r.stats.dropped_late + r.stats.merged_late, late.size());
  for (const auto& f : clean().frames)
  {
    if (f.first == windowOf(across))
    {
      std::set<Key> expected;
      std::set_difference(f.second.begin(), f.second.end(), late.begin(), late.end(),
                          std::inserter(expected, expected.end()));
      EXPECT_EQ(r.frames.at(f.first), expected);
    }
    else if (f.first == windowOf(across + 1))
    {
      // The points of the late packet within late_tolerance are merged into the next frame.
      const std::set<Key>& got = r.frames.at(f.first);
      EXPECT_TRUE(std::includes(got.begin(), got.end(), f.second.begin(), f.second.end()));
      EXPECT_EQ(got.size(), f.second.size() + r.stats.merged_late);
    }
    else
      EXPECT_EQ(r.frames.at(f.first), f.second) << "frame at " << f.first;
  }
  EXPECT_EQ(r.stats.points_in, r.stats.points_out + r.stats.dropped_invalid + r.stats.dropped_late);
}

namespace
{
CustomMsgPtr shifted(const CustomMsg& m, int64_t by_ns)
{
  CustomMsgPtr c(new CustomMsg(m));
  c->timebase = static_cast<uint64_t>(static_cast<int64_t>(m.timebase) + by_ns);
  c->header.stamp.fromNSec(c->timebase);
  return c;
}
}  // namespace

TEST(Faults, DriverRestartWithTimeGoingBackResetsOnceAndFramesStayExact)
{
  // 1.5 s of stream, then the driver restarts and its clock reads 10 s earlier.
  const size_t before = 75;
  const int64_t back = -10000000000LL;
  std::vector<CustomMsgPtr> stream(packets().begin(), packets().begin() + before);
  for (size_t k = before; k < packets().size(); ++k)
    stream.push_back(shifted(*packets()[k], back));
  const FaultRun r = feed(stream);
  EXPECT_EQ(r.stats.resets, 1u);
  EXPECT_EQ(r.stats.missing_packets + r.stats.duplicate_packets + r.stats.out_of_order_packets + r.stats.dropped_late,
            0u);
  ASSERT_EQ(r.frames.size(), clean().frames.size());
  for (const auto& f : clean().frames)
  {
    const bool after = f.first >= windowOf(before);
    ASSERT_EQ(r.frames.count(f.first + (after ? back : 0)), 1u);
    EXPECT_EQ(r.frames.at(f.first + (after ? back : 0)), f.second);
  }
}

TEST(Faults, ALoopingBagResetsAtEachLoopAndRepeatsItsFramesExactly)
{
  // A 2 s bag played three times: the same packets, byte for byte, each time.
  const size_t length = 100;
  std::vector<CustomMsgPtr> stream;
  for (int loop = 0; loop < 3; ++loop)
    stream.insert(stream.end(), packets().begin(), packets().begin() + length);
  FrameAssembler assembler{AssemblerOptions()};
  std::vector<sensor_msgs::PointCloud2Ptr> frames;
  for (const CustomMsgPtr& m : stream)
  {
    FrameAssembler::Result r = assembler.add(*m);
    ASSERT_TRUE(r.error.empty()) << r.error;
    frames.insert(frames.end(), r.frames.begin(), r.frames.end());
  }
  for (const sensor_msgs::PointCloud2Ptr& f : assembler.flush())
    frames.push_back(f);
  const IntegratorStats& s = assembler.integrator().stats();
  EXPECT_EQ(s.resets, 2u);
  // The start of a loop is not a copy of a recent packet, nor a gap, nor a reordering.
  EXPECT_EQ(s.duplicate_packets + s.missing_packets + s.out_of_order_packets + s.dropped_late, 0u);
  const size_t per_loop = length / kPerFrame;
  ASSERT_EQ(frames.size(), 3 * per_loop);
  for (size_t i = 0; i < per_loop; ++i)
    for (size_t loop = 1; loop < 3; ++loop)
    {
      EXPECT_EQ(frames[loop * per_loop + i]->header.stamp, frames[i]->header.stamp);
      EXPECT_TRUE(frames[loop * per_loop + i]->data == frames[i]->data) << "loop " << loop << " frame " << i;
      // Sequence numbers go on: a subscriber sees no gap and no restart.
      EXPECT_EQ(frames[loop * per_loop + i]->header.seq, frames[i]->header.seq + loop * per_loop);
    }
}
