// Nodelet shim for the Livox simulator: all work is in SimulatorRos and the core.
#include <pluginlib/class_list_macros.hpp>

#include "livox_surveillance/ros/adapter_nodelet.h"
#include "livox_surveillance/ros/simulator_ros.h"

namespace livox_surveillance
{
class LivoxSimulatorNodelet : public AdapterNodelet<SimulatorRos>
{
};
}  // namespace livox_surveillance

PLUGINLIB_EXPORT_CLASS(livox_surveillance::LivoxSimulatorNodelet, nodelet::Nodelet)
