// overlay_lidar: draws a lidar cloud into a camera image with a lidar -> camera calibration.
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "livox_surveillance/registration.h"

using namespace livox_surveillance;

namespace
{
constexpr const char* kUsage =
    "usage: overlay_lidar CONFIG.txt CLOUD.pcd IMAGE OUTPUT.png [--max-range M] [--transform T.txt]\n"
    "Projects the lidar points of CLOUD.pcd into IMAGE with the camera K and distortion of CONFIG.txt\n"
    "(the lidarN_config.txt format of the Livox lane-detection set) and its lidar -> camera extrinsic\n"
    "(or the 4 x 4 of --transform, e.g. solve_pnp's --output), coloured by range (red near, blue at\n"
    "--max-range, default 60 m), and writes OUTPUT.png. Exit 0: written; 1: bad file; 2: bad command line.\n";

struct Args
{
  std::vector<std::string> files;
  std::string transform;
  double max_range = 60.0;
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
    if ((s == "--max-range" || s == "--transform") && i + 1 < argc)
    {
      const std::string v = argv[++i];
      if (s == "--transform")
      {
        a->transform = v;
        continue;
      }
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
        std::cerr << "overlay_lidar: --max-range must be a positive number of metres, got '" << v << "'\n";
        return 2;
      }
      a->max_range = x;
    }
    else if (!s.empty() && s[0] == '-')
    {
      std::cerr << "overlay_lidar: unknown or incomplete option " << s << "\n" << kUsage;
      return 2;
    }
    else
      a->files.push_back(s);
  }
  if (a->files.size() != 4)
  {
    std::cerr << "overlay_lidar: needs CONFIG.txt CLOUD.pcd IMAGE OUTPUT.png\n" << kUsage;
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
  try
  {
    const LivoxCameraConfig cfg = loadLivoxCameraConfig(args.files[0]);
    const Cloud::Ptr cloud = loadPcdCloud(args.files[1]);
    const Eigen::Isometry3d t = args.transform.empty() ? cfg.camera_from_lidar : loadTransform(args.transform);
    cv::Mat image = cv::imread(args.files[2], cv::IMREAD_COLOR);
    if (image.empty())
      throw std::runtime_error(args.files[2] + ": cannot read the image");
    const size_t n = drawLidarOverlay(&image, *cloud, cfg.camera, t, args.max_range);
    if (!cv::imwrite(args.files[3], image, {cv::IMWRITE_PNG_COMPRESSION, 9}))
      throw std::runtime_error(args.files[3] + ": cannot write");
    std::cout << "overlay_lidar: " << n << " of " << cloud->size() << " points drawn into " << args.files[3] << "\n";
  }
  catch (const std::exception& e)
  {
    std::cerr << "overlay_lidar: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
