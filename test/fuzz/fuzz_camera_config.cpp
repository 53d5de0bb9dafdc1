// Fuzz harness: the Livox camera config reader (loadLivoxCameraConfig: intrinsic, distortion and
// extrinsic blocks between label lines).
#include "fuzz_util.h"
#include "livox_surveillance/registration.h"

LIVOX_FUZZ_HARNESS(camera_config)
{
  static livox_surveillance_fuzz::ScratchFile file("camera.txt");
  const std::string& path = file.write(data, size);
  return livox_surveillance_fuzz::guardedRunNaming(path, [&] {
    const livox_surveillance::LivoxCameraConfig c = livox_surveillance::loadLivoxCameraConfig(path);
    const Eigen::Vector3d p = c.camera_from_lidar * Eigen::Vector3d(1, 2, 10);
    Eigen::Vector2d uv;
    livox_surveillance::PinholeParams(c.camera).project(p, &uv);
  });
}
