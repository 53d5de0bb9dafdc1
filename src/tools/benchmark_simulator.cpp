// benchmark_simulator: measures the simulator's speed (points/s on one core) and its real-time factor.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "livox_surveillance/cli.h"
#include "livox_surveillance/ros/simulator_messages.h"
#include "livox_surveillance/statistics.h"

using namespace livox_surveillance;

int main(int argc, char** argv)
{
  SimulationSpec spec;
  double seconds = 10.0;
  int runs = 5;
  CommandLine cli("benchmark_simulator", "[--scene NAME|FILE] [--seconds S] [--runs N] [--scan-pattern FILE]...",
                  "Simulates S seconds of scene time N times on one thread (ray casting, noise and ground\n"
                  "truth, as simulate_bag and the nodelet run it) and prints points/s and the real-time\n"
                  "factor (simulated seconds per wall second); the median run is the result.");
  cli.option("--scene", &spec.scene, "NAME|FILE", "shipped scene (courtyard, city_center, street) or a .yaml");
  cli.option("--seconds", &seconds, "S", "scene seconds per run (default 10)", 0.001, 86400.0);
  cli.option("--runs", &runs, "N", "runs, the median is reported (default 5)", 1, 1000);
  cli.repeated("--scan-pattern", &spec.scan_pattern, "FILE", "official pattern table (.csv, or each .npy part)");
  cli.parse(argc, argv);
  std::unique_ptr<Simulator> sim;
  try
  {
    sim = makeSimulator(spec);
  }
  catch (const std::exception& e)
  {
    std::cerr << "benchmark_simulator: " << e.what() << "\n";
    return 1;
  }
  const double rate = sim->scan().pointRate();
  const uint64_t n = static_cast<uint64_t>(seconds * rate);
  const size_t packet = static_cast<size_t>(rate / 10);  // as the driver's 10 Hz packets
  std::vector<SimPoint> points;
  std::vector<double> pps;
  uint64_t returns = 0;
  for (int r = 0; r < runs; ++r)
  {
    // Each run simulates a different stretch of the scene, so that the walkers are elsewhere.
    const uint64_t first = static_cast<uint64_t>(r) * n;
    const auto t0 = std::chrono::steady_clock::now();
    for (uint64_t i = 0; i < n; i += packet)
    {
      sim->simulate(first + i, static_cast<size_t>(std::min<uint64_t>(packet, n - i)), &points);
      returns += points.empty() ? 0 : points[0].object >= 0;  // keeps the work observable
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    pps.push_back(n / wall);
    std::printf("run %d: %.1f s of scene %s in %.3f s: %.0f points/s, %.2fx real time\n", r + 1, seconds,
                sim->scene().name.c_str(), wall, n / wall, n / wall / rate);
  }
  const double mid = median(pps);
  std::printf("median of %d runs: %.0f points/s on one thread, %.2fx real time at %.0f points/s (%s)\n", runs,
              mid, mid / rate, rate, sim->scan().isTable() ? "pattern table" : "built-in Avia rosette");
  return returns == static_cast<uint64_t>(-1) ? 1 : 0;
}
