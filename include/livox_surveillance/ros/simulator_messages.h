// Simulator output as driver-compatible ROS messages, shared by the LivoxSimulator nodelet and simulate_bag.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include "livox_surveillance/CustomMsg.h"
#include "livox_surveillance/simulator.h"

namespace livox_surveillance
{

/// Everything that defines a simulation run; the nodelet reads it from parameters, the tool from
/// its command line.
struct SimulationSpec
{
  std::string scene = "courtyard";       ///< a shipped scene name or a path to a .yaml file
  std::vector<std::string> scan_pattern;  ///< .npy parts or one .csv; empty: the built-in Avia rosette
  SimulatorOptions options;
  std::string format = "custom";         ///< "custom" (CustomMsg + ground-truth companion) or "pointcloud2"
  double publish_freq = 10.0;            ///< Hz, packets per second (the driver's publish_freq)
  std::string frame_id = "livox_frame";  ///< the driver's frame
  std::string world_frame = "world";     ///< parent of frame_id in the static TF
  int64_t start_ns = 0;                  ///< stamp of scene time 0, ns since the epoch
  WeatherFlags weather;                  ///< command-line weather over the scene's `weather:` block

  /// @brief Empty when usable, else a message naming the bad value.
  std::string validate() const;
};

/// @brief Path of a scene: @p scene itself when it names a file, else the package's
/// scenes/<scene>.yaml. @throws SceneError when neither exists.
std::string resolveScenePath(const std::string& scene);

/// @brief Loads the scene and scan pattern of @p spec and builds the simulator.
/// @throws SceneError, std::runtime_error or std::invalid_argument with a message naming the problem.
std::unique_ptr<Simulator> makeSimulator(const SimulationSpec& spec);

/// Cuts the endless point stream into the driver's packets: packet k holds the points fired in
/// [k, k + 1) / publish_freq of scene time, stamped with the time of its first point.
class PacketSchedule
{
public:
  PacketSchedule(const Simulator& sim, double publish_freq, int64_t start_ns);
  uint64_t firstPoint(uint64_t packet) const;
  size_t pointCount(uint64_t packet) const { return static_cast<size_t>(firstPoint(packet + 1) - firstPoint(packet)); }
  /// @brief Scene time (ns) at which packet @p k is complete and can be published.
  int64_t endNs(uint64_t packet) const;
  int64_t stampNs(uint64_t point) const { return start_ns_ + sim_.pointTimeNs(point); }

private:
  const Simulator& sim_;
  double period_ns_;
  int64_t start_ns_;
};

/// @brief The packet as the driver's CustomMsg: timebase = header.stamp = first point's time,
/// per-point offset_time, no-returns kept as (0,0,0).
CustomMsgPtr toCustomMsg(const std::vector<SimPoint>& points, const Simulator& sim, uint64_t first_point,
                         int64_t start_ns, const std::string& frame_id);

/// @brief Ground truth aligned point by point with a CustomMsg packet: PointCloud2 with fields
/// `gt_label` (UINT8, 1 = dynamic object) and `gt_instance` (UINT16), same header.
sensor_msgs::PointCloud2Ptr toGroundTruthMsg(const std::vector<SimPoint>& points, const std_msgs::Header& header);

/// @brief The packet as a PointCloud2 with the driver's fields (x y z intensity tag line), a
/// per-point `offset_time` (UINT32 ns after the stamp) and the ground truth `gt_label`, `gt_instance`.
sensor_msgs::PointCloud2Ptr toLidarCloudMsg(const std::vector<SimPoint>& points, const Simulator& sim,
                                            uint64_t first_point, int64_t start_ns, const std::string& frame_id);

/// @brief Boxes around every dynamic object at its true pose (marker id = instance, ns = name).
visualization_msgs::MarkerArrayPtr toObjectMarkers(const Simulator& sim, double scene_time, int64_t stamp_ns,
                                                   const std::string& world_frame);

/// @brief world_frame -> frame_id from the scene's sensor mounting.
geometry_msgs::TransformStamped sensorTransform(const Simulator& sim, int64_t stamp_ns, const std::string& world_frame,
                                                const std::string& frame_id);

}  // namespace livox_surveillance
