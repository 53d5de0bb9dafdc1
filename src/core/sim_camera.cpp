// The simulator's registration truth: camera, target correspondences, camera image, survey cloud.
//
// Everything is ray cast by the simulator itself (a copy of it with its "sensor" placed at the
// camera or at the survey scanner), so the camera sees and the survey measures the same scene
// the lidar scans.
#include "livox_surveillance/sim_camera.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{
namespace
{
Eigen::Matrix3d rpy(double roll, double pitch, double yaw)
{
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// The same simulator with its sensor moved to @p world_from_eye: its rays then start there.
Simulator eyeSimulator(const Simulator& sim, const Eigen::Isometry3d& world_from_eye)
{
  Scene scene = sim.scene();
  scene.sensor_position = world_from_eye.translation();
  const Eigen::Vector3d ypr = world_from_eye.linear().eulerAngles(2, 1, 0);
  scene.sensor_yaw = ypr[0];
  scene.sensor_pitch = ypr[1];
  scene.sensor_roll = ypr[2];
  SimulatorOptions options = sim.options();
  options.knock_time = -1.0;
  return Simulator(scene, sim.scan(), options);
}

// Centre of a flat, centrally symmetric target from the returns on it: their least-squares plane
// (Eigen's PCA), then the area centroid of their convex hull in that plane (OpenCV). The hull does
// not depend on how the points are spread inside the board: the rosette is far denser near its
// centre, which biases a plain centroid by centimetres across a board.
Eigen::Vector3d boardCentre(const std::vector<Eigen::Vector3d>& pts)
{
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : pts)
    mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : pts)
    cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d e1 = eig.eigenvectors().col(2), e2 = eig.eigenvectors().col(1);
  std::vector<cv::Point2f> flat, hull;
  flat.reserve(pts.size());
  for (const Eigen::Vector3d& p : pts)
    flat.emplace_back(static_cast<float>((p - mean).dot(e1)), static_cast<float>((p - mean).dot(e2)));
  cv::convexHull(flat, hull);
  const cv::Moments m = cv::moments(hull);
  if (!(std::abs(m.m00) > 1e-12))
    return mean;  // degenerate (all returns on a line): the centroid is all there is
  return mean + (m.m10 / m.m00) * e1 + (m.m01 / m.m00) * e2;
}

// Centre of a target primitive in the world (the part's own origin; a plane's lies on its surface).
Eigen::Vector3d targetCentre(const SceneObject& o)
{
  return objectPose(o, 0.0).transform(o) * o.parts.front().offset;
}
}  // namespace

CameraIntrinsics sceneIntrinsics(const SceneCamera& c)
{
  CameraIntrinsics cam;
  cam.K << c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0;
  cam.distortion = c.distortion;
  return cam;
}

Eigen::Isometry3d worldFromCamera(const SceneCamera& c)
{
  // Optical axes in the body frame (x forward, y left, z up): x_opt = -y, y_opt = -z, z_opt = x.
  Eigen::Matrix3d body_from_optical;
  body_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rpy(c.roll, c.pitch, c.yaw) * body_from_optical;
  t.translation() = c.position;
  return t;
}

Eigen::Isometry3d worldFromSite(const SceneReference& r)
{
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(r.site_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = r.site_origin;
  return t;
}

RegistrationTruth registrationTruth(const Simulator& sim, double t)
{
  const Scene& s = sim.scene();
  const Eigen::Isometry3d world_from_lidar = sim.sensorPoseAt(t);
  const Eigen::Isometry3d site_from_world = worldFromSite(s.reference).inverse();
  RegistrationTruth truth;
  truth.camera_from_lidar = worldFromCamera(s.camera).inverse() * world_from_lidar;
  truth.site_from_lidar = site_from_world * world_from_lidar;
  truth.site_from_camera = site_from_world * worldFromCamera(s.camera);
  return truth;
}

std::string TargetOptions::validate() const
{
  std::ostringstream err;
  if (!std::isfinite(pixel_noise) || pixel_noise < 0.0 || pixel_noise > 100.0)
    err << "pixel_noise must be in [0, 100] px, got " << pixel_noise;
  else if (!std::isfinite(wrong_matches) || wrong_matches < 0.0 || wrong_matches > 1.0)
    err << "wrong_matches must be a share in [0, 1], got " << wrong_matches;
  else if (!std::isfinite(observe_time) || observe_time <= 0.0 || observe_time > 60.0)
    err << "observe_time must be in (0, 60] s, got " << observe_time;
  else if (min_returns < 3)
    err << "min_returns must be at least 3, got " << min_returns;
  else if (!std::isfinite(min_reflectivity) || min_reflectivity < 0.0 || min_reflectivity > 255.0)
    err << "min_reflectivity must be in [0, 255], got " << min_reflectivity;
  return err.str();
}

std::vector<TargetObservation> observeTargets(const Simulator& sim, const TargetOptions& options)
{
  const std::string err = options.validate();
  if (!err.empty())
    throw std::invalid_argument("target options: " + err);
  const Scene& scene = sim.scene();
  std::vector<TargetObservation> out;
  std::vector<int> slot(scene.objects.size(), -1);
  const Eigen::Isometry3d camera_from_world = worldFromCamera(scene.camera).inverse();
  const PinholeParams pinhole(sceneIntrinsics(scene.camera));
  for (size_t i = 0; i < scene.objects.size(); ++i)
  {
    if (!scene.objects[i].target)
      continue;
    TargetObservation t;
    t.object = static_cast<int>(i);
    t.centre_world = targetCentre(scene.objects[i]);
    t.in_image = pinhole.project(camera_from_world * t.centre_world, &t.pixel) && t.pixel.x() >= 0 &&
                 t.pixel.y() >= 0 && t.pixel.x() < scene.camera.width && t.pixel.y() < scene.camera.height;
    slot[i] = static_cast<int>(out.size());
    out.push_back(t);
  }
  if (out.empty())
    return out;
  // The lidar's own returns on each target, as the real sensor gives them (noise, jitter, dropouts).
  std::vector<std::vector<Eigen::Vector3d>> hits(out.size());
  const uint64_t end = sim.firstIndexAt(static_cast<int64_t>(std::llround(options.observe_time * 1e9)));
  std::vector<SimPoint> points;
  const size_t chunk = 100000;
  for (uint64_t first = 0; first < end; first += chunk)
  {
    sim.simulate(first, static_cast<size_t>(std::min<uint64_t>(chunk, end - first)), &points);
    for (const SimPoint& p : points)
      if (p.object >= 0 && slot[p.object] >= 0 && p.reflectivity >= options.min_reflectivity)
        hits[slot[p.object]].emplace_back(p.x, p.y, p.z);
  }
  for (size_t k = 0; k < out.size(); ++k)
  {
    out[k].returns = hits[k].size();
    if (hits[k].size() >= 3)
      out[k].centre_lidar = boardCentre(hits[k]);
  }
  return out;
}

std::vector<Correspondence2D3D> targetCorrespondences(const std::vector<TargetObservation>& targets,
                                                      const SceneCamera& camera, const TargetOptions& options,
                                                      std::vector<bool>* wrong)
{
  const std::string err = options.validate();
  if (!err.empty())
    throw std::invalid_argument("target options: " + err);
  std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ull + 17);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Correspondence2D3D> corr;
  for (const TargetObservation& t : targets)
  {
    if (!t.in_image || t.returns < options.min_returns)
      continue;
    Correspondence2D3D c;
    c.point = t.centre_lidar;
    c.pixel = t.pixel + options.pixel_noise * Eigen::Vector2d(noise(rng), noise(rng));
    corr.push_back(c);
  }
  std::vector<bool> is_wrong(corr.size(), false);
  const size_t n_wrong = static_cast<size_t>(std::lround(options.wrong_matches * corr.size()));
  std::vector<size_t> order(corr.size());
  for (size_t i = 0; i < order.size(); ++i)
    order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  std::uniform_real_distribution<double> u(0.0, camera.width), v(0.0, camera.height);
  for (size_t k = 0; k < n_wrong; ++k)
  {
    Correspondence2D3D& c = corr[order[k]];
    Eigen::Vector2d p;
    do  // a wrong match lands somewhere else in the image, not by chance on its own target
      p = Eigen::Vector2d(u(rng), v(rng));
    while ((p - c.pixel).norm() < 50.0);
    c.pixel = p;
    is_wrong[order[k]] = true;
  }
  if (wrong)
    *wrong = is_wrong;
  return corr;
}

std::string correspondencesYaml(const CameraIntrinsics& camera, const std::vector<Correspondence2D3D>& corr)
{
  std::ostringstream y;
  y << std::setprecision(10);
  y << "# 2D-3D correspondences of the simulator's targets: [u, v, x, y, z] (pixel, lidar point in m)\n";
  y << "camera_matrix: [";
  for (int i = 0; i < 9; ++i)
    y << (i ? ", " : "") << camera.K(i / 3, i % 3);
  y << "]\ndistortion: [";
  for (size_t i = 0; i < camera.distortion.size(); ++i)
    y << (i ? ", " : "") << camera.distortion[i];
  y << "]\ncorrespondences:\n";
  for (const Correspondence2D3D& c : corr)
    y << "  - [" << c.pixel.x() << ", " << c.pixel.y() << ", " << c.point.x() << ", " << c.point.y() << ", "
      << c.point.z() << "]\n";
  return y.str();
}

cv::Mat renderCameraImage(const Simulator& sim, int step)
{
  if (step < 1 || step > 64)
    throw std::invalid_argument("camera render step must be in [1, 64] px, got " + std::to_string(step));
  const SceneCamera& c = sim.scene().camera;
  const Eigen::Isometry3d world_from_camera = worldFromCamera(c);
  const Simulator eye = eyeSimulator(sim, Eigen::Isometry3d(Eigen::Translation3d(c.position)));
  const CameraIntrinsics intr = sceneIntrinsics(c);
  cv::Mat K(3, 3, CV_64F), D(1, static_cast<int>(intr.distortion.size()), CV_64F);
  for (int i = 0; i < 9; ++i)
    K.at<double>(i / 3, i % 3) = intr.K(i / 3, i % 3);
  for (size_t i = 0; i < intr.distortion.size(); ++i)
    D.at<double>(0, static_cast<int>(i)) = intr.distortion[i];
  const int cols = (c.width + step - 1) / step, rows = (c.height + step - 1) / step;
  std::vector<cv::Point2d> pixels, rays;
  for (int r = 0; r < rows; ++r)
    for (int q = 0; q < cols; ++q)
      pixels.emplace_back(q * step + 0.5 * step, r * step + 0.5 * step);
  cv::undistortPoints(pixels, rays, K, D);  // distorted pixel -> normalised ray
  cv::Mat small(rows, cols, CV_8UC3);
  for (int r = 0; r < rows; ++r)
    for (int q = 0; q < cols; ++q)
    {
      const cv::Point2d& n = rays[r * cols + q];
      const Eigen::Vector3d dir = world_from_camera.linear() * Eigen::Vector3d(n.x, n.y, 1.0).normalized();
      int object = -1;
      const double range = eye.backgroundRange(dir, &object);
      cv::Vec3b colour(235, 206, 135);  // sky
      if (object >= 0)
      {
        const SceneObject& o = sim.scene().objects[object];
        const double grey = o.target ? 255.0 : (40.0 + 215.0 * o.parts.front().reflectivity) / (1.0 + range / 60.0);
        const uint8_t g = static_cast<uint8_t>(std::clamp(grey, 0.0, 255.0));
        colour = cv::Vec3b(g, g, g);
      }
      small.at<cv::Vec3b>(r, q) = colour;
    }
  cv::Mat full;
  cv::resize(small, full, cv::Size(cols * step, rows * step), 0, 0, cv::INTER_NEAREST);
  return full(cv::Rect(0, 0, c.width, c.height)).clone();
}

std::string SurveyOptions::validate() const
{
  std::ostringstream err;
  if (!std::isfinite(noise) || noise < 0.0 || noise > 1.0)
    err << "survey noise must be in [0, 1] m, got " << noise;
  return err.str();
}

Cloud surveyCloud(const Simulator& sim, const SurveyOptions& options)
{
  const std::string err = options.validate();
  if (!err.empty())
    throw std::invalid_argument("survey options: " + err);
  const SceneReference& ref = sim.scene().reference;
  Eigen::Isometry3d world_from_survey = Eigen::Isometry3d::Identity();
  world_from_survey.linear() = rpy(ref.survey_roll, ref.survey_pitch, ref.survey_yaw);
  world_from_survey.translation() = ref.survey_position;
  const Simulator eye = eyeSimulator(sim, world_from_survey);
  const int width = std::max(1, static_cast<int>(std::lround(ref.fov_azimuth_deg / ref.step_deg)));
  const int height = std::max(1, static_cast<int>(std::lround(ref.fov_elevation_deg / ref.step_deg)));
  const LatticeSpec lattice = makeLattice("survey", ref.fov_azimuth_deg, ref.fov_elevation_deg, width, height);
  const cv::Mat range = eye.backgroundImage(lattice);  // throws for a lattice that is not one
  const SphericalProjection proj(lattice);
  const Eigen::Isometry3d site_from_survey = worldFromSite(ref).inverse() * world_from_survey;
  std::mt19937_64 rng(options.seed * 0xD1B54A32D192ED03ull + 5);
  std::normal_distribution<double> noise(0.0, options.noise);
  Cloud cloud;
  cloud.reserve(static_cast<size_t>(width) * height);
  for (int row = 0; row < height; ++row)
    for (int col = 0; col < width; ++col)
    {
      const float r = range.at<float>(row, col);
      if (!std::isfinite(r))
        continue;
      const Eigen::Vector3d p = site_from_survey * (proj.pixelDirection(col, row) * r) +
                                Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      cloud.push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
    }
  cloud.width = static_cast<uint32_t>(cloud.size());
  cloud.height = 1;
  return cloud;
}

}  // namespace livox_surveillance
