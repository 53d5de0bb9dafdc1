// Benchmark: PCL point-to-point, PCL point-to-plane and the default registration on the real mlcc split.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "livox_surveillance/cli.h"
#include "livox_surveillance/ros/data_dir.h"
#include "livox_surveillance/registration.h"

using namespace livox_surveillance;

int main(int argc, char** argv)
{
  std::string data = defaultDataDir();  // $LIVOX_DATA_DIR, else beside the checkout, found at run time
  int runs = 3;
  double rotation_deg = 3.0, translation_m = 0.3;
  std::vector<std::string> pyramid_lists;
  CommandLine cli("benchmark_registration",
                  "[--data DIR] [--runs N] [--rotation DEG] [--translation M]\n"
                  "                              [--pyramid V1,V2,...]",
                  "Splits the real mlcc scene (DIR/mlcc_scene2_mid100middle_10.pcd) into its even and odd points (two\n"
                  "rosette samplings of one real scene), moves the odd half by a known rotation and translation, and\n"
                  "registers it back with PCL point-to-point ICP, PCL point-to-plane ICP and the default\n"
                  "(pyramid_ceres), all on the same input in the same run, N times each: prints the median time and\n"
                  "the rotation / translation errors.");
  cli.option("--data", &data, "DIR", "the real-data folder (default: beside the checkout)");
  cli.option("--runs", &runs, "N", "runs of each method, in [1, 100] (default 3)", 1, 100);
  cli.option("--rotation", &rotation_deg, "DEG", "rotation of the odd half, in [0, 30] (default 3)", 0.0, 30.0);
  cli.option("--translation", &translation_m, "M", "translation of the odd half, in [0, 5] (default 0.3)", 0.0,
             5.0);
  cli.repeated("--pyramid", &pyramid_lists, "V1,V2,...",
               "the default's voxel sizes in m, coarse to fine, each in [0, 10] (0 = full resolution)");
  cli.parse(argc, argv);
  std::vector<double> pyramid = CloudRegistrationOptions().pyramid_voxels_m;
  if (!pyramid_lists.empty())  // the last one given
  {
    pyramid.clear();
    std::string item;
    std::istringstream list(pyramid_lists.back());
    while (std::getline(list, item, ','))
    {
      double v = 0;
      const std::string bad = CommandLine::number(item, 0, 10, &v);
      if (!bad.empty())
        cli.fail("--pyramid: " + bad);
      pyramid.push_back(v);
    }
    if (pyramid.empty())
      cli.fail("--pyramid needs at least one voxel size");
  }
  Cloud::Ptr all;
  const std::string path = data + "/mlcc_scene2_mid100middle_10.pcd";
  try
  {
    all = loadPcdCloud(path);
  }
  catch (const std::exception& e)
  {
    std::cerr << "benchmark_registration: " << e.what() << "\n";
    return 1;
  }
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();  // target <- source
  truth.linear() = Eigen::AngleAxisd(rotation_deg * M_PI / 180, Eigen::Vector3d(0.1, 0.2, 1).normalized())
                       .toRotationMatrix();
  truth.translation() = Eigen::Vector3d(0.25, -0.15, 0.1).normalized() * translation_m;
  Cloud source, target;
  splitAlternatePoints(*all, truth, &source, &target);
  std::printf("mlcc split: source %zu points (odd), target %zu points (even), moved by %.2f deg / %.3f m; %d runs\n",
              source.size(), target.size(), rotation_deg, translation_m, runs);
  std::printf("%-16s %10s %12s %12s %8s %10s %10s\n", "method", "time_s", "rot_err_deg", "trans_err_m", "iters",
              "fitness", "ok");
  for (auto m : {RegistrationMethod::PclPointToPoint, RegistrationMethod::PclPointToPlane,
                 RegistrationMethod::PyramidCeres})
  {
    CloudRegistrationOptions opt;
    opt.method = m;
    opt.pyramid_voxels_m = pyramid;
    std::vector<double> times;
    CloudRegistrationResult r;
    for (int k = 0; k < runs; ++k)
    {
      r = registerClouds(source, target, Eigen::Isometry3d::Identity(), opt);
      times.push_back(r.time_s);
    }
    std::sort(times.begin(), times.end());
    double rot = 0, trans = 0;
    poseError(r.target_from_source, truth, &rot, &trans);
    std::printf("%-16s %10.3f %12.4f %12.4f %8d %10.4f %10s\n", methodName(m).c_str(), times[times.size() / 2], rot,
                trans, r.iterations, r.fitness, r.ok ? "yes" : r.message.c_str());
  }
  return 0;
}
