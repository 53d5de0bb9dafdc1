// The static parameters of the integrator + segmenter pipeline: one reader of each name for the
// nodelets (through RosParamSource) and the offline tools (from a YAML file).
#pragma once

#include <string>
#include <vector>

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/frame_integrator.h"
#include "livox_surveillance/param_source.h"
#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{

/// @brief The range-image lattice from `sensor` (a preset name, default "avia") and optional
/// overrides `fov_azimuth`, `fov_elevation`, `azimuth_center`, `elevation_center` (deg), `width`,
/// `height`. @throws std::invalid_argument naming the parameter and the accepted range.
LatticeSpec loadLattice(const ParamSource& params);

/// @brief Reads `integration_time`, `late_tolerance`, `reset_jump`, `max_time_jump`, `time_field`,
/// `max_points_per_message`, `frame_id` over @p defaults. @throws std::invalid_argument naming the
/// parameter and the accepted range.
IntegratorParams loadIntegratorParams(const ParamSource& params, const IntegratorParams& defaults = {});

/// @brief Reads the segmenter's static `max_points` and, when @p tunables, every
/// segmenterParamNames() entry (the nodelet leaves those to dynamic_reconfigure, which reads the
/// same names). @throws std::invalid_argument naming the parameter.
SegmenterConfig loadSegmenterConfig(const ParamSource& params, bool tunables);

/// @brief Every name the pipeline's nodelets read from their private namespace (integrator,
/// segmenter, simulator, interpolator, registration), sorted: the keys a parameter file may hold.
const std::vector<std::string>& pipelineParamNames();

/// Everything an offline run of the pipeline needs (the nodelets read the same names as ~params);
/// its IntegratorParams part is the FrameAssembler's AssemblerOptions.
struct PipelineParams : IntegratorParams
{
  LatticeSpec lattice = latticePreset("avia");
  SegmenterConfig segmenter;
  std::string model_path;  ///< the nodelet's ~model_path ("" when not set)
};

/// @brief Reads a YAML map of the nodelets' parameter names (pipelineParamNames()): a nodelet's
/// rosparam file works unchanged. Nested maps (for example a rosparam file with
/// frame_integrator: and background_segmenter: sections) are read flat. Names a nodelet reads but
/// an offline run has no use for (the simulator's, the interpolator's, the registration's,
/// autosave_interval, background_cloud_rate, input_type, publish_frame_addresses) are accepted
/// and ignored. An unknown key or a bad value
/// throws std::invalid_argument naming the file and key.
PipelineParams loadPipelineYaml(const std::string& path);

}  // namespace livox_surveillance
