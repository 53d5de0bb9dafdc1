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
#include <visualization_msgs/MarkerArray.h>

#include "livox_surveillance/BackgroundInterpolatorConfig.h"
#include "livox_surveillance/InterpolatorStats.h"
#include "livox_surveillance/PixelBoxArray.h"
#include "livox_surveillance/background_interpolation.h"
#include "livox_surveillance/ros/callback_guard.h"

namespace livox_surveillance
{

/// @brief Lattice pixels (row * width + col) of the foreground points (uint8 label == 1) of a
/// labelled cloud. @return empty when usable, else what is wrong with the message.
std::string foregroundPixels(const sensor_msgs::PointCloud2& labeled, const SphericalProjection& proj,
                             std::vector<int32_t>* pixels);

/// @brief A 32FC1 image of the lattice's size as a cv::Mat (copied). @return empty or the problem.
std::string rangeImageFromMsg(const sensor_msgs::Image& msg, const SphericalProjection& proj, cv::Mat* out);

/// @brief Dense cloud (float32 x y z) of every pixel with a return, along the pixel's direction.
sensor_msgs::PointCloud2Ptr rangeImageCloud(const cv::Mat& range, const SphericalProjection& proj,
                                            const std_msgs::Header& header);

/// @brief The removed polygons as LINE_STRIP markers at the object's range (10 m when unknown).
visualization_msgs::MarkerArrayPtr polygonMarkers(const std::vector<ObjectPolygon>& polygons,
                                                  const SphericalProjection& proj, const std_msgs::Header& header);

/// Subscribes `background_image` (32FC1, the segmenter's dense model) and `labeled` (the segmenter's
/// labelled frames: foreground feeds the object memory), optionally `detections/boxes`
/// (PixelBoxArray) and `detections/markers` (MarkerArray CUBEs in the sensor frame). At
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
  std::mutex mutex_;  // everything below
  SphericalProjection projection_;
  InterpolationConfig config_;
  double object_memory_ = 300.0, detection_timeout_ = 2.0, publish_rate_ = 1.0;
  int min_hits_ = 3;
  ObjectMemory memory_;
  cv::Mat detections_;          // CV_8UC1, painted external detections
  double detections_time_ = -1e300;
  double last_time_ = 0.0;      // s, stamp of the latest labelled frame
  sensor_msgs::Image::ConstPtr image_;
  std::string frame_id_ = "livox";
  // Figures for diagnostics.
  uint64_t updates_ = 0, refused_ = 0, refused_detections_ = 0;
  std::string last_error_;
  uint64_t caught_reported_ = 0;
  InterpolationResult last_;
  double last_ms_ = 0.0;
  ros::Subscriber image_sub_, labeled_sub_, boxes_sub_, markers_sub_;
  ros::Publisher image_pub_, cloud_pub_, polygons_pub_, stats_pub_;
  bool wanted() const;
  ros::WallTimer timer_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diag_timer_;
  boost::recursive_mutex config_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<BackgroundInterpolatorConfig>> reconfigure_;
};

}  // namespace livox_surveillance
