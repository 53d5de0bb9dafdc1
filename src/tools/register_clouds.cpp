// register_clouds: the source -> target transform between two PCD clouds (default or PCL ICP).
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "livox_surveillance/cli.h"
#include "livox_surveillance/registration.h"

using namespace livox_surveillance;

int main(int argc, char** argv)
{
  std::string init_path, output, method;
  std::vector<std::string> files;
  CloudRegistrationOptions opt;
  CommandLine cli("register_clouds",
                  "SOURCE.pcd TARGET.pcd [--init T.txt] [--method NAME] [--output T.txt]\n"
                  "                       [--max-distance M] [--max-iterations N]",
                  "Prints the 4 x 4 source -> target transform (maps source points into the target's frame; 4 lines\n"
                  "of 4 numbers), then fitness, RMSE, iterations and time.\n"
                  "--method: pyramid_ceres (default: voxel pyramid, Ceres point-to-plane, median + MAD outlier\n"
                  "gate), point_to_plane (PCL IterativeClosestPointWithNormals), point_to_point (PCL\n"
                  "IterativeClosestPoint).\n"
                  "Exit 0: registered; 1: bad file or refused registration; 2: bad command line.");
  cli.option("--init", &init_path, "T.txt", "a starting transform in the same format (default identity)");
  cli.option("--method", &method, "NAME", "pyramid_ceres (default), point_to_plane, point_to_point (above)");
  cli.option("--output", &output, "T.txt", "writes the matrix alone");
  cli.option("--max-distance", &opt.max_correspondence_m, "M", "association distance, m > 0 (default 1)", 0.0,
             CommandLine::kUnbounded, CommandLine::kOpenMin);
  cli.option("--max-iterations", &opt.max_iterations, "N", "per pyramid level and for the PCL methods, in [1, 100000] (default 50)", 1, 100000);
  cli.positional(&files, "SOURCE.pcd TARGET.pcd", 0, 2);
  cli.parse(argc, argv);
  if (files.size() != 2)
    cli.fail("needs SOURCE.pcd and TARGET.pcd (got " + std::to_string(files.size()) + " file(s))");
  if (!method.empty())
  {
    try
    {
      opt.method = methodFromName(method);
    }
    catch (const std::exception& e)
    {
      cli.fail(std::string("--method: ") + e.what());
    }
  }
  Cloud::Ptr source, target;
  Eigen::Isometry3d init = Eigen::Isometry3d::Identity();
  try
  {
    source = loadPcdCloud(files[0]);
    target = loadPcdCloud(files[1]);
    if (!init_path.empty())
      init = loadTransform(init_path);
  }
  catch (const std::exception& e)
  {
    std::cerr << "register_clouds: " << e.what() << "\n";
    return 1;
  }
  const CloudRegistrationResult r = registerClouds(*source, *target, init, opt);
  if (!r.ok)
  {
    std::cerr << "register_clouds: no valid transform: " << r.message << "\n";
    return 1;
  }
  std::cout << formatMatrix(r.target_from_source);
  std::printf("method: %s\nfitness: %.4f\nrmse_m: %.5f\niterations: %d\ntime_s: %.3f\n", methodName(opt.method).c_str(),
              r.fitness, r.inlier_rmse, r.iterations, r.time_s);
  if (!output.empty())
  {
    try
    {
      saveTransform(output, r.target_from_source);
    }
    catch (const std::exception& e)
    {
      std::cerr << "register_clouds: " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}
