// ROS side of the background interpolator: topics, object memory feeding, detections, reconfigure, diagnostics.
#include "livox_surveillance/ros/background_interpolator_ros.h"

#include <chrono>
#include <cmath>
#include <cstring>

#include "livox_surveillance/point_buffer.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/params.h"

namespace livox_surveillance
{

std::string foregroundPixels(const sensor_msgs::PointCloud2& labeled, const SphericalProjection& proj,
                             std::vector<int32_t>* pixels)
{
  pixels->clear();
  const CloudShape shape = shapeOf(labeled);
  std::string err = validateCloud(shape);
  if (!err.empty())
    return err;
  const int li = shape.layout.find("label");
  if (li < 0)
    return "no 'label' field (expects the segmenter's labelled cloud)";
  const PointField& lf = shape.layout.fields[li];
  if (lf.datatype != kUint8)
    return "field 'label' is " + fieldTypeName(lf.datatype) + ", expected UINT8";
  std::vector<uint8_t> scratch;
  const uint8_t* data = packedPoints(labeled, &scratch);
  const XyzOffsets o = xyzOffsets(shape.layout);
  const size_t n = static_cast<size_t>(shape.width) * shape.height;
  for (size_t i = 0; i < n; ++i)
  {
    const uint8_t* p = data + i * shape.layout.point_step;
    if (p[lf.offset] != 1)
      continue;
    int col, row;
    if (proj.pointToPixel(readAt<float>(p, o.x), readAt<float>(p, o.y), readAt<float>(p, o.z), &col, &row))
      pixels->push_back(row * proj.width() + col);
  }
  return "";
}

std::string rangeImageFromMsg(const sensor_msgs::Image& msg, const SphericalProjection& proj, cv::Mat* out)
{
  if (msg.encoding != "32FC1")
    return "encoding '" + msg.encoding + "', expected 32FC1";
  if (static_cast<int>(msg.width) != proj.width() || static_cast<int>(msg.height) != proj.height())
    return "image is " + std::to_string(msg.width) + " x " + std::to_string(msg.height) + ", the lattice " +
           std::to_string(proj.width()) + " x " + std::to_string(proj.height());
  if (msg.is_bigendian)
    return "big-endian image data";
  const size_t row_bytes = static_cast<size_t>(msg.width) * sizeof(float);
  if (msg.step < row_bytes || msg.data.size() < static_cast<size_t>(msg.step) * msg.height)
    return "step " + std::to_string(msg.step) + " and " + std::to_string(msg.data.size()) +
           " data bytes do not hold the image";
  out->create(proj.height(), proj.width(), CV_32FC1);
  for (int y = 0; y < proj.height(); ++y)
    std::memcpy(out->ptr<float>(y), msg.data.data() + static_cast<size_t>(y) * msg.step, row_bytes);
  return "";
}

sensor_msgs::PointCloud2Ptr rangeImageCloud(const cv::Mat& range, const SphericalProjection& proj,
                                            const std_msgs::Header& header)
{
  PointBuffer b;
  b.layout.append("x", kFloat32);
  b.layout.append("y", kFloat32);
  b.layout.append("z", kFloat32);
  b.data.reserve(range.total() * b.layout.point_step);
  for (int y = 0; y < range.rows; ++y)
    for (int x = 0; x < range.cols; ++x)
    {
      const float r = range.at<float>(y, x);
      if (!isReturn(r))
        continue;
      const Eigen::Vector3f p = (proj.pixelDirection(x, y) * r).cast<float>();
      const size_t at = b.data.size();
      b.data.resize(at + b.layout.point_step);
      std::memcpy(b.data.data() + at, p.data(), 3 * sizeof(float));
    }
  return toCloudMsg(std::move(b), header);
}

visualization_msgs::MarkerArrayPtr polygonMarkers(const std::vector<ObjectPolygon>& polygons,
                                                  const SphericalProjection& proj, const std_msgs::Header& header)
{
  visualization_msgs::MarkerArrayPtr out(new visualization_msgs::MarkerArray);
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.ns = "interpolated_polygons";
  clear.action = visualization_msgs::Marker::DELETEALL;
  out->markers.push_back(clear);
  int id = 0;
  for (const ObjectPolygon& poly : polygons)
  {
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = "interpolated_polygons";
    m.id = id++;
    m.type = visualization_msgs::Marker::LINE_STRIP;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = 0.05;
    m.color.r = 1.0, m.color.g = 0.2, m.color.b = 0.8, m.color.a = 1.0;
    const double r = std::isfinite(poly.range) ? poly.range : 10.0;
    for (size_t i = 0; i <= poly.points.size(); ++i)
    {
      const cv::Point& v = poly.points[i % poly.points.size()];
      const Eigen::Vector3d d = proj.pixelDirection(v.x, v.y) * r;
      geometry_msgs::Point p;
      p.x = d.x(), p.y = d.y(), p.z = d.z();
      m.points.push_back(p);
    }
    if (!poly.points.empty())
      out->markers.push_back(m);
  }
  return out;
}

BackgroundInterpolatorRos::BackgroundInterpolatorRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(nh)
  , pnh_(pnh)
  , name_(name)
  , guard_(name)
  , projection_(loadLattice(pnh))
  , memory_(projection_.width(), projection_.height())
  , detections_(cv::Mat::zeros(projection_.height(), projection_.width(), CV_8UC1))
  , updater_(nh, pnh, name)
{
  reconfigure_.reset(new dynamic_reconfigure::Server<BackgroundInterpolatorConfig>(config_mutex_, pnh_));
  reconfigure_->setCallback([this](BackgroundInterpolatorConfig& c, uint32_t level) {
    guard_.run("reconfiguration", [&] { configCb(c, level); });
  });

  // The dense model costs the segmenter a pass over the lattice per frame: it is asked for only
  // while someone listens to an output here. The labelled frames feed the object memory always.
  auto connect = [this](const ros::SingleSubscriberPublisher&) {
    guard_.run("connection callback", [this] {
      std::lock_guard<std::mutex> lock(mutex_);
      const bool want = wanted();
      if (want && !image_sub_)
        image_sub_ = nh_.subscribe("background_image", 1, &BackgroundInterpolatorRos::imageCb, this);
      else if (!want && image_sub_)
        image_sub_.shutdown(), image_.reset();
    });
  };
  image_pub_ = nh_.advertise<sensor_msgs::Image>("interpolated/background_image", 1, connect, connect);
  cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("interpolated/background_cloud", 1, connect, connect);
  polygons_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("interpolated/polygons", 1, connect, connect);
  stats_pub_ = nh_.advertise<InterpolatorStats>("interpolated/stats", 5, connect, connect);
  labeled_sub_ = nh_.subscribe("labeled", 5, &BackgroundInterpolatorRos::labeledCb, this);
  boxes_sub_ = nh_.subscribe("detections/boxes", 5, &BackgroundInterpolatorRos::boxesCb, this);
  markers_sub_ = nh_.subscribe("detections/markers", 5, &BackgroundInterpolatorRos::markersCb, this);

  updater_.setHardwareID("livox");
  updater_.add("background interpolator", this, &BackgroundInterpolatorRos::diagnose);
  diag_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) {
    guard_.run("diagnostics", [this] { updater_.update(); });
  });
  timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / publish_rate_), [this](const ros::WallTimerEvent&) {
    guard_.run("update timer", [this] { update(); });
  });
}

void BackgroundInterpolatorRos::configCb(BackgroundInterpolatorConfig& c, uint32_t)
{
  std::lock_guard<std::mutex> lock(mutex_);
  InterpolationConfig next = config_;
  try
  {
    next.method = parseFillMethod(c.method);
  }
  catch (const std::invalid_argument& e)
  {
    ROS_ERROR_STREAM_NAMED(name_, name_ << ": rejected reconfiguration: " << e.what());
    c.method = fillMethodName(config_.method);
  }
  next.min_area = c.min_area;
  next.margin = c.margin;
  next.epsilon = c.epsilon;
  next.inpaint_radius = c.inpaint_radius;
  next.surface_tolerance = c.surface_tolerance;
  next.object_tolerance = c.object_tolerance;
  next.extrapolate = c.extrapolate;
  next.behind_object = c.behind_object;
  const std::string err = next.validate();
  if (!err.empty())
  {
    ROS_ERROR_STREAM_NAMED(name_, name_ << ": rejected reconfiguration: " << err);
    return;
  }
  config_ = next;
  object_memory_ = c.object_memory;
  memory_.setMemory(object_memory_);
  min_hits_ = c.min_hits;
  detection_timeout_ = c.detection_timeout;
  if (c.publish_rate != publish_rate_)
  {
    publish_rate_ = c.publish_rate;
    if (timer_.isValid())
      timer_.setPeriod(ros::WallDuration(1.0 / publish_rate_));
  }
}

void BackgroundInterpolatorRos::refuse(const std::string& what)
{
  ++refused_;
  last_error_ = what;
  ROS_WARN_STREAM_THROTTLE_NAMED(1.0, name_, name_ << ": refused " << what);
}

void BackgroundInterpolatorRos::imageCb(const sensor_msgs::Image::ConstPtr& msg)
{
  guard_.run("background image callback", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    if (msg->encoding != "32FC1" || static_cast<int>(msg->width) != projection_.width() ||
        static_cast<int>(msg->height) != projection_.height())
    {
      cv::Mat unused;
      refuse("a background image on " + image_sub_.getTopic() + ": " + rangeImageFromMsg(*msg, projection_, &unused));
      return;
    }
    image_ = msg;  // converted (and checked in full) when an update needs it
  });
}

void BackgroundInterpolatorRos::labeledCb(const sensor_msgs::PointCloud2::ConstPtr& msg)
{
  guard_.run("labelled frame callback", [&] {
    std::vector<int32_t> pixels;
    const std::string err = foregroundPixels(*msg, projection_, &pixels);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!err.empty())
    {
      refuse("a labelled frame on " + labeled_sub_.getTopic() + ": " + err);
      return;
    }
    last_time_ = msg->header.stamp.toSec();
    if (!msg->header.frame_id.empty())
      frame_id_ = msg->header.frame_id;
    memory_.add(pixels, last_time_);
  });
}

void BackgroundInterpolatorRos::boxesCb(const PixelBoxArray::ConstPtr& msg)
{
  guard_.run("pixel boxes callback", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    if (last_time_ - detections_time_ > detection_timeout_)
      detections_.setTo(0);
    detections_time_ = last_time_;
    for (const PixelBox& b : msg->boxes)
    {
      const std::string why = paintPixelBox(LatticeBox{b.x, b.y, b.width, b.height}, &detections_);
      if (!why.empty())
        ++refused_detections_, last_error_ = "pixel box: " + why;
    }
  });
}

void BackgroundInterpolatorRos::markersCb(const visualization_msgs::MarkerArray::ConstPtr& msg)
{
  guard_.run("marker detections callback", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    if (last_time_ - detections_time_ > detection_timeout_)
      detections_.setTo(0);
    detections_time_ = last_time_;
    for (const visualization_msgs::Marker& m : msg->markers)
    {
      if (m.type != visualization_msgs::Marker::CUBE || m.action != visualization_msgs::Marker::ADD)
        continue;
      if (!m.header.frame_id.empty() && m.header.frame_id != frame_id_)
      {
        ++refused_detections_, last_error_ = "cube marker in frame '" + m.header.frame_id + "', expected '" +
                                             frame_id_ + "' (the sensor frame)";
        continue;
      }
      const double c[3] = {m.pose.position.x, m.pose.position.y, m.pose.position.z};
      const double s[3] = {m.scale.x, m.scale.y, m.scale.z};
      const double q[4] = {m.pose.orientation.w, m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z};
      const std::string why = paintBox3d(projection_, c, s, q, &detections_);
      if (!why.empty())
        ++refused_detections_, last_error_ = why;
    }
  });
}

bool BackgroundInterpolatorRos::wanted() const
{
  return image_pub_.getNumSubscribers() + cloud_pub_.getNumSubscribers() + polygons_pub_.getNumSubscribers() +
             stats_pub_.getNumSubscribers() > 0;
}

void BackgroundInterpolatorRos::update()
{
  if (!wanted())
    return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!image_)
    return;
  cv::Mat range;
  const std::string err = rangeImageFromMsg(*image_, projection_, &range);
  if (!err.empty())
  {
    refuse("a background image: " + err);
    image_.reset();
    return;
  }
  cv::Mat mask = memory_.mask(last_time_, min_hits_);
  if (last_time_ - detections_time_ <= detection_timeout_)
    mask |= detections_;
  const auto t0 = std::chrono::steady_clock::now();
  InterpolationResult r = interpolateBackground(range, mask, projection_, config_);
  last_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  for (const std::string& w : r.warnings)
    ROS_WARN_STREAM_THROTTLE_NAMED(10.0, name_, name_ << ": " << w);
  std_msgs::Header header = image_->header;
  if (header.frame_id.empty())
    header.frame_id = frame_id_;
  if (image_pub_.getNumSubscribers() > 0 && !r.image.empty())
    image_pub_.publish(sensor_msgs::ImageConstPtr(toImageMsg(r.image, header)));
  if (cloud_pub_.getNumSubscribers() > 0 && !r.image.empty())
    cloud_pub_.publish(sensor_msgs::PointCloud2ConstPtr(rangeImageCloud(r.image, projection_, header)));
  if (polygons_pub_.getNumSubscribers() > 0)
    polygons_pub_.publish(visualization_msgs::MarkerArrayConstPtr(polygonMarkers(r.polygons, projection_, header)));
  if (stats_pub_.getNumSubscribers() > 0)
  {
    InterpolatorStatsPtr st(new InterpolatorStats);
    st->header = header;
    st->method = fillMethodName(config_.method);
    st->holes = static_cast<uint32_t>(r.polygons.size());
    st->dropped_contours = static_cast<uint32_t>(r.dropped_contours);
    st->removed_pixels = static_cast<uint32_t>(r.removed_pixels);
    st->filled_pixels = static_cast<uint32_t>(r.filled_pixels);
    st->no_return_pixels = static_cast<uint32_t>(r.no_return_pixels);
    st->processing_time_ms = static_cast<float>(last_ms_);
    stats_pub_.publish(InterpolatorStatsConstPtr(st));
  }
  ++updates_;
  r.image.release();
  last_ = std::move(r);
}

void BackgroundInterpolatorRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const uint64_t caught = guard_.count();
  if (caught > caught_reported_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "callback failed: " + guard_.last());
  else if (!last_error_.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "refused input: " + last_error_);
  else if (!last_.warnings.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, last_.warnings.front());
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, updates_ ? "interpolating" : "waiting for listeners or input");
  stat.add("method", fillMethodName(config_.method));
  stat.add("updates", updates_);
  stat.add("holes (polygons, last update)", last_.polygons.size());
  stat.add("removed pixels (last update)", last_.removed_pixels);
  stat.add("filled pixels (last update)", last_.filled_pixels);
  stat.add("left as no return (last update)", last_.no_return_pixels);
  stat.add("noise contours dropped (last update)", last_.dropped_contours);
  stat.add("update time ms (last)", last_ms_);
  stat.add("refused messages", refused_);
  stat.add("refused detections", refused_detections_);
  stat.add("callback exceptions", caught);
  caught_reported_ = caught;
  last_error_.clear();
}

}  // namespace livox_surveillance
