// register_clouds: the source -> target transform between two PCD clouds (default or PCL ICP).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "livox_surveillance/registration.h"

using namespace livox_surveillance;

namespace
{
constexpr const char* kUsage =
    "usage: register_clouds SOURCE.pcd TARGET.pcd [--init T.txt] [--method NAME] [--output T.txt]\n"
    "                       [--max-distance M] [--max-iterations N]\n"
    "Prints the 4 x 4 source -> target transform (maps source points into the target's frame; 4 lines\n"
    "of 4 numbers), then fitness, RMSE, iterations and time. --init: a starting transform in the same\n"
    "format (default identity). --method: pyramid_ceres (default: voxel pyramid, Ceres point-to-plane,\n"
    "median + MAD outlier gate), point_to_plane (PCL IterativeClosestPointWithNormals), point_to_point\n"
    "(PCL IterativeClosestPoint). --max-distance: association distance, m (default 1). --output writes\n"
    "the matrix alone. Exit 0: registered; 1: bad file or refused registration; 2: bad command line.\n";

struct Args
{
  std::string source, target, init, output;
  CloudRegistrationOptions opt;
};

bool positiveNumber(const std::string& opt, const std::string& v, double* out)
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
    std::cerr << "register_clouds: " << opt << " must be a positive number, got '" << v << "'\n";
    return false;
  }
  *out = x;
  return true;
}

// Returns -1 to go on, else the exit code (0 for --help, 2 for a bad command line).
int parseArgs(int argc, char** argv, Args* a)
{
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i)
  {
    const std::string s = argv[i];
    if (s == "--help" || s == "-h")
    {
      std::cout << kUsage;
      return 0;
    }
    if (s == "--init" || s == "--method" || s == "--output" || s == "--max-distance" || s == "--max-iterations")
    {
      if (i + 1 >= argc)
      {
        std::cerr << "register_clouds: " << s << " needs a value\n" << kUsage;
        return 2;
      }
      const std::string v = argv[++i];
      double x = 0;
      if (s == "--init")
        a->init = v;
      else if (s == "--output")
        a->output = v;
      else if (s == "--method")
      {
        try
        {
          a->opt.method = methodFromName(v);
        }
        catch (const std::exception& e)
        {
          std::cerr << "register_clouds: --method: " << e.what() << "\n";
          return 2;
        }
      }
      else if (!positiveNumber(s, v, &x))
        return 2;
      else if (s == "--max-distance")
        a->opt.max_correspondence_m = x;
      else
      {
        if (x != std::floor(x) || x > 100000)
        {
          std::cerr << "register_clouds: --max-iterations must be a whole number up to 100000, got '" << v << "'\n";
          return 2;
        }
        a->opt.max_iterations = static_cast<int>(x);
      }
    }
    else if (!s.empty() && s[0] == '-')
    {
      std::cerr << "register_clouds: unknown option " << s << "\n" << kUsage;
      return 2;
    }
    else
      files.push_back(s);
  }
  if (files.size() != 2)
  {
    std::cerr << "register_clouds: needs SOURCE.pcd and TARGET.pcd (got " << files.size() << " files)\n" << kUsage;
    return 2;
  }
  a->source = files[0];
  a->target = files[1];
  return -1;
}
}  // namespace

int main(int argc, char** argv)
{
  Args args;
  const int rc = parseArgs(argc, argv, &args);
  if (rc >= 0)
    return rc;
  Cloud::Ptr source, target;
  Eigen::Isometry3d init = Eigen::Isometry3d::Identity();
  try
  {
    source = loadPcdCloud(args.source);
    target = loadPcdCloud(args.target);
    if (!args.init.empty())
      init = loadTransform(args.init);
  }
  catch (const std::exception& e)
  {
    std::cerr << "register_clouds: " << e.what() << "\n";
    return 1;
  }
  const CloudRegistrationResult r = registerClouds(*source, *target, init, args.opt);
  if (!r.ok)
  {
    std::cerr << "register_clouds: no valid transform: " << r.message << "\n";
    return 1;
  }
  std::cout << formatMatrix(r.target_from_source);
  std::printf("method: %s\nfitness: %.4f\nrmse_m: %.5f\niterations: %d\ntime_s: %.3f\n", methodName(args.opt.method).c_str(),
              r.fitness, r.inlier_rmse, r.iterations, r.time_s);
  if (!args.output.empty())
  {
    try
    {
      saveTransform(args.output, r.target_from_source);
    }
    catch (const std::exception& e)
    {
      std::cerr << "register_clouds: " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}
