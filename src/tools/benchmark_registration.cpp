// Benchmark: PCL point-to-point, PCL point-to-plane and the default registration on the real mlcc split.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "livox_surveillance/ros/data_dir.h"
#include "livox_surveillance/registration.h"

using namespace livox_surveillance;

namespace
{
constexpr const char* kUsage =
    "usage: benchmark_registration [--data DIR] [--runs N] [--rotation DEG] [--translation M]\n"
    "                              [--pyramid V1,V2,...]\n"
    "Splits the real mlcc scene (DIR/mlcc_scene2_mid100middle_10.pcd) into its even and odd points (two\n"
    "rosette samplings of one real scene), moves the odd half by a known rotation (default 3 deg) and\n"
    "translation (default 0.3 m), and registers it back with PCL point-to-point ICP, PCL point-to-plane\n"
    "ICP and the default (pyramid_ceres), all on the same input in the same run, N times each (default 3):\n"
    "prints the median time and the rotation / translation errors. DIR defaults to the real-data folder\n"
    "beside the checkout. --pyramid: the default's voxel sizes in m, coarse to fine (0 = full resolution).\n";

bool number(const std::string& opt, const std::string& v, double lo, double hi, double* out)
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
  if (used != v.size() || !(x >= lo && x <= hi))
  {
    std::cerr << "benchmark_registration: " << opt << " must be a number in [" << lo << ", " << hi << "], got '" << v
              << "'\n";
    return false;
  }
  *out = x;
  return true;
}

struct Args
{
  std::string data = defaultDataDir();  // $LIVOX_DATA_DIR, else beside the checkout, found at run time
  int runs = 3;
  double rotation_deg = 3.0, translation_m = 0.3;
  std::vector<double> pyramid = CloudRegistrationOptions().pyramid_voxels_m;
};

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
    if ((s == "--data" || s == "--runs" || s == "--rotation" || s == "--translation" || s == "--pyramid") &&
        i + 1 < argc)
    {
      const std::string v = argv[++i];
      double x = 0;
      if (s == "--pyramid")
      {
        a->pyramid.clear();
        std::string item;
        std::istringstream list(v);
        while (std::getline(list, item, ','))
        {
          if (!number(s, item, 0, 10, &x))
            return 2;
          a->pyramid.push_back(x);
        }
        if (a->pyramid.empty())
        {
          std::cerr << "benchmark_registration: --pyramid needs at least one voxel size\n";
          return 2;
        }
      }
      else if (s == "--data")
        a->data = v;
      else if (s == "--runs")
      {
        if (!number(s, v, 1, 100, &x) || x != std::floor(x))
          return 2;
        a->runs = static_cast<int>(x);
      }
      else if (!number(s, v, 0, s == "--rotation" ? 30 : 5, &x))
        return 2;
      else if (s == "--rotation")
        a->rotation_deg = x;
      else
        a->translation_m = x;
    }
    else
    {
      std::cerr << "benchmark_registration: unknown or incomplete option " << s << "\n" << kUsage;
      return 2;
    }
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
  Cloud::Ptr all;
  const std::string path = args.data + "/mlcc_scene2_mid100middle_10.pcd";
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
  truth.linear() = Eigen::AngleAxisd(args.rotation_deg * M_PI / 180, Eigen::Vector3d(0.1, 0.2, 1).normalized())
                       .toRotationMatrix();
  truth.translation() = Eigen::Vector3d(0.25, -0.15, 0.1).normalized() * args.translation_m;
  const Eigen::Isometry3d inv = truth.inverse();
  Cloud source, target;
  for (size_t i = 0; i < all->size(); ++i)
  {
    const auto& p = (*all)[i];
    if (i % 2 == 0)
      target.push_back(p);
    else
    {
      const Eigen::Vector3d q = inv * p.getVector3fMap().cast<double>();
      source.push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
    }
  }
  std::printf("mlcc split: source %zu points (odd), target %zu points (even), moved by %.2f deg / %.3f m; %d runs\n",
              source.size(), target.size(), args.rotation_deg, args.translation_m, args.runs);
  std::printf("%-16s %10s %12s %12s %8s %10s %10s\n", "method", "time_s", "rot_err_deg", "trans_err_m", "iters",
              "fitness", "ok");
  for (auto m : {RegistrationMethod::PclPointToPoint, RegistrationMethod::PclPointToPlane,
                 RegistrationMethod::PyramidCeres})
  {
    CloudRegistrationOptions opt;
    opt.method = m;
    opt.pyramid_voxels_m = args.pyramid;
    std::vector<double> times;
    CloudRegistrationResult r;
    for (int k = 0; k < args.runs; ++k)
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
