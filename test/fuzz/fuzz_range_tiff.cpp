// Fuzz harness: the range-image TIFF reader of interpolate_background (loadRangeImage), then the
// interpolation of the decoded image with an object in its middle.
#include "fuzz_util.h"
#include "livox_surveillance/background_interpolation.h"

LIVOX_FUZZ_HARNESS(range_tiff)
{
  static livox_surveillance_fuzz::ScratchFile file("range.tiff");
  const std::string& path = file.write(data, size);
  return livox_surveillance_fuzz::guardedRunNaming(path, [&] {
    const cv::Mat range = livox_surveillance::loadRangeImage(path);
    if (range.total() > 4096)  // the decoder is the target; large images only cost time here
      return;
    cv::Mat objects = cv::Mat::zeros(range.size(), CV_8UC1);
    objects(cv::Rect(range.cols / 4, range.rows / 4, (range.cols + 1) / 2, (range.rows + 1) / 2)).setTo(255);
    if (livox_surveillance::validateInterpolationInput(range, objects).empty())
    {
      const livox_surveillance::LatticeSpec lattice = livox_surveillance::latticeForImage(range.cols, range.rows);
      if (livox_surveillance::validateLattice(lattice).empty())
        livox_surveillance::interpolateBackground(range, objects, livox_surveillance::SphericalProjection(lattice),
                                                  livox_surveillance::InterpolationConfig());
    }
  });
}
