// ROS adapter of the MoG background segmenter.
#include "livox_surveillance/ros/background_segmenter_ros.h"

#include <csignal>
#include <iomanip>
#include <sstream>

#include <dynamic_reconfigure/Config.h>

#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/params.h"

namespace livox_surveillance
{

void applyReconfigure(const BackgroundSegmenterConfig& from, SegmenterConfig* to)
{
  dynamic_reconfigure::Config msg;
  from.__toMessage__(msg);
  for (const auto& p : msg.doubles)
    setSegmenterParam(to, p.name, p.value);
  for (const auto& p : msg.ints)
    setSegmenterParam(to, p.name, p.value);
  for (const auto& p : msg.bools)
    setSegmenterParam(to, p.name, p.value ? 1.0 : 0.0);
}

BackgroundSegmenterRos::BackgroundSegmenterRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(nh), pnh_(pnh), name_(name), guard_(name), updater_(nh, pnh, name)
{
  const LatticeSpec lattice = loadLattice(pnh_);
  // The tunables are dynamic_reconfigure's (it reads the same ~names): only the static ones here.
  const SegmenterConfig config = loadSegmenterConfig(RosParamSource(pnh_), false);
  double autosave = 60.0;
  pnh_.param("autosave_interval", autosave, autosave);
  // At most a year: ros::WallDuration throws past 2^31 s, and that would only say "out of range".
  if (!std::isfinite(autosave) || autosave < 0.0 || autosave > 31536000.0)
    throw std::invalid_argument("parameter " + pnh_.resolveName("autosave_interval") +
                                ": must be in [0, 31536000] s (0 disables autosave), got " + std::to_string(autosave));
  pnh_.param<std::string>("model_path", model_path_, "");

  // Tunables: the reconfigure server reads ~params (cfg defaults otherwise) and calls configCb
  // once at start, before any frame arrives, which builds the segmenter.
  {
    std::lock_guard<std::mutex> lock(mutex_);
    segmenter_.reset(new BackgroundSegmenter(lattice, config));
  }
  // ~refinement_enabled was ~filter_enabled before 0.2: a launch file that sets the old name keeps
  // working (the reconfigure server reads only the cfg's names).
  bool old_switch = true;
  if (pnh_.getParam("filter_enabled", old_switch) && !pnh_.hasParam("refinement_enabled"))
  {
    pnh_.setParam("refinement_enabled", old_switch);
    ROS_WARN_STREAM_NAMED(name_, name_ << ": " << pnh_.resolveName("filter_enabled") << " is now "
                                       << pnh_.resolveName("refinement_enabled") << "; please rename it");
  }
  reconfigure_.reset(new dynamic_reconfigure::Server<BackgroundSegmenterConfig>(config_mutex_, pnh_));
  reconfigure_->setCallback([this](BackgroundSegmenterConfig& c, uint32_t level) {
    guard_.run("reconfiguration", [&] { configCb(c, level); });
  });

  if (!model_path_.empty())
  {
    // A file-size limit (ulimit -f, a quota) must fail a save, not end the process: SIGXFSZ
    // would kill every nodelet of the manager. Ignored, the write fails with EFBIG, the save
    // reports it and the previous model stays (see BackgroundModel::save()).
    std::signal(SIGXFSZ, SIG_IGN);
    const std::string msg = segmenter_->model().load(model_path_);
    if (msg.empty())
      ROS_INFO_STREAM_NAMED(name_, name_ << ": loaded background model " << model_path_ << " ("
                                         << 100.0 * segmenter_->model().coverage() << " % of the lattice seen)");
    else
      ROS_WARN_STREAM_NAMED(name_, name_ << ": " << msg);
  }

  labeled_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("labeled", 5);
  fg_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("foreground", 5);
  bg_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("background", 5);
  image_pub_ = image_transport::ImageTransport(nh_).advertise("background_image", 1);
  cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("background_cloud", 1, true);
  stats_pub_ = nh_.advertise<SegmenterStats>("segmenter_stats", 10);
  if (!model_path_.empty() && autosave > 0.0)
    autosave_timer_ = nh_.createWallTimer(ros::WallDuration(autosave), [this](const ros::WallTimerEvent&) {
      guard_.run("autosave", [this] {
        const std::string err = saveModel();
        {
          std::lock_guard<std::mutex> lock(mutex_);
          ++(err.empty() ? autosave_.saves : autosave_.failures);
          autosave_.last_error = err;
          autosave_.last_save = ros::WallTime::now();
        }
        if (!err.empty())
          ROS_ERROR_STREAM_THROTTLE_NAMED(60.0, name_, name_ << ": autosave failed: " << err);
      });
    });
  save_srv_ = pnh_.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "save_model", [this](std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res) {
        if (!guard_.run("save_model service", [&] { saveCb(req, res); }))
          res.success = false, res.message = "failed: " + guard_.last();
        return true;
      });
  reset_srv_ = pnh_.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "reset_model", [this](std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res) {
        if (!guard_.run("reset_model service", [&] { resetCb(req, res); }))
          res.success = false, res.message = "failed: " + guard_.last();
        return true;
      });
  // Diagnostics as the integrator's: the labelled-frame rate against the integrator's window.
  autosave_interval_ = model_path_.empty() ? 0.0 : autosave;
  double window = IntegratorParams().integrator.window;
  pnh_.param("integration_time", window, window);
  if (!std::isfinite(window) || window <= 0.0)
    throw std::invalid_argument("parameter " + pnh_.resolveName("integration_time") + ": must be > 0 s, got " +
                                std::to_string(window));
  min_rate_ = 0.8 / window;
  max_rate_ = 1.2 / window;
  updater_.setHardwareID("livox");
  rate_.reset(new diagnostic_updater::FrequencyStatus(
      diagnostic_updater::FrequencyStatusParam(&min_rate_, &max_rate_, 0.0, 5)));
  updater_.add(*rate_);
  updater_.add("background segmenter", this, &BackgroundSegmenterRos::diagnose);
  diag_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) {
    guard_.run("diagnostics", [this] { updater_.update(); });
  });
  sub_ = nh_.subscribe("frames", 5, &BackgroundSegmenterRos::cloudCb, this, ros::TransportHints().tcpNoDelay());
  ROS_INFO_STREAM_NAMED(name_, name_ << ": segmenting " << sub_.getTopic() << " on lattice '" << lattice.name << "' "
                                     << lattice.width << " x " << lattice.height << ", model "
                                     << (model_path_.empty() ? "not persisted (~model_path empty)" : model_path_));
}

BackgroundSegmenterRos::~BackgroundSegmenterRos()
{
  diag_timer_.stop();
  autosave_timer_.stop();
  sub_.shutdown();
  if (!model_path_.empty())
    guard_.run("saving the model on shutdown", [this] {
      const std::string err = saveModel();
      if (err.empty())
        ROS_INFO_STREAM_NAMED(name_, name_ << ": saved background model to " << model_path_ << " on shutdown");
      else
        ROS_ERROR_STREAM_NAMED(name_, name_ << ": could not save the background model on shutdown: " << err);
    });
}

std::string BackgroundSegmenterRos::saveModel()
{
  if (model_path_.empty())
    return "no ~model_path configured";
  std::unique_ptr<BackgroundModel> snapshot;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    snapshot.reset(new BackgroundModel(segmenter_->model()));
  }
  std::lock_guard<std::mutex> lock(save_mutex_);
  return snapshot->save(model_path_);
}

void BackgroundSegmenterRos::cloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg)
{
  guard_.run("frame callback", [&] { processFrame(*msg); });
}

void BackgroundSegmenterRos::processFrame(const sensor_msgs::PointCloud2& msg)
{
  const bool want_labeled = labeled_pub_.getNumSubscribers() > 0;
  const bool want_split = fg_pub_.getNumSubscribers() > 0 || bg_pub_.getNumSubscribers() > 0;
  SegmentedFrame out;
  std::string error;
  std::lock_guard<std::mutex> lock(mutex_);
  if (counts_.have_seq && msg.header.seq > counts_.last_seq)
    counts_.missed += msg.header.seq - counts_.last_seq - 1;
  else if (counts_.have_seq)
    ++counts_.seq_restarts;
  counts_.have_seq = true;
  counts_.last_seq = msg.header.seq;
  bool ok = false;
  try
  {
    ok = segmentFrame(*segmenter_, msg, want_labeled, want_split, &out, &error);
  }
  catch (const std::exception& e)  // e.g. an input 'label' field of another type
  {
    error = e.what();
  }
  if (!ok)
  {
    ++counts_.malformed;
    counts_.last_problem = "malformed frame: " + error;
    ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, name_, name_ << ": dropped a malformed frame on " << sub_.getTopic()
                                                      << ": " << error);
    return;
  }
  const SegmentationResult& r = out.result;
  if (r.status == SegmentationResult::kSkipped)
  {
    ++counts_.skipped;
    counts_.last_problem = "skipped frame: " + r.message;
  }
  else
  {
    counts_.last_problem.clear();
    ++counts_.labelled;
    counts_.points += r.foreground + r.background - r.invalid - r.outside;
    counts_.foreground += r.foreground;
    counts_.last_points = r.labels.size();
    counts_.last_objects = r.refinement.clusters;
    counts_.last_tag_dropped = r.tag_dropped;
    counts_.last_noise_removed = r.noise_removed;
    counts_.tag_dropped += r.tag_dropped;
    counts_.noise_removed += r.noise_removed;
    counts_.low_visibility_frames += r.visibility_low;
    counts_.last_visibility = r.visibility;
    counts_.last_ms = r.seconds * 1e3;
    rate_->tick();
  }
  if (r.status == SegmentationResult::kSkipped)
    ROS_WARN_STREAM_THROTTLE_NAMED(1.0, name_, name_ << ": " << r.message);
  else if (r.clock.backward || r.clock.gap)
    ROS_WARN_STREAM_NAMED(name_, name_ << ": " << r.message);  // rare by nature: every one is worth a line
  else if (!r.message.empty())
    ROS_WARN_STREAM_THROTTLE_NAMED(10.0, name_, name_ << ": " << r.message);

  // Published as shared pointers and never touched again: nodelets in this manager share them.
  if (out.labeled)
    labeled_pub_.publish(sensor_msgs::PointCloud2ConstPtr(out.labeled));
  if (out.foreground)
    fg_pub_.publish(sensor_msgs::PointCloud2ConstPtr(out.foreground));
  if (out.background)
    bg_pub_.publish(sensor_msgs::PointCloud2ConstPtr(out.background));
  stats_pub_.publish(SegmenterStatsConstPtr(out.stats));

  // The dense model costs a pass over the whole lattice: only while someone looks at it.
  if (image_pub_.getNumSubscribers() > 0)
  {
    cv::Mat img;
    segmenter_->model().backgroundImage(&img);
    image_pub_.publish(sensor_msgs::ImageConstPtr(toImageMsg(img, msg.header)));
  }
  const ros::WallTime now = ros::WallTime::now();
  if (cloud_pub_.getNumSubscribers() > 0 && (now - last_cloud_).toSec() >= cloud_period_)
  {
    last_cloud_ = now;
    cloud_pub_.publish(sensor_msgs::PointCloud2ConstPtr(
        toCloudMsg(backgroundCloud(segmenter_->model(), segmenter_->projection()), msg.header)));
  }
}

void BackgroundSegmenterRos::configCb(BackgroundSegmenterConfig& config, uint32_t)
{
  std::lock_guard<std::mutex> lock(mutex_);
  SegmenterConfig next = segmenter_->config();
  applyReconfigure(config, &next);
  try
  {
    segmenter_->setConfig(next);
    cloud_period_ = 1.0 / config.background_cloud_rate;
  }
  catch (const std::invalid_argument& e)
  {
    // Refuse the whole change and show the values in force (e.g. initial_sigma below min_sigma).
    ROS_ERROR_STREAM_NAMED(name_, name_ << ": rejected reconfiguration: " << e.what());
    const SegmenterConfig& in_force = segmenter_->config();
    dynamic_reconfigure::Config msg;
    config.__toMessage__(msg);
    for (auto& p : msg.doubles)
      p.value = isSegmenterParam(p.name) ? segmenterParam(in_force, p.name) : p.value;
    for (auto& p : msg.ints)
      p.value = isSegmenterParam(p.name) ? static_cast<int>(segmenterParam(in_force, p.name)) : p.value;
    for (auto& p : msg.bools)
      p.value = isSegmenterParam(p.name) ? segmenterParam(in_force, p.name) != 0.0 : p.value;
    config.__fromMessage__(msg);
  }
}

void BackgroundSegmenterRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (counts_.labelled == 0 && counts_.skipped + counts_.malformed == 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "waiting for frames on " + sub_.getTopic());
    else if (!counts_.last_problem.empty())
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, counts_.last_problem);
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "segmenting");
    stat.add("frames labelled", counts_.labelled);
    stat.add("frames skipped", counts_.skipped);
    stat.add("frames malformed", counts_.malformed);
    stat.add("frames missed (gaps in header.seq)", counts_.missed);
    stat.add("frame sequence restarts", counts_.seq_restarts);
    if (counts_.missed > missed_reported_)
      stat.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN,
                        std::to_string(counts_.missed - missed_reported_) + " frames missed since the last report");
    missed_reported_ = counts_.missed;
    stat.add("points per frame (last)", counts_.last_points);
    stat.addf("foreground share (%)", "%.3f",
              counts_.points ? 100.0 * counts_.foreground / counts_.points : 0.0);
    stat.add("objects (last frame)", counts_.last_objects);
    stat.add("tag filter: dropped (last frame)", counts_.last_tag_dropped);
    stat.add("tag filter: dropped (total)", counts_.tag_dropped);
    stat.add("noise filter: removed (last frame)", counts_.last_noise_removed);
    stat.add("noise filter: removed (total)", counts_.noise_removed);
    stat.addf("visibility (last frame)", "%.3f", counts_.last_visibility);
    stat.add("frames with low visibility", counts_.low_visibility_frames);
    if (counts_.last_visibility < segmenter_->config().noise.visibility_warn)
      stat.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN,
                        "low visibility: " + std::to_string(counts_.last_visibility) + " of clear weather");
    stat.addf("processing time (ms, last frame)", "%.2f", counts_.last_ms);
    stat.addf("model coverage (%)", "%.2f", 100.0 * segmenter_->model().coverage());
    const uint64_t caught = guard_.count();
    stat.add("callback exceptions", caught);
    if (caught > caught_reported_)
      stat.mergeSummary(diagnostic_msgs::DiagnosticStatus::ERROR, "callback failed: " + guard_.last());
    caught_reported_ = caught;
    if (model_path_.empty())
      stat.add("autosave", "off (~model_path empty)");
    else if (autosave_interval_ <= 0.0)
      stat.add("autosave", "off (~autosave_interval 0): saved on shutdown and on ~save_model to " + model_path_);
    else
    {
      std::ostringstream a;
      a << "every " << autosave_interval_ << " s to " << model_path_ << ": " << autosave_.saves << " saved, "
        << autosave_.failures << " failed";
      if (autosave_.saves + autosave_.failures > 0)
        a << ", last " << std::fixed << std::setprecision(0) << (ros::WallTime::now() - autosave_.last_save).toSec()
          << " s ago" << (autosave_.last_error.empty() ? "" : ": " + autosave_.last_error);
      stat.add("autosave", a.str());
      if (!autosave_.last_error.empty())
        stat.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN, "autosave failed: " + autosave_.last_error);
    }
  }
}

bool BackgroundSegmenterRos::saveCb(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
{
  const std::string err = saveModel();
  res.success = err.empty();
  res.message = err.empty() ? "saved to " + model_path_ : err;
  if (!res.success)
    ROS_ERROR_STREAM_NAMED(name_, name_ << ": save_model: " << err);
  return true;
}

bool BackgroundSegmenterRos::resetCb(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
{
  std::lock_guard<std::mutex> lock(mutex_);
  segmenter_->reset();
  res.success = true;
  res.message = "background model reset: every pixel unseen, next frame id accepted";
  ROS_INFO_STREAM_NAMED(name_, name_ << ": " << res.message);
  return true;
}

}  // namespace livox_surveillance
