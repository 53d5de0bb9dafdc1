// Fuzz harness: the PCD reader (headers with any WIDTH/HEIGHT/POINTS/SIZE/COUNT, ASCII and binary data).
#include "fuzz_util.h"
#include "livox_surveillance/pcd_io.h"

LIVOX_FUZZ_HARNESS(pcd)
{
  static livox_surveillance_fuzz::ScratchFile file("input.pcd");
  const std::string& path = file.write(data, size);
  return livox_surveillance_fuzz::guardedRun([&] { livox_surveillance::loadPcd(path); });
}
