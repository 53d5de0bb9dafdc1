// Fuzz harness: Livox's CSV scan-pattern tables.
#include "fuzz_util.h"
#include "livox_surveillance/scan_pattern.h"

LIVOX_FUZZ_HARNESS(csv)
{
  static livox_surveillance_fuzz::ScratchFile file("input.csv");
  const std::string& path = file.write(data, size);
  return livox_surveillance_fuzz::guardedRun([&] { livox_surveillance::loadScanPatternCsv(path, 100000.0); });
}
