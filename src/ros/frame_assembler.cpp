// The shared driver-message -> frame path (nodelet and offline tools).
#include "livox_surveillance/ros/frame_assembler.h"

#include <sstream>
#include <stdexcept>

#include "livox_surveillance/ros/conversions.h"

namespace livox_surveillance
{

FrameAssembler::FrameAssembler(const AssemblerOptions& options)
  : options_(options), integrator_(options.integrator)
{
  const std::string err = options.validate();
  if (!err.empty())
    throw std::invalid_argument(err);
}

void FrameAssembler::toMessages(std::vector<Frame>& frames, std::vector<sensor_msgs::PointCloud2Ptr>* out)
{
  for (Frame& f : frames)
  {
    std_msgs::Header h;
    h.stamp = fromNs(f.stamp_ns);
    h.frame_id = frame_id_;
    h.seq = static_cast<uint32_t>(f.sequence);
    out->push_back(toCloudMsg(std::move(f.cloud), h));
  }
  frames.clear();
}

FrameAssembler::Result FrameAssembler::add(const CustomMsg& msg)
{
  Result r;
  if (msg.points.size() > options_.max_points_per_message)
    r.error = "CustomMsg has " + std::to_string(msg.points.size()) + " points, more than max_points_per_message (" +
              std::to_string(options_.max_points_per_message) + ")";
  else if (msg.point_num != msg.points.size())
    r.error = "CustomMsg declares point_num " + std::to_string(msg.point_num) + " but carries " +
              std::to_string(msg.points.size()) + " points";
  else if (msg.timebase > static_cast<uint64_t>(kMaxTimeNs))
  {
    // Checked here, while it is still unsigned: as int64 2^63 would be a time before 1970.
    ++rejected_time_base_;
    r.error = "CustomMsg timebase " + std::to_string(msg.timebase) + " ns (" +
              (msg.timebase > static_cast<uint64_t>(INT64_MAX) ? std::string("beyond int64")
                                                               : formatTimeNs(static_cast<int64_t>(msg.timebase))) +
              ") is past what ros::Time can hold (2106-02-07): a time-sync glitch?";
  }
  if (r.error.empty())
  {
    PointTimeSpec time;
    packCustomMsg(msg, &scratch_, &time);
    r.report = integrator_.addPoints(customFrameLayout(), scratch_.data(), msg.points.size(), time, &done_);
    if (!r.report.error.empty())
      r.error = "CustomMsg refused: " + r.report.error;
    else
      frame_id_ = options_.frame_id.empty() ? msg.header.frame_id : options_.frame_id;
  }
  if (!r.error.empty())
  {
    ++rejected_;
    return r;
  }
  toMessages(done_, &r.frames);
  return r;
}

FrameAssembler::Result FrameAssembler::add(const sensor_msgs::PointCloud2& msg)
{
  Result r;
  const CloudShape shape = shapeOf(msg);
  std::string err = validateCloud(shape);
  const uint64_t n = static_cast<uint64_t>(msg.width) * msg.height;
  if (err.empty() && n > options_.max_points_per_message)
    err = "cloud has " + std::to_string(n) + " points, more than max_points_per_message (" +
          std::to_string(options_.max_points_per_message) + ")";
  if (err.empty() && n == 0)
    err = "cloud is empty (width x height = 0)";
  const uint8_t* data = nullptr;
  PointTimeSpec time;
  if (err.empty())
  {
    data = packedPoints(msg, &scratch_);
    time = detectTimeField(shape.layout, options_.time_field, toNs(msg.header.stamp), data, &err);
    if (!err.empty() && (options_.time_field.empty() || options_.time_field == "auto"))
      err.clear();  // auto: a non-time field of a familiar name just means "use the stamp"
  }
  if (err.empty())
  {
    try
    {
      r.report = integrator_.addPoints(shape.layout, data, n, time, &done_);
      if (!r.report.error.empty())
        err = "PointCloud2 refused: " + r.report.error;
      else
        frame_id_ = options_.frame_id.empty() ? msg.header.frame_id : options_.frame_id;
    }
    catch (const std::invalid_argument& e)
    {
      err = e.what();
    }
  }
  if (!err.empty())
  {
    ++rejected_;
    r.error = err;
    return r;
  }
  toMessages(done_, &r.frames);
  return r;
}

std::vector<sensor_msgs::PointCloud2Ptr> FrameAssembler::flush()
{
  std::vector<sensor_msgs::PointCloud2Ptr> out;
  integrator_.flush(&done_);
  toMessages(done_, &out);
  return out;
}

}  // namespace livox_surveillance
