// solve_pnp: the lidar -> camera transform from a file of 2D-3D correspondences (EPnP + Ceres).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "livox_surveillance/registration.h"

using namespace livox_surveillance;

namespace
{
constexpr const char* kUsage =
    "usage: solve_pnp CORRESPONDENCES.yaml [--output T.txt] [--ransac-threshold PX]\n"
    "The YAML holds camera_matrix (9 numbers, row-major), distortion (4, 5 or 8, OpenCV order) and\n"
    "correspondences (a list of [u, v, x, y, z]: pixel, then the lidar point in metres).\n"
    "Prints the 4 x 4 lidar -> camera transform (4 lines of 4 numbers), then the reprojection RMSE,\n"
    "the inliers and the 6 x 6 pose covariance (rotation rad, translation m). --output writes the\n"
    "matrix alone. Exit 0: solved; 1: bad file or no valid pose; 2: bad command line.\n";

struct Args
{
  std::string input, output;
  double ransac_px = 8.0;
};

// Returns -1 to go on, else the exit code (0 for --help, 2 for a bad command line).
int parseArgs(int argc, char** argv, Args* a)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string s = argv[i];
    if (s == "--help" || s == "-h")
    {
      std::cout << kUsage;
      return 0;
    }
    if (s == "--output" || s == "--ransac-threshold")
    {
      if (i + 1 >= argc)
      {
        std::cerr << "solve_pnp: " << s << " needs a value\n" << kUsage;
        return 2;
      }
      const std::string v = argv[++i];
      if (s == "--output")
        a->output = v;
      else
      {
        size_t used = 0;
        double x = 0;
        try
        {
          x = std::stod(v, &used);
        }
        catch (const std::exception&)
        {
          used = 0;
        }
        if (used != v.size() || !(x > 0) || !std::isfinite(x))
        {
          std::cerr << "solve_pnp: --ransac-threshold must be a positive number of pixels, got '" << v << "'\n";
          return 2;
        }
        a->ransac_px = x;
      }
    }
    else if (!s.empty() && s[0] == '-')
    {
      std::cerr << "solve_pnp: unknown option " << s << "\n" << kUsage;
      return 2;
    }
    else if (a->input.empty())
      a->input = s;
    else
    {
      std::cerr << "solve_pnp: one correspondences file only (got '" << s << "' too)\n" << kUsage;
      return 2;
    }
  }
  if (a->input.empty())
  {
    std::cerr << kUsage;
    return 2;
  }
  return -1;
}
}  // namespace

int main(int argc, char** argv)
{
  Args args;
  const int rc = parseArgs(argc, argv, &args);
  if (rc >= 0)
    return rc;
  CorrespondenceFile f;
  try
  {
    f = loadCorrespondences(args.input);
  }
  catch (const std::exception& e)
  {
    std::cerr << "solve_pnp: " << e.what() << "\n";
    return 1;
  }
  PnpOptions opt;
  opt.ransac_threshold_px = args.ransac_px;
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
  if (!args.output.empty())
  {
    try
    {
      saveTransform(args.output, r.camera_from_lidar);
    }
    catch (const std::exception& e)
    {
      std::cerr << "solve_pnp: " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}
