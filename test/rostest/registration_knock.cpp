// The mount alarm on the simulated sensor, through pipeline.launch: with a knock (~knock_time >= 0)
// a mount_event and a diagnostic ERROR within one monitoring period after it; without one
// (registration_still.test) no alarm while the monitor checks the mount several times.
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include "livox_surveillance/RegistrationResult.h"
#include "ros_test_utils.h"

using namespace livox_surveillance;
using livox_surveillance_test::waitFor;

TEST(MountMonitor, AlarmWithinOnePeriodOfAKnockAndNoneWithout)
{
  ros::NodeHandle nh("/livox_surveillance"), pnh("~");
  double knock_time = -1.0, period = 0.0, watch = 0.0;
  pnh.param("knock_time", knock_time, knock_time);
  ASSERT_TRUE(pnh.getParam("monitor_interval", period));
  pnh.param("watch", watch, 20.0);
  std::mutex m;
  std::vector<RegistrationResult> events;
  std::vector<ros::Time> truth_stamps;
  std::string error_summary;
  ros::Time error_at;
  int checks = 0;
  ros::Subscriber ev = nh.subscribe<RegistrationResult>("mount_event", 10, [&](const RegistrationResult::ConstPtr& e) {
    std::lock_guard<std::mutex> lock(m);
    events.push_back(*e);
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
          for (const auto& kv : s.values)
            if (kv.key == "mount checks")
              checks = std::max(checks, std::stoi(kv.value));
          if (s.level == diagnostic_msgs::DiagnosticStatus::ERROR && error_summary.empty())
          {
            error_summary = s.message;
            error_at = ros::Time::now();
          }
        }
      });
  ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> lock(m); return !truth_stamps.empty(); }, 60.0))
      << "no truth from the simulator";
  ros::Time start;
  {
    std::lock_guard<std::mutex> lock(m);
    start = truth_stamps.front();  // scene time 0
  }
  if (knock_time >= 0.0)
  {
    ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> lock(m); return !events.empty() && !error_summary.empty(); },
                        knock_time + watch))
        << "no mount alarm after the knock at " << knock_time << " s (mount checks: " << checks << ")";
    std::lock_guard<std::mutex> lock(m);
    const RegistrationResult& e = events.front();
    const double at = (e.header.stamp - start).toSec();
    // The event names the frame it registered: after the knock, at most one period (plus the
    // frame's own 0.1 s and the check's time) later.
    EXPECT_GE(at, knock_time) << "alarm before the knock: " << e.message;
    EXPECT_LE(at, knock_time + period + 0.5) << e.message;
    EXPECT_NE(e.message.find("mount moved"), std::string::npos) << e.message;
    EXPECT_EQ(e.stage, "monitor");
    EXPECT_NE(error_summary.find("mount moved"), std::string::npos) << error_summary;
    ASSERT_GE(truth_stamps.size(), 2u) << "the truth is re-published at the knock";
    EXPECT_NEAR((truth_stamps.back() - start).toSec(), knock_time, 1e-6);
    std::printf("[ measured ] knock at %.2f s, alarm on the frame of %.2f s (period %.1f s): %s\n", knock_time, at,
                period, e.message.c_str());
  }
  else
  {
    waitFor([&] { std::lock_guard<std::mutex> lock(m); return !events.empty(); }, watch);
    std::lock_guard<std::mutex> lock(m);
    EXPECT_TRUE(events.empty()) << "alarm on the unmoved sensor: " << events.front().message;
    EXPECT_TRUE(error_summary.empty()) << error_summary;
    EXPECT_GE(checks, 3) << "the mount must have been checked several times for the test to mean anything";
    std::printf("[ measured ] unmoved sensor: %d mount checks, no alarm\n", checks);
  }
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
