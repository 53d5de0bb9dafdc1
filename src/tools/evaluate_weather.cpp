// evaluate_weather: the segmenter with and without the weather filters on a simulated scene in
// rain, snow, fog, dust or wind, all variants on the same frames (README "Weather").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/cli.h"
#include "livox_surveillance/pipeline_params.h"
#include "livox_surveillance/ros/simulator_messages.h"
#include "livox_surveillance/weather_evaluation.h"

using namespace livox_surveillance;

namespace
{
struct Variant
{
  std::string name;
  SegmenterConfig config;
  std::unique_ptr<BackgroundSegmenter> segmenter;
  WeatherScore score;
  double seconds = 0.0;
  size_t frames = 0;
  double visibility_sum = 0.0, visibility_min = 1.0;
  size_t low_visibility = 0;
  // Frames to first detection of the true objects that appear after the first scored frame: the
  // frame an object first gives kMinVisible returns, and the first frame any of them is foreground.
  std::map<uint32_t, int> first_visible, first_detected;
  size_t volume_objects = 0, volume_points = 0, volume_cores = 0, volume_core_points = 0;  // scored frames
};
constexpr size_t kMinVisible = 3;  // returns: the refinement's default minimum cluster size
// One CSV row per false object of the frame: where it is, its size, and which scene parts its
// points hit ("name:count" by count, "weather" for weather returns).
void dumpFalseObjects(std::ofstream* out, const std::string& variant, double time, const std::vector<SimPoint>& pts,
                      const std::vector<int32_t>& object_of_point, size_t objects, const Scene& scene)
{
  struct Acc
  {
    size_t points = 0, weather = 0;
    bool real = false;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), lo = Eigen::Vector3d::Constant(1e9),
                    hi = Eigen::Vector3d::Constant(-1e9);
    std::map<std::string, size_t> parts;
  };
  std::vector<Acc> acc(objects);
  for (size_t i = 0; i < pts.size() && i < object_of_point.size(); ++i)
  {
    const int32_t o = object_of_point[i];
    if (o < 0)
      continue;
    Acc& a = acc[o];
    const Eigen::Vector3d p(pts[i].x, pts[i].y, pts[i].z);
    ++a.points;
    a.real = a.real || pts[i].label == 1;
    a.sum += p;
    a.lo = a.lo.cwiseMin(p);
    a.hi = a.hi.cwiseMax(p);
    const bool wx = pts[i].instance == kWeatherInstance;
    a.weather += wx;
    ++a.parts[wx ? std::string("weather")
                 : (pts[i].object >= 0 && static_cast<size_t>(pts[i].object) < scene.objects.size()
                        ? scene.objects[pts[i].object].name
                        : std::string("?"))];
  }
  for (const Acc& a : acc)
  {
    if (a.real || a.points == 0)
      continue;
    const Eigen::Vector3d c = a.sum / static_cast<double>(a.points);
    std::vector<std::pair<size_t, std::string>> by_count;
    for (const auto& kv : a.parts)
      by_count.emplace_back(kv.second, kv.first);
    std::sort(by_count.rbegin(), by_count.rend());
    *out << '"' << variant << "\"," << time << "," << a.points << "," << c.x() << "," << c.y() << "," << c.z() << ","
         << c.norm() << "," << (a.hi - a.lo).maxCoeff() << "," << a.weather << ",";
    for (size_t k = 0; k < by_count.size(); ++k)
      *out << (k ? " " : "") << by_count[k].second << ":" << by_count[k].first;
    *out << "\n";
  }
}
}  // namespace

int main(int argc, char** argv)
{
  SimulationSpec spec;
  double duration = 30.0, warmup = 10.0, seed = 1.0;
  std::string params_path, only, dump_path;
  CommandLine cli("evaluate_weather", "[options]",
                  "Simulates a scene (weather from the scene file and the flags below, as simulate_bag's), runs the\n"
                  "MoG segmenter in several variants on the same 100 ms frames and prints, after the warm-up, point\n"
                  "precision / recall / F1 (weather points count as background), false objects per frame (the\n"
                  "refinement's objects, its kept clusters, holding no point of a true object) and the share of weather points labelled foreground;\n"
                  "where the volume test dropped objects, how many, and the solid cores kept from inside them.\n"
                  "Variants: no weather filters; the tag filter alone (Autoware-style tag dropping); tag + DROR;\n"
                  "tag + DROR + volume test; tag + persistence; all four. The other parameters: --params or the defaults.");
  cli.option("--scene", &spec.scene, "NAME|FILE", "shipped scene or a scene .yaml (default courtyard)");
  cli.option("--duration", &duration, "S", "seconds of scene time (default 30)", 0.5, 3600.0);
  cli.option("--warmup", &warmup, "S", "seconds before frames count (default 10)", 0.0, 3600.0);
  cli.option("--seed", &seed, "N", "random seed (default 1)", 0.0, 4294967295.0);
  cli.repeated("--scan-pattern", &spec.scan_pattern, "FILE", "official pattern table (.npy parts in order)");
  cli.option("--params", &params_path, "FILE.yaml", "segmenter parameters (as process_bag's); variants change only "
                                                    "the weather filters");
  cli.option("--only", &only, "WORD", "run only the variants whose name contains WORD (only the one named WORD when\n"
                                     "                      there is one: --only \"tag + DROR + volume\" runs the defaults alone)");
  cli.option("--false-objects", &dump_path, "FILE.csv",
             "write every false object of every scored frame (variant, time, points, centroid, range, extent,\n"
             "                      the scene parts its points hit) to FILE.csv");
  for (const WeatherFlags::Number& f : WeatherFlags::numbers())
    cli.option(f.option, &(spec.weather.*f.field), f.meta, f.help, f.lo, f.hi);
  cli.flag("--dual-return", &spec.weather.dual_return, "Avia dual-return mode");
  cli.parse(argc, argv);
  spec.options.seed = static_cast<uint64_t>(seed);
  try
  {
    const PipelineParams params = params_path.empty() ? PipelineParams() : loadPipelineYaml(params_path);
    std::unique_ptr<Simulator> sim = makeSimulator(spec);
    // name, tag filter, DROR, volume test, persistence
    const struct
    {
      const char* name;
      bool tag, dror, volume, persistence;
    } table[] = {{"no weather filters", false, false, false, false},
                 {"tag filter only (Autoware-style)", true, false, false, false},
                 {"tag + DROR", true, true, false, false},
                 {"tag + DROR + volume", true, true, true, false},
                 {"tag + persistence", true, false, false, true},
                 {"tag + DROR + volume + persistence", true, true, true, true}};
    std::vector<Variant> variants(sizeof table / sizeof table[0]);
    for (size_t k = 0; k < variants.size(); ++k)
    {
      SegmenterConfig c = params.segmenter;
      c.noise.tag_filter = table[k].tag;
      c.noise.dror = table[k].dror;
      c.noise.volume = table[k].volume;
      c.noise.persistence = table[k].persistence;
      variants[k].name = table[k].name;
      variants[k].config = c;
    }
    if (!only.empty())
    {
      // A variant whose whole name is WORD is run alone ("tag + DROR + volume" is also part of the
      // persistence variant's name).
      const bool exact = std::any_of(variants.begin(), variants.end(), [&](const Variant& v) { return v.name == only; });
      std::vector<Variant> kept;
      for (Variant& v : variants)
        if (exact ? v.name == only : v.name.find(only) != std::string::npos)
          kept.push_back(std::move(v));
      if (kept.empty())
        throw std::invalid_argument("--only " + only + " matches no variant");
      variants = std::move(kept);
    }
    for (Variant& v : variants)
      v.segmenter.reset(new BackgroundSegmenter(params.lattice, v.config));

    std::ofstream dump;
    if (!dump_path.empty())
    {
      dump.open(dump_path);
      if (!dump)
        throw std::runtime_error("cannot write " + dump_path);
      dump << "variant,time,points,x,y,z,range,extent,weather_points,parts\n";
    }
    PointBuffer frame;
    frame.layout.append("x", kFloat32);
    frame.layout.append("y", kFloat32);
    frame.layout.append("z", kFloat32);
    frame.layout.append("tag", kUint8);
    const uint32_t tag_off = frame.layout.fields[3].offset;
    const XyzOffsets xyz = xyzOffsets(frame.layout);
    std::vector<SimPoint> pts;
    std::vector<uint8_t> truth, weather;
    std::map<uint32_t, size_t> returns_of, fg_of;
    int first_scored = -1;
    const int frames = static_cast<int>(std::floor(duration * 10.0 + 1e-9));
    for (int f = 0; f < frames; ++f)
    {
      const int64_t t0 = static_cast<int64_t>(f) * 100000000, t1 = t0 + 100000000;
      const uint64_t first = sim->firstIndexAt(t0);
      sim->simulate(first, sim->firstIndexAt(t1) - first, &pts);
      frame.data.assign(pts.size() * frame.layout.point_step, 0);
      truth.resize(pts.size());
      weather.resize(pts.size());
      for (size_t i = 0; i < pts.size(); ++i)
      {
        uint8_t* p = &frame.data[i * frame.layout.point_step];
        writeAt<float>(p, 0, pts[i].x);
        writeAt<float>(p, 4, pts[i].y);
        writeAt<float>(p, 8, pts[i].z);
        p[tag_off] = pts[i].tag;
        truth[i] = pts[i].label;
        weather[i] = pts[i].instance == kWeatherInstance;
      }
      const bool scored = f * 0.1 >= warmup;
      if (scored && first_scored < 0)
        first_scored = f;
      for (Variant& v : variants)
      {
        const SegmentationResult r = v.segmenter->segment(frame, t0, "livox_frame");
        if (!scored)
          continue;
        returns_of.clear();
        fg_of.clear();
        for (size_t i = 0; i < pts.size(); ++i)
          if (pts[i].label == 1)
          {
            ++returns_of[pts[i].instance];
            fg_of[pts[i].instance] += r.labels[i];
          }
        for (const auto& kv : returns_of)
        {
          if (kv.second >= kMinVisible)
            v.first_visible.emplace(kv.first, f);  // (keeps the first)
          if (fg_of[kv.first] > 0)
            v.first_detected.emplace(kv.first, f);
        }
        v.seconds += r.seconds;
        v.volume_objects += r.refinement.volume_objects;
        v.volume_points += r.refinement.volume_points;
        v.volume_cores += r.refinement.volume_cores;
        v.volume_core_points += r.refinement.volume_core_points;
        ++v.frames;
        v.visibility_sum += std::isfinite(r.visibility) ? r.visibility : 0.0;
        v.visibility_min = std::min(v.visibility_min, std::isfinite(r.visibility) ? r.visibility : 0.0);
        v.low_visibility += r.visibility_low;
        // The objects are the segmenter's own (the refinement's kept clusters); with clustering
        // off the foreground is clustered as the refinement would.
        if (v.config.refinement.enabled && v.config.refinement.cluster)
          v.score.add(r.labels, truth, weather, v.segmenter->lastClusters(), r.refinement.clusters);
        else
          v.score.add(frame.data.data(), frame.size(), frame.layout.point_step, xyz, r.labels, truth, weather,
                      v.config.refinement);
        if (dump.is_open() && v.config.refinement.enabled && v.config.refinement.cluster)
          dumpFalseObjects(&dump, v.name, t0 * 1e-9, pts, v.segmenter->lastClusters(), r.refinement.clusters,
                           sim->scene());
      }
    }
    if (variants[0].frames == 0)
      throw std::invalid_argument("no frame after the warm-up: make --duration longer than --warmup");
    std::printf("scene %s, %.1f s after a %.1f s warm-up, %zu frames\n", sim->scene().name.c_str(),
                duration - warmup, warmup, variants[0].frames);
    std::printf("%-34s %9s %7s %7s %14s %10s %13s %9s %10s\n", "variant", "precision", "recall", "F1",
                "false obj/frm", "objects", "weather pts", "wx as fg", "ms/frame");
    for (const Variant& v : variants)
    {
      const WeatherScore& s = v.score;
      std::printf("%-34s %9.3f %7.3f %7.3f %14.3f %10.2f %13lu %8.2f%% %10.2f\n", v.name.c_str(),
                  s.points.precision(), s.points.recall(), s.points.f1(), s.falseObjectsPerFrame(),
                  static_cast<double>(s.clusters) / s.frames, static_cast<unsigned long>(s.weather_points),
                  100.0 * s.weatherForegroundShare(), 1e3 * v.seconds / v.frames);
    }
    for (const Variant& v : variants)
    {
      size_t appeared = 0, never = 0;
      int total = 0, worst = 0;
      for (const auto& kv : v.first_visible)
      {
        if (kv.second <= first_scored)
          continue;  // in view from the start: not a new object
        ++appeared;
        const auto d = v.first_detected.find(kv.first);
        if (d == v.first_detected.end())
        {
          ++never;
          continue;
        }
        const int delay = std::max(0, d->second - kv.second);
        total += delay;
        worst = std::max(worst, delay);
      }
      std::printf("%-34s new objects %zu: frames to first detection mean %.2f, max %d, never detected %zu\n",
                  v.name.c_str(), appeared, appeared > never ? static_cast<double>(total) / (appeared - never) : 0.0,
                  worst, never);
    }
    for (const Variant& v : variants)
      if (v.volume_objects > 0)
        std::printf("%-34s volumes dropped %zu (%zu points), solid cores kept from them %zu (%zu points)\n",
                    v.name.c_str(), v.volume_objects, v.volume_points, v.volume_cores, v.volume_core_points);
    const Variant& last = variants.back();
    std::printf("mean visibility (last variant): %.3f, lowest %.3f, %zu frames with the visibility WARN\n",
                last.visibility_sum / last.frames, last.visibility_min, last.low_visibility);
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "evaluate_weather: " << e.what() << "\n";
    return 1;
  }
}
