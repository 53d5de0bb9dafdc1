// Static parameter loading with validation and clear messages.
#include "livox_surveillance/ros/params.h"

namespace livox_surveillance
{
namespace
{
constexpr double kDeg = M_PI / 180.0;

std::string where(const ros::NodeHandle& pnh, const std::string& name)
{
  return "parameter " + pnh.resolveName(name) + ": ";
}
}  // namespace

LatticeSpec loadLattice(const ros::NodeHandle& pnh)
{
  std::string sensor = "avia";
  pnh.param<std::string>("sensor", sensor, sensor);
  LatticeSpec preset;
  try
  {
    preset = latticePreset(sensor);
  }
  catch (const std::invalid_argument& e)
  {
    throw std::invalid_argument(where(pnh, "sensor") + e.what());
  }
  double fov_az = (preset.azimuth_max - preset.azimuth_min) / kDeg;
  double fov_el = (preset.elevation_max - preset.elevation_min) / kDeg;
  double c_az = (preset.azimuth_max + preset.azimuth_min) / 2 / kDeg;
  double c_el = (preset.elevation_max + preset.elevation_min) / 2 / kDeg;
  int width = preset.width, height = preset.height;
  pnh.param("fov_azimuth", fov_az, fov_az);
  pnh.param("fov_elevation", fov_el, fov_el);
  pnh.param("azimuth_center", c_az, c_az);
  pnh.param("elevation_center", c_el, c_el);
  pnh.param("width", width, width);
  pnh.param("height", height, height);
  LatticeSpec spec = makeLattice(sensor, fov_az, fov_el, width, height, c_az, c_el);
  const std::string err = validateLattice(spec);
  if (!err.empty())
    throw std::invalid_argument("lattice parameters (" + pnh.resolveName("sensor") + ", fov_*, width, height): " + err);
  return spec;
}

AssemblerOptions loadAssemblerOptions(const ros::NodeHandle& pnh)
{
  AssemblerOptions o;
  pnh.param("integration_time", o.integrator.window, o.integrator.window);
  pnh.param("late_tolerance", o.integrator.late_tolerance, o.integrator.late_tolerance);
  pnh.param("reset_jump", o.integrator.reset_jump, o.integrator.reset_jump);
  pnh.param("max_time_jump", o.integrator.max_time_jump, o.integrator.max_time_jump);
  pnh.param<std::string>("time_field", o.time_field, o.time_field);
  int max_points = static_cast<int>(o.max_points_per_message);
  pnh.param("max_points_per_message", max_points, max_points);
  if (max_points < 1)
    throw std::invalid_argument(where(pnh, "max_points_per_message") + "must be at least 1, got " +
                                std::to_string(max_points));
  o.max_points_per_message = static_cast<size_t>(max_points);
  pnh.param<std::string>("frame_id", o.frame_id, o.frame_id);
  const std::string err = o.validate();
  if (!err.empty())
    throw std::invalid_argument("parameters of " + pnh.getNamespace() + ": " + err);
  return o;
}

}  // namespace livox_surveillance
