// The pipeline's static parameters, read through ParamSource; the YAML source of the offline tools.
#include "livox_surveillance/pipeline_params.h"

#include "livox_surveillance/param_file.h"
#include "livox_surveillance/sim_weather.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace livox_surveillance
{

LatticeSpec loadLattice(const ParamSource& params)
{
  std::string sensor = "avia";
  params.get("sensor", &sensor);
  LatticeSpec preset;
  try
  {
    preset = latticePreset(sensor);
  }
  catch (const std::invalid_argument& e)
  {
    throw std::invalid_argument(params.describe("sensor") + ": " + e.what());
  }
  constexpr double deg = M_PI / 180.0;
  double fov_az = (preset.azimuth_max - preset.azimuth_min) / deg;
  double fov_el = (preset.elevation_max - preset.elevation_min) / deg;
  double c_az = (preset.azimuth_max + preset.azimuth_min) / 2 / deg;
  double c_el = (preset.elevation_max + preset.elevation_min) / 2 / deg;
  int width = preset.width, height = preset.height;
  params.get("fov_azimuth", &fov_az);
  params.get("fov_elevation", &fov_el);
  params.get("azimuth_center", &c_az);
  params.get("elevation_center", &c_el);
  params.get("width", &width);
  params.get("height", &height);
  LatticeSpec spec = makeLattice(sensor, fov_az, fov_el, width, height, c_az, c_el);
  const std::string err = validateLattice(spec);
  if (!err.empty())
    throw std::invalid_argument(params.describeAll() + ": lattice (" + params.describe("sensor") +
                                ", fov_*, width, height): " + err);
  return spec;
}

IntegratorParams loadIntegratorParams(const ParamSource& params, const IntegratorParams& defaults)
{
  IntegratorParams o = defaults;
  params.get("integration_time", &o.integrator.window);
  params.get("late_tolerance", &o.integrator.late_tolerance);
  params.get("reset_jump", &o.integrator.reset_jump);
  params.get("max_time_jump", &o.integrator.max_time_jump);
  params.get("time_field", &o.time_field);
  int max_points = static_cast<int>(o.max_points_per_message);
  if (params.get("max_points_per_message", &max_points) && max_points < 1)
    throw std::invalid_argument(params.describe("max_points_per_message") + ": must be at least 1, got " +
                                std::to_string(max_points));
  o.max_points_per_message = static_cast<size_t>(max_points);
  params.get("frame_id", &o.frame_id);
  const std::string err = o.validate();
  if (!err.empty())
    throw std::invalid_argument(params.describeAll() + ": " + err);
  return o;
}

SegmenterConfig loadSegmenterConfig(const ParamSource& params, bool tunables)
{
  SegmenterConfig c;
  int max_points = static_cast<int>(c.max_points);
  if (params.get("max_points", &max_points) && max_points < 1)
    throw std::invalid_argument(params.describe("max_points") + ": must be at least 1, got " +
                                std::to_string(max_points));
  c.max_points = static_cast<size_t>(max_points);
  if (tunables)
  {
    double v = 0.0;
    if (params.get("filter_enabled", &v))  // the name of refinement_enabled before 0.2; the new name wins
      setSegmenterParam(&c, "refinement_enabled", v);
    for (const std::string& name : segmenterParamNames())
      if (params.get(name, &v))
        setSegmenterParam(&c, name, v);
  }
  const std::string err = c.validate();
  if (!err.empty())
    throw std::invalid_argument(params.describeAll() + ": " + err);
  return c;
}

const std::vector<std::string>& pipelineParamNames()
{
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {
        // lattice (integrator, segmenter, simulator's background image)
        "sensor", "fov_azimuth", "fov_elevation", "azimuth_center", "elevation_center", "width", "height",
        // frame integrator
        "integration_time", "late_tolerance", "reset_jump", "max_time_jump", "time_field", "max_points_per_message",
        "frame_id",
        "input_type", "publish_frame_addresses",
        // background segmenter, besides its tunables
        "max_points", "model_path", "autosave_interval", "background_cloud_rate",
        "filter_enabled",  // refinement_enabled before its rename
        // the nodelet manager's own (multi_sensor.launch sets it): in a rosparam dump of a pipeline
        "num_worker_threads",
        // simulator
        "scene", "seed", "format", "publish_freq", "world_frame", "range_noise", "angular_jitter", "dropout",
        "scan_pattern", "speed", "duration", "publish_clock", "start_time", "knock_time", "knock_yaw_deg", "replay_period",
        // simulator: weather over the scene's, the switch (the numbers: WeatherFlags::numbers(), below)
        "dual_return",
        // simulator: camera, targets and survey reference for the registration (sim_camera_ros.h)
        "camera", "camera_rate", "pixel_noise", "wrong_matches", "target_time", "reference", "site_frame",
        "reference_noise", "camera_pose_frame",
        // background interpolator (its tunables, cfg/BackgroundInterpolator.cfg)
        "behind_object", "detection_timeout", "epsilon", "extrapolate", "inpaint_radius", "margin", "method",
        "memory_behind_tolerance", "min_area", "min_hits", "object_memory", "object_tolerance", "publish_rate", "surface_tolerance",
        // registration (static, then cfg/Registration.cfg)
        "alarm_rotation_deg", "alarm_translation_m", "camera_frame", "correspondences_file", "initial_transform",
        "lidar_frame", "monitor_interval", "reference_file", "reference_frame", "reset_service", "huber", "huber_px",
        "reference_from_camera", "reference_as_child", "monitor_window", "monitor_voxel",
        "mad_k", "max_correspondence", "max_iterations", "min_fitness", "ransac_threshold_px"};
    n.insert(n.end(), segmenterParamNames().begin(), segmenterParamNames().end());
    for (const WeatherFlags::Number& f : WeatherFlags::numbers())
      n.push_back(f.name);
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  }();
  return names;
}

namespace
{
// A flattened YAML map; a value of the wrong type throws, naming the file and key.
class YamlParamSource : public ParamSource
{
public:
  YamlParamSource(const std::string& path, std::map<std::string, YAML::Node> values)
    : path_(path), values_(std::move(values))
  {
  }

  bool get(const std::string& name, double* value) const override
  {
    const YAML::Node* n = find(name);
    if (!n)
      return false;
    bool b;
    if (!YAML::convert<double>::decode(*n, *value) && YAML::convert<bool>::decode(*n, b))
      *value = b ? 1.0 : 0.0;  // true / false for the switches
    else
      *value = as<double>(name, *n);
    return true;
  }
  bool get(const std::string& name, int* value) const override { return read(name, value); }
  bool get(const std::string& name, bool* value) const override { return read(name, value); }
  bool get(const std::string& name, std::string* value) const override { return read(name, value); }
  std::string describe(const std::string& name) const override
  {
    return "parameter file " + path_ + ", key '" + name + "'";
  }
  std::string describeAll() const override { return "parameter file " + path_; }

private:
  const YAML::Node* find(const std::string& name) const
  {
    const auto it = values_.find(name);
    return it == values_.end() ? nullptr : &it->second;
  }
  template <typename T>
  T as(const std::string& name, const YAML::Node& n) const
  {
    try
    {
      return n.as<T>();
    }
    catch (const YAML::Exception& e)
    {
      throw std::invalid_argument(describe(name) + ": bad value (" + e.what() + ")");
    }
  }
  template <typename T>
  bool read(const std::string& name, T* value) const
  {
    const YAML::Node* n = find(name);
    if (n)
      *value = as<T>(name, *n);
    return n != nullptr;
  }

  std::string path_;
  std::map<std::string, YAML::Node> values_;
};
}  // namespace

PipelineParams loadPipelineYaml(const std::string& path)
{
  PipelineParams p;
  std::map<std::string, YAML::Node> kv = loadParamFile(path);
  const std::vector<std::string>& known = pipelineParamNames();
  for (const auto& e : kv)
    if (!std::binary_search(known.begin(), known.end(), e.first))
      throw std::invalid_argument("parameter file " + path + ", key '" + e.first +
                                  "': unknown parameter (not read by any of the pipeline's nodelets)");
  const YamlParamSource source(path, std::move(kv));
  p.lattice = loadLattice(source);
  static_cast<IntegratorParams&>(p) = loadIntegratorParams(source);
  p.segmenter = loadSegmenterConfig(source, true);
  source.get("model_path", &p.model_path);
  return p;
}

}  // namespace livox_surveillance
