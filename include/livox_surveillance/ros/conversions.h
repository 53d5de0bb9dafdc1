// Conversions between ROS messages (PointCloud2, CustomMsg, Image) and the core's buffers.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/CustomMsg.h"
#include "livox_surveillance/frame_integrator.h"
#include "livox_surveillance/point_buffer.h"

namespace livox_surveillance
{

/// @brief The layout of a PointCloud2 message as a core PointLayout.
PointLayout layoutOf(const sensor_msgs::PointCloud2& msg);

/// @brief The shape of a PointCloud2 message, for validateCloud().
CloudShape shapeOf(const sensor_msgs::PointCloud2& msg);

/// @brief Pointer to the packed points of a validated cloud. When rows are padded
/// (row_step > width * point_step) the points are compacted into @p scratch first.
const uint8_t* packedPoints(const sensor_msgs::PointCloud2& msg, std::vector<uint8_t>* scratch);

/// @brief Livox's own PointCloud2 fields (float32 x y z intensity, uint8 tag line), then one
/// time field @p time_name of type @p time_type (field 6).
PointLayout livoxPointLayout(const std::string& time_name, uint8_t time_type);

/// @brief The layout frames made from CustomMsg packets have: livoxPointLayout() with FLOAT32
/// frame_time.
const PointLayout& customFrameLayout();

/// @brief Writes the points of @p msg, layout.point_step bytes apart, into @p out in a layout that
/// begins as livoxPointLayout(): reflectivity as intensity, and the UINT32 offset_time (ns after
/// timebase) into field 6's bytes. Bytes of further fields are left as they are.
void writeCustomPoints(const CustomMsg& msg, const PointLayout& layout, uint8_t* out);

/// @brief Packs a CustomMsg into customFrameLayout(), for FrameIntegrator::addPoints().
/// The frame_time slot temporarily holds the point's UINT32 offset_time (ns after timebase),
/// which @p time reads and the integrator overwrites: exact times and no extra pass.
void packCustomMsg(const CustomMsg& msg, std::vector<uint8_t>* data, PointTimeSpec* time);

/// @brief Moves a core buffer into a new PointCloud2 (height 1, dense) without copying the points.
sensor_msgs::PointCloud2Ptr toCloudMsg(PointBuffer&& buffer, const std_msgs::Header& header);

/// @brief A PointCloud2 field list and step from a core layout.
void setLayout(const PointLayout& layout, sensor_msgs::PointCloud2* msg);

/// @brief A 32FC1 range image message (metres, NaN where empty).
sensor_msgs::ImagePtr toImageMsg(const cv::Mat& range, const std_msgs::Header& header);

/// @brief ns since the epoch <-> ros::Time. fromNs() clamps to [0, kMaxTimeNs] (what ros::Time
/// holds) instead of throwing; check times before (FrameIntegrator does) where that matters.
int64_t toNs(const ros::Time& t);
ros::Time fromNs(int64_t ns);

}  // namespace livox_surveillance
