// Fuzz harness: the parameter YAML readers of the tools' --params files, pipeline_params' YAML
// source (loadPipelineYaml: lattice, integrator, segmenter) and the interpolation tunables
// (loadInterpolationYaml), on the same bytes.
#include "fuzz_util.h"
#include "livox_surveillance/background_interpolation.h"
#include "livox_surveillance/pipeline_params.h"

LIVOX_FUZZ_HARNESS(params)
{
  static livox_surveillance_fuzz::ScratchFile file("params.yaml");
  const std::string& path = file.write(data, size);
  livox_surveillance_fuzz::guardedRunNaming(path, [&] { livox_surveillance::loadPipelineYaml(path); });
  return livox_surveillance_fuzz::guardedRunNaming(path, [&] {
    std::string sensor;
    livox_surveillance::loadInterpolationYaml(path, &sensor);
  });
}
