// Pore returns (issue 11, the dry false objects): a return from behind a porous surface that is
// seen around it in the same frame (the ground or a wall seen through the gaps of a bush), or that
// lies on the surface seen beside it (pore_reach), stays background, and people walking in front of
// the bush or behind it, and a vehicle behind a crown, stay foreground. Every figure is
// compared with the same segmenter without the rule (pore_radius -1) on the same frames, so the
// tests can fail.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/simulator.h"
#include "sim_helpers.h"

using namespace livox_surveillance;
using livox_surveillance_test::returnsFrame;
using livox_surveillance_test::walkerYaml;

namespace
{
// A wall-mounted Avia 5 m up, tilted 25 deg down, over a sidewalk with two porous planter bushes
// 5 m out (the street scene's planter: the ground behind them seen through their gaps gave most of
// its dry false objects) and a facade at 16 m, in calm air; optionally one person walking across
// just in front of the bushes and one walking behind them (seen above them and through their gaps).
std::string poreScene(bool people)
{
  std::string s = R"(name: pore_test
sensor: {model: avia, position: [0, 0, 5.0], rpy_deg: [0, 25, 0]}
objects:
  - {name: ground, shape: plane, size: [60, 40], position: [20, 0, 0], reflectivity: 0.12}
  - {name: sidewalk, shape: box, size: [8.0, 40, 0.15], position: [4.0, 0, 0.075], reflectivity: 0.3}
  - {name: facade, shape: box, size: [0.5, 40, 12], position: [16.25, 0, 6], reflectivity: 0.35}
  - name: planter
    shape: ellipsoid
    radii: [0.6, 1.4, 0.5]
    position: [5.0, -3.0, 0.5]
    reflectivity: 0.35
    sway: {amplitude: 0.04, frequency: 1.0, porosity: 0.15, depth: 0.15}
  - name: planter_2
    shape: ellipsoid
    radii: [0.6, 1.4, 0.5]
    position: [5.0, 1.5, 0.5]
    reflectivity: 0.35
    sway: {amplitude: 0.04, frequency: 0.9, porosity: 0.15, depth: 0.15}
)";
  if (people)
    s += walkerYaml("walker_in_front", 0.3, 0.21, 1.5, 1.62, 1.2, 10, 4, -6, 4, 6) +
         walkerYaml("walker_behind", 0.4, 0.2, 1.55, 1.68, 1, 11, 6.2, 6, 6.2, -6);
  return s;
}

struct PoreRun
{
  size_t static_pts = 0, static_fg = 0;  // points of the ground, the facade and the bushes; of those foreground
  size_t frames = 0, false_objects = 0;  // scored frames; reported objects holding no walker point
  std::map<std::string, size_t> walker_pts, walker_fg;      // per walker: points, of those foreground
  std::map<std::string, size_t> walker_frames, walker_found;  // frames with >= 20 points; of those reported
  double falseObjectsPerFrame() const { return frames ? static_cast<double>(false_objects) / frames : 0.0; }
  double staticForeground() const { return static_pts ? static_cast<double>(static_fg) / static_pts : 0.0; }
  double recall(const std::string& w) const
  {
    const auto p = walker_pts.find(w);
    return p == walker_pts.end() || p->second == 0 ? 0.0 : static_cast<double>(walker_fg.at(w)) / p->second;
  }
  double found(const std::string& w) const
  {
    const auto p = walker_frames.find(w);
    return p == walker_frames.end() || p->second == 0 ? 0.0 : static_cast<double>(walker_found.at(w)) / p->second;
  }
};

// 10 s of warm-up with nobody in view (the walkers start at 10 s), then 20 s scored.
PoreRun run(const Simulator& sim, const SegmenterConfig& cfg)
{
  BackgroundSegmenter seg(latticePreset("avia"), cfg);
  PointBuffer frame;
  std::vector<SimPoint> pts, kept;
  PoreRun out;
  const uint64_t per_frame = sim.firstIndexAt(100000000);
  for (int f = 0; f < 300; ++f)
  {
    sim.simulate(f * per_frame, per_frame, &pts);
    returnsFrame(pts, &frame, &kept);
    const SegmentationResult r = seg.segment(frame, static_cast<int64_t>(f) * 100000000, "livox_frame");
    EXPECT_EQ(r.status, SegmentationResult::kOk) << r.message;
    if (f < 100)
      continue;
    ++out.frames;
    const std::vector<int32_t>& objects = seg.lastClusters();
    std::vector<uint8_t> real(r.refinement.clusters, 0);
    std::map<std::string, std::pair<size_t, bool>> walker;  // name -> points, in a reported object
    for (size_t i = 0; i < kept.size(); ++i)
    {
      const int32_t o = i < objects.size() ? objects[i] : -1;
      if (kept[i].label)
      {
        const std::string& name = sim.scene().objects[kept[i].object].name;
        if (o >= 0)
          real[o] = 1;
        auto& w = walker[name];
        ++w.first;
        w.second = w.second || o >= 0;
        ++out.walker_pts[name];
        out.walker_fg[name] += r.labels[i];
      }
      else
      {
        ++out.static_pts;
        out.static_fg += r.labels[i];
      }
    }
    for (uint8_t x : real)
      out.false_objects += !x;
    for (const auto& kv : walker)
      if (kv.second.first >= 20)
      {
        ++out.walker_frames[kv.first];
        out.walker_found[kv.first] += kv.second.second;
      }
  }
  return out;
}

SegmenterConfig withoutPores()
{
  SegmenterConfig c;
  c.model.pore_radius = -1;
  return c;
}

// The per-object foliage test (sway_object_share) drops the bushes' fragments as objects too, and
// with it on neither run reports any here: the mechanism itself is measured with it off in both.
SegmenterConfig withoutFoliageTest(SegmenterConfig c)
{
  c.model.sway_object_share = 1.0;
  return c;
}
}  // namespace

TEST(SegmenterPores, PoreReturnsOfPorousBushesStayBackground)
{
  const Simulator sim(parseScene(poreScene(false), "pore_test"), ScanSource::fromModel(RosetteModel::avia()),
                      SimulatorOptions());
  PoreRun off = run(sim, withoutFoliageTest(withoutPores())), on = run(sim, withoutFoliageTest(SegmenterConfig()));
  std::cout << "(foliage test off in both) static points labelled foreground: " << 100.0 * off.staticForeground() << " % without the pore rule, "
            << 100.0 * on.staticForeground() << " % with it (" << on.static_pts << " points); false objects per frame "
            << off.falseObjectsPerFrame() << " -> " << on.falseObjectsPerFrame() << std::endl;
  ASSERT_GT(on.static_pts, 200000u) << "the scene is in view";
  // Measured (foliage test off in both): 0.0091 % -> 0.0028 % of the static points, 0.32 -> 0.135 false
  // objects per frame with the 3 x 3 test alone (pore_reach 0), -> 0 % and 0 with the surface beyond
  // too; with the defaults (foliage test on) neither run reports any.
  ASSERT_GT(off.falseObjectsPerFrame(), 0.05) << "without the rule the gaps of the bushes give false objects";
  EXPECT_LT(on.staticForeground(), 0.6 * off.staticForeground()) << "the pore rule must do the work";
  EXPECT_LT(on.falseObjectsPerFrame(), 0.6 * off.falseObjectsPerFrame());
}

TEST(SegmenterPores, PeopleWalkingInFrontOfAndBehindAPorousBushStayForeground)
{
  const Simulator sim(parseScene(poreScene(true), "pore_test"), ScanSource::fromModel(RosetteModel::avia()),
                      SimulatorOptions());
  PoreRun off = run(sim, withoutPores()), on = run(sim, SegmenterConfig());
  for (const char* w : {"walker_in_front", "walker_behind"})
    std::cout << w << ": recall " << off.recall(w) << " without the pore rule, " << on.recall(w) << " with it ("
              << on.walker_pts[w] << " points); reported in " << off.found(w) << " / " << on.found(w)
              << " of its frames" << std::endl;
  std::cout << "static foreground " << 100.0 * off.staticForeground() << " % -> " << 100.0 * on.staticForeground()
            << " %" << std::endl;
  ASSERT_GT(on.walker_pts["walker_in_front"], 5000u) << "both walkers cross the view during the 20 s";
  ASSERT_GT(on.walker_pts["walker_behind"], 3000u);
  // In front of the bush nothing changes: its points are nearer than the bush's surface.
  EXPECT_GT(on.recall("walker_in_front"), 0.9);
  EXPECT_GE(on.recall("walker_in_front"), off.recall("walker_in_front") - 0.002);
  EXPECT_GE(on.found("walker_in_front"), off.found("walker_in_front") - 0.005);
  // Behind it, what is seen through the bush's gaps may go (the lidar cannot tell it from the ground
  // seen through them), the person above it stays.
  EXPECT_GE(on.found("walker_behind"), off.found("walker_behind") - 0.02);
  EXPECT_GE(on.recall("walker_behind"), off.recall("walker_behind") - 0.03);
  EXPECT_LT(on.staticForeground(), off.staticForeground());
}

// A raised Avia (12 m, tilted 25 deg down, as city_center's) and a porous crown 30 m ahead over flat
// ground: the ground 60-80 m away, seen through the crown's gaps, is hit too rarely around a pore
// return in one frame for the 3 x 3 test and takes minutes to be learnt behind the crown; the
// surface beyond (pore_reach) finds it beside the crown. A vehicle-sized box crossing behind the
// crown at 62 m, from 10 s on, is nearer than that ground and must stay foreground.
std::string crownScene()
{
  return std::string(R"(name: crown_test
sensor: {model: avia, position: [0, 0, 12.0], rpy_deg: [0, 25, 0]}
objects:
  - {name: ground, shape: plane, size: [240, 200], position: [90, 0, 0], reflectivity: 0.12}
  - name: tree
    position: [30, -12, 0]
    reflectivity: 0.25
    parts:
      - {shape: cylinder, radius: 0.25, height: 4.0, offset: [0, 0, 2.0]}
      - shape: ellipsoid
        radii: [2.8, 2.8, 2.4]
        offset: [0, 0, 5.8]
        reflectivity: 0.3
        sway: {amplitude: 0.15, frequency: 0.4, porosity: 0.3, depth: 0.6}
)") +
         walkerYaml("vehicle_behind", 0.6, 0.9, 1.5, 1.6, 8.0, 10, 62, 30, 62, -40);
}

TEST(SegmenterPores, TheGroundSeenThroughAFarCrownStaysBackgroundAVehicleBehindItForeground)
{
  const Simulator sim(parseScene(crownScene(), "crown_test"), ScanSource::fromModel(RosetteModel::avia()),
                      SimulatorOptions());
  SegmenterConfig without;
  without.model.pore_reach = 0;
  PoreRun off = run(sim, without), on = run(sim, SegmenterConfig());
  std::cout << "static points labelled foreground: " << 100.0 * off.staticForeground() << " % without the surface "
            << "beyond, " << 100.0 * on.staticForeground() << " % with it (" << on.static_pts << " points); false "
            << "objects per frame " << off.falseObjectsPerFrame() << " -> " << on.falseObjectsPerFrame()
            << "; the vehicle: recall " << off.recall("vehicle_behind") << " -> " << on.recall("vehicle_behind")
            << " (" << on.walker_pts["vehicle_behind"] << " points), reported in " << off.found("vehicle_behind")
            << " -> " << on.found("vehicle_behind") << " of its frames" << std::endl;
  ASSERT_GT(on.static_pts, 200000u) << "the scene is in view";
  ASSERT_GT(on.walker_pts["vehicle_behind"], 1000u) << "the vehicle crosses the view during the 20 s";
  // Measured: 198 -> 30 static points foreground, 0.1 -> 0 false objects per frame, the vehicle's
  // recall 0.706 -> 0.715 and reported in 0.795 of its frames in both runs.
  ASSERT_GT(off.static_fg, 100u) << "without the surface beyond the crown's gaps give foreground";
  ASSERT_GT(off.falseObjectsPerFrame(), 0.03) << "and false objects";
  EXPECT_LT(on.staticForeground(), 0.5 * off.staticForeground()) << "the surface beyond must do the work";
  EXPECT_LT(on.falseObjectsPerFrame(), 0.5 * off.falseObjectsPerFrame());
  // What is seen of the vehicle through the gaps is nearer than the ground beyond: it stays.
  EXPECT_GE(on.recall("vehicle_behind"), off.recall("vehicle_behind") - 0.01);
  EXPECT_GE(on.found("vehicle_behind"), off.found("vehicle_behind") - 0.01);
}

TEST(SegmenterPores, BadPoreReachIsRefusedWithItsName)
{
  for (double bad : {-1.0, 4097.0, -1e9})
  {
    SegmenterConfig c;
    ASSERT_TRUE(setSegmenterParam(&c, "pore_reach", bad)) << "pore_reach is not a segmenter parameter";
    const std::string e = c.validate();
    EXPECT_NE(e.find("pore_reach"), std::string::npos) << "pore_reach = " << bad << " accepted: '" << e << "'";
    EXPECT_THROW(BackgroundSegmenter(latticePreset("avia"), c), std::invalid_argument) << bad;
  }
  for (double good : {0.0, 1.0, 4096.0})
  {
    SegmenterConfig c;
    ASSERT_TRUE(setSegmenterParam(&c, "pore_reach", good));
    EXPECT_EQ(c.validate(), "") << "pore_reach " << good << " (0: off)";
  }
}

TEST(SegmenterPores, BadPoreRadiusIsRefusedWithItsName)
{
  for (double bad : {-2.0, 6.0, 1000.0, -1e9})
  {
    SegmenterConfig c;
    ASSERT_TRUE(setSegmenterParam(&c, "pore_radius", bad)) << "pore_radius is not a segmenter parameter";
    const std::string e = c.validate();
    EXPECT_NE(e.find("pore_radius"), std::string::npos) << "pore_radius = " << bad << " accepted: '" << e << "'";
    EXPECT_THROW(BackgroundSegmenter(latticePreset("avia"), c), std::invalid_argument) << bad;
  }
  for (double good : {-1.0, 0.0, 5.0})
  {
    SegmenterConfig c;
    ASSERT_TRUE(setSegmenterParam(&c, "pore_radius", good));
    EXPECT_EQ(c.validate(), "") << "pore_radius " << good << " (-1: off)";
  }
}
