// interpolate_background: removes the objects of a mask from a range image (TIFF 32FC1) and fills the holes.
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "livox_surveillance/background_interpolation.h"
#include "livox_surveillance/cli.h"

using namespace livox_surveillance;

int main(int argc, char** argv)
{
  std::string method, params, polygons;
  std::vector<std::string> files;
  CommandLine cli(
      "interpolate_background", "IN.tiff OBJECTS.png OUT.tiff [--method NAME] [--params P.yaml] [--polygons OUT.png]",
      "IN: single-channel 32-bit float TIFF range image, metres, NaN = no return (what cv::imwrite\n"
      "writes for CV_32FC1). OBJECTS: 8-bit PNG of the same size, nonzero = object pixels. OUT: IN with\n"
      "the objects removed as polygons and the holes filled, same format; every pixel outside the\n"
      "removed polygons is bit-identical to IN.\n"
      "--params: YAML of the tunables (method, min_area, margin, epsilon, inpaint_radius,\n"
      "surface_tolerance, object_tolerance, extrapolate, behind_object) and optionally sensor (lattice\n"
      "preset; default: the preset of the image's size, else 8.5 px/deg).\n"
      "Exit status: 0 done (warnings on stderr), 1 bad input file, 2 bad command line.");
  cli.option("--method", &method, "NAME", "border_vote (default), binning_mode, bounding_box, bounding_box_binning, telea, ns, nearest");
  cli.option("--params", &params, "P.yaml", "the tunables and optionally sensor (above)");
  cli.option("--polygons", &polygons, "OUT.png", "writes the removed region as an 8-bit PNG (255 = removed)");
  cli.positional(&files, "IN.tiff OBJECTS.png OUT.tiff", 3, 3);
  cli.parse(argc, argv);
  const std::string &in_path = files[0], &objects_path = files[1], &out_path = files[2];
  InterpolationConfig config;
  std::string sensor;
  try
  {
    if (!params.empty())
      config = loadInterpolationYaml(params, &sensor);
    if (!method.empty())
      config.method = parseFillMethod(method);
  }
  catch (const std::exception& e)
  {
    cli.fail(e.what());
  }
  cv::Mat range;
  try
  {
    range = loadRangeImage(in_path);
  }
  catch (const std::runtime_error& e)
  {
    std::cerr << "interpolate_background: " << e.what() << "\n";
    return 1;
  }
  const cv::Mat objects = cv::imread(objects_path, cv::IMREAD_UNCHANGED);
  if (objects.empty())
  {
    std::cerr << "interpolate_background: " << objects_path << ": cannot read an image\n";
    return 1;
  }
  const std::string bad = validateInterpolationInput(range, objects);
  if (!bad.empty())
  {
    std::cerr << "interpolate_background: " << objects_path << ": " << bad << "\n";
    return 1;
  }
  LatticeSpec lattice = sensor.empty() ? latticeForImage(range.cols, range.rows) : latticePreset(sensor);
  if (lattice.width != range.cols || lattice.height != range.rows)
  {
    std::cerr << "interpolate_background: sensor " << sensor << " has a " << lattice.width << " x " << lattice.height
              << " lattice but " << in_path << " is " << range.cols << " x " << range.rows << "\n";
    return 1;
  }
  const InterpolationResult r = interpolateBackground(range, objects, SphericalProjection(lattice), config);
  for (const std::string& w : r.warnings)
    std::cerr << "interpolate_background: warning: " << w << "\n";
  try
  {
    if (!cv::imwrite(out_path, r.image))
    {
      std::cerr << "interpolate_background: cannot write " << out_path << "\n";
      return 1;
    }
    if (!polygons.empty() && !cv::imwrite(polygons, r.removed))
    {
      std::cerr << "interpolate_background: cannot write " << polygons << "\n";
      return 1;
    }
  }
  catch (const cv::Exception& e)
  {
    std::cerr << "interpolate_background: cannot write " << out_path << ": " << e.what() << "\n";
    return 1;
  }
  std::cout << fillMethodName(config.method) << ": " << r.polygons.size() << " polygon(s), " << r.dropped_contours
            << " noise contour(s) dropped, " << r.removed_pixels << " px removed, " << r.filled_pixels << " filled, "
            << r.no_return_pixels << " left as no return\n";
  return 0;
}
