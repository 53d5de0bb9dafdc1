// Reading lidar packets (Livox CustomMsg of any driver package, or PointCloud2) from rosbags.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/CustomMsg.h"
#include "livox_surveillance/point_buffer.h"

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
    std::string error;                         ///< why neither is set: the message could not be read
  };

  /// @param topic the topic to read; "" picks the first CustomMsg topic by name, else a
  /// PointCloud2 topic whose name ends in "lidar", else the first PointCloud2 topic by name.
  /// @throws std::runtime_error when the bag cannot be opened, the topic is missing, or its type
  /// (or MD5 sum) is not one of the accepted ones; the message names the bag, topic and type.
  explicit LidarBagReader(const std::string& path, const std::string& topic = "");

  /// @brief The next packet; false at the end of the bag. A message that cannot be deserialised
  /// (truncated, corrupt) comes back with packet->error set and the reader moves on past it.
  /// @throws rosbag::BagException when the bag itself cannot be read on (a corrupt chunk).
  bool next(Packet* packet);

  const std::string& topic() const { return topic_; }
  const std::string& datatype() const { return datatype_; }
  bool isCustom() const { return custom_; }
  /// @brief The datatype of any topic of the bag, "" when the bag has no such topic.
  std::string typeOf(const std::string& topic) const
  {
    const auto t = types_.find(topic);
    return t == types_.end() ? std::string() : t->second;
  }
  size_t size() const { return view_->size(); }
  ros::Time beginTime() const { return view_->getBeginTime(); }
  ros::Time endTime() const { return view_->getEndTime(); }

private:
  rosbag::Bag bag_;
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_;
  std::vector<uint8_t> raw_;  // the current record's bytes
  std::string topic_, datatype_;
  bool custom_ = false;
  std::map<std::string, std::string> types_;  ///< every topic of the bag -> its datatype
};

/// @brief The companion topic a CustomMsg lidar topic's ground truth is published on by the
/// simulator: `/livox/lidar` -> `/livox/ground_truth` (the lidar topic's namespace + ground_truth).
std::string companionTopicFor(const std::string& lidar_topic);

/// Joins a CustomMsg lidar topic with a PointCloud2 companion aligned point by point (the
/// simulator's `livox/ground_truth`: gt_label, gt_instance; same stamp, same point count), so that
/// the truth travels inside the points like the simulator's PointCloud2 format carries it.
/// CustomMsg has no room for extra fields; without this, CustomMsg bags could not be evaluated.
class CompanionJoiner
{
public:
  /// @throws std::runtime_error when the bag cannot be read or @p topic is missing, empty or not
  /// a sensor_msgs/PointCloud2 topic; the message names bag and topic.
  CompanionJoiner(const std::string& path, const std::string& topic);

  /// @brief @p msg as a PointCloud2 with the driver's fields (x y z intensity tag line), UINT32
  /// `offset_time` (ns after the stamp, which is the packet's timebase) and then the companion's
  /// fields. Packets must come in bag order. A packet without a companion of the same stamp and
  /// point count gets the companion's fields filled with 0xFF bytes (gt_label 255 = unknown) and
  /// is counted in missing(); the frame layout stays the same for every packet.
  sensor_msgs::PointCloud2Ptr join(const CustomMsg& msg);

  const std::string& topic() const { return topic_; }
  size_t matched() const { return matched_; }
  size_t missing() const { return missing_; }

private:
  void advance();  ///< pending_ = the next readable companion message, or null at the end

  rosbag::Bag bag_;
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_;
  sensor_msgs::PointCloud2::ConstPtr pending_;  ///< the next companion not yet used
  std::string topic_;
  std::vector<sensor_msgs::PointField> fields_;  ///< the companion's fields (from its first message)
  uint32_t step_ = 0;                            ///< the companion's point_step
  PointLayout layout_;                           ///< of the joined clouds
  uint32_t base_ = 0;                            ///< offset of the companion's bytes in a joined point
  size_t matched_ = 0, missing_ = 0;
};

}  // namespace livox_surveillance
