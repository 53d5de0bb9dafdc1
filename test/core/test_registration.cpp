// Registration core on synthetic data with known truth, and every refused input of issue 10.
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "livox_surveillance/registration.h"

using namespace livox_surveillance;

namespace
{
CameraIntrinsics testCamera()
{
  CameraIntrinsics c;
  c.K << 900, 0, 640, 0, 900, 360, 0, 0, 1;
  c.distortion = {-0.12, 0.11, 0.001, -0.0005, 0.01};
  return c;
}

// Lidar (x forward, y left, z up) to camera (z forward, x right, y down), slightly off axis.
Eigen::Isometry3d truthCameraFromLidar()
{
  Eigen::Matrix3d axes;
  axes << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.03, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix() * axes;
  t.translation() = Eigen::Vector3d(0.05, -0.12, 0.30);
  return t;
}

// Lidar points that land in the image, pixels with Gaussian noise, a share replaced by random pixels.
std::vector<Correspondence2D3D> makeCorrespondences(size_t n, double noise_px, double wrong_share, unsigned seed)
{
  const CameraIntrinsics cam = testCamera();
  const PinholeParams pin(cam);
  const Eigen::Isometry3d truth = truthCameraFromLidar();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> range(3.0, 40.0), az(-0.6, 0.6), el(-0.3, 0.3), u(0, 1280), v(0, 720);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Correspondence2D3D> out;
  while (out.size() < n)
  {
    const double r = range(rng), a = az(rng), e = el(rng);
    const Eigen::Vector3d p(r * std::cos(e) * std::cos(a), r * std::cos(e) * std::sin(a), r * std::sin(e));
    Eigen::Vector2d uv;
    if (!pin.project(truth * p, &uv) || uv.x() < 0 || uv.x() > 1280 || uv.y() < 0 || uv.y() > 720)
      continue;
    Correspondence2D3D c;
    c.point = p;
    c.pixel = unit(rng) < wrong_share ? Eigen::Vector2d(u(rng), v(rng)) : uv + Eigen::Vector2d(noise(rng), noise(rng));
    out.push_back(c);
  }
  return out;
}

void expectNear(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double max_deg, double max_m)
{
  double rot = 0, trans = 0;
  poseError(a, b, &rot, &trans);
  EXPECT_LT(rot, max_deg) << "rotation error " << rot << " deg";
  EXPECT_LT(trans, max_m) << "translation error " << trans << " m";
  std::printf("pose error: %.4f deg, %.4f m\n", rot, trans);
}

// --- synthetic site for ICP: floor, four walls, boxes and a ramp, 20 m x 20 m -------------------
struct Patch
{
  Eigen::Vector3d origin, u, v;  // a parallelogram origin + s u + t v, s, t in [0, 1]
};

std::vector<Patch> sitePatches()
{
  std::vector<Patch> p;
  p.push_back({{-10, -10, 0}, {20, 0, 0}, {0, 20, 0}});                 // floor
  p.push_back({{-10, -10, 0}, {0, 20, 0}, {0, 0, 4}});                  // wall x = -10
  p.push_back({{10, -10, 0}, {0, 20, 0}, {0, 0, 4}});                   // wall x = 10
  p.push_back({{-10, -10, 0}, {20, 0, 0}, {0, 0, 4}});                  // wall y = -10
  p.push_back({{-10, 10, 0}, {20, 0, 0}, {0, 0, 4}});                   // wall y = 10
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(-2, 3, 0), Eigen::Vector3d(1.5, -4, 0), Eigen::Vector3d(0, 0, 0)})
  {
    const double s = 1.5, h = 2.0;  // a box s x s x h
    p.push_back({c + Eigen::Vector3d(-s / 2, -s / 2, 0), {s, 0, 0}, {0, 0, h}});
    p.push_back({c + Eigen::Vector3d(-s / 2, s / 2, 0), {s, 0, 0}, {0, 0, h}});
    p.push_back({c + Eigen::Vector3d(-s / 2, -s / 2, 0), {0, s, 0}, {0, 0, h}});
    p.push_back({c + Eigen::Vector3d(s / 2, -s / 2, 0), {0, s, 0}, {0, 0, h}});
    p.push_back({c + Eigen::Vector3d(-s / 2, -s / 2, h), {s, 0, 0}, {0, s, 0}});
  }
  p.push_back({{-3, 5, 0}, {5, 0, 0}, {0, 3, 1.5}});  // a ramp
  return p;
}

// Random samples of the site with x in [x_min, x_max], Gaussian noise.
Cloud sampleSite(size_t n, double x_min, double x_max, double noise, unsigned seed)
{
  const std::vector<Patch> patches = sitePatches();
  std::vector<double> area;
  for (const auto& p : patches)
    area.push_back(p.u.cross(p.v).norm());
  std::mt19937 rng(seed);
  std::discrete_distribution<size_t> pick(area.begin(), area.end());
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> gauss(0, noise > 0 ? noise : 1e-12);
  Cloud c;
  while (c.size() < n)
  {
    const Patch& p = patches[pick(rng)];
    Eigen::Vector3d q = p.origin + unit(rng) * p.u + unit(rng) * p.v;
    if (q.x() < x_min || q.x() > x_max)
      continue;
    if (noise > 0)
      q += Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    c.push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  return c;
}

Cloud transformed(const Cloud& in, const Eigen::Isometry3d& t)
{
  Cloud out;
  for (const auto& p : in)
  {
    const Eigen::Vector3d q = t * p.getVector3fMap().cast<double>();
    out.push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  return out;
}

Eigen::Isometry3d offset(double deg, double metres)
{
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d(0.2, 0.3, 1).normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.6, -0.5, 0.2).normalized() * metres;
  return t;
}
}  // namespace

// ---- camera model ------------------------------------------------------------------------------

TEST(Camera, ValidationNamesWhatIsWrong)
{
  CameraIntrinsics c = testCamera();
  EXPECT_EQ(validateCamera(c), "");
  c.K(0, 0) = 0;
  EXPECT_NE(validateCamera(c).find("fx and fy"), std::string::npos);
  c = testCamera();
  c.K(2, 2) = 0;
  EXPECT_NE(validateCamera(c).find("not one"), std::string::npos);
  c = testCamera();
  c.K(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(validateCamera(c).find("not finite"), std::string::npos);
  c = testCamera();
  c.distortion = {0.1, 0.2, 0.3};
  EXPECT_NE(validateCamera(c).find("0, 4, 5 or 8"), std::string::npos);
}

// ---- coarse: PnP -------------------------------------------------------------------------------

TEST(SolvePnp, ExactCorrespondencesGiveTheTruth)
{
  const auto corr = makeCorrespondences(60, 0.0, 0.0, 1);
  const PnpResult r = solvePnp(corr, testCamera());
  ASSERT_TRUE(r.ok) << r.message;
  expectNear(r.camera_from_lidar, truthCameraFromLidar(), 1e-4, 1e-5);
  EXPECT_EQ(r.inliers, 60u);
  EXPECT_LT(r.rmse_px, 1e-4);
}

// Issue 10 target: 1 px noise and 20 % wrong matches -> < 0.5 deg, < 5 cm.
TEST(SolvePnp, NoiseAndWrongMatchesWithinTarget)
{
  for (unsigned seed = 1; seed <= 5; ++seed)
  {
    const auto corr = makeCorrespondences(100, 1.0, 0.2, seed);
    const PnpResult r = solvePnp(corr, testCamera());
    ASSERT_TRUE(r.ok) << r.message;
    expectNear(r.camera_from_lidar, truthCameraFromLidar(), 0.5, 0.05);
    EXPECT_GT(r.inliers, 70u);
    EXPECT_LT(r.inliers, 90u);
    EXPECT_GT(r.rmse_px, 0.8);
    EXPECT_LT(r.rmse_px, 2.0);
    ASSERT_TRUE(r.covariance_ok);
    for (int i = 0; i < 6; ++i)
      EXPECT_GT(r.covariance(i, i), 0.0);
    // The reported rotation sigma is of the order of the error actually made (not 0, not huge).
    EXPECT_LT(std::sqrt(r.covariance(0, 0)), 0.01);
  }
}

TEST(SolvePnp, FourDistortionCoefficientsAndEight)
{
  for (size_t n : {0u, 4u, 8u})
  {
    CameraIntrinsics cam = testCamera();
    cam.distortion = {-0.1, 0.05, 0.001, 0.001, 0.0, 0.01, 0.0, 0.0};
    cam.distortion.resize(n);
    const PinholeParams pin(cam);
    std::vector<Correspondence2D3D> corr = makeCorrespondences(50, 0.0, 0.0, 3);
    for (auto& c : corr)
      ASSERT_TRUE(pin.project(truthCameraFromLidar() * c.point, &c.pixel));
    const PnpResult r = solvePnp(corr, cam);
    ASSERT_TRUE(r.ok) << r.message;
    expectNear(r.camera_from_lidar, truthCameraFromLidar(), 1e-4, 1e-5);
  }
}

TEST(SolvePnpRefuses, FewerThanFourCorrespondences)
{
  const PnpResult r = solvePnp(makeCorrespondences(3, 0.0, 0.0, 1), testCamera());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("at least 4"), std::string::npos) << r.message;
  EXPECT_FALSE(solvePnp({}, testCamera()).ok);
}

TEST(SolvePnpRefuses, CollinearPoints)
{
  auto corr = makeCorrespondences(20, 0.0, 0.0, 1);
  for (size_t i = 0; i < corr.size(); ++i)
    corr[i].point = Eigen::Vector3d(5 + i, 0.5 * i, 0.1 * i);
  const PnpResult r = solvePnp(corr, testCamera());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("collinear"), std::string::npos) << r.message;
  // The same point twenty times.
  for (auto& c : corr)
    c.point = Eigen::Vector3d(5, 1, 1);
  EXPECT_FALSE(solvePnp(corr, testCamera()).ok);
}

TEST(SolvePnpRefuses, AllOutliers)
{
  const PnpResult r = solvePnp(makeCorrespondences(100, 0.0, 1.0, 7), testCamera());
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.message.empty());
  std::printf("%s\n", r.message.c_str());
}

TEST(SolvePnpRefuses, PointsBehindTheCamera)
{
  // A mirrored set: every point reprojects to its pixel only with the point behind the camera.
  const Eigen::Isometry3d truth = truthCameraFromLidar();
  auto corr = makeCorrespondences(50, 0.0, 0.0, 2);
  for (auto& c : corr)
    c.point = truth.inverse() * (-(truth * c.point));
  const PnpResult r = solvePnp(corr, testCamera());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("behind"), std::string::npos) << r.message;
}

TEST(SolvePnpRefuses, NotACameraMatrix)
{
  CameraIntrinsics cam = testCamera();
  cam.K << 900, 0, 640, 0, 900, 360, 0.1, 0, 1;
  const PnpResult r = solvePnp(makeCorrespondences(30, 0.0, 0.0, 1), cam);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("not one"), std::string::npos) << r.message;
  cam = testCamera();
  cam.K(0, 0) = -900;
  EXPECT_FALSE(solvePnp(makeCorrespondences(30, 0.0, 0.0, 1), cam).ok);
}

TEST(SolvePnpRefuses, NonFiniteInput)
{
  auto corr = makeCorrespondences(30, 0.0, 0.0, 1);
  corr[4].point.y() = std::numeric_limits<double>::quiet_NaN();
  const PnpResult r = solvePnp(corr, testCamera());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("not finite"), std::string::npos) << r.message;
}

// ---- fine: cloud registration -------------------------------------------------------------------

// Issue 10 target: start 5 deg / 0.5 m off, reference with 1 cm noise, ~50 % overlap -> < 0.05 deg, < 1 cm.
TEST(RegisterClouds, DefaultMeetsTheSyntheticTarget)
{
  const Cloud target = sampleSite(150000, -3.3, 10.0, 0.01, 11);
  const Eigen::Isometry3d truth = offset(5.0, 0.5);  // target <- source
  const Cloud source = transformed(sampleSite(80000, -10.0, 3.3, 0.01, 12), truth.inverse());
  const CloudRegistrationResult r = registerClouds(source, target, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.ok) << r.message;
  expectNear(r.target_from_source, truth, 0.05, 0.01);
  EXPECT_GT(r.fitness, 0.4);
  EXPECT_LT(r.inlier_rmse, 0.02);
  EXPECT_TRUE(r.covariance_ok);
  std::printf("fitness %.3f rmse %.4f iterations %d time %.3f s\n", r.fitness, r.inlier_rmse, r.iterations,
              r.time_s);
}

TEST(RegisterClouds, PclMethodsRunOnTheSameInput)
{
  const Cloud target = sampleSite(40000, -10, 10, 0.005, 21);
  const Eigen::Isometry3d truth = offset(2.0, 0.2);
  const Cloud source = transformed(sampleSite(20000, -10, 10, 0.005, 22), truth.inverse());
  for (auto m : {RegistrationMethod::PclPointToPoint, RegistrationMethod::PclPointToPlane})
  {
    CloudRegistrationOptions opt;
    opt.method = m;
    const CloudRegistrationResult r = registerClouds(source, target, Eigen::Isometry3d::Identity(), opt);
    ASSERT_TRUE(r.ok) << methodName(m) << ": " << r.message;
    expectNear(r.target_from_source, truth, 0.5, 0.05);
  }
}

// The mount monitor's case: one stored reference, many registrations against it. Prepared once,
// each registration gives exactly what registerClouds(source, target) gives, and costs less (the
// reference's normals, trees and pyramid are not rebuilt); the times are printed, not asserted.
TEST(RegisterClouds, PreparedTargetGivesTheSameResultForLess)
{
  const Cloud target = sampleSite(150000, -10.0, 10.0, 0.01, 31);
  const auto prepared = prepareTarget(target);
  EXPECT_EQ(preparedSize(*prepared), target.size());
  double plain_s = 0.0, prepared_s = 0.0;
  for (unsigned seed = 32; seed < 35; ++seed)
  {
    const Eigen::Isometry3d truth = offset(0.5 * (seed - 31), 0.02 * (seed - 31));
    const Cloud source = transformed(sampleSite(30000, -10.0, 10.0, 0.01, seed), truth.inverse());
    const auto t0 = std::chrono::steady_clock::now();
    const CloudRegistrationResult a = registerClouds(source, target, Eigen::Isometry3d::Identity());
    const auto t1 = std::chrono::steady_clock::now();
    const CloudRegistrationResult b = registerClouds(source, *prepared, Eigen::Isometry3d::Identity());
    const auto t2 = std::chrono::steady_clock::now();
    ASSERT_TRUE(a.ok) << a.message;
    ASSERT_TRUE(b.ok) << b.message;
    EXPECT_TRUE(a.target_from_source.isApprox(b.target_from_source, 1e-12));
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_DOUBLE_EQ(a.fitness, b.fitness);
    expectNear(b.target_from_source, truth, 0.05, 0.01);
    plain_s += std::chrono::duration<double>(t1 - t0).count();
    prepared_s += std::chrono::duration<double>(t2 - t1).count();
  }
  std::printf("[ measured ] 3 registrations of 30000 points on a 150000-point reference: %.3f s from the cloud, "
              "%.3f s prepared (ratio %.1f)\n", plain_s, prepared_s, plain_s / prepared_s);
  // Other pyramid options than the prepared ones: prepared again for the call, same result.
  CloudRegistrationOptions other;
  other.pyramid_voxels_m = {0.3, 0.1};
  const Cloud source = transformed(sampleSite(30000, -10.0, 10.0, 0.01, 40), offset(1.0, 0.05).inverse());
  const CloudRegistrationResult a = registerClouds(source, target, Eigen::Isometry3d::Identity(), other);
  const CloudRegistrationResult b = registerClouds(source, *prepared, Eigen::Isometry3d::Identity(), other);
  ASSERT_TRUE(a.ok && b.ok) << a.message << " / " << b.message;
  EXPECT_TRUE(a.target_from_source.isApprox(b.target_from_source, 1e-12));
}

TEST(RegisterCloudsRefuses, PreparedBadReferences)
{
  const Cloud source = sampleSite(5000, -10, 10, 0.0, 1);
  const Eigen::Isometry3d init = offset(1.0, 0.1);
  CloudRegistrationResult r = registerClouds(source, *prepareTarget(Cloud()), init);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("reference has 0 finite points"), std::string::npos) << r.message;
  EXPECT_TRUE(r.target_from_source.isApprox(init));
  Cloud plane;
  for (int i = 0; i < 20000; ++i)
    plane.push_back(pcl::PointXYZ(0.001f * (i % 141), 0.001f * (i / 141), 0.0f));
  r = registerClouds(source, *prepareTarget(plane), init);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("single plane"), std::string::npos) << r.message;
  Cloud nan;
  for (int i = 0; i < 100; ++i)
    nan.push_back(pcl::PointXYZ(std::numeric_limits<float>::infinity(), 0, 0));
  r = registerClouds(nan, *prepareTarget(sampleSite(5000, -10, 10, 0.0, 2)), init);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("source has 0 finite"), std::string::npos) << r.message;
}

TEST(RegisterClouds, MethodNames)
{
  for (const auto& n : methodNames())
    EXPECT_EQ(methodName(methodFromName(n)), n);
  EXPECT_THROW(methodFromName("gicp"), std::invalid_argument);
}

TEST(RegisterCloudsRefuses, EmptyAndNanOnlyReference)
{
  const Cloud source = sampleSite(5000, -10, 10, 0.0, 1);
  const Eigen::Isometry3d init = offset(1.0, 0.1);
  CloudRegistrationResult r = registerClouds(source, Cloud(), init);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("reference has 0 finite points"), std::string::npos) << r.message;
  EXPECT_TRUE(r.target_from_source.isApprox(init));  // the previous transform is kept
  Cloud nan;
  for (int i = 0; i < 1000; ++i)
    nan.push_back(pcl::PointXYZ(std::numeric_limits<float>::quiet_NaN(), 0, 0));
  r = registerClouds(source, nan, init);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("0 finite points"), std::string::npos) << r.message;
  r = registerClouds(nan, source, init);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("source has 0 finite"), std::string::npos) << r.message;
}

TEST(RegisterCloudsRefuses, SinglePlaneReference)
{
  Cloud plane;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-10, 10);
  for (int i = 0; i < 20000; ++i)
    plane.push_back(pcl::PointXYZ(u(rng), u(rng), 0.0f));
  for (auto m : {RegistrationMethod::PyramidCeres, RegistrationMethod::PclPointToPlane})
  {
    CloudRegistrationOptions opt;
    opt.method = m;
    const CloudRegistrationResult r = registerClouds(plane, plane, Eigen::Isometry3d::Identity(), opt);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.message.find("single plane"), std::string::npos) << r.message;
  }
}

TEST(RegisterCloudsRefuses, NonOverlappingClouds)
{
  const Cloud target = sampleSite(20000, -10, 10, 0.0, 1);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(100, 0, 0);
  const Cloud source = transformed(sampleSite(10000, -10, 10, 0.0, 2), far);
  for (auto m : {RegistrationMethod::PyramidCeres, RegistrationMethod::PclPointToPlane,
                 RegistrationMethod::PclPointToPoint})
  {
    CloudRegistrationOptions opt;
    opt.method = m;
    const CloudRegistrationResult r = registerClouds(source, target, Eigen::Isometry3d::Identity(), opt);
    EXPECT_FALSE(r.ok) << methodName(m);
    EXPECT_NE(r.message.find("do not overlap"), std::string::npos) << methodName(m) << ": " << r.message;
  }
}

TEST(RegisterCloudsRefuses, NonConvergingIcp)
{
  const Cloud target = sampleSite(20000, -10, 10, 0.01, 1);
  const Eigen::Isometry3d truth = offset(5.0, 0.5);
  const Cloud source = transformed(sampleSite(10000, -10, 10, 0.01, 2), truth.inverse());
  CloudRegistrationOptions opt;
  opt.max_iterations = 1;
  opt.pyramid_voxels_m = {0.2};
  const CloudRegistrationResult r = registerClouds(source, target, Eigen::Isometry3d::Identity(), opt);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("did not converge"), std::string::npos) << r.message;
  EXPECT_TRUE(r.target_from_source.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(RegisterCloudsRefuses, NonFiniteStartAndBadOptions)
{
  const Cloud c = sampleSite(2000, -10, 10, 0.0, 1);
  Eigen::Isometry3d init = Eigen::Isometry3d::Identity();
  init.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(registerClouds(c, c, init).ok);
  CloudRegistrationOptions opt;
  opt.max_correspondence_m = 0;
  EXPECT_FALSE(registerClouds(c, c, Eigen::Isometry3d::Identity(), opt).ok);
}
