#include "livox_surveillance/param_file.h"

#include <cmath>
#include <stdexcept>

namespace livox_surveillance
{

namespace
{
void flatten(const std::string& path, const YAML::Node& node, std::map<std::string, YAML::Node>* out)
{
  for (const auto& kv : node)
  {
    // A list or map as key (`? [a, b]: 1`) is valid YAML but no parameter name (yaml-cpp's own
    // refusal would be a bare "bad conversion").
    if (!kv.first.IsScalar())
      throw std::invalid_argument("parameter file " + path + ": a key that is not a name (a list or map)");
    if (kv.second.IsMap())
      flatten(path, kv.second, out);
    else
      (*out)[kv.first.as<std::string>()] = kv.second;
  }
}
}  // namespace

std::map<std::string, YAML::Node> loadParamFile(const std::string& path)
{
  std::map<std::string, YAML::Node> kv;
  try
  {
    const YAML::Node root = YAML::LoadFile(path);
    if (root.IsNull())
      return kv;
    if (!root.IsMap())
      throw std::invalid_argument("parameter file " + path + ": expected a map of parameter names");
    flatten(path, root, &kv);
  }
  catch (const YAML::Exception& e)
  {
    throw std::invalid_argument("parameter file " + path + ": " + e.what());
  }
  return kv;
}

bool parseFinite(const std::string& text, double* out)
{
  size_t used = 0;
  double v = 0.0;
  try
  {
    v = std::stod(text, &used);
  }
  catch (const std::exception&)  // not a number, or out of range
  {
    return false;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    return false;
  *out = v;
  return true;
}

}  // namespace livox_surveillance
