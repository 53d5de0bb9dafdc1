// ROS adapter of the registration: parameters, topics, tf2, the ~register service, diagnostics.
#include "livox_surveillance/ros/registration_ros.h"

#include <cmath>
#include <atomic>
#include <cstdio>
#include <stdexcept>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cv_bridge/cv_bridge.h>
#include <geometry_msgs/TransformStamped.h>
#include <tf2_eigen/tf2_eigen.h>

#include "livox_surveillance/point_buffer.h"
#include "livox_surveillance/ros/conversions.h"

namespace livox_surveillance
{

bool cloudFromMsg(const sensor_msgs::PointCloud2& msg, Cloud* out, std::string* error)
{
  const std::string bad = validateCloud(shapeOf(msg));
  if (!bad.empty())
  {
    *error = bad;
    return false;
  }
  const PointLayout layout = layoutOf(msg);
  const XyzOffsets o = xyzOffsets(layout);
  std::vector<uint8_t> scratch;
  const uint8_t* data = packedPoints(msg, &scratch);
  const size_t n = static_cast<size_t>(msg.width) * msg.height;
  out->clear();
  out->reserve(n);
  for (size_t i = 0; i < n; ++i)
  {
    const uint8_t* p = data + i * msg.point_step;
    const float x = readAt<float>(p, o.x), y = readAt<float>(p, o.y), z = readAt<float>(p, o.z);
    if (isReturn(x, y, z))
      out->push_back(pcl::PointXYZ(x, y, z));
  }
  return true;
}

bool cameraFromMsg(const sensor_msgs::CameraInfo& msg, CameraIntrinsics* out, std::string* error)
{
  if (!msg.distortion_model.empty() && msg.distortion_model != "plumb_bob" &&
      msg.distortion_model != "rational_polynomial")
  {
    *error = "distortion model '" + msg.distortion_model + "' is not OpenCV's (plumb_bob, rational_polynomial)";
    return false;
  }
  CameraIntrinsics c;
  for (int i = 0; i < 9; ++i)
    c.K(i / 3, i % 3) = msg.K[i];
  c.distortion = msg.D;
  *error = validateCamera(c);
  if (!error->empty())
    return false;
  *out = c;
  return true;
}

bool correspondencesFromMsg(const Correspondences& msg, std::vector<Correspondence2D3D>* out, std::string* error)
{
  if (msg.correspondences.size() > 100000)
  {
    *error = std::to_string(msg.correspondences.size()) + " correspondences, at most 100000 are accepted";
    return false;
  }
  std::vector<Correspondence2D3D> c;
  c.reserve(msg.correspondences.size());
  for (size_t i = 0; i < msg.correspondences.size(); ++i)
  {
    const auto& m = msg.correspondences[i];
    Correspondence2D3D k;
    k.pixel = Eigen::Vector2d(m.u, m.v);
    k.point = Eigen::Vector3d(m.point.x, m.point.y, m.point.z);
    if (!k.pixel.allFinite() || !k.point.allFinite())
    {
      *error = "correspondence " + std::to_string(i) + " holds a non-finite value";
      return false;
    }
    c.push_back(k);
  }
  *out = std::move(c);
  return true;
}

namespace
{
void fillPose(const Eigen::Isometry3d& t, RegistrationResult* r)
{
  r->pose = tf2::toMsg(t);
}

/// A rigid transform from 16 numbers (row-major) of parameter @p name, when it is set.
bool rigidParam(const ros::NodeHandle& pnh, const std::string& name, Eigen::Isometry3d* out)
{
  std::vector<double> v;
  if (!pnh.getParam(name, v))
  {
    if (pnh.hasParam(name))
      throw std::invalid_argument("parameter " + pnh.resolveName(name) + ": a list of 16 numbers expected");
    return false;
  }
  if (v.size() != 16)
    throw std::invalid_argument("parameter " + pnh.resolveName(name) + ": 16 numbers, got " + std::to_string(v.size()));
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i)
    m(i / 4, i % 4) = v[i];
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if (!m.allFinite() || (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0 ||
      (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    throw std::invalid_argument("parameter " + pnh.resolveName(name) + ": not a rigid transform");
  out->setIdentity();
  out->linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  out->translation() = m.topRightCorner<3, 1>();
  return true;
}
}  // namespace

RegistrationRos::RegistrationRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(nh), pnh_(pnh), name_(name), guard_(name), updater_(nh, pnh, name)
{
  pnh_.param<std::string>("reference_frame", reference_frame_, "site");
  pnh_.param<std::string>("camera_frame", camera_frame_, "camera");
  pnh_.param<std::string>("lidar_frame", lidar_frame_, "");
  if (reference_frame_.empty() || camera_frame_.empty())
    throw std::invalid_argument("parameters " + pnh_.resolveName("reference_frame") + " and " +
                                pnh_.resolveName("camera_frame") + " must not be empty");
  std::string corr_file, ref_file;
  pnh_.param<std::string>("correspondences_file", corr_file, "");
  pnh_.param<std::string>("reference_file", ref_file, "");
  if (!corr_file.empty())
  {
    correspondences_ = loadCorrespondences(corr_file);  // throws naming the file, key and entry
    have_correspondences_ = have_camera_ = true;
  }
  if (!ref_file.empty())
  {
    reference_ = loadPcdCloud(ref_file);
    if (reference_->size() < cloud_options_.min_points)
      throw std::invalid_argument(pnh_.resolveName("reference_file") + ": " + ref_file + " holds " +
                                  std::to_string(reference_->size()) + " finite points, a reference needs " +
                                  std::to_string(cloud_options_.min_points));
  }
  rigidParam(pnh_, "initial_transform", &initial_);
  have_reference_from_camera_ = rigidParam(pnh_, "reference_from_camera", &reference_from_camera_);
  pnh_.param<std::string>("camera_pose_frame", camera_pose_frame_, "");
  if (have_reference_from_camera_ && !camera_pose_frame_.empty())
    throw std::invalid_argument("parameters " + pnh_.resolveName("reference_from_camera") + " and " +
                                pnh_.resolveName("camera_pose_frame") + ": give the camera's pose one way, not both");
  if (!camera_pose_frame_.empty())
  {
    tf_buffer_.reset(new tf2_ros::Buffer);
    tf_listener_.reset(new tf2_ros::TransformListener(*tf_buffer_, nh_));
  }
  pnh_.param("reference_as_child", reference_as_child_, reference_as_child_);
  reference_from_lidar_ = initial_;
  pnh_.param("monitor_interval", monitor_interval_, monitor_interval_);
  pnh_.param("alarm_rotation_deg", alarm_rotation_deg_, alarm_rotation_deg_);
  pnh_.param("alarm_translation_m", alarm_translation_m_, alarm_translation_m_);
  pnh_.param("monitor_window", monitor_window_, monitor_window_);
  pnh_.param("monitor_voxel", monitor_voxel_, monitor_voxel_);
  pnh_.param<std::string>("reset_service", reset_service_, "");
  if (!reset_service_.empty())
    reset_service_ = nh_.resolveName(reset_service_);  // relative names: the nodelet's namespace
  if (!(monitor_interval_ >= 0) || monitor_interval_ > 86400 || !(alarm_rotation_deg_ > 0) ||
      !(alarm_translation_m_ > 0))
    throw std::invalid_argument("parameters " + pnh_.resolveName("monitor_interval") +
                                " (in [0, 86400] s), alarm_rotation_deg and alarm_translation_m (positive) are out of range");
  if (!(monitor_window_ >= 0) || monitor_window_ > 10)
    throw std::invalid_argument("parameter " + pnh_.resolveName("monitor_window") + ": in [0, 10] s, got " +
                                std::to_string(monitor_window_));
  if (!(monitor_voxel_ >= 0.01) || monitor_voxel_ > 1.0)
    throw std::invalid_argument("parameter " + pnh_.resolveName("monitor_voxel") + ": in [0.01, 1] m, got " +
                                std::to_string(monitor_voxel_));

  result_pub_ = nh_.advertise<RegistrationResult>("registration_result", 4, true);
  overlay_pub_ = nh_.advertise<sensor_msgs::Image>("overlay", 1);
  event_pub_ = nh_.advertise<RegistrationResult>("mount_event", 4, true);
  check_pub_ = nh_.advertise<RegistrationResult>("mount_check", 10);
  if (monitor_interval_ > 0)
    monitor_timer_ = nh_.createTimer(ros::Duration(monitor_interval_), [this](const ros::TimerEvent&) {
      if (checking_)
        return;  // the previous check still runs (a loaded machine): this one is skipped
      {
        std::lock_guard<std::mutex> lock(jobs_mutex_);
        want_check_ = true;
      }
      jobs_cv_.notify_all();
    });
  register_srv_ = pnh_.advertiseService("register", &RegistrationRos::registerCb, this);

  reconfigure_.reset(new dynamic_reconfigure::Server<RegistrationConfig>(config_mutex_, pnh_));
  reconfigure_->setCallback([this](RegistrationConfig& c, uint32_t level) {
    guard_.run("reconfiguration", [&] { configCb(c, level); });
  });

  updater_.setHardwareID("livox");
  updater_.add("registration", this, &RegistrationRos::diagnose);
  diag_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
    guard_.run("diagnostics", [this] { updater_.update(); });
  });

  cloud_sub_ = nh_.subscribe("background_cloud", 2, &RegistrationRos::cloudCb, this);
  fg_sub_ = nh_.subscribe("foreground", 2, &RegistrationRos::foregroundCb, this);
  info_sub_ = nh_.subscribe("camera_info", 2, &RegistrationRos::cameraInfoCb, this);
  image_sub_ = nh_.subscribe("image", 2, &RegistrationRos::imageCb, this);
  corr_sub_ = nh_.subscribe("correspondences", 2, &RegistrationRos::correspondencesCb, this);
  ref_sub_ = nh_.subscribe("reference_cloud", 1, &RegistrationRos::referenceCb, this);
  monitor_sub_ = nh_.subscribe("monitor_cloud", 20, &RegistrationRos::monitorCloudCb, this);

  if (have_correspondences_)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    runCamera(ros::Time::now());
  }
  ROS_INFO_NAMED(name_, "%s: %zu correspondences, reference %s (%zu points) in '%s'", name_.c_str(),
                 correspondences_.correspondences.size(), ref_file.empty() ? "none" : ref_file.c_str(),
                 reference_ ? reference_->size() : 0, reference_frame_.c_str());
  // Last: nothing after them may throw.
  reference_worker_ = std::thread([this] { workerLoop(false); });
  monitor_worker_ = std::thread([this] { workerLoop(true); });
}

RegistrationRos::~RegistrationRos()
{
  {
    std::lock_guard<std::mutex> lock(jobs_mutex_);
    stop_ = true;
  }
  jobs_cv_.notify_all();
  for (std::thread* t : {&reference_worker_, &monitor_worker_})
    if (t->joinable())
      t->join();
}

void RegistrationRos::workerLoop(bool monitor)
{
  // Below the frame path: the integrator and segmenter keep their 10 Hz while a registration runs
  // on the same cores (Linux: a thread's nice value is its own; a failure only loses the hint).
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10) != 0)
    ROS_DEBUG_NAMED(name_, "%s: could not lower the registration thread's priority", name_.c_str());
  for (;;)
  {
    bool check = false, reference = false;
    ros::Time stamp;
    std::unique_ptr<MountJob> mount;
    {
      std::unique_lock<std::mutex> lock(jobs_mutex_);
      jobs_cv_.wait(lock, [&] { return stop_ || (monitor ? want_check_ || mount_job_ : want_reference_); });
      if (stop_)
        return;
      if (monitor)
      {
        std::swap(check, want_check_);
        mount.swap(mount_job_);
      }
      else
      {
        std::swap(reference, want_reference_);
        stamp = reference_stamp_;
      }
    }
    if (mount)
      guard_.run("mount reference", [&] {
        // The reference side (normals, trees, pyramid) once, not at every check.
        std::shared_ptr<const PreparedTarget> prepared = prepareTarget(*mount->cloud, mount->options);
        std::lock_guard<std::mutex> lock(mutex_);
        if (mount->generation != mount_generation_)
          return;  // replaced meanwhile (~register, a newer window)
        mount_background_ = prepared;
        mount_from_frames_ = mount->from_frames;
        mount_preparing_ = false;
      });
    if (reference)
      guard_.run("reference registration", [&] { runReference(stamp); });
    if (check)
      guard_.run("mount monitor", [this] { monitorCb(); });
  }
}

void RegistrationRos::configCb(RegistrationConfig& c, uint32_t)
{
  std::lock_guard<std::mutex> lock(mutex_);
  pnp_options_.ransac_threshold_px = c.ransac_threshold_px;
  pnp_options_.huber_px = c.huber_px;
  cloud_options_.method = methodFromName(c.method);
  cloud_options_.max_correspondence_m = c.max_correspondence;
  cloud_options_.max_iterations = c.max_iterations;
  cloud_options_.mad_k = c.mad_k;
  cloud_options_.huber_m = c.huber;
  cloud_options_.min_fitness = c.min_fitness;
}

void RegistrationRos::publishTf(const std::string& parent, const Eigen::Isometry3d& parent_from_lidar,
                                const ros::Time& stamp)
{
  if (lidar_frame_.empty())
    return;  // no cloud seen yet: the lidar's frame name is not known
  // A tf2 frame has one parent: the reference is the lidar's parent, and the camera hangs below the
  // lidar (lidar -> camera, the inverse), so both camera <-> lidar and reference <-> camera resolve.
  // With ~reference_as_child the reference hangs below the lidar too (the lidar keeps its own parent).
  const bool below = parent == camera_frame_ || reference_as_child_;
  geometry_msgs::TransformStamped t =
      tf2::eigenToTransform(below ? parent_from_lidar.inverse() : parent_from_lidar);
  t.header.stamp = stamp;
  t.header.frame_id = below ? lidar_frame_ : parent;
  t.child_frame_id = below ? parent : lidar_frame_;
  tf_.sendTransform(t);
}

RegistrationResult RegistrationRos::resultOf(const std::string& stage, const ros::Time& stamp) const
{
  RegistrationResult r;
  r.header.stamp = stamp;
  r.header.frame_id = stage == "camera" ? camera_frame_ : reference_frame_;
  r.child_frame_id = lidar_frame_;
  r.stage = stage;
  r.method = stage == "camera" ? "epnp_ceres" : methodName(cloud_options_.method);
  fillPose(stage == "camera" ? camera_from_lidar_ : reference_from_lidar_, &r);  // the kept pose until a run replaces it
  return r;
}

RegistrationResult RegistrationRos::runCamera(const ros::Time& stamp)
{
  RegistrationResult r = resultOf("camera", stamp);
  r.inputs = correspondences_.correspondences.size();
  const auto t0 = ros::WallTime::now();
  const PnpResult p = solvePnp(correspondences_.correspondences, correspondences_.camera, pnp_options_);
  r.time = (ros::WallTime::now() - t0).toSec();
  r.ok = p.ok;
  r.message = p.message;
  if (p.ok)
  {
    camera_from_lidar_ = p.camera_from_lidar;
    camera_valid_ = true;
    if (last_error_.rfind("camera: ", 0) == 0)
      last_error_.clear();  // recovered: the diagnostics report the current state
    r.rmse = p.rmse_px;
    r.inliers = p.inliers;
    for (int i = 0; i < 36; ++i)
      r.covariance[i] = p.covariance(i / 6, i % 6);
    publishTf(camera_frame_, camera_from_lidar_, stamp);
  }
  else
  {
    last_error_ = "camera: " + p.message;
    ROS_WARN_STREAM_NAMED(name_, name_ << ": camera registration refused, previous transform kept: " << p.message);
  }
  fillPose(camera_from_lidar_, &r);
  result_pub_.publish(r);
  return r;
}

RegistrationResult RegistrationRos::runReference(const ros::Time& stamp)
{
  std::lock_guard<std::mutex> run(reference_run_mutex_);
  RegistrationResult r;
  sensor_msgs::PointCloud2::ConstPtr cloud;
  Cloud::Ptr reference;
  CloudRegistrationOptions options;
  Eigen::Isometry3d init;
  std::string error;
  {
    // The inputs under the lock, the ICP without it (the diagnostics and live inputs are served
    // meanwhile), the result under it again.
    std::lock_guard<std::mutex> lock(mutex_);
    r = resultOf("reference", stamp);
    reference_tried_ = true;
    cloud = last_cloud_;
    reference = reference_;
    options = cloud_options_;
    init = reference_from_lidar_;
    if (!reference)
      error = "no reference: neither ~reference_file nor reference_cloud";
    else if (!cloud)
      error = "no background_cloud received yet";
    else if (!reference_valid_)
      fineStart(&init, &error);
  }
  Cloud source;
  CloudRegistrationResult c;
  if (error.empty() && !cloudFromMsg(*cloud, &source, &error))
    error = "background_cloud: " + error;
  if (error.empty())
  {
    r.inputs = source.size();
    c = registerClouds(source, *reference, init, options);
    error = c.ok ? "" : c.message;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  r.ok = error.empty();
  r.message = r.ok ? c.message : error;
  r.time = c.time_s;
  if (r.ok)
  {
    reference_from_lidar_ = c.target_from_source;
    reference_valid_ = true;
    if (last_error_.rfind("reference: ", 0) == 0 || last_error_.rfind("background_cloud in frame", 0) == 0)
      last_error_.clear();
    r.rmse = c.inlier_rmse;
    r.fitness = c.fitness;
    r.iterations = c.iterations;
    for (int i = 0; i < 36; ++i)
      r.covariance[i] = c.covariance(i / 6, i % 6);
    publishTf(reference_frame_, reference_from_lidar_, stamp);
  }
  else
  {
    last_error_ = "reference: " + error;
    ROS_WARN_STREAM_NAMED(name_, name_ << ": reference registration refused, previous transform kept: " << error);
  }
  fillPose(reference_from_lidar_, &r);
  result_pub_.publish(r);
  return r;
}

void RegistrationRos::cloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg)
{
  guard_.run("background_cloud", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    if (lidar_frame_.empty())
    {
      lidar_frame_ = msg->header.frame_id;
      if (camera_valid_)
        publishTf(camera_frame_, camera_from_lidar_, msg->header.stamp);
    }
    else if (msg->header.frame_id != lidar_frame_)
    {
      last_error_ = "background_cloud in frame '" + msg->header.frame_id + "', expected '" + lidar_frame_ + "'";
      ROS_WARN_STREAM_THROTTLE_NAMED(5.0, name_, name_ << ": " << last_error_ << "; ignored");
      RegistrationResult r = resultOf("reference", msg->header.stamp);
      r.message = last_error_;
      result_pub_.publish(r);
      return;
    }
    last_cloud_ = msg;
    if (!mount_background_ && !mount_preparing_ && (!last_monitor_cloud_ || monitor_window_ <= 0))
      storeMountBackground(*msg);  // no live frames (yet), or one-frame checks: the background is the reference
    // Registered once on the first usable cloud (once the coarse chain, when configured, is
    // there); again on ~register and on a new reference. On the reference thread.
    Eigen::Isometry3d init;
    std::string wait;
    if (reference_ && !reference_tried_ && (reference_valid_ || fineStart(&init, &wait)))
    {
      reference_tried_ = true;
      {
        std::lock_guard<std::mutex> jobs(jobs_mutex_);
        want_reference_ = true;
        reference_stamp_ = msg->header.stamp;
      }
      jobs_cv_.notify_all();
    }
  });
}

void RegistrationRos::foregroundCb(const sensor_msgs::PointCloud2::ConstPtr& msg)
{
  guard_.run("foreground", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    last_foreground_ = msg;
  });
}

void RegistrationRos::cameraInfoCb(const sensor_msgs::CameraInfo::ConstPtr& msg)
{
  guard_.run("camera_info", [&] {
    CameraIntrinsics cam;
    std::string error;
    std::lock_guard<std::mutex> lock(mutex_);
    if (!cameraFromMsg(*msg, &cam, &error))
    {
      last_error_ = "camera_info: " + error;
      ROS_WARN_STREAM_THROTTLE_NAMED(5.0, name_, name_ << ": " << last_error_ << "; ignored");
      return;
    }
    const bool changed = !have_camera_ || !cam.K.isApprox(correspondences_.camera.K) ||
                         cam.distortion != correspondences_.camera.distortion;
    correspondences_.camera = cam;
    have_camera_ = true;
    if (changed && have_correspondences_)
      runCamera(msg->header.stamp);
  });
}

void RegistrationRos::imageCb(const sensor_msgs::Image::ConstPtr& msg)
{
  guard_.run("image", [&] {
    if (overlay_pub_.getNumSubscribers() == 0)
      return;  // lazy: drawing costs only while someone looks
    std::lock_guard<std::mutex> lock(mutex_);
    if (!camera_valid_ || !have_camera_)
      return;
    cv_bridge::CvImagePtr img = cv_bridge::toCvCopy(msg, "bgr8");  // throws on an unknown encoding (guarded)
    Cloud cloud;
    std::string error;
    std::vector<bool> highlight;
    if (last_cloud_ && cloudFromMsg(*last_cloud_, &cloud, &error))
      highlight.assign(cloud.size(), false);
    Cloud fg;
    if (last_foreground_ && cloudFromMsg(*last_foreground_, &fg, &error))
    {
      cloud += fg;
      highlight.resize(cloud.size(), true);
    }
    drawLidarOverlay(&img->image, cloud, correspondences_.camera, camera_from_lidar_, 60.0, highlight);
    overlay_pub_.publish(img->toImageMsg());
  });
}

bool RegistrationRos::fineStart(Eigen::Isometry3d* init, std::string* why)
{
  if (!chainConfigured())
  {
    *init = initial_;
    return true;
  }
  if (!camera_valid_)
  {
    *why = "waiting for the camera stage: the fine stage starts from reference <- camera <- lidar";
    return false;
  }
  Eigen::Isometry3d reference_from_camera = reference_from_camera_;
  if (!camera_pose_frame_.empty())
  {
    try
    {
      reference_from_camera =
          tf2::transformToEigen(tf_buffer_->lookupTransform(reference_frame_, camera_pose_frame_, ros::Time(0)));
    }
    catch (const tf2::TransformException& e)
    {
      *why = "waiting for the camera's pose " + reference_frame_ + " <- " + camera_pose_frame_ + " in tf: " + e.what();
      return false;
    }
  }
  *init = reference_from_camera * camera_from_lidar_;
  return true;
}

void RegistrationRos::refuseReference(const std::string& error, const ros::Time& stamp)
{
  last_error_ = error;
  ROS_WARN_STREAM_THROTTLE_NAMED(5.0, name_, name_ << ": " << error);
  RegistrationResult r = resultOf("reference", stamp);
  r.message = error;
  result_pub_.publish(r);
}

void RegistrationRos::correspondencesCb(const Correspondences::ConstPtr& msg)
{
  guard_.run("correspondences", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Correspondence2D3D> c;
    std::string error;
    if (!correspondencesFromMsg(*msg, &c, &error))
      error = "correspondences: " + error;
    else if (!lidar_frame_.empty() && msg->header.frame_id != lidar_frame_)
      error = "correspondences: points in frame '" + msg->header.frame_id + "', expected the lidar's '" + lidar_frame_ + "'";
    if (!error.empty())
    {
      last_error_ = "camera: " + error + "; ignored, previous transform kept";
      ROS_WARN_STREAM_THROTTLE_NAMED(5.0, name_, name_ << ": " << last_error_);
      RegistrationResult r = resultOf("camera", msg->header.stamp);
      r.message = last_error_;
      r.inputs = msg->correspondences.size();
      result_pub_.publish(r);
      return;
    }
    correspondences_.correspondences = std::move(c);
    have_correspondences_ = true;
    if (have_camera_)
      runCamera(msg->header.stamp);
  });
}

void RegistrationRos::referenceCb(const sensor_msgs::PointCloud2::ConstPtr& msg)
{
  guard_.run("reference_cloud", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    if (msg->header.frame_id != reference_frame_)
    {
      refuseReference("reference_cloud in frame '" + msg->header.frame_id + "', declared '" + reference_frame_ +
                          "' (~reference_frame): ignored, previous reference and transform kept",
                      msg->header.stamp);
      return;
    }
    Cloud::Ptr c(new Cloud);
    std::string error;
    if (!cloudFromMsg(*msg, c.get(), &error))
      error = "reference_cloud: " + error;
    else if (c->size() < cloud_options_.min_points)
      error = "reference_cloud holds " + std::to_string(c->size()) + " finite points, a reference needs " +
              std::to_string(cloud_options_.min_points);
    if (!error.empty())
    {
      refuseReference(error + "; ignored, previous reference and transform kept", msg->header.stamp);
      return;
    }
    reference_ = c;
    reference_tried_ = false;  // registered on the next background cloud
    if (last_error_.rfind("reference_cloud", 0) == 0)
      last_error_.clear();
    ROS_INFO_STREAM_NAMED(name_, name_ << ": reference of " << c->size() << " points in '" << reference_frame_ << "'");
  });
}

void RegistrationRos::monitorCloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg)
{
  guard_.run("monitor_cloud", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!lidar_frame_.empty() && msg->header.frame_id != lidar_frame_)
    {
      last_error_ = "monitor_cloud in frame '" + msg->header.frame_id + "', expected '" + lidar_frame_ + "'";
      ROS_WARN_STREAM_THROTTLE_NAMED(5.0, name_, name_ << ": " << last_error_ << "; ignored");
      return;
    }
    last_monitor_cloud_ = msg;
    Frame f{msg->header.stamp, Cloud::Ptr(new Cloud)};
    std::string error;
    if (!cloudFromMsg(*msg, f.cloud.get(), &error))
    {
      last_error_ = "monitor_cloud: " + error;
      ROS_WARN_STREAM_THROTTLE_NAMED(5.0, name_, name_ << ": " << last_error_ << "; ignored");
      return;
    }
    if (!monitor_frames_.empty() && f.stamp < monitor_frames_.back().stamp)
      monitor_frames_.clear();  // time went back (a bag restarted): the older frames are not the newest
    monitor_frames_.push_back(f);
    // Keep the newest frame and those within monitor_window_ of it (bounded: 200 frames at most).
    while (monitor_frames_.size() > 1 &&
           ((f.stamp - monitor_frames_.front().stamp).toSec() >= monitor_window_ || monitor_frames_.size() > 200))
      monitor_frames_.pop_front();
    // The first full window of live frames is the mount's reference: the checks register windows of
    // the same density and coverage to it (the segmenter's first background is learnt from its
    // first second and covered less than a 1 s window: measured, fitness 28 % < 30 %, refused).
    // (Not with ~monitor_window 0: one frame as the reference diverged, measured 7 deg / 7.5 m.)
    if (monitor_window_ > 0 && (!mount_background_ || !mount_from_frames_) && !(mount_preparing_ && mount_from_frames_) &&
        (f.stamp - monitor_frames_.front().stamp).toSec() >= 0.85 * monitor_window_)
    {
      Cloud::Ptr window(new Cloud);
      for (const Frame& w : monitor_frames_)
        *window += *w.cloud;
      storeMountReference(window, true);
    }
  });
}

CloudRegistrationOptions RegistrationRos::mountOptions() const
{
  // The fine stage's pyramid down to ~monitor_voxel: the check looks for a knock of tenths of a
  // degree, not for the millimetres of the registration. Measured on registration_knock.test (1 s
  // windows of 211,000 points, a loaded machine): 2-20 s a check down to 0.05 m.
  CloudRegistrationOptions o = cloud_options_;
  std::vector<double> levels;
  for (double v : o.pyramid_voxels_m)
    if (v > monitor_voxel_)
      levels.push_back(v);
  levels.push_back(monitor_voxel_);
  o.pyramid_voxels_m = levels;
  return o;
}

bool RegistrationRos::storeMountBackground(const sensor_msgs::PointCloud2& cloud)
{
  Cloud::Ptr c(new Cloud);
  std::string error;
  return cloudFromMsg(cloud, c.get(), &error) && storeMountReference(c, false);
}

bool RegistrationRos::storeMountReference(Cloud::Ptr cloud, bool from_frames)
{
  if (cloud->size() < cloud_options_.min_points)
    return false;
  mount_background_.reset();  // no check against the one it replaces
  mount_from_frames_ = from_frames;
  mount_preparing_ = true;
  std::unique_ptr<MountJob> job(new MountJob);
  job->cloud = std::move(cloud);
  job->from_frames = from_frames;
  job->generation = ++mount_generation_;
  job->options = mountOptions();
  {
    std::lock_guard<std::mutex> lock(jobs_mutex_);
    mount_job_ = std::move(job);  // an older job not yet started is superseded
  }
  jobs_cv_.notify_all();
  return true;
}

bool RegistrationRos::registerCb(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
{
  res.success = false;
  guard_.run("register", [&] {
    std::string msg;
    bool ok = true;
    bool have_reference = false;
    ros::Time stamp;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (have_correspondences_)
      {
        const RegistrationResult r = runCamera(ros::Time::now());
        ok = ok && r.ok;
        msg += "camera: " + r.message;
      }
      have_reference = static_cast<bool>(reference_);
      stamp = last_cloud_ ? last_cloud_->header.stamp : ros::Time::now();
    }
    if (have_reference)  // the ICP in this call (the caller waits for its result), without mutex_
    {
      const RegistrationResult r = runReference(stamp);
      ok = ok && r.ok;
      msg += std::string(msg.empty() ? "" : "; ") + "reference: " + r.message;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    // The operator re-registered: the next full window of live frames (without them, the current
    // background) becomes the mount's reference.
    bool stored = false;
    if (last_monitor_cloud_ && monitor_window_ > 0)
    {
      mount_background_.reset();
      ++mount_generation_;  // a preparation in progress is of the old mount
      mount_preparing_ = false;
      mount_from_frames_ = false;
      mount_alarm_ = false;
      mount_message_.clear();
      monitor_frames_.clear();  // frames of before the re-registration are not the new mount's
    }
    else if (last_cloud_ && storeMountBackground(*last_cloud_))
    {
      stored = true;
      mount_alarm_ = false;
      mount_message_.clear();
    }
    if (msg.empty() && last_monitor_cloud_ && monitor_window_ > 0)
      msg = "the next window of live frames becomes the mount's reference";
    else if (msg.empty() && (stored || mount_background_))
      msg = "mount reference stored";
    else if (msg.empty())
    {
      ok = false;
      msg = "nothing to register: neither ~correspondences_file nor ~reference_file is set";
    }
    res.success = ok;
    res.message = msg;
  });
  if (res.message.empty())
    res.message = "failed: " + guard_.last();
  return true;
}

void RegistrationRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (mount_alarm_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, mount_message_);
  else if (guard_.count() > 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "callback failed: " + guard_.last());
  else if (!last_error_.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "last run refused (previous transform kept): " + last_error_);
  else if ((have_correspondences_ && !camera_valid_) || (reference_ && !reference_valid_))
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "waiting for input");
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "registered");
  stat.add("camera registered", camera_valid_);
  stat.add("reference registered", reference_valid_);
  stat.add("lidar frame", lidar_frame_);
  stat.add("callback exceptions", guard_.count());
  stat.add("mount checks", monitor_runs_);
  stat.add("last mount check (s)", last_check_time_);
  stat.add("largest checked rotation (deg)", max_check_rotation_);
  stat.add("largest checked translation (m)", max_check_translation_);
}

void RegistrationRos::monitorCb()
{
  // On the monitor thread (one check at a time); checking_ lets the timer skip a period.
  checking_ = true;
  struct Done
  {
    std::atomic<bool>& flag;
    ~Done() { flag = false; }
  } done{checking_};
  // Gathered under the lock, registered without it: the live frames keep arriving meanwhile (a
  // check may take seconds on a loaded machine; holding the lock dropped frames and left the next
  // check a thin window).
  Cloud current;
  ros::Time newest, oldest;
  std::shared_ptr<const PreparedTarget> background;
  CloudRegistrationOptions options;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!mount_background_ || mount_alarm_)
      return;
    if (!monitor_frames_.empty())
    {
      oldest = monitor_frames_.front().stamp;
      newest = monitor_frames_.back().stamp;
      // At least half the window of frames (0.1 s frames: 1 s holds 10, spanning 0.9 s).
      if ((newest - oldest).toSec() < 0.5 * monitor_window_)
        return;
      for (const Frame& f : monitor_frames_)
        current += *f.cloud;
    }
    else if (!last_monitor_cloud_ && last_cloud_)  // no live frames: the background itself
    {
      std::string error;
      if (!cloudFromMsg(*last_cloud_, &current, &error))
      {
        last_error_ = "mount monitor: " + error;
        return;
      }
      oldest = newest = last_cloud_->header.stamp;
    }
    else
      return;
    background = mount_background_;
    options = mountOptions();
  }
  const auto t0 = ros::WallTime::now();
  const CloudRegistrationResult c = registerClouds(current, *background, Eigen::Isometry3d::Identity(), options);
  const double check_time = (ros::WallTime::now() - t0).toSec();
  std::string reset;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (background != mount_background_ || mount_alarm_)
      return;  // re-registered (~register) meanwhile: this check is of the old mount
    ++monitor_runs_;
    last_check_time_ = check_time;
    RegistrationResult e;
    e.header.stamp = newest;
    e.window_start = oldest;
    e.header.frame_id = lidar_frame_;
    e.child_frame_id = lidar_frame_;
    e.stage = "monitor";
    e.method = methodName(options.method);
    e.ok = c.ok;
    fillPose(c.target_from_source, &e);
    for (int i = 0; i < 36; ++i)
      e.covariance[i] = c.covariance(i / 6, i % 6);
    e.rmse = c.inlier_rmse;
    e.fitness = c.fitness;
    e.iterations = c.iterations;
    e.inputs = current.size();
    e.time = check_time;
    if (!c.ok)
    {
      last_error_ = "mount monitor: " + c.message;
      e.message = c.message;
      check_pub_.publish(e);
      ROS_WARN_STREAM_THROTTLE_NAMED(30.0, name_, name_ << ": mount check refused: " << c.message);
      return;
    }
    double rot = 0, trans = 0;
    poseError(c.target_from_source, Eigen::Isometry3d::Identity(), &rot, &trans);
    max_check_rotation_ = std::max(max_check_rotation_, rot);
    max_check_translation_ = std::max(max_check_translation_, trans);
    char text[256];
    const bool moved = rot > alarm_rotation_deg_ || trans > alarm_translation_m_;
    std::snprintf(text, sizeof text, "%s: rotation %.3f deg, translation %.3f m (alarm at %.3g deg / %.3g m)",
                  moved ? "mount moved" : "mount unmoved", rot, trans, alarm_rotation_deg_, alarm_translation_m_);
    e.message = text;
    check_pub_.publish(e);
    if (!moved)
      return;
    mount_alarm_ = true;
    mount_message_ = text;
    event_pub_.publish(e);
    ROS_ERROR_STREAM_NAMED(name_, name_ << ": " << text);
    reset = reset_service_;
  }
  if (!reset.empty())  // outside the lock: the segmenter may take a moment
  {
    std_srvs::Trigger srv;
    if (!ros::service::call(reset, srv) || !srv.response.success)
      ROS_ERROR_STREAM_NAMED(name_, name_ << ": could not reset the background model through " << reset);
  }
}

}  // namespace livox_surveillance
