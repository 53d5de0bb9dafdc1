// The static parameters of the nodelets: the core loaders of pipeline_params.h over ~params.
#pragma once

#include <stdexcept>
#include <string>

#include <ros/node_handle.h>

#include "livox_surveillance/param_source.h"
#include "livox_surveillance/pipeline_params.h"
#include "livox_surveillance/ros/frame_assembler.h"
#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{

/// A node handle's parameters as a ParamSource. As NodeHandle::param does, a value of the wrong
/// type counts as not set (an integer is accepted for a double).
class RosParamSource : public ParamSource
{
public:
  explicit RosParamSource(const ros::NodeHandle& pnh) : pnh_(pnh) {}
  bool get(const std::string& name, double* value) const override { return pnh_.getParam(name, *value); }
  bool get(const std::string& name, int* value) const override { return pnh_.getParam(name, *value); }
  bool get(const std::string& name, bool* value) const override { return pnh_.getParam(name, *value); }
  bool get(const std::string& name, std::string* value) const override { return pnh_.getParam(name, *value); }
  std::string describe(const std::string& name) const override { return "parameter " + pnh_.resolveName(name); }
  std::string describeAll() const override { return "parameters of " + pnh_.getNamespace(); }

private:
  const ros::NodeHandle& pnh_;
};

/// @brief The range-image lattice from ~sensor and its overrides (loadLattice() of pipeline_params.h).
/// @throws std::invalid_argument naming the parameter and the accepted range.
inline LatticeSpec loadLattice(const ros::NodeHandle& pnh) { return loadLattice(RosParamSource(pnh)); }

/// @brief The frame integrator's options: ~integration_time, ~late_tolerance, ~reset_jump,
/// ~time_field, ~max_points_per_message, ~frame_id (loadIntegratorParams()).
/// @throws std::invalid_argument naming the parameter and the accepted range.
inline AssemblerOptions loadAssemblerOptions(const ros::NodeHandle& pnh)
{
  return loadIntegratorParams(RosParamSource(pnh));
}

}  // namespace livox_surveillance
