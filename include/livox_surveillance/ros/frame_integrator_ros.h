// ROS side of the frame integrator: subscriptions, publications, parameters and diagnostics.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <dynamic_reconfigure/server.h>
#include <image_transport/image_transport.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/UInt64.h>

#include "livox_surveillance/CustomMsg.h"
#include "livox_surveillance/FrameIntegratorConfig.h"
#include "livox_surveillance/ros/callback_guard.h"
#include "livox_surveillance/ros/frame_assembler.h"
#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{

/// Subscribes `livox/lidar` (CustomMsg, or PointCloud2 with ~input_type:=pointcloud2), publishes
/// `frames` (PointCloud2, shared, never mutated) and, only while someone listens, `range_image`
/// (through image_transport).
class FrameIntegratorRos
{
public:
  /// @throws std::invalid_argument when a static parameter is out of range.
  FrameIntegratorRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);
  ~FrameIntegratorRos();

private:
  void customCb(const CustomMsg::ConstPtr& msg);
  void cloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void handle(FrameAssembler::Result&& result, const char* what);
  void configCb(FrameIntegratorConfig& config, uint32_t level);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  CallbackGuard guard_;  // every callback runs inside it
  std::mutex mutex_;  // guards assembler_ against the reconfigure callback
  std::unique_ptr<FrameAssembler> assembler_;
  SphericalProjection projection_;
  RangeImage range_;
  ros::Subscriber sub_;
  ros::Publisher frames_pub_, address_pub_;
  image_transport::Publisher range_pub_;  // any transport (compressed for a remote rviz): 16 MB/s raw
  boost::recursive_mutex config_mutex_;  // dynamic_reconfigure takes a boost mutex
  std::unique_ptr<dynamic_reconfigure::Server<FrameIntegratorConfig>> reconfigure_;
  diagnostic_updater::Updater updater_;
  double expected_rate_;
  double min_rate_, max_rate_;
  std::unique_ptr<diagnostic_updater::FrequencyStatus> rate_;
  ros::Timer diag_timer_;
  size_t last_frame_points_ = 0;
  std::string last_error_;
  uint64_t caught_reported_ = 0;
  uint64_t missing_reported_ = 0, duplicates_reported_ = 0;  // at the last diagnostics
};

}  // namespace livox_surveillance
