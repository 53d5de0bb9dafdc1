// ROS adapter of the frame integrator.
#include "livox_surveillance/ros/frame_integrator_ros.h"

#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/params.h"

namespace livox_surveillance
{

FrameIntegratorRos::FrameIntegratorRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(nh), pnh_(pnh), name_(name), guard_(name), projection_(loadLattice(pnh)), updater_(nh, pnh, name)
{
  const AssemblerOptions options = loadAssemblerOptions(pnh);
  assembler_.reset(new FrameAssembler(options));
  std::string input_type = "custom";
  pnh_.param<std::string>("input_type", input_type, input_type);
  if (input_type != "custom" && input_type != "pointcloud2")
    throw std::invalid_argument("parameter " + pnh_.resolveName("input_type") +
                                ": must be 'custom' (livox_ros_driver/CustomMsg) or 'pointcloud2', got '" +
                                input_type + "'");

  frames_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("frames", 10);
  range_pub_ = image_transport::ImageTransport(nh_).advertise("range_image", 2);
  // For proving zero-copy delivery: the address of every published frame object.
  if (pnh_.param("publish_frame_addresses", false))
    address_pub_ = nh_.advertise<std_msgs::UInt64>("frame_addresses", 50);

  reconfigure_.reset(new dynamic_reconfigure::Server<FrameIntegratorConfig>(config_mutex_, pnh_));
  FrameIntegratorConfig initial;
  initial.late_tolerance = options.integrator.late_tolerance;
  initial.reset_jump = options.integrator.reset_jump;
  {
    boost::recursive_mutex::scoped_lock lock(config_mutex_);
    reconfigure_->updateConfig(initial);
  }
  reconfigure_->setCallback([this](FrameIntegratorConfig& c, uint32_t level) {
    guard_.run("reconfiguration", [&] { configCb(c, level); });
  });

  expected_rate_ = 1.0 / options.integrator.window;
  min_rate_ = 0.8 * expected_rate_;
  max_rate_ = 1.2 * expected_rate_;
  updater_.setHardwareID("livox");
  rate_.reset(new diagnostic_updater::FrequencyStatus(
      diagnostic_updater::FrequencyStatusParam(&min_rate_, &max_rate_, 0.0, 5)));
  updater_.add(*rate_);
  updater_.add("frame integrator", this, &FrameIntegratorRos::diagnose);
  diag_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
    guard_.run("diagnostics", [this] { updater_.update(); });
  });

  // Driver bursts of several packets must not be dropped while a frame is being published.
  if (input_type == "custom")
    sub_ = nh_.subscribe("livox/lidar", 50, &FrameIntegratorRos::customCb, this, ros::TransportHints().tcpNoDelay());
  else
    sub_ = nh_.subscribe("livox/lidar", 50, &FrameIntegratorRos::cloudCb, this, ros::TransportHints().tcpNoDelay());
  ROS_INFO_NAMED(name_, "%s: integrating %s on %s into %.3f s frames, lattice '%s' %d x %d", name_.c_str(),
                 input_type.c_str(), sub_.getTopic().c_str(), options.integrator.window,
                 projection_.spec().name.c_str(), projection_.width(), projection_.height());
}

FrameIntegratorRos::~FrameIntegratorRos()
{
  diag_timer_.stop();
  sub_.shutdown();
}

void FrameIntegratorRos::customCb(const CustomMsg::ConstPtr& msg)
{
  guard_.run("CustomMsg callback", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    handle(assembler_->add(*msg), "CustomMsg");
  });
}

void FrameIntegratorRos::cloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg)
{
  guard_.run("PointCloud2 callback", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    handle(assembler_->add(*msg), "PointCloud2");
  });
}

void FrameIntegratorRos::handle(FrameAssembler::Result&& result, const char* what)
{
  if (!result.error.empty())
  {
    last_error_ = result.error;
    ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, name_, name_ << ": dropped a malformed " << what << " on "
                                                      << sub_.getTopic() << ": " << result.error);
    return;
  }
  if (result.report.adopted)
    ROS_WARN_STREAM_NAMED(name_, name_ << ": the stream's time moved by " << result.report.moved_ns * 1e-9
                                       << " s and stayed there for " << FrameIntegrator::kAdoptAfterPackets
                                       << " packets (time source switched?): following it");
  if (result.report.duplicate)
    ROS_WARN_STREAM_THROTTLE_NAMED(5.0, name_, name_ << ": refused a duplicate packet on " << sub_.getTopic()
                                                     << " (counted in diagnostics)");
  if (result.report.missing_packets > 0)
    ROS_WARN_STREAM_THROTTLE_NAMED(5.0, name_, name_ << ": " << result.report.gap_ns * 1e-9 << " s of the point stream on "
                                                     << sub_.getTopic() << " missing (about "
                                                     << result.report.missing_packets
                                                     << " packets: lost or dropped by a full queue; see diagnostics)");
  if (result.report.reset)
    ROS_WARN_STREAM_NAMED(name_, name_ << ": time jumped back by " << result.report.jump_ns * 1e-9
                                       << " s (bag looping or driver restart): integrator reset");
  if (result.report.late > 0)
    ROS_WARN_STREAM_THROTTLE_NAMED(5.0, name_, name_ << ": " << result.report.late
                                                     << " points arrived after their frame was published; "
                                                        "counted as late (see diagnostics)");
  for (sensor_msgs::PointCloud2Ptr& frame : result.frames)
  {
    last_frame_points_ = frame->width;
    rate_->tick();
    // The range image is only worth computing while somebody looks at it.
    if (range_pub_.getNumSubscribers() > 0)
    {
      PointBuffer view;
      view.layout = layoutOf(*frame);
      view.data.swap(frame->data);
      projectCloud(projection_, view, &range_);
      frame->data.swap(view.data);
      range_pub_.publish(sensor_msgs::ImageConstPtr(toImageMsg(range_.range, frame->header)));
    }
    // Published as a shared pointer: nodelets in this manager receive this very object.
    frames_pub_.publish(sensor_msgs::PointCloud2ConstPtr(frame));
    if (address_pub_)
    {
      std_msgs::UInt64Ptr address(new std_msgs::UInt64);
      address->data = reinterpret_cast<uintptr_t>(frame.get());
      address_pub_.publish(address);
    }
  }
}

void FrameIntegratorRos::configCb(FrameIntegratorConfig& config, uint32_t)
{
  std::lock_guard<std::mutex> lock(mutex_);
  try
  {
    assembler_->integrator().setTolerances(config.late_tolerance, config.reset_jump);
  }
  catch (const std::invalid_argument& e)
  {
    ROS_ERROR_STREAM_NAMED(name_, name_ << ": rejected reconfiguration: " << e.what());
    config.late_tolerance = assembler_->integrator().config().late_tolerance;
    config.reset_jump = assembler_->integrator().config().reset_jump;
  }
}

void FrameIntegratorRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const IntegratorStats& s = assembler_->integrator().stats();
  const uint64_t caught = guard_.count();
  if (caught > caught_reported_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "callback failed: " + guard_.last());
  else if (!last_error_.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "malformed input: " + last_error_);
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "integrating");
  stat.add("points per frame (last)", last_frame_points_);
  stat.add("frames", s.frames_out);
  stat.add("empty frame windows (frames lost to gaps)", s.empty_windows);
  stat.add("points in", s.points_in);
  stat.add("points out", s.points_out);
  stat.add("dropped: no-return/NaN/Inf", s.dropped_invalid);
  stat.add("dropped: late", s.dropped_late);
  stat.add("merged late", s.merged_late);
  stat.add("time-jump resets", s.resets);
  stat.add("rejected messages", assembler_->rejectedMessages());
  stat.add("rejected messages: bad times", assembler_->rejectedForTime());
  stat.add("time sources adopted", s.time_adoptions);
  // The packet stream's continuity: every anomaly counted, none silent.
  stat.add("duplicate packets (refused)", s.duplicate_packets);
  stat.add("out-of-order packets", s.out_of_order_packets);
  stat.add("gaps in the packet stream", s.gaps);
  stat.add("missing packets (estimated from the gaps)", s.missing_packets);
  stat.addf("missing stream time (s)", "%.3f", s.missing_ns * 1e-9);
  if (s.missing_packets > missing_reported_ || s.duplicate_packets > duplicates_reported_)
    stat.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN,
                      std::to_string(s.missing_packets - missing_reported_) + " packets missing, " +
                          std::to_string(s.duplicate_packets - duplicates_reported_) + " duplicates since the last report");
  missing_reported_ = s.missing_packets;
  duplicates_reported_ = s.duplicate_packets;
  stat.add("callback exceptions", caught);
  caught_reported_ = caught;
  last_error_.clear();
}

}  // namespace livox_surveillance
