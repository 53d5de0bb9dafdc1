// Checks the array lengths a serialized driver message declares against its real size, before
// roscpp's deserializer allocates by them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <ros/serialization.h>
#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/CustomMsg.h"

namespace livox_surveillance
{

/// @brief Empty when every length that the serialized CustomMsg (livox_ros_driver's layout) in
/// @p data declares fits in its @p size bytes, else a message naming the first one that does not.
/// roscpp's vector deserializer resizes to a declared length before it checks the buffer: a
/// record of a few bytes claiming 2^32 points would allocate ~80 GB first. Hand-written because
/// neither roscpp nor rosbag offers a check before allocating.
std::string checkSerializedCustomMsg(const uint8_t* data, size_t size);

/// @brief The same for a serialized sensor_msgs/PointCloud2 (its fields and data arrays).
std::string checkSerializedPointCloud2(const uint8_t* data, size_t size);

/// @brief Deserializes a CustomMsg or PointCloud2 from @p size bytes after the checks above.
/// @return empty on success, else why the bytes are not a message (nothing allocated by them).
template <class M>
std::string deserializeChecked(const uint8_t* data, size_t size, M* out)
{
  static_assert(std::is_same<M, CustomMsg>::value || std::is_same<M, sensor_msgs::PointCloud2>::value,
                "checked deserialization is written for CustomMsg and PointCloud2");
  std::string err = std::is_same<M, CustomMsg>::value ? checkSerializedCustomMsg(data, size)
                                                      : checkSerializedPointCloud2(data, size);
  if (!err.empty())
    return err;
  try
  {
    ros::serialization::IStream in(const_cast<uint8_t*>(data), static_cast<uint32_t>(size));
    ros::serialization::deserialize(in, *out);
  }
  catch (const ros::Exception& e)  // StreamOverrunException: cut short after the arrays
  {
    return e.what();
  }
  return {};
}

}  // namespace livox_surveillance
