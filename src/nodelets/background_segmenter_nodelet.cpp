// Nodelet shim for the MoG background segmenter: all work is in BackgroundSegmenterRos and the core.
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "livox_surveillance/ros/background_segmenter_ros.h"

namespace livox_surveillance
{

class BackgroundSegmenterNodelet : public nodelet::Nodelet
{
  void onInit() override
  {
    try
    {
      impl_.reset(new BackgroundSegmenterRos(getNodeHandle(), getPrivateNodeHandle(), getName()));
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("%s: not started: %s", getName().c_str(), e.what());
    }
  }
  std::unique_ptr<BackgroundSegmenterRos> impl_;
};

}  // namespace livox_surveillance

PLUGINLIB_EXPORT_CLASS(livox_surveillance::BackgroundSegmenterNodelet, nodelet::Nodelet)
