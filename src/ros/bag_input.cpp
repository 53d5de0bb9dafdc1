// Lidar packet reading from rosbags, accepting every Livox driver's CustomMsg type name.
#include "livox_surveillance/ros/bag_input.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <stdexcept>

#include <ros/message_traits.h>

#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/serialized_check.h"

namespace livox_surveillance
{

bool isLivoxCustomType(const std::string& t)
{
  return t == "livox_ros_driver/CustomMsg" || t == "livox_ros_driver2/CustomMsg" || t == "livox_surveillance/CustomMsg";
}

LidarBagReader::LidarBagReader(const std::string& path, const std::string& topic)
{
  try
  {
    bag_.open(path, rosbag::bagmode::Read);
  }
  catch (const rosbag::BagException& e)
  {
    throw std::runtime_error(path + ": cannot open bag: " + e.what());
  }
  const std::string cloud_md5 = ros::message_traits::MD5Sum<sensor_msgs::PointCloud2>::value();
  const std::string custom_md5 = ros::message_traits::MD5Sum<CustomMsg>::value();
  rosbag::View all(bag_);
  std::map<std::string, std::pair<std::string, std::string>> topics;  // topic -> (type, md5)
  for (const rosbag::ConnectionInfo* c : all.getConnections())
  {
    topics[c->topic] = {c->datatype, c->md5sum};
    types_[c->topic] = c->datatype;
  }

  auto usable = [&](const std::string& type, const std::string& md5) {
    return (isLivoxCustomType(type) && md5 == custom_md5) || (type == "sensor_msgs/PointCloud2" && md5 == cloud_md5);
  };
  if (topic.empty())
  {
    // A driver's CustomMsg topic first (a simulator bag also holds the PointCloud2 ground truth
    // companion, /livox/ground_truth, which sorts before /livox/lidar), then a PointCloud2 topic
    // named .../lidar, then the first PointCloud2 topic by name.
    int best = 0;
    for (const auto& t : topics)
    {
      if (!usable(t.second.first, t.second.second))
        continue;
      const bool lidar = t.first.size() >= 5 && t.first.compare(t.first.size() - 5, 5, "lidar") == 0;
      const int rank = isLivoxCustomType(t.second.first) ? 3 : lidar ? 2 : 1;
      if (rank > best)
      {
        best = rank;
        topic_ = t.first;
      }
    }
    if (topic_.empty())
      throw std::runtime_error(path + ": no livox_ros_driver/CustomMsg or sensor_msgs/PointCloud2 topic in the bag");
  }
  else
  {
    topic_ = topic;
    auto t = topics.find(topic);
    if (t == topics.end() && topic[0] != '/')
      t = topics.find("/" + topic);
    if (t == topics.end())
      throw std::runtime_error(path + ": topic '" + topic + "' is not in the bag");
    topic_ = t->first;
    if (!usable(t->second.first, t->second.second))
      throw std::runtime_error(path + ": topic '" + topic_ + "' has type " + t->second.first + " (md5 " +
                               t->second.second +
                               "); expected sensor_msgs/PointCloud2 or a Livox CustomMsg with md5 " + custom_md5);
  }
  datatype_ = topics[topic_].first;
  custom_ = isLivoxCustomType(datatype_);
  view_.reset(new rosbag::View(bag_, rosbag::TopicQuery(topic_)));
  it_ = view_->begin();
}

bool LidarBagReader::next(Packet* packet)
{
  if (it_ == view_->end())
    return false;
  packet->bag_time = it_->getTime();
  packet->custom.reset();
  packet->cloud.reset();
  packet->error.clear();
  try
  {
    // The record's bytes are checked before they are deserialized: a record that declares more
    // points than it holds would otherwise be allocated for (see serialized_check.h). The MD5 sum
    // was checked per connection, so a livox_ros_driver/CustomMsg reads as ours.
    const uint32_t n = it_->size();
    raw_.resize(n);
    ros::serialization::OStream out(raw_.data(), n);
    it_->write(out);
    std::string err;
    if (custom_)
    {
      CustomMsg::Ptr m(new CustomMsg);
      err = deserializeChecked(raw_.data(), n, m.get());
      if (err.empty())
        packet->custom = m;
    }
    else
    {
      sensor_msgs::PointCloud2::Ptr m(new sensor_msgs::PointCloud2);
      err = deserializeChecked(raw_.data(), n, m.get());
      if (err.empty())
        packet->cloud = m;
    }
    if (!err.empty())
      packet->error = "a message on " + topic_ + " at bag time " + std::to_string(packet->bag_time.toSec()) +
                      " s cannot be read: " + err;
  }
  catch (const std::exception& e)  // the record itself cannot be read, or memory ran out
  {
    packet->error = "a message on " + topic_ + " at bag time " + std::to_string(packet->bag_time.toSec()) +
                    " s cannot be read: " + e.what();
  }
  ++it_;
  return true;
}

std::string companionTopicFor(const std::string& lidar_topic)
{
  const size_t slash = lidar_topic.rfind('/');
  return (slash == std::string::npos ? std::string() : lidar_topic.substr(0, slash + 1)) + "ground_truth";
}

namespace
{
// A companion is usable when its points fill its data exactly and its fields lie inside a point.
bool wellFormed(const sensor_msgs::PointCloud2& c)
{
  if (c.point_step == 0 || c.data.size() != static_cast<size_t>(c.width) * c.height * c.point_step ||
      (c.height > 1 && c.row_step != c.width * c.point_step))
    return false;
  for (const sensor_msgs::PointField& f : c.fields)
    if (f.offset + fieldTypeSize(f.datatype) * std::max<uint32_t>(f.count, 1) > c.point_step ||
        fieldTypeSize(f.datatype) == 0)
      return false;
  return true;
}
}  // namespace

CompanionJoiner::CompanionJoiner(const std::string& path, const std::string& topic) : topic_(topic)
{
  try
  {
    bag_.open(path, rosbag::bagmode::Read);
  }
  catch (const rosbag::BagException& e)
  {
    throw std::runtime_error(path + ": cannot open bag: " + e.what());
  }
  view_.reset(new rosbag::View(bag_, rosbag::TopicQuery(topic_)));
  if (view_->size() == 0)
    throw std::runtime_error(path + ": companion topic '" + topic_ + "' is not in the bag");
  for (const rosbag::ConnectionInfo* c : view_->getConnections())
    if (c->datatype != "sensor_msgs/PointCloud2" ||
        c->md5sum != ros::message_traits::MD5Sum<sensor_msgs::PointCloud2>::value())
      throw std::runtime_error(path + ": companion topic '" + topic_ + "' has type " + c->datatype +
                               "; expected sensor_msgs/PointCloud2");
  it_ = view_->begin();
  for (; it_ != view_->end() && !pending_; ++it_)
  {
    sensor_msgs::PointCloud2::ConstPtr c = it_->instantiate<sensor_msgs::PointCloud2>();
    if (c && wellFormed(*c) && !c->fields.empty())
      pending_ = c;
  }
  if (!pending_)
    throw std::runtime_error(path + ": companion topic '" + topic_ + "' has no well-formed message");
  fields_ = pending_->fields;
  step_ = pending_->point_step;
  // The joined layout, the same for every packet: the driver's fields, then the companion's.
  layout_ = livoxPointLayout("offset_time", kUint32);
  base_ = layout_.point_step;
  for (const sensor_msgs::PointField& f : fields_)
    layout_.fields.push_back(PointField{f.name, base_ + f.offset, f.datatype, f.count});
  layout_.point_step = base_ + ((step_ + 3u) & ~3u);
}

sensor_msgs::PointCloud2Ptr CompanionJoiner::join(const CustomMsg& msg)
{
  const size_t n = msg.points.size();
  // Skip companions older than this packet (their packet was dropped or is missing).
  while (pending_ && pending_->header.stamp < msg.header.stamp)
    advance();
  const bool match = pending_ && pending_->header.stamp == msg.header.stamp &&
                     static_cast<size_t>(pending_->width) * pending_->height == n && wellFormed(*pending_) &&
                     pending_->fields == fields_ && pending_->point_step == step_;

  sensor_msgs::PointCloud2Ptr out(new sensor_msgs::PointCloud2);
  out->header = msg.header;
  out->header.stamp = fromNs(static_cast<int64_t>(msg.timebase));  // offset_time counts from timebase
  setLayout(layout_, out.get());
  out->height = 1;
  out->width = static_cast<uint32_t>(n);
  out->row_step = static_cast<uint32_t>(n * layout_.point_step);
  out->is_bigendian = false;
  out->is_dense = false;  // no-returns are kept as (0,0,0), as the driver sends them
  out->data.assign(n * layout_.point_step, 0);
  writeCustomPoints(msg, layout_, out->data.data());
  uint8_t* p = out->data.data() + base_;
  for (size_t i = 0; i < n; ++i, p += layout_.point_step)
    if (match)
      std::memcpy(p, pending_->data.data() + i * step_, step_);
    else
      std::memset(p, 0xFF, step_);
  if (match)
  {
    ++matched_;
    advance();
  }
  else
    ++missing_;
  return out;
}

void CompanionJoiner::advance()
{
  pending_.reset();
  for (; it_ != view_->end() && !pending_; ++it_)
    pending_ = it_->instantiate<sensor_msgs::PointCloud2>();
}

}  // namespace livox_surveillance
