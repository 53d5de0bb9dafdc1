// solve_pnp: the lidar -> camera transform from a file of 2D-3D correspondences (EPnP + Ceres).
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "livox_surveillance/cli.h"
#include "livox_surveillance/registration.h"

using namespace livox_surveillance;

int main(int argc, char** argv)
{
  std::string output;
  double ransac_px = 8.0;
  std::vector<std::string> input;
  CommandLine cli("solve_pnp", "CORRESPONDENCES.yaml [--output T.txt] [--ransac-threshold PX]",
                  "The YAML holds camera_matrix (9 numbers, row-major), distortion (4, 5 or 8, OpenCV order) and\n"
                  "correspondences (a list of [u, v, x, y, z]: pixel, then the lidar point in metres).\n"
                  "Prints the 4 x 4 lidar -> camera transform (4 lines of 4 numbers), then the reprojection RMSE,\n"
                  "the inliers and the 6 x 6 pose covariance (rotation rad, translation m).\n"
                  "Exit 0: solved; 1: bad file or no valid pose; 2: bad command line.");
  cli.option("--output", &output, "T.txt", "writes the matrix alone");
  cli.option("--ransac-threshold", &ransac_px, "PX", "RANSAC inlier threshold, pixels > 0 (default 8)", 0.0,
             CommandLine::kUnbounded, CommandLine::kOpenMin);
  cli.positional(&input, "CORRESPONDENCES.yaml", 1, 1);
  cli.parse(argc, argv);
  CorrespondenceFile f;
  try
  {
    f = loadCorrespondences(input[0]);
  }
  catch (const std::exception& e)
  {
    std::cerr << "solve_pnp: " << e.what() << "\n";
    return 1;
  }
  PnpOptions opt;
  opt.ransac_threshold_px = ransac_px;
  const PnpResult r = solvePnp(f.correspondences, f.camera, opt);
  if (!r.ok)
  {
    std::cerr << "solve_pnp: no valid pose: " << r.message << "\n";
    return 1;
  }
  std::cout << formatMatrix(r.camera_from_lidar);
  std::printf("rmse_px: %.4f\ninliers: %zu of %zu\n", r.rmse_px, r.inliers, f.correspondences.size());
  if (r.covariance_ok)
  {
    std::printf("covariance (rotation rad, translation m):\n");
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        std::printf("%s%.6g%s", j ? " " : "  ", r.covariance(i, j), j == 5 ? "\n" : "");
  }
  else
    std::printf("covariance: not available (Ceres could not invert the problem)\n");
  if (!output.empty())
  {
    try
    {
      saveTransform(output, r.camera_from_lidar);
    }
    catch (const std::exception& e)
    {
      std::cerr << "solve_pnp: " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}
