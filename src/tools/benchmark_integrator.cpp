// Benchmark: streams the official Avia scan pattern through frame integration and projection.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "livox_surveillance/cli.h"
#include "livox_surveillance/frame_integrator.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/frame_assembler.h"
#include "livox_surveillance/scan_pattern.h"
#include "livox_surveillance/statistics.h"
#include "livox_surveillance/spherical_projection.h"

using namespace livox_surveillance;
using Clock = std::chrono::steady_clock;

namespace
{
}  // namespace

int main(int argc, char** argv)
{
  double seconds = 10.0, packet_rate = 100.0;
  int runs = 7;
  std::vector<std::string> parts;
  CommandLine cli("benchmark_integrator", "[--seconds S] [--runs N] [--packet-rate HZ] PATTERN.npy [PART2.npy ...]",
                  "Streams S seconds (default 10) of the Avia pattern at 240,000 points/s, cast on a room-like\n"
                  "scene, through FrameIntegrator + range-image projection of every frame, N times (default 7),\n"
                  "and prints the median points per second on one core, beside memcpy of the same bytes.\n"
                  "Example: benchmark_integrator ../shared/data/livox/scan_patterns/avia_part1of2.npy \\\n"
                  "           ../shared/data/livox/scan_patterns/avia_part2of2.npy");
  cli.option("--seconds", &seconds, "S", "seconds of the pattern per run (default 10)", 0.001, 3600.0);
  cli.option("--runs", &runs, "N", "runs, the median is reported (default 7)", 1, 1000);
  cli.option("--packet-rate", &packet_rate, "HZ", "driver packets per second (default 100)", 0.001, 1e6);
  cli.positional(&parts, "PATTERN.npy", 1, 100);
  cli.parse(argc, argv);
  ScanPattern pattern;
  try
  {
    pattern = loadScanPatternNpy(parts, 240000.0);
  }
  catch (const std::exception& e)
  {
    std::cerr << "benchmark_integrator: " << e.what() << "\n";
    return 1;
  }

  // Packets as the driver's CustomMsg path packs them, cast on a 6 m room (walls, floor, ceiling).
  const size_t total = static_cast<size_t>(seconds * pattern.point_rate);
  const size_t per_packet = static_cast<size_t>(pattern.point_rate / packet_rate);
  const int64_t t0 = 1700000000LL * 1000000000LL;
  std::vector<CustomMsg> packets;
  for (size_t start = 0; start < total; start += per_packet)
  {
    CustomMsg m;
    m.timebase = static_cast<uint64_t>(t0 + static_cast<int64_t>(start * 1e9 / pattern.point_rate));
    const size_t n = std::min(per_packet, total - start);
    m.points.resize(n);
    for (size_t i = 0; i < n; ++i)
    {
      const size_t row = (start + i) % pattern.size();
      const double az = pattern.azimuth[row], el = pattern.elevation[row];
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const double r = std::min({6.0 / std::max(d.x(), 1e-3), 3.0 / std::max(std::abs(d.y()), 1e-3),
                                 2.0 / std::max(std::abs(d.z()), 1e-3)});
      CustomPoint& p = m.points[i];
      p.offset_time = static_cast<uint32_t>(i * 1e9 / pattern.point_rate);
      p.x = static_cast<float>(d.x() * r);
      p.y = static_cast<float>(d.y() * r);
      p.z = static_cast<float>(d.z() * r);
      p.reflectivity = static_cast<uint8_t>(row % 256);
      p.line = static_cast<uint8_t>(row % 6);
    }
    m.point_num = static_cast<uint32_t>(n);
    packets.push_back(std::move(m));
  }
  std::vector<std::vector<uint8_t>> packed(packets.size());
  std::vector<PointTimeSpec> times(packets.size());
  for (size_t k = 0; k < packets.size(); ++k)
    packCustomMsg(packets[k], &packed[k], &times[k]);
  const SphericalProjection proj(latticePreset("avia"));

  std::vector<double> core_rate, assembler_rate, memcpy_rate;
  size_t frames_per_run = 0;
  double occupancy_sum = 0;
  for (int run = 0; run < runs; ++run)
  {
    // Core: integration of packed packets plus projection of every frame.
    {
      FrameIntegrator integ{IntegratorConfig()};
      std::vector<Frame> frames;
      RangeImage img;
      size_t n_frames = 0;
      occupancy_sum = 0;
      const auto a = Clock::now();
      for (size_t k = 0; k < packed.size(); ++k)
      {
        integ.addPoints(customFrameLayout(), packed[k].data(), packets[k].points.size(), times[k], &frames);
        for (const Frame& f : frames)
        {
          projectCloud(proj, f.cloud, &img);
          occupancy_sum += img.occupancy();
          ++n_frames;
        }
        frames.clear();
      }
      const double dt = std::chrono::duration<double>(Clock::now() - a).count();
      core_rate.push_back(total / dt);
      frames_per_run = n_frames;
    }
    // Full adapter path: CustomMsg -> packing -> integration -> PointCloud2 message, plus projection.
    {
      FrameAssembler assembler{AssemblerOptions()};
      RangeImage img;
      PointBuffer view;
      const auto a = Clock::now();
      for (const CustomMsg& m : packets)
        for (auto& f : assembler.add(m).frames)
        {
          view.layout = layoutOf(*f);
          view.data.swap(f->data);
          projectCloud(proj, view, &img);
        }
      const double dt = std::chrono::duration<double>(Clock::now() - a).count();
      assembler_rate.push_back(total / dt);
    }
    // Baseline: copying the same bytes once.
    {
      std::vector<uint8_t> sink(per_packet * customFrameLayout().point_step);
      const auto a = Clock::now();
      for (size_t k = 0; k < packed.size(); ++k)
      {
        std::memcpy(sink.data(), packed[k].data(), packed[k].size());
        asm volatile("" : : "r"(sink.data()) : "memory");
      }
      const double dt = std::chrono::duration<double>(Clock::now() - a).count();
      memcpy_rate.push_back(total / dt);
    }
  }
  const double core = median(core_rate), full = median(assembler_rate), copy = median(memcpy_rate);
  std::printf("Avia pattern: %zu points (%.1f s at 240,000 points/s) in %zu packets, %zu frames of 100 ms per run\n",
              total, seconds, packets.size(), frames_per_run);
  std::printf("mean frame occupancy of the 600 x 660 lattice: %.2f %%\n", 100.0 * occupancy_sum / frames_per_run);
  std::printf("median of %d runs, one core:\n", runs);
  std::printf("  integrator + projection (core)            : %8.2f M points/s  (%.0fx an Avia)\n", core / 1e6,
              core / 240000.0);
  std::printf("  CustomMsg -> frame message + projection   : %8.2f M points/s  (%.0fx an Avia)\n", full / 1e6,
              full / 240000.0);
  std::printf("  baseline: memcpy of the packed points     : %8.2f M points/s  (core is %.1fx slower)\n", copy / 1e6,
              copy / core);
  return 0;
}
