// Fuzz harness: the background-model file loader (header, lattice, sizes, checksum, arrays).
#include "fuzz_util.h"
#include "livox_surveillance/background_model.h"

LIVOX_FUZZ_HARNESS(model)
{
  static livox_surveillance_fuzz::ScratchFile file("model.bin");
  // A small lattice keeps each run fast; the seed corpus holds a real model saved for it.
  static const livox_surveillance::LatticeSpec lattice =
      livox_surveillance::makeLattice("fuzz", 10.0, 8.0, 10, 8);
  static livox_surveillance::BackgroundModel model(lattice, livox_surveillance::BackgroundModelConfig());
  const std::string& path = file.write(data, size);
  return livox_surveillance_fuzz::guardedRun([&] {
    const std::string err = model.load(path);  // a refused file is renamed aside: rewritten next run
    if (err.empty())
    {
      cv::Mat img;
      model.backgroundImage(&img);
    }
  });
}
