// rostest of multi_sensor.launch: three sensors in one manager, no cross-talk between them.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <functional>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/SegmenterStats.h"
#include "ros_test_utils.h"

using livox_surveillance_test::waitFor;

namespace
{
const int kSensors = 3;

// Drops the labelled-cloud subscriptions (every other one, see below) once their field check is done.
void labeled_subs_shutdown(std::vector<ros::Subscriber>& subs)
{
  for (ros::Subscriber& s : subs)
    if (s.getTopic().find("/labeled") != std::string::npos)
      s.shutdown();
}

struct Stream
{
  std::mutex m;
  int frames = 0;
  int wrong_frame_id = 0;
  int without_label = 0;
  int skipped = 0;
  int clouds = 0;
  std::string last_frame_id;
  sensor_msgs::ImageConstPtr model, truth;
  std::map<std::string, std::string> segmenter, integrator;  // their /diagnostics
  ros::Time segmenter_stamp, integrator_stamp;               // when each was published
  std::vector<std::pair<ros::Time, long>> made;               // the integrator's frame count over time
};

// A counter of a diagnostics status, -1 when it is not (yet) there or not a number.
long count(const std::map<std::string, std::string>& values, const std::string& key)
{
  const auto it = values.find(key);
  if (it == values.end())
    return -1;
  char* end = nullptr;
  const long v = std::strtol(it->second.c_str(), &end, 10);
  return end != it->second.c_str() && *end == '\0' ? v : -1;
}

// Median |a - b| over the pixels where both are measured, and how many there are.
double medianDifference(const sensor_msgs::Image& a, const sensor_msgs::Image& b, size_t* count)
{
  std::vector<double> d;
  if (a.width == b.width && a.height == b.height && a.data.size() == b.data.size())
  {
    const float* pa = reinterpret_cast<const float*>(a.data.data());
    const float* pb = reinterpret_cast<const float*>(b.data.data());
    for (size_t i = 0; i < a.data.size() / 4; ++i)
      if (std::isfinite(pa[i]) && std::isfinite(pb[i]))
        d.push_back(std::fabs(pa[i] - pb[i]));
  }
  *count = d.size();
  if (d.empty())
    return NAN;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}
}  // namespace

TEST(MultiSensor, ThreeSensorsInOneManagerEachLabelledAt10HzWithoutCrossTalk)
{
  ros::NodeHandle nh;
  Stream s[kSensors];
  std::vector<ros::Subscriber> subs;
  for (int k = 0; k < kSensors; ++k)
  {
    const std::string ns = "/sensor" + std::to_string(k + 1);
    const std::string frame = "sensor" + std::to_string(k + 1) + "_frame";
    Stream* st = &s[k];
    // The segmenter's per-frame statistics carry each labelled frame's header: the labelled
    // stream's rate and frame ids without shipping 24,000-point clouds to this node three times.
    subs.push_back(nh.subscribe<livox_surveillance::SegmenterStats>(
        ns + "/segmenter_stats", 50, [st, frame](const livox_surveillance::SegmenterStatsConstPtr& c) {
          std::lock_guard<std::mutex> lock(st->m);
          ++st->frames;
          st->last_frame_id = c->header.frame_id;
          st->wrong_frame_id += c->header.frame_id != frame;
          st->skipped += c->skipped;
        }));
    subs.push_back(nh.subscribe<sensor_msgs::PointCloud2>(ns + "/labeled", 2,
                                                          [st](const sensor_msgs::PointCloud2ConstPtr& c) {
                                                            std::lock_guard<std::mutex> lock(st->m);
                                                            ++st->clouds;
                                                            st->without_label += std::none_of(
                                                                c->fields.begin(), c->fields.end(),
                                                                [](const sensor_msgs::PointField& f) {
                                                                  return f.name == "label";
                                                                });
                                                          }));
    subs.push_back(nh.subscribe<sensor_msgs::Image>(ns + "/livox/background_range_image", 1,
                                                    [st](const sensor_msgs::ImageConstPtr& i) {
                                                      std::lock_guard<std::mutex> lock(st->m);
                                                      st->truth = i;
                                                    }));
  }
  ros::Subscriber diag = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 50, [&s](const diagnostic_msgs::DiagnosticArrayConstPtr& a) {
        for (const auto& status : a->status)
          for (int k = 0; k < kSensors; ++k)
          {
            const std::string ns = "sensor" + std::to_string(k + 1) + "/";
            if (status.name.find(ns) == std::string::npos)
              continue;
            std::map<std::string, std::string>* into = nullptr;
            ros::Time* stamp = nullptr;
            if (status.name.find("background_segmenter: background segmenter") != std::string::npos)
              into = &s[k].segmenter, stamp = &s[k].segmenter_stamp;
            else if (status.name.find("frame_integrator: frame integrator") != std::string::npos)
              into = &s[k].integrator, stamp = &s[k].integrator_stamp;
            if (!into)
              continue;
            std::lock_guard<std::mutex> lock(s[k].m);
            *stamp = a->header.stamp;
            into->clear();
            for (const auto& kv : status.values)
              (*into)[kv.key] = kv.value;
            if (into == &s[k].integrator && count(*into, "frames") >= 0)
              s[k].made.emplace_back(*stamp, count(*into, "frames"));
          }
      });

  auto all = [&](const std::function<bool(Stream&)>& f) {
    for (Stream& st : s)
    {
      std::lock_guard<std::mutex> lock(st.m);
      if (!f(st))
        return false;
    }
    return true;
  };
  ASSERT_TRUE(waitFor([&] { return all([](Stream& st) { return st.clouds > 0 && st.truth; }); }, 60.0))
      << "not every sensor labels frames";
  labeled_subs_shutdown(subs);
  // 5 s of each labelled stream: 10 Hz each, while the three share the manager.
  for (Stream& st : s)
  {
    std::lock_guard<std::mutex> lock(st.m);
    st.frames = 0;
  }
  const ros::WallTime t0 = ros::WallTime::now();
  std::vector<size_t> made_at_start(kSensors);
  for (int k = 0; k < kSensors; ++k)
  {
    std::lock_guard<std::mutex> lock(s[k].m);
    made_at_start[k] = s[k].made.size();
  }
  waitFor([] { return false; }, 5.0);
  const double elapsed = (ros::WallTime::now() - t0).toSec();
  for (int k = 0; k < kSensors; ++k)
  {
    std::lock_guard<std::mutex> lock(s[k].m);
    const double hz = s[k].frames / elapsed;
    // What the sensor's simulator and integrator made meanwhile (from the integrator's
    // diagnostics): tells a segmenter that falls behind from a machine that makes no 10 Hz at all.
    double made_hz = NAN;
    if (made_at_start[k] >= 1 && s[k].made.size() > made_at_start[k])
    {
      const auto &a = s[k].made[made_at_start[k] - 1], &b = s[k].made.back();
      made_hz = (b.second - a.second) / std::max(1e-3, (b.first - a.first).toSec());
    }
    std::printf("multi_sensor: sensor%d: %.2f Hz labelled, %.2f Hz made by its integrator\n", k + 1, hz, made_hz);
    EXPECT_GT(hz, 8.5) << "sensor" << k + 1 << " (its integrator made " << made_hz << " Hz)";
    EXPECT_LT(hz, 11.5) << "sensor" << k + 1;
    EXPECT_EQ(s[k].wrong_frame_id, 0) << "sensor" << k + 1 << " got frames of " << s[k].last_frame_id;
    EXPECT_EQ(s[k].without_label, 0);
    EXPECT_EQ(s[k].skipped, 0) << "sensor" << k + 1 << " skipped frames (another sensor's?)";
  }

  // Each model against each scene's true background: close to its own, far from the others'.
  for (int k = 0; k < kSensors; ++k)
  {
    Stream* st = &s[k];
    ros::Subscriber model = nh.subscribe<sensor_msgs::Image>(
        "/sensor" + std::to_string(k + 1) + "/background_image", 1, [st](const sensor_msgs::ImageConstPtr& i) {
          std::lock_guard<std::mutex> lock(st->m);
          st->model = i;
        });
    ASSERT_TRUE(waitFor([st] { std::lock_guard<std::mutex> lock(st->m); return bool(st->model); }, 20.0))
        << "no background_image from sensor" << k + 1;
  }
  for (int k = 0; k < kSensors; ++k)
    for (int j = 0; j < kSensors; ++j)
    {
      size_t n = 0;
      const double d = medianDifference(*s[k].model, *s[j].truth, &n);
      ASSERT_GT(n, 1000u) << "model " << k + 1 << " vs scene " << j + 1;
      if (j == k)
        EXPECT_LT(d, 0.2) << "sensor" << k + 1 << "'s model is not its own scene";
      else
        EXPECT_GT(d, 1.0) << "sensor" << k + 1 << "'s model looks like sensor" << j + 1 << "'s scene";
    }

  // Every frame the integrator of a sensor made reached that sensor's segmenter, and none was
  // refused as another sensor's (a foreign frame id is skipped and counted).
  ASSERT_TRUE(waitFor([&] { return all([](Stream& st) { return st.segmenter.count("frames labelled") > 0; }); }, 10.0));
  for (int k = 0; k < kSensors; ++k)
  {
    std::lock_guard<std::mutex> lock(s[k].m);
    EXPECT_EQ(s[k].segmenter["frames skipped"], "0") << "sensor" << k + 1;
    EXPECT_EQ(s[k].segmenter["frames malformed"], "0") << "sensor" << k + 1;
  }
  // No frame is lost without being counted: the integrator's frames made, less the segmenter's
  // labelled and missed (gaps in header.seq), stays constant. The constant is what the segmenter
  // never saw because it was loaded after its integrator had started (seconds under load), plus
  // what is in flight, which varies: its queue of 5, and the frames its queue dropped that it counts
  // only when the next one arrives. Each nodelet publishes its diagnostics once a second on its own,
  // so the integrator's count at the instant of each segmenter diagnostics is interpolated between
  // the two integrator diagnostics around it. The smallest deficit (the least in flight) of the
  // first three and of the last three of at least 8 such samples over at least 15 s must agree
  // within 7 frames, what may be in flight (the queue of 5, the frame being labelled and one
  // arriving meanwhile): frames lost silently between them would remain in the second. (Comparing one pair of diagnostics against
  // a fixed tolerance, as before, failed in CI: a segmenter loaded 1.2 s after its integrator.)
  std::vector<std::vector<std::pair<double, double>>> deficits(kSensors);  // (wall s since start, made - counted)
  std::vector<ros::Time> seen(kSensors);
  const ros::WallTime balance_start = ros::WallTime::now();
  auto sample = [&] {
    for (int k = 0; k < kSensors; ++k)
    {
      std::lock_guard<std::mutex> lock(s[k].m);
      if (s[k].segmenter_stamp == seen[k])
        continue;
      const long labelled = count(s[k].segmenter, "frames labelled"),
                 missed = count(s[k].segmenter, "frames missed (gaps in header.seq)");
      const auto& h = s[k].made;
      for (size_t i = 1; i < h.size(); ++i)
        if (h[i - 1].first <= s[k].segmenter_stamp && s[k].segmenter_stamp <= h[i].first && labelled >= 0 &&
            missed >= 0)
        {
          const double span = (h[i].first - h[i - 1].first).toSec();
          const double f = span > 0 ? (s[k].segmenter_stamp - h[i - 1].first).toSec() / span : 1.0;
          const double made = h[i - 1].second + f * (h[i].second - h[i - 1].second);
          deficits[k].emplace_back((ros::WallTime::now() - balance_start).toSec(), made - labelled - missed);
          seen[k] = s[k].segmenter_stamp;
          break;
        }
    }
    return false;
  };
  waitFor([&] {
    sample();
    if ((ros::WallTime::now() - balance_start).toSec() < 15.0)
      return false;
    for (const auto& d : deficits)
      if (d.size() < 8)
        return false;
    return true;
  }, 45.0);
  for (int k = 0; k < kSensors; ++k)
  {
    const auto& d = deficits[k];
    ASSERT_GE(d.size(), 6u) << "sensor" << k + 1 << ": too few diagnostics in 45 s";
    double first = INFINITY, last = INFINITY;
    for (size_t i = 0; i < 3; ++i)
    {
      first = std::min(first, d[i].second);
      last = std::min(last, d[d.size() - 1 - i].second);
    }
    std::printf("multi_sensor: sensor%d: frames made less labelled and missed: %.1f (least of the first 3 samples), "
                "%.1f (least of the last 3, %.1f s later; %zu samples)\n",
                k + 1, first, last, d.back().first - d.front().first, d.size());
    EXPECT_LE(last - first, 7.0) << "sensor" << k + 1 << ": frames lost without being counted";
  }
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "multi_sensor_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
