// Nodelet shim for the frame integrator: all work is in FrameIntegratorRos and the core.
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "livox_surveillance/ros/frame_integrator_ros.h"

namespace livox_surveillance
{

class FrameIntegratorNodelet : public nodelet::Nodelet
{
  void onInit() override
  {
    try
    {
      impl_.reset(new FrameIntegratorRos(getNodeHandle(), getPrivateNodeHandle(), getName()));
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("%s: not started: %s", getName().c_str(), e.what());
    }
  }
  std::unique_ptr<FrameIntegratorRos> impl_;
};

}  // namespace livox_surveillance

PLUGINLIB_EXPORT_CLASS(livox_surveillance::FrameIntegratorNodelet, nodelet::Nodelet)
