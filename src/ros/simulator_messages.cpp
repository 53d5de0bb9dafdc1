// Building driver-compatible messages (CustomMsg, PointCloud2, ground truth, markers, TF) from simulated points.
#include "livox_surveillance/ros/simulator_messages.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <ros/package.h>
#include <tf2_eigen/tf2_eigen.h>

#include "livox_surveillance/ros/conversions.h"

namespace livox_surveillance
{
namespace
{
bool fileExists(const std::string& path)
{
  std::ifstream f(path);
  return f.good();
}

void addField(sensor_msgs::PointCloud2* msg, const std::string& name, uint32_t offset, uint8_t type)
{
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  msg->fields.push_back(f);
}
}  // namespace

std::string SimulationSpec::validate() const
{
  std::ostringstream err;
  if (format != "custom" && format != "pointcloud2")
    err << "format must be 'custom' or 'pointcloud2', got '" << format << "'";
  else if (!std::isfinite(publish_freq) || publish_freq < 0.5 || publish_freq > 1000.0)
    err << "publish_freq must be in [0.5, 1000] Hz, got " << publish_freq;
  else if (frame_id.empty() || world_frame.empty() || frame_id == world_frame)
    err << "frame_id and world_frame must be non-empty and different";
  else if (start_ns < 0)
    err << "start time must not be negative";
  else
    err << options.validate();
  if (err.tellp() == 0)
    err << weather.validate();
  return err.str();
}

std::string resolveScenePath(const std::string& scene)
{
  if (scene.find('/') != std::string::npos || (scene.size() > 5 && scene.substr(scene.size() - 5) == ".yaml"))
  {
    if (!fileExists(scene))
      throw SceneError(scene + ": cannot read the scene file (missing or unreadable)");
    return scene;
  }
  const std::string dir = ros::package::getPath("livox_surveillance");
  const std::string path = dir + "/scenes/" + scene + ".yaml";
  if (dir.empty() || !fileExists(path))
    throw SceneError("unknown scene '" + scene + "': no file " + path +
                     " (give a shipped scene name such as courtyard or city_center, or a path to a .yaml file)");
  return path;
}

std::unique_ptr<Simulator> makeSimulator(const SimulationSpec& spec)
{
  const std::string err = spec.validate();
  if (!err.empty())
    throw std::invalid_argument(err);
  Scene scene = loadScene(resolveScenePath(spec.scene));
  spec.weather.apply(&scene.weather, scene.sensorPose().translation(), scene.sensorPose().linear().col(0));
  ScanSource scan = ScanSource::fromModel(RosetteModel::avia());
  if (!spec.scan_pattern.empty())
    scan = ScanSource::fromTable(loadScanPattern(spec.scan_pattern, sensorPointRate(scene.sensor)),
                                 sensorBeams(scene.sensor));
  else if (scene.sensor != "avia")
    throw std::invalid_argument("scene " + scene.source + " uses a " + scene.sensor +
                                ": the built-in rosette models only the avia; give its scan-pattern table");
  return std::unique_ptr<Simulator>(new Simulator(std::move(scene), std::move(scan), spec.options));
}

PacketSchedule::PacketSchedule(const Simulator& sim, double publish_freq, int64_t start_ns)
  : sim_(sim), period_ns_(1e9 / publish_freq), start_ns_(start_ns)
{
}

uint64_t PacketSchedule::firstPoint(uint64_t packet) const
{
  return sim_.firstIndexAt(static_cast<int64_t>(std::llround(static_cast<double>(packet) * period_ns_)));
}

int64_t PacketSchedule::endNs(uint64_t packet) const
{
  return static_cast<int64_t>(std::llround(static_cast<double>(packet + 1) * period_ns_));
}

CustomMsgPtr toCustomMsg(const std::vector<SimPoint>& points, const Simulator& sim, uint64_t first_point,
                         int64_t start_ns, const std::string& frame_id)
{
  CustomMsgPtr msg(new CustomMsg);
  const int64_t base = start_ns + sim.pointTimeNs(first_point);
  msg->header.stamp = fromNs(base);
  msg->header.frame_id = frame_id;
  msg->timebase = static_cast<uint64_t>(base);
  msg->point_num = static_cast<uint32_t>(points.size());
  msg->lidar_id = 0;
  msg->points.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i)
  {
    const SimPoint& s = points[i];
    CustomPoint& p = msg->points[i];
    p.offset_time = static_cast<uint32_t>(start_ns + sim.pointTimeNs(first_point + i) - base);
    p.x = s.x;
    p.y = s.y;
    p.z = s.z;
    p.reflectivity = s.reflectivity;
    p.tag = s.tag;
    p.line = s.line;
  }
  return msg;
}

sensor_msgs::PointCloud2Ptr toGroundTruthMsg(const std::vector<SimPoint>& points, const std_msgs::Header& header)
{
  sensor_msgs::PointCloud2Ptr msg(new sensor_msgs::PointCloud2);
  msg->header = header;
  addField(msg.get(), "gt_label", 0, sensor_msgs::PointField::UINT8);
  addField(msg.get(), "gt_instance", 2, sensor_msgs::PointField::UINT16);
  msg->point_step = 4;
  msg->height = 1;
  msg->width = static_cast<uint32_t>(points.size());
  msg->row_step = msg->width * msg->point_step;
  msg->is_bigendian = false;
  msg->is_dense = true;
  msg->data.assign(msg->row_step, 0);
  uint8_t* d = msg->data.data();
  for (const SimPoint& p : points)
  {
    d[0] = p.label;
    writeAt<uint16_t>(d, 2, p.instance);
    d += 4;
  }
  return msg;
}

sensor_msgs::PointCloud2Ptr toLidarCloudMsg(const std::vector<SimPoint>& points, const Simulator& sim,
                                            uint64_t first_point, int64_t start_ns, const std::string& frame_id)
{
  sensor_msgs::PointCloud2Ptr msg(new sensor_msgs::PointCloud2);
  const int64_t base = start_ns + sim.pointTimeNs(first_point);
  msg->header.stamp = fromNs(base);
  msg->header.frame_id = frame_id;
  // The driver's own PointCloud2 fields first (livox_ros_driver xfer_format 0), then the time
  // the driver's PointCloud2 lacks (so frames are cut by point time, not packet stamp) and the
  // ground truth.
  addField(msg.get(), "x", 0, sensor_msgs::PointField::FLOAT32);
  addField(msg.get(), "y", 4, sensor_msgs::PointField::FLOAT32);
  addField(msg.get(), "z", 8, sensor_msgs::PointField::FLOAT32);
  addField(msg.get(), "intensity", 12, sensor_msgs::PointField::FLOAT32);
  addField(msg.get(), "tag", 16, sensor_msgs::PointField::UINT8);
  addField(msg.get(), "line", 17, sensor_msgs::PointField::UINT8);
  addField(msg.get(), "gt_label", 18, sensor_msgs::PointField::UINT8);
  addField(msg.get(), "gt_instance", 20, sensor_msgs::PointField::UINT16);
  addField(msg.get(), "offset_time", 24, sensor_msgs::PointField::UINT32);
  msg->point_step = 28;
  msg->height = 1;
  msg->width = static_cast<uint32_t>(points.size());
  msg->row_step = msg->width * msg->point_step;
  msg->is_bigendian = false;
  msg->is_dense = true;  // no-returns are (0,0,0), finite, as the driver sends them
  msg->data.assign(msg->row_step, 0);
  uint8_t* d = msg->data.data();
  for (size_t i = 0; i < points.size(); ++i, d += 28)
  {
    const SimPoint& p = points[i];
    writeAt<float>(d, 0, p.x);
    writeAt<float>(d, 4, p.y);
    writeAt<float>(d, 8, p.z);
    writeAt<float>(d, 12, static_cast<float>(p.reflectivity));
    d[16] = p.tag;
    d[17] = p.line;
    d[18] = p.label;
    writeAt<uint16_t>(d, 20, p.instance);
    writeAt<uint32_t>(d, 24, static_cast<uint32_t>(start_ns + sim.pointTimeNs(first_point + i) - base));
  }
  return msg;
}

visualization_msgs::MarkerArrayPtr toObjectMarkers(const Simulator& sim, double scene_time, int64_t stamp_ns,
                                                   const std::string& world_frame)
{
  visualization_msgs::MarkerArrayPtr out(new visualization_msgs::MarkerArray);
  const std::vector<ObjectPose> poses = sim.poses(scene_time);
  for (size_t i = 0; i < poses.size(); ++i)
  {
    const SceneObject& o = sim.scene().objects[i];
    if (!o.dynamic)
      continue;
    // The axis-aligned box of the parts in the object's frame, placed at the true pose.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (const Part& p : o.parts)
    {
      const double r = p.shape == Shape::kBox ? 0.0 : p.boundingRadius();
      const Eigen::Vector3d half = p.shape == Shape::kBox ? Eigen::Vector3d(0.5 * p.size) : Eigen::Vector3d::Constant(r);
      lo = lo.cwiseMin(p.offset - half);
      hi = hi.cwiseMax(p.offset + half);
    }
    const Eigen::Isometry3d T = poses[i].transform(o) * Eigen::Translation3d(0.5 * (lo + hi));
    visualization_msgs::Marker m;
    m.header.stamp = fromNs(stamp_ns);
    m.header.frame_id = world_frame;
    m.ns = o.name;
    m.id = o.instance;
    m.type = visualization_msgs::Marker::CUBE;
    m.action = visualization_msgs::Marker::ADD;
    m.pose = tf2::toMsg(T);
    m.scale.x = hi.x() - lo.x();
    m.scale.y = hi.y() - lo.y();
    m.scale.z = hi.z() - lo.z();
    m.color.r = 1.0f;  // orange while moving, yellow while standing
    m.color.g = poses[i].moving ? 0.3f : 0.8f;
    m.color.b = 0.1f;
    m.color.a = 0.35f;
    m.lifetime = ros::Duration(0.5);
    out->markers.push_back(m);
  }
  return out;
}

geometry_msgs::TransformStamped sensorTransform(const Simulator& sim, int64_t stamp_ns, const std::string& world_frame,
                                                const std::string& frame_id)
{
  geometry_msgs::TransformStamped t = tf2::eigenToTransform(sim.scene().sensorPose());
  t.header.stamp = fromNs(stamp_ns);
  t.header.frame_id = world_frame;
  t.child_frame_id = frame_id;
  return t;
}

}  // namespace livox_surveillance
