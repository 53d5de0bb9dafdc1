// ROS side of the Livox simulator: parameters, the paced publishing thread, topics, /clock and TF.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "livox_surveillance/ros/callback_guard.h"
#include "livox_surveillance/ros/sim_camera_ros.h"
#include "livox_surveillance/ros/simulator_messages.h"

namespace livox_surveillance
{

/// Publishes what livox_ros_driver publishes (`livox/lidar`, CustomMsg by default or PointCloud2
/// with ~format:=pointcloud2) in packets at ~publish_freq, in real time or ~speed times faster,
/// plus the ground truth: `livox/ground_truth` (aligned with each CustomMsg), the latched
/// `livox/background_range_image`, `livox/ground_truth_objects`, the static TF, and `/clock`
/// when ~publish_clock is true; and for the registration (SimCameraRos) a camera, target
/// correspondences, a survey reference and their truth. ~knock_time / ~knock_yaw_deg turn the sensor.
/// ~replay_period > 0 (s) casts only the first replay_period of scene time and then publishes
/// those packets again in a loop, their stamps moved on by whole periods: a load source for soak
/// runs faster than ray casting can keep up with (the scene repeats; time never goes back).
class SimulatorRos
{
public:
  /// @throws std::invalid_argument or SceneError naming the bad parameter or scene line.
  SimulatorRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);
  ~SimulatorRos();

  /// @brief Reads and validates the parameters (documented in launch/simulator.launch).
  static SimulationSpec loadSpec(const ros::NodeHandle& pnh);

private:
  void run();
  /// @brief Simulates and publishes packet @p k of @p schedule (points in @p buffer).
  void publishPacket(const PacketSchedule& schedule, uint64_t k, std::vector<SimPoint>* buffer);

  /// @brief Publishes the cached packet k % N of the replay loop, stamps moved on by (k / N) loops.
  void replayPacket(const PacketSchedule& schedule, uint64_t k);

  /// The first loop's messages, kept for the replay (truth always built while caching).
  struct CachedPacket
  {
    CustomMsgConstPtr custom;
    sensor_msgs::PointCloud2ConstPtr cloud, truth;
  };

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  CallbackGuard guard_;  // the publishing thread and every packet run inside it
  SimulationSpec spec_;
  std::unique_ptr<Simulator> sim_;
  std::unique_ptr<SimCameraRos> camera_;  // after sim_: it refers to it
  double speed_ = 1.0;
  double duration_ = 0.0;
  bool publish_clock_ = false;
  double replay_period_ = 0.0;
  uint64_t replay_packets_ = 0;  // 0: no replay
  std::vector<CachedPacket> cache_;
  ros::Publisher lidar_pub_, truth_pub_, image_pub_, objects_pub_, clock_pub_;
  tf2_ros::StaticTransformBroadcaster tf_broadcaster_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace livox_surveillance
