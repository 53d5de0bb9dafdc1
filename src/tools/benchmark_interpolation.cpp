// benchmark_interpolation: median time of the default fill on a 600 x 660 image with 5 % removed, beside cv::inpaint TELEA.
#include <chrono>
#include <ctime>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "livox_surveillance/background_interpolation.h"
#include "livox_surveillance/cli.h"
#include "livox_surveillance/statistics.h"

using namespace livox_surveillance;
using Clock = std::chrono::steady_clock;

namespace
{
// CPU time of this thread (ms): on a machine shared with other work the wall clock also counts the
// time the scheduler gave to others; both are printed.
double threadCpuMs()
{
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
}  // namespace

int main(int argc, char** argv)
{
  int runs = 50;
  double share = 0.05;
  bool no_telea = false;
  CommandLine cli("benchmark_interpolation", "[--runs N] [--share F] [--no-telea]",
                  "A 600 x 660 (Avia lattice) background: ground plane 4 m below, facades at 30 m and +-20 m, sky\n"
                  "above; person- and car-sized objects drawn until F of the pixels are removed (after the\n"
                  "polygons' margin). Prints the median over N runs of the default method (border_vote): the fill\n"
                  "alone (fillHoles) and the whole call (polygons + fill), and of cv::inpaint TELEA (radius 3) on\n"
                  "the same holes, single-threaded (cv::setNumThreads(1)); run it under 'taskset -c 0' for one core.\n"
                  "--no-telea leaves TELEA out (for timing two builds of border_vote as whole processes).");
  cli.option("--runs", &runs, "N", "runs (default 50)", 1, 100000);
  cli.option("--share", &share, "F", "share of the pixels removed, in (0, 0.5) (default 0.05)", 0.0, 0.5,
             CommandLine::kOpen);
  cli.flag("--no-telea", &no_telea, "do not time cv::inpaint TELEA");
  cli.parse(argc, argv);
  cv::setNumThreads(1);
  const SphericalProjection proj(latticePreset("avia"));
  cv::Mat range(proj.height(), proj.width(), CV_32F);
  for (int y = 0; y < proj.height(); ++y)
    for (int x = 0; x < proj.width(); ++x)
    {
      const Eigen::Vector3d d = proj.pixelDirection(x, y);
      double t = 1e9;
      if (d.z() < -1e-6) t = std::min(t, -4.0 / d.z());
      if (d.x() > 1e-6) t = std::min(t, 30.0 / d.x());
      if (std::fabs(d.y()) > 1e-6) t = std::min(t, 20.0 / std::fabs(d.y()));
      range.at<float>(y, x) = (t < 200.0 && d.z() < 0.35) ? static_cast<float>(t) : NAN;
    }
  // Objects: people (6 x 18 px) and cars (30 x 12 px) in the lower two thirds until the share is met.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> ux(20, proj.width() - 40), uy(proj.height() / 3, proj.height() - 30);
  cv::Mat objects = cv::Mat::zeros(range.size(), CV_8U), removed;
  const InterpolationConfig config;
  int n = 0;
  while (true)
  {
    objectPolygons(range, objects, config, &removed);
    if (cv::countNonZero(removed) >= share * range.total())
      break;
    const cv::Point p(ux(rng), uy(rng));
    if (n++ % 3 == 2)
      cv::rectangle(objects, cv::Rect(p.x, p.y, 30, 12), cv::Scalar(255), -1);
    else
      cv::ellipse(objects, p, cv::Size(3, 9), 0, 0, 360, cv::Scalar(255), -1);
  }
  cv::Mat input = range.clone();
  input.setTo(3.f, objects);
  const int removed_px = cv::countNonZero(removed);
  std::vector<double> fill_ms, full_ms, telea_ms, fill_cpu, full_cpu, telea_cpu;
  cv::Mat object_range(range.size(), CV_32F, cv::Scalar(3.f));
  InterpolationConfig telea = config;
  telea.method = FillMethod::kTelea;
  InterpolationResult res;
  ProgressBar bar("benchmark_interpolation");
  // Each method in its own loop of runs (the steady state of a caller that runs it again and
  // again, as the nodelet does): interleaving them would time each one on caches the others
  // (TELEA's 50 ms above all) have just emptied.
  for (int r = 0; r < runs; ++r)
  {
    bar.update(static_cast<double>(r) / (3 * runs), "fill, run " + std::to_string(r));
    cv::Mat img = input.clone();
    const auto t0 = Clock::now();
    const double c0 = threadCpuMs();
    fillHoles(&img, removed, object_range, proj, config);
    fill_cpu.push_back(threadCpuMs() - c0);
    fill_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  for (int r = 0; r < runs; ++r)
  {
    bar.update(static_cast<double>(runs + r) / (3 * runs), "whole call, run " + std::to_string(r));
    const auto t0 = Clock::now();
    const double c0 = threadCpuMs();
    interpolateBackground(input, objects, proj, config, &res);  // the nodelet's form: buffers reused
    full_cpu.push_back(threadCpuMs() - c0);
    full_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  for (int r = 0; r < runs && !no_telea; ++r)
  {
    bar.update(static_cast<double>(2 * runs + r) / (3 * runs), "TELEA, run " + std::to_string(r));
    cv::Mat img2 = input.clone();
    const auto t0 = Clock::now();
    const double c0 = threadCpuMs();
    fillHoles(&img2, removed, object_range, proj, telea);
    telea_cpu.push_back(threadCpuMs() - c0);
    telea_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  bar.finish();
  std::cout << "image " << proj.width() << " x " << proj.height() << ", " << n << " objects, " << removed_px
            << " px removed (" << 100.0 * removed_px / range.total() << " %), " << runs << " runs\n";
  std::cout << "median ms (wall / thread CPU):\n";
  std::cout << "  border_vote fill (fillHoles):               " << median(fill_ms) << " / " << median(fill_cpu) << "\n";
  std::cout << "  border_vote whole call (polygons + fill):   " << median(full_ms) << " / " << median(full_cpu) << "\n";
  const double whole = median(full_ms), whole_cpu = median(full_cpu);
  if (!no_telea)
  {
    std::cout << "  cv::inpaint TELEA (range + validity, r 3):  " << median(telea_ms) << " / " << median(telea_cpu) << "\n";
    std::cout << "TELEA / border_vote whole call: " << median(telea_ms) / whole << "x (wall), "
              << median(telea_cpu) / whole_cpu << "x (thread CPU)\n";
  }
  std::cout << "target (whole call median <= 2 ms on one core): " << (whole <= 2.0 ? "met" : "NOT met") << " (wall), "
            << (whole_cpu <= 2.0 ? "met" : "NOT met") << " (thread CPU)\n";
  return 0;
}
