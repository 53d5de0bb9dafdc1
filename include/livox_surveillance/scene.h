// Simulator scenes: analytic primitives with materials, moving along waypoints or swaying, read from YAML.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "livox_surveillance/sim_weather.h"

namespace livox_surveillance
{

/// A scene file that cannot be used; what() names the file, the key and the line.
class SceneError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

enum class Shape
{
  kPlane,      ///< rectangle in its local x-y plane, normal +z; size = (length x, length y, -)
  kBox,        ///< size = full extents along local x, y, z
  kCylinder,   ///< axis local z; size = (radius, radius, height)
  kSphere,     ///< size = (radius, radius, radius)
  kEllipsoid   ///< size = semi-axes along local x, y, z
};

/// @brief "plane", "box", ... for messages and docs.
const char* shapeName(Shape shape);

/// Swaying of vegetation: the part's centre oscillates with the wind and rays either pass
/// through gaps between leaves or stop at a random depth inside the canopy.
struct Sway
{
  double amplitude = 0.0;  ///< m, peak displacement of the canopy centre
  double frequency = 0.0;  ///< Hz of the main oscillation (a second one runs at 1.37x)
  double porosity = 0.0;   ///< probability that a ray passes through the canopy's shell
  double depth = 0.0;      ///< m, returns lie uniformly up to this far inside the shell

  bool active() const { return amplitude > 0.0 || porosity > 0.0 || depth > 0.0; }
};

/// One primitive of an object, placed in the object's frame.
struct Part
{
  Shape shape = Shape::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();      ///< in the object's frame
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< part -> object frame
  double reflectivity = 0.2;  ///< diffuse reflectivity, 0..1
  Sway sway;

  /// @brief Radius of a sphere around offset that holds the part (with its sway).
  double boundingRadius() const;
};

struct Waypoint
{
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double speed = 1.0;  ///< m/s on the way to the next waypoint
  double pause = 0.0;  ///< s spent standing here before moving on
};

/// A rigid object: static background, or dynamic (ground-truth foreground with an instance id).
struct SceneObject
{
  std::string name;
  bool dynamic = false;
  int instance = 0;  ///< 1.. for dynamic objects, 0 for the static scene
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< of a static object
  double roll = 0.0, pitch = 0.0, yaw = 0.0;           ///< rad; a moving object's yaw adds to its heading
  std::vector<Part> parts;
  std::vector<Waypoint> path;  ///< empty: the object stays at position
  bool loop = false;           ///< after the last waypoint, walk back to the first and repeat
  double start_time = 0.0;     ///< s the object waits at the first waypoint before its path starts
  int line = 0;                ///< line in the scene file, for messages
};

/// Where an object is at a time.
struct ObjectPose
{
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;  ///< rad, heading including the object's own yaw
  bool moving = false;

  /// @brief object -> world transform (the object's roll and pitch are applied before its yaw).
  Eigen::Isometry3d transform(const SceneObject& object) const;
};

/// A whole scene: the sensor's mounting and the objects.
struct Scene
{
  std::string name;
  std::string source;  ///< file it was read from
  std::string sensor = "avia";
  Eigen::Vector3d sensor_position = Eigen::Vector3d::Zero();
  double sensor_roll = 0.0, sensor_pitch = 0.0, sensor_yaw = 0.0;  ///< rad
  std::vector<SceneObject> objects;
  Weather weather;  ///< the scene file's `weather:` block (rain, snow, fog, dust, wind, dual return)

  /// @brief sensor -> world transform.
  Eigen::Isometry3d sensorPose() const;
  /// @brief Number of dynamic objects (instances are 1..count).
  int dynamicCount() const;
};

/// @brief Reads and validates a scene file.
/// @throws SceneError naming the file, the key and the line of the first problem; nothing is
/// returned half-read.
Scene loadScene(const std::string& path);

/// @brief Parses scene YAML text; @p source names it in messages.
Scene parseScene(const std::string& yaml_text, const std::string& source);

/// @brief Pose of an object at scene time @p t (s): following its path (waiting, walking at
/// each waypoint's speed, pausing, looping) or fixed.
ObjectPose objectPose(const SceneObject& object, double t);

/// @brief Total time of one pass of an object's path (pauses included; a looping path includes
/// the way back to the first waypoint). 0 for a fixed object.
double pathDuration(const SceneObject& object);

/// @brief Signed distance (m) from a point in the part's own frame to the part's surface
/// (negative inside). Exact for plane, box, cylinder and sphere; for ellipsoids the usual
/// first-order estimate, exact on the surface.
double partSignedDistance(const Part& part, const Eigen::Vector3d& p_part);

/// @brief Distance from a world point to the nearest surface of an object at @p pose, with
/// canopies at rest.
double distanceToObject(const SceneObject& object, const ObjectPose& pose, const Eigen::Vector3d& p_world);

}  // namespace livox_surveillance
