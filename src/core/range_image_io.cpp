// The range-image file reader of the interpolation tools: a single-channel 32-bit float TIFF.
#include <tiffio.h>

#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "livox_surveillance/background_interpolation.h"

namespace livox_surveillance
{
namespace
{
std::runtime_error fileError(const std::string& path, const std::string& what)
{
  return std::runtime_error(path + ": " + what);
}

// libtiff's messages of one open go here instead of stderr: the first becomes the error's text.
int keepFirstMessage(TIFF*, void* user_data, const char* module, const char* fmt, va_list ap)
{
  std::string* out = static_cast<std::string*>(user_data);
  if (out->empty())
  {
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    *out = std::string(module ? module : "libtiff") + ": " + buf;
  }
  return 1;
}
int ignoreMessage(TIFF*, void*, const char*, const char*, va_list) { return 1; }
}  // namespace

cv::Mat loadRangeImage(const std::string& path)
{
  {
    std::ifstream in(path, std::ios::binary);
    if (!in)
      throw fileError(path, "cannot read the file");
    char magic[4] = {0, 0, 0, 0};
    in.read(magic, 4);
    const std::string m(magic, 4);
    if (m != std::string("II*\0", 4) && m != std::string("MM\0*", 4) && m != std::string("II+\0", 4) &&
        m != std::string("MM\0+", 4))
      throw fileError(path, "not a TIFF file (a range image is a single-channel 32-bit float TIFF)");
  }
  // The header is read with libtiff before OpenCV decodes anything: OpenCV would allocate the
  // pixels of whatever size the header claims (up to 2^30 pixels), so the size is checked first.
  std::string message;
  std::unique_ptr<TIFFOpenOptions, void (*)(TIFFOpenOptions*)> options(TIFFOpenOptionsAlloc(), TIFFOpenOptionsFree);
  if (!options)
    throw fileError(path, "cannot allocate the TIFF reader");
  TIFFOpenOptionsSetErrorHandlerExtR(options.get(), keepFirstMessage, &message);
  TIFFOpenOptionsSetWarningHandlerExtR(options.get(), ignoreMessage, nullptr);
  TIFFOpenOptionsSetMaxSingleMemAlloc(options.get(), 64 << 20);  // header arrays; the pixels are OpenCV's
  std::unique_ptr<TIFF, void (*)(TIFF*)> tif(TIFFOpenExt(path.c_str(), "r", options.get()), TIFFClose);
  if (!tif)
    throw fileError(path, "not a readable TIFF (" + (message.empty() ? std::string("no detail") : message) + ")");
  uint32_t width = 0, height = 0;
  uint16_t samples = 1, bits = 1, format = SAMPLEFORMAT_UINT;
  TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &width);
  TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &height);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &samples);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLEFORMAT, &format);
  tif.reset();
  if (width == 0 || height == 0)
    throw fileError(path, "the TIFF has no pixels (" + std::to_string(width) + " x " + std::to_string(height) + ")");
  // The largest lattice validateLattice() accepts (50 M pixels) and validateInterpolationInput()'s
  // side: no range image of the package is larger.
  if (width > kMaxRangeImageSide || height > kMaxRangeImageSide ||
      static_cast<uint64_t>(width) * height > kMaxRangeImagePixels)
    throw fileError(path, "the TIFF claims " + std::to_string(width) + " x " + std::to_string(height) +
                              " pixels, more than a range image may have (" + std::to_string(kMaxRangeImageSide) +
                              " per side, " + std::to_string(kMaxRangeImagePixels) + " in all)");
  if (samples != 1 || bits != 32 || format != SAMPLEFORMAT_IEEEFP)
    throw fileError(path, "not a range image (needs a single-channel 32-bit float TIFF in metres, got " +
                              std::to_string(samples) + " sample(s) of " + std::to_string(bits) +
                              " bits, sample format " + std::to_string(format) + ")");
  cv::Mat range;
  try
  {
    range = cv::imread(path, cv::IMREAD_UNCHANGED);
  }
  catch (const cv::Exception& e)
  {
    throw fileError(path, std::string("cannot decode the TIFF: ") + e.what());
  }
  if (range.empty())
    throw fileError(path, "cannot decode the TIFF (corrupt or unsupported pixel data)");
  if (range.type() != CV_32FC1 || range.cols != static_cast<int>(width) || range.rows != static_cast<int>(height))
    throw fileError(path, "decoded as " + std::to_string(range.cols) + " x " + std::to_string(range.rows) + " with " +
                              std::to_string(range.channels()) + " channel(s) of depth code " +
                              std::to_string(range.depth()) + ", not the header's single-channel float " +
                              std::to_string(width) + " x " + std::to_string(height));
  return range;
}

}  // namespace livox_surveillance
