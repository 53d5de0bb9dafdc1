// Nodelet shim for the registration: all work is in RegistrationRos and the core.
#include <pluginlib/class_list_macros.hpp>

#include "livox_surveillance/ros/adapter_nodelet.h"
#include "livox_surveillance/ros/registration_ros.h"

namespace livox_surveillance
{
class RegistrationNodelet : public AdapterNodelet<RegistrationRos>
{
};
}  // namespace livox_surveillance

PLUGINLIB_EXPORT_CLASS(livox_surveillance::RegistrationNodelet, nodelet::Nodelet)
