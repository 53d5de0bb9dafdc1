// evaluate_interpolation: every fill method on object-shaped holes with known truth (simulated scenes, a real scan).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "livox_surveillance/background_interpolation.h"
#include "livox_surveillance/cli.h"
#include "livox_surveillance/pcd_io.h"
#include "livox_surveillance/point_buffer.h"
#include "livox_surveillance/ros/simulator_messages.h"
#include "livox_surveillance/scan_pattern.h"
#include "livox_surveillance/scene.h"
#include "livox_surveillance/simulator.h"
#include "livox_surveillance/statistics.h"

using namespace livox_surveillance;
namespace fs = std::filesystem;

namespace
{
const float kNaN = std::numeric_limits<float>::quiet_NaN();

struct Case
{
  std::string name;
  cv::Mat truth, input, objects;
  LatticeSpec lattice;
};

// The three 0.3 s windows whose objects make the holes: t = 10, 20, 30 s (the in-sample set the
// defaults were chosen on), or, for a held-out seed, three other times drawn from it in [5, 55] s
// (other object placements, so other masks) with the simulator's noise stream keyed by it too.
std::vector<double> windowTimes(uint64_t seed)
{
  if (seed == 0)
    return {10.0, 20.0, 30.0};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(5.0, 55.0);
  std::vector<double> t;
  while (t.size() < 3)
  {
    const double v = std::round(u(rng) * 10.0) / 10.0;
    bool apart = true;  // windows 2 s apart at least: not the same placement twice
    for (double w : t)
      apart = apart && std::fabs(w - v) >= 2.0;
    if (apart)
      t.push_back(v);
  }
  std::sort(t.begin(), t.end());
  return t;
}

Case simulatedCase(const std::string& path, uint64_t seed)
{
  const Scene scene = loadScene(path);
  SimulatorOptions options;
  if (seed)
    options.seed = seed;
  const Simulator sim(scene, ScanSource::fromModel(RosetteModel::avia()), options);
  Case c;
  c.name = scene.name;
  const std::vector<double> times = windowTimes(seed);
  if (seed)
  {
    c.name += " (seed " + std::to_string(seed) + ")";
    std::cerr << scene.name << ", seed " << seed << ": windows at t =";
    for (double t : times)
      std::cerr << " " << t;
    std::cerr << " s\n";
  }
  c.lattice = latticePreset(scene.sensor);
  const SphericalProjection proj(c.lattice);
  c.truth = sim.backgroundImage(c.lattice);
  cv::Mat obj_range(c.lattice.height, c.lattice.width, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  std::vector<SimPoint> pts;
  for (double t : times)
  {
    const uint64_t first = sim.firstIndexAt(static_cast<int64_t>(t * 1e9));
    const uint64_t last = sim.firstIndexAt(static_cast<int64_t>((t + 0.3) * 1e9));
    sim.simulate(first, last - first, &pts);
    for (const SimPoint& p : pts)
    {
      int col, row;
      if (p.label && proj.pointToPixel(p.x, p.y, p.z, &col, &row))
      {
        float& o = obj_range.at<float>(row, col);
        o = std::min(o, std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z));
      }
    }
  }
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5));
  cv::Mat mask = obj_range < std::numeric_limits<float>::infinity();
  cv::morphologyEx(mask, c.objects, cv::MORPH_CLOSE, k);
  // An object covering more than 5 % of the image (a lorry passing right in front of the sensor)
  // leaves nothing around it to fill from: not used as a hole.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(c.objects, labels, stats, centroids, 8, CV_32S);
  for (int l = 1; l < n; ++l)
    if (stats.at<int>(l, cv::CC_STAT_AREA) > 0.05 * c.objects.total())
      c.objects.setTo(0, labels == l);
  cv::Mat near_range;
  cv::erode(obj_range, near_range, k);  // the nearest object range within 5x5
  c.input = c.truth.clone();
  for (int y = 0; y < c.input.rows; ++y)
    for (int x = 0; x < c.input.cols; ++x)
      if (c.objects.at<uint8_t>(y, x))
      {
        // The closing may reach over a static surface in front of the object (a pole before the
        // tram): what the sensor sees there is the nearer of the two.
        const float o = near_range.at<float>(y, x), t = c.truth.at<float>(y, x);
        if (std::isfinite(o) && !(t < o))
          c.input.at<float>(y, x) = o;
      }
  return c;
}

// Silhouettes drawn in pixels for an object of height h_m at range r: a person (body ellipse and
// head) or a car (rounded body and cabin).
void drawObject(cv::Mat* mask, cv::Point foot, double px_per_m, bool car)
{
  if (!car)
  {
    const int h = std::max(4, static_cast<int>(1.75 * px_per_m)), w = std::max(2, static_cast<int>(0.5 * px_per_m));
    cv::ellipse(*mask, cv::Point(foot.x, foot.y - h * 4 / 10), cv::Size(w / 2 + 1, h * 4 / 10), 0, 0, 360,
                cv::Scalar(255), -1);
    cv::circle(*mask, cv::Point(foot.x, foot.y - h * 9 / 10), std::max(1, h / 10), cv::Scalar(255), -1);
  }
  else
  {
    const int L = std::max(6, static_cast<int>(4.4 * px_per_m)), H = std::max(3, static_cast<int>(1.5 * px_per_m));
    cv::rectangle(*mask, cv::Rect(foot.x - L / 2, foot.y - H * 6 / 10, L, H * 6 / 10), cv::Scalar(255), -1);
    std::vector<cv::Point> cabin = {{foot.x - L / 3, foot.y - H * 6 / 10}, {foot.x - L / 5, foot.y - H},
                                    {foot.x + L / 5, foot.y - H}, {foot.x + L / 3, foot.y - H * 6 / 10}};
    cv::fillConvexPoly(*mask, cabin, cv::Scalar(255));
  }
}

// The lattice a real scan is projected into, from SPEC: "PRESET" (the preset as it is),
// "PRESET@WxH" (the preset's field of view on a W x H lattice) or "cloud@P" (the field of view the
// cloud's own returns span, P px/deg). A lattice coarse enough that one frame's points leave few
// empty pixels makes the frame a dense truth.
LatticeSpec realLattice(const std::string& spec, const PointBuffer& cloud)
{
  const size_t at = spec.find('@');
  const std::string name = spec.substr(0, at);
  const std::string arg = at == std::string::npos ? "" : spec.substr(at + 1);
  constexpr double kDegree = M_PI / 180.0;
  if (name == "cloud")
  {
    char* end = nullptr;
    const double ppd = std::strtod(arg.c_str(), &end);
    if (arg.empty() || *end || !(ppd > 0.05 && ppd <= 50.0))
      throw std::invalid_argument("lattice '" + spec + "': cloud@P needs P px/deg in (0.05, 50]");
    const XyzOffsets o = xyzOffsets(cloud.layout);
    double az0 = 1e9, az1 = -1e9, el0 = 1e9, el1 = -1e9;
    for (size_t i = 0; i < cloud.size(); ++i)
    {
      const uint8_t* p = cloud.point(i);
      const float x = readAt<float>(p, o.x), y = readAt<float>(p, o.y), z = readAt<float>(p, o.z);
      if (!isReturn(x, y, z) || x <= 0.f)
        continue;
      const double az = std::atan2(y, x) / kDegree, el = std::atan2(z, std::hypot(x, y)) / kDegree;
      az0 = std::min(az0, az), az1 = std::max(az1, az), el0 = std::min(el0, el), el1 = std::max(el1, el);
    }
    if (az1 <= az0 || el1 <= el0)
      throw std::invalid_argument("lattice '" + spec + "': the cloud has no return in front of the sensor");
    const int w = std::max(8, static_cast<int>(std::ceil((az1 - az0) * ppd)));
    const int h = std::max(8, static_cast<int>(std::ceil((el1 - el0) * ppd)));
    return makeLattice("cloud", w / ppd, h / ppd, w, h, 0.5 * (az0 + az1), 0.5 * (el0 + el1));
  }
  const LatticeSpec preset = latticePreset(name);  // throws naming the presets
  if (arg.empty())
    return preset;
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(arg.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < 16 || h < 16 || w > 4000 ||
      h > 4000)
    throw std::invalid_argument("lattice '" + spec + "': PRESET@WxH needs W, H in [16, 4000]");
  // Degrees rounded to 1e-6: the preset's own figures (38.4 deg, not 38.400000000000006).
  auto deg = [](double rad) { return std::round(rad / kDegree * 1e6) / 1e6; };
  return makeLattice(name, deg(preset.azimuth_max - preset.azimuth_min), deg(preset.elevation_max - preset.elevation_min),
                     w, h, deg(0.5 * (preset.azimuth_max + preset.azimuth_min)),
                     deg(0.5 * (preset.elevation_max + preset.elevation_min)));
}

Case realCase(const std::string& pcd, const std::string& lattice)
{
  Case c;
  c.name = fs::path(pcd).stem().string();
  const PointBuffer cloud = loadPcd(pcd);
  c.lattice = realLattice(lattice, cloud);
  const SphericalProjection proj(c.lattice);
  RangeImage img;
  projectCloud(proj, cloud, &img);
  c.truth = img.range;
  const int width = c.lattice.width, height = c.lattice.height;
  size_t disc = 0, hit = 0, all_hit = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
    {
      const bool ret = std::isfinite(c.truth.at<float>(y, x));
      all_hit += ret;
      if (std::hypot(x - width / 2.0 + 0.5, y - height / 2.0 + 0.5) < std::min(width, height) / 2.0 - 1)
        ++disc, hit += ret;
    }
  std::cerr << "real scan " << pcd << ": " << cloud.size() << " points, " << lattice << " lattice " << width << " x "
            << height << ", " << 100.0 * all_hit / c.truth.total() << " % of the lattice and " << 100.0 * hit / disc
            << " % of its inscribed disc have a return\n";
  c.objects = cv::Mat::zeros(c.truth.size(), CV_8U);
  c.input = c.truth.clone();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> ux(20, c.truth.cols - 21), uy(c.truth.rows / 3, c.truth.rows - 5);
  int placed = 0;
  const double px_per_rad = c.lattice.width / (c.lattice.azimuth_max - c.lattice.azimuth_min);
  for (int tries = 0; placed < 18 && tries < 10000; ++tries)
  {
    const cv::Point foot(ux(rng), uy(rng));
    const float r = c.truth.at<float>(foot);
    if (!(std::isfinite(r) && r > 2.f))
      continue;
    const bool car = placed % 3 == 2;
    const float obj_r = r - 1.f;
    cv::Mat one = cv::Mat::zeros(c.truth.size(), CV_8U);
    drawObject(&one, foot, px_per_rad / obj_r, car);
    // Only where the truth is known around it, not overlapping earlier objects.
    if (cv::countNonZero(one & c.objects) > 0)
      continue;
    int known = 0, n = 0;
    for (int y = 0; y < one.rows; ++y)
      for (int x = 0; x < one.cols; ++x)
        if (one.at<uint8_t>(y, x))
          ++n, known += std::isfinite(c.truth.at<float>(y, x));
    if (n < 6 || known < 0.8 * n)
      continue;
    c.objects |= one;
    c.input.setTo(obj_r, one);
    ++placed;
  }
  std::cerr << "real scan: " << placed << " objects punched (" << (placed + 1) / 3 << " cars)\n";
  return c;
}

cv::Mat colourise(const cv::Mat& r, float lo, float hi, const std::string& label, const cv::Mat& outline)
{
  cv::Mat g(r.size(), CV_8U);
  for (int p = 0; p < static_cast<int>(r.total()); ++p)
  {
    const float v = r.ptr<float>()[p];
    g.ptr<uint8_t>()[p] = std::isfinite(v) ? cv::saturate_cast<uint8_t>(1 + 254.0 * (v - lo) / (hi - lo)) : 0;
  }
  cv::Mat c;
  cv::applyColorMap(g, c, cv::COLORMAP_TURBO);
  c.setTo(cv::Scalar(0, 0, 0), g == 0);
  if (!outline.empty())
  {
    std::vector<std::vector<cv::Point>> cs;
    cv::findContours(outline.clone(), cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(c, cs, -1, cv::Scalar(255, 255, 255), 1);
  }
  cv::putText(c, label, cv::Point(8, 24), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(255, 255, 255), 2);
  return c;
}

struct Row
{
  std::string name;
  InterpolationConfig config;
};
}  // namespace

int main(int argc, char** argv)
{
  std::string scenes_dir;  // empty: the package's shipped scenes, found at run time
  std::vector<std::string> scenes;
  std::vector<std::string> pcds, pcd_lattices;
  std::string png_dir, params;
  int seed = 0;
  bool ablation = false;
  int pcd_width = 163;
  bool no_sim = false, crop = false;
  CommandLine cli(
      "evaluate_interpolation",
      "[--scenes DIR] [--scene NAME]... [--seed N] [--pcd FILE]... [--pcd-lattice SPEC]... [--pcd-width N]\n"
      "                              [--no-sim] [--crop] [--png DIR] [--ablation] [--params P.yaml]",
      "Simulated scenes (default courtyard, city_center, street from DIR, default the package's scenes/):\n"
      "the objects' pixels of three 0.3 s windows (t = 10, 20, 30 s) of simulated points, closed by 5x5,\n"
      "are pasted at the objects' range into the simulator's true object-free background image; that\n"
      "image with its object mask goes through every method, scored on the removed region against the\n"
      "true background.\n"
      "--seed N (held out): the windows at three other times drawn from N and the simulator seeded by N.\n"
      "--pcd: a real scan (e.g. ../shared/data/livox/mlcc_scene2_mid100middle_10.pcd; repeat for more)\n"
      "projected into a range image is the truth; up to 12 people and 6 cars (silhouettes at a fixed\n"
      "seed) are punched 1 m in front of it where >= 80 % of their pixels have a return.\n"
      "--pcd-lattice SPEC (the i-th for the i-th --pcd, the last one for the rest): PRESET, PRESET@WxH or\n"
      "cloud@P (the cloud's own field of view at P px/deg); default mid40@NxN with N from --pcd-width.\n"
      "--ablation: also border_vote without slope extrapolation, without the behind-object rule, and\n"
      "without the vote (one surface: surface_tolerance 0.99).");
  cli.option("--scenes", &scenes_dir, "DIR", "folder of the scene YAMLs (default: the package's scenes/)");
  cli.repeated("--scene", &scenes, "NAME", "a scene of DIR (repeat; default courtyard, city_center, street)");
  cli.option("--seed", &seed, "N", "held-out object placements and noise (above; 0: the t = 10, 20, 30 s windows)", 0,
             1000000);
  cli.repeated("--pcd", &pcds, "FILE", "a real scan (above; repeat)");
  cli.repeated("--pcd-lattice", &pcd_lattices, "SPEC", "the real scans' lattices (above; repeat)");
  cli.option("--pcd-width", &pcd_width, "N", "default lattice: N x N over the mid40's 38.4 deg (default 163)",
             32, 2000);
  cli.flag("--no-sim", &no_sim, "only the --pcd scan");
  cli.flag("--crop", &crop, "the panels show only the removed region's bounding box plus 30 px");
  cli.option("--png", &png_dir, "DIR", "writes DIR/interpolation_SCENE.png (truth, input with holes, each method)");
  cli.flag("--ablation", &ablation, "also the ablations of border_vote (above)");
  cli.option("--params", &params, "P.yaml", "the tunables (as interpolate_background) for every row");
  cli.parse(argc, argv);
  if (scenes.empty() && !no_sim)
    scenes = {"courtyard", "city_center", "street"};
  InterpolationConfig base;
  try
  {
    if (!params.empty())
      base = loadInterpolationYaml(params);
  }
  catch (const std::exception& e)
  {
    cli.fail(e.what());
  }
  std::vector<Row> rows;
  for (FillMethod m : allFillMethods())
  {
    Row r{fillMethodName(m), base};
    r.config.method = m;
    rows.push_back(r);
  }
  if (ablation)
  {
    Row a{"border_vote-no_slope", base}, b{"border_vote-no_behind", base}, v{"border_vote-no_vote", base};
    a.config.extrapolate = false;
    b.config.behind_object = false;
    v.config.surface_tolerance = 0.99;
    rows.insert(rows.begin() + 1, {a, b, v});
  }
  std::vector<Case> cases;
  try
  {
    for (const std::string& s : scenes)
      cases.push_back(
          simulatedCase(scenes_dir.empty() ? resolveScenePath(s) : scenes_dir + "/" + s + ".yaml", seed));
    const std::string default_lattice = "mid40@" + std::to_string(pcd_width) + "x" + std::to_string(pcd_width);
    for (size_t i = 0; i < pcds.size(); ++i)
      cases.push_back(realCase(pcds[i], pcd_lattices.empty()          ? default_lattice
                                        : i < pcd_lattices.size() ? pcd_lattices[i]
                                                                  : pcd_lattices.back()));
  }
  catch (const std::exception& e)
  {
    std::cerr << "evaluate_interpolation: " << e.what() << "\n";
    return 1;
  }
  std::cout << "| scene | method | removed px | MAE m | RMSE m | PSNR dB | SSIM | within 5 cm | return agreement | ms |\n"
               "|---|---|---|---|---|---|---|---|---|---|\n";
  std::cout << std::fixed;
  for (const Case& c : cases)
  {
    const SphericalProjection proj(c.lattice);
    // One evaluation region for every row: the polygon methods' removed region.
    cv::Mat region;
    objectPolygons(c.input, c.objects, base, &region);
    std::vector<cv::Mat> panels;
    float lo = 1e9f, hi = 0.f;
    {
      std::vector<double> v;
      for (int p = 0; p < static_cast<int>(c.truth.total()); ++p)
        if (std::isfinite(c.truth.ptr<float>()[p]))
          v.push_back(c.truth.ptr<float>()[p]);
      lo = static_cast<float>(quantile(v, 0.02)), hi = static_cast<float>(quantile(v, 0.98));
    }
    panels.push_back(colourise(c.truth, lo, hi, c.name + ": truth", cv::Mat()));
    cv::Mat holes = c.input.clone();
    holes.setTo(kNaN, region);
    panels.push_back(colourise(holes, lo, hi, "holes", region));
    std::cerr << c.name << ": truth peak " << scoreFill(c.truth, c.truth, region).peak << " m, " << region.cols
              << " x " << region.rows << " lattice\n";
    for (const Row& row : rows)
    {
      const auto t0 = std::chrono::steady_clock::now();
      const InterpolationResult r = interpolateBackground(c.input, c.objects, proj, row.config);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const FillScore s = scoreFill(r.image, c.truth, region);
      std::cout << "| " << c.name << " | " << row.name << " | " << r.removed_pixels << " | " << std::setprecision(3)
                << s.mae << " | " << s.rmse << " | " << std::setprecision(2) << s.psnr << " | " << std::setprecision(3)
                << s.ssim << " | " << s.within_5cm << " | " << s.return_agreement << " | " << std::setprecision(2) << ms
                << " |\n";
      if (row.name.find('-') == std::string::npos)
        panels.push_back(colourise(r.image, lo, hi, row.name, region));
    }
    if (!png_dir.empty())
    {
      if (crop && cv::countNonZero(region) > 0)
      {
        const cv::Rect box = (cv::boundingRect(region) + cv::Point(-30, -30) + cv::Size(60, 60)) &
                             cv::Rect(0, 0, region.cols, region.rows);
        for (cv::Mat& p : panels)
        {
          p = p(box).clone();
          cv::Mat label = p(cv::Rect(0, 0, p.cols, std::min(p.rows, 30)));
          label.setTo(cv::Scalar(0, 0, 0));
        }
        // Labels again on the cropped panels.
        std::vector<std::string> names = {c.name + ": truth", "holes"};
        for (const Row& row : rows)
          if (row.name.find('-') == std::string::npos)
            names.push_back(row.name);
        for (size_t i = 0; i < panels.size() && i < names.size(); ++i)
          cv::putText(panels[i], names[i], cv::Point(4, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 1);
      }
      while (panels.size() % 4)
        panels.push_back(cv::Mat::zeros(panels[0].size(), CV_8UC3));
      std::vector<cv::Mat> lines;
      for (size_t i = 0; i < panels.size(); i += 4)
      {
        cv::Mat line;
        cv::hconcat(std::vector<cv::Mat>(panels.begin() + i, panels.begin() + i + 4), line);
        lines.push_back(line);
      }
      cv::Mat grid;
      cv::vconcat(lines, grid);
      const std::string out = png_dir + "/interpolation_" + c.name + ".png";
      if (!cv::imwrite(out, grid))
        std::cerr << "evaluate_interpolation: cannot write " << out << "\n";
    }
  }
  std::cout << "PSNR peak: the truth's largest range in the scene; SSIM: Gaussian 11x11, sigma 1.5, no return = 0 m;\n"
               "MAE/RMSE/PSNR/within 5 cm on pixels where fill and truth both have a return.\n";
  return 0;
}
