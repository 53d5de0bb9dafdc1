// The mount alarm on the simulated sensor, through pipeline.launch. Every mount check is read from
// `mount_check` (the frames it registered, the motion it found, its time). With a knock
// (~knock_time >= 0): no check on frames of before the knock alarms; the first check whose frames
// all lie after the knock alarms (a check whose window straddles the knock may or may not), so the
// alarm comes within one monitoring period of the knock counted from that check, its window and its
// processing time allowed; a mount_event and a diagnostic ERROR follow. Without one
// (registration_still.test): several checks, none alarms. Both print the largest motion an unmoved
// check reported against the thresholds (the false-alarm margin) and the knock's reported motion.
#include <algorithm>
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "livox_surveillance/RegistrationResult.h"
#include "livox_surveillance/registration.h"
#include "ros_test_utils.h"

using namespace livox_surveillance;
using livox_surveillance_test::waitFor;

namespace
{
struct Check
{
  double from = 0, to = 0;  // scene time of the oldest and newest frame registered
  double rot_deg = 0, trans_m = 0, time_s = 0;
  bool ok = false, moved = false;
  std::string message;
};
}  // namespace

TEST(MountMonitor, AlarmWithinOnePeriodOfAKnockAndNoneWithout)
{
  ros::NodeHandle nh("/livox_surveillance"), pnh("~");
  double knock_time = -1.0, period = 0.0, window = 1.0, watch = 0.0, alarm_deg = 0.2, alarm_m = 0.02;
  int min_checks = 3;
  pnh.param("knock_time", knock_time, knock_time);
  ASSERT_TRUE(pnh.getParam("monitor_interval", period));
  pnh.param("monitor_window", window, window);
  pnh.param("watch", watch, 20.0);
  pnh.param("min_checks", min_checks, min_checks);
  std::mutex m;
  std::vector<RegistrationResult> events, checks_raw;
  std::vector<ros::Time> truth_stamps;
  std::string error_summary, last_summary;
  ros::Subscriber ev = nh.subscribe<RegistrationResult>("mount_event", 10, [&](const RegistrationResult::ConstPtr& e) {
    std::lock_guard<std::mutex> lock(m);
    events.push_back(*e);
  });
  ros::Subscriber ch = nh.subscribe<RegistrationResult>("mount_check", 100, [&](const RegistrationResult::ConstPtr& e) {
    std::lock_guard<std::mutex> lock(m);
    checks_raw.push_back(*e);
  });
  ros::Subscriber truth = nh.subscribe<geometry_msgs::TransformStamped>(
      "truth/site_from_lidar", 10, [&](const geometry_msgs::TransformStamped::ConstPtr& t) {
        std::lock_guard<std::mutex> lock(m);
        truth_stamps.push_back(t->header.stamp);
      });
  ros::Subscriber diag = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 50, [&](const diagnostic_msgs::DiagnosticArrayConstPtr& a) {
        std::lock_guard<std::mutex> lock(m);
        for (const auto& s : a->status)
        {
          if (s.name.find("registration: registration") == std::string::npos)
            continue;
          last_summary = std::to_string(static_cast<int>(s.level)) + " " + s.message + " at " +
                         std::to_string(ros::Time::now().toSec());
          if (s.level == diagnostic_msgs::DiagnosticStatus::ERROR && error_summary.empty())
            error_summary = s.message;
        }
      });
  ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> lock(m); return !truth_stamps.empty(); }, 60.0))
      << "no truth from the simulator";
  ros::Time start;
  {
    std::lock_guard<std::mutex> lock(m);
    start = truth_stamps.front();  // scene time 0
  }
  auto checksOf = [&] {
    std::vector<Check> out;
    for (const auto& r : checks_raw)
    {
      Check c;
      c.from = (r.window_start - start).toSec();
      c.to = (r.header.stamp - start).toSec();
      c.ok = r.ok;
      c.time_s = r.time;
      c.message = r.message;
      c.moved = r.message.find("mount moved") != std::string::npos;
      Eigen::Isometry3d t;
      tf2::fromMsg(r.pose, t);
      poseError(t, Eigen::Isometry3d::Identity(), &c.rot_deg, &c.trans_m);
      out.push_back(c);
    }
    return out;
  };
  // The largest motion of the checks on unmoved frames, against the thresholds.
  auto printMargin = [&](const std::vector<Check>& unmoved) {
    double rot = 0, trans = 0, slowest = 0;
    for (const auto& c : unmoved)
    {
      rot = std::max(rot, c.rot_deg);
      trans = std::max(trans, c.trans_m);
      slowest = std::max(slowest, c.time_s);
    }
    std::printf("[ measured ] %zu checks on the unmoved sensor (window %.1f s): largest rotation %.4f deg (alarm %.2f, "
                "margin x%.1f), largest translation %.4f m (alarm %.3f, margin x%.1f), slowest check %.2f s\n",
                unmoved.size(), window, rot, alarm_deg, alarm_deg / std::max(rot, 1e-9), trans, alarm_m,
                alarm_m / std::max(trans, 1e-9), slowest);
  };
  if (knock_time >= 0.0)
  {
    ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> lock(m); return !events.empty() && !error_summary.empty(); },
                        knock_time + watch))
        << "no mount alarm after the knock at " << knock_time << " s (" << checks_raw.size() << " mount checks, "
        << events.size() << " mount events, last registration diagnostic: '" << last_summary << "', now "
        << std::to_string(ros::Time::now().toSec()) << ")";
    std::lock_guard<std::mutex> lock(m);
    const std::vector<Check> checks = checksOf();
    std::vector<Check> before;
    const Check* alarm = nullptr;
    for (const auto& c : checks)
    {
      EXPECT_TRUE(c.ok) << "refused mount check: " << c.message;
      // One frame (0.1 s) of margin each side: a frame's stamp may be its start or its end.
      if (c.to < knock_time - 0.1)
      {
        EXPECT_FALSE(c.moved) << "alarm on frames of before the knock (" << c.from << "-" << c.to << " s): " << c.message;
        before.push_back(c);
      }
      else if (c.from >= knock_time + 0.1)
        EXPECT_TRUE(c.moved) << "the first check on frames after the knock (" << c.from << "-" << c.to
                             << " s) did not alarm: " << c.message;
      else
        std::printf("[ measured ] check on frames %.2f-%.2f s straddles the knock: %s\n", c.from, c.to, c.message.c_str());
      if (c.moved && !alarm)
        alarm = &c;
      if (alarm)
        break;  // no check after the alarm (the monitor waits for ~register)
    }
    EXPECT_GE(before.size(), 1u) << "the mount must have been checked before the knock for the test to mean anything";
    ASSERT_NE(alarm, nullptr) << "a mount_event but no alarming check on mount_check";
    const RegistrationResult& e = events.front();
    const double at = (e.header.stamp - start).toSec();
    // The alarm came at the latest from the first check on post-knock frames: its frames are at most
    // one period (plus the window and the time the previous check took, which delays the timer)
    // after the knock.
    EXPECT_NEAR(at, alarm->to, 1e-6) << "the event is the alarming check's: " << e.message;
    EXPECT_GE(at, knock_time) << "alarm before the knock: " << e.message;
    double slowest = 0;
    for (const auto& c : checks)
      slowest = std::max(slowest, c.time_s);
    EXPECT_LE(at - knock_time, period + window + slowest + 0.3) << e.message;
    EXPECT_NE(e.message.find("mount moved"), std::string::npos) << e.message;
    EXPECT_EQ(e.stage, "monitor");
    EXPECT_NE(error_summary.find("mount moved"), std::string::npos) << error_summary;
    ASSERT_GE(truth_stamps.size(), 2u) << "the truth is re-published at the knock";
    EXPECT_NEAR((truth_stamps.back() - start).toSec(), knock_time, 1e-6);
    printMargin(before);
    std::printf("[ measured ] knock at %.2f s, alarm on the frames of %.2f-%.2f s, %.2f s after it (period %.1f s, "
                "check %.2f s on %u points): %s\n", knock_time, (e.window_start - start).toSec(), at, at - knock_time,
                period, e.time, e.inputs, e.message.c_str());
  }
  else
  {
    waitFor([&] { std::lock_guard<std::mutex> lock(m); return !events.empty(); }, watch);
    std::lock_guard<std::mutex> lock(m);
    const std::vector<Check> checks = checksOf();
    for (const auto& c : checks)
      EXPECT_TRUE(c.ok) << "refused mount check: " << c.message;
    EXPECT_TRUE(events.empty()) << "alarm on the unmoved sensor: " << events.front().message;
    EXPECT_TRUE(error_summary.empty()) << error_summary;
    EXPECT_GE(static_cast<int>(checks.size()), min_checks)
        << "the mount must have been checked several times for the test to mean anything";
    printMargin(checks);
  }
}

// Runs after the mount test, so the pipeline has been up for tens of seconds: a tf2 listener that
// joins now (rviz started late) gets the latched /tf_static of the manager's nodelets and must find
// the static transforms of each of them, the simulator camera's surveyed pose (site ->
// camera_surveyed) and the registration's result (lidar -> camera): two nodelets of one process
// each latching on /tf_static must not hide each other's transforms from a late subscriber.
TEST(MountMonitor, ALateTfListenerSeesEveryNodeletsStaticTransforms)
{
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  const bool both = waitFor([&] { return buffer.canTransform("site", "camera_surveyed", ros::Time(0)) &&
                                         buffer.canTransform("livox_frame", "camera", ros::Time(0)); }, 10.0);
  EXPECT_TRUE(both) << "site -> camera_surveyed (simulator): " << buffer.canTransform("site", "camera_surveyed", ros::Time(0))
                    << ", livox_frame -> camera (registration): " << buffer.canTransform("livox_frame", "camera", ros::Time(0))
                    << "\nframes: " << buffer.allFramesAsString();
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "registration_knock_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const int r = RUN_ALL_TESTS();
  spinner.stop();
  return r;
}
