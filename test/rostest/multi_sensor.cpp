// rostest of multi_sensor.launch: three sensors in one manager, no cross-talk between them.
#include <algorithm>
#include <cmath>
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
};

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
  waitFor([] { return false; }, 5.0);
  const double elapsed = (ros::WallTime::now() - t0).toSec();
  for (int k = 0; k < kSensors; ++k)
  {
    std::lock_guard<std::mutex> lock(s[k].m);
    const double hz = s[k].frames / elapsed;
    EXPECT_GT(hz, 8.5) << "sensor" << k + 1;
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
    // Frames a starved segmenter could not take from its queue are counted as missed.
    const long made = std::stol(s[k].integrator["frames"]), labelled = std::stol(s[k].segmenter["frames labelled"]),
               missed = std::stol(s[k].segmenter["frames missed (gaps in header.seq)"]);
    // The two nodelets publish their diagnostics once a second each, not at the same instant:
    // the integrator's count is brought to the segmenter's instant at the 10 Hz frame rate. What
    // remains is what is in flight: at most the segmenter's queue of 5 and the frame it works on.
    const double offset = (s[k].integrator_stamp - s[k].segmenter_stamp).toSec();
    const double expected = made - 10.0 * offset;
    std::printf("multi_sensor: sensor%d: %ld frames made, %ld labelled, %ld missed; diagnostics %.2f s apart, "
                "%.1f frames expected accounted for\n", k + 1, made, labelled, missed, offset, expected);
    EXPECT_NEAR(labelled + missed, expected, 7) << "sensor" << k + 1;
  }
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "multi_sensor_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
