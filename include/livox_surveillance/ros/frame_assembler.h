// Turns driver messages (CustomMsg or PointCloud2) into frame messages with the core integrator.
#pragma once

#include <string>
#include <vector>

#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/CustomMsg.h"
#include "livox_surveillance/frame_integrator.h"

namespace livox_surveillance
{

/// The assembler's options are the integrator's static parameters (frame_integrator.h).
using AssemblerOptions = IntegratorParams;

/// The one path from driver messages to frames, shared by the nodelet and the offline tools, so
/// that what is measured offline is what runs live.
class FrameAssembler
{
public:
  struct Result
  {
    std::vector<sensor_msgs::PointCloud2Ptr> frames;  ///< finished frames, oldest first
    std::string error;                                 ///< why the message was refused ("" if accepted)
    PacketReport report;
  };

  explicit FrameAssembler(const AssemblerOptions& options);

  Result add(const CustomMsg& msg);
  Result add(const sensor_msgs::PointCloud2& msg);
  /// @brief Emits the open frame (end of a bag, shutdown).
  std::vector<sensor_msgs::PointCloud2Ptr> flush();

  FrameIntegrator& integrator() { return integrator_; }
  const FrameIntegrator& integrator() const { return integrator_; }
  uint64_t rejectedMessages() const { return rejected_; }
  /// @brief Of those, the ones refused for their times (time bases and point times, see
  /// FrameIntegrator::addPoints()).
  uint64_t rejectedForTime() const { return rejected_time_base_ + integrator_.stats().refused_packets; }

private:
  void toMessages(std::vector<Frame>& frames, std::vector<sensor_msgs::PointCloud2Ptr>* out);

  AssemblerOptions options_;
  FrameIntegrator integrator_;
  std::string frame_id_;
  std::vector<uint8_t> scratch_;
  std::vector<Frame> done_;
  uint64_t rejected_ = 0;
  uint64_t rejected_time_base_ = 0;
};

}  // namespace livox_surveillance
