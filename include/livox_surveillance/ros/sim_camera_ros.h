// ROS side of the simulator's registration inputs: camera, correspondences, survey reference, truth.
#pragma once

#include <memory>
#include <string>

#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "livox_surveillance/Correspondences.h"
#include "livox_surveillance/sim_camera.h"

namespace livox_surveillance
{

/// @brief The scene camera as a CameraInfo (plumb_bob, K, D, P, R identity).
sensor_msgs::CameraInfo toCameraInfo(const SceneCamera& camera, const std_msgs::Header& header);
/// @brief Correspondences as this package's message (header frame: the lidar's).
CorrespondencesPtr toCorrespondencesMsg(const std::vector<Correspondence2D3D>& corr, const std_msgs::Header& header,
                                        const std::string& camera_frame);
/// @brief x y z float32 cloud.
sensor_msgs::PointCloud2Ptr toXyzCloudMsg(const Cloud& cloud, const std_msgs::Header& header);
/// @brief A transform as a TransformStamped (parent <- child).
geometry_msgs::TransformStamped toTransformMsg(const Eigen::Isometry3d& parent_from_child, const ros::Time& stamp,
                                               const std::string& parent, const std::string& child);

/// Private parameters of the LivoxSimulator nodelet for the registration (all optional):
/// ~camera (true), ~camera_frame ("camera"), ~camera_rate (1 Hz), ~pixel_noise (1 px),
/// ~wrong_matches (0.2), ~target_time (2 s), ~reference (true), ~site_frame ("site"),
/// ~reference_noise (0.01 m), ~camera_pose_frame ("camera_surveyed").
/// Publishes, latched: `camera/camera_info`, `camera/image` (again every 1 / camera_rate s of
/// scene time), `camera/correspondences`, `reference_cloud` (site frame), the truth
/// `truth/camera_from_lidar` and `truth/site_from_lidar` (again at the knock), and the static tf
/// site_frame -> camera_pose_frame (the camera's surveyed pose, for the coarse chain).
class SimCameraRos
{
public:
  /// @throws std::invalid_argument naming a bad parameter.
  SimCameraRos(ros::NodeHandle nh, ros::NodeHandle pnh, const Simulator& sim, int64_t start_ns,
               const std::string& lidar_frame, const std::string& world_frame,
               tf2_ros::StaticTransformBroadcaster* tf);

  /// @brief Called by the publishing thread with the scene time (ns since scene start) reached:
  /// re-publishes the image when due and the truth (and the sensor's tf) once the knock happened.
  void tick(int64_t scene_ns);

private:
  void publishTruth(double t);

  const Simulator& sim_;
  int64_t start_ns_;
  std::string lidar_frame_, world_frame_, camera_frame_, site_frame_;
  tf2_ros::StaticTransformBroadcaster* tf_;
  bool camera_ = true, reference_ = true, knock_published_ = false;
  double camera_period_ = 1.0;
  int64_t next_image_ns_ = 0;
  sensor_msgs::ImagePtr image_;
  ros::Publisher info_pub_, image_pub_, corr_pub_, ref_pub_, truth_camera_pub_, truth_site_pub_;
};

}  // namespace livox_surveillance
