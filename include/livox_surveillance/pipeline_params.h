// Parameters of the integrator + segmenter pipeline from a YAML file, for the offline tools.
#pragma once

#include <string>

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/frame_integrator.h"
#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{

/// Everything an offline run of the pipeline needs (the nodelets read the same names as ~params).
struct PipelineParams
{
  LatticeSpec lattice = latticePreset("avia");
  IntegratorConfig integrator;
  std::string time_field = "auto";
  SegmenterConfig segmenter;
};

/// @brief Reads a YAML map of the nodelets' parameter names: sensor, fov_azimuth, fov_elevation,
/// azimuth_center, elevation_center (deg), width, height, integration_time, late_tolerance,
/// reset_jump, max_time_jump, time_field, max_points and every segmenterParamNames() entry. Nested maps (for
/// example a rosparam file with frame_integrator: and background_segmenter: sections) are read
/// flat. An unknown key or a bad value throws std::invalid_argument naming the file and key.
PipelineParams loadPipelineYaml(const std::string& path);

}  // namespace livox_surveillance
