// What the simulator gives the registration, with its truth: a camera (intrinsics, distortion,
// pose, a rendered image), 2D-3D correspondences from retro-reflective targets, and a survey
// reference cloud of the static scene in a site frame.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "livox_surveillance/registration.h"
#include "livox_surveillance/simulator.h"

namespace livox_surveillance
{

/// @brief K and distortion of the scene's camera (OpenCV / CameraInfo plumb_bob conventions).
CameraIntrinsics sceneIntrinsics(const SceneCamera& camera);

/// @brief camera -> world, the camera frame being the optical one (z along the optical axis,
/// x right, y down in the image), as OpenCV and sensor_msgs/CameraInfo use it.
Eigen::Isometry3d worldFromCamera(const SceneCamera& camera);

/// @brief site -> world of the scene's reference survey.
Eigen::Isometry3d worldFromSite(const SceneReference& reference);

/// Truth of the registration at scene time t (the knock changes the lidar's pose, not the camera's).
struct RegistrationTruth
{
  Eigen::Isometry3d camera_from_lidar = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d site_from_lidar = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d site_from_camera = Eigen::Isometry3d::Identity();  ///< the camera's surveyed pose
};
RegistrationTruth registrationTruth(const Simulator& sim, double t);

struct TargetOptions
{
  double pixel_noise = 1.0;      ///< px, 1 sigma, added to the true projected centre
  double wrong_matches = 0.0;    ///< share of correspondences whose pixel is replaced by a random one
  double observe_time = 2.0;     ///< s of lidar returns (from scene time 0) averaged per target
  size_t min_returns = 20;       ///< fewer returns on a target: it gives no correspondence
  double min_reflectivity = 200;  ///< returns below this (Livox scale) are not counted as the target's
  uint64_t seed = 1;

  /// @brief Empty when usable, else a message naming the bad value.
  std::string validate() const;
};

/// One calibration target as both sensors see it.
struct TargetObservation
{
  int object = -1;                                          ///< index in scene().objects
  Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();   ///< true centre
  Eigen::Vector3d centre_lidar = Eigen::Vector3d::Zero();   ///< estimated from the lidar's returns, sensor frame
  size_t returns = 0;                                       ///< lidar returns used
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();          ///< true centre through the camera (with distortion)
  bool in_image = false;                                    ///< the pixel lies in the image, in front of the camera
};

/// @brief Every target of the scene: its centre estimated from the simulator's own returns on it
/// over [0, observe_time) (reflectivity >= min_reflectivity; the centroid of the returns projected on their
/// least-squares plane, so lidar noise is real), and its true centre projected into the camera.
/// @throws std::invalid_argument for invalid options.
std::vector<TargetObservation> observeTargets(const Simulator& sim, const TargetOptions& options);

/// @brief Correspondences (pixel, lidar point) of the targets seen by both sensors: pixel noise
/// added, round(wrong_matches x n) of them given a uniformly random pixel instead (marked in @p wrong).
/// @throws std::invalid_argument for invalid options.
std::vector<Correspondence2D3D> targetCorrespondences(const std::vector<TargetObservation>& targets,
                                                      const SceneCamera& camera, const TargetOptions& options,
                                                      std::vector<bool>* wrong = nullptr);

/// @brief solve_pnp's YAML (camera_matrix, distortion, correspondences) of @p corr.
std::string correspondencesYaml(const CameraIntrinsics& camera, const std::vector<Correspondence2D3D>& corr);

/// @brief The camera's image of the static scene (BGR, camera size): ray cast from the camera
/// through every @p step-th pixel (distortion applied by cv::undistortPoints), grey by the
/// surface's reflectivity dimmed with range, retro-reflective targets white, sky blue.
/// @throws std::invalid_argument when step is not in [1, 64].
cv::Mat renderCameraImage(const Simulator& sim, int step = 4);

struct SurveyOptions
{
  double noise = 0.01;  ///< m, 1 sigma per axis
  uint64_t seed = 1;
  std::string validate() const;
};

/// @brief The reference survey: the static scene (no dynamic objects, canopies at rest) ray cast
/// from the scene's survey scanner on a grid of step_deg over its window, Gaussian noise added,
/// in the site frame. @throws std::invalid_argument for invalid options.
Cloud surveyCloud(const Simulator& sim, const SurveyOptions& options);

}  // namespace livox_surveillance
