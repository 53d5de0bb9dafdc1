// Named parameters from any source (a nodelet's private namespace, a YAML file), so that each
// static parameter has one reader for the nodelets and the offline tools.
#pragma once

#include <string>

namespace livox_surveillance
{

/// A set of named parameter values. The loaders of pipeline_params.h read through it; the ROS
/// adapters wrap a NodeHandle (RosParamSource), the tools a YAML file.
class ParamSource
{
public:
  virtual ~ParamSource() = default;

  /// @brief Reads @p name into @p value when it is set (else returns false and leaves it alone).
  /// A set value of the wrong type throws std::invalid_argument naming it, or, where the source
  /// has always done so (ROS), counts as not set.
  virtual bool get(const std::string& name, double* value) const = 0;
  virtual bool get(const std::string& name, int* value) const = 0;
  virtual bool get(const std::string& name, bool* value) const = 0;
  virtual bool get(const std::string& name, std::string* value) const = 0;

  /// @brief How messages name one parameter, e.g. "parameter /ns/node/width" or
  /// "parameter file F.yaml, key 'width'".
  virtual std::string describe(const std::string& name) const = 0;
  /// @brief How messages name the whole set, e.g. "parameters of /ns/node" or "parameter file F.yaml".
  virtual std::string describeAll() const = 0;
};

}  // namespace livox_surveillance
