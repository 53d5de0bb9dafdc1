// overlay_lidar: draws a lidar cloud into a camera image with a lidar -> camera calibration.
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "livox_surveillance/cli.h"
#include "livox_surveillance/registration.h"

using namespace livox_surveillance;

int main(int argc, char** argv)
{
  std::vector<std::string> files;
  std::string transform;
  double max_range = 60.0;
  CommandLine cli("overlay_lidar", "CONFIG.txt CLOUD.pcd IMAGE OUTPUT.png [--max-range M] [--transform T.txt]",
                  "Projects the lidar points of CLOUD.pcd into IMAGE with the camera K and distortion of CONFIG.txt\n"
                  "(the lidarN_config.txt format of the Livox lane-detection set) and its lidar -> camera extrinsic\n"
                  "(or the 4 x 4 of --transform), coloured by range (red near, blue at --max-range), and writes\n"
                  "OUTPUT.png. Exit 0: written; 1: bad file; 2: bad command line.");
  cli.option("--max-range", &max_range, "M", "range of the blue end, m > 0 (default 60)", 0.0,
             CommandLine::kUnbounded, CommandLine::kOpenMin);
  cli.option("--transform", &transform, "T.txt", "the lidar -> camera 4 x 4 (e.g. solve_pnp's --output)");
  cli.positional(&files, "CONFIG.txt CLOUD.pcd IMAGE OUTPUT.png", 4, 4);
  cli.parse(argc, argv);
  try
  {
    const LivoxCameraConfig cfg = loadLivoxCameraConfig(files[0]);
    const Cloud::Ptr cloud = loadPcdCloud(files[1]);
    const Eigen::Isometry3d t = transform.empty() ? cfg.camera_from_lidar : loadTransform(transform);
    cv::Mat image = cv::imread(files[2], cv::IMREAD_COLOR);
    if (image.empty())
      throw std::runtime_error(files[2] + ": cannot read the image");
    const size_t n = drawLidarOverlay(&image, *cloud, cfg.camera, t, max_range);
    if (!cv::imwrite(files[3], image, {cv::IMWRITE_PNG_COMPRESSION, 9}))
      throw std::runtime_error(files[3] + ": cannot write");
    std::cout << "overlay_lidar: " << n << " of " << cloud->size() << " points drawn into " << files[3] << "\n";
  }
  catch (const std::exception& e)
  {
    std::cerr << "overlay_lidar: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
