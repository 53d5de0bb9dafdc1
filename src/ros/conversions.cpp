// Conversions between ROS messages and the core's point buffers and images.
#include "livox_surveillance/ros/conversions.h"

#include <algorithm>
#include <cstring>

#include <sensor_msgs/image_encodings.h>

namespace livox_surveillance
{

PointLayout layoutOf(const sensor_msgs::PointCloud2& msg)
{
  PointLayout layout;
  layout.point_step = msg.point_step;
  layout.fields.reserve(msg.fields.size());
  for (const sensor_msgs::PointField& f : msg.fields)
    layout.fields.push_back(PointField{f.name, f.offset, f.datatype, f.count});
  return layout;
}

CloudShape shapeOf(const sensor_msgs::PointCloud2& msg)
{
  CloudShape s;
  s.layout = layoutOf(msg);
  s.width = msg.width;
  s.height = msg.height;
  s.row_step = msg.row_step;
  s.data_size = msg.data.size();
  s.is_bigendian = msg.is_bigendian;
  return s;
}

const uint8_t* packedPoints(const sensor_msgs::PointCloud2& msg, std::vector<uint8_t>* scratch)
{
  const size_t row_bytes = static_cast<size_t>(msg.width) * msg.point_step;
  if (msg.row_step == row_bytes || msg.height <= 1)
    return msg.data.data();
  scratch->resize(row_bytes * msg.height);
  for (uint32_t r = 0; r < msg.height; ++r)
    std::memcpy(scratch->data() + r * row_bytes, msg.data.data() + static_cast<size_t>(r) * msg.row_step, row_bytes);
  return scratch->data();
}

PointLayout livoxPointLayout(const std::string& time_name, uint8_t time_type)
{
  PointLayout l;
  l.append("x", kFloat32);
  l.append("y", kFloat32);
  l.append("z", kFloat32);
  l.append("intensity", kFloat32);
  l.append("tag", kUint8);
  l.append("line", kUint8);
  l.append(time_name, time_type);
  return l;
}

const PointLayout& customFrameLayout()
{
  static const PointLayout layout = livoxPointLayout(kFrameTimeField, kFloat32);
  return layout;
}

void writeCustomPoints(const CustomMsg& msg, const PointLayout& l, uint8_t* p)
{
  const uint32_t step = l.point_step;
  const uint32_t o_int = l.fields[3].offset, o_tag = l.fields[4].offset, o_line = l.fields[5].offset,
                 o_time = l.fields[6].offset;
  for (const CustomPoint& pt : msg.points)
  {
    writeAt<float>(p, 0, pt.x);
    writeAt<float>(p, 4, pt.y);
    writeAt<float>(p, 8, pt.z);
    writeAt<float>(p, o_int, static_cast<float>(pt.reflectivity));
    p[o_tag] = pt.tag;
    p[o_line] = pt.line;
    writeAt<uint32_t>(p, o_time, pt.offset_time);
    p += step;
  }
}

void packCustomMsg(const CustomMsg& msg, std::vector<uint8_t>* data, PointTimeSpec* time)
{
  const PointLayout& l = customFrameLayout();
  data->assign(msg.points.size() * l.point_step, 0);
  writeCustomPoints(msg, l, data->data());
  time->kind = PointTimeSpec::kUint32Ns;
  time->offset = l.fields[6].offset;
  time->base_ns = static_cast<int64_t>(msg.timebase);
}

void setLayout(const PointLayout& layout, sensor_msgs::PointCloud2* msg)
{
  msg->fields.resize(layout.fields.size());
  for (size_t i = 0; i < layout.fields.size(); ++i)
  {
    msg->fields[i].name = layout.fields[i].name;
    msg->fields[i].offset = layout.fields[i].offset;
    msg->fields[i].datatype = layout.fields[i].datatype;
    msg->fields[i].count = layout.fields[i].count;
  }
  msg->point_step = layout.point_step;
}

sensor_msgs::PointCloud2Ptr toCloudMsg(PointBuffer&& buffer, const std_msgs::Header& header)
{
  sensor_msgs::PointCloud2Ptr msg(new sensor_msgs::PointCloud2);
  msg->header = header;
  setLayout(buffer.layout, msg.get());
  const size_t n = buffer.size();
  msg->height = 1;
  msg->width = static_cast<uint32_t>(n);
  msg->row_step = static_cast<uint32_t>(n * buffer.layout.point_step);
  msg->is_bigendian = false;
  msg->is_dense = true;  // no-return, NaN and Inf points were dropped
  msg->data.swap(buffer.data);
  return msg;
}

sensor_msgs::ImagePtr toImageMsg(const cv::Mat& range, const std_msgs::Header& header)
{
  CV_Assert(range.type() == CV_32FC1);
  sensor_msgs::ImagePtr img(new sensor_msgs::Image);
  img->header = header;
  img->height = range.rows;
  img->width = range.cols;
  img->encoding = sensor_msgs::image_encodings::TYPE_32FC1;
  img->is_bigendian = false;
  img->step = range.cols * sizeof(float);
  img->data.resize(static_cast<size_t>(img->step) * range.rows);
  for (int r = 0; r < range.rows; ++r)
    std::memcpy(img->data.data() + static_cast<size_t>(r) * img->step, range.ptr<float>(r), img->step);
  return img;
}

int64_t toNs(const ros::Time& t)
{
  return static_cast<int64_t>(t.sec) * 1000000000LL + t.nsec;
}

ros::Time fromNs(int64_t ns)
{
  // ros::Time throws std::runtime_error past 2106. Callers pass times the integrator checked,
  // so the clamp is a last guard, never the way a bad time is handled.
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(std::min(std::max<int64_t>(ns, 0), kMaxTimeNs)));
  return t;
}

}  // namespace livox_surveillance
