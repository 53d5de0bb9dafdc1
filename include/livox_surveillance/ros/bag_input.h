// Reading lidar packets (Livox CustomMsg of any driver package, or PointCloud2) from rosbags.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/CustomMsg.h"

namespace livox_surveillance
{

/// @brief True for the CustomMsg type names real bags carry: livox_ros_driver/CustomMsg,
/// livox_ros_driver2/CustomMsg and our own livox_surveillance/CustomMsg.
bool isLivoxCustomType(const std::string& datatype);

/// Iterates the packets of one lidar topic of a bag, in bag order. The topic's CustomMsg is
/// accepted under any driver's package name as long as its MD5 sum is the driver's.
class LidarBagReader
{
public:
  struct Packet
  {
    ros::Time bag_time;
    CustomMsg::ConstPtr custom;             ///< set for CustomMsg topics
    sensor_msgs::PointCloud2::ConstPtr cloud;  ///< set for PointCloud2 topics
  };

  /// @param topic the topic to read; "" picks the only (or first, by name) CustomMsg or PointCloud2 topic.
  /// @throws std::runtime_error when the bag cannot be opened, the topic is missing, or its type
  /// (or MD5 sum) is not one of the accepted ones; the message names the bag, topic and type.
  explicit LidarBagReader(const std::string& path, const std::string& topic = "");

  /// @brief The next packet; false at the end of the bag.
  bool next(Packet* packet);

  const std::string& topic() const { return topic_; }
  const std::string& datatype() const { return datatype_; }
  bool isCustom() const { return custom_; }
  size_t size() const { return view_->size(); }
  ros::Time beginTime() const { return view_->getBeginTime(); }
  ros::Time endTime() const { return view_->getEndTime(); }

private:
  rosbag::Bag bag_;
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_;
  std::string topic_, datatype_;
  bool custom_ = false;
};

}  // namespace livox_surveillance
