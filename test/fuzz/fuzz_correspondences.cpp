// Fuzz harness: the correspondence YAML reader of the registration (loadCorrespondences), then the
// camera check and, for a usable file, the PnP solve on what it read.
#include "fuzz_util.h"
#include "livox_surveillance/registration.h"

LIVOX_FUZZ_HARNESS(correspondences)
{
  static livox_surveillance_fuzz::ScratchFile file("correspondences.yaml");
  const std::string& path = file.write(data, size);
  return livox_surveillance_fuzz::guardedRunNaming(path, [&] {
    const livox_surveillance::CorrespondenceFile f = livox_surveillance::loadCorrespondences(path);
    if (livox_surveillance::validateCamera(f.camera).empty() && f.correspondences.size() <= 64)
    {
      livox_surveillance::PnpOptions options;
      options.ransac_iterations = 50;  // the reader is the target: a short solve per input
      livox_surveillance::solvePnp(f.correspondences, f.camera, options);
    }
  });
}
