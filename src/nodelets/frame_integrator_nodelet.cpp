// Nodelet shim for the frame integrator: all work is in FrameIntegratorRos and the core.
#include <pluginlib/class_list_macros.hpp>

#include "livox_surveillance/ros/adapter_nodelet.h"
#include "livox_surveillance/ros/frame_integrator_ros.h"

namespace livox_surveillance
{
class FrameIntegratorNodelet : public AdapterNodelet<FrameIntegratorRos>
{
};
}  // namespace livox_surveillance

PLUGINLIB_EXPORT_CLASS(livox_surveillance::FrameIntegratorNodelet, nodelet::Nodelet)
