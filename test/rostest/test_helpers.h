// Helpers shared by the ROS-level tests: synthetic driver packets and foreign-typed messages.
#pragma once

#include <string>
#include <vector>

#include <ros/serialization.h>
#include <sensor_msgs/PointCloud2.h>
#include <topic_tools/shape_shifter.h>

#include "livox_surveillance/CustomMsg.h"
#include "livox_surveillance/point_buffer.h"
#include "livox_surveillance/ros/conversions.h"

namespace livox_surveillance_test
{

/// @brief A CustomMsg of @p n points 10 us apart starting at @p timebase_ns, x = first_x + i.
inline livox_surveillance::CustomMsg makeCustom(uint64_t timebase_ns, size_t n, float first_x = 1.f)
{
  livox_surveillance::CustomMsg m;
  m.header.frame_id = "livox_frame";
  m.header.stamp.fromNSec(timebase_ns);
  m.timebase = timebase_ns;
  m.point_num = static_cast<uint32_t>(n);
  m.lidar_id = 1;
  m.points.resize(n);
  for (size_t i = 0; i < n; ++i)
  {
    auto& p = m.points[i];
    p.offset_time = static_cast<uint32_t>(i * 10000);
    p.x = first_x + static_cast<float>(i);
    p.y = 0.5f;
    p.z = -0.25f;
    p.reflectivity = static_cast<uint8_t>(i % 256);
    p.tag = 0x10;
    p.line = static_cast<uint8_t>(i % 6);
  }
  return m;
}

/// @brief The message as a ShapeShifter carrying another package's type name with our MD5 sum,
/// as a real livox_ros_driver publisher or bag presents it.
template <typename M>
topic_tools::ShapeShifter asForeignType(const M& msg, const std::string& datatype)
{
  const uint32_t size = ros::serialization::serializationLength(msg);
  std::vector<uint8_t> buf(size);
  ros::serialization::OStream out(buf.data(), size);
  ros::serialization::serialize(out, msg);
  topic_tools::ShapeShifter ss;
  ss.morph(ros::message_traits::MD5Sum<M>::value(), datatype, ros::message_traits::Definition<M>::value(), "");
  ros::serialization::IStream in(buf.data(), size);
  ss.read(in);
  return ss;
}

/// @brief A PointCloud2 with x y z, FLOAT32 "time" (s after the stamp) and an unknown UINT8 "gt_label".
inline sensor_msgs::PointCloud2 makeCloud(uint64_t stamp_ns, size_t n, double dt = 1e-4)
{
  livox_surveillance::PointBuffer b;
  b.layout.append("x", livox_surveillance::kFloat32);
  b.layout.append("y", livox_surveillance::kFloat32);
  b.layout.append("z", livox_surveillance::kFloat32);
  b.layout.append("time", livox_surveillance::kFloat32);
  b.layout.append("gt_label", livox_surveillance::kUint8);
  b.data.assign(n * b.layout.point_step, 0);
  for (size_t i = 0; i < n; ++i)
  {
    uint8_t* p = b.point(i);
    livox_surveillance::writeAt<float>(p, 0, 2.f + i * 0.001f);
    livox_surveillance::writeAt<float>(p, 4, 0.1f);
    livox_surveillance::writeAt<float>(p, 8, 0.2f);
    livox_surveillance::writeAt<float>(p, 12, static_cast<float>(i * dt));
    p[16] = static_cast<uint8_t>(i % 3);
  }
  std_msgs::Header h;
  h.stamp.fromNSec(stamp_ns);
  h.frame_id = "livox_frame";
  return *livox_surveillance::toCloudMsg(std::move(b), h);
}

}  // namespace livox_surveillance_test
