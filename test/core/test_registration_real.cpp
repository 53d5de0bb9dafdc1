// Registration on the real data: lane-detection cameras and calibrations, the mlcc static scene.
#include <cmath>
#include <random>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>

#include "livox_surveillance/registration.h"
#include "test_data.h"

using namespace livox_surveillance;
using livox_surveillance_test::dataFile;

namespace
{
std::string lane(const std::string& name) { return dataFile("livox_lane_detection_test_data/" + name); }

// Correspondences from real lidar points projected with the real calibration: Gaussian pixel noise
// of @p noise_px per axis, a share of matches replaced by a random pixel of the image.
std::vector<Correspondence2D3D> realCorrespondences(const Cloud& cloud, const LivoxCameraConfig& cfg, int width,
                                                    int height, size_t n, double noise_px, double wrong_share,
                                                    unsigned seed)
{
  const PinholeParams pin(cfg.camera);
  std::vector<Correspondence2D3D> visible;
  for (const auto& p : cloud)
  {
    Correspondence2D3D c;
    c.point = p.getVector3fMap().cast<double>();
    if (c.point.norm() < 1.0 || !pin.project(cfg.camera_from_lidar * c.point, &c.pixel))
      continue;
    if (c.pixel.x() < 0 || c.pixel.y() < 0 || c.pixel.x() >= width || c.pixel.y() >= height)
      continue;
    visible.push_back(c);
  }
  std::mt19937 rng(seed);
  std::shuffle(visible.begin(), visible.end(), rng);
  visible.resize(std::min(n, visible.size()));
  std::normal_distribution<double> noise(0, noise_px);
  std::uniform_real_distribution<double> unit(0, 1), u(0, width), v(0, height);
  for (auto& c : visible)
    c.pixel = unit(rng) < wrong_share ? Eigen::Vector2d(u(rng), v(rng))
                                      : Eigen::Vector2d(c.pixel + Eigen::Vector2d(noise(rng), noise(rng)));
  return visible;
}

// Image size of camera N, read from its image rather than assumed.
cv::Size imageSize(int sensor)
{
  const cv::Mat img = cv::imread(lane("images/camera" + std::to_string(sensor) + "_1589168946.jpg"));
  if (img.empty())
    throw std::runtime_error("cannot read camera image " + std::to_string(sensor));
  return img.size();
}
}  // namespace

TEST(RealCalibration, ConfigsOfAllSixSensorsParse)
{
  for (int s = 1; s <= 6; ++s)
  {
    const LivoxCameraConfig cfg = loadLivoxCameraConfig(lane("lidar" + std::to_string(s) + "_config.txt"));
    EXPECT_EQ(validateCamera(cfg.camera), "");
    EXPECT_EQ(cfg.camera.distortion.size(), s == 6 ? 5u : 4u);
    EXPECT_NEAR(cfg.vehicle_from_lidar.translation().z(), 1.909, 1e-9);
  }
  const LivoxCameraConfig c1 = loadLivoxCameraConfig(lane("lidar1_config.txt"));
  EXPECT_DOUBLE_EQ(c1.camera.K(0, 0), 957.994);
  EXPECT_DOUBLE_EQ(c1.camera.distortion[0], -0.12);
  EXPECT_NEAR(c1.camera_from_lidar.translation().z(), 0.409066, 1e-9);
}

// Issue 10 target (a): the package's projection of lidar 1 into camera 1 agrees with cv::projectPoints.
TEST(RealCalibration, ProjectionAgreesWithOpenCv)
{
  const LivoxCameraConfig cfg = loadLivoxCameraConfig(lane("lidar1_config.txt"));
  const Cloud::Ptr cloud = loadPcdCloud(lane("lidar1_1589168946_0.pcd"));
  const cv::Size size = imageSize(1);
  std::vector<cv::Point3d> cam_pts;
  for (const auto& p : *cloud)
  {
    const Eigen::Vector3d q = cfg.camera_from_lidar * p.getVector3fMap().cast<double>();
    if (q.z() > 0.5)
      cam_pts.emplace_back(q.x(), q.y(), q.z());
  }
  cv::Mat K;
  cv::eigen2cv(cfg.camera.K, K);
  std::vector<cv::Point2d> cv_px;
  cv::projectPoints(cam_pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, cfg.camera.distortion, cv_px);
  const PinholeParams pin(cfg.camera);
  double max_diff = 0;
  size_t in_image = 0;
  for (size_t i = 0; i < cam_pts.size(); ++i)
  {
    Eigen::Vector2d uv;
    ASSERT_TRUE(pin.project(Eigen::Vector3d(cam_pts[i].x, cam_pts[i].y, cam_pts[i].z), &uv));
    if (cv_px[i].x < 0 || cv_px[i].y < 0 || cv_px[i].x >= size.width || cv_px[i].y >= size.height)
      continue;
    ++in_image;
    max_diff = std::max(max_diff, (uv - Eigen::Vector2d(cv_px[i].x, cv_px[i].y)).norm());
  }
  std::printf("lidar 1 -> camera 1: %zu points in the image, max |package - cv::projectPoints| = %.3g px\n", in_image,
              max_diff);
  EXPECT_GT(in_image, 5000u);
  EXPECT_LT(max_diff, 0.01);
}

// Issue 10 target (b): 2 px noise, 30 % wrong matches -> within 0.3 deg / 3 cm for every sensor 1-6.
TEST(RealCalibration, PnpRecoversEverySensorsExtrinsic)
{
  for (int s = 1; s <= 6; ++s)
  {
    const LivoxCameraConfig cfg = loadLivoxCameraConfig(lane("lidar" + std::to_string(s) + "_config.txt"));
    const Cloud::Ptr cloud = loadPcdCloud(lane("lidar" + std::to_string(s) + "_1589168946_0.pcd"));
    const cv::Size size = imageSize(s);
    for (unsigned draw = 0; draw < 5; ++draw)  // five independent draws of points, noise and wrong matches
    {
      const auto corr = realCorrespondences(*cloud, cfg, size.width, size.height, 300, 2.0, 0.3, 100 * draw + s);
      ASSERT_GE(corr.size(), 300u) << "sensor " << s;
      const PnpResult r = solvePnp(corr, cfg.camera);
      ASSERT_TRUE(r.ok) << "sensor " << s << ": " << r.message;
      double rot = 0, trans = 0;
      poseError(r.camera_from_lidar, cfg.camera_from_lidar, &rot, &trans);
      std::printf("sensor %d draw %u: %zu/%zu inliers, RMSE %.2f px, error %.4f deg %.4f m\n", s, draw, r.inliers,
                  corr.size(), r.rmse_px, rot, trans);
      EXPECT_LT(rot, 0.3) << "sensor " << s << " draw " << draw;
      EXPECT_LT(trans, 0.03) << "sensor " << s << " draw " << draw;
    }
  }
}

// Issue 10 target (c): the mlcc scene's even and odd points, one half moved by 3 deg / 0.3 m.
TEST(RealCloud, MlccSplitWithinTenthOfADegreeAndOneCentimetre)
{
  const Cloud::Ptr all = loadPcdCloud(dataFile("mlcc_scene2_mid100middle_10.pcd"));
  ASSERT_GT(all->size(), 200000u);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();  // target <- source
  truth.linear() = Eigen::AngleAxisd(3.0 * M_PI / 180, Eigen::Vector3d(0.1, 0.2, 1).normalized()).toRotationMatrix();
  truth.translation() = Eigen::Vector3d(0.25, -0.15, 0.1);
  Cloud source, target;
  splitAlternatePoints(*all, truth, &source, &target);
  const CloudRegistrationResult r = registerClouds(source, target, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.ok) << r.message;
  double rot = 0, trans = 0;
  poseError(r.target_from_source, truth, &rot, &trans);
  std::printf("mlcc split: error %.4f deg %.4f m, fitness %.3f, RMSE %.4f m, %d iterations, %.3f s\n", rot, trans,
              r.fitness, r.inlier_rmse, r.iterations, r.time_s);
  EXPECT_LE(rot, 0.1);
  EXPECT_LE(trans, 0.01);
}
