// The simulator's registration inputs and their truth: camera projection, target correspondences
// through solvePnp, the survey reference through registerClouds, the knock, bad input.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <pcl/kdtree/kdtree_flann.h>

#include "livox_surveillance/registration.h"
#include "livox_surveillance/sim_camera.h"
#include "livox_surveillance/simulator.h"
#include "temp_dir.h"

using namespace livox_surveillance;
using livox_surveillance_test::TempDir;

namespace
{
Scene scene(const std::string& name)
{
  return loadScene(std::string(LIVOX_PACKAGE_DIR) + "/scenes/" + name + ".yaml");
}

Simulator make(const Scene& s, double knock_time = -1.0)
{
  SimulatorOptions o;
  o.seed = 3;
  o.knock_time = knock_time;
  return Simulator(s, ScanSource::fromModel(RosetteModel::avia()), o);
}

bool has(const std::string& text, const std::string& part)
{
  return text.find(part) != std::string::npos;
}

std::string sceneError(const std::string& extra, const std::string& object_keys = "")
{
  try
  {
    parseScene("name: t\nsensor: {position: [0, 0, 1]}\nobjects:\n"
               "  - {name: w, shape: plane, size: [10, 10], position: [10, 0, 0], rpy_deg: [0, 90, 0], reflectivity: 0.3" +
                   object_keys + "}\n" + extra,
               "t.yaml");
  }
  catch (const SceneError& e)
  {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SimCamera, ProjectionAgreesWithOpenCv)
{
  const Scene s = scene("courtyard");
  const CameraIntrinsics cam = sceneIntrinsics(s.camera);
  ASSERT_EQ(validateCamera(cam), "");
  const Eigen::Isometry3d camera_from_world = worldFromCamera(s.camera).inverse();
  // The optical axis is the body's x: a point straight ahead of the camera lands on the principal point.
  const Eigen::Vector3d ahead = worldFromCamera(s.camera) * Eigen::Vector3d(0, 0, 10);
  Eigen::Vector2d uv;
  ASSERT_TRUE(PinholeParams(cam).project(camera_from_world * ahead, &uv));
  EXPECT_NEAR(uv.x(), s.camera.cx, 1e-9);
  EXPECT_NEAR(uv.y(), s.camera.cy, 1e-9);
  // The targets' pixels as observeTargets() computes them, against cv::projectPoints.
  TargetOptions opt;
  opt.observe_time = 0.2;
  const std::vector<TargetObservation> targets = observeTargets(make(s), opt);
  ASSERT_GE(targets.size(), 12u);
  std::vector<cv::Point3d> obj;
  for (const TargetObservation& t : targets)
    obj.emplace_back(t.centre_world.x(), t.centre_world.y(), t.centre_world.z());
  cv::Mat R, rvec, tvec, K, D(1, 5, CV_64F);
  cv::eigen2cv(Eigen::Matrix3d(camera_from_world.linear()), R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(Eigen::Vector3d(camera_from_world.translation()), tvec);
  cv::eigen2cv(cam.K, K);
  for (int i = 0; i < 5; ++i)
    D.at<double>(0, i) = cam.distortion[i];
  std::vector<cv::Point2d> ref;
  cv::projectPoints(obj, rvec, tvec, K, D, ref);
  size_t inside = 0;
  for (size_t i = 0; i < targets.size(); ++i)
  {
    EXPECT_NEAR(targets[i].pixel.x(), ref[i].x, 0.01) << "target " << i;
    EXPECT_NEAR(targets[i].pixel.y(), ref[i].y, 0.01) << "target " << i;
    inside += targets[i].in_image;
  }
  EXPECT_EQ(inside, targets.size()) << "every courtyard target is in the camera's view";
}

TEST(SimCamera, TargetsAreBrightAndTheirLidarCentresAccurate)
{
  for (const char* name : {"courtyard", "street", "city_center"})
  {
    const Scene s = scene(name);
    const Simulator sim = make(s);
    const std::vector<TargetObservation> targets = observeTargets(sim, TargetOptions());
    const Eigen::Isometry3d lidar_from_world = sim.sensorPoseAt(0.0).inverse();
    size_t seen = 0;
    double worst = 0.0;
    for (const TargetObservation& t : targets)
    {
      if (t.returns < TargetOptions().min_returns)
        continue;
      ++seen;
      worst = std::max(worst, (t.centre_lidar - lidar_from_world * t.centre_world).norm());
    }
    EXPECT_GE(seen, 10u) << name;
    EXPECT_LT(worst, 0.05) << name << ": the centre from the lidar's own returns";
    std::printf("[ measured ] %s: %zu of %zu targets seen by the lidar, worst centre error %.1f mm\n", name, seen,
                targets.size(), 1000 * worst);
  }
  // Returns on a target read retro-reflective; nothing else does.
  const Simulator sim = make(scene("courtyard"));
  std::vector<SimPoint> pts;
  sim.simulate(0, 240000, &pts);
  size_t bright = 0;
  for (const SimPoint& p : pts)
  {
    if (p.object < 0)
      continue;
    const bool target = sim.scene().objects[p.object].target;
    EXPECT_EQ(p.reflectivity > 150, target) << "point on " << sim.scene().objects[p.object].name;
    bright += target && p.reflectivity >= 200;
  }
  EXPECT_GT(bright, 200u);
}

TEST(SimCamera, CorrespondencesMeetTheSyntheticPnpTarget)
{
  // The synthetic target: 1 px noise, 20 % wrong matches -> < 0.5 deg, < 5 cm.
  for (const char* name : {"courtyard", "street", "city_center"})
  {
    const Scene s = scene(name);
    const Simulator sim = make(s);
    TargetOptions opt;
    opt.pixel_noise = 1.0;
    opt.wrong_matches = 0.2;
    const std::vector<TargetObservation> targets = observeTargets(sim, opt);
    std::vector<bool> wrong;
    const std::vector<Correspondence2D3D> corr = targetCorrespondences(targets, s.camera, opt, &wrong);
    ASSERT_GE(corr.size(), 10u) << name;
    const size_t n_wrong = std::count(wrong.begin(), wrong.end(), true);
    EXPECT_EQ(n_wrong, static_cast<size_t>(std::lround(0.2 * corr.size())));
    const PnpResult p = solvePnp(corr, sceneIntrinsics(s.camera));
    ASSERT_TRUE(p.ok) << name << ": " << p.message;
    double rot = 0, trans = 0;
    poseError(p.camera_from_lidar, registrationTruth(sim, 0.0).camera_from_lidar, &rot, &trans);
    EXPECT_LT(rot, 0.5) << name;
    EXPECT_LT(trans, 0.05) << name;
    for (size_t i = 0; i < corr.size(); ++i)
      if (wrong[i])
      {
        EXPECT_FALSE(p.inlier_mask[i]) << name << ": wrong match " << i << " taken as an inlier";
      }
    std::printf("[ measured ] %s: %zu correspondences (%zu wrong), PnP error %.3f deg, %.2f cm, RMSE %.2f px\n", name,
                corr.size(), n_wrong, rot, 100 * trans, p.rmse_px);
  }
}

TEST(SimCamera, CorrespondenceYamlIsSolvePnpInput)
{
  const Scene s = scene("street");
  TargetOptions opt;
  opt.observe_time = 1.0;
  const std::vector<Correspondence2D3D> corr = targetCorrespondences(observeTargets(make(s), opt), s.camera, opt);
  ASSERT_GE(corr.size(), 6u);
  TempDir dir("sim_camera");
  const std::string path = dir.file("corr.yaml");
  std::ofstream(path) << correspondencesYaml(sceneIntrinsics(s.camera), corr);
  const CorrespondenceFile f = loadCorrespondences(path);
  ASSERT_EQ(f.correspondences.size(), corr.size());
  EXPECT_TRUE(f.camera.K.isApprox(sceneIntrinsics(s.camera).K));
  EXPECT_EQ(f.camera.distortion.size(), 5u);
  for (size_t i = 0; i < corr.size(); ++i)
  {
    EXPECT_NEAR((f.correspondences[i].pixel - corr[i].pixel).norm(), 0.0, 1e-6);
    EXPECT_NEAR((f.correspondences[i].point - corr[i].point).norm(), 0.0, 1e-6);
  }
}

TEST(SimCamera, RenderedImageShowsTheTargets)
{
  const Scene s = scene("courtyard");
  const Simulator sim = make(s);
  const cv::Mat img = renderCameraImage(sim, 4);
  ASSERT_EQ(img.cols, s.camera.width);
  ASSERT_EQ(img.rows, s.camera.height);
  ASSERT_EQ(img.type(), CV_8UC3);
  TargetOptions opt;
  opt.observe_time = 0.1;
  size_t white = 0, seen = 0;
  for (const TargetObservation& t : observeTargets(sim, opt))
  {
    if (!t.in_image)
      continue;
    ++seen;
    const cv::Vec3b c = img.at<cv::Vec3b>(static_cast<int>(t.pixel.y()), static_cast<int>(t.pixel.x()));
    white += c == cv::Vec3b(255, 255, 255);
  }
  // Pedestrians are not drawn (static scene); a target may hide behind a tree's canopy.
  EXPECT_GE(white, seen - 2) << "targets are drawn white where they project";
  EXPECT_THROW(renderCameraImage(sim, 0), std::invalid_argument);
  EXPECT_THROW(renderCameraImage(sim, 65), std::invalid_argument);
}

TEST(SimCamera, SurveyReferenceAndFineStageMeetTheTarget)
{
  // The fine target: from 5 deg / 0.5 m off, reference with 1 cm noise and ~50 % overlap
  // -> < 0.05 deg, < 1 cm.
  const Scene s = scene("courtyard");
  const Simulator sim = make(s);
  SurveyOptions so;
  so.noise = 0.01;
  const Cloud reference = surveyCloud(sim, so);
  ASSERT_GT(reference.size(), 100000u);
  // The lidar's static background: its own returns (noise and all) over 1 s, dynamic objects removed.
  std::vector<SimPoint> pts;
  sim.simulate(0, 240000, &pts);
  Cloud source;
  for (const SimPoint& p : pts)
    if (p.object >= 0 && p.label == 0)
      source.push_back(pcl::PointXYZ(p.x, p.y, p.z));
  const Eigen::Isometry3d truth = registrationTruth(sim, 0.0).site_from_lidar;
  // Overlap: share of the lidar's points with a survey point within 10 cm at the true pose.
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(reference.makeShared());
  size_t near = 0;
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  for (const pcl::PointXYZ& p : source.points)
  {
    const Eigen::Vector3d q = truth * Eigen::Vector3d(p.x, p.y, p.z);
    if (tree.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, idx, d2) == 1 && d2[0] < 0.01)
      ++near;
  }
  const double overlap = double(near) / source.size();
  EXPECT_GT(overlap, 0.3);
  EXPECT_LT(overlap, 0.75);
  Eigen::Isometry3d off = Eigen::Isometry3d::Identity();
  off.linear() = Eigen::AngleAxisd(5.0 * M_PI / 180, Eigen::Vector3d(0.3, -0.4, 1).normalized()).toRotationMatrix();
  off.translation() = Eigen::Vector3d(0.3, -0.3, 0.26).normalized() * 0.5;
  const CloudRegistrationResult r = registerClouds(source, reference, truth * off);
  ASSERT_TRUE(r.ok) << r.message;
  double rot = 0, trans = 0;
  poseError(r.target_from_source, truth, &rot, &trans);
  EXPECT_LT(rot, 0.05);
  EXPECT_LT(trans, 0.01);
  std::printf("[ measured ] courtyard survey: %zu points, overlap %.0f %%; fine from 5 deg / 0.5 m: %.4f deg, %.2f cm, "
              "%.2f s\n",
              reference.size(), 100 * overlap, rot, 100 * trans, r.time_s);
}

TEST(SimCamera, KnockTurnsTheSensorFromItsTime)
{
  const Scene s = scene("courtyard");
  const Simulator still = make(s), knocked = make(s, 1.0);
  double rot = 0, trans = 0;
  poseError(knocked.sensorPoseAt(0.99), still.sensorPoseAt(0.99), &rot, &trans);
  EXPECT_NEAR(rot, 0.0, 1e-9);
  poseError(knocked.sensorPoseAt(1.0), still.sensorPoseAt(1.0), &rot, &trans);
  EXPECT_NEAR(rot, 1.0, 1e-9);
  EXPECT_NEAR(trans, 0.0, 1e-9);
  // The truth moves with it: camera <- lidar and site <- lidar, not site <- camera.
  const RegistrationTruth before = registrationTruth(knocked, 0.5), after = registrationTruth(knocked, 1.5);
  poseError(before.camera_from_lidar, after.camera_from_lidar, &rot, &trans);
  EXPECT_NEAR(rot, 1.0, 1e-6);
  poseError(before.site_from_camera, after.site_from_camera, &rot, &trans);
  EXPECT_NEAR(rot, 0.0, 1e-9);
  // Points before the knock are the unmoved sensor's; after it they differ.
  const uint64_t k = still.firstIndexAt(1000000000);
  std::vector<SimPoint> a, b;
  still.simulate(k - 1000, 2000, &a);
  knocked.simulate(k - 1000, 2000, &b);
  size_t same_before = 0, differ_after = 0;
  for (size_t i = 0; i < 1000; ++i)
    same_before += a[i].x == b[i].x && a[i].y == b[i].y && a[i].z == b[i].z;
  for (size_t i = 1000; i < 2000; ++i)
    differ_after += a[i].x != b[i].x || a[i].y != b[i].y || a[i].z != b[i].z;
  EXPECT_EQ(same_before, 1000u);
  EXPECT_GT(differ_after, 500u);
}

TEST(SimCameraRefuses, BadOptions)
{
  const Scene s = scene("courtyard");
  SimulatorOptions o;
  for (double bad : {double(NAN), double(INFINITY), 2e9})
  {
    o.knock_time = bad;
    EXPECT_TRUE(has(o.validate(), "knock_time")) << bad;
  }
  o.knock_time = 5.0;
  o.knock_yaw_deg = NAN;
  EXPECT_TRUE(has(o.validate(), "knock_yaw_deg"));
  o.knock_yaw_deg = 200;
  EXPECT_THROW(Simulator(s, ScanSource::fromModel(RosetteModel::avia()), o), std::invalid_argument);

  const Simulator sim = make(s);
  TargetOptions t;
  t.pixel_noise = NAN;
  EXPECT_TRUE(has(t.validate(), "pixel_noise"));
  t = TargetOptions();
  t.wrong_matches = 1.5;
  EXPECT_TRUE(has(t.validate(), "wrong_matches"));
  EXPECT_THROW(observeTargets(sim, t), std::invalid_argument);
  EXPECT_THROW(targetCorrespondences({}, s.camera, t), std::invalid_argument);
  t = TargetOptions();
  t.observe_time = 0;
  EXPECT_TRUE(has(t.validate(), "observe_time"));
  t.observe_time = INFINITY;
  EXPECT_TRUE(has(t.validate(), "observe_time"));
  SurveyOptions so;
  so.noise = -0.01;
  EXPECT_THROW(surveyCloud(sim, so), std::invalid_argument);
  so.noise = NAN;
  EXPECT_TRUE(has(so.validate(), "noise"));
}

TEST(SimCameraRefuses, BadSceneCameraReferenceAndTargets)
{
  EXPECT_EQ(sceneError(""), "");
  EXPECT_TRUE(has(sceneError("camera: {distortion: [0.1, 0, 0, 0]}\n"), "camera.distortion")) << sceneError("camera: {distortion: [0.1, 0, 0, 0]}\n");
  EXPECT_TRUE(has(sceneError("camera: {distortion: [0.1, .nan, 0, 0, 0]}\n"), "distortion[1]"));
  EXPECT_TRUE(has(sceneError("camera: {size: [640.5, 480]}\n"), "whole pixels"));
  EXPECT_TRUE(has(sceneError("camera: {size: [640, 480], principal: [900, 10]}\n"), "inside the image"));
  EXPECT_TRUE(has(sceneError("camera: {focal: [-5, 500]}\n"), "camera.focal"));
  EXPECT_TRUE(has(sceneError("camera: {fov: 60}\n"), "unknown key"));
  EXPECT_TRUE(has(sceneError("reference: {step_deg: 0}\n"), "reference.step_deg"));
  EXPECT_TRUE(has(sceneError("reference: {fov_deg: [200, 10]}\n"), "reference.fov_deg"));
  EXPECT_TRUE(has(sceneError("", ", target: true, dynamic: true"), "calibration target must be static"));
  EXPECT_TRUE(has(sceneError("", ", target: maybe"), "true or false"));
  // A scene without targets gives no correspondences, and solvePnp refuses them clearly.
  const Scene plain = parseScene("name: t\nsensor: {position: [0, 0, 1]}\nobjects:\n"
                                 "  - {name: w, shape: plane, size: [10, 10], position: [10, 0, 0], rpy_deg: [0, 90, 0], "
                                 "reflectivity: 0.3}\n",
                                 "t.yaml");
  const Simulator sim = make(plain);
  const std::vector<TargetObservation> none = observeTargets(sim, TargetOptions());
  EXPECT_TRUE(none.empty());
  const PnpResult p = solvePnp(targetCorrespondences(none, plain.camera, TargetOptions()), sceneIntrinsics(plain.camera));
  EXPECT_FALSE(p.ok);
  EXPECT_FALSE(p.message.empty());
}
