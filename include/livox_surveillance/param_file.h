// Reading parameter files and numbers from text: the one way every loader of the package does it.
#pragma once

#include <map>
#include <string>

#include <yaml-cpp/yaml.h>

namespace livox_surveillance
{

/// @brief The keys of a YAML parameter file, flattened: nested maps (a rosparam file's
/// namespaces, e.g. `background_segmenter: {alpha: ...}`) are walked and every leaf is kept under
/// its own name (a later one of the same name replaces an earlier one). An empty file gives none.
/// @throws std::invalid_argument "parameter file PATH: ..." when it cannot be read or parsed, or
/// is not a map of parameter names.
std::map<std::string, YAML::Node> loadParamFile(const std::string& path);

/// @brief True, with @p out set, when the whole of @p text is one finite number ("1e3", "-0.5");
/// false for "", "1.5x", "nan", "inf", or out of double's range.
bool parseFinite(const std::string& text, double* out);

}  // namespace livox_surveillance
