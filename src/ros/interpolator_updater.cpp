// The background interpolator's message-level state (object memory, detections, update), shared by the nodelet and process_bag.
#include "livox_surveillance/ros/interpolator_updater.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include <yaml-cpp/yaml.h>

#include "livox_surveillance/param_file.h"
#include "livox_surveillance/ros/conversions.h"

namespace livox_surveillance
{

InterpolatorUpdater::InterpolatorUpdater(const LatticeSpec& lattice)
  : projection_(lattice)
  , memory_(projection_.width(), projection_.height())
  , detections_(cv::Mat::zeros(projection_.height(), projection_.width(), CV_8UC1))
{
  memory_.setMemory(settings_.object_memory);
}

std::string InterpolatorUpdater::configure(const InterpolatorSettings& s)
{
  std::string err = s.config.validate();
  if (err.empty() && !(s.object_memory >= 0.0 && s.object_memory <= 86400.0))
    err = "object_memory must be in [0, 86400] s (got " + std::to_string(s.object_memory) + ")";
  if (err.empty() && !(s.min_hits >= 1 && s.min_hits <= 65535))
    err = "min_hits must be in [1, 65535] (got " + std::to_string(s.min_hits) + ")";
  if (err.empty() && !(s.memory_behind_tolerance >= 0.0 && s.memory_behind_tolerance <= 100.0))
    err = "memory_behind_tolerance must be in [0, 100] m (got " + std::to_string(s.memory_behind_tolerance) + ")";
  if (err.empty() && !(s.detection_timeout >= 0.0 && s.detection_timeout <= 86400.0))
    err = "detection_timeout must be in [0, 86400] s (got " + std::to_string(s.detection_timeout) + ")";
  if (!err.empty())
    return err;
  settings_ = s;
  memory_.setMemory(s.object_memory);
  return "";
}

std::string InterpolatorUpdater::addLabeled(const sensor_msgs::PointCloud2& msg)
{
  std::vector<int32_t> pixels;
  std::vector<float> ranges;
  const std::string err = foregroundPixels(msg, projection_, &pixels, &ranges);
  if (!err.empty())
    return err;
  last_time_ = msg.header.stamp.toSec();
  if (!msg.header.frame_id.empty())
    frame_id_ = msg.header.frame_id;
  memory_.add(pixels, ranges, last_time_);
  return "";
}

void InterpolatorUpdater::startDetections()
{
  if (last_time_ - detections_time_ > settings_.detection_timeout)
    detections_.setTo(0);
  detections_time_ = last_time_;
}

size_t InterpolatorUpdater::addBoxes(const PixelBoxArray& msg, std::string* why)
{
  startDetections();
  size_t refused = 0;
  for (const PixelBox& b : msg.boxes)
  {
    const std::string w = paintPixelBox(LatticeBox{b.x, b.y, b.width, b.height}, &detections_);
    if (!w.empty())
    {
      ++refused;
      if (why)
        *why = "pixel box: " + w;
    }
  }
  return refused;
}

DetectionRefusals InterpolatorUpdater::addMarkers(const visualization_msgs::MarkerArray& msg,
                                                  const TransformLookup& lookup)
{
  startDetections();
  DetectionRefusals out;
  // sensor <- marker frame, looked up once per frame of this message.
  std::map<std::string, std::pair<bool, Eigen::Isometry3d>> to_sensor;
  for (const visualization_msgs::Marker& m : msg.markers)
  {
    if (m.type != visualization_msgs::Marker::CUBE || m.action != visualization_msgs::Marker::ADD)
      continue;
    Eigen::Vector3d c(m.pose.position.x, m.pose.position.y, m.pose.position.z);
    Eigen::Quaterniond q(m.pose.orientation.w, m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z);
    if (!m.header.frame_id.empty() && m.header.frame_id != frame_id_)
    {
      auto it = to_sensor.find(m.header.frame_id);
      if (it == to_sensor.end())
      {
        std::pair<bool, Eigen::Isometry3d> t(false, Eigen::Isometry3d::Identity());
        std::string err;
        t.first = lookup && lookup(m.header.frame_id, m.header.stamp, &t.second, &err);
        if (!t.first)
          out.last = "no transform from '" + m.header.frame_id + "' into the sensor frame '" + frame_id_ + "'" +
                     (err.empty() ? std::string() : ": " + err);
        it = to_sensor.emplace(m.header.frame_id, t).first;
      }
      if (!it->second.first)
      {
        ++out.untransformed;
        continue;
      }
      // NaN/Inf stay NaN/Inf through the transform and are refused by paintBox3d below.
      c = it->second.second * c;
      if (q.norm() > 1e-6)
        q = Eigen::Quaterniond(it->second.second.rotation()) * q.normalized();
    }
    const double cc[3] = {c.x(), c.y(), c.z()};
    const double s[3] = {m.scale.x, m.scale.y, m.scale.z};
    const double qq[4] = {q.w(), q.x(), q.y(), q.z()};
    const std::string why = paintBox3d(projection_, cc, s, qq, &detections_);
    if (!why.empty())
      ++out.refused, out.last = why;
  }
  return out;
}

std::string InterpolatorUpdater::update(const sensor_msgs::Image& background, const InterpolatorWants& wants,
                                        InterpolatorOutputs* out)
{
  cv::Mat range;
  const std::string err = rangeImageFromMsg(background, projection_, &range);
  if (!err.empty())
    return err;
  // What the model shows behind a remembered object is the background seen again: not removed.
  cv::Mat mask = memory_.mask(last_time_, settings_.min_hits, range, settings_.memory_behind_tolerance);
  if (last_time_ - detections_time_ <= settings_.detection_timeout)
    mask |= detections_;
  const auto t0 = std::chrono::steady_clock::now();
  out->result = interpolateBackground(range, mask, projection_, settings_.config);
  out->ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const InterpolationResult& r = out->result;
  std_msgs::Header header = background.header;
  if (header.frame_id.empty())
    header.frame_id = frame_id_;
  out->image.reset();
  out->cloud.reset();
  out->polygons.reset();
  out->stats.reset();
  if (wants.image && !r.image.empty())
    out->image = toImageMsg(r.image, header);
  if (wants.cloud && !r.image.empty())
    out->cloud = rangeImageCloud(r.image, projection_, header);
  if (wants.polygons)
    out->polygons = polygonMarkers(r.polygons, projection_, header);
  if (wants.stats)
  {
    out->stats.reset(new InterpolatorStats);
    out->stats->header = header;
    out->stats->method = fillMethodName(settings_.config.method);
    out->stats->holes = static_cast<uint32_t>(r.polygons.size());
    out->stats->dropped_contours = static_cast<uint32_t>(r.dropped_contours);
    out->stats->removed_pixels = static_cast<uint32_t>(r.removed_pixels);
    out->stats->filled_pixels = static_cast<uint32_t>(r.filled_pixels);
    out->stats->no_return_pixels = static_cast<uint32_t>(r.no_return_pixels);
    out->stats->processing_time_ms = static_cast<float>(out->ms);
  }
  return "";
}

InterpolatorSettings loadInterpolatorSettingsYaml(const std::string& path, double* publish_rate)
{
  InterpolatorSettings s;
  const std::map<std::string, YAML::Node> kv = loadParamFile(path);
  const std::vector<std::string> core = interpolationParamNames();
  for (const auto& e : kv)
  {
    try
    {
      if (!e.second.IsScalar())
        continue;  // another nodelet's key; the pipeline's loader checks those
      const std::string v = e.second.as<std::string>();
      auto number = [&] {
        double d = 0.0;
        if (!parseFinite(v, &d))
          throw std::invalid_argument("'" + v + "' is not a finite number");
        return d;
      };
      if (std::find(core.begin(), core.end(), e.first) != core.end())
        setInterpolationParam(&s.config, e.first, v);
      else if (e.first == "object_memory")
        s.object_memory = number();
      else if (e.first == "detection_timeout")
        s.detection_timeout = number();
      else if (e.first == "memory_behind_tolerance")
        s.memory_behind_tolerance = number();
      else if (e.first == "min_hits")
      {
        const double h = number();
        if (h != std::floor(h) || h < 1 || h > 65535)
          throw std::invalid_argument("'" + v + "' is not an integer in [1, 65535]");
        s.min_hits = static_cast<int>(h);
      }
      else if (e.first == "publish_rate" && publish_rate)
      {
        *publish_rate = number();
        if (!(*publish_rate >= 0.01 && *publish_rate <= 30.0))
          throw std::invalid_argument("publish_rate must be in [0.01, 30] Hz (got " + v + ")");
      }
    }
    catch (const std::exception& ex)
    {
      throw std::invalid_argument("parameter file " + path + ", key '" + e.first + "': " + ex.what());
    }
  }
  InterpolatorUpdater probe(makeLattice("probe", 10, 10, 4, 4));
  const std::string err = probe.configure(s);
  if (!err.empty())
    throw std::invalid_argument("parameter file " + path + ": " + err);
  return s;
}

}  // namespace livox_surveillance
