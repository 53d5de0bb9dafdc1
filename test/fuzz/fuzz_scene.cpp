// Fuzz harness: simulator scene YAML, then the poses of every object along its path.
#include "fuzz_util.h"
#include "livox_surveillance/scene.h"

LIVOX_FUZZ_HARNESS(scene)
{
  const std::string text(reinterpret_cast<const char*>(data), size);
  return livox_surveillance_fuzz::guardedRun([&] {
    const livox_surveillance::Scene scene = livox_surveillance::parseScene(text, "fuzz.yaml");
    for (const livox_surveillance::SceneObject& o : scene.objects)
      for (double t : {0.0, 1.0, 17.5, 1e6})
        livox_surveillance::objectPose(o, t);
  });
}
