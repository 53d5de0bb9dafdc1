// Registration (job 4): camera <- lidar from 2D-3D correspondences, source -> target cloud ICP.
#pragma once

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace livox_surveillance
{

// ---------------------------------------------------------------------------------------------
// Camera model
// ---------------------------------------------------------------------------------------------

/// Pinhole camera with OpenCV's distortion model (sensor_msgs/CameraInfo "plumb_bob" /
/// "rational_polynomial"): distortion is empty or k1 k2 p1 p2 [k3 [k4 k5 k6]] (0, 4, 5 or 8 values).
struct CameraIntrinsics
{
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::vector<double> distortion;
};

/// @brief Empty when @p cam is a camera (finite, fx, fy > 0, zero skew row, last row 0 0 1,
/// 0/4/5/8 finite distortion values), else a message naming what is wrong.
std::string validateCamera(const CameraIntrinsics& cam);

/// @brief Projects a point of the camera frame (z forward) to a pixel with OpenCV's model.
/// Hand-written as a template, with cv::projectPoints as its reference in the tests, because the
/// Ceres refinement differentiates it with Jets (cv::projectPoints cannot take them).
/// @param k fx fy cx cy; @param d the distortion (8 values, missing ones zero).
/// @return false when the point is not in front of the camera (z <= 0).
template <typename T>
bool projectPinhole(const double* k, const double* d, const T* p, T* uv)
{
  if (!(p[2] > T(0)))
    return false;
  const T x = p[0] / p[2], y = p[1] / p[2];
  const T r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const T radial = (T(1) + d[0] * r2 + d[1] * r4 + d[4] * r6) / (T(1) + d[5] * r2 + d[6] * r4 + d[7] * r6);
  const T xd = x * radial + T(2) * d[2] * x * y + d[3] * (r2 + T(2) * x * x);
  const T yd = y * radial + d[2] * (r2 + T(2) * y * y) + T(2) * d[3] * x * y;
  uv[0] = k[0] * xd + k[2];
  uv[1] = k[1] * yd + k[3];
  return true;
}

/// The camera unpacked for projectPinhole(): fx fy cx cy and 8 distortion values.
struct PinholeParams
{
  std::array<double, 4> k{};
  std::array<double, 8> d{};
  explicit PinholeParams(const CameraIntrinsics& cam);
  /// @brief Pixel of a camera-frame point; false behind the camera.
  bool project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv) const;
};

// ---------------------------------------------------------------------------------------------
// Coarse: camera <- lidar from 2D-3D correspondences
// ---------------------------------------------------------------------------------------------

/// One image pixel and the lidar point (sensor frame, metres) seen there.
struct Correspondence2D3D
{
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

struct PnpOptions
{
  double ransac_threshold_px = 8.0;  ///< RANSAC inlier threshold of cv::solvePnPRansac
  int ransac_iterations = 2000;
  double ransac_confidence = 0.999;
  double refine_threshold_px = 0.0;  ///< inlier gate after refinement; 0: median + mad_k MAD, at least 1 px
  double mad_k = 4.0;
  double huber_px = 1.0;  ///< Huber scale of the Ceres refinement
  int min_inliers = 6;
};

/// Outcome of solvePnp(). A pose is valid only when ok is true; otherwise message says why.
struct PnpResult
{
  bool ok = false;
  std::string message;
  Eigen::Isometry3d camera_from_lidar = Eigen::Isometry3d::Identity();  ///< maps lidar points into the camera
  double rmse_px = 0.0;                                                  ///< over the inliers, after refinement
  size_t inliers = 0;
  std::vector<bool> inlier_mask;
  /// Pose covariance from Ceres in the tangent space: rotation (rad, 3) then translation (m, 3),
  /// scaled by the residual variance of the inliers.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  bool covariance_ok = false;
};

/// @brief EPnP in RANSAC (cv::solvePnPRansac, SOLVEPNP_EPNP), then a Ceres reprojection
/// refinement over the inliers (Huber loss, quaternion x R^3 manifold), inliers re-gated by the
/// distribution of the refined residuals, and the covariance from ceres::Covariance.
/// Refuses (ok false, clear message): fewer than 4 correspondences, non-finite values, a camera
/// that is not one, collinear points, too few inliers, inliers behind the camera.
PnpResult solvePnp(const std::vector<Correspondence2D3D>& corr, const CameraIntrinsics& cam,
                   const PnpOptions& options = PnpOptions());

// ---------------------------------------------------------------------------------------------
// Fine: source -> target cloud registration
// ---------------------------------------------------------------------------------------------

enum class RegistrationMethod
{
  PclPointToPoint,  ///< pcl::IterativeClosestPoint
  PclPointToPlane,  ///< pcl::IterativeClosestPointWithNormals
  PyramidCeres,     ///< the default: voxel pyramid, FLANN association, Ceres point-to-plane, MAD gate
};

/// @brief "point_to_point", "point_to_plane", "pyramid_ceres" (the default).
std::string methodName(RegistrationMethod m);
/// @throws std::invalid_argument naming the known methods.
RegistrationMethod methodFromName(const std::string& name);
/// @brief Names accepted by methodFromName().
std::vector<std::string> methodNames();

struct CloudRegistrationOptions
{
  RegistrationMethod method = RegistrationMethod::PyramidCeres;
  double max_correspondence_m = 1.0;  ///< pairs farther apart are not associated (finest level)
  int max_iterations = 50;            ///< per pyramid level, and for the PCL methods
  double tolerance_rad = 1e-5;        ///< converged when the update is below both tolerances
  double tolerance_m = 1e-4;
  double mad_k = 3.0;                 ///< inlier gate: |r| <= median(|r|) + mad_k * 1.4826 MAD(|r|)
  double huber_m = 0.02;              ///< Huber scale of the Ceres finish (metres)
  int normal_neighbours = 12;         ///< k of the target's normal estimation
  /// Coarse to fine (0 = full resolution). The finest level is a voxel grid on purpose: raw Livox points
  /// lie on scan lines whose k-neighbour normals are ill-defined (measured: full resolution drifts).
  std::vector<double> pyramid_voxels_m{0.4, 0.2, 0.1, 0.05};
  double min_fitness = 0.3;           ///< below: the clouds do not overlap (refused)
  double min_condition = 1e-4;        ///< below: the reference constrains too few directions (refused)
  size_t min_points = 30;
};

/// Outcome of registerClouds(). The transform is valid only when ok is true.
struct CloudRegistrationResult
{
  bool ok = false;
  std::string message;
  Eigen::Isometry3d target_from_source = Eigen::Isometry3d::Identity();  ///< maps source points into the target
  double fitness = 0.0;      ///< share of source points with a target neighbour within max_correspondence_m
  double inlier_rmse = 0.0;  ///< metres, point-to-plane (default) or point-to-point (PCL point-to-point)
  int iterations = 0;
  bool converged = false;
  double time_s = 0.0;
  /// Covariance (rotation rad, translation m), tangent space; only the default method fills it.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  bool covariance_ok = false;
};

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

/// @brief Registers @p source onto @p target starting from @p init (target <- source).
/// Non-finite points are dropped first. Refuses (ok false, clear message): too few finite points,
/// a reference that constrains fewer than 6 directions (a single plane), clouds that do not
/// overlap, an ICP that does not converge within max_iterations.
CloudRegistrationResult registerClouds(const Cloud& source, const Cloud& target, const Eigen::Isometry3d& init,
                                       const CloudRegistrationOptions& options = CloudRegistrationOptions());

/// The reference side of registerClouds() computed once (finite points, k-d trees, the pyramid
/// levels with their normals, the 6-DOF condition), for a reference registered against many times
/// (the mount monitor's stored background). Build it with prepareTarget().
struct PreparedTarget;

/// @brief Prepares @p target for registerClouds() with the pyramid, normal_neighbours, min_points
/// and min_condition of @p options. Never throws for bad clouds: a target that cannot be registered
/// against (too few points, too few constrained directions) is kept with its reason, and every
/// registerClouds() on it is refused with that message.
std::shared_ptr<const PreparedTarget> prepareTarget(const Cloud& target,
                                                    const CloudRegistrationOptions& options = CloudRegistrationOptions());

/// @brief registerClouds() against a prepared reference. When @p options' pyramid_voxels_m or
/// normal_neighbours differ from the ones it was prepared with, the reference is prepared again for
/// this call (same result, no saving).
CloudRegistrationResult registerClouds(const Cloud& source, const PreparedTarget& target, const Eigen::Isometry3d& init,
                                       const CloudRegistrationOptions& options = CloudRegistrationOptions());

/// @brief Points in @p target (finite) of a prepared reference.
size_t preparedSize(const PreparedTarget& target);

// ---------------------------------------------------------------------------------------------
// Helpers shared by the tools, tests and nodelet
// ---------------------------------------------------------------------------------------------

/// @brief Rotation angle (deg) and translation norm (m) of a * b^-1.
void poseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double* rot_deg, double* trans_m);

/// @brief Two samplings of one scene with a known motion between them: the even-indexed points
/// of @p all become @p target, the odd-indexed ones, moved by target_from_source^-1, @p source
/// (so that registering source to target should give target_from_source). On a Livox cloud in
/// firing order the two halves are two different rosette samplings.
void splitAlternatePoints(const Cloud& all, const Eigen::Isometry3d& target_from_source, Cloud* source,
                          Cloud* target);

/// @brief 4 lines of 4 numbers.
std::string formatMatrix(const Eigen::Isometry3d& t);

/// @brief Reads a 4 x 4 rigid transform (16 numbers, row-major, whitespace or commas).
/// @throws std::runtime_error naming the file and the problem (count, non-finite, not rigid).
Eigen::Isometry3d loadTransform(const std::string& path);
/// @throws std::runtime_error when the file cannot be written.
void saveTransform(const std::string& path, const Eigen::Isometry3d& t);

/// Contents of a correspondences file for solve_pnp.
struct CorrespondenceFile
{
  CameraIntrinsics camera;
  std::vector<Correspondence2D3D> correspondences;
};
/// @brief Reads `camera_matrix` (9), `distortion` (4, 5 or 8), `correspondences` ([u, v, x, y, z]...).
/// @throws std::runtime_error naming the file, key and entry.
CorrespondenceFile loadCorrespondences(const std::string& path);

/// A lidar -> camera calibration of the Livox lane-detection set (`lidarN_config.txt`).
struct LivoxCameraConfig
{
  CameraIntrinsics camera;
  Eigen::Isometry3d camera_from_lidar = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d vehicle_from_lidar = Eigen::Isometry3d::Identity();
};
/// @brief Parses the four numeric blocks (K 9, distortion 4/5, extrinsic 16, lidar extrinsic 16)
/// in order, whatever the labels. @throws std::runtime_error naming the file and the block.
LivoxCameraConfig loadLivoxCameraConfig(const std::string& path);

/// @brief Draws the lidar points that fall into @p image (BGR, drawn in place), coloured by range
/// (near red .. far blue, OpenCV's JET map over [0, max_range_m]); points whose index is set in
/// @p highlight (may be empty) are drawn red. @return the number of points drawn.
size_t drawLidarOverlay(cv::Mat* image, const Cloud& cloud, const CameraIntrinsics& cam,
                        const Eigen::Isometry3d& camera_from_lidar, double max_range_m,
                        const std::vector<bool>& highlight = {});

/// @brief xyz of a PCD file read by loadPcd() (malformed headers too); non-finite and (0,0,0)
/// no-return points dropped. @throws std::runtime_error as loadPcd().
Cloud::Ptr loadPcdCloud(const std::string& path);

}  // namespace livox_surveillance
