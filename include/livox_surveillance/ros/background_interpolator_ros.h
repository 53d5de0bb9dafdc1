// ROS side of the background interpolator (job 3): object memory from the labelled frames, detections, outputs.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include "livox_surveillance/BackgroundInterpolatorConfig.h"
#include "livox_surveillance/InterpolatorStats.h"
#include "livox_surveillance/PixelBoxArray.h"
#include "livox_surveillance/background_interpolation.h"
#include "livox_surveillance/ros/callback_guard.h"
#include "livox_surveillance/ros/interpolator_updater.h"

namespace livox_surveillance
{

/// Subscribes `background_image` (32FC1, the segmenter's dense model) and `labeled` (the segmenter's
/// labelled frames: foreground feeds the object memory), optionally `detections/boxes`
/// (PixelBoxArray) and `detections/markers` (MarkerArray CUBEs in any frame tf2 can transform into
/// the sensor's: cubes whose transform is missing are skipped and counted). At
/// ~publish_rate, while someone listens, publishes `interpolated/background_image` (32FC1),
/// `interpolated/background_cloud`, `interpolated/polygons` (MarkerArray) and `interpolated/stats`
/// (one InterpolatorStats per update; a listener there also makes updates happen). Diagnostics.
class BackgroundInterpolatorRos
{
public:
  /// @throws std::invalid_argument when a static parameter is out of range.
  BackgroundInterpolatorRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);

private:
  void imageCb(const sensor_msgs::Image::ConstPtr& msg);
  void labeledCb(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void boxesCb(const PixelBoxArray::ConstPtr& msg);
  void markersCb(const visualization_msgs::MarkerArray::ConstPtr& msg);
  void update();
  void configCb(BackgroundInterpolatorConfig& config, uint32_t level);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void refuse(const std::string& what);

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  CallbackGuard guard_;
  std::mutex connect_mutex_;  // the lazy subscriptions image_sub_, labeled_sub_
  std::mutex mutex_;  // everything below but those
  InterpolatorUpdater core_;  // object memory, detections and the update (shared with process_bag)
  double publish_rate_ = 1.0;
  sensor_msgs::Image::ConstPtr image_;
  // Figures for diagnostics.
  uint64_t updates_ = 0, refused_ = 0, refused_detections_ = 0, untransformed_detections_ = 0;
  std::string last_error_;
  uint64_t caught_reported_ = 0;
  InterpolatorOutputs last_;
  ros::Subscriber image_sub_, labeled_sub_, boxes_sub_, markers_sub_;
  // Cube detections in another frame than the sensor's are brought into it with tf2.
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher image_pub_, cloud_pub_, polygons_pub_, stats_pub_;
  bool wanted() const;
  ros::WallTimer timer_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diag_timer_;
  boost::recursive_mutex config_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<BackgroundInterpolatorConfig>> reconfigure_;
};

}  // namespace livox_surveillance
