// Nodelet shim for the MoG background segmenter: all work is in BackgroundSegmenterRos and the core.
#include <pluginlib/class_list_macros.hpp>

#include "livox_surveillance/ros/adapter_nodelet.h"
#include "livox_surveillance/ros/background_segmenter_ros.h"

namespace livox_surveillance
{
class BackgroundSegmenterNodelet : public AdapterNodelet<BackgroundSegmenterRos>
{
};
}  // namespace livox_surveillance

PLUGINLIB_EXPORT_CLASS(livox_surveillance::BackgroundSegmenterNodelet, nodelet::Nodelet)
