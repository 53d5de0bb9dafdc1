// ROS adapter of the simulator: a thread that paces packets on the wall clock and publishes them.
#include "livox_surveillance/ros/simulator_ros.h"

#include <cmath>
#include <sstream>

#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Image.h>

#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/params.h"

namespace livox_surveillance
{
namespace
{
std::string where(const ros::NodeHandle& pnh, const std::string& name)
{
  return "parameter " + pnh.resolveName(name) + ": ";
}
}  // namespace

SimulationSpec SimulatorRos::loadSpec(const ros::NodeHandle& pnh)
{
  SimulationSpec s;
  pnh.param<std::string>("scene", s.scene, s.scene);
  int seed = 1;
  pnh.param("seed", seed, seed);
  if (seed < 0)
    throw std::invalid_argument(where(pnh, "seed") + "must not be negative, got " + std::to_string(seed));
  s.options.seed = static_cast<uint64_t>(seed);
  pnh.param<std::string>("format", s.format, s.format);
  pnh.param("publish_freq", s.publish_freq, s.publish_freq);
  pnh.param<std::string>("frame_id", s.frame_id, s.frame_id);
  pnh.param<std::string>("world_frame", s.world_frame, s.world_frame);
  pnh.param("range_noise", s.options.range_noise, s.options.range_noise);
  pnh.param("angular_jitter", s.options.angular_jitter, s.options.angular_jitter);
  pnh.param("dropout", s.options.dropout, s.options.dropout);
  pnh.param("knock_time", s.options.knock_time, s.options.knock_time);
  pnh.param("knock_yaw_deg", s.options.knock_yaw_deg, s.options.knock_yaw_deg);
  // Weather over the scene file's `weather:` block: simulate_bag's flags by their field names
  // (README "Weather"); negative: the scene's own. Checked in s.validate().
  WeatherFlags& w = s.weather;
  for (const WeatherFlags::Number& f : WeatherFlags::numbers())
    pnh.param(f.name, w.*f.field, w.*f.field);
  pnh.param("dual_return", w.dual_return, w.dual_return);
  // One file as a string (several .npy parts separated by spaces, as a roslaunch arg can only
  // carry one string), or the parts of a table as a list.
  XmlRpc::XmlRpcValue pattern;
  if (pnh.getParam("scan_pattern", pattern))
  {
    if (pattern.getType() == XmlRpc::XmlRpcValue::TypeString)
    {
      std::istringstream parts(static_cast<std::string>(pattern));
      for (std::string part; parts >> part;)
        s.scan_pattern.push_back(part);
    }
    else if (pattern.getType() == XmlRpc::XmlRpcValue::TypeArray)
    {
      for (int i = 0; i < pattern.size(); ++i)
      {
        if (pattern[i].getType() != XmlRpc::XmlRpcValue::TypeString)
          throw std::invalid_argument(where(pnh, "scan_pattern") + "list entries must be file names");
        s.scan_pattern.push_back(static_cast<std::string>(pattern[i]));
      }
    }
    else
      throw std::invalid_argument(where(pnh, "scan_pattern") + "must be a file name or a list of .npy parts");
  }
  const std::string err = s.validate();
  if (!err.empty())
    throw std::invalid_argument("parameters of " + pnh.getNamespace() + ": " + err);
  return s;
}

SimulatorRos::SimulatorRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(nh), pnh_(pnh), name_(name), guard_(name), spec_(loadSpec(pnh))
{
  pnh_.param("speed", speed_, speed_);
  if (!std::isfinite(speed_) || speed_ < 0.01 || speed_ > 1000.0)
    throw std::invalid_argument(where(pnh_, "speed") + "must be in [0.01, 1000], got " + std::to_string(speed_));
  pnh_.param("duration", duration_, duration_);
  // Bounded so that the last packet's time still fits a ros::Time (31 years from now).
  if (!std::isfinite(duration_) || duration_ < 0.0 || duration_ > 1e9)
    throw std::invalid_argument(where(pnh_, "duration") + "must be in [0, 1e9] s (0: run until shut down), got " +
                                std::to_string(duration_));
  pnh_.param("publish_clock", publish_clock_, publish_clock_);
  pnh_.param("replay_period", replay_period_, replay_period_);
  // Bounded: the loop is held in memory (120 s of an Avia: 28.8 M points, about 0.6 GB).
  const double packet_s = 1.0 / spec_.publish_freq;
  if (!std::isfinite(replay_period_) || replay_period_ < 0.0 || replay_period_ > 120.0 ||
      (replay_period_ > 0.0 && replay_period_ < packet_s))
    throw std::invalid_argument(where(pnh_, "replay_period") + "must be 0 (cast every packet) or in [" +
                                std::to_string(packet_s) + ", 120] s (one packet at ~publish_freq .. 120 s), got " +
                                std::to_string(replay_period_));
  if (replay_period_ > 0.0 && spec_.options.knock_time >= 0.0)
    throw std::invalid_argument(where(pnh_, "replay_period") +
                                "cannot be combined with ~knock_time: the replayed loop would repeat the knock");
  if (replay_period_ > 0.0)
    replay_packets_ = static_cast<uint64_t>(std::max(1.0, std::round(replay_period_ * spec_.publish_freq)));
  double start_time = 0.0;
  pnh_.param("start_time", start_time, start_time);
  if (!std::isfinite(start_time) || start_time < 0.0)
    throw std::invalid_argument(where(pnh_, "start_time") + "must be >= 0 s since the epoch (0: now)");
  sim_ = makeSimulator(spec_);
  // The background image's lattice is the integrator's: ~sensor and overrides, else the scene's sensor.
  const LatticeSpec lattice = pnh_.hasParam("sensor") ? loadLattice(pnh_) : latticePreset(sim_->scene().sensor);

  // When we drive /clock, scene time 0 is start_time (or the wall clock now) and ros::Time is
  // ours; otherwise stamps follow this process's clock, real or simulated.
  if (start_time > 0.0)
    spec_.start_ns = static_cast<int64_t>(std::llround(start_time * 1e9));
  else
    spec_.start_ns = publish_clock_ ? static_cast<int64_t>(ros::WallTime::now().toNSec()) : toNs(ros::Time::now());

  if (spec_.format == "custom")
  {
    lidar_pub_ = nh_.advertise<CustomMsg>("livox/lidar", 20);
    truth_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("livox/ground_truth", 20);
  }
  else
    lidar_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("livox/lidar", 20);
  objects_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("livox/ground_truth_objects", 5);
  image_pub_ = nh_.advertise<sensor_msgs::Image>("livox/background_range_image", 1, true);
  if (publish_clock_)
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);

  std_msgs::Header header;
  header.stamp = fromNs(spec_.start_ns);
  header.frame_id = spec_.frame_id;
  image_pub_.publish(toImageMsg(sim_->backgroundImage(lattice), header));
  tf_broadcaster_.sendTransform(sensorTransform(*sim_, spec_.start_ns, spec_.world_frame, spec_.frame_id));
  // What the registration needs, with its truth: camera, target correspondences, survey reference.
  camera_.reset(new SimCameraRos(nh_, pnh_, *sim_, spec_.start_ns, spec_.frame_id, spec_.world_frame, &tf_broadcaster_));

  ROS_INFO_NAMED(name_, "%s: simulating scene '%s' (%s, %zu objects, %d dynamic), %s on %s at %.1f Hz, %.2fx real time%s%s; weather: %s",
                 name_.c_str(), sim_->scene().name.c_str(), sim_->scene().source.c_str(), sim_->scene().objects.size(),
                 sim_->scene().dynamicCount(), spec_.format.c_str(), lidar_pub_.getTopic().c_str(), spec_.publish_freq,
                 speed_, publish_clock_ ? ", publishing /clock" : "",
                 replay_packets_ ? (", replaying the first " + std::to_string(replay_packets_) + " packets in a loop").c_str()
                                 : "",
                 sim_->scene().weather.describe().c_str());
  // An exception leaving a std::thread ends the process: the thread runs inside the guard, and
  // each packet inside it too, so one failing packet is skipped and the next one goes out.
  thread_ = std::thread([this] { guard_.run("publishing thread", [this] { run(); }); });
}

SimulatorRos::~SimulatorRos()
{
  stop_ = true;
  if (thread_.joinable())
    thread_.join();
}

void SimulatorRos::run()
{
  const PacketSchedule schedule(*sim_, spec_.publish_freq, spec_.start_ns);
  const ros::WallTime wall0 = ros::WallTime::now();
  const int64_t end_ns = duration_ > 0.0 ? static_cast<int64_t>(std::llround(duration_ * 1e9)) : INT64_MAX;
  // /clock advances in 10 ms steps of scene time (as rosbag play does), packets at publish_freq.
  const int64_t clock_step_ns = 10000000;
  int64_t next_clock_ns = 0;
  std::vector<SimPoint> points;
  for (uint64_t k = 0; !stop_ && ros::ok() && schedule.endNs(k) <= end_ns; ++k)
  {
    const int64_t ready_ns = schedule.endNs(k);  // a packet goes out once its last point is fired
    // Tick the clock up to the packet, sleeping on the wall clock scaled by the speed-up.
    while (!stop_ && ros::ok())
    {
      const int64_t next_ns = publish_clock_ ? std::min(next_clock_ns, ready_ns) : ready_ns;
      const ros::WallTime due = wall0 + ros::WallDuration(next_ns * 1e-9 / speed_);
      const ros::WallTime now = ros::WallTime::now();
      if (due > now)
        (due - now).sleep();
      if (publish_clock_ && next_clock_ns <= ready_ns)
      {
        rosgraph_msgs::ClockPtr c(new rosgraph_msgs::Clock);
        c->clock = fromNs(spec_.start_ns + next_clock_ns);
        clock_pub_.publish(c);
        next_clock_ns += clock_step_ns;
        continue;
      }
      break;
    }
    if (stop_ || !ros::ok())
      break;
    if (replay_packets_ > 0 && k >= replay_packets_ && cache_.size() == replay_packets_)
      guard_.run("packet", [&] { replayPacket(schedule, k); });
    else
      guard_.run("packet", [&] { publishPacket(schedule, k, &points); });
    guard_.run("camera", [&] { camera_->tick(ready_ns); });
    const double lag = (ros::WallTime::now() - wall0).toSec() - ready_ns * 1e-9 / speed_;
    if (lag > 0.5)
      ROS_WARN_THROTTLE_NAMED(5.0, name_, "%s: %.2f s behind schedule at %.2fx real time; lower ~speed", name_.c_str(),
                              lag, speed_);
  }
  if (duration_ > 0.0 && !stop_)
    ROS_INFO_NAMED(name_, "%s: simulated the requested %.1f s", name_.c_str(), duration_);
}

void SimulatorRos::publishPacket(const PacketSchedule& schedule, uint64_t k, std::vector<SimPoint>* buffer)
{
  std::vector<SimPoint>& points = *buffer;
  {
    const uint64_t first = schedule.firstPoint(k);
    sim_->simulate(first, schedule.pointCount(k), &points);
    // The replay's first loop keeps every message (and builds the truth for later listeners).
    const bool caching = replay_packets_ > 0 && k < replay_packets_;
    CachedPacket cached;
    if (spec_.format == "custom")
    {
      CustomMsgPtr msg = toCustomMsg(points, *sim_, first, spec_.start_ns, spec_.frame_id);
      // Ground truth is built only for listeners: most runs are the live pipeline.
      if (truth_pub_.getNumSubscribers() > 0 || caching)
      {
        sensor_msgs::PointCloud2Ptr truth = toGroundTruthMsg(points, msg->header);
        cached.truth = truth;
        if (truth_pub_.getNumSubscribers() > 0)
          truth_pub_.publish(truth);
      }
      cached.custom = msg;
      lidar_pub_.publish(msg);
    }
    else
    {
      sensor_msgs::PointCloud2Ptr msg = toLidarCloudMsg(points, *sim_, first, spec_.start_ns, spec_.frame_id);
      cached.cloud = msg;
      lidar_pub_.publish(msg);
    }
    if (caching && cache_.size() == k)
      cache_.push_back(std::move(cached));
    if (objects_pub_.getNumSubscribers() > 0)
      objects_pub_.publish(toObjectMarkers(*sim_, sim_->pointTimeNs(first) * 1e-9, schedule.stampNs(first),
                                           spec_.world_frame));
  }
}

void SimulatorRos::replayPacket(const PacketSchedule& schedule, uint64_t k)
{
  const uint64_t n = replay_packets_;
  const CachedPacket& c = cache_[k % n];
  // One loop lasts from the first point of packet 0 to the first point of packet n; each later
  // loop is the first one moved on by whole loops, so stamps keep rising across the seam.
  const int64_t loop_ns = schedule.stampNs(schedule.firstPoint(n)) - schedule.stampNs(schedule.firstPoint(0));
  const int64_t shift_ns = static_cast<int64_t>(k / n) * loop_ns;
  std_msgs::Header header;
  if (c.custom)
  {
    CustomMsgPtr msg(new CustomMsg(*c.custom));  // published messages are shared: a copy to restamp
    msg->header.stamp = fromNs(toNs(msg->header.stamp) + shift_ns);
    msg->timebase = static_cast<uint64_t>(static_cast<int64_t>(msg->timebase) + shift_ns);
    header = msg->header;
    lidar_pub_.publish(msg);
    if (c.truth && truth_pub_.getNumSubscribers() > 0)
    {
      sensor_msgs::PointCloud2Ptr truth(new sensor_msgs::PointCloud2(*c.truth));
      truth->header = header;
      truth_pub_.publish(truth);
    }
  }
  else if (c.cloud)
  {
    sensor_msgs::PointCloud2Ptr msg(new sensor_msgs::PointCloud2(*c.cloud));
    msg->header.stamp = fromNs(toNs(msg->header.stamp) + shift_ns);
    header = msg->header;
    lidar_pub_.publish(msg);
  }
  if (objects_pub_.getNumSubscribers() > 0)
  {
    const uint64_t first = schedule.firstPoint(k % n);
    objects_pub_.publish(toObjectMarkers(*sim_, sim_->pointTimeNs(first) * 1e-9, toNs(header.stamp), spec_.world_frame));
  }
}

}  // namespace livox_surveillance
