// Simulator scenes: analytic primitives with materials, moving along waypoints or swaying, read from YAML.
#pragma once

#include <cmath>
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
  /// A retro-reflective calibration target (static, one primitive): its returns read 151..255 on
  /// the Livox scale (151 + 104 x reflectivity) and its centre gives a 2D-3D correspondence.
  bool target = false;
  int line = 0;                ///< line in the scene file, for messages
};

/// The simulated camera (scene key `camera`), the truth of the camera registration: a pinhole
/// with OpenCV distortion (k1 k2 p1 p2 k3) at a pose in the world. The body frame is the sensor's
/// convention (x forward along the optical axis, y left, z up); see sim_camera.h for the optical frame.
struct SceneCamera
{
  int width = 1280, height = 720;
  double fx = 1000.0, fy = 1000.0, cx = 640.0, cy = 360.0;
  std::vector<double> distortion{-0.12, 0.03, 0.0005, -0.0003, 0.0};
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< world
  double roll = 0.0, pitch = 0.0, yaw = 0.0;           ///< rad, body -> world
  bool given = false;  ///< false: placed beside the sensor (0.3 m left, 0.15 m below, turned 3 deg yaw, 2 deg pitch)
};

/// The reference survey (scene key `reference`): a site frame and a survey scanner that sees the
/// static scene from its own pose, so its cloud overlaps the lidar's view only in part.
struct SceneReference
{
  Eigen::Vector3d site_origin = Eigen::Vector3d(5.0, -3.0, 0.0);  ///< world position of the site frame's origin
  double site_yaw = 20.0 * M_PI / 180.0;                          ///< rad, site axes turned about the world's z
  Eigen::Vector3d survey_position = Eigen::Vector3d::Zero();      ///< world
  double survey_roll = 0.0, survey_pitch = 0.0, survey_yaw = 0.0;  ///< rad, scanner -> world (sensor convention)
  double fov_azimuth_deg = 70.0, fov_elevation_deg = 77.0;        ///< the scanner's window
  double step_deg = 0.2;                                          ///< angular step of the survey grid
  bool given = false;  ///< false: the scanner 0.5 m right of the sensor, turned 35 deg yaw (about half the view shared)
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
  SceneCamera camera;
  SceneReference reference;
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
