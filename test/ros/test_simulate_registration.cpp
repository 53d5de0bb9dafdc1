// simulate_registration: its files are solve_pnp's and register_clouds' input and hold the truth;
// bad arguments and outputs are named.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "../core/temp_dir.h"
#include "livox_surveillance/registration.h"
#include "tool_runner.h"

using namespace livox_surveillance;
using namespace livox_surveillance_test;

TEST(SimulateRegistrationTool, FilesFeedSolvePnpAndRegisterClouds)
{
  TempDir dir("simulate_registration");
  const std::string out = dir.file("courtyard");
  int rc = -1;
  std::string text = run(toolPath("simulate_registration") + " --lidar-time 1 " + out, &rc);
  ASSERT_EQ(exitCode(rc), 0) << text;
  for (const char* f : {"correspondences.yaml", "lidar.pcd", "reference.pcd", "camera.png", "truth_camera_from_lidar.txt",
                        "truth_site_from_lidar.txt", "truth_site_from_camera.txt", "init_site_from_lidar.txt"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  // The camera stage from the YAML recovers the written truth.
  text = run(toolPath("solve_pnp") + " " + out + "/correspondences.yaml --output " + dir.file("T.txt"), &rc);
  ASSERT_EQ(exitCode(rc), 0) << text;
  double rot = 0, trans = 0;
  poseError(loadTransform(dir.file("T.txt")), loadTransform(out + "/truth_camera_from_lidar.txt"), &rot, &trans);
  EXPECT_LT(rot, 0.5) << text;
  EXPECT_LT(trans, 0.05) << text;
  // The chain of the truth files holds: site <- lidar = (site <- camera)(camera <- lidar).
  const Eigen::Isometry3d chain =
      loadTransform(out + "/truth_site_from_camera.txt") * loadTransform(out + "/truth_camera_from_lidar.txt");
  poseError(chain, loadTransform(out + "/truth_site_from_lidar.txt"), &rot, &trans);
  EXPECT_LT(rot, 1e-6);
  EXPECT_LT(trans, 1e-6);
  // The PCD files are register_clouds' input: from 5 deg / 0.5 m off to the truth.
  text = run(toolPath("register_clouds") + " " + out + "/lidar.pcd " + out + "/reference.pcd --init " + out +
                 "/init_site_from_lidar.txt --output " + dir.file("R.txt"),
             &rc);
  ASSERT_EQ(exitCode(rc), 0) << text;
  poseError(loadTransform(dir.file("R.txt")), loadTransform(out + "/truth_site_from_lidar.txt"), &rot, &trans);
  EXPECT_LT(rot, 0.05) << text;
  EXPECT_LT(trans, 0.01) << text;
  std::printf("[ measured ] courtyard files: solve_pnp and register_clouds within %.4f deg / %.2f cm of the truth (fine)\n",
              rot, 100 * trans);
}

TEST(SimulateRegistrationTool, BadArgumentsAndOutputs)
{
  TempDir dir("simulate_registration_bad");
  int rc = -1;
  std::string text = run(toolPath("simulate_registration") + " --wrong-matches 2 " + dir.file("o"), &rc);
  EXPECT_EQ(exitCode(rc), 2) << text;
  EXPECT_NE(text.find("--wrong-matches"), std::string::npos) << text;
  text = run(toolPath("simulate_registration") + " --seed 1.5 " + dir.file("o"), &rc);
  EXPECT_EQ(exitCode(rc), 2) << text;
  EXPECT_NE(text.find("--seed"), std::string::npos) << text;
  text = run(toolPath("simulate_registration") + " --scene " + dir.file("none.yaml") + " " + dir.file("o"), &rc);
  EXPECT_EQ(exitCode(rc), 1) << text;
  EXPECT_NE(text.find("none.yaml"), std::string::npos) << text;
  // An output folder that cannot be made: a file stands where it should be.
  text = run("touch " + dir.file("file") + " && " + toolPath("simulate_registration") + " " + dir.file("file"), &rc);
  EXPECT_EQ(exitCode(rc), 1) << text;
  EXPECT_NE(text.find("simulate_registration:"), std::string::npos) << text;
  text = run(toolPath("simulate_registration"), &rc);
  EXPECT_EQ(exitCode(rc), 2) << text;
}
