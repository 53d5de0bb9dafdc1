// ROS side of the registration (job 4): camera <- lidar by PnP, reference <- lidar by ICP, tf2, overlay.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "livox_surveillance/Correspondences.h"

#include "livox_surveillance/RegistrationConfig.h"
#include "livox_surveillance/RegistrationResult.h"
#include "livox_surveillance/registration.h"
#include "livox_surveillance/ros/callback_guard.h"

namespace livox_surveillance
{

/// @brief xyz of a PointCloud2 with float32 x, y, z (non-finite and zero points dropped).
/// @return false with @p error set when the message cannot be read as such.
bool cloudFromMsg(const sensor_msgs::PointCloud2& msg, Cloud* out, std::string* error);

/// @brief K and distortion of a CameraInfo (plumb_bob / rational_polynomial, or no model).
/// @return false with @p error set when it is not a camera (validateCamera()) or the model is unknown.
bool cameraFromMsg(const sensor_msgs::CameraInfo& msg, CameraIntrinsics* out, std::string* error);

/// @brief The correspondences of a Correspondences message.
/// @return false with @p error set for non-finite values or more than 100000 entries.
bool correspondencesFromMsg(const Correspondences& msg, std::vector<Correspondence2D3D>* out, std::string* error);

/// Static parameters: ~correspondences_file (solve_pnp's YAML), ~reference_file (PCD of the
/// reference, in ~reference_frame, default "site"), ~camera_frame ("camera"), ~lidar_frame (""
/// takes the first cloud's frame; a cloud in another frame is refused), ~initial_transform (16
/// numbers, reference <- lidar, default identity). Subscribes `background_cloud` (the segmenter's
/// dense background), `camera_info`, `image` and `foreground` (for the overlay). Publishes
/// `registration_result` (latched), `overlay` (lazy) and static tf2 reference -> lidar and
/// lidar -> camera (a frame has one parent; re-sent on each valid run). Service ~register (std_srvs/Trigger) re-runs both stages.
/// A refused run keeps the previous transform and says why (result message, diagnostics).
/// Live inputs: `correspondences` (Correspondences, e.g. the simulator's camera/correspondences),
/// `camera_info`, `reference_cloud` (PointCloud2, latched; a cloud whose frame_id is not
/// ~reference_frame is refused, the previous reference and transform kept). The fine stage starts
/// from the coarse chain reference <- camera <- lidar when the camera's pose in the reference is
/// given (~reference_from_camera, 16 numbers, or ~camera_pose_frame looked up in tf), else from
/// ~initial_transform; later runs start from the last valid result. ~reference_as_child (false)
/// publishes lidar -> reference instead, for a lidar whose frame already has a parent (the
/// simulator's world). `monitor_cloud` (the live frames), when it arrives, is what the mount
/// monitor registers against the stored background: the segmenter's model adapts only slowly.
/// Mount monitoring: every ~monitor_interval s (default 10, 0 off) the live frames of the last
/// ~monitor_window s (default 1, accumulated: one 0.1 s frame is too sparse for a steady pose; 0:
/// the newest frame alone) are registered to the background stored at the first cloud (and again at
/// each ~register): the first full window of live frames, the background without them; prepared
/// once when stored (prepareTarget()), with the fine stage's pyramid down to ~monitor_voxel (0.1 m).
/// Every check is published on
/// `mount_check` (RegistrationResult, stage "monitor", pose: stored <- live, window_start); beyond
/// ~alarm_rotation_deg (0.2) or ~alarm_translation_m (0.02) it publishes a `mount_event`
/// (RegistrationResult, stage "monitor", naming the motion), turns the diagnostics ERROR until the
/// next ~register, and calls the Trigger service ~reset_service when set (the segmenter's
/// reset_model, so it does not call the whole moved scene foreground).
class RegistrationRos
{
public:
  /// @throws std::invalid_argument / std::runtime_error on bad static parameters or files.
  RegistrationRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);
  /// Stops the registration's threads (waits for the runs in progress).
  ~RegistrationRos();

private:
  void cloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void foregroundCb(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void cameraInfoCb(const sensor_msgs::CameraInfo::ConstPtr& msg);
  void imageCb(const sensor_msgs::Image::ConstPtr& msg);
  void correspondencesCb(const Correspondences::ConstPtr& msg);
  void referenceCb(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void monitorCloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg);
  /// Start of the fine stage; false (with why) while the coarse chain it needs is not there yet.
  bool fineStart(Eigen::Isometry3d* init, std::string* why);
  bool chainConfigured() const { return have_reference_from_camera_ || !camera_pose_frame_.empty(); }
  void refuseReference(const std::string& error, const ros::Time& stamp);
  bool registerCb(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void configCb(RegistrationConfig& config, uint32_t level);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void monitorCb();

  /// Publish the result and, when valid, the transform. runCamera() runs under mutex_ (PnP on a few
  /// correspondences: milliseconds); runReference() takes mutex_ itself and runs the ICP without it.
  RegistrationResult runCamera(const ros::Time& stamp);
  /// Under mutex_: a result of stage "camera" or "reference" with its frames, method and the
  /// stage's current (kept) pose.
  RegistrationResult resultOf(const std::string& stage, const ros::Time& stamp) const;
  RegistrationResult runReference(const ros::Time& stamp);
  void publishTf(const std::string& parent, const Eigen::Isometry3d& parent_from_lidar, const ros::Time& stamp);

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  CallbackGuard guard_;
  std::mutex mutex_;  // guards everything below

  std::string reference_frame_, camera_frame_, lidar_frame_;
  CorrespondenceFile correspondences_;
  bool have_correspondences_ = false;
  bool have_camera_ = false;
  Cloud::Ptr reference_;
  sensor_msgs::PointCloud2::ConstPtr last_cloud_, last_foreground_, last_monitor_cloud_;
  bool have_reference_from_camera_ = false, reference_as_child_ = false;
  Eigen::Isometry3d reference_from_camera_ = Eigen::Isometry3d::Identity();
  std::string camera_pose_frame_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  Eigen::Isometry3d initial_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d camera_from_lidar_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d reference_from_lidar_ = Eigen::Isometry3d::Identity();
  bool camera_valid_ = false, reference_valid_ = false, reference_tried_ = false;
  std::string last_error_;
  PnpOptions pnp_options_;
  CloudRegistrationOptions cloud_options_;

  // Mount monitoring.
  double monitor_interval_ = 10.0, alarm_rotation_deg_ = 0.2, alarm_translation_m_ = 0.02;
  std::string reset_service_;
  double monitor_window_ = 1.0;
  double monitor_voxel_ = 0.1;  // finest voxel of a mount check's pyramid (m)
  CloudRegistrationOptions mountOptions() const;  // under mutex_
  std::shared_ptr<const PreparedTarget> mount_background_;
  struct Frame
  {
    ros::Time stamp;
    Cloud::Ptr cloud;
  };
  std::deque<Frame> monitor_frames_;  // the live frames of the last monitor_window_ s
  /// Under mutex_: @p cloud (lidar frame) becomes the mount's reference once the registration's
  /// thread has prepared it (the previous one is dropped now); false when it has too few points.
  bool storeMountBackground(const sensor_msgs::PointCloud2& cloud);
  bool storeMountReference(Cloud::Ptr cloud, bool from_frames);
  uint64_t mount_generation_ = 0;  // bumped whenever the mount's reference is replaced
  bool mount_preparing_ = false;   // a reference is being prepared on the monitor thread
  bool mount_alarm_ = false;
  std::string mount_message_;
  uint64_t monitor_runs_ = 0;
  bool mount_from_frames_ = false;  // the reference is a window of live frames (not the background)
  std::atomic<bool> checking_{false};  // a mount check runs (on the monitor thread)
  double last_check_time_ = 0.0, max_check_rotation_ = 0.0, max_check_translation_ = 0.0;
  ros::Publisher event_pub_, check_pub_;
  ros::Timer monitor_timer_;

  ros::Subscriber cloud_sub_, fg_sub_, info_sub_, image_sub_, corr_sub_, ref_sub_, monitor_sub_;
  ros::Publisher result_pub_, overlay_pub_;
  ros::ServiceServer register_srv_;
  tf2_ros::StaticTransformBroadcaster tf_;
  diagnostic_updater::Updater updater_;
  ros::Timer diag_timer_;
  boost::recursive_mutex config_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<RegistrationConfig>> reconfigure_;

  // The registration's own two threads: one for the reference stage's ICP, one for the mount
  // monitor (the preparation of its reference, the checks, and the segmenter reset a check may
  // call). Seconds each on a loaded machine, so never on the nodelet manager's worker threads, which
  // every nodelet of the manager shares; two, so a long reference run does not delay the checks. Measured before: a check stalled a manager thread for 2-8 s, and
  // the synchronous call of the segmenter's reset_model from a manager thread deadlocked in 1 run of
  // 2 of registration_knock.test under load (the service's callback was queued on the blocked
  // thread; the registration's diagnostics stopped for good).
  void workerLoop(bool monitor);
  struct MountJob
  {
    Cloud::Ptr cloud;
    bool from_frames = false;
    uint64_t generation = 0;
    CloudRegistrationOptions options;
  };
  std::mutex jobs_mutex_;  // guards the jobs below; taken after mutex_, never before it
  std::condition_variable jobs_cv_;
  bool stop_ = false, want_check_ = false, want_reference_ = false;
  ros::Time reference_stamp_;
  std::unique_ptr<MountJob> mount_job_;
  std::mutex reference_run_mutex_;  // one reference run at a time (its thread and ~register)
  std::thread reference_worker_, monitor_worker_;
};

}  // namespace livox_surveillance
