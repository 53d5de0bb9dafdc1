// benchmark_segmenter: median per-frame time of integrator + segmenter + refinement on Avia frames, beside MOG2.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>

#include <opencv2/core.hpp>
#include <ros/package.h>

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/cli.h"
#include "livox_surveillance/evaluation.h"
#include "livox_surveillance/frame_integrator.h"
#include "livox_surveillance/pipeline_params.h"
#include "livox_surveillance/ros/bag_input.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/data_dir.h"
#include "livox_surveillance/ros/frame_assembler.h"
#include "livox_surveillance/scan_pattern.h"
#include "livox_surveillance/statistics.h"

using namespace livox_surveillance;
using Clock = std::chrono::steady_clock;

namespace
{

struct Walker
{
  float x, y, vx, vy;
};

// Range along a unit direction from a sensor 4 m above the ground: ground, facades at x = 30 and
// y = +-20, and 0.5 x 0.5 x 1.8 m walkers.
float castRay(const float d[3], const std::vector<Walker>& walkers)
{
  float t = 1e9f;
  if (d[2] < -1e-6f) t = std::min(t, -4.f / d[2]);
  if (d[0] > 1e-6f) t = std::min(t, 30.f / d[0]);
  if (std::fabs(d[1]) > 1e-6f) t = std::min(t, 20.f / std::fabs(d[1]));
  for (const Walker& w : walkers)
  {
    const float lo[3] = {w.x - 0.25f, w.y - 0.25f, -4.f}, hi[3] = {w.x + 0.25f, w.y + 0.25f, -2.2f};
    float t0 = 0.f, t1 = t;
    bool hit = true;
    for (int k = 0; k < 3 && hit; ++k)
    {
      if (std::fabs(d[k]) < 1e-9f) { hit = lo[k] <= 0.f && hi[k] >= 0.f; continue; }
      float a = lo[k] / d[k], b = hi[k] / d[k];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      hit = t0 <= t1;
    }
    if (hit && t0 > 0.f) t = t0;
  }
  return t;
}
void report(std::vector<double> ours_ms, std::vector<double> mog2_ms, const std::vector<double>& points,
            const BackgroundSegmenter& segmenter, const SphericalProjection& proj)
{
  // The first 2 s fill caches and the model; the steady state is what a running system sees.
  const size_t skip = std::min<size_t>(20, ours_ms.size() / 2);
  ours_ms.erase(ours_ms.begin(), ours_ms.begin() + skip);
  mog2_ms.erase(mog2_ms.begin(), mog2_ms.begin() + skip);
  std::cout << "frames: " << ours_ms.size() << " (after " << skip << " warm-up frames), median " << median(points)
            << " points per frame, lattice " << proj.spec().name << " " << proj.width() << " x " << proj.height()
            << "\n";
  std::cout << "integrator + MoG segmenter + refinement: median " << median(ours_ms) << " ms, 90th percentile "
            << quantile(ours_ms, 0.9) << " ms per frame\n";
  std::cout << "projection + OpenCV MOG2 (same frames):  median " << median(mog2_ms) << " ms, 90th percentile "
            << quantile(mog2_ms, 0.9) << " ms per frame\n";
  std::cout << "model memory: " << BackgroundModel::memoryPerPixel() << " bytes per pixel ("
            << BackgroundModel::memoryPerPixel() * proj.pixelCount() / 1048576.0 << " MiB for the lattice; "
            << BackgroundModel::bytesPerPixel() << " bytes per pixel in a saved model); model coverage "
            << 100.0 * segmenter.model().coverage() << " %\n";
}

double mog2Frame(Mog2Baseline& mog2, const SphericalProjection& proj, const PointBuffer& cloud, RangeImage* range)
{
  const auto c = Clock::now();
  projectCloud(proj, cloud, range);
  std::vector<float> ranges(cloud.size());
  const XyzOffsets o = xyzOffsets(cloud.layout);
  for (size_t i = 0; i < cloud.size(); ++i)
  {
    const uint8_t* p = cloud.point(i);
    const float x = readAt<float>(p, o.x), y = readAt<float>(p, o.y), z = readAt<float>(p, o.z);
    ranges[i] = std::sqrt(x * x + y * y + z * z);
  }
  mog2.apply(range->pixel_of_point, ranges);
  return std::chrono::duration<double, std::milli>(Clock::now() - c).count();
}

SegmenterConfig g_config;  // set once in main from --params

std::vector<double> points_of(const std::vector<Frame>& frames)
{
  std::vector<double> v;
  for (const Frame& f : frames)
    v.push_back(static_cast<double>(f.cloud.size()));
  return v;
}


int benchmarkBag(const std::string& path)
{
  ros::Time::init();
  const LatticeSpec lattice = latticePreset("avia");
  const SphericalProjection proj(lattice);
  FrameAssembler assembler{AssemblerOptions()};
  BackgroundSegmenter segmenter(lattice, g_config);
  Mog2Baseline mog2(lattice.width, lattice.height);
  LidarBagReader reader(path);
  std::vector<double> ours_ms, mog2_ms, points;
  RangeImage range;
  double integrator_acc = 0.0;
  LidarBagReader::Packet pkt;
  while (reader.next(&pkt))
  {
    const auto a = Clock::now();
    FrameAssembler::Result r = pkt.custom ? assembler.add(*pkt.custom) : assembler.add(*pkt.cloud);
    integrator_acc += std::chrono::duration<double, std::milli>(Clock::now() - a).count();
    for (const sensor_msgs::PointCloud2Ptr& f : r.frames)
    {
      PointBuffer view;
      view.layout = layoutOf(*f);
      view.data.swap(f->data);
      const auto b = Clock::now();
      segmenter.segment(view, toNs(f->header.stamp), f->header.frame_id);
      ours_ms.push_back(integrator_acc + std::chrono::duration<double, std::milli>(Clock::now() - b).count());
      integrator_acc = 0.0;
      points.push_back(static_cast<double>(view.size()));
      mog2_ms.push_back(mog2Frame(mog2, proj, view, &range));
    }
  }
  std::cout << "bag " << path << " (" << reader.topic() << ", " << reader.datatype() << ")\n";
  report(ours_ms, mog2_ms, points, segmenter, proj);
  return 0;
}
}  // namespace

int main(int argc, char** argv)
{
  std::string dir;
  double seconds = 30.0;
  int packet = 96;
  std::string bag_path, params_path;
  double rain_share = 0.0;
  CommandLine cli("benchmark_segmenter", "[--data DIR] [--seconds S] [--packet N] [--bag FILE.bag] [--params P.yaml]",
                  "Replays the official Avia scan table (DIR/scan_patterns/avia_part1of2.npy, _part2of2.npy)\n"
                  "through a ray-cast courtyard (ground, three facades, six walking boxes) as Livox packets of N\n"
                  "points, integrates 100 ms frames (~24,000 points) on the 600 x 660 Avia lattice and segments\n"
                  "them. Prints the median per frame of integrator + segmenter + refinement, and of projection +\n"
                  "OpenCV MOG2 on the same frames, single-threaded (cv::setNumThreads(1)); run it under\n"
                  "'taskset -c 0' for one core.");
  cli.option("--data", &dir, "DIR",
             "real-data folder (default $LIVOX_DATA_DIR, else ../shared/data/livox beside the package's checkout)");
  // At most 120 s: the frames are made first and kept in memory (about 0.5 MB each, 0.6 GB for 120 s).
  cli.option("--seconds", &seconds, "S", "seconds of the table to replay (default 30, at most 120: the frames are kept in memory)", 0.1, 120.0);
  cli.option("--packet", &packet, "N", "points per driver packet (default 96)", 1, 1000000);
  cli.option("--bag", &bag_path, "FILE.bag",
             "time the same on the lidar topic of a bag (e.g. simulate_bag's output), with the FrameAssembler\n"
             "                      the nodelet uses, instead of the built-in courtyard");
  cli.option("--params", &params_path, "P.yaml", "segmenter tunables from a YAML (as process_bag; the lattice stays avia)");
  cli.option("--rain-share", &rain_share, "S",
             "share of rays that return from a rain drop at 0.5-15 m, 70 % of them tagged 01 (default 0); the\n"
             "                      frames then carry a tag field", 0.0, 0.9);
  cli.parse(argc, argv);
  if (dir.empty())
    dir = defaultDataDir();
  try
  {
    cv::setNumThreads(1);
    if (!params_path.empty())
      g_config = loadPipelineYaml(params_path).segmenter;
    if (!bag_path.empty())
      return benchmarkBag(bag_path);
    if (dir.empty())
      throw std::runtime_error("no real-data folder: pass --data DIR (with scan_patterns/avia_part1of2.npy) or set "
                               "LIVOX_DATA_DIR");
    const ScanPattern pattern = loadScanPatternNpy(
        {dir + "/scan_patterns/avia_part1of2.npy", dir + "/scan_patterns/avia_part2of2.npy"}, 240000.0);
    const LatticeSpec lattice = latticePreset("avia");
    const SphericalProjection proj(lattice);
    FrameIntegrator integrator(IntegratorConfig{});
    std::uniform_real_distribution<float> uniform(0.f, 1.f);

    PointLayout layout;
    layout.append("x", kFloat32);
    layout.append("y", kFloat32);
    layout.append("z", kFloat32);
    layout.append("intensity", kFloat32);
    layout.append("offset_time", kUint32);
    if (rain_share > 0.0)
      layout.append("tag", kUint8);
    const uint32_t tag_offset = layout.fields.back().offset;
    std::vector<uint8_t> buf(static_cast<size_t>(packet) * layout.point_step);
    std::mt19937 rng(3);
    std::normal_distribution<float> noise(0.f, 0.02f);
    std::vector<Walker> walkers;
    for (int k = 0; k < 6; ++k)
      walkers.push_back(Walker{8.f + 3.f * k, -6.f + 2.f * k, (k % 2 ? 0.6f : -0.5f), (k % 3 ? 1.2f : -1.0f)});

    const int64_t t0_ns = 1700000000LL * 1000000000LL;
    const size_t total = static_cast<size_t>(seconds * pattern.point_rate);
    std::vector<Frame> frames, all_frames;
    std::vector<double> integrator_ms;  // per frame: the integrator's time for its packets
    double integrator_acc = 0.0;
    for (size_t start = 0; start < total; start += packet)
    {
      const int64_t base = t0_ns + static_cast<int64_t>(start * 1e9 / pattern.point_rate);
      const double tsec = start / pattern.point_rate;
      for (Walker& w : walkers)
      {
        // Walk back and forth in a 20 m x 16 m yard.
        const float px = 8.f + std::fabs(std::fmod(static_cast<float>(tsec * w.vx + 100.f), 40.f) - 20.f);
        const float py = -8.f + std::fabs(std::fmod(static_cast<float>(tsec * w.vy + 100.f), 32.f) - 16.f);
        w.x = px, w.y = py;
      }
      const int n = static_cast<int>(std::min<size_t>(packet, total - start));
      for (int i = 0; i < n; ++i)
      {
        const size_t row = (start + i) % pattern.size();
        const float az = pattern.azimuth[row], el = pattern.elevation[row];
        const float d[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
        float r = castRay(d, walkers) + noise(rng);
        uint8_t* p = buf.data() + static_cast<size_t>(i) * layout.point_step;
        if (rain_share > 0.0)
        {
          uint8_t tag = 0;
          if (uniform(rng) < rain_share)
          {
            r = std::min(r, 0.5f + 14.5f * uniform(rng));
            tag = uniform(rng) < 0.7f ? 0x01 : 0x00;
          }
          p[tag_offset] = tag;
        }
        writeAt<float>(p, 0, d[0] * r);
        writeAt<float>(p, 4, d[1] * r);
        writeAt<float>(p, 8, d[2] * r);
        writeAt<float>(p, 12, 10.f);
        writeAt<uint32_t>(p, 16, static_cast<uint32_t>(i * 1e9 / pattern.point_rate));
      }
      PointTimeSpec time;
      time.kind = PointTimeSpec::kUint32Ns;
      time.offset = 16;
      time.base_ns = base;
      const auto a = Clock::now();
      integrator.addPoints(layout, buf.data(), n, time, &frames);
      integrator_acc += std::chrono::duration<double, std::milli>(Clock::now() - a).count();
      for (Frame& f : frames)
      {
        all_frames.push_back(std::move(f));
        integrator_ms.push_back(integrator_acc);
        integrator_acc = 0.0;
      }
      frames.clear();
    }
    // The frames are made first and kept (about 0.5 MB each), so that every pass below sees the
    // same frames and times nothing but what it names.

    // Pass 1, the segmenter beside MOG2 (one model in the process, as in a running nodelet):
    // integrator + segment() against projection + MOG2, frame by frame.
    {
      BackgroundSegmenter segmenter(lattice, g_config);
      Mog2Baseline mog2(lattice.width, lattice.height);
      std::vector<double> ours_ms, mog2_ms, ours_cpu, mog2_cpu, points;
      RangeImage range;
      for (size_t k = 0; k < all_frames.size(); ++k)
      {
        const Frame& f = all_frames[k];
        const auto b = Clock::now();
        const double bc = threadCpuSeconds();
        segmenter.segment(f.cloud, f.stamp_ns, "avia");
        ours_cpu.push_back(1e3 * (threadCpuSeconds() - bc));
        ours_ms.push_back(integrator_ms[k] + std::chrono::duration<double, std::milli>(Clock::now() - b).count());
        const double mc = threadCpuSeconds();
        mog2_ms.push_back(mog2Frame(mog2, proj, f.cloud, &range));
        mog2_cpu.push_back(1e3 * (threadCpuSeconds() - mc));
        points.push_back(static_cast<double>(f.cloud.size()));
      }
      report(ours_ms, mog2_ms, points, segmenter, proj);
      const size_t skip = std::min<size_t>(20, ours_cpu.size() / 2);
      ours_cpu.erase(ours_cpu.begin(), ours_cpu.begin() + skip);
      mog2_cpu.erase(mog2_cpu.begin(), mog2_cpu.begin() + skip);
      std::cout << "the same in thread CPU time (segment() alone, MOG2 with its projection): median " << median(ours_cpu)
                << " ms beside " << median(mog2_cpu) << " ms, ratio " << median(ours_cpu) / median(mog2_cpu) << "\n";
    }

    // Pass 2, what the weather filters cost: three segmenters on the same frames, taking turns at
    // going first so that none always finds the caches warm: every weather filter off (the
    // volume test too: left on, it alone would gather the candidates), the filters with PCL's k-d
    // tree (kdtree_reference, the implementation before the lattice grid), and the configured
    // filters (the grid). The k-d tree and the grid must label every frame alike: compared below.
    SegmenterConfig unfiltered_config = g_config, reference_config = g_config;
    unfiltered_config.noise.tag_filter = unfiltered_config.noise.dror = unfiltered_config.noise.volume =
        unfiltered_config.noise.persistence = false;
    reference_config.noise.kdtree_reference = true;
    BackgroundSegmenter filtered(lattice, g_config), unfiltered(lattice, unfiltered_config),
        reference(lattice, reference_config);
    std::vector<double> with_ms, without_ms, added_ms, stage_ms, ref_stage_cpu_ms;
    std::vector<double> with_cpu_ms, without_cpu_ms, added_cpu_ms, stage_cpu_ms;  // thread CPU time
    size_t differing_frames = 0, candidates_removed = 0;
    uint64_t checksum = 1469598103934665603ull, ref_checksum = checksum;  // FNV-1a over every label and object id
    auto fnv = [](uint64_t h, const void* p, size_t n) {
      const uint8_t* b = static_cast<const uint8_t*>(p);
      for (size_t i = 0; i < n; ++i)
        h = (h ^ b[i]) * 1099511628211ull;
      return h;
    };
    for (size_t k = 0; k < all_frames.size(); ++k)
    {
      const Frame& f = all_frames[k];
      SegmentationResult res, ref_res;
      double seg_ms = 0, seg_cpu = 0, plain_ms = 0, plain_cpu = 0;
      auto run = [&](BackgroundSegmenter& s, SegmentationResult* out, double* wall, double* cpu) {
        const auto c = Clock::now();
        const double cc = threadCpuSeconds();
        SegmentationResult r = s.segment(f.cloud, f.stamp_ns, "avia");
        if (cpu)
          *cpu = 1e3 * (threadCpuSeconds() - cc);
        if (wall)
          *wall = std::chrono::duration<double, std::milli>(Clock::now() - c).count();
        if (out)
          *out = std::move(r);
      };
      for (int turn = 0; turn < 3; ++turn)
        switch ((turn + k) % 3)
        {
          case 0: run(filtered, &res, &seg_ms, &seg_cpu); break;
          case 1: run(unfiltered, nullptr, &plain_ms, &plain_cpu); break;
          default: run(reference, &ref_res, nullptr, nullptr); break;
        }
      const std::vector<int32_t>& objects = filtered.lastClusters();
      const std::vector<int32_t>& ref_objects = reference.lastClusters();
      differing_frames += res.labels != ref_res.labels || objects != ref_objects ||
                          res.noise_removed != ref_res.noise_removed;
      checksum = fnv(fnv(checksum, res.labels.data(), res.labels.size()), objects.data(), objects.size() * 4);
      ref_checksum =
          fnv(fnv(ref_checksum, ref_res.labels.data(), ref_res.labels.size()), ref_objects.data(), ref_objects.size() * 4);
      candidates_removed += res.noise_removed;
      stage_ms.push_back(res.filter_seconds * 1e3);
      stage_cpu_ms.push_back(res.filter_cpu_seconds * 1e3);
      ref_stage_cpu_ms.push_back(ref_res.filter_cpu_seconds * 1e3);
      with_cpu_ms.push_back(seg_cpu);
      without_cpu_ms.push_back(plain_cpu);
      added_cpu_ms.push_back(seg_cpu - plain_cpu);
      with_ms.push_back(seg_ms);
      without_ms.push_back(plain_ms);
      added_ms.push_back(seg_ms - plain_ms);
    }
    const double median_points = median(points_of(all_frames));
    const size_t skip = std::min<size_t>(20, with_ms.size() / 2);
    for (std::vector<double>* v : {&with_ms, &without_ms, &added_ms, &stage_ms, &with_cpu_ms, &without_cpu_ms,
                                   &added_cpu_ms, &stage_cpu_ms, &ref_stage_cpu_ms})
      v->erase(v->begin(), v->begin() + skip);
    const double added = median(added_ms), stages = median(stage_ms);
    std::cout << "weather filters (tag filter " << (g_config.noise.tag_filter ? "on" : "off") << ", DROR "
              << (g_config.noise.dror ? "on" : "off") << ", volume " << (g_config.noise.volume ? "on" : "off") << ", persistence " << (g_config.noise.persistence ? "on" : "off")
              << "; rain share " << rain_share << "): segmenter median " << median(with_ms) << " ms with, "
              << median(without_ms) << " ms without (same frames, same process); added per frame: median "
              << median(added_ms) << " ms, 90th percentile " << quantile(added_ms, 0.9)
              << " ms; the filter stages alone (visibility, DROR, volume, timed inside): median " << median(stage_ms)
              << " ms, 90th percentile " << quantile(stage_ms, 0.9) << " ms = " << 100.0 * median(stage_ms) / median(without_ms)
              << " % of the unfiltered segmenter's median in this run\n";
    // CPU time of this thread: what the filters cost when the core is ours; the wall times above
    // also count the waits for a core, which on a loaded machine dwarf the filters.
    const double stages_cpu = median(stage_cpu_ms), added_cpu = median(added_cpu_ms);
    std::cout << "the same in thread CPU time: segmenter median " << median(with_cpu_ms) << " ms with, "
              << median(without_cpu_ms) << " ms without; added per frame: median " << added_cpu
              << " ms, 90th percentile " << quantile(added_cpu_ms, 0.9) << " ms; filter stages median " << stages_cpu
              << " ms, 90th percentile " << quantile(stage_cpu_ms, 0.9) << " ms\n";
    std::cout << "filter stages with PCL's k-d tree (the reference) on the same frames: median "
              << median(ref_stage_cpu_ms) << " ms CPU, the lattice grid " << stages_cpu << " ms (ratio "
              << stages_cpu / median(ref_stage_cpu_ms) << "); labels and objects "
              << (differing_frames == 0 ? "identical" : "DIFFERENT") << " in " << all_frames.size() - differing_frames
              << " of " << all_frames.size() << " frames (checksum grid " << std::hex << checksum << ", k-d tree "
              << ref_checksum << std::dec << "; " << candidates_removed << " candidates removed by the filters)\n";
    std::cout << "weather filters' cost per frame (issue 11 target <= 0.3 ms per " << median_points
              << "-point frame on one core), thread CPU time: filter stages " << stages_cpu << " ms ("
              << (stages_cpu <= 0.3 ? "met" : "missed") << "), whole-call difference " << added_cpu << " ms ("
              << (added_cpu <= 0.3 ? "met" : "missed") << "); wall time: filter stages " << stages
              << " ms, whole-call difference " << added << " ms\n";
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "benchmark_segmenter: " << e.what() << "\n";
    return 1;
  }
}
