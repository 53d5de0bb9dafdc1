// The NRCS lidar simulator: ray casting a scene along a scan pattern, with sensor noise and ground truth.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "livox_surveillance/scan_pattern.h"
#include "livox_surveillance/scene.h"
#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{

struct SimulatorOptions
{
  uint64_t seed = 1;
  double range_noise = 0.02;            ///< m, 1 sigma (Avia data sheet: 2 cm at 20 m)
  double angular_jitter = 0.0005;       ///< rad, 1 sigma per axis (~0.03 deg, the beam's fine divergence)
  double max_range_at_10 = 190.0;       ///< m, detection range at 10 % reflectivity (Avia: 190 m)
  double min_range = 0.1;               ///< m, closer surfaces give no return
  double dropout = 0.001;               ///< probability of a no-return on any surface
  double time_slice = 0.001;            ///< s, object poses are updated this often (1.5 mm at walking speed)
  /// A knock on the mount: from scene time knock_time (s; negative: never) the sensor is turned
  /// by knock_yaw_deg about the world's vertical through its origin (sensorPoseAt() is the truth).
  double knock_time = -1.0;
  double knock_yaw_deg = 1.0;

  /// @brief Empty when usable, else a message naming the bad value.
  std::string validate() const;
};

/// One simulated return, as the driver would report it plus its ground truth.
struct SimPoint
{
  float x = 0.f, y = 0.f, z = 0.f;  ///< sensor frame, m; (0,0,0) for a no-return, as the driver publishes it
  uint8_t reflectivity = 0;         ///< Livox scale: 0..150 diffuse reflectivity 0..100 %
  uint8_t tag = 0;                  ///< Livox tag: bits 2-3 = 10 ("intensity: moderate noise") near max range
  uint8_t line = 0;                 ///< beam
  uint8_t label = 0;                ///< ground truth: 1 on a dynamic object (moving or stopped), else 0
  uint16_t instance = 0;            ///< ground truth: the dynamic object's instance id (1..), else 0
  int16_t object = -1;              ///< index of the scene object hit, -1 for a no-return
};

/// Ray casts a scene along a scan source, in the scene's weather (sim_weather.h): weather returns
/// carry label 0, instance kWeatherInstance and object kWeatherObject. In dual-return mode points
/// 2k and 2k+1 are the first and the second return of shot k (tag bits 4-5: 01, 10); the shot rate
/// is then half the point rate (the real Avia doubles the point rate instead). Point i fires at i / pointRate() s of scene time.
/// Everything about point i (noise, dropouts, leaves) comes from a counter-based random stream
/// keyed by (seed, i), so results do not depend on how a run is cut into calls.
class Simulator
{
public:
  /// @throws std::invalid_argument for invalid options.
  Simulator(Scene scene, ScanSource scan, const SimulatorOptions& options);

  /// @brief Simulates points first .. first + count - 1 into @p out (resized to count).
  void simulate(uint64_t first, size_t count, std::vector<SimPoint>* out) const;

  /// @brief Scene time of point @p index in ns.
  int64_t pointTimeNs(uint64_t index) const;
  /// @brief First point fired at or after scene time @p t_ns.
  uint64_t firstIndexAt(int64_t t_ns) const;

  /// @brief The true object-free background as seen through the centre of each lattice pixel:
  /// the static scene only, canopies at rest, no noise. CV_32FC1 metres, NaN where nothing is
  /// within range.
  cv::Mat backgroundImage(const LatticeSpec& lattice) const;

  /// @brief Range (m) along a sensor-frame direction in the background scene (no dynamic
  /// objects, canopies at rest, no noise); NaN when nothing is hit.
  /// @param[out] object when not null, the index of the scene object hit, -1 for none.
  double backgroundRange(const Eigen::Vector3d& dir_sensor, int* object = nullptr) const;

  /// @brief sensor -> world at scene time @p t (s): the scene's mounting, turned by the knock once
  /// it has happened.
  Eigen::Isometry3d sensorPoseAt(double t) const;

  /// @brief Poses of all objects at scene time @p t (s), indexed like scene().objects.
  std::vector<ObjectPose> poses(double t) const;

  const Scene& scene() const { return scene_; }
  const ScanSource& scan() const { return scan_; }
  const SimulatorOptions& options() const { return options_; }

private:
  struct PartState;
  struct ObjectState;
  void prepare(double t, bool background, std::vector<ObjectState>* states) const;
  double cast(const std::vector<ObjectState>& states, const Eigen::Vector3d& d, uint64_t rng, int* object,
              double* reflectivity, double* cos_incidence) const;

  Scene scene_;
  ScanSource scan_;
  SimulatorOptions options_;
  Eigen::Matrix3d sensor_rotation_;
  Eigen::Matrix3d knocked_rotation_;  // sensor_rotation_ after the knock
  uint64_t knock_index_;              // first point fired after the knock (max: never)
  Eigen::Vector3d sensor_origin_;
  uint64_t slice_points_;
  std::vector<Eigen::Vector2d> sway_phase_;  // per object part, flattened, for deterministic phases
  /// Casts point @p index (one return of its shot), weather included.
  void shoot(const std::vector<ObjectState>& states, uint64_t index, SimPoint* p) const;
};

}  // namespace livox_surveillance
