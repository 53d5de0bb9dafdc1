// Watches a running pipeline for a while and prints what it found: frames, points, coverage,
// rates, and what the segmenter labelled (foreground, objects, processing time).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_eigen/tf2_eigen.h>

#include "livox_surveillance/InterpolatorStats.h"
#include "livox_surveillance/RegistrationResult.h"
#include "livox_surveillance/registration.h"
#include "livox_surveillance/SegmenterStats.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/params.h"
#include "livox_surveillance/spherical_projection.h"
#include "livox_surveillance/statistics.h"

using namespace livox_surveillance;

namespace
{
/// What the segmenter reported over a span of frames.
struct SegmenterTally
{
  uint64_t labelled = 0, skipped = 0, foreground = 0, judged = 0, objects = 0;
  uint32_t max_objects = 0;
  std::vector<double> ms;
  float model_coverage = 0.f;

  void add(const SegmenterStats& s)
  {
    ++labelled;
    model_coverage = s.model_coverage;
    if (s.skipped)
    {
      ++skipped;
      return;
    }
    foreground += s.foreground;
    judged += s.points - s.invalid - s.outside;
    objects += s.objects;
    max_objects = std::max<uint32_t>(max_objects, s.objects);
    ms.push_back(s.processing_time_ms);
  }

  void print(const char* span) const
  {
    if (labelled == 0)
    {
      std::printf("        segmenter (%s): no segmenter_stats\n", span);
      return;
    }
    const uint64_t used = labelled - skipped;
    std::printf("        segmenter (%s): %5lu labelled, %lu skipped | foreground %6.0f points/frame (%5.2f %%) | "
                "objects %4.1f/frame, max %u | %5.2f ms/frame median | model coverage %5.2f %%\n",
                span, static_cast<unsigned long>(labelled), static_cast<unsigned long>(skipped),
                used ? double(foreground) / used : 0.0, judged ? 100.0 * foreground / judged : 0.0,
                used ? double(objects) / used : 0.0, max_objects, median(ms),
                model_coverage);
  }
};

/// The registration's results against the simulator's truth (truth/camera_from_lidar,
/// truth/site_from_lidar, re-published at a knock: each result is compared with the truth valid
/// at its stamp).
class RegistrationTally
{
public:
  void resultCb(const RegistrationResult::ConstPtr& r)
  {
    (r->stage == "camera" ? camera_ : reference_) = r;
    ++results_;
  }
  void eventCb(const RegistrationResult::ConstPtr& e)
  {
    events_.push_back(e);
  }
  void truthCameraCb(const geometry_msgs::TransformStamped::ConstPtr& t) { truth_camera_.push_back(t); }
  void truthSiteCb(const geometry_msgs::TransformStamped::ConstPtr& t) { truth_site_.push_back(t); }

  void print() const
  {
    if (results_ == 0 && events_.empty())
    {
      std::printf("        registration: no registration_result\n");
      return;
    }
    line("camera    (camera <- lidar)", camera_, truth_camera_, "px");
    line("reference (site <- lidar)  ", reference_, truth_site_, "m");
    for (const RegistrationResult::ConstPtr& e : events_)
      std::printf("        registration: MOUNT EVENT at %.2f s: %s\n", e->header.stamp.toSec(), e->message.c_str());
  }

private:
  static void line(const char* what, const RegistrationResult::ConstPtr& r,
                   const std::vector<geometry_msgs::TransformStamped::ConstPtr>& truth, const char* unit)
  {
    if (!r)
    {
      std::printf("        registration %s: no result\n", what);
      return;
    }
    if (r->stage == "camera")
      std::printf("        registration %s: %s %s, %u correspondences, %u inliers, RMSE %.3g %s, %.2f s", what,
                  r->method.c_str(), r->ok ? "ok" : "REFUSED", r->inputs, r->inliers, r->rmse, unit, r->time);
    else
      std::printf("        registration %s: %s %s, %u points, fitness %.2f, %u iterations, RMSE %.3g %s, %.2f s", what,
                  r->method.c_str(), r->ok ? "ok" : "REFUSED", r->inputs, r->fitness, r->iterations, r->rmse, unit,
                  r->time);
    geometry_msgs::TransformStamped::ConstPtr t;
    for (const auto& c : truth)
      if (c->header.stamp <= r->header.stamp || !t)
        t = c;
    if (r->ok && t)
    {
      Eigen::Isometry3d pose;
      tf2::fromMsg(r->pose, pose);
      double rot = 0, trans = 0;
      poseError(pose, tf2::transformToEigen(*t), &rot, &trans);
      std::printf(" | error vs the simulator's truth: %.3f deg, %.2f cm", rot, 100 * trans);
    }
    else if (!r->ok)
      std::printf(" | %s", r->message.c_str());
    std::printf("\n");
  }

  RegistrationResult::ConstPtr camera_, reference_;
  std::vector<RegistrationResult::ConstPtr> events_;
  std::vector<geometry_msgs::TransformStamped::ConstPtr> truth_camera_, truth_site_;
  uint64_t results_ = 0;
};

/// Accumulates what the pipeline's `frames` topic carries.
class Monitor
{
public:
  explicit Monitor(const LatticeSpec& lattice) : projection_(lattice), seen_(lattice.width * lattice.height, 0) {}

  void frameCb(const sensor_msgs::PointCloud2ConstPtr& msg)
  {
    if (frames_ == 0)
      first_ = ros::WallTime::now();
    last_ = ros::WallTime::now();
    ++frames_;
    points_ += static_cast<uint64_t>(msg->width) * msg->height;
    PointBuffer view;
    view.layout = layoutOf(*msg);
    const std::string err = validateCloud(shapeOf(*msg));
    if (!err.empty())
    {
      ROS_ERROR_THROTTLE(1.0, "pipeline_monitor: malformed frame: %s", err.c_str());
      return;
    }
    view.data.assign(msg->data.begin(), msg->data.end());
    projectCloud(projection_, view, &image_);
    occupancy_sum_ += image_.occupancy();
    outside_ += image_.outside_fov;
    for (int32_t p : image_.pixel_of_point)
      if (p >= 0)
        seen_[p] = 1;
  }

  void statsCb(const SegmenterStats::ConstPtr& s)
  {
    window_.add(*s);
    total_.add(*s);
  }

  // The background interpolator's last update (job 3): holes, filled pixels, time.
  void interpolatorCb(const InterpolatorStats::ConstPtr& s)
  {
    interp_ = s;
    ++interp_updates_;
  }

  void print(bool final)
  {
    const double span = frames_ > 1 ? (last_ - first_).toSec() : 0.0;
    size_t covered = 0;
    for (uint8_t s : seen_)
      covered += s;
    std::printf("%s frames %6lu | %7.0f points/frame | %5.2f Hz | %6.0f points/s | frame coverage %5.2f %% | "
                "accumulated coverage %5.2f %%\n",
                final ? "TOTAL" : "     ", static_cast<unsigned long>(frames_), frames_ ? double(points_) / frames_ : 0.0,
                span > 0 ? (frames_ - 1) / span : 0.0, span > 0 ? points_ / span : 0.0,
                frames_ ? 100.0 * occupancy_sum_ / frames_ : 0.0, 100.0 * covered / seen_.size());
    if (!final || window_.labelled > 0)
      window_.print("since the last line");
    if (final)
      total_.print("whole run");
    if (interp_)
      std::printf("        interpolator (%s, %lu updates): %u holes, %u px removed, %u filled, %u left as no return, "
                  "%u noise contours dropped | %5.2f ms\n",
                  interp_->method.c_str(), static_cast<unsigned long>(interp_updates_), interp_->holes,
                  interp_->removed_pixels, interp_->filled_pixels, interp_->no_return_pixels,
                  interp_->dropped_contours, interp_->processing_time_ms);
    if (final)
      std::printf("lattice %s %d x %d; points outside the field of view: %lu\n", projection_.spec().name.c_str(),
                  projection_.width(), projection_.height(), static_cast<unsigned long>(outside_));
    window_ = SegmenterTally();
    std::fflush(stdout);
  }

  uint64_t frames() const { return frames_; }

private:
  SphericalProjection projection_;
  RangeImage image_;
  std::vector<uint8_t> seen_;
  uint64_t frames_ = 0, points_ = 0, outside_ = 0;
  SegmenterTally window_, total_;  // window_: since the last print
  InterpolatorStats::ConstPtr interp_;
  uint64_t interp_updates_ = 0;
  double occupancy_sum_ = 0;
  ros::WallTime first_, last_;
};
}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "pipeline_monitor", ros::init_options::AnonymousName);
  // The first NodeHandle talks to the master, and roscpp prints a red "Failed to contact master
  // ... Retrying" for every try while it is not up yet: wait for it quietly first.
  const ros::WallTime master_deadline = ros::WallTime::now() + ros::WallDuration(60.0);
  while (!ros::master::check())
  {
    if (ros::WallTime::now() > master_deadline)
    {
      std::fprintf(stderr, "pipeline_monitor: no ROS master at %s after 60 s\n", ros::master::getURI().c_str());
      return 1;
    }
    ros::WallDuration(0.1).sleep();
  }
  ros::NodeHandle nh, pnh("~");
  double duration = 20.0;
  pnh.param("duration", duration, duration);
  if (!(duration > 0))
  {
    std::fprintf(stderr, "pipeline_monitor: ~duration must be positive\n");
    return 2;
  }
  LatticeSpec lattice;
  try
  {
    lattice = loadLattice(pnh);
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "pipeline_monitor: %s\n", e.what());
    return 2;
  }
  Monitor monitor(lattice);
  ros::Subscriber sub = nh.subscribe("frames", 20, &Monitor::frameCb, &monitor);
  ros::Subscriber stats = nh.subscribe("segmenter_stats", 20, &Monitor::statsCb, &monitor);
  ros::Subscriber interp = nh.subscribe("interpolated/stats", 5, &Monitor::interpolatorCb, &monitor);
  RegistrationTally registration;
  ros::Subscriber reg = nh.subscribe("registration_result", 20, &RegistrationTally::resultCb, &registration);
  ros::Subscriber events = nh.subscribe("mount_event", 20, &RegistrationTally::eventCb, &registration);
  ros::Subscriber truth_camera =
      nh.subscribe("truth/camera_from_lidar", 5, &RegistrationTally::truthCameraCb, &registration);
  ros::Subscriber truth_site = nh.subscribe("truth/site_from_lidar", 5, &RegistrationTally::truthSiteCb, &registration);
  std::printf("pipeline_monitor: watching %s for %.0f s\n", sub.getTopic().c_str(), duration);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(duration);
  ros::WallTime next_print = ros::WallTime::now() + ros::WallDuration(5.0);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    ros::spinOnce();
    ros::WallDuration(0.005).sleep();
    if (ros::WallTime::now() > next_print)
    {
      monitor.print(false);
      next_print += ros::WallDuration(5.0);
    }
  }
  monitor.print(true);
  registration.print();
  std::fflush(stdout);
  if (monitor.frames() == 0)
  {
    std::fprintf(stderr, "pipeline_monitor: no frame arrived on %s\n", sub.getTopic().c_str());
    return 1;
  }
  return 0;
}
