// Fuzz harness: the .npy reader and the scan-pattern table built from it.
#include "fuzz_util.h"
#include "livox_surveillance/scan_pattern.h"

LIVOX_FUZZ_HARNESS(npy)
{
  static livox_surveillance_fuzz::ScratchFile file("input.npy");
  const std::string& path = file.write(data, size);
  return livox_surveillance_fuzz::guardedRun([&] {
    const livox_surveillance::ScanPattern p = livox_surveillance::loadScanPatternNpy({path}, 240000.0);
    livox_surveillance::ScanSource::fromTable(p, 6);
  });
}
