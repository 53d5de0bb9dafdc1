// Reading and validating the static parameters shared by nodelets and tools.
#pragma once

#include <stdexcept>
#include <string>

#include <ros/node_handle.h>

#include "livox_surveillance/ros/frame_assembler.h"
#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{

/// @brief The range-image lattice from ~sensor (a preset name, default "avia") and optional
/// overrides ~fov_azimuth, ~fov_elevation, ~azimuth_center, ~elevation_center (deg), ~width, ~height.
/// @throws std::invalid_argument naming the parameter and the accepted range.
LatticeSpec loadLattice(const ros::NodeHandle& pnh);

/// @brief The frame integrator's options: ~integration_time, ~late_tolerance, ~reset_jump,
/// ~time_field, ~max_points_per_message, ~frame_id.
/// @throws std::invalid_argument naming the parameter and the accepted range.
AssemblerOptions loadAssemblerOptions(const ros::NodeHandle& pnh);

}  // namespace livox_surveillance
