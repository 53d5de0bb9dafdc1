// YAML loading of the pipeline parameters for offline tools (the nodelets use ~params).
#include "livox_surveillance/pipeline_params.h"

#include <cmath>
#include <map>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace livox_surveillance
{
namespace
{
void flatten(const YAML::Node& node, std::map<std::string, YAML::Node>* out)
{
  for (const auto& kv : node)
  {
    if (kv.second.IsMap())
      flatten(kv.second, out);
    else
      (*out)[kv.first.as<std::string>()] = kv.second;
  }
}
}  // namespace

PipelineParams loadPipelineYaml(const std::string& path)
{
  YAML::Node root;
  try
  {
    root = YAML::LoadFile(path);
  }
  catch (const YAML::Exception& e)
  {
    throw std::invalid_argument("parameter file " + path + ": " + e.what());
  }
  PipelineParams p;
  if (root.IsNull())
    return p;
  if (!root.IsMap())
    throw std::invalid_argument("parameter file " + path + ": expected a map of parameter names");
  std::map<std::string, YAML::Node> kv;
  flatten(root, &kv);
  auto where = [&](const std::string& k) { return "parameter file " + path + ", key '" + k + "': "; };
  try
  {
    if (kv.count("sensor"))
      p.lattice = latticePreset(kv.at("sensor").as<std::string>());
  }
  catch (const std::exception& e)
  {
    throw std::invalid_argument(where("sensor") + e.what());
  }
  constexpr double deg = M_PI / 180.0;
  double fov_az = (p.lattice.azimuth_max - p.lattice.azimuth_min) / deg;
  double fov_el = (p.lattice.elevation_max - p.lattice.elevation_min) / deg;
  double c_az = (p.lattice.azimuth_max + p.lattice.azimuth_min) / 2 / deg;
  double c_el = (p.lattice.elevation_max + p.lattice.elevation_min) / 2 / deg;
  int width = p.lattice.width, height = p.lattice.height;
  for (const auto& e : kv)
  {
    const std::string& k = e.first;
    try
    {
      if (k == "sensor")
        continue;
      else if (k == "fov_azimuth") fov_az = e.second.as<double>();
      else if (k == "fov_elevation") fov_el = e.second.as<double>();
      else if (k == "azimuth_center") c_az = e.second.as<double>();
      else if (k == "elevation_center") c_el = e.second.as<double>();
      else if (k == "width") width = e.second.as<int>();
      else if (k == "height") height = e.second.as<int>();
      else if (k == "integration_time") p.integrator.window = e.second.as<double>();
      else if (k == "late_tolerance") p.integrator.late_tolerance = e.second.as<double>();
      else if (k == "reset_jump") p.integrator.reset_jump = e.second.as<double>();
      else if (k == "max_time_jump") p.integrator.max_time_jump = e.second.as<double>();
      else if (k == "time_field") p.time_field = e.second.as<std::string>();
      else if (k == "max_points") p.segmenter.max_points = e.second.as<size_t>();
      else
      {
        double v;
        try
        {
          v = e.second.as<double>();
        }
        catch (const YAML::Exception&)
        {
          v = e.second.as<bool>() ? 1.0 : 0.0;  // true / false for the switches
        }
        if (!setSegmenterParam(&p.segmenter, k, v))
          throw std::invalid_argument("unknown parameter");
      }
    }
    catch (const YAML::Exception& ex)
    {
      throw std::invalid_argument(where(k) + "bad value (" + ex.what() + ")");
    }
    catch (const std::invalid_argument& ex)
    {
      throw std::invalid_argument(where(k) + ex.what());
    }
  }
  const std::string name = p.lattice.name;
  p.lattice = makeLattice(name, fov_az, fov_el, width, height, c_az, c_el);
  std::string err = validateLattice(p.lattice);
  if (err.empty())
    err = p.integrator.validate();
  if (err.empty())
    err = p.segmenter.validate();
  if (!err.empty())
    throw std::invalid_argument("parameter file " + path + ": " + err);
  return p;
}

}  // namespace livox_surveillance
