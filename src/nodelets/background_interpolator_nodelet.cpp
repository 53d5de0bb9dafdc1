// Nodelet shim for the background interpolator: all work is in BackgroundInterpolatorRos and the core.
#include <pluginlib/class_list_macros.hpp>

#include "livox_surveillance/ros/adapter_nodelet.h"
#include "livox_surveillance/ros/background_interpolator_ros.h"

namespace livox_surveillance
{
class BackgroundInterpolatorNodelet : public AdapterNodelet<BackgroundInterpolatorRos>
{
};
}  // namespace livox_surveillance

PLUGINLIB_EXPORT_CLASS(livox_surveillance::BackgroundInterpolatorNodelet, nodelet::Nodelet)
