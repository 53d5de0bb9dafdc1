// Nodelet shim for the Livox simulator: all work is in SimulatorRos and the core.
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "livox_surveillance/ros/simulator_ros.h"

namespace livox_surveillance
{

class LivoxSimulatorNodelet : public nodelet::Nodelet
{
  void onInit() override
  {
    try
    {
      impl_.reset(new SimulatorRos(getNodeHandle(), getPrivateNodeHandle(), getName()));
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("%s: not started: %s", getName().c_str(), e.what());
    }
  }
  std::unique_ptr<SimulatorRos> impl_;
};

}  // namespace livox_surveillance

PLUGINLIB_EXPORT_CLASS(livox_surveillance::LivoxSimulatorNodelet, nodelet::Nodelet)
