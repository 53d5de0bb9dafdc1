// Strong sway (issue 11): a canopy and a hedge swaying 0.6 m at 1 Hz stay background (over 97 % of
// their points, fewer foreground than with the 3 x 3 match alone), and people walking in front of
// and beside them stay foreground. Every figure is compared with the same segmenter without the
// sway match (sway_radius 0) on the same frames, so the tests can fail.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/scan_pattern.h"
#include "livox_surveillance/scene.h"
#include "livox_surveillance/simulator.h"
#include "temp_dir.h"
#include "test_data.h"
#include "sim_helpers.h"

using namespace livox_surveillance;
using livox_surveillance_test::returnsFrame;
using livox_surveillance_test::walkerYaml;

namespace
{
// A wall at 20 m behind a tree (canopy 3-6.6 m high at 12 m) and a hedge at 9 m, both swaying
// 0.6 m at 1 Hz (the issue's strong wind is 0.5 m at about 1 Hz); optionally two people: one
// walks across in front of the hedge and under the canopy, one just behind the hedge, right
// beside the trunk.
std::string swayScene(bool people)
{
  std::string s = R"(name: sway_test
sensor: {model: avia, position: [0, 0, 1.5], rpy_deg: [0, 0, 0]}
objects:
  - {name: ground, shape: plane, size: [60, 30], position: [20, 0, 0], reflectivity: 0.2}
  - {name: wall, shape: box, size: [0.5, 30, 12], position: [20.25, 0, 6], reflectivity: 0.4}
  - name: tree
    position: [12, 1.5, 0]
    reflectivity: 0.25
    parts:
      - {shape: cylinder, radius: 0.18, height: 3.2, offset: [0, 0, 1.6]}
      - shape: ellipsoid
        radii: [2.0, 2.0, 1.8]
        offset: [0, 0, 4.8]
        reflectivity: 0.3
        sway: {amplitude: 0.6, frequency: 1.0, porosity: 0.25, depth: 0.4}
  - name: hedge
    shape: ellipsoid
    radii: [1.2, 1.5, 0.7]
    position: [9, -2.5, 0.6]
    reflectivity: 0.35
    sway: {amplitude: 0.6, frequency: 1.1, porosity: 0.15, depth: 0.25}
)";
  if (people)
    s += walkerYaml("walker_in_front", 0.3, 0.21, 1.5, 1.62, 1.2, 10, 7.2, -6, 7.2, 5) +
         walkerYaml("walker_beside", 0.4, 0.2, 1.55, 1.68, 1, 11, 11.3, 5, 11.3, -6);
  return s;
}

// The simulator of swayScene() (with or without the people), built once and shared by the tests
// (Simulator::simulate() is const: every run casts the same frames).
const Simulator& swaySimulator(bool people)
{
  if (people)
  {
    static const Simulator with(parseScene(swayScene(true), "sway_test"), ScanSource::fromModel(RosetteModel::avia()),
                                SimulatorOptions());
    return with;
  }
  static const Simulator without(parseScene(swayScene(false), "sway_test"), ScanSource::fromModel(RosetteModel::avia()),
                                 SimulatorOptions());
  return without;
}

struct SwayRun
{
  size_t people = 0, people_fg = 0;      // points of the walkers, and of those labelled foreground
  size_t swaying = 0, swaying_fg = 0;    // points of the canopy and the hedge, and of those foreground
  size_t frames = 0, false_objects = 0;  // scored frames; reported objects holding no walker point
  size_t walker_frames = 0, walker_found = 0;  // frames a walker gave >= 20 points; of those, reported as an object
  double falseObjectsPerFrame() const { return frames ? static_cast<double>(false_objects) / frames : 0.0; }
  double walkersFound() const { return walker_frames ? static_cast<double>(walker_found) / walker_frames : 0.0; }
  double recall() const { return people ? static_cast<double>(people_fg) / people : 0.0; }
  double swayForeground() const { return swaying ? static_cast<double>(swaying_fg) / swaying : 1.0; }
};

// 10 s of warm-up with nobody in view (the walkers start at 10 s), then 20 s scored; or the
// frames from @p first_scored to @p frames.
SwayRun run(const Simulator& sim, const SegmenterConfig& cfg, int first_scored = 100, int frames = 300)
{
  std::vector<int> swaying_objects;
  for (size_t k = 0; k < sim.scene().objects.size(); ++k)
    if (sim.scene().objects[k].name == "tree" || sim.scene().objects[k].name == "hedge")
      swaying_objects.push_back(static_cast<int>(k));
  BackgroundSegmenter seg(latticePreset("avia"), cfg);
  PointBuffer frame;
  std::vector<SimPoint> pts, kept;
  SwayRun out;
  const uint64_t per_frame = sim.firstIndexAt(100000000);
  for (int f = 0; f < frames; ++f)
  {
    sim.simulate(f * per_frame, per_frame, &pts);
    returnsFrame(pts, &frame, &kept);
    const SegmentationResult r = seg.segment(frame, static_cast<int64_t>(f) * 100000000, "livox_frame");
    EXPECT_EQ(r.status, SegmentationResult::kOk) << r.message;
    if (f < first_scored)
      continue;
    ++out.frames;
    const std::vector<int32_t>& objects = seg.lastClusters();
    std::vector<uint8_t> real(r.refinement.clusters, 0);
    std::map<uint16_t, std::pair<size_t, bool>> walker;  // instance -> points, in a reported object
    for (size_t i = 0; i < kept.size(); ++i)
    {
      const int32_t o = i < objects.size() ? objects[i] : -1;
      if (kept[i].label)
      {
        if (o >= 0)
          real[o] = 1;
        auto& w = walker[kept[i].instance];
        ++w.first;
        w.second = w.second || o >= 0;
      }
    }
    for (uint8_t x : real)
      out.false_objects += !x;
    for (const auto& kv : walker)
      if (kv.second.first >= 20)
      {
        ++out.walker_frames;
        out.walker_found += kv.second.second;
      }
    for (size_t i = 0; i < kept.size(); ++i)
    {
      if (kept[i].label)
      {
        ++out.people;
        out.people_fg += r.labels[i];
      }
      else if (std::find(swaying_objects.begin(), swaying_objects.end(), kept[i].object) != swaying_objects.end())
      {
        ++out.swaying;
        out.swaying_fg += r.labels[i];
      }
    }
  }
  return out;
}

// One line per configuration of a test: false objects per frame, walkers' frames reported, recall.
void printRuns(const std::vector<std::pair<const char*, const SwayRun*>>& runs)
{
  for (const auto& r : runs)
    std::cout << r.first << ": " << r.second->falseObjectsPerFrame() << " false objects per frame, walkers reported in "
              << r.second->walkersFound() << " of their frames, recall " << r.second->recall() << std::endl;
}

// A foliage rule must not lose people: @p r finds the walkers in no fewer of their frames, and
// labels no fewer of their points foreground, than @p base does, within @p slack.
void expectWalkersKept(const SwayRun& base, const SwayRun& r, double slack)
{
  EXPECT_GE(r.walkersFound(), base.walkersFound() - slack);
  EXPECT_GE(r.recall(), base.recall() - slack);
}

// The walkers a run of the defaults reports (or of the defaults less the rules a test switches
// off in all its runs), against the figure measured when the rules landed. Each rule test compares
// with its own rule switched off, so a change that costs every run alike (a bar lowered for all
// the rules: sway_recur_weight 0.15 cost 0.4-0.8 % of the walkers' frames in every window, which
// no rule test's slack caught, docs/strong_sway.md) is caught only against an absolute figure.
// The runs are deterministic (seeded simulator, one thread); the floor is the measured figure
// less 0.003, a few walker frames.
void expectWalkersAtLeast(const SwayRun& r, double measured)
{
  EXPECT_GE(r.walkersFound(), measured - 0.003)
      << "the walkers are reported in fewer of their frames than when the rules were measured (the right-hand "
         "figure plus 0.003)";
}

// The sway scene after two minutes (frames 1200-1500) without the recurring surfaces and the
// leaving-foliage hold: the baseline of the three tests of what a settled canopy leaves (foliage
// places, recurring surfaces, the hold), run once for all three.
const SwayRun& settledWithoutRecurringOrHold()
{
  static const SwayRun r = [] {
    SegmenterConfig c;
    c.model.sway_recur_weight = 0.0;
    c.model.sway_hold_growth = 0.0;
    return run(swaySimulator(true), c, 1200, 1500);
  }();
  return r;
}

SegmenterConfig withoutSwayMatch()
{
  SegmenterConfig c;
  c.model.sway_radius = 0;
  return c;
}
}  // namespace

TEST(SegmenterSway, StronglySwayingCanopyAndHedgeStayBackground)
{
  const Simulator& sim = swaySimulator(false);
  const SwayRun off = run(sim, withoutSwayMatch()), on = run(sim, SegmenterConfig());
  std::cout << "canopy and hedge points labelled foreground: " << 100.0 * off.swayForeground()
            << " % with the 3 x 3 match only, " << 100.0 * on.swayForeground() << " % with the sway match ("
            << on.swaying << " points)" << std::endl;
  ASSERT_GT(on.swaying, 20000u) << "the canopy and the hedge are in view";
  EXPECT_EQ(on.people, 0u);
  // Measured (15 December 2026, ad9e62c; earlier rounds: docs/strong_sway.md, git history):
  // 2.17 % -> 0 % of the canopy's and the hedge's points foreground: the foliage test drops every
  // fragment the per-point match leaves where the canopy swings along the line of sight (README
  // "Strong sway"). The per-point match alone, before object confirmation and the foliage test,
  // took 2.80 % to 2.44 %.
  EXPECT_LT(on.swayForeground(), 0.03);
  EXPECT_LT(on.swayForeground(), 0.95 * off.swayForeground()) << "the sway match must do some of the work";
}

TEST(SegmenterSway, PeopleWalkingInFrontOfAndBesideSwayingFoliageStayForeground)
{
  const Simulator& sim = swaySimulator(true);
  const SwayRun off = run(sim, withoutSwayMatch()), on = run(sim, SegmenterConfig());
  std::cout << "walkers' recall: " << off.recall() << " with the 3 x 3 match only, " << on.recall()
            << " with the sway match (" << on.people << " points); canopy and hedge foreground "
            << 100.0 * off.swayForeground() << " % -> " << 100.0 * on.swayForeground() << " %" << std::endl;
  ASSERT_GT(on.people, 5000u) << "both walkers cross the view during the 20 s";
  EXPECT_GT(on.recall(), 0.9);
  EXPECT_GT(on.recall(), off.recall() - 0.02) << "the sway match must not eat the people near the foliage";
  EXPECT_LT(on.swayForeground(), 0.95 * off.swayForeground());
}

TEST(SegmenterSway, FoliageObjectsAreNotReportedAndWalkersBesideThemAre)
{
  // The per-object test (sway_object_share): an object most of whose points lie where the moving
  // foliage reaches is not reported; the walkers in front of the hedge and beside the trunk are.
  // With the defaults (objects followed one to one for 10 frames are judged only when their
  // track's recent frames were mostly near the foliage) and judging every object by this frame
  // alone (sway_object_hits 0), which costs the walkers: the reason for the exemption.
  const Simulator& sim = swaySimulator(true);
  SegmenterConfig per_point_only, every_object;
  per_point_only.model.sway_object_share = 1.0;
  every_object.model.sway_object_hits = 0;
  const SwayRun off = run(sim, per_point_only), all = run(sim, every_object), def = run(sim, SegmenterConfig());
  printRuns({{"without the per-object test", &off}, {"judging every object", &all}, {"the defaults", &def}});
  ASSERT_GT(def.walker_frames, 200u);
  // Measured (15 December 2026, ad9e62c; earlier rounds: docs/strong_sway.md, git history):
  // 1.92 false objects per frame without the per-object test, 0 with the defaults and 0 judging
  // every object; walkers reported in 0.965, 0.962 and 0.897 of their frames, recall 0.942, 0.942
  // and 0.892.
  EXPECT_LT(def.falseObjectsPerFrame(), 0.15 * off.falseObjectsPerFrame());
  EXPECT_LT(all.falseObjectsPerFrame(), 0.7 * off.falseObjectsPerFrame());
  expectWalkersAtLeast(def, 0.96196);
  EXPECT_GE(def.walkersFound(), off.walkersFound() - 0.005) << "followed walkers are judged by their own track";
  EXPECT_GE(def.recall(), off.recall() - 0.005);
  EXPECT_GT(def.walkersFound(), all.walkersFound()) << "judging every object by one frame costs walkers";
}

TEST(SegmenterSway, RecurringFoliageFragmentsAreNotReportedAndWalkersStillAre)
{
  // Recurring foliage (sway_flicker_*): the fragments the hedge at 9 m leaves in a 0.6 m swing
  // (the swing spans ~30 pixels there, far more than the foliage test's window) come back at the
  // same place swing after swing, each followed for a few frames; a short track there that is
  // partly near the swaying surface is foliage too. Partly near includes more than half of the
  // points near in the wider window (sway_flicker_radius 16 px): what the hedge leaves at the end
  // of its swing lies beyond sway_radius's 6 px from any pixel whose record shows motion. The
  // walkers, followed from frame to frame, are still reported.
  // The pore returns against the surface beyond (pore_reach) excuse what the swing reveals behind
  // the hedge and leave this scene no false object at all, with or without the recurring-foliage
  // test; the mechanism itself is measured with them off in its three runs, the defaults after.
  const Simulator& sim = swaySimulator(true);
  SegmenterConfig no_beyond;
  no_beyond.model.pore_reach = 0;
  SegmenterConfig no_flicker = no_beyond, narrow = no_beyond;
  no_flicker.model.sway_flicker_time = 0.0;
  narrow.model.sway_flicker_radius = 0;
  const SwayRun off = run(sim, no_flicker), near = run(sim, narrow), def = run(sim, no_beyond),
                all = run(sim, SegmenterConfig());
  printRuns({{"without the recurring-foliage test (pore_reach 0 in these three)", &off},
             {"with it in the narrow window only", &near},
             {"with the wider one", &def},
             {"the defaults (with the surface beyond)", &all}});
  ASSERT_GT(def.walker_frames, 200u);
  // Measured (15 December 2026, with the swing tips from a component's third match; earlier
  // rounds: docs/strong_sway.md, git history): 0.055 -> 0.010 (narrow window only) -> 0.005 false
  // objects per frame (11 -> 2 -> 1 in 200 frames; 12 in the first run while the swing tips took a
  // component from its first match), walkers reported in 0.962 of their frames and recall 0.940 in
  // all three; the defaults 0 false objects, walkers 0.962, recall 0.942.
  EXPECT_LT(near.falseObjectsPerFrame(), 0.85 * off.falseObjectsPerFrame());
  EXPECT_LT(def.falseObjectsPerFrame(), 0.9 * near.falseObjectsPerFrame()) << "the wider window must do some of the work";
  EXPECT_LE(all.falseObjectsPerFrame(), def.falseObjectsPerFrame());
  for (const SwayRun* r : {&near, &def, &all})
    expectWalkersKept(off, *r, 0.005);
}

TEST(SegmenterSway, FoliagePlacesCatchWhatASettledCanopyLeavesAndWalkersStillAreFound)
{
  // Foliage places (sway_place_time, off by default): once the model has settled (two minutes
  // here, about three times its 43 s time constant), the canopy's and the hedge's fragments come
  // back where earlier ones were dropped as foliage; a point there (within the neighbourhood, at a
  // range within sway_reach, recorded 1 to 10 s before) counts as near swaying foliage. The
  // walkers, who cross the same places every few seconds, are still reported.
  // Both runs without the recurring surfaces (on by default), which catch much of the same, and
  // without the leaving-foliage hold (sway_hold_growth, on by default), which here catches the
  // fragments the places catch (with it in both runs, when the hold came: 0.027 either way, 8 in
  // 300 frames).
  SegmenterConfig places;
  places.model.sway_recur_weight = 0.0;
  places.model.sway_hold_growth = 0.0;
  places.model.sway_place_time = 10.0;
  const SwayRun& off = settledWithoutRecurringOrHold();
  const SwayRun on = run(swaySimulator(true), places, 1200, 1500);
  printRuns({{"without foliage places", &off}, {"with them (10 s)", &on}});
  ASSERT_GT(on.walker_frames, 200u);
  // Measured (15 December 2026, ad9e62c; earlier rounds: docs/strong_sway.md, git history):
  // 0.027 -> 0.017 false objects per frame (8 -> 5 in 300 frames), walkers reported in 0.956 ->
  // 0.952 of their frames, recall 0.925 -> 0.922. With the track centres (15 December,
  // docs/strong_sway.md "Track centres"): 0.003 -> 0 (1 -> 0), 0.995 in both, recall 0.954.
  EXPECT_LT(on.falseObjectsPerFrame(), 0.85 * off.falseObjectsPerFrame()) << "the foliage places must do some of the work";
  expectWalkersKept(off, on, 0.01);
}

TEST(SegmenterSway, RecurringSurfacesCatchWhatASettledCanopyLeavesAndWalkersStillAreFound)
{
  // Recurring surfaces (sway_recur_weight, on by default): once the model has settled, what the
  // canopy and the hedge cover only at the ends of their swing is a weaker component of their
  // pixels, in front of the compact wall or ground that is their sole background, and it comes
  // and goes with every swing; a young object near one is foliage, and so is an object of a track
  // followed 10 frames or more (sway_recur_track_share 0.5: such as a fragment that took over a
  // walker's track, whose history is a walker's) more than half of whose points lie near one. The
  // walkers, who cross the same pixels every few seconds but never stay, are still reported.
  // All without the leaving-foliage hold (sway_hold_growth, on by default), which here catches
  // what the young tracks' test catches (with it, when the hold came: 0.027 -> 0.027 -> 0).
  // The three runs that measure the rule associate tracks from the last box centre
  // (track_smoothing 1, the association the rule was made with): from the smoothed track centres
  // (the default) no fragment takes over a walker's track in this window, the young tracks' test
  // leaves nothing to catch, and the fourth run checks that the walkers are kept there.
  const Simulator& sim = swaySimulator(true);
  SegmenterConfig without, young_only, both;
  both.model.sway_hold_growth = 0.0;
  both.refinement.track_smoothing = 1.0;
  young_only = both;
  young_only.model.sway_recur_track_share = 1.0;
  without = both;
  without.model.sway_recur_weight = 0.0;
  SegmenterConfig centres = both;
  centres.refinement.track_smoothing = SegmenterConfig().refinement.track_smoothing;
  const SwayRun off = run(sim, without, 1200, 1500), young = run(sim, young_only, 1200, 1500),
                with = run(sim, both, 1200, 1500), smoothed = run(sim, centres, 1200, 1500);
  printRuns({{"without recurring surfaces (track_smoothing 1 in these three)", &off},
             {"for young tracks only", &young},
             {"for followed tracks too", &with},
             {"the defaults' smoothed track centres (the hold off)", &smoothed}});
  ASSERT_GT(with.walker_frames, 200u);
  // Measured (15 December 2026, with the swing tips from a component's third match; earlier
  // rounds: docs/strong_sway.md, git history): 0.027 -> 0.017 -> 0 false objects per frame (8 -> 5
  // -> 0 in 300 frames), walkers reported in 0.956 -> 0.952 -> 0.951 of their frames, recall 0.925
  // -> 0.922 -> 0.922 (0.951 and 0.949, recall 0.920 and 0.919, while the swing tips took a
  // component from its first match; 0.952 and 0.922 in both before the swing tips). With the track
  // centres (15 December, docs/strong_sway.md "Track centres"): 0 false objects per frame, walkers
  // reported in 0.991 of their frames, recall 0.953 (0.003, 0.995 and 0.954 without the recurring
  // surfaces). With the handovers from a person near foliage (15 December, docs/strong_sway.md
  // "Handovers from a person near foliage"), at track_smoothing 1: 0.023 -> 0.013 -> 0 (7 -> 4 ->
  // 0), the walkers and the defaults' figures the same.
  EXPECT_LT(young.falseObjectsPerFrame(), 0.85 * off.falseObjectsPerFrame())
      << "the recurring surfaces must do some of the work";
  EXPECT_LT(with.falseObjectsPerFrame(), 0.85 * young.falseObjectsPerFrame())
      << "judging followed tracks by their recurring points must do some of the work";
  for (const SwayRun* r : {&young, &with})
    expectWalkersKept(off, *r, 0.01);
  expectWalkersAtLeast(with, 0.95070);
  EXPECT_LE(smoothed.falseObjectsPerFrame(), with.falseObjectsPerFrame());
  expectWalkersAtLeast(smoothed, 0.99120);
}

TEST(SegmenterSway, LeavingFoliageHoldsWhatASettledCanopyLeavesAndWalkersStillAreFound)
{
  // The leaving-foliage hold (sway_hold_growth 1, on by default): a young track never reported
  // before, near a swaying surface or dropped as foliage in an earlier frame, stays foliage for
  // the first frame every foliage test passes it while it does not grow; a canopy's fragment
  // leaving the sway record's reach ends a frame later, a walker stepping out of foliage grows.
  // Both runs without the recurring surfaces (on by default), which in this scene catch the rest.
  SegmenterConfig hold;
  hold.model.sway_recur_weight = 0.0;
  const SwayRun& without = settledWithoutRecurringOrHold();
  const SwayRun with = run(swaySimulator(true), hold, 1200, 1500);
  printRuns({{"without the hold", &without}, {"with it (the default)", &with}});
  ASSERT_GT(with.walker_frames, 200u);
  // Measured (15 December 2026, ad9e62c; earlier rounds: docs/strong_sway.md, git history):
  // 0.027 -> 0.020 false objects per frame (8 -> 6 in 300 frames), walkers reported in 0.956 ->
  // 0.952 of their frames, recall 0.925 -> 0.923. With the track centres (15 December,
  // docs/strong_sway.md "Track centres"): 0.003 -> 0 (1 -> 0), 0.995 -> 0.993, 0.954 -> 0.953.
  EXPECT_LT(with.falseObjectsPerFrame(), 0.85 * without.falseObjectsPerFrame()) << "the hold must do some of the work";
  expectWalkersKept(without, with, 0.01);
}

// A shipped scene (the courtyard unless said) in a strong wind (0.5 m at 1 Hz), cast from the
// official Avia pattern.
Simulator windyScene(uint64_t seed, const std::string& name = "courtyard")
{
  Scene scene = loadScene(std::string(LIVOX_PACKAGE_DIR) + "/scenes/" + name + ".yaml");
  scene.weather.wind.amplitude = 0.5;
  scene.weather.wind.frequency = 1.0;
  using livox_surveillance_test::dataFile;
  ScanSource scan = ScanSource::fromTable(
      loadScanPattern({dataFile("scan_patterns/avia_part1of2.npy"), dataFile("scan_patterns/avia_part2of2.npy")},
                      sensorPointRate(scene.sensor)),
      sensorBeams(scene.sensor));
  SimulatorOptions options;
  options.seed = seed;
  return Simulator(std::move(scene), std::move(scan), options);
}

// One rule on the settled windy courtyard (or @p scene) of @p seed, scored from frame @p first
// (100 s) to @p end (220 s): the defaults against @p off (the rule switched off), named @p rule.
// The walkers' bars are expectWalkersKept()'s ("walkers": every true object). Returns the run
// with the rule (@p on).
SwayRun expectRuleHelpsInWind(uint64_t seed, const SegmenterConfig& off, const std::string& rule, int first = 1000,
                              int end = 2200, const std::string& scene = "courtyard",
                              const SegmenterConfig& on = SegmenterConfig())
{
  const Simulator sim = windyScene(seed, scene);
  const SwayRun without = run(sim, off, first, end), with = run(sim, on, first, end);
  const std::string name = "without " + rule;
  printRuns({{name.c_str(), &without}, {"with it", &with}});
  EXPECT_GT(with.walker_frames, static_cast<size_t>(end - first) * 5 / 6);
  EXPECT_LT(with.falseObjectsPerFrame(), 0.85 * without.falseObjectsPerFrame()) << rule << " must do some of the work";
  expectWalkersKept(without, with, 0.005);
  return with;
}

TEST(SegmenterSway, RecurringSurfacesWhereFoliageKeepsEndingCatchTheBushBeforeTheCar)
{
  // Recurring surfaces where foliage keeps ending (sway_recur_flicker_share 0.2): the shipped
  // courtyard in a strong wind (0.5 m at 1 Hz, seed 7, the official Avia pattern), settled. Its
  // bush at 10 m swings over the car parked 0.65 m behind it and leaves fragments that take in the
  // car's points, where short foliage tracks keep ending; a sixth to a half of their points lie
  // near the bush's recurring surface, few near its swaying surface, so the recurring-foliage test
  // (partly near) did not judge them. Scored from 100 s to 220 s, against the rule switched off.
  // Measured (15 December 2026, ad9e62c; earlier rounds: docs/strong_sway.md, git history):
  // 0.0017 -> 0 false objects per frame (2 -> 0 in 1,200 frames), walkers reported in 0.983 of
  // their frames and recall 0.947 in both runs (0.98292 and 0.94651).
  // Both runs without the swing tips learnt from drops (sway_drop_recur_share, on by default),
  // which in this window take the bush's fragments themselves (0 false objects with the rule and
  // without it, 15 December).
  SegmenterConfig on, off;
  on.model.sway_drop_recur_share = 1.0;
  off.model = on.model;
  off.model.sway_recur_flicker_share = 1.0;
  expectRuleHelpsInWind(7, off, "the rule", 1000, 2200, "courtyard", on);
}

TEST(SegmenterSway, LeavingFoliageHoldsWhatTheRecurringSurfacesDroppedOfTheBush)
{
  // Leaving foliage, whatever dropped it (sway_hold_growth 1): the shipped windy courtyard of seed
  // 23, settled, where the bush at 10 m leaves fragments, where foliage tracks keep ending, that
  // the recurring-surface tests drop frame after frame and that are reported, shrinking, in the
  // one frame they pass every test, often their track's last. Scored from 100 s to 220 s, against
  // the hold switched off.
  // Measured (15 December 2026, with the swing tips; earlier rounds: docs/strong_sway.md, git history):
  // 0.0025 -> 0 false objects per frame (3 -> 0 in 1,200 frames; 7 -> 0 before the swing tips),
  // walkers reported in 0.982 of their frames and recall 0.946 in both runs (0.98209 -> 0.98192,
  // 0.94629 -> 0.94617).
  SegmenterConfig off;
  off.model.sway_hold_growth = 0.0;
  // With the track centres (docs/strong_sway.md "Track centres"): 0.0017 -> 0 (2 -> 0), 0.98277 ->
  // 0.98260, recall 0.94651 -> 0.94638.
  expectWalkersAtLeast(expectRuleHelpsInWind(23, off, "the hold"), 0.98260);
}

TEST(SegmenterSway, SplitsFromFoliageWhereFoliageKeepsEndingCatchTheCrownsFarSwing)
{
  // Split from foliage where foliage keeps ending (sway_split_flicker_share 0.8): the shipped
  // windy courtyard of seed 1, settled, where the crown at 35 m keeps one track alive for minutes
  // and, at the far end of its swing, a fragment splits off it beside where its short tracks keep
  // ending, not near a swaying surface in its first frame, and is reported in that frame. Scored
  // from 100 s to 220 s, against the rule switched off.
  // Measured (15 December 2026, ad9e62c; earlier rounds: docs/strong_sway.md, git history):
  // 0.0008 -> 0 false objects per frame (1 -> 0 in 1,200 frames), walkers reported in 0.984 of
  // their frames and recall 0.946 in both runs (0.98361 either way, 0.94563 -> 0.94556).
  // Both runs without the swing tips learnt from drops (sway_drop_recur_share, on by default),
  // which in this window take the fragment themselves (0 false objects with the rule and without
  // it, 15 December).
  SegmenterConfig on, off;
  on.model.sway_drop_recur_share = 1.0;
  off.model = on.model;
  off.model.sway_split_flicker_share = 1.0;
  expectRuleHelpsInWind(1, off, "the rule", 1000, 2200, "courtyard", on);
}

TEST(SegmenterSway, LeavingFoliageWhereFoliageKeepsEndingHoldsTheBushsUnconfirmedFragments)
{
  // Leaving foliage where foliage keeps ending (sway_hold_flicker_count 3): the shipped windy
  // courtyard of seed 42, settled, where the bush at 10 m leaves fragments, where its short
  // foliage tracks keep ending, that are new in their first frame (nothing earlier in their gate:
  // unconfirmed) and not near a swaying surface, and that shrink in their second and are reported
  // there. Scored from 100 s to 220 s, against the rule switched off.
  // Measured (15 December 2026, ad9e62c; earlier rounds: docs/strong_sway.md, git history):
  // 0.0017 -> 0.0008 false objects per frame (2 -> 1 in 1,200 frames), walkers reported in 0.981
  // of their frames and recall 0.947 in both runs (0.98070 and 0.94664 either way).
  // Both runs without the swing tips learnt from drops (sway_drop_recur_share, on by default),
  // which in this window take one of the two fragments themselves and leave the rule nothing (1
  // false object with the rule and without it, 15 December).
  SegmenterConfig on, off;
  on.model.sway_drop_recur_share = 1.0;
  off.model = on.model;
  off.model.sway_hold_flicker_count = 0;
  expectRuleHelpsInWind(42, off, "the rule", 1000, 2200, "courtyard", on);
}

TEST(SegmenterSway, NewBesideAPersonTheCrownsFragmentsWaitForTheirSecondFrame)
{
  // New beside a person (sway_beside_width 1.5 m): the shipped windy courtyard of seed 7, where
  // people walk under the crowns at 25-35 m. A crown's fragment of a few points that shows beside a
  // person, where short foliage tracks keep ending, lies in the wide gate of the person's chain
  // and was confirmed by it in its first frame, though the person's own object continued that
  // chain; now it waits for its own second frame, which a fragment seldom has.
  // Scored from 30 s to 60 s (where seed 7's five-minute run has the one such fragment the rule
  // takes, at 47.1 s), against the rule switched off.
  // Measured (15 December 2026, with the swing tips from a component's third match; earlier
  // rounds: docs/strong_sway.md, git history): 0.0033 -> 0 false objects per frame (1 -> 0 in 300
  // frames), walkers reported in 0.963 of their frames in both runs (0.96299), recall 0.93745 ->
  // 0.93735 (0.93741 -> 0.93732 while the swing tips took a component from its first match).
  SegmenterConfig off;
  off.model.sway_beside_width = 0.0;
  expectWalkersAtLeast(expectRuleHelpsInWind(7, off, "the rule", 300, 600), 0.96299);
}

TEST(SegmenterSway, SwingTipsLearntFromDropsCatchTheStreetsNearFoliage)
{
  // Swing tips learnt from drops (sway_drop_recur_share 0.5): the shipped street in a strong wind,
  // seed 23. Its planter 5-6 m from the sensor swings 0.5 m, up to 7 degrees, and the pixels it
  // covers only at the far end of the swing see its leaves as foreground, never as background:
  // their sway record never showed motion, and the wide match never covered them. The dropped
  // foliage objects' points there, on a component that comes and goes with the swing, now count
  // as wanders of their pixel's surface. Scored from 30 s to 120 s, against the rule switched off.
  // Measured (15 December 2026, a component counted from its third match): 0.0022 -> 0 false
  // objects per frame (2 -> 0 in 900 frames), true objects of at least 20 points reported in 0.934
  // -> 0.932 of their frames, recall 0.7555 -> 0.7554 (the street's parked and waiting vehicles,
  // absorbed by design, hold it down; from the first match: 0.931, 0.7553). With the track centres
  // (15 December, docs/strong_sway.md "Track centres"): 0.0011 -> 0 (1 -> 0), 0.94689 -> 0.94473,
  // recall 0.7564 -> 0.7563.
  SegmenterConfig off;
  off.model.sway_drop_recur_share = 1.0;
  expectWalkersAtLeast(expectRuleHelpsInWind(23, off, "the swing tips", 300, 1200, "street"), 0.94473);
}

TEST(SegmenterSway, FoliagePlacesSurviveABackwardTimeJump)
{
  // The places are stamped with the model clock, which a backward jump (a looped bag) does not
  // take back (BackgroundModel::advanceClock()): with them on, every frame after a jump of 25 s is
  // still labelled, the jump is reported and the foliage tests go on dropping the canopy's fragments.
  const Simulator& sim = swaySimulator(true);
  SegmenterConfig places;
  places.model.sway_place_time = 10.0;
  BackgroundSegmenter seg(latticePreset("avia"), places);
  const uint64_t per_frame = sim.firstIndexAt(100000000);
  PointBuffer frame;
  std::vector<SimPoint> pts, kept;
  size_t dropped_before = 0, dropped_after = 0;
  for (int f = 0; f < 300; ++f)
  {
    sim.simulate(f * per_frame, per_frame, &pts);
    returnsFrame(pts, &frame, &kept);
    const int64_t stamp = static_cast<int64_t>(f < 250 ? f : f - 250) * 100000000;  // back to 0 s at frame 250
    const SegmentationResult r = seg.segment(frame, stamp, "livox_frame");
    EXPECT_EQ(r.status, SegmentationResult::kOk) << r.message;
    if (f == 250)
    {
      EXPECT_NE(r.message.find("time jumped back"), std::string::npos) << r.message;
    }
    (f < 250 ? dropped_before : dropped_after) += r.refinement.sway_objects;
  }
  EXPECT_GT(dropped_before, 0u);
  EXPECT_GT(dropped_after, 0u) << "the foliage tests go on after the jump";
}

TEST(SegmenterSway, APersonStandingInFrontOfTheSwayingHedgeIsReportedStandingAndWalkingOff)
{
  // A person walks in from outside the view (from 4.2 s), stands in front of the hedge (0.4 m
  // before its surface, within its lateral swing) from 10 to 12 s, then walks off at 1.2 m/s: its
  // track is established and its recent frames are not mostly near the foliage, so it is reported
  // while it stands (as without the foliage test: measured 20 of 20 frames; standing still does
  // not make a person foliage), within 3 frames of starting to walk and in nearly every frame while
  // it walks.
  std::string scene = swayScene(false);
  scene += R"(  - name: stander
    dynamic: true
    reflectivity: 0.3
    parts:
      - {shape: cylinder, radius: 0.21, height: 1.5, offset: [0, 0, 0.75]}
      - {shape: sphere, radius: 0.11, offset: [0, 0, 1.62], reflectivity: 0.15}
    path:
      speed: 1.2
      loop: false
      start_time: 4.185
      waypoints:
        - {position: [6.0, 6.0, 0]}
        - {position: [7.4, -2.2, 0], pause: 2.0}
        - {position: [8.2, 5.0, 0]}
)";
  const Simulator sim(parseScene(scene, "sway_test"), ScanSource::fromModel(RosetteModel::avia()), SimulatorOptions());
  struct Watch
  {
    int standing = 0, standing_found = 0, walking = 0, walking_found = 0, first_found = -1;
  };
  auto watch = [&](const SegmenterConfig& cfg) {
  Watch out;
  int& standing = out.standing; int& standing_found = out.standing_found; int& walking = out.walking;
  int& walking_found = out.walking_found; int& first_found = out.first_found;
  BackgroundSegmenter seg(latticePreset("avia"), cfg);
  PointBuffer frame;
  std::vector<SimPoint> pts, kept;
  const uint64_t per_frame = sim.firstIndexAt(100000000);
  for (int f = 0; f < 170; ++f)  // to 17 s: it walks 4.4 m in 3.7 s, then stands at the end
  {
    sim.simulate(f * per_frame, per_frame, &pts);
    returnsFrame(pts, &frame, &kept);
    const SegmentationResult r = seg.segment(frame, static_cast<int64_t>(f) * 100000000, "livox_frame");
    EXPECT_EQ(r.status, SegmentationResult::kOk) << r.message;
    if (f < 100)
      continue;
    const std::vector<int32_t>& objects = seg.lastClusters();
    size_t points = 0;
    bool found = false;
    for (size_t i = 0; i < kept.size(); ++i)
      if (kept[i].label)
      {
        ++points;
        found = found || (i < objects.size() && objects[i] >= 0);
      }
    if (points < 20)
      continue;
    if (f < 120)
    {
      ++standing;
      standing_found += found;
    }
    else if (f < 157)
    {
      ++walking;
      walking_found += found;
      if (found && first_found < 0)
        first_found = f - 120;
    }
  }
  return out;
  };
  SegmenterConfig no_foliage_test;
  no_foliage_test.model.sway_object_share = 1.0;
  const Watch off = watch(no_foliage_test), on = watch(SegmenterConfig());
  const int standing = on.standing, standing_found = on.standing_found, walking = on.walking,
            walking_found = on.walking_found, first_found = on.first_found;
  std::cout << "without the foliage test: reported in " << off.standing_found << " of " << off.standing
            << " frames standing, " << off.walking_found << " of " << off.walking << " walking" << std::endl;
  std::cout << "person in front of the hedge reported in " << standing_found << " of " << standing
            << " frames standing, " << walking_found << " of " << walking << " walking, first at frame "
            << first_found << " of its walk" << std::endl;
  ASSERT_GT(walking, 30);
  ASSERT_GT(standing, 15);
  EXPECT_GE(standing_found, off.standing_found - 1) << "standing still must not make a person foliage";
  EXPECT_GE(first_found, 0);
  EXPECT_LE(first_found, 3);
  EXPECT_GE(walking_found, walking - 3);
}

TEST(SegmenterSway, BadSwayParametersAreRefusedWithTheirName)
{
  const struct
  {
    const char* name;
    double value;
  } bad[] = {{"sway_radius", -1}, {"sway_radius", 33}, {"sway_reach", -0.1}, {"sway_reach", NAN},
             {"sway_reach", INFINITY}, {"sway_hops", 1.5}, {"sway_hops", NAN}, {"sway_object_share", -0.1},
             {"sway_object_share", 1.5}, {"sway_object_share", NAN}, {"sway_object_hits", -1}, {"sway_object_hits", 100001},
             {"sway_object_memory", -1}, {"sway_object_memory", 100001}, {"sway_object_memory", NAN},
             {"sway_object_hops", 0}, {"sway_object_hops", -0.5}, {"sway_object_hops", 1.5}, {"sway_object_hops", NAN},
             {"sway_flicker_time", -1}, {"sway_flicker_time", 601}, {"sway_flicker_time", NAN},
             {"sway_flicker_time", INFINITY}, {"sway_flicker_count", 0}, {"sway_flicker_count", 10001},
             {"sway_flicker_count", NAN}, {"sway_flicker_share", -0.1}, {"sway_flicker_share", 1.5},
             {"sway_flicker_share", NAN}, {"sway_flicker_radius", -1}, {"sway_flicker_radius", 65},
             {"sway_flicker_radius", NAN}, {"sway_place_time", -1}, {"sway_place_time", 3601},
             {"sway_place_time", NAN}, {"sway_place_time", INFINITY}, {"sway_recur_weight", -0.1},
             {"sway_recur_weight", 1.5}, {"sway_recur_weight", NAN}, {"sway_recur_weight", INFINITY},
             {"sway_recur_share", -0.1}, {"sway_recur_share", 1.5}, {"sway_recur_share", NAN},
             {"sway_recur_track_share", -0.1}, {"sway_recur_track_share", 1.5}, {"sway_recur_track_share", NAN},
             {"sway_handover_gap", -0.5}, {"sway_handover_gap", 101}, {"sway_handover_gap", NAN},
             {"sway_handover_gap", INFINITY}, {"sway_handover_shrink", -0.1}, {"sway_handover_shrink", 1.5},
             {"sway_handover_shrink", NAN}, {"sway_handover_shrink", INFINITY}, {"sway_handover_width", -1},
             {"sway_handover_width", 101}, {"sway_handover_width", NAN}, {"sway_handover_width", INFINITY},
             {"sway_hold_growth", -0.5}, {"sway_hold_growth", 101}, {"sway_hold_growth", NAN},
             {"sway_hold_growth", INFINITY}, {"sway_recur_flicker_share", -0.1}, {"sway_recur_flicker_share", 1.5},
             {"sway_recur_flicker_share", NAN}, {"sway_split_flicker_share", -0.1},
             {"sway_split_flicker_share", 1.5}, {"sway_split_flicker_share", NAN}, {"sway_hold_flicker_count", -1},
             {"sway_hold_flicker_count", 10001}, {"sway_hold_flicker_count", NAN}, {"sway_beside_width", -0.5},
             {"sway_beside_width", 101}, {"sway_beside_width", NAN}, {"sway_beside_width", INFINITY},
             {"sway_drop_recur_share", -0.1}, {"sway_drop_recur_share", 1.5}, {"sway_drop_recur_share", NAN}};
  for (const auto& b : bad)
  {
    SegmenterConfig c;
    ASSERT_TRUE(setSegmenterParam(&c, b.name, b.value)) << b.name << " is not a segmenter parameter";
    const std::string e = c.validate();
    EXPECT_NE(e.find(b.name), std::string::npos) << b.name << " = " << b.value << " accepted: '" << e << "'";
    EXPECT_THROW(BackgroundSegmenter(latticePreset("avia"), c), std::invalid_argument) << b.name;
  }
  const struct
  {
    const char* name;
    double value;
    const char* why;
  } good[] = {{"sway_radius", 0, "sway_radius 0 switches the wide match off"},
              {"sway_flicker_radius", 0, "sway_flicker_radius 0: the narrow window only"},
              {"sway_place_time", 3600, "sway_place_time up to an hour is accepted"},
              {"sway_recur_weight", 0, "sway_recur_weight 0 switches the recurring-surface test off"},
              {"sway_recur_track_share", 1, "sway_recur_track_share 1 judges young tracks only"},
              {"sway_handover_gap", 0, "sway_handover_gap 0 switches the track-handover test off"},
              {"sway_handover_shrink", 0, "sway_handover_shrink 0 switches the size test off"},
              {"sway_handover_shrink", 1, "sway_handover_shrink 1: any smaller near object starts its own track"},
              {"sway_hold_growth", 0, "sway_hold_growth 0 switches the leaving-foliage hold off"},
              {"sway_recur_flicker_share", 1, "sway_recur_flicker_share 1 switches the rule off"},
              {"sway_split_flicker_share", 1, "sway_split_flicker_share 1 switches the rule off"},
              {"sway_split_flicker_share", 0, "sway_split_flicker_share 0: any share where foliage keeps ending"},
              {"sway_hold_flicker_count", 0, "sway_hold_flicker_count 0: the hold where foliage keeps ending off"},
              {"sway_hold_flicker_count", 1, "sway_hold_flicker_count 1: where any short foliage track ended"},
              {"sway_beside_width", 0, "sway_beside_width 0: new beside a person off"},
              {"sway_beside_width", 100, "sway_beside_width 100: beside any object"},
              {"sway_drop_recur_share", 1, "sway_drop_recur_share 1 switches the swing tips off"},
              {"sway_drop_recur_share", 0, "sway_drop_recur_share 0: any recurrence"},
              {"sway_hold_growth", 2.5, "sway_hold_growth 2.5 holds objects up to 2.5 times their previous size"}};
  for (const auto& g : good)
  {
    SegmenterConfig c;
    ASSERT_TRUE(setSegmenterParam(&c, g.name, g.value)) << g.name;
    EXPECT_EQ(c.validate(), "") << g.why;
  }
}

TEST(SegmenterSway, SwayRecordIsLearntOnlyFromBackgroundAndSurvivesSaveAndLoad)
{
  // One pixel's background hops to a neighbour half of the time; foreground points teach nothing.
  BackgroundModel m(makeLattice("tiny", 10.0, 10.0, 10, 10), BackgroundModelConfig());
  const float wall = 10.f;
  double t = 0.0;
  for (int f = 0; f < 50; ++f, t += 0.1)
  {
    m.advanceClock(t);
    m.update(5, &wall, 1);
  }
  const uint8_t own = BackgroundModel::kOwnPixel, elsewhere = BackgroundModel::kElsewhere,
                fg = BackgroundModel::kNoMatch, unknown = BackgroundModel::kUnknown;
  EXPECT_EQ(m.hops(5), 0.f);
  EXPECT_FALSE(m.moving(5));
  for (int f = 0; f < 200; ++f, t += 0.1)
  {
    m.advanceClock(t);
    const float person = 6.f;
    m.update(5, &person, 1, &fg);       // foreground: not recorded
    m.update(5, &wall, 1, &unknown);    // own pixel without background yet: not recorded
  }
  EXPECT_EQ(m.hops(5), 0.f) << "foreground points must not teach motion";
  for (int f = 0; f < 400; ++f, t += 0.1)
  {
    m.advanceClock(t);
    m.update(5, &wall, 1, f % 2 ? &own : &elsewhere);
  }
  EXPECT_NEAR(m.hops(5), 0.5f, 0.1f);
  EXPECT_TRUE(m.moving(5));
  EXPECT_FALSE(m.moving(4));

  const livox_surveillance_test::TempDir dir("livox_sway_test");
  const std::string path = dir.file("model.bin");
  ASSERT_EQ(m.save(path), "");
  BackgroundModel loaded(makeLattice("tiny", 10.0, 10.0, 10, 10), BackgroundModelConfig());
  ASSERT_EQ(loaded.load(path), "");
  EXPECT_TRUE(loaded == m);
  EXPECT_EQ(loaded.hops(5), m.hops(5));
}

namespace
{
// An older model file made from a version-3 one: its first @p payload bytes of arrays (the older
// versions wrote the same arrays in the same order, fewer of them), header version and payload
// size set, FNV-1a checksum recomputed as those versions wrote it.
std::vector<char> olderModelFile(const std::vector<char>& v3, uint32_t version, uint64_t payload)
{
  const size_t header = 96;
  std::vector<char> old(v3.begin(), v3.begin() + header + payload);
  std::memcpy(&old[8], &version, sizeof version);
  std::memcpy(&old[header - sizeof payload], &payload, sizeof payload);
  uint64_t h = 1469598103934665603ull;
  for (char c : old)
  {
    h ^= static_cast<uint8_t>(c);
    h *= 1099511628211ull;
  }
  old.insert(old.end(), reinterpret_cast<const char*>(&h), reinterpret_cast<const char*>(&h) + sizeof h);
  return old;
}

// A tiny model whose pixel 5 shows a wall at 10 m, with a sway record from frame 50 on and, every
// third hit from frame 100 on, a hedge at 8 m that comes and goes (BackgroundModel::recurrence());
// absorb_time 2 s, so that 10 s of it build a component of a third of the weight.
BackgroundModel recurringPixelModel(const LatticeSpec& tiny)
{
  BackgroundModelConfig quick;
  quick.absorb_time = 2.0;
  BackgroundModel m(tiny, quick);
  const float wall = 10.f, hedge = 8.f;
  const uint8_t elsewhere = BackgroundModel::kElsewhere;
  for (int f = 0; f < 200; ++f)
  {
    m.advanceClock(0.1 * f);
    m.update(5, f >= 100 && f % 3 == 0 ? &hedge : &wall, 1, f < 50 ? nullptr : &elsewhere);
  }
  return m;
}
}  // namespace

TEST(SegmenterSway, VersionOneModelFileStillLoadsWithAnEmptySwayRecord)
{
  // A version-1 file (before the sway record): the record's and the recurrence's arrays cut out.
  const LatticeSpec tiny = makeLattice("tiny", 10.0, 10.0, 10, 10);
  const BackgroundModel m = recurringPixelModel(tiny);
  ASSERT_GT(m.hops(5), 0.5f);
  const livox_surveillance_test::TempDir dir("livox_sway_test");
  ASSERT_EQ(m.save(dir.file("v3.bin")), "");
  std::ifstream in(dir.file("v3.bin"), std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t header = 96, n = 100, k = BackgroundModel::kComponents;
  const size_t v1_payload = n * k * (3 * sizeof(float) + sizeof(uint16_t)) + n * sizeof(double);
  ASSERT_EQ(bytes.size(), header + v1_payload + n * (sizeof(float) + sizeof(uint16_t)) +
                              n * (k + 1) * sizeof(float) + sizeof(uint64_t));
  std::vector<char> v1 = olderModelFile(bytes, 1, v1_payload);
  std::ofstream(dir.file("v1.bin"), std::ios::binary).write(v1.data(), static_cast<std::streamsize>(v1.size()));
  BackgroundModel loaded(tiny, BackgroundModelConfig());
  ASSERT_EQ(loaded.load(dir.file("v1.bin")), "");
  EXPECT_EQ(loaded.mean(5, 0), m.mean(5, 0));
  EXPECT_EQ(loaded.weight(5, 0), m.weight(5, 0));
  EXPECT_EQ(loaded.hops(5), 0.f) << "a version-1 file has no sway record";
  EXPECT_EQ(loaded.recurrence(5, 1), 0.f) << "nor a recurrence";
  // A corrupt version-1 file is still refused.
  v1[header + 3] ^= 0x40;
  std::ofstream(dir.file("v1bad.bin"), std::ios::binary).write(v1.data(), static_cast<std::streamsize>(v1.size()));
  EXPECT_NE(loaded.load(dir.file("v1bad.bin")).find("checksum"), std::string::npos);
}

TEST(SegmenterSway, VersionTwoModelFileStillLoadsWithoutRecurrence)
{
  // A version-2 file (the sway record, before the recurrence) loads with its record, and with no
  // component recurring until the model has seen one come and go again.
  const LatticeSpec tiny = makeLattice("tiny", 10.0, 10.0, 10, 10);
  const BackgroundModel m = recurringPixelModel(tiny);
  ASSERT_GT(m.recurrence(5, 1), 0.5f);
  const livox_surveillance_test::TempDir dir("livox_sway_test");
  ASSERT_EQ(m.save(dir.file("v3.bin")), "");
  std::ifstream in(dir.file("v3.bin"), std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t n = 100, k = BackgroundModel::kComponents;
  const size_t v2_payload = n * k * (3 * sizeof(float) + sizeof(uint16_t)) + n * sizeof(double) +
                            n * (sizeof(float) + sizeof(uint16_t));
  std::vector<char> v2 = olderModelFile(bytes, 2, v2_payload);
  std::ofstream(dir.file("v2.bin"), std::ios::binary).write(v2.data(), static_cast<std::streamsize>(v2.size()));
  BackgroundModel loaded(tiny, BackgroundModelConfig());
  ASSERT_EQ(loaded.load(dir.file("v2.bin")), "");
  EXPECT_EQ(loaded.mean(5, 1), m.mean(5, 1));
  EXPECT_EQ(loaded.hops(5), m.hops(5)) << "a version-2 file keeps its sway record";
  EXPECT_EQ(loaded.recurrence(5, 1), 0.f);
  EXPECT_FALSE(loaded.nearRecurringSurface(5, 8.f)) << "no surface recurs before it has been seen to";
  // A version-3 file keeps it; a version-2 file cut short is refused by its size.
  ASSERT_EQ(loaded.load(dir.file("v3.bin")), "");
  EXPECT_TRUE(loaded == m);
  v2.resize(v2.size() - 9);
  std::ofstream(dir.file("v2short.bin"), std::ios::binary).write(v2.data(), static_cast<std::streamsize>(v2.size()));
  EXPECT_NE(loaded.load(dir.file("v2short.bin")).find("truncated"), std::string::npos);
}

TEST(SegmenterSway, RecurrenceTellsASurfaceThatComesAndGoesFromOneThatWaits)
{
  // Recurring surfaces (sway_recur_weight): in front of a wall, a hedge that the swing brings into
  // the pixel every third hit (an arrival at each of its hits) and a van that waits for 20 hits in
  // a row three times (one arrival per wait). Both are components outside the background (the
  // compact wall is its sole background), both in a moving pixel; only the hedge recurs.
  const LatticeSpec tiny = makeLattice("tiny", 10.0, 10.0, 10, 10);
  const BackgroundModel hedge = recurringPixelModel(tiny);
  ASSERT_EQ(hedge.backgroundCount(5), 1);
  EXPECT_NEAR(hedge.mean(5, 1), 8.f, 0.05f);
  EXPECT_GT(hedge.weight(5, 1), 0.25f);
  EXPECT_GT(hedge.recurrence(5, 1), 0.9f) << "every hedge hit came after a wall hit";
  EXPECT_TRUE(hedge.nearRecurringSurface(5, 8.2f));
  EXPECT_TRUE(hedge.nearRecurringSurface(6, 8.2f)) << "the window around a point";
  EXPECT_FALSE(hedge.nearRecurringSurface(5, 9.f)) << "beyond sway_reach of the hedge";
  EXPECT_FALSE(hedge.nearSwayingSurface(5, 8.2f)) << "the hedge is not part of the background";
  // Swing tips learnt from drops (sway_drop_recur_share): the hedge's component matches a return
  // of its own pixel within its sigmas; the wall, the background, does not count.
  EXPECT_TRUE(hedge.onRecurringComponent(5, 8.f));
  EXPECT_FALSE(hedge.onRecurringComponent(6, 8.f)) << "its own pixel only (pixel 6 is unseen)";
  EXPECT_FALSE(hedge.onRecurringComponent(5, 9.f)) << "beyond match_sigmas of the hedge";
  EXPECT_FALSE(hedge.onRecurringComponent(5, 10.f)) << "the wall is the background";
  EXPECT_FALSE(hedge.onRecurringComponent(5, std::numeric_limits<float>::quiet_NaN()));
  const auto reconfigured = [&hedge](auto change) {  // the hedge's model with its tunables changed
    BackgroundModelConfig config = hedge.config();
    change(&config);
    BackgroundModel m = hedge;
    m.setConfig(config);
    return m;
  };
  const BackgroundModel hedge_tips_off =
      reconfigured([](BackgroundModelConfig* c) { c->sway_drop_recur_share = 1.0; });
  EXPECT_FALSE(hedge_tips_off.onRecurringComponent(5, 8.f)) << "sway_drop_recur_share 1: off";
  EXPECT_TRUE(hedge_tips_off.nearRecurringSurface(5, 8.2f)) << "the recurring surfaces stay on";
  BackgroundModel hedge_off = reconfigured([](BackgroundModelConfig* c) { c->sway_recur_weight = 0.0; });
  EXPECT_FALSE(hedge_off.nearRecurringSurface(5, 8.2f)) << "sway_recur_weight 0: off";
  EXPECT_FALSE(hedge_off.onRecurringComponent(5, 8.f)) << "and so are the swing tips";
  // A surface seen once is an arrival (recurrence 1), a vehicle's as much as a swing's: it counts
  // as a swing tip only from its kTipMatches-th match, each after a wall hit (it comes and goes).
  BackgroundModel arrival = hedge;
  const float wall_range = 10.f, bin_range = 5.f;
  int clock_step = 200;
  const auto hit = [&arrival, &clock_step](const float* range) {
    arrival.advanceClock(0.1 * clock_step++);
    arrival.update(5, range, 1);
  };
  hit(&wall_range);
  hit(&bin_range);
  EXPECT_FALSE(arrival.onRecurringComponent(5, bin_range)) << "one arrival is not a swing tip";
  for (int j = 1; j < BackgroundModel::kTipMatches; ++j)
  {
    hit(&wall_range);
    hit(&bin_range);
    EXPECT_EQ(arrival.onRecurringComponent(5, bin_range), j + 1 == BackgroundModel::kTipMatches) << "match " << j + 1;
  }
  ASSERT_EQ(arrival.backgroundCount(5), 1);
  EXPECT_TRUE(arrival.onRecurringComponent(5, 8.f)) << "the hedge still counts";
  // Off, the recurrence is not learnt (it costs update() two more arrays); switched on again it
  // starts afresh, not from the stale record.
  const float kept = hedge_off.recurrence(5, 1), hedge_range = 8.f;
  hedge_off.advanceClock(20.1);
  hedge_off.update(5, &hedge_range, 1);
  EXPECT_EQ(hedge_off.recurrence(5, 1), kept);
  hedge_off.setConfig(hedge.config());
  EXPECT_EQ(hedge_off.recurrence(5, 1), 0.f);
  EXPECT_FALSE(hedge_off.nearRecurringSurface(5, 8.2f));

  BackgroundModelConfig quick;
  quick.absorb_time = 3.0;  // so that a 2 s wait builds a component of some weight
  BackgroundModel van(tiny, quick);
  const float wall = 10.f, parked = 7.f;
  const uint8_t elsewhere = BackgroundModel::kElsewhere;
  int f = 0;
  for (; f < 100; ++f)
  {
    van.advanceClock(0.1 * f);
    van.update(5, &wall, 1, f < 50 ? nullptr : &elsewhere);
  }
  for (int wait = 0; wait < 3; ++wait)
    for (int j = 0; j < 120; ++j, ++f)
    {
      van.advanceClock(0.1 * f);
      const bool waiting = j >= 100;  // the last 20 hits of each 12 s
      van.update(5, waiting ? &parked : &wall, 1, waiting ? nullptr : &elsewhere);
    }
  ASSERT_EQ(van.backgroundCount(5), 1);
  ASSERT_NEAR(van.mean(5, 1), 7.f, 0.05f);
  EXPECT_GT(van.weight(5, 1), 0.25f);
  EXPECT_LT(van.recurrence(5, 1), 0.3f) << "a waiting van is matched hit after hit";
  EXPECT_FALSE(van.nearRecurringSurface(5, 7.f));
  EXPECT_FALSE(van.onRecurringComponent(5, 7.f)) << "nor a swing tip";
  EXPECT_TRUE(van.moving(5));
}
