// simulate_registration: writes what the simulator gives the registration, with its truth, as files
// for solve_pnp and register_clouds (and, with --evaluate, runs both and prints their errors).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <pcl/io/pcd_io.h>

#include "livox_surveillance/cli.h"
#include "livox_surveillance/registration.h"
#include "livox_surveillance/ros/simulator_messages.h"
#include "livox_surveillance/sim_camera.h"

using namespace livox_surveillance;

int main(int argc, char** argv)
{
  SimulationSpec spec;
  TargetOptions targets;
  targets.wrong_matches = 0.2;
  SurveyOptions survey;
  double seed = 1.0, lidar_time = 1.0, start_rot = 5.0, start_trans = 0.5;
  bool evaluate = false;
  std::vector<std::string> out_arg;
  CommandLine cli("simulate_registration", "[options] OUT_DIR",
                  "Writes into OUT_DIR (created if needed) the simulated scene's registration inputs and truth:\n"
                  "  correspondences.yaml   solve_pnp's input: the camera and the targets' 2D-3D correspondences\n"
                  "  lidar.pcd              the lidar's static returns over --lidar-time s (sensor frame)\n"
                  "  reference.pcd          the survey reference cloud (site frame)\n"
                  "  camera.png             the camera's rendered image\n"
                  "  truth_camera_from_lidar.txt, truth_site_from_lidar.txt, truth_site_from_camera.txt\n"
                  "  init_site_from_lidar.txt  the truth moved by --start-rotation / --start-translation\n"
                  "--evaluate then runs solve_pnp's and register_clouds' core on them, prints the errors and writes\n"
                  "overlay.png (the lidar drawn into camera.png with the solved pose).");
  cli.option("--scene", &spec.scene, "NAME|FILE", "shipped scene or a scene .yaml (default courtyard)");
  cli.option("--seed", &seed, "N", "random seed (default 1)", 0.0, 4294967295.0);
  cli.option("--pixel-noise", &targets.pixel_noise, "PX", "target pixel noise, 1 sigma (default 1)", 0.0, 100.0);
  cli.option("--wrong-matches", &targets.wrong_matches, "SHARE", "share of wrong correspondences (default 0.2)", 0.0,
             1.0);
  cli.option("--reference-noise", &survey.noise, "M", "survey noise, 1 sigma per axis (default 0.01)", 0.0, 1.0);
  cli.option("--lidar-time", &lidar_time, "S", "seconds of lidar returns in lidar.pcd (default 1)", 0.01, 60.0);
  cli.option("--start-rotation", &start_rot, "DEG", "rotation of init_site_from_lidar.txt off the truth (default 5)",
             0.0, 90.0);
  cli.option("--start-translation", &start_trans, "M",
             "translation of init_site_from_lidar.txt off the truth (default 0.5)", 0.0, 100.0);
  cli.flag("--evaluate", &evaluate, "run the camera and reference registrations and print their errors");
  cli.positional(&out_arg, "OUT_DIR", 1, 1);
  cli.parse(argc, argv);
  if (seed != std::floor(seed))
  {
    std::cerr << "simulate_registration: --seed needs a whole number, got " << seed << "\n";
    return 2;
  }
  spec.options.seed = targets.seed = survey.seed = static_cast<uint64_t>(seed);
  const std::filesystem::path dir(out_arg[0]);
  try
  {
    std::filesystem::create_directories(dir);
    const std::unique_ptr<Simulator> sim = makeSimulator(spec);
    const RegistrationTruth truth = registrationTruth(*sim, 0.0);
    const CameraIntrinsics cam = sceneIntrinsics(sim->scene().camera);
    const std::vector<Correspondence2D3D> corr =
        targetCorrespondences(observeTargets(*sim, targets), sim->scene().camera, targets);
    std::ofstream y(dir / "correspondences.yaml");
    y << correspondencesYaml(cam, corr);
    if (!y.good())
      throw std::runtime_error((dir / "correspondences.yaml").string() + ": cannot write");
    y.close();
    Cloud lidar;
    std::vector<SimPoint> pts;
    sim->simulate(0, static_cast<size_t>(sim->firstIndexAt(static_cast<int64_t>(lidar_time * 1e9))), &pts);
    for (const SimPoint& p : pts)
      if (p.object >= 0 && p.label == 0)
        lidar.push_back(pcl::PointXYZ(p.x, p.y, p.z));
    const Cloud reference = surveyCloud(*sim, survey);
    if (pcl::io::savePCDFileBinary((dir / "lidar.pcd").string(), lidar) != 0 ||
        pcl::io::savePCDFileBinary((dir / "reference.pcd").string(), reference) != 0)
      throw std::runtime_error(dir.string() + ": cannot write the PCD files");
    const cv::Mat image = renderCameraImage(*sim, 2);
    if (!cv::imwrite((dir / "camera.png").string(), image))
      throw std::runtime_error((dir / "camera.png").string() + ": cannot write");
    saveTransform((dir / "truth_camera_from_lidar.txt").string(), truth.camera_from_lidar);
    saveTransform((dir / "truth_site_from_lidar.txt").string(), truth.site_from_lidar);
    saveTransform((dir / "truth_site_from_camera.txt").string(), truth.site_from_camera);
    Eigen::Isometry3d off = Eigen::Isometry3d::Identity();
    off.linear() =
        Eigen::AngleAxisd(start_rot * M_PI / 180.0, Eigen::Vector3d(0.3, -0.4, 1).normalized()).toRotationMatrix();
    off.translation() = Eigen::Vector3d(0.3, -0.3, 0.26).normalized() * start_trans;
    const Eigen::Isometry3d init = truth.site_from_lidar * off;
    saveTransform((dir / "init_site_from_lidar.txt").string(), init);
    std::printf("simulate_registration: scene %s: %zu correspondences (%.1f px noise, %.0f %% wrong), lidar %zu points, "
                "reference %zu points, written to %s\n",
                sim->scene().name.c_str(), corr.size(), targets.pixel_noise, 100 * targets.wrong_matches, lidar.size(),
                reference.size(), dir.string().c_str());
    if (!evaluate)
      return 0;
    double rot = 0, trans = 0;
    const PnpResult p = solvePnp(corr, cam);
    if (p.ok)
    {
      poseError(p.camera_from_lidar, truth.camera_from_lidar, &rot, &trans);
      std::printf("camera    (EPnP + Ceres): %zu inliers of %zu, RMSE %.2f px | error %.3f deg, %.2f cm\n", p.inliers,
                  corr.size(), p.rmse_px, rot, 100 * trans);
      cv::Mat overlay = image.clone();  // the lidar drawn into the camera with the solved pose
      drawLidarOverlay(&overlay, lidar, cam, p.camera_from_lidar, 40.0);
      if (!cv::imwrite((dir / "overlay.png").string(), overlay))
        throw std::runtime_error((dir / "overlay.png").string() + ": cannot write");
    }
    else
      std::printf("camera    (EPnP + Ceres): refused: %s\n", p.message.c_str());
    const CloudRegistrationResult c = registerClouds(lidar, reference, init);
    if (c.ok)
    {
      poseError(c.target_from_source, truth.site_from_lidar, &rot, &trans);
      std::printf("reference (%s) from %.1f deg / %.2f m off: fitness %.2f, RMSE %.4f m, %d iterations, %.2f s | "
                  "error %.4f deg, %.2f cm\n",
                  methodName(RegistrationMethod::PyramidCeres).c_str(), start_rot, start_trans, c.fitness, c.inlier_rmse,
                  c.iterations, c.time_s, rot, 100 * trans);
    }
    else
      std::printf("reference: refused: %s\n", c.message.c_str());
    return p.ok && c.ok ? 0 : 1;
  }
  catch (const std::exception& e)
  {
    std::cerr << "simulate_registration: " << e.what() << "\n";
    return 1;
  }
}
