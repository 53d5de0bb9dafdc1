// interpolate_background: removes the objects of a mask from a range image (TIFF 32FC1) and fills the holes.
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "livox_surveillance/background_interpolation.h"

using namespace livox_surveillance;

namespace
{
void usage(std::ostream& o)
{
  o << "usage: interpolate_background IN.tiff OBJECTS.png OUT.tiff [--method NAME] [--params P.yaml]\n"
       "                              [--polygons OUT.png]\n"
       "  IN: single-channel 32-bit float TIFF range image, metres, NaN = no return (what cv::imwrite\n"
       "  writes for CV_32FC1). OBJECTS: 8-bit PNG of the same size, nonzero = object pixels. OUT: IN with\n"
       "  the objects removed as polygons and the holes filled, same format; every pixel outside the\n"
       "  removed polygons is bit-identical to IN.\n"
       "  --method: border_vote (default), binning_mode, bounding_box, telea, ns, nearest.\n"
       "  --params: YAML of the tunables (method, min_area, margin, epsilon, inpaint_radius,\n"
       "            surface_tolerance, object_tolerance, extrapolate, behind_object) and optionally\n"
       "            sensor (lattice preset; default: the preset of the image's size, else 8.5 px/deg).\n"
       "  --polygons: writes the removed region as an 8-bit PNG (255 = removed).\n"
       "  Exit status: 0 done (warnings on stderr), 1 bad input file, 2 bad command line.\n";
}

struct Args
{
  std::string in, objects, out, method, params, polygons;
};

// One small parser (to be replaced by the package's CLI helper when it lands): returns -1 to go
// on, else the exit status.
int parseArgs(int argc, char** argv, Args* a)
{
  std::vector<std::string> pos;
  for (int i = 1; i < argc; ++i)
  {
    const std::string s = argv[i];
    if (s == "-h" || s == "--help")
    {
      usage(std::cout);
      return 0;
    }
    std::string* target = s == "--method" ? &a->method : s == "--params" ? &a->params : s == "--polygons" ? &a->polygons : nullptr;
    if (target)
    {
      if (i + 1 >= argc)
      {
        std::cerr << "interpolate_background: option " << s << " needs a value\n";
        return 2;
      }
      *target = argv[++i];
    }
    else if (s.size() > 1 && s[0] == '-')
    {
      std::cerr << "interpolate_background: unknown option " << s << " (see --help)\n";
      return 2;
    }
    else
      pos.push_back(s);
  }
  if (pos.size() != 3)
  {
    std::cerr << "interpolate_background: expected IN.tiff OBJECTS.png OUT.tiff, got " << pos.size()
              << " file argument(s)\n";
    usage(std::cerr);
    return 2;
  }
  a->in = pos[0], a->objects = pos[1], a->out = pos[2];
  return -1;
}
}  // namespace

int main(int argc, char** argv)
{
  Args args;
  const int rc = parseArgs(argc, argv, &args);
  if (rc >= 0)
    return rc;
  InterpolationConfig config;
  std::string sensor;
  try
  {
    if (!args.params.empty())
      config = loadInterpolationYaml(args.params, &sensor);
    if (!args.method.empty())
      config.method = parseFillMethod(args.method);
  }
  catch (const std::exception& e)
  {
    std::cerr << "interpolate_background: " << e.what() << "\n";
    return 2;
  }
  const cv::Mat range = cv::imread(args.in, cv::IMREAD_UNCHANGED);
  if (range.empty())
  {
    std::cerr << "interpolate_background: " << args.in << ": cannot read an image\n";
    return 1;
  }
  if (range.type() != CV_32FC1)
  {
    std::cerr << "interpolate_background: " << args.in << ": not a range image (needs a single-channel 32-bit float"
              << " TIFF in metres, got " << range.channels() << " channel(s) of depth code " << range.depth() << ")\n";
    return 1;
  }
  const cv::Mat objects = cv::imread(args.objects, cv::IMREAD_UNCHANGED);
  if (objects.empty())
  {
    std::cerr << "interpolate_background: " << args.objects << ": cannot read an image\n";
    return 1;
  }
  const std::string bad = validateInterpolationInput(range, objects);
  if (!bad.empty())
  {
    std::cerr << "interpolate_background: " << args.objects << ": " << bad << "\n";
    return 1;
  }
  LatticeSpec lattice = sensor.empty() ? latticeForImage(range.cols, range.rows) : latticePreset(sensor);
  if (lattice.width != range.cols || lattice.height != range.rows)
  {
    std::cerr << "interpolate_background: sensor " << sensor << " has a " << lattice.width << " x " << lattice.height
              << " lattice but " << args.in << " is " << range.cols << " x " << range.rows << "\n";
    return 1;
  }
  const InterpolationResult r = interpolateBackground(range, objects, SphericalProjection(lattice), config);
  for (const std::string& w : r.warnings)
    std::cerr << "interpolate_background: warning: " << w << "\n";
  try
  {
    if (!cv::imwrite(args.out, r.image))
    {
      std::cerr << "interpolate_background: cannot write " << args.out << "\n";
      return 1;
    }
    if (!args.polygons.empty() && !cv::imwrite(args.polygons, r.removed))
    {
      std::cerr << "interpolate_background: cannot write " << args.polygons << "\n";
      return 1;
    }
  }
  catch (const cv::Exception& e)
  {
    std::cerr << "interpolate_background: cannot write " << args.out << ": " << e.what() << "\n";
    return 1;
  }
  std::cout << fillMethodName(config.method) << ": " << r.polygons.size() << " polygon(s), " << r.dropped_contours
            << " noise contour(s) dropped, " << r.removed_pixels << " px removed, " << r.filled_pixels << " filled, "
            << r.no_return_pixels << " left as no return\n";
  return 0;
}
