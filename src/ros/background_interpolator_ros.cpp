// ROS side of the background interpolator: topics, object memory feeding, detections, reconfigure, diagnostics.
#include "livox_surveillance/ros/background_interpolator_ros.h"

#include <chrono>
#include <cmath>
#include <cstring>

#include <tf2_eigen/tf2_eigen.h>

#include "livox_surveillance/point_buffer.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/params.h"

namespace livox_surveillance
{

std::string foregroundPixels(const sensor_msgs::PointCloud2& labeled, const SphericalProjection& proj,
                             std::vector<int32_t>* pixels, std::vector<float>* ranges)
{
  pixels->clear();
  if (ranges)
    ranges->clear();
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
    const float x = readAt<float>(p, o.x), y = readAt<float>(p, o.y), z = readAt<float>(p, o.z);
    if (proj.pointToPixel(x, y, z, &col, &row))
    {
      pixels->push_back(row * proj.width() + col);
      if (ranges)
        ranges->push_back(std::sqrt(x * x + y * y + z * z));
    }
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
  , core_(loadLattice(pnh))
  , updater_(nh, pnh, name)
{
  tf_listener_.reset(new tf2_ros::TransformListener(tf_buffer_, nh_));
  reconfigure_.reset(new dynamic_reconfigure::Server<BackgroundInterpolatorConfig>(config_mutex_, pnh_));
  reconfigure_->setCallback([this](BackgroundInterpolatorConfig& c, uint32_t level) {
    guard_.run("reconfiguration", [&] { configCb(c, level); });
  });

  // The dense model costs the segmenter a pass over the lattice per frame and the labelled cloud a
  // copy of every frame: both are asked for only while someone listens to an output here (lazy,
  // as image_proc does). The object memory therefore learns only while someone listens; it keeps
  // what it learnt (for object_memory s) across listeners.
  auto connect = [this](const ros::SingleSubscriberPublisher&) {
    guard_.run("connection callback", [this] {
      // Its own mutex, not mutex_: a subscriber's shutdown can wait for its running callback, which
      // may be waiting for mutex_.
      std::lock_guard<std::mutex> lock(connect_mutex_);
      const bool want = wanted();
      if (want && !image_sub_)
      {
        image_sub_ = nh_.subscribe("background_image", 1, &BackgroundInterpolatorRos::imageCb, this);
        labeled_sub_ = nh_.subscribe("labeled", 5, &BackgroundInterpolatorRos::labeledCb, this);
      }
      else if (!want && image_sub_)
      {
        image_sub_.shutdown();
        labeled_sub_.shutdown();
        std::lock_guard<std::mutex> data_lock(mutex_);
        image_.reset();
      }
    });
  };
  image_pub_ = nh_.advertise<sensor_msgs::Image>("interpolated/background_image", 1, connect, connect);
  cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("interpolated/background_cloud", 1, connect, connect);
  polygons_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("interpolated/polygons", 1, connect, connect);
  stats_pub_ = nh_.advertise<InterpolatorStats>("interpolated/stats", 5, connect, connect);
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
  InterpolatorSettings next = core_.settings();
  try
  {
    next.config.method = parseFillMethod(c.method);
  }
  catch (const std::invalid_argument& e)
  {
    ROS_ERROR_STREAM_NAMED(name_, name_ << ": rejected reconfiguration: " << e.what());
    c.method = fillMethodName(next.config.method);
  }
  next.config.min_area = c.min_area;
  next.config.margin = c.margin;
  next.config.epsilon = c.epsilon;
  next.config.inpaint_radius = c.inpaint_radius;
  next.config.surface_tolerance = c.surface_tolerance;
  next.config.object_tolerance = c.object_tolerance;
  next.config.extrapolate = c.extrapolate;
  next.config.behind_object = c.behind_object;
  next.object_memory = c.object_memory;
  next.min_hits = c.min_hits;
  next.memory_behind_tolerance = c.memory_behind_tolerance;
  next.detection_timeout = c.detection_timeout;
  const std::string err = core_.configure(next);
  if (!err.empty())
  {
    ROS_ERROR_STREAM_NAMED(name_, name_ << ": rejected reconfiguration: " << err);
    return;
  }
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
    const SphericalProjection& proj = core_.projection();
    if (msg->encoding != "32FC1" || static_cast<int>(msg->width) != proj.width() ||
        static_cast<int>(msg->height) != proj.height())
    {
      cv::Mat unused;
      refuse("a background image on " + nh_.resolveName("background_image") + ": " + rangeImageFromMsg(*msg, proj, &unused));
      return;
    }
    image_ = msg;  // converted (and checked in full) when an update needs it
  });
}

void BackgroundInterpolatorRos::labeledCb(const sensor_msgs::PointCloud2::ConstPtr& msg)
{
  guard_.run("labelled frame callback", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string err = core_.addLabeled(*msg);
    if (!err.empty())
      refuse("a labelled frame on " + nh_.resolveName("labeled") + ": " + err);
  });
}

void BackgroundInterpolatorRos::boxesCb(const PixelBoxArray::ConstPtr& msg)
{
  guard_.run("pixel boxes callback", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    refused_detections_ += core_.addBoxes(*msg, &last_error_);
  });
}

void BackgroundInterpolatorRos::markersCb(const visualization_msgs::MarkerArray::ConstPtr& msg)
{
  guard_.run("marker detections callback", [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    // sensor <- marker frame by tf2 at the marker's stamp (the latest for a zero stamp), without
    // waiting: a callback never blocks on tf2.
    const std::string sensor = core_.frameId();
    auto lookup = [&](const std::string& frame, const ros::Time& stamp, Eigen::Isometry3d* t, std::string* err) {
      try
      {
        *t = tf2::transformToEigen(tf_buffer_.lookupTransform(sensor, frame, stamp, ros::Duration(0.0)));
        return true;
      }
      catch (const tf2::TransformException& e)
      {
        *err = e.what();
        return false;
      }
    };
    const DetectionRefusals r = core_.addMarkers(*msg, lookup);
    refused_detections_ += r.refused;
    if (!r.last.empty())
      last_error_ = r.last;
    if (r.untransformed)
    {
      untransformed_detections_ += r.untransformed;
      ROS_WARN_STREAM_THROTTLE_NAMED(5.0, name_, name_ << ": " << r.untransformed
                                                       << " cube detection(s) skipped: " << r.last);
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
  InterpolatorWants wants;
  wants.image = image_pub_.getNumSubscribers() > 0;
  wants.cloud = cloud_pub_.getNumSubscribers() > 0;
  wants.polygons = polygons_pub_.getNumSubscribers() > 0;
  wants.stats = stats_pub_.getNumSubscribers() > 0;
  InterpolatorOutputs out;
  const std::string err = core_.update(*image_, wants, &out);
  if (!err.empty())
  {
    refuse("a background image: " + err);
    image_.reset();
    return;
  }
  for (const std::string& w : out.result.warnings)
    ROS_WARN_STREAM_THROTTLE_NAMED(10.0, name_, name_ << ": " << w);
  // Shared pointers, never touched after publishing.
  if (out.image)
    image_pub_.publish(sensor_msgs::ImageConstPtr(out.image));
  if (out.cloud)
    cloud_pub_.publish(sensor_msgs::PointCloud2ConstPtr(out.cloud));
  if (out.polygons)
    polygons_pub_.publish(visualization_msgs::MarkerArrayConstPtr(out.polygons));
  if (out.stats)
    stats_pub_.publish(InterpolatorStatsConstPtr(out.stats));
  ++updates_;
  out.result.image.release();
  out.result.removed.release();
  out.image.reset(), out.cloud.reset(), out.polygons.reset(), out.stats.reset();
  last_ = std::move(out);
}

void BackgroundInterpolatorRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const uint64_t caught = guard_.count();
  if (caught > caught_reported_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "callback failed: " + guard_.last());
  else if (!last_error_.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "refused input: " + last_error_);
  else if (!last_.result.warnings.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, last_.result.warnings.front());
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, updates_ ? "interpolating" : "waiting for listeners or input");
  stat.add("method", fillMethodName(core_.settings().config.method));
  stat.add("updates", updates_);
  stat.add("holes (polygons, last update)", last_.result.polygons.size());
  stat.add("removed pixels (last update)", last_.result.removed_pixels);
  stat.add("filled pixels (last update)", last_.result.filled_pixels);
  stat.add("left as no return (last update)", last_.result.no_return_pixels);
  stat.add("noise contours dropped (last update)", last_.result.dropped_contours);
  stat.add("update time ms (last)", last_.ms);
  stat.add("refused messages", refused_);
  stat.add("refused detections", refused_detections_);
  stat.add("detections skipped (no transform)", untransformed_detections_);
  stat.add("callback exceptions", caught);
  caught_reported_ = caught;
  last_error_.clear();
}

}  // namespace livox_surveillance
