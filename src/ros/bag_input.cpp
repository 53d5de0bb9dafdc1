// Lidar packet reading from rosbags, accepting every Livox driver's CustomMsg type name.
#include "livox_surveillance/ros/bag_input.h"

#include <map>
#include <stdexcept>

#include <ros/message_traits.h>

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
    topics[c->topic] = {c->datatype, c->md5sum};

  auto usable = [&](const std::string& type, const std::string& md5) {
    return (isLivoxCustomType(type) && md5 == custom_md5) || (type == "sensor_msgs/PointCloud2" && md5 == cloud_md5);
  };
  if (topic.empty())
  {
    for (const auto& t : topics)
      if (usable(t.second.first, t.second.second))
      {
        topic_ = t.first;
        break;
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
  // instantiate() checks the MD5 sum only, so a livox_ros_driver/CustomMsg reads as ours.
  if (custom_)
    packet->custom = it_->instantiate<CustomMsg>();
  else
    packet->cloud = it_->instantiate<sensor_msgs::PointCloud2>();
  ++it_;
  return true;
}

}  // namespace livox_surveillance
