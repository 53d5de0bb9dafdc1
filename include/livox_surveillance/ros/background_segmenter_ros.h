// ROS side of the MoG background segmenter: topics, services, reconfigure and model persistence.
#pragma once

#include <limits>
#include <memory>
#include <mutex>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <dynamic_reconfigure/server.h>
#include <image_transport/image_transport.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>

#include "livox_surveillance/BackgroundSegmenterConfig.h"
#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/ros/callback_guard.h"
#include "livox_surveillance/ros/frame_segmenter.h"

namespace livox_surveillance
{

/// @brief Copies every tunable of a reconfigure config into a core config (by name, see
/// segmenterParamNames()), so the cfg file and the core cannot disagree silently.
void applyReconfigure(const BackgroundSegmenterConfig& from, SegmenterConfig* to);

/// Subscribes `frames`; publishes `labeled`, `foreground`, `background` (each only while someone
/// listens), `segmenter_stats` always, and lazily `background_image` (32FC1, through
/// image_transport) and, throttled, `background_cloud`; `/diagnostics` once a second. Services ~save_model and ~reset_model (std_srvs/Trigger). The model is
/// loaded from ~model_path at start, saved every ~autosave_interval s and on shutdown.
class BackgroundSegmenterRos
{
public:
  /// @throws std::invalid_argument when a static parameter is out of range.
  BackgroundSegmenterRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);
  ~BackgroundSegmenterRos();

private:
  void cloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void processFrame(const sensor_msgs::PointCloud2& msg);
  void configCb(BackgroundSegmenterConfig& config, uint32_t level);
  bool saveCb(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool resetCb(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  /// @brief Saves a snapshot of the model to model_path_ (the copy is taken under mutex_, the
  /// writing is not, so frames keep flowing during the write). Empty on success.
  std::string saveModel();
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  CallbackGuard guard_;    // every callback runs inside it
  uint64_t caught_reported_ = 0;  // guard_.count() at the last diagnostics
  uint64_t missed_reported_ = 0;  // counts_.missed at the last diagnostics
  std::mutex mutex_;       // guards segmenter_ and the outputs' state
  std::mutex save_mutex_;  // one save at a time (they share the temporary file name)
  std::unique_ptr<BackgroundSegmenter> segmenter_;
  std::string model_path_;
  double cloud_period_ = 1.0;
  ros::WallTime last_cloud_;
  ros::Subscriber sub_;
  ros::Publisher labeled_pub_, fg_pub_, bg_pub_, cloud_pub_, stats_pub_;
  image_transport::Publisher image_pub_;
  ros::ServiceServer save_srv_, reset_srv_;
  ros::WallTimer autosave_timer_;
  boost::recursive_mutex config_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<BackgroundSegmenterConfig>> reconfigure_;

  // Diagnostics: what the last frames and autosaves gave, under mutex_.
  diagnostic_updater::Updater updater_;
  double min_rate_ = 0.0, max_rate_ = 0.0;
  std::unique_ptr<diagnostic_updater::FrequencyStatus> rate_;
  ros::WallTimer diag_timer_;
  struct
  {
    uint64_t labelled = 0, skipped = 0, malformed = 0;
    // Frames the integrator numbered but that never arrived here (a full queue drops them
    // silently in roscpp): gaps in header.seq. A sequence that starts over (the integrator
    // restarted) is counted as a restart, not a gap.
    bool have_seq = false;
    uint32_t last_seq = 0;
    uint64_t missed = 0, seq_restarts = 0;
    uint64_t points = 0, foreground = 0;  // of the labelled frames, for the foreground share
    size_t last_points = 0, last_objects = 0;
    size_t last_tag_dropped = 0, last_noise_removed = 0;
    uint64_t tag_dropped = 0, noise_removed = 0, low_visibility_frames = 0;
    double last_visibility = std::numeric_limits<double>::quiet_NaN();
    double last_ms = 0.0;
    std::string last_problem;  // the last skip or malformed frame, "" when none yet
  } counts_;
  double autosave_interval_ = 0.0;
  struct
  {
    uint64_t saves = 0, failures = 0;
    std::string last_error;
    ros::WallTime last_save;
  } autosave_;
};

}  // namespace livox_surveillance
