// The registration tools end to end: solve_pnp, register_clouds, overlay_lidar; exit codes, bad files.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "../core/synthetic_site.h"
#include "../core/temp_dir.h"
#include "tool_runner.h"
#include "../core/test_data.h"
#include "livox_surveillance/registration.h"

using namespace livox_surveillance;
using livox_surveillance_test::TempDir;
using livox_surveillance_test::site;

using livox_surveillance_test::toolPath;

namespace
{
// Output of @p cmd, and its exit code in @p exit_code.
std::string run(const std::string& cmd, int* exit_code)
{
  int status = 0;
  std::string out = livox_surveillance_test::run(cmd, &status);
  *exit_code = livox_surveillance_test::exitCode(status);
  return out;
}

void writeFile(const std::string& path, const std::string& text)
{
  std::ofstream(path) << text;
}

bool nonEmpty(const std::string& path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && st.st_size > 0;
}

Eigen::Isometry3d truthCameraFromLidar()
{
  Eigen::Matrix3d axes;
  axes << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d(1, 0.5, 0.2).normalized()).toRotationMatrix() * axes;
  t.translation() = Eigen::Vector3d(0.03, 0.04, 0.4);
  return t;
}

// A correspondences YAML with 1 px noise and 10 % wrong matches.
std::string correspondencesYaml()
{
  CameraIntrinsics cam;
  cam.K << 950, 0, 790, 0, 950, 250, 0, 0, 1;
  cam.distortion = {-0.12, 0.11, 0, 0};
  const PinholeParams pin(cam);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> r(4, 40), a(-0.6, 0.6), e(-0.2, 0.2), unit(0, 1), u(0, 1500), v(0, 560);
  std::normal_distribution<double> noise(0, 1);
  std::ostringstream y;
  y << "camera_matrix: [950, 0, 790, 0, 950, 250, 0, 0, 1]\ndistortion: [-0.12, 0.11, 0, 0]\ncorrespondences:\n";
  int n = 0;
  while (n < 80)
  {
    const double rr = r(rng), aa = a(rng), ee = e(rng);
    const Eigen::Vector3d p(rr * std::cos(aa), rr * std::sin(aa), rr * std::sin(ee));
    Eigen::Vector2d px;
    if (!pin.project(truthCameraFromLidar() * p, &px) || px.x() < 0 || px.x() > 1520 || px.y() < 0 || px.y() > 568)
      continue;
    if (unit(rng) < 0.1)
      px = Eigen::Vector2d(u(rng), v(rng));
    else
      px += Eigen::Vector2d(noise(rng), noise(rng));
    y << "  - [" << px.x() << ", " << px.y() << ", " << p.x() << ", " << p.y() << ", " << p.z() << "]\n";
    ++n;
  }
  return y.str();
}

void writeAsciiPcd(const std::string& path, const Cloud& c)
{
  std::ofstream out(path);
  out << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << c.size()
      << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << c.size() << "\nDATA ascii\n";
  for (const auto& p : c)
    out << p.x << " " << p.y << " " << p.z << "\n";
}

}  // namespace

TEST(SolvePnpTool, PrintsTheTransformAndWritesIt)
{
  TempDir dir("solve_pnp");
  writeFile(dir.file("c.yaml"), correspondencesYaml());
  int rc = -1;
  const std::string out =
      run(toolPath("solve_pnp") + " " + dir.file("c.yaml") + " --output " + dir.file("T.txt"), &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("rmse_px:"), std::string::npos) << out;
  EXPECT_NE(out.find("inliers:"), std::string::npos) << out;
  EXPECT_NE(out.find("covariance"), std::string::npos) << out;
  // The first four lines are the matrix, and --output holds the same matrix alone.
  std::istringstream lines(out);
  std::string printed, line;
  for (int i = 0; i < 4 && std::getline(lines, line); ++i)
    printed += line + "\n";
  std::ifstream f(dir.file("T.txt"));
  std::stringstream written;
  written << f.rdbuf();
  EXPECT_EQ(printed, written.str());
  double rot = 0, trans = 0;
  poseError(loadTransform(dir.file("T.txt")), truthCameraFromLidar(), &rot, &trans);
  EXPECT_LT(rot, 0.5);
  EXPECT_LT(trans, 0.05);
}

TEST(SolvePnpTool, CommandLine)
{
  int rc = -1;
  run(toolPath("solve_pnp") + " --help", &rc);
  EXPECT_EQ(rc, 0);
  run(toolPath("solve_pnp"), &rc);
  EXPECT_EQ(rc, 2);
  std::string out = run(toolPath("solve_pnp") + " a.yaml --bogus", &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("unknown option --bogus"), std::string::npos) << out;
  out = run(toolPath("solve_pnp") + " a.yaml --ransac-threshold 3px", &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("--ransac-threshold"), std::string::npos) << out;
  run(toolPath("solve_pnp") + " a.yaml --output", &rc);
  EXPECT_EQ(rc, 2);
}

TEST(SolvePnpTool, BadFilesNameTheProblem)
{
  TempDir dir("solve_pnp_bad");
  const std::string good_k = "camera_matrix: [950, 0, 790, 0, 950, 250, 0, 0, 1]\n";
  const std::string four = "correspondences: [[1, 2, 5, 0, 0], [3, 4, 5, 1, 0], [5, 6, 5, 0, 1], [7, 8, 6, 1, 1]]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{ not yaml", "not YAML"},
      {"- just a list\n", "expected a map"},
      {four, "missing 'camera_matrix'"},
      {good_k, "missing 'correspondences'"},
      {"camera_matrix: [950, 0, 790, 0, 950, 250, 0, 0]\n" + four, "needs 9"},
      {"camera_matrix: [950, 0, 790, 0, x, 250, 0, 0, 1]\n" + four, "entry 4 is not a number"},
      {good_k + "distortion: [0.1, 0.2, 0.3]\n" + four, "needs 4, 5 or 8"},
      {good_k + "correspondences: [[1, 2, 3, 4]]\n", "needs [u, v, x, y, z]"},
      {good_k + "correspondences: 7\n", "must be a list"},
      {good_k + "correspondences: [[1, 2, 5, 0, 0], [3, 4, 5, 1, 0], [5, 6, 5, 0, 1]]\n", "at least 4"},
      {"camera_matrix: [950, 0, 790, 0, 950, 250, 0, 0, 0]\n" + four, "not one"},
  };
  int i = 0;
  for (const auto& c : cases)
  {
    const std::string path = dir.file("bad" + std::to_string(i++) + ".yaml");
    writeFile(path, c.first);
    int rc = -1;
    const std::string out = run(toolPath("solve_pnp") + " " + path, &rc);
    EXPECT_EQ(rc, 1) << c.first << "\n" << out;
    EXPECT_NE(out.find(c.second), std::string::npos) << "expected '" << c.second << "' in: " << out;
  }
  int rc = -1;
  const std::string out = run(toolPath("solve_pnp") + " " + dir.file("missing.yaml"), &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("cannot open"), std::string::npos) << out;
}

TEST(RegisterCloudsTool, RegistersAndWrites)
{
  TempDir dir("register_clouds");
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  truth.translation() = Eigen::Vector3d(0.3, -0.2, 0.05);
  writeAsciiPcd(dir.file("target.pcd"), site(30000, 1, Eigen::Isometry3d::Identity()));
  writeAsciiPcd(dir.file("source.pcd"), site(20000, 2, truth.inverse()));
  for (const std::string method : {"pyramid_ceres", "point_to_plane", "point_to_point"})
  {
    int rc = -1;
    const std::string out = run(toolPath("register_clouds") + " " + dir.file("source.pcd") + " " +
                                    dir.file("target.pcd") + " --method " + method + " --output " + dir.file("T.txt"),
                                &rc);
    ASSERT_EQ(rc, 0) << out;
    for (const char* key : {"fitness:", "rmse_m:", "iterations:", "time_s:"})
      EXPECT_NE(out.find(key), std::string::npos) << out;
    double rot = 0, trans = 0;
    poseError(loadTransform(dir.file("T.txt")), truth, &rot, &trans);
    EXPECT_LT(rot, 0.2) << method;
    EXPECT_LT(trans, 0.02) << method;
  }
  // --init: starting from the truth gives the truth.
  saveTransform(dir.file("init.txt"), truth);
  int rc = -1;
  const std::string out = run(toolPath("register_clouds") + " " + dir.file("source.pcd") + " " +
                                  dir.file("target.pcd") + " --init " + dir.file("init.txt"),
                              &rc);
  EXPECT_EQ(rc, 0) << out;
}

TEST(RegisterCloudsTool, ReadsTheMalformedMlccHeader)
{
  const std::string mlcc = livox_surveillance_test::dataFile("mlcc_scene2_mid100middle_10.pcd");
  int rc = -1;
  const std::string out = run(toolPath("register_clouds") + " " + mlcc + " " + mlcc, &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("fitness: 1.0000"), std::string::npos) << out;
  EXPECT_EQ(out.substr(0, 8), "1 0 0 0\n") << out;
}

TEST(RegisterCloudsTool, BadInput)
{
  TempDir dir("register_clouds_bad");
  writeAsciiPcd(dir.file("a.pcd"), site(3000, 1, Eigen::Isometry3d::Identity()));
  writeFile(dir.file("junk.pcd"), "not a pcd\n");
  writeFile(dir.file("init_short.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  writeFile(dir.file("init_scaled.txt"), "2 0 0 0\n0 2 0 0\n0 0 2 0\n0 0 0 1\n");
  writeFile(dir.file("init_word.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 zero\n0 0 0 1\n");
  writeAsciiPcd(dir.file("empty.pcd"), Cloud());
  const std::string a = dir.file("a.pcd");
  const std::string tool = toolPath("register_clouds");
  const std::vector<std::tuple<std::string, int, std::string>> cases = {
      {tool + " " + a, 2, "needs SOURCE.pcd and TARGET.pcd"},
      {tool + " " + a + " " + a + " --method gicp", 2, "unknown registration method 'gicp'"},
      {tool + " " + a + " " + a + " --max-distance -1", 2, "--max-distance: must be > 0, got -1"},
      {tool + " " + a + " " + a + " --max-iterations 2.5", 2, "--max-iterations"},
      {tool + " " + a + " " + a + " --frobnicate", 2, "unknown option --frobnicate"},
      {tool + " " + dir.file("missing.pcd") + " " + a, 1, "missing.pcd"},
      {tool + " " + dir.file("junk.pcd") + " " + a, 1, "junk.pcd"},
      {tool + " " + a + " " + dir.file("empty.pcd"), 1, "reference has 0 finite points"},
      {tool + " " + a + " " + a + " --init " + dir.file("init_short.txt"), 1, "has 12 numbers"},
      {tool + " " + a + " " + a + " --init " + dir.file("init_scaled.txt"), 1, "not a rotation"},
      {tool + " " + a + " " + a + " --init " + dir.file("init_word.txt"), 1, "'zero' is not a finite number"},
      {tool + " --help", 0, "usage: register_clouds"},
  };
  for (const auto& c : cases)
  {
    int rc = -1;
    const std::string out = run(std::get<0>(c), &rc);
    EXPECT_EQ(rc, std::get<1>(c)) << std::get<0>(c) << "\n" << out;
    EXPECT_NE(out.find(std::get<2>(c)), std::string::npos) << "expected '" << std::get<2>(c) << "' in: " << out;
  }
}

TEST(OverlayLidarTool, DrawsLidarOneIntoCameraOne)
{
  TempDir dir("overlay");
  const std::string d = "livox_lane_detection_test_data/";
  using livox_surveillance_test::dataFile;
  int rc = -1;
  std::string out = run(toolPath("overlay_lidar") + " " + dataFile(d + "lidar1_config.txt") + " " +
                            dataFile(d + "lidar1_1589168946_0.pcd") + " " +
                            dataFile(d + "images/camera1_1589168946.jpg") + " " + dir.file("o.png"),
                        &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_TRUE(nonEmpty(dir.file("o.png")));
  writeFile(dir.file("bad_config.txt"), "intrinsic\n1 0 0\n0 1 0\n\ndistortion\n0 0 0\n");
  out = run(toolPath("overlay_lidar") + " " + dir.file("bad_config.txt") + " a.pcd b.jpg c.png", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("bad_config.txt"), std::string::npos) << out;
  run(toolPath("overlay_lidar") + " a b c", &rc);
  EXPECT_EQ(rc, 2);
}
