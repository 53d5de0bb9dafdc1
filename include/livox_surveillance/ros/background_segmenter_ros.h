// ROS side of the MoG background segmenter: topics, services, reconfigure and model persistence.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>

#include "livox_surveillance/BackgroundSegmenterConfig.h"
#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/ros/frame_segmenter.h"

namespace livox_surveillance
{

/// @brief Copies every tunable of a reconfigure config into a core config (by name, see
/// segmenterParamNames()), so the cfg file and the core cannot disagree silently.
void applyReconfigure(const BackgroundSegmenterConfig& from, SegmenterConfig* to);

/// Subscribes `frames`; publishes `labeled`, `foreground`, `background` (each only while someone
/// listens), `segmenter_stats` always, and lazily `background_image` (32FC1) and, throttled,
/// `background_cloud`. Services ~save_model and ~reset_model (std_srvs/Trigger). The model is
/// loaded from ~model_path at start, saved every ~autosave_interval s and on shutdown.
class BackgroundSegmenterRos
{
public:
  /// @throws std::invalid_argument when a static parameter is out of range.
  BackgroundSegmenterRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);
  ~BackgroundSegmenterRos();

private:
  void cloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void configCb(BackgroundSegmenterConfig& config, uint32_t level);
  bool saveCb(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool resetCb(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  /// @brief Saves a snapshot of the model to model_path_ (the copy is taken under mutex_, the
  /// writing is not, so frames keep flowing during the write). Empty on success.
  std::string saveModel();

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  std::mutex mutex_;       // guards segmenter_ and the outputs' state
  std::mutex save_mutex_;  // one save at a time (they share the temporary file name)
  std::unique_ptr<BackgroundSegmenter> segmenter_;
  std::string model_path_;
  double cloud_period_ = 1.0;
  ros::WallTime last_cloud_;
  ros::Subscriber sub_;
  ros::Publisher labeled_pub_, fg_pub_, bg_pub_, image_pub_, cloud_pub_, stats_pub_;
  ros::ServiceServer save_srv_, reset_srv_;
  ros::WallTimer autosave_timer_;
  boost::recursive_mutex config_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<BackgroundSegmenterConfig>> reconfigure_;
};

}  // namespace livox_surveillance
