// ROS side of the simulator's camera, targets, survey reference and truth (see sim_camera_ros.h).
#include "livox_surveillance/ros/sim_camera_ros.h"

#include <cmath>
#include <cstring>

#include <cv_bridge/cv_bridge.h>
#include <tf2_eigen/tf2_eigen.h>

#include "livox_surveillance/ros/conversions.h"

namespace livox_surveillance
{
namespace
{
std::string where(const ros::NodeHandle& pnh, const std::string& name)
{
  return "parameter " + pnh.resolveName(name) + ": ";
}

double number(const ros::NodeHandle& pnh, const std::string& name, double fallback, double lo, double hi)
{
  double v = fallback;
  pnh.param(name, v, fallback);
  if (!std::isfinite(v) || v < lo || v > hi)
    throw std::invalid_argument(where(pnh, name) + "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                "], got " + std::to_string(v));
  return v;
}

std::string frame(const ros::NodeHandle& pnh, const std::string& name, const std::string& fallback)
{
  std::string v;
  pnh.param<std::string>(name, v, fallback);
  if (v.empty() || v.find_first_of(" \t\n") != std::string::npos)
    throw std::invalid_argument(where(pnh, name) + "must be a frame name without spaces, got '" + v + "'");
  return v;
}
}  // namespace

sensor_msgs::CameraInfo toCameraInfo(const SceneCamera& c, const std_msgs::Header& header)
{
  sensor_msgs::CameraInfo info;
  info.header = header;
  info.width = static_cast<uint32_t>(c.width);
  info.height = static_cast<uint32_t>(c.height);
  info.distortion_model = "plumb_bob";
  info.D = c.distortion;
  info.K = {c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0};
  info.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  info.P = {c.fx, 0.0, c.cx, 0.0, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  return info;
}

CorrespondencesPtr toCorrespondencesMsg(const std::vector<Correspondence2D3D>& corr, const std_msgs::Header& header,
                                        const std::string& camera_frame)
{
  CorrespondencesPtr msg(new Correspondences);
  msg->header = header;
  msg->camera_frame = camera_frame;
  for (const Correspondence2D3D& c : corr)
  {
    Correspondence m;
    m.u = c.pixel.x();
    m.v = c.pixel.y();
    m.point.x = c.point.x();
    m.point.y = c.point.y();
    m.point.z = c.point.z();
    msg->correspondences.push_back(m);
  }
  return msg;
}

sensor_msgs::PointCloud2Ptr toXyzCloudMsg(const Cloud& cloud, const std_msgs::Header& header)
{
  sensor_msgs::PointCloud2Ptr m(new sensor_msgs::PointCloud2);
  m->header = header;
  m->height = 1;
  m->width = static_cast<uint32_t>(cloud.size());
  m->point_step = 12;
  m->row_step = 12 * m->width;
  m->is_dense = true;
  const char* names[] = {"x", "y", "z"};
  for (uint32_t i = 0; i < 3; ++i)
  {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = 4 * i;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    m->fields.push_back(f);
  }
  m->data.resize(m->row_step);
  for (size_t i = 0; i < cloud.size(); ++i)
  {
    const float xyz[3] = {cloud[i].x, cloud[i].y, cloud[i].z};
    std::memcpy(&m->data[12 * i], xyz, 12);
  }
  return m;
}

geometry_msgs::TransformStamped toTransformMsg(const Eigen::Isometry3d& parent_from_child, const ros::Time& stamp,
                                               const std::string& parent, const std::string& child)
{
  geometry_msgs::TransformStamped t = tf2::eigenToTransform(parent_from_child);
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  return t;
}

SimCameraRos::SimCameraRos(ros::NodeHandle nh, ros::NodeHandle pnh, const Simulator& sim, int64_t start_ns,
                           const std::string& lidar_frame, const std::string& world_frame,
                           tf2_ros::StaticTransformBroadcaster* tf)
  : sim_(sim), start_ns_(start_ns), lidar_frame_(lidar_frame), world_frame_(world_frame), tf_(tf)
{
  pnh.param("camera", camera_, camera_);
  pnh.param("reference", reference_, reference_);
  camera_frame_ = frame(pnh, "camera_frame", "camera");
  site_frame_ = frame(pnh, "site_frame", "site");
  const std::string pose_frame = frame(pnh, "camera_pose_frame", "camera_surveyed");
  camera_period_ = 1.0 / number(pnh, "camera_rate", 1.0, 0.01, 30.0);
  TargetOptions targets;
  targets.seed = sim.options().seed;
  targets.pixel_noise = number(pnh, "pixel_noise", targets.pixel_noise, 0.0, 100.0);
  targets.wrong_matches = number(pnh, "wrong_matches", 0.2, 0.0, 1.0);
  targets.observe_time = number(pnh, "target_time", targets.observe_time, 0.05, 60.0);
  SurveyOptions survey;
  survey.seed = sim.options().seed;
  survey.noise = number(pnh, "reference_noise", survey.noise, 0.0, 1.0);

  std_msgs::Header header;
  header.stamp = fromNs(start_ns_);
  truth_camera_pub_ = nh.advertise<geometry_msgs::TransformStamped>("truth/camera_from_lidar", 2, true);
  truth_site_pub_ = nh.advertise<geometry_msgs::TransformStamped>("truth/site_from_lidar", 2, true);
  publishTruth(0.0);
  if (camera_)
  {
    header.frame_id = camera_frame_;
    info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("camera/camera_info", 1, true);
    image_pub_ = nh.advertise<sensor_msgs::Image>("camera/image", 1, true);
    corr_pub_ = nh.advertise<Correspondences>("camera/correspondences", 1, true);
    info_pub_.publish(toCameraInfo(sim.scene().camera, header));
    image_ = cv_bridge::CvImage(header, "bgr8", renderCameraImage(sim, 4)).toImageMsg();
    image_pub_.publish(image_);
    next_image_ns_ = static_cast<int64_t>(camera_period_ * 1e9);
    const std::vector<Correspondence2D3D> corr =
        targetCorrespondences(observeTargets(sim, targets), sim.scene().camera, targets);
    std_msgs::Header lidar = header;
    lidar.frame_id = lidar_frame_;
    corr_pub_.publish(toCorrespondencesMsg(corr, lidar, camera_frame_));
    ROS_INFO("simulated camera '%s' %dx%d: %zu target correspondences (%.1f px noise, %.0f %% wrong)",
             camera_frame_.c_str(), sim.scene().camera.width, sim.scene().camera.height, corr.size(),
             targets.pixel_noise, 100 * targets.wrong_matches);
  }
  if (reference_)
  {
    header.frame_id = site_frame_;
    ref_pub_ = nh.advertise<sensor_msgs::PointCloud2>("reference_cloud", 1, true);
    const Cloud cloud = surveyCloud(sim, survey);
    ref_pub_.publish(toXyzCloudMsg(cloud, header));
    ROS_INFO("simulated survey reference: %zu points in '%s' (%.1f cm noise)", cloud.size(), site_frame_.c_str(),
             100 * survey.noise);
  }
  tf_->sendTransform(toTransformMsg(registrationTruth(sim, 0.0).site_from_camera, fromNs(start_ns_), site_frame_,
                                    pose_frame));
}

void SimCameraRos::publishTruth(double t)
{
  const RegistrationTruth truth = registrationTruth(sim_, t);
  const ros::Time stamp = fromNs(start_ns_ + static_cast<int64_t>(std::llround(t * 1e9)));
  truth_camera_pub_.publish(toTransformMsg(truth.camera_from_lidar, stamp, camera_frame_, lidar_frame_));
  truth_site_pub_.publish(toTransformMsg(truth.site_from_lidar, stamp, site_frame_, lidar_frame_));
}

void SimCameraRos::tick(int64_t scene_ns)
{
  const double knock = sim_.options().knock_time;
  if (knock >= 0.0 && !knock_published_ && scene_ns >= static_cast<int64_t>(std::llround(knock * 1e9)))
  {
    knock_published_ = true;
    publishTruth(knock);
    const ros::Time stamp = fromNs(start_ns_ + static_cast<int64_t>(std::llround(knock * 1e9)));
    tf_->sendTransform(toTransformMsg(sim_.sensorPoseAt(knock), stamp, world_frame_, lidar_frame_));
    ROS_WARN("simulated knock: the sensor turned by %.2f deg yaw at %.2f s", sim_.options().knock_yaw_deg, knock);
  }
  if (camera_ && scene_ns >= next_image_ns_)
  {
    sensor_msgs::ImagePtr img(new sensor_msgs::Image(*image_));
    img->header.stamp = fromNs(start_ns_ + scene_ns);
    image_pub_.publish(img);
    next_image_ns_ += static_cast<int64_t>(camera_period_ * 1e9);
    if (next_image_ns_ <= scene_ns)
      next_image_ns_ = scene_ns + static_cast<int64_t>(camera_period_ * 1e9);
  }
}

}  // namespace livox_surveillance
