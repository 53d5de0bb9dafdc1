// Segments frame messages with the core segmenter: the one path from a frame to the labelled
// outputs, shared by the nodelet and the offline tools (no ROS node or reconfigure server needed).
#pragma once

#include <string>

#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/SegmenterStats.h"
#include "livox_surveillance/background_segmenter.h"

namespace livox_surveillance
{

/// The messages one frame produces, shared by the nodelet and process_bag.
struct SegmentedFrame
{
  SegmentationResult result;
  sensor_msgs::PointCloud2Ptr labeled, foreground, background;  ///< null when not asked for or skipped
  SegmenterStatsPtr stats;
};

/// @brief Runs the core segmenter on one frame message and builds the outputs asked for.
/// @return false when the message is malformed (@p error says why; nothing is built).
bool segmentFrame(BackgroundSegmenter& segmenter, const sensor_msgs::PointCloud2& frame, bool want_labeled,
                  bool want_split, SegmentedFrame* out, std::string* error);

}  // namespace livox_surveillance
