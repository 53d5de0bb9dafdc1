// Object confirmation (issue 11): an object is reported from its confirm_hits-th frame on, a
// one-frame blip never, the model learns the same either way, and bad values are refused.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "livox_surveillance/background_segmenter.h"
#include "synthetic_scene.h"

using namespace livox_surveillance;
using livox_surveillance_test::Box;
using livox_surveillance_test::SyntheticScene;

namespace
{
constexpr int64_t kFrameNs = 100000000;

LatticeSpec smallLattice() { return makeLattice("test", 60.0, 40.0, 240, 160); }

// @p clusters clusters of 3 points (5 cm apart) on a 60-wide grid 3 m apart at x = 20 m, one point
// per pixel (the vote sees each point alone): what pure noise that survives as small clusters looks like.
void clusterGrid(int clusters, PointBuffer* f, std::vector<int32_t>* pixel, std::vector<float>* range,
                 std::vector<int32_t>* touched)
{
  f->layout.append("x", kFloat32);
  f->layout.append("y", kFloat32);
  f->layout.append("z", kFloat32);
  f->data.resize(static_cast<size_t>(clusters) * 3 * f->layout.point_step);
  pixel->assign(static_cast<size_t>(clusters) * 3, 0);
  range->assign(static_cast<size_t>(clusters) * 3, 0.f);
  touched->clear();
  for (int c = 0; c < clusters; ++c)
    for (int j = 0; j < 3; ++j)
    {
      const size_t i = static_cast<size_t>(c) * 3 + j;
      const float y = -90.f + 3.f * (c % 60) + 0.05f * j, z = -75.f + 3.f * (c / 60);
      writeAt<float>(f->point(i), 0, 20.f);
      writeAt<float>(f->point(i), 4, y);
      writeAt<float>(f->point(i), 8, z);
      (*range)[i] = std::sqrt(400.f + y * y + z * z);
      (*pixel)[i] = static_cast<int32_t>(i);
      touched->push_back((*pixel)[i]);
    }
}

// The refinement with every point kept foreground (no vote: the clustering alone decides) and a
// fixed 0.5 m clustering tolerance (clusters 3 m apart stay apart at any range).
RefinementConfig clusteringOnly()
{
  RefinementConfig cfg;
  cfg.vote_radius = 0;
  cfg.cluster_tolerance_per_metre = 0.0;
  return cfg;
}

SegmenterConfig withHits(int hits)
{
  SegmenterConfig c;
  c.refinement.confirm_hits = hits;
  return c;
}

// Foreground points among the true object's points of a frame.
size_t objectForeground(const PointBuffer& f, const SegmentationResult& r)
{
  const uint32_t gt = f.layout.fields[f.layout.find("gt_label")].offset;
  size_t n = 0;
  for (size_t i = 0; i < f.size(); ++i)
    n += f.point(i)[gt] != 0 && r.labels[i] == kForeground;
  return n;
}

// Runs the same frames through two segmenters: frames 0-99 the empty scene (warm-up), then the
// boxes of @p at (frame -> boxes). Returns per frame from 100 on the reported objects and the
// foreground points of the true objects, for each segmenter.
struct Trace
{
  std::vector<size_t> objects, object_fg, truth_points;
};

void run(const std::vector<std::vector<Box>>& boxes_after_warmup, BackgroundSegmenter* a, BackgroundSegmenter* b,
         Trace* ta, Trace* tb, int64_t time_offset_ns = 0)
{
  SyntheticScene scene(smallLattice());
  for (int i = 0; i < 100 + static_cast<int>(boxes_after_warmup.size()); ++i)
  {
    const std::vector<Box> boxes = i < 100 ? std::vector<Box>() : boxes_after_warmup[i - 100];
    const PointBuffer f = scene.frame(4000, boxes);
    const int64_t t = time_offset_ns + i * kFrameNs;
    const SegmentationResult ra = a->segment(f, t, "livox"), rb = b->segment(f, t, "livox");
    ASSERT_EQ(ra.status, SegmentationResult::kOk);
    if (i < 100)
      continue;
    const uint32_t gt = f.layout.fields[f.layout.find("gt_label")].offset;
    size_t truth = 0;
    for (size_t k = 0; k < f.size(); ++k)
      truth += f.point(k)[gt] != 0;
    ta->objects.push_back(ra.refinement.clusters);
    ta->object_fg.push_back(objectForeground(f, ra));
    ta->truth_points.push_back(truth);
    tb->objects.push_back(rb.refinement.clusters);
    tb->object_fg.push_back(objectForeground(f, rb));
    tb->truth_points.push_back(truth);
  }
}
}  // namespace

TEST(ObjectConfirmation, NewPersonIsReportedFromItsSecondFrameAndTheModelLearnsTheSame)
{
  // A person appears at once (out of a door) at frame 100 and walks at 1.4 m/s.
  SyntheticScene geometry(smallLattice());
  std::vector<std::vector<Box>> boxes;
  for (int k = 0; k < 30; ++k)
    boxes.push_back({geometry.pedestrian(7.f, -1.f + 0.14f * k)});
  BackgroundSegmenter off(smallLattice(), withHits(1)), on(smallLattice(), SegmenterConfig());
  Trace t_off, t_on;
  run(boxes, &off, &on, &t_off, &t_on);
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  ASSERT_GT(t_on.truth_points[0], 30u) << "the person is in view in its first frame";
  EXPECT_EQ(t_off.objects[0], 1u) << "without confirmation: reported in its first frame";
  EXPECT_GT(t_off.object_fg[0], 0u);
  EXPECT_EQ(t_on.objects[0], 0u) << "with confirm_hits 2: not reported in its first frame";
  EXPECT_EQ(t_on.object_fg[0], 0u) << "its points are background until it is confirmed";
  // From the second frame on it is reported in every frame, as without confirmation.
  for (size_t k = 1; k < t_on.objects.size(); ++k)
  {
    EXPECT_EQ(t_on.objects[k], t_off.objects[k]) << "frame " << k;
    EXPECT_EQ(t_on.object_fg[k], t_off.object_fg[k]) << "frame " << k;
  }
  // Confirmation changes what is reported, never what is learnt.
  EXPECT_TRUE(on.model() == off.model());
}

TEST(ObjectConfirmation, ThreeHitsWaitTwoFramesAndFastTrafficStaysConfirmed)
{
  // A car-sized box crossing at 12 m/s (1.2 m per frame: more than a car's own length in 0.1 s
  // would not matter, the gate is 15 m/s x dt plus the clustering tolerance).
  SyntheticScene geometry(smallLattice());
  std::vector<std::vector<Box>> boxes;
  for (int k = 0; k < 5; ++k)  // in view all the time (the lattice spans +-4.6 m at 8 m)
  {
    const float y = -2.4f + 1.2f * k;
    boxes.push_back({Box{Eigen::Vector3f(8.f, y - 2.f, -1.5f), Eigen::Vector3f(9.8f, y + 2.f, 0.f)}});
  }
  BackgroundSegmenter three(smallLattice(), withHits(3)), two(smallLattice(), SegmenterConfig());
  Trace t3, t2;
  run(boxes, &three, &two, &t3, &t2);
  EXPECT_EQ(t3.objects[0], 0u);
  EXPECT_EQ(t3.objects[1], 0u);
  EXPECT_EQ(t2.objects[0], 0u);
  for (size_t k = 2; k < t3.objects.size(); ++k)
  {
    EXPECT_GE(t3.objects[k], 1u) << "frame " << k;
    EXPECT_GT(t3.object_fg[k], 0.5 * t3.truth_points[k]) << "frame " << k;
  }
  for (size_t k = 1; k < t2.objects.size(); ++k)
  {
    EXPECT_GE(t2.objects[k], 1u) << "frame " << k;
    EXPECT_GT(t2.object_fg[k], 0.5 * t2.truth_points[k]) << "frame " << k;
  }
}

TEST(ObjectConfirmation, OneFrameBlipAndJumpsBeyondTheGateAreNotConfirmed)
{
  SyntheticScene geometry(smallLattice());
  // Frame 0: a blip; frames 2-3: a person at y = -4; frame 4: a person 8 m away (beyond 15 m/s x
  // 0.1 s + 0.5 m + 0.02 m/m x 7 m), frame 5 there again.
  const std::vector<std::vector<Box>> boxes = {{geometry.pedestrian(7.f, 2.f)},  {},
                                               {geometry.pedestrian(7.f, -4.f)}, {geometry.pedestrian(7.f, -4.f)},
                                               {geometry.pedestrian(7.f, 4.f)},  {geometry.pedestrian(7.f, 4.f)}};
  BackgroundSegmenter off(smallLattice(), withHits(1)), on(smallLattice(), SegmenterConfig());
  Trace t_off, t_on;
  run(boxes, &off, &on, &t_off, &t_on);
  const std::vector<size_t> expected_off = {1, 0, 1, 1, 1, 1}, expected_on = {0, 0, 0, 1, 0, 1};
  EXPECT_EQ(t_off.objects, expected_off);
  EXPECT_EQ(t_on.objects, expected_on);
}

TEST(ObjectConfirmation, TimeGoingBackForgetsTheEarlierObjects)
{
  // A person standing still; after frame 4 the stream restarts 10 s earlier (a looped bag).
  SyntheticScene scene(smallLattice());
  BackgroundSegmenter seg(smallLattice(), SegmenterConfig());
  for (int i = 0; i < 100; ++i)
    ASSERT_EQ(seg.segment(scene.frame(4000, {}), i * kFrameNs, "livox").status, SegmentationResult::kOk);
  const std::vector<Box> person = {scene.pedestrian(7.f, 0.f)};
  std::vector<size_t> objects;
  for (int i = 100; i < 105; ++i)
    objects.push_back(seg.segment(scene.frame(4000, person), i * kFrameNs, "livox").refinement.clusters);
  for (int i = 0; i < 2; ++i)
  {
    const SegmentationResult r = seg.segment(scene.frame(4000, person), (5 + i) * kFrameNs, "livox");
    objects.push_back(r.refinement.clusters);
    if (i == 0)
    {
      EXPECT_EQ(r.refinement.unconfirmed, 1u) << r.message;
    }
  }
  const std::vector<size_t> expected = {0, 1, 1, 1, 1, 0, 1};
  EXPECT_EQ(objects, expected);
}

TEST(ObjectConfirmation, AFrameOfThousandsOfClustersIsHandled)
{
  // Pure noise that survives as many small clusters: 3,000 clusters of 3 points each, the same
  // frame twice. The first time none is confirmed, the second time all are (each is within its own
  // gate); the sweep keeps this fast.
  const int clusters = 3000;
  PointBuffer f;
  std::vector<int32_t> pixel, touched;
  std::vector<float> range;
  clusterGrid(clusters, &f, &pixel, &range, &touched);
  const int w = 600, h = 600;
  const RefinementConfig cfg = clusteringOnly();
  SpatialRefinement refinement(w, h);
  const XyzOffsets xyz = xyzOffsets(f.layout);
  for (int pass = 0; pass < 2; ++pass)
  {
    std::vector<uint8_t> labels(pixel.size(), 1);
    RefinementReport report = refinement.apply(cfg, pixel, range, touched, f.data.data(), f.layout.point_step, xyz,
                                               &labels);
    ASSERT_EQ(report.clusters, static_cast<size_t>(clusters));
    refinement.confirm(cfg, 0.1 * pass, range, f.data.data(), f.layout.point_step, xyz, &labels, &report);
    size_t fg = 0;
    for (uint8_t l : labels)
      fg += l;
    if (pass == 0)
    {
      EXPECT_EQ(report.clusters, 0u);
      EXPECT_EQ(report.unconfirmed, static_cast<size_t>(clusters));
      EXPECT_EQ(report.unconfirmed_points, pixel.size());
      EXPECT_EQ(fg, 0u);
      EXPECT_EQ(refinement.clusterOfPoint()[0], kUnconfirmedObject);
    }
    else
    {
      EXPECT_EQ(report.clusters, static_cast<size_t>(clusters));
      EXPECT_EQ(report.unconfirmed, 0u);
      EXPECT_EQ(fg, pixel.size());
    }
  }
}

TEST(ObjectConfirmation, BadConfirmationParametersAreRefusedWithTheirName)
{
  const struct
  {
    const char* name;
    double value;
  } bad[] = {{"confirm_hits", 0},      {"confirm_hits", 101},     {"confirm_hits", NAN},
             {"confirm_time", 0},      {"confirm_time", 11},      {"confirm_time", NAN},
             {"confirm_time", INFINITY}, {"confirm_speed", -1},   {"confirm_speed", NAN},
             {"confirm_speed", 1e4},    {"track_smoothing", 0},    {"track_smoothing", 1.5},
             {"track_smoothing", NAN}};
  for (const auto& b : bad)
  {
    SegmenterConfig c;
    ASSERT_TRUE(setSegmenterParam(&c, b.name, b.value)) << b.name << " is not a segmenter parameter";
    const std::string e = c.validate();
    EXPECT_NE(e.find(b.name), std::string::npos) << b.name << " = " << b.value << " accepted: '" << e << "'";
    EXPECT_THROW(BackgroundSegmenter(smallLattice(), c), std::invalid_argument) << b.name;
  }
  SegmenterConfig off;
  ASSERT_TRUE(setSegmenterParam(&off, "confirm_hits", 1));
  EXPECT_EQ(off.validate(), "") << "confirm_hits 1 switches confirmation off";
}

TEST(ObjectConfirmation, ALeafBesideAWalkerStartsItsOwnTrackAndCarriesItsOwnSwayHistory)
{
  // A walker (a column of points at 10 m, 1.2 m/s) followed for 16 frames; from frame 8 on a leaf
  // fragment 1.4 m beside it and 0.85 m above its head, within the walker's confirmation gate
  // (15 m/s x 0.1 s + 0.5 m). The leaf continues the walker's chain (its hits are the walker's
  // plus one: that exempted it from the foliage test), but not the walker's track: each earlier
  // object is continued by one object at most, the nearest first. The near-sway flags (the
  // segmenter's foliage judgement) are remembered per track: the leaf is always near a swaying
  // surface, the walker only in its last 3 frames.
  const int w = 400, h = 100;
  const RefinementConfig cfg = clusteringOnly();
  SpatialRefinement refinement(w, h);
  PointBuffer f;
  f.layout.append("x", kFloat32);
  f.layout.append("y", kFloat32);
  f.layout.append("z", kFloat32);
  const XyzOffsets xyz = xyzOffsets(f.layout);
  const int walker_points = 12, leaf_points = 6, frames = 16;
  for (int k = 0; k < frames; ++k)
  {
    const bool leaf = k >= 8;
    const int n = walker_points + (leaf ? leaf_points : 0);
    f.data.assign(static_cast<size_t>(n) * f.layout.point_step, 0);
    std::vector<int32_t> pixel(n), touched;
    std::vector<float> range(n);
    const float y = -3.f + 0.12f * k;
    for (int i = 0; i < n; ++i)
    {
      const bool walker = i < walker_points;
      const float py = walker ? y : y + 1.4f, pz = walker ? 0.15f * i : 2.5f + 0.05f * (i - walker_points);
      writeAt<float>(f.point(i), 0, 10.f);
      writeAt<float>(f.point(i), 4, py);
      writeAt<float>(f.point(i), 8, pz);
      range[i] = std::sqrt(100.f + py * py + pz * pz);
      pixel[i] = i;
      touched.push_back(i);
    }
    std::vector<uint8_t> labels(n, 1);
    RefinementReport report = refinement.apply(cfg, pixel, range, touched, f.data.data(), f.layout.point_step, xyz,
                                               &labels);
    ASSERT_EQ(report.clusters, leaf ? 2u : 1u) << "frame " << k;
    // Flags per kept cluster, before confirmation: the leaf's cluster near sway, the walker's in
    // its last 3 frames.
    const std::vector<int32_t>& before = refinement.clusterOfPoint();
    std::vector<uint8_t> near(report.clusters, 0);
    near[before[0]] = k >= frames - 3;
    if (leaf)
      near[before[walker_points]] = 1;
    refinement.confirm(cfg, 0.1 * k, range, f.data.data(), f.layout.point_step, xyz, &labels, &report, &near);
    const std::vector<SpatialRefinement::ObjectChain>& chains = refinement.objectChains();
    ASSERT_EQ(chains.size(), report.clusters);
    ASSERT_EQ(refinement.objectHits().size(), report.clusters);
    const std::vector<int32_t>& after = refinement.clusterOfPoint();
    if (k == 0)
    {
      EXPECT_EQ(report.clusters, 0u) << "the walker's first frame is not confirmed";
      continue;
    }
    ASSERT_GE(after[0], 0) << "frame " << k;
    const SpatialRefinement::ObjectChain& wk = chains[after[0]];
    EXPECT_EQ(wk.hits, k + 1);
    EXPECT_EQ(wk.track, k + 1) << "the walker keeps its own track";
    EXPECT_EQ(wk.sway_now, k >= frames - 3);
    EXPECT_EQ(wk.sway_frames, std::max(0, k - (frames - 3) + 1));
    EXPECT_LT(wk.sway_share, 0.5f) << "3 near-sway frames of " << k + 1 << " are not a foliage history";
    if (!leaf)
      continue;
    ASSERT_GE(after[walker_points], 0) << "the leaf continues the walker's chain: confirmed at once";
    const SpatialRefinement::ObjectChain& lf = chains[after[walker_points]];
    EXPECT_EQ(lf.hits, k + 1) << "the shared chain: the walker's length (what exempted leaves before)";
    EXPECT_EQ(lf.track, k - 7) << "its own track starts where the leaf first appears";
    EXPECT_TRUE(lf.sway_now);
    EXPECT_EQ(lf.sway_frames, k - 7);
    EXPECT_FLOAT_EQ(lf.sway_share, 1.f);
  }
}

namespace
{
// One frame of column clusters (12 points 0.15 m apart at x = 10 m) at the given y positions,
// through apply() and confirm() with one NearSway judgement per column. Returns the chains of the
// confirmed objects, by column (an empty chain where the column's object was not confirmed).
std::vector<SpatialRefinement::ObjectChain> columnsFrame(SpatialRefinement* refinement, const RefinementConfig& cfg,
                                                         double stamp, const std::vector<float>& ys,
                                                         const std::vector<uint8_t>& judged, const TrackMemory& memory,
                                                         const std::vector<uint8_t>* verdicts = nullptr,
                                                         const std::vector<float>* bases = nullptr,
                                                         const std::vector<float>* depths = nullptr)
{
  // (verdicts: per column, the ObjectVerdict recorded for its object when it is reported; bases:
  // per column, the height of its lowest point, 0 without; depths: per column, its x, 10 m without.)
  PointBuffer f;
  f.layout.append("x", kFloat32);
  f.layout.append("y", kFloat32);
  f.layout.append("z", kFloat32);
  const XyzOffsets xyz = xyzOffsets(f.layout);
  const int per = 12, n = per * static_cast<int>(ys.size());
  f.data.assign(static_cast<size_t>(n) * f.layout.point_step, 0);
  std::vector<int32_t> pixel(n), touched;
  std::vector<float> range(n);
  for (int i = 0; i < n; ++i)
  {
    const size_t column = static_cast<size_t>(i / per);
    const float y = ys[column], z = (bases && column < bases->size() ? (*bases)[column] : 0.f) + 0.15f * (i % per);
    const float x = depths && column < depths->size() ? (*depths)[column] : 10.f;
    writeAt<float>(f.point(i), 0, x);
    writeAt<float>(f.point(i), 4, y);
    writeAt<float>(f.point(i), 8, z);
    range[i] = std::sqrt(x * x + y * y + z * z);
    pixel[i] = i;
    touched.push_back(i);
  }
  std::vector<uint8_t> labels(n, 1);
  RefinementReport report =
      refinement->apply(cfg, pixel, range, touched, f.data.data(), f.layout.point_step, xyz, &labels);
  const std::vector<int32_t>& before = refinement->clusterOfPoint();
  std::vector<int32_t> first_of(ys.size());  // columns closer than the tolerance are one cluster
  for (size_t c = 0; c < ys.size(); ++c)
    first_of[c] = before[c * per];
  std::sort(first_of.begin(), first_of.end());
  EXPECT_EQ(report.clusters, static_cast<size_t>(std::unique(first_of.begin(), first_of.end()) - first_of.begin()));
  std::vector<uint8_t> near(report.clusters, kNotNearSway);
  for (size_t c = 0; c < ys.size() && c < judged.size(); ++c)
    if (before[c * per] >= 0)
      near[before[c * per]] = judged[c];
  refinement->confirm(cfg, stamp, range, f.data.data(), f.layout.point_step, xyz, &labels, &report, &near, memory);
  const std::vector<int32_t>& after = refinement->clusterOfPoint();
  if (verdicts)
  {
    std::vector<uint8_t> per_object(refinement->objectChains().size(), kReportedObject);
    for (size_t c = 0; c < ys.size() && c < verdicts->size(); ++c)
      if (after[c * per] >= 0)
        per_object[after[c * per]] = (*verdicts)[c];
    refinement->recordVerdicts(per_object);
  }
  std::vector<SpatialRefinement::ObjectChain> out(ys.size());
  for (size_t c = 0; c < ys.size(); ++c)
    if (after[c * per] >= 0)
      out[c] = refinement->objectChains()[after[c * per]];
  return out;
}
}  // namespace

TEST(ObjectConfirmation, RecurringFragmentsCountTheShortTracksThatEndedAtTheirPlace)
{
  // A fragment at y = 0 for 2 frames of every 10 (a canopy's swing of 1 s), judged partly near a
  // swaying surface, and one at y = 4 m judged not near: each appearance is a new short track. The
  // fragment's n-th appearance counts the n - 1 earlier ones that ended at its place (within
  // flicker_time), the unjudged one none; a walker (y from -6 m at 1.2 m/s, followed from frame
  // to frame) counts none once followed for flicker_young frames, even where the fragments were.
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory memory;
  memory.flicker_time = 5.0;
  memory.flicker_young = 10;
  TrackMemory short_memory = memory;
  short_memory.flicker_time = 2.5;
  SpatialRefinement refinement(400, 100), forgetful(400, 100), off(400, 100);
  TrackMemory none = memory;
  none.flicker_time = 0.0;
  for (int k = 0; k < 60; ++k)
  {
    const double t = 0.1 * k;
    const bool shown = k % 10 < 2;
    const float walker = -6.f + 0.12f * k;
    std::vector<float> ys{walker};
    std::vector<uint8_t> judged{kPartlyNearSway};
    if (shown)
    {
      ys.push_back(0.f);
      judged.push_back(kPartlyNearSway);
      ys.push_back(4.f);
      judged.push_back(kNotNearSway);
    }
    if (std::fabs(walker) < 1.5f || std::fabs(walker - 4.f) < 1.5f)
    {
      ys.resize(1);  // the walker passing the fragments' places: alone there, so it stays one object
      judged.resize(1);
    }
    const auto chains = columnsFrame(&refinement, cfg, t, ys, judged, memory);
    const auto short_chains = columnsFrame(&forgetful, cfg, t, ys, judged, short_memory);
    const auto off_chains = columnsFrame(&off, cfg, t, ys, judged, none);
    if (k >= 1)
    {
      EXPECT_TRUE(chains[0].partly_near) << "frame " << k;
      EXPECT_EQ(chains[0].track, k + 1);
      if (chains[0].track >= memory.flicker_young)
      {
        EXPECT_EQ(chains[0].flicker, 0) << "a followed walker is never recurring foliage (frame " << k << ")";
      }
    }
    if (ys.size() < 3 || k % 10 != 1)
      continue;
    const int earlier = k / 10;  // appearances before this one, all ended
    EXPECT_EQ(chains[1].track, 2) << "frame " << k;
    EXPECT_TRUE(chains[1].partly_near);
    EXPECT_FALSE(chains[1].sway_now) << "partly near is not near (kNearSway)";
    EXPECT_EQ(chains[1].flicker, earlier) << "frame " << k;
    EXPECT_EQ(short_chains[1].flicker, std::min(earlier, 2)) << "only the endings of the last 2.5 s count (frame " << k << ")";
    EXPECT_EQ(off_chains[1].flicker, 0) << "flicker_time 0: not counted";
    EXPECT_EQ(chains[2].flicker, 0) << "tracks never near a swaying surface are not recorded (frame " << k << ")";
  }
  // A time going backwards (a looped bag) forgets the ended tracks with the rest.
  const auto chains = columnsFrame(&refinement, cfg, 0.0, {20.f, 0.f}, {kPartlyNearSway, kPartlyNearSway}, memory);
  const auto again = columnsFrame(&refinement, cfg, 0.1, {20.f, 0.f}, {kPartlyNearSway, kPartlyNearSway}, memory);
  EXPECT_EQ(again[1].track, 2);
  EXPECT_EQ(again[1].flicker, 0);
}

TEST(ObjectConfirmation, RecurringFragmentsCountTheEndingsWithinTheSwingNotOnlyAtTheirPlace)
{
  // A canopy swinging 0.5 m leaves its fragment at one end of its swing on one swing and at the
  // other on the next: here at y = 0 and y = 1 m in turn (2 frames of every 10), 1 m apart, beyond
  // the clustering tolerance (0.5 m) and within it plus a reach of 0.6 m. A second fragment at
  // y = 6 m recurs in place. With the reach each appearance counts every earlier one of its swing;
  // without it only those at the same end; the far fragment never counts the swing's. A reach that
  // is not a distance (NaN, negative) counts as none.
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory within;
  within.flicker_time = 10.0;
  within.flicker_young = 10;
  within.flicker_reach = 0.6f;
  TrackMemory at_place = within, nan_reach = within, negative = within;
  at_place.flicker_reach = 0.f;
  nan_reach.flicker_reach = std::numeric_limits<float>::quiet_NaN();
  negative.flicker_reach = -3.f;
  SpatialRefinement a(400, 100), b(400, 100), c(400, 100), d(400, 100);
  for (int k = 0; k < 60; ++k)
  {
    const int swing = k / 10;
    std::vector<float> ys;
    std::vector<uint8_t> judged;
    if (k % 10 < 2)
    {
      ys = {swing % 2 == 0 ? 0.f : 1.f, 6.f};
      judged = {kPartlyNearSway, kPartlyNearSway};
    }
    const auto with_reach = columnsFrame(&a, cfg, 0.1 * k, ys, judged, within);
    const auto without = columnsFrame(&b, cfg, 0.1 * k, ys, judged, at_place);
    const auto with_nan = columnsFrame(&c, cfg, 0.1 * k, ys, judged, nan_reach);
    const auto with_negative = columnsFrame(&d, cfg, 0.1 * k, ys, judged, negative);
    if (k % 10 != 1)
      continue;
    ASSERT_EQ(with_reach.size(), 2u);
    EXPECT_EQ(with_reach[0].track, 2) << "swing " << swing;
    EXPECT_EQ(with_reach[0].flicker, swing) << "every earlier swing's fragment ended within the swing";
    EXPECT_EQ(without[0].flicker, swing / 2) << "only those at the same end of the swing";
    EXPECT_EQ(with_nan[0].flicker, swing / 2);
    EXPECT_EQ(with_negative[0].flicker, swing / 2);
    EXPECT_EQ(with_reach[1].flicker, swing) << "the far fragment counts its own endings only";
  }
}

TEST(ObjectConfirmation, RecurringFragmentsCountTheEndingsOfLongFoliageTracks)
{
  // A canopy's fragment at y = 0 followed for 12 frames, judged near a swaying surface in every
  // one (its share 1), ends; 1 s later a fragment partly near shows at its place. With
  // flicker_long_share 0.8 the long track's ending counts in its flicker, without it not. At
  // y = 4 m a fragment near for 12 frames and then not near for 5 (share 12 / 17 = 0.71) ends,
  // and at y = 8 m a walker never near ends: neither counts. A share that is not a number counts
  // none.
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory with;
  with.flicker_time = 5.0;
  with.flicker_young = 10;
  with.flicker_long_share = 0.8f;
  TrackMemory without = with, nan_share = with;
  without.flicker_long_share = 0.f;
  nan_share.flicker_long_share = std::numeric_limits<float>::quiet_NaN();
  SpatialRefinement a(400, 100), b(400, 100), c(400, 100);
  std::vector<SpatialRefinement::ObjectChain> wa, wb, wc;
  for (int k = 0; k < 24; ++k)
  {
    std::vector<float> ys;
    std::vector<uint8_t> judged;
    if (k < 12)
    {
      ys = std::vector<float>{0.f, 8.f};  // (moved, not assigned: GCC 12's -Wnonnull false positive)
      judged = std::vector<uint8_t>{kNearSway, kNotNearSway};
    }
    if (k < 17)
    {
      ys.push_back(4.f);
      judged.push_back(k < 12 ? kNearSway : kNotNearSway);
    }
    if (k >= 22)
    {
      ys = std::vector<float>{0.f, 4.f, 8.f};
      judged = std::vector<uint8_t>(3, kPartlyNearSway);
    }
    wa = columnsFrame(&a, cfg, 0.1 * k, ys, judged, with);
    wb = columnsFrame(&b, cfg, 0.1 * k, ys, judged, without);
    wc = columnsFrame(&c, cfg, 0.1 * k, ys, judged, nan_share);
    if (k == 11)
    {
      ASSERT_EQ(wa.size(), 3u);
      EXPECT_EQ(wa[0].track, 12);
      EXPECT_FLOAT_EQ(wa[0].sway_share, 1.f);
    }
    if (k == 16)
    {
      ASSERT_EQ(wa.size(), 1u);
      EXPECT_EQ(wa[0].track, 17);
      EXPECT_NEAR(wa[0].sway_share, 12.f / 17.f, 1e-5f);
    }
  }
  ASSERT_EQ(wa.size(), 3u);
  EXPECT_EQ(wa[0].track, 2) << "a new track, 1.1 s after the first one ended";
  EXPECT_EQ(wa[0].flicker, 1) << "the long foliage track's ending counts";
  EXPECT_EQ(wb[0].flicker, 0) << "flicker_long_share 0: long tracks' endings are not recorded";
  EXPECT_EQ(wc[0].flicker, 0);
  EXPECT_EQ(wa[1].flicker, 0) << "a long track near in 0.71 of its frames does not count";
  EXPECT_EQ(wa[2].flicker, 0) << "nor a walker's";
}

TEST(ObjectConfirmation, ANewTrackCarriesTheShareOfTheTrackItSplitFrom)
{
  // A canopy's fragment (a column at y = 0, near a swaying surface in each of 10 frames) and a
  // walker 5 m away (never near). In frame 10 a second column appears 1 m beside each, within its
  // gate (15 m/s x 0.1 s + 0.5 m) and beyond the clustering tolerance (0.5 m), both judged partly
  // near: the nearer column continues each track, the other starts a new one whose split_share is
  // the share of the track it split from, the canopy's 1 or the walker's 0. No earlier object
  // within the gate: split_share 0.
  const RefinementConfig cfg = clusteringOnly();
  SpatialRefinement refinement(400, 100);
  const TrackMemory memory;
  const BackgroundModelConfig model;
  for (int k = 0; k < 10; ++k)
    columnsFrame(&refinement, cfg, 0.1 * k, {0.f, 5.f}, {kNearSway, kNotNearSway}, memory);
  const std::vector<SpatialRefinement::ObjectChain> c =
      columnsFrame(&refinement, cfg, 1.0, {0.f, 1.f, 5.f, 6.f, -20.f},
                   {kNearSway, kPartlyNearSway, kNotNearSway, kPartlyNearSway, kPartlyNearSway}, memory);
  EXPECT_EQ(c[0].track, 11) << "the canopy's column keeps its track";
  EXPECT_EQ(c[2].track, 11) << "and the walker its own";
  ASSERT_EQ(c[1].track, 1) << "the canopy's fragment starts a track";
  EXPECT_FLOAT_EQ(c[1].split_share, 1.f) << "carrying the canopy's share";
  EXPECT_EQ(c[1].split_points, 12u) << "and the points of the column it split from";
  EXPECT_TRUE(isSwayingObject(c[1], model)) << "foliage from its first frame";
  ASSERT_EQ(c[3].track, 1);
  EXPECT_FLOAT_EQ(c[3].split_share, 0.f) << "the walker's part carries the walker's share";
  EXPECT_FALSE(isSwayingObject(c[3], model));
  EXPECT_EQ(c[4].hits, 0) << "a column with no earlier object in its gate is not confirmed yet";
  EXPECT_FLOAT_EQ(c[0].split_share, 0.f) << "a continued track carries none";
  EXPECT_EQ(c[0].split_points, 0u);
  EXPECT_EQ(c[4].split_points, 0u) << "nothing in its gate";
  // The next frame, the fragment continued: its own track decides (one frame partly near, share 0).
  const std::vector<SpatialRefinement::ObjectChain> d =
      columnsFrame(&refinement, cfg, 1.1, {0.f, 1.f, 5.f, 6.f}, {kNearSway, kPartlyNearSway, kNotNearSway, kPartlyNearSway},
                   memory);
  EXPECT_EQ(d[1].track, 2);
  EXPECT_FLOAT_EQ(d[1].split_share, 0.f);
  EXPECT_FALSE(isSwayingObject(d[1], model));
}

TEST(ObjectConfirmation, AFragmentApartFromAHiddenWalkerDoesNotTakeOverItsTrack)
{
  // A walker (y from -3 m at 1.2 m/s, not near a swaying surface) is hidden behind a canopy from
  // frame 12 on; in the same frames a canopy fragment, judged near a swaying surface, shows 1.2 m
  // beside the walker's last place: within the confirmation gate (15 m/s over 0.1 s plus the 0.5 m
  // tolerance), beyond one tolerance. With handover_gap 1 the fragment continues the walker's
  // chain (it is confirmed at once, as before) but starts a track of its own, which the foliage
  // test judges as a young one; with 0 it takes over the walker's track and its history of frames
  // not near. A second walker who walks into a swaying surface's neighbourhood (judged near from
  // frame 8 on, still stepping 0.12 m per frame) keeps its own track either way.
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory on, off;
  on.handover_gap = 1.f;
  SpatialRefinement gated(400, 100), open(400, 100);
  const float hidden_at = -3.f + 0.12f * 11;
  for (int k = 0; k < 16; ++k)
  {
    const double t = 0.1 * k;
    const float walker = -3.f + 0.12f * k, other = 5.f + 0.12f * k;
    const bool hidden = k >= 12;
    const std::vector<float> ys{hidden ? hidden_at + 1.2f : walker, other};
    const std::vector<uint8_t> judged{hidden ? kNearSway : kNotNearSway, k >= 8 ? kNearSway : kNotNearSway};
    const std::vector<SpatialRefinement::ObjectChain> g = columnsFrame(&gated, cfg, t, ys, judged, on),
                                                      o = columnsFrame(&open, cfg, t, ys, judged, off);
    if (k == 0)
      continue;
    for (const auto* frame : {&g, &o})
    {
      EXPECT_EQ((*frame)[0].hits, k + 1) << "frame " << k << ": the chain (confirmation) is the same either way";
      EXPECT_EQ((*frame)[1].track, k + 1) << "frame " << k << ": walking into the neighbourhood keeps the track";
    }
    EXPECT_EQ(o[0].track, k + 1) << "frame " << k << ": without the gap the fragment takes over the walker's track";
    EXPECT_EQ(g[0].track, hidden ? k - 11 : k + 1) << "frame " << k;
    if (hidden)
    {
      EXPECT_TRUE(g[0].sway_now);
      EXPECT_FLOAT_EQ(g[0].sway_share, 1.f) << "the fragment's own history";
      EXPECT_LT(o[0].sway_share, 0.5f) << "the walker's history, which would exempt the fragment";
      EXPECT_TRUE(isYoungTrack(g[0], BackgroundModelConfig()));
      EXPECT_TRUE(isSwayingObject(g[0], BackgroundModelConfig()));
      EXPECT_FALSE(isSwayingObject(o[0], BackgroundModelConfig()));
    }
  }
}

TEST(ObjectConfirmation, APartlyNearFragmentApartFromAHiddenWalkerDoesNotTakeOverItsTrack)
{
  // As above, but the fragment 1.2 m beside the hidden walker's last place is judged only partly
  // near a swaying surface (the edge of a canopy's record). The walker's last box was person-sized
  // (at most handover_width 1.5 m along x and y), so with handover_gap 1 the fragment starts its
  // own track. A tram 2 m long (six columns 0.4 m apart, one cluster), not near, whose segment
  // shows 1 m beyond its last box from frame 12 on, partly near (passing behind a tree), keeps
  // its track: the gap holds partly-near objects only to person-sized tracks.
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory on, off;
  on.handover_gap = 1.f;
  SpatialRefinement gated(400, 100), open(400, 100);
  const float hidden_at = -3.f + 0.12f * 11, tram_end = 22.f + 0.12f * 11;
  for (int k = 0; k < 16; ++k)
  {
    const double t = 0.1 * k;
    const bool hidden = k >= 12;
    std::vector<float> ys{hidden ? hidden_at + 1.2f : -3.f + 0.12f * k};
    if (hidden)
      ys.insert(ys.end(), {tram_end + 1.f, tram_end + 1.4f});
    else
      for (int c = 0; c < 6; ++c)
        ys.push_back(20.f + 0.12f * k + 0.4f * c);
    const std::vector<uint8_t> judged(ys.size(), hidden ? kPartlyNearSway : kNotNearSway);
    const std::vector<SpatialRefinement::ObjectChain> g = columnsFrame(&gated, cfg, t, ys, judged, on),
                                                      o = columnsFrame(&open, cfg, t, ys, judged, off);
    if (k == 0)
      continue;
    EXPECT_EQ(o[0].track, k + 1) << "frame " << k << ": without the gap the fragment takes over the walker's track";
    EXPECT_EQ(g[0].track, hidden ? k - 11 : k + 1) << "frame " << k;
    for (const auto* frame : {&g, &o})
      EXPECT_EQ((*frame)[1].track, k + 1) << "frame " << k << ": the tram's segment keeps the tram's track";
    if (hidden)
    {
      EXPECT_EQ(g[0].hits, k + 1) << "the chain (confirmation) is the walker's either way";
      EXPECT_FALSE(g[0].sway_now);
      EXPECT_TRUE(g[0].partly_near);
      EXPECT_TRUE(isYoungTrack(g[0], BackgroundModelConfig())) << "judged as a young track, by this frame";
      EXPECT_FALSE(isYoungTrack(o[0], BackgroundModelConfig())) << "judged by the walker's history";
    }
  }
}

TEST(ObjectConfirmation, AFragmentApartFromAWalkerHiddenInFoliageDoesNotTakeOverItsTrack)
{
  // A walker (y from -3 m at 1.2 m/s) walks into a swaying surface's neighbourhood (judged near
  // from frame 10 on, reported all the while) and is hidden under the crown from frame 12 on; in
  // those frames a crown fragment, judged near, shows 1.8 m beside the walker's last place: within
  // the confirmation gate (15 m/s over 0.1 s plus the 0.5 m tolerance), beyond the two tolerances
  // such a track is held to. With handover_gap 1 the fragment starts its own track (young, near:
  // foliage), though the walker's last object was near too; with 0 it takes over the walker's
  // track. Walking on in the neighbourhood (frames 10 and 11, 0.12 m a step) keeps the track, and
  // so does a jump of 0.92 m (frame 11 of a second walker, near from frame 8 on: beyond one
  // tolerance, within two, as the box of a person partly hidden by foliage jumps). A canopy's
  // fragment judged near in every frame and dropped as foliage (recordVerdicts()) that shows 1.8 m
  // further on from frame 12 keeps its track either way: its last object was the foliage's, not a
  // person's.
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory on, off;
  on.handover_gap = 1.f;
  SpatialRefinement gated(400, 100), open(400, 100);
  const float hidden_at = -3.f + 0.12f * 11;
  const std::vector<uint8_t> verdicts{kReportedObject, kFoliageObject, kReportedObject};
  for (int k = 0; k < 16; ++k)
  {
    const double t = 0.1 * k;
    const bool hidden = k >= 12;
    const std::vector<float> ys{hidden ? hidden_at + 1.8f : -3.f + 0.12f * k, hidden ? 7.8f : 6.f,
                                -12.f + 0.12f * k + (k >= 11 ? 0.8f : 0.f)};
    const std::vector<uint8_t> judged{k >= 10 ? kNearSway : kNotNearSway, kNearSway,
                                      k >= 8 ? kNearSway : kNotNearSway};
    const std::vector<SpatialRefinement::ObjectChain> g = columnsFrame(&gated, cfg, t, ys, judged, on, &verdicts),
                                                      o = columnsFrame(&open, cfg, t, ys, judged, off, &verdicts);
    if (k == 0)
      continue;
    EXPECT_EQ(o[0].track, k + 1) << "frame " << k << ": without the gap the fragment takes over the walker's track";
    EXPECT_EQ(g[0].track, hidden ? k - 11 : k + 1) << "frame " << k;
    for (const auto* frame : {&g, &o})
    {
      EXPECT_EQ((*frame)[0].hits, k + 1) << "frame " << k << ": the chain (confirmation) is the same either way";
      EXPECT_EQ((*frame)[1].track, k + 1) << "frame " << k << ": the foliage's own track is not held to the gap";
      EXPECT_EQ((*frame)[2].track, k + 1) << "frame " << k << ": a step within two tolerances keeps the track";
    }
    if (hidden)
    {
      EXPECT_TRUE(g[0].sway_now);
      EXPECT_TRUE(o[0].near_before) << "the walker's last object was near too";
      EXPECT_FLOAT_EQ(g[0].sway_share, 1.f) << "the fragment's own history";
      EXPECT_LT(o[0].sway_share, 0.5f) << "the walker's history, which would exempt the fragment";
      EXPECT_TRUE(isYoungTrack(g[0], BackgroundModelConfig()));
      EXPECT_TRUE(isSwayingObject(g[0], BackgroundModelConfig()));
      EXPECT_FALSE(isSwayingObject(o[0], BackgroundModelConfig()));
    }
  }
}

TEST(ObjectConfirmation, ASmallerNearPartWhereAWalkerWasDoesNotTakeOverItsTrack)
{
  // Two walkers, each three columns 0.2 m apart (one object of 36 points), step 0.12 m per frame,
  // not near a swaying surface. At frame 12 the first is hidden behind a canopy: one column is left
  // where its middle column was, judged near (kNearSway), 12 points, a third of 36, in a box
  // inside the walker's last one (so handover_gap, on in both runs, does not tell them apart).
  // With handover_shrink 0.4 (the default) it starts a track of its own, judged as a young one;
  // with 0 it takes over the walker's track and its history of frames not near. The second walker
  // walks into a swaying surface's reach at frame 12 and is judged near from then on, with two of
  // its three columns in view (24 points): it keeps its track either way. A 2 m long segment of
  // a tram (eleven columns), of which three are left in view and judged near, is longer than
  // handover_width (1.5 m): it keeps its track too.
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory on, off;
  on.handover_gap = off.handover_gap = 1.f;
  on.handover_shrink = 0.4f;
  SpatialRefinement with(400, 100), without(400, 100);
  for (int k = 0; k < 18; ++k)
  {
    const float first = -3.f + 0.12f * k, second = 5.f + 0.12f * k;
    const bool hidden = k >= 12;
    std::vector<float> ys;
    std::vector<uint8_t> judged;
    if (hidden)
      ys = {-3.f + 0.12f * 11 + 0.2f};
    else
      ys = {first, first + 0.2f, first + 0.4f};
    judged.assign(ys.size(), hidden ? kNearSway : kNotNearSway);
    const size_t own = ys.size();
    for (int j = 0; j < (hidden ? 2 : 3); ++j)
    {
      ys.push_back(second + 0.2f * j);
      judged.push_back(hidden ? kNearSway : kNotNearSway);
    }
    const size_t tram = ys.size();
    for (int j = hidden ? 4 : 0; j < (hidden ? 7 : 11); ++j)
    {
      ys.push_back(20.f + 0.2f * j);
      judged.push_back(hidden ? kNearSway : kNotNearSway);
    }
    const std::vector<SpatialRefinement::ObjectChain> w = columnsFrame(&with, cfg, 0.1 * k, ys, judged, on),
                                                      o = columnsFrame(&without, cfg, 0.1 * k, ys, judged, off);
    if (k == 0)
      continue;  // (confirmed from the second frame)
    EXPECT_EQ(w[0].hits, o[0].hits) << "frame " << k << ": the chains are the same either way";
    EXPECT_EQ(w[own].track, k + 1) << "frame " << k << ": the second walker keeps its track";
    EXPECT_EQ(o[own].track, k + 1) << "frame " << k;
    EXPECT_EQ(w[tram].track, k + 1) << "frame " << k << ": a tram's segment is not judged by its size";
    EXPECT_EQ(o[0].track, k + 1) << "frame " << k << ": without the size test the fragment takes the track";
    EXPECT_EQ(w[0].track, hidden ? k - 11 : k + 1) << "frame " << k;
    if (hidden)
    {
      EXPECT_TRUE(w[0].sway_now);
      EXPECT_FLOAT_EQ(w[0].sway_share, 1.f) << "the fragment's own history";
      EXPECT_TRUE(isSwayingObject(w[0], BackgroundModelConfig()));
      EXPECT_FALSE(isSwayingObject(o[0], BackgroundModelConfig()))
          << "frame " << k << ": the walker's history exempts it";
    }
  }
}

TEST(ObjectConfirmation, ATakeoverSeenThroughAWalkersPlaceIsTheFoliagesOnceDropped)
{
  // A walker, two columns at x = 10 and 10.45 m (the near and far side of a person, one object of
  // 24 points), steps 0.12 m a frame along y, not near a swaying surface, reported. At frame 12
  // they are hidden, and foliage shows where they were: two columns at x = 10.8 and 11 m, 0.2 m
  // along y from the walker's last place (within the handovers' gap of the walker's box), judged
  // near, their nearest return 0.76 m beyond the walker's (more than the 0.5 m tolerance). It
  // takes over the walker's track, and the segmenter drops it as foliage. With handover_gap 1, in
  // frame 13 the same foliage does not continue it: a track of its own, young and near a swaying
  // surface (isSwayingObject()). With 0 it keeps the walker's track and history (not swaying). Each
  // condition, varied alone, keeps the track: the foliage grown in frame 13 (the walker merged
  // with it again, a third column at x = 10.4 m), reported in frame 12, no further than 0.41 m
  // beyond the walker, with fewer points than the walker (one column), or a last object longer
  // than a person (handover_width 1.5 m: eleven columns 0.2 m apart).
  const RefinementConfig cfg = clusteringOnly();
  struct Case
  {
    const char* what;
    float gap, foliage_x;
    int foliage_depths, width;
    uint8_t verdict;
    bool grown, foliages_own;
  };
  const Case cases[] = {
      {"seen through, dropped", 1.f, 10.8f, 2, 1, kFoliageObject, false, true},
      {"handover_gap 0", 0.f, 10.8f, 2, 1, kFoliageObject, false, false},
      {"grown in frame 13", 1.f, 10.8f, 2, 1, kFoliageObject, true, false},
      {"reported in frame 12", 1.f, 10.8f, 2, 1, kReportedObject, false, false},
      {"0.41 m beyond the walker", 1.f, 10.45f, 2, 1, kFoliageObject, false, false},
      {"smaller than the walker", 1.f, 10.8f, 1, 1, kFoliageObject, false, false},
      {"longer than a person", 1.f, 10.8f, 2, 11, kFoliageObject, false, false},
  };
  const float last = -3.f + 0.12f * 11;  // the walker's last place
  for (const Case& c : cases)
  {
    TrackMemory memory;
    memory.handover_gap = c.gap;
    memory.handover_width = 1.5f;
    SpatialRefinement refinement(400, 100);
    for (int k = 0; k < 14; ++k)
    {
      std::vector<float> ys, xs;
      std::vector<uint8_t> judged, verdicts;
      auto object = [&](float y, const std::vector<float>& depths, int width, uint8_t near, uint8_t verdict) {
        for (float x : depths)
          for (int j = 0; j < width; ++j)
          {
            ys.push_back(y + 0.2f * j);
            xs.push_back(x);
            judged.push_back(near);
            verdicts.push_back(verdict);
          }
      };
      std::vector<float> foliage_depths{c.foliage_x};
      if (c.foliage_depths == 2)
        foliage_depths.push_back(c.foliage_x + 0.2f);
      if (k == 13 && c.grown)
        foliage_depths.push_back(10.4f);
      if (k < 12)
        object(-3.f + 0.12f * k, {10.f, 10.45f}, c.width, kNotNearSway, kReportedObject);
      else
        object(last + 0.2f, foliage_depths, c.width, kNearSway,
               k == 12 ? c.verdict : static_cast<uint8_t>(kFoliageObject));
      const std::vector<SpatialRefinement::ObjectChain> o =
          columnsFrame(&refinement, cfg, 0.1 * k, ys, judged, memory, &verdicts, nullptr, &xs);
      if (k == 12)
      {
        EXPECT_EQ(o[0].track, 13) << c.what << ": in its first frame it takes over the walker's track";
      }
      if (k < 13)
        continue;
      EXPECT_TRUE(o[0].sway_now) << c.what;
      EXPECT_EQ(o[0].track, c.foliages_own ? 1 : 14) << c.what;
      EXPECT_EQ(isSwayingObject(o[0], BackgroundModelConfig()), c.foliages_own) << c.what;
    }
  }
}

TEST(ObjectConfirmation, AWalkerWhoMergedWithFoliageForAFrameKeepsTheTrackWhenTheySplit)
{
  // A walker (three columns 0.2 m apart, one object of 36 points, stepping 0.12 m per frame, not
  // near a swaying surface) merges in frame 10 with a planter's swing of eleven columns reaching
  // 2 m beyond them: one object 2.7 m long, judged partly near, whose box centre lies 1.3 m ahead
  // of the walker's. In frame 11 they split: the walker, and one column of the planter judged
  // near, 0.05 m from the merged box's centre and 1 m from the walker. The merged object is wider
  // than handover_width, so the size test (handover_shrink) does not judge it, and the column's
  // box lies inside the merged one (handover_gap passes it). Measured from the merged box's
  // centre (centre_smoothing 1) the column takes the walker's track, with its history of frames
  // not near; from the track's smoothed centre (0.5, the default) the walker keeps it and the
  // column starts its own, near in its only frame.
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory smoothed, last_box;
  smoothed.handover_gap = last_box.handover_gap = 1.f;
  smoothed.handover_shrink = last_box.handover_shrink = 0.4f;
  smoothed.centre_smoothing = static_cast<float>(RefinementConfig().track_smoothing);  // 0.5, the default
  ASSERT_FLOAT_EQ(last_box.centre_smoothing, 1.f) << "TrackMemory's own default: the last box centre";
  SpatialRefinement with(400, 100), without(400, 100);
  for (int k = 0; k < 15; ++k)
  {
    const float walker = -3.f + 0.12f * k;
    std::vector<float> ys{walker, walker + 0.2f, walker + 0.4f};
    std::vector<uint8_t> judged(3, kNotNearSway);
    if (k == 10)
      for (int j = 0; j < 11; ++j)
      {
        ys.push_back(walker + 0.7f + 0.2f * j);  // 0.3 m beyond the walker: one cluster with it
        judged.push_back(kPartlyNearSway);     // (the merged object's judgement: its last column's)
      }
    if (k == 11)
    {
      ys.push_back(-0.5f);  // the merged box (-1.8 .. 0.9 m) had its centre at -0.45 m
      judged.push_back(kNearSway);
    }
    const std::vector<SpatialRefinement::ObjectChain> w = columnsFrame(&with, cfg, 0.1 * k, ys, judged, smoothed),
                                                      o = columnsFrame(&without, cfg, 0.1 * k, ys, judged, last_box);
    if (k == 0)
      continue;  // (confirmed from the second frame)
    EXPECT_EQ(w[0].hits, o[0].hits) << "frame " << k << ": the chains are the same either way";
    EXPECT_EQ(w[0].track, k + 1) << "frame " << k << ": the walker keeps its track";
    if (k < 11)
    {
      EXPECT_EQ(o[0].track, k + 1) << "frame " << k;
    }
    if (k == 11)
    {
      EXPECT_EQ(o[0].track, 1) << "measured from the merged box, the walker starts a new track";
      EXPECT_EQ(o[3].track, 12) << "and the planter's column takes theirs";
      EXPECT_FALSE(isSwayingObject(o[3], BackgroundModelConfig())) << "the walker's history exempts it";
      EXPECT_EQ(w[3].track, 1) << "from the smoothed centre, the column starts its own track";
      EXPECT_TRUE(w[3].sway_now);
      EXPECT_TRUE(isSwayingObject(w[3], BackgroundModelConfig())) << "near in its only frame: foliage";
      EXPECT_FALSE(isSwayingObject(w[0], BackgroundModelConfig()));
    }
  }
}

TEST(ObjectConfirmation, AFragmentNewBesideAWalkerWaitsForItsOwnSecondFrame)
{
  // Walkers (three columns 0.2 m apart, one object of 36 points, stepping 0.12 m per frame, not
  // near a swaying surface) and a tram (six columns 0.4 m apart, 2 m long, one object). In frames
  // 2 and 3 short tracks partly near a swaying surface show at four places and end there
  // (flicker_time 5 s: ObjectChain::flicker 1 for what shows there later). In frames 10 and 11
  // fragments show at those places:
  // - one column (12 points) 1.2 m beside the first walker: within the confirmation gate (15 m/s
  //   x 0.1 s plus the 0.5 m tolerance) of the walker's chain, which the walker's own object
  //   continues. With beside_width 1.5 m (and handover_shrink 0.4: 12 points are fewer than
  //   0.4 x 36) it is not confirmed in frame 10 and is from frame 11 on, its own second frame;
  //   with beside_width 0 it is confirmed at once;
  // - confirmed at once either way: one beside a third walker hidden in frame 10 (its chain goes on
  //   in no object, so it confirms the fragment, as the hidden-walker handover has it); a segment
  //   of the tram 1 m beyond its end (the tram is longer than 1.5 m); a part of two columns (24
  //   points, not fewer than 0.4 x 36) beside the second walker (a person splitting off keeps a
  //   larger share).
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory on, off;
  on.flicker_time = off.flicker_time = 5.0;
  on.flicker_young = off.flicker_young = 10;
  on.beside_width = 1.5f;
  on.handover_shrink = off.handover_shrink = 0.4f;
  SpatialRefinement with(400, 100), without(400, 100);
  const float hidden_at = 20.4f + 0.12f * 9;
  const auto places = [&](int k) {  // the four fragments' columns in frame k (10 or 11)
    const float step = 0.12f * k;
    return std::vector<float>{-2.6f + step + 1.2f, hidden_at + 1.2f, 32.f + step + 1.f, 8.4f + step + 1.2f,
                              8.6f + step + 1.2f};
  };
  for (int k = 0; k < 14; ++k)
  {
    const float step = 0.12f * k;
    std::vector<float> ys;
    for (float start : {-3.f, 8.f, 20.f})
      for (int c = 0; c < 3; ++c)
        ys.push_back(start == 20.f && k >= 10 ? -100.f - 0.2f * c  // the third walker is hidden (far away, in no gate)
                                               : start + step + 0.2f * c);
    for (int c = 0; c < 6; ++c)
      ys.push_back(30.f + step + 0.4f * c);
    std::vector<uint8_t> judged(ys.size(), kNotNearSway);
    const size_t fragment = ys.size();
    if (k == 2 || k == 3 || k == 10 || k == 11)
      for (float y : places(k < 10 ? 10 : k))
      {
        ys.push_back(y);
        judged.push_back(kPartlyNearSway);
      }
    const std::vector<SpatialRefinement::ObjectChain> w = columnsFrame(&with, cfg, 0.1 * k, ys, judged, on),
                                                      o = columnsFrame(&without, cfg, 0.1 * k, ys, judged, off);
    if (k == 0)
      continue;
    EXPECT_EQ(w[0].track, k + 1) << "frame " << k << ": the walkers keep their tracks";
    EXPECT_EQ(w[3].track, k + 1) << "frame " << k;
    EXPECT_EQ(w[9].track, k + 1) << "frame " << k << ": the tram keeps its track";
    if (k < 10 || k > 11)
      continue;
    if (k == 10)
    {
      EXPECT_EQ(o[fragment].flicker, 1) << "a short foliage track ended at its place";
      EXPECT_EQ(w[fragment].hits, 0) << "beside the walker, new: not confirmed in its first frame";
      EXPECT_EQ(o[fragment].hits, 11) << "beside_width 0: confirmed by the walker's chain at once";
    }
    else
    {
      EXPECT_GE(w[fragment].hits, 2) << "confirmed from its own second frame (the longest chain in its gate)";
      EXPECT_EQ(w[fragment].track, 2);
    }
    EXPECT_GE(w[fragment + 1].hits, 10) << "frame " << k << ": the hidden walker's chain confirms it";
    EXPECT_GE(w[fragment + 2].hits, 11) << "frame " << k << ": the tram's segment, beside a longer object";
    EXPECT_GE(w[fragment + 3].hits, 11) << "frame " << k << ": the larger part, 24 of the walker's 36 points";
  }
}

TEST(ObjectConfirmation, AFragmentNewBesideAWalkerWaitsOnlyWhereFoliageEnded)
{
  // As above, a fragment of one column 1.2 m beside a walker of three in frame 10, judged not near
  // this time: a short track partly near a swaying surface showed at its place in frames 2 and 3
  // and ended there (ObjectChain::flicker 1 with flicker_time 5 s), so with beside_width 1.5 m it
  // waits for its own second frame, whatever this frame says. Where nothing ended (flicker_time 0)
  // it is confirmed at once, judged not near or partly near, and so it is with handover_shrink 0
  // (the share test, and this rule with it, off).
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory ending, nothing, no_share;
  ending.beside_width = nothing.beside_width = 1.5f;
  ending.handover_shrink = nothing.handover_shrink = 0.4f;
  ending.flicker_time = 5.0;
  ending.flicker_young = 10;
  no_share = ending;
  no_share.handover_shrink = 0.f;
  SpatialRefinement counted(400, 100), uncounted(400, 100), unshared(400, 100), partly(400, 100);
  const float place = -2.6f + 0.12f * 10 + 1.2f;
  for (int k = 0; k < 12; ++k)
  {
    std::vector<float> ys;
    for (int c = 0; c < 3; ++c)
      ys.push_back(-3.f + 0.12f * k + 0.2f * c);
    std::vector<uint8_t> judged(3, kNotNearSway);
    if (k == 2 || k == 3 || k == 10 || k == 11)
    {
      ys.push_back(place);
      judged.push_back(k < 10 ? kPartlyNearSway : kNotNearSway);
    }
    std::vector<uint8_t> partly_judged = judged;
    if (k >= 10)
      partly_judged.back() = kPartlyNearSway;
    const double t = 0.1 * k;
    const std::vector<SpatialRefinement::ObjectChain> e = columnsFrame(&counted, cfg, t, ys, judged, ending),
                                                      n = columnsFrame(&uncounted, cfg, t, ys, judged, nothing),
                                                      u = columnsFrame(&unshared, cfg, t, ys, judged, no_share),
                                                      p = columnsFrame(&partly, cfg, t, ys, partly_judged, nothing);
    if (k == 10)
    {
      EXPECT_EQ(e[3].hits, 0) << "where foliage ended, new beside the walker: not confirmed yet";
      EXPECT_EQ(n[3].hits, 11) << "no flicker counted: confirmed by the walker's chain";
      EXPECT_EQ(p[3].hits, 11) << "judged partly near where nothing ended: confirmed by the walker's chain";
      EXPECT_EQ(u[3].hits, 11) << "handover_shrink 0: the rule is off";
    }
    if (k == 11)
    {
      EXPECT_GE(e[3].hits, 2) << "confirmed from its own second frame";
      EXPECT_EQ(e[3].track, 2);
      EXPECT_EQ(e[3].flicker, 1) << "the short track that ended at its place";
    }
  }
}

TEST(ObjectConfirmation, AFragmentNewAboveAWalkerOrBesideANewFragmentWaitsForItsOwnSecondFrame)
{
  // Short tracks partly near a swaying surface show in frames 2 and 3 at the places below and end
  // there (flicker_time 5 s: ObjectChain::flicker 1 for what shows there later). A walker of one
  // column (12 points, 0-1.65 m high) steps 0.12 m per frame along y from y = -3 m.
  // - Above the walker: in frames 10 and 11 a column of 12 points 1.2 m above the walker's top (a
  //   crown's fragment over a walker of a few points): as many points as the walker, so the share
  //   test does not judge it, but its box lies more than a metre above the walker's. With
  //   beside_width 1.5 m it is not confirmed in frame 10 and is from frame 11 on; the same column
  //   beside the walker at the walker's height is confirmed at once, and so is the one above with
  //   beside_width 0.
  // - Beside a new fragment: at y = 10 m a fragment shows from frame 9 on (new, unconfirmed in
  //   frame 9), and in frames 10 and 11 another 1.2 m beside it. The longest chain in the second's
  //   gate is the first's of frame 9, not confirmed itself, and the first's own object continues
  //   it: with beside_width 1.5 m the second waits for its own second frame; with beside_width 0,
  //   or where nothing ended (flicker_time 0), it is confirmed at once.
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory on, off, nothing;
  on.flicker_time = off.flicker_time = 5.0;
  on.flicker_young = off.flicker_young = nothing.flicker_young = 10;
  on.beside_width = nothing.beside_width = 1.5f;
  on.handover_shrink = off.handover_shrink = nothing.handover_shrink = 0.4f;
  SpatialRefinement with(400, 100), without(400, 100), uncounted(400, 100), level(400, 100);
  const float walker_at10 = -3.f + 0.12f * 10, walker_at11 = -3.f + 0.12f * 11;
  for (int k = 0; k < 13; ++k)
  {
    const float walker = -3.f + 0.12f * k;
    std::vector<float> ys = {walker}, bases = {0.f};
    std::vector<uint8_t> judged = {kNotNearSway};
    auto add = [&](float y, float base, uint8_t j) {
      ys.push_back(y);
      bases.push_back(base);
      judged.push_back(j);
    };
    const size_t above = ys.size(), first = above + 1, second = above + 2;
    if (k == 2 || k == 3)  // the short foliage tracks that end at the places
    {
      add(walker_at10, 2.85f, kPartlyNearSway);
      add(10.f, 0.f, kPartlyNearSway);
      add(11.2f, 0.f, kPartlyNearSway);
    }
    if (k >= 10 && k <= 11)
      add(k == 10 ? walker_at10 : walker_at11, 2.85f, kNotNearSway);
    if (k >= 9)
    {
      if (k < 10)
        add(-50.f, 0.f, kNotNearSway);  // (keeps the indices: a column far from everything)
      add(10.f, 0.f, kNotNearSway);
      if (k >= 10 && k <= 11)
        add(11.2f, 0.f, kNotNearSway);
    }
    std::vector<float> level_ys = ys, level_bases = bases;
    if (k >= 10 && k <= 11)
    {
      level_ys[above] = walker + 1.2f;  // beside the walker at its height instead
      level_bases[above] = 0.f;
    }
    const double t = 0.1 * k;
    using Chains = std::vector<SpatialRefinement::ObjectChain>;
    const Chains w = columnsFrame(&with, cfg, t, ys, judged, on, nullptr, &bases),
                 o = columnsFrame(&without, cfg, t, ys, judged, off, nullptr, &bases),
                 n = columnsFrame(&uncounted, cfg, t, ys, judged, nothing, nullptr, &bases),
                 l = columnsFrame(&level, cfg, t, level_ys, judged, on, nullptr, &level_bases);
    if (k == 0)
      continue;
    EXPECT_EQ(w[0].track, k + 1) << "frame " << k << ": the walker keeps its track";
    if (k == 10)
    {
      EXPECT_EQ(o[above].flicker, 1) << "a short foliage track ended at its place";
      EXPECT_EQ(w[above].hits, 0) << "above the walker, new: not confirmed in its first frame";
      EXPECT_EQ(o[above].hits, 11) << "beside_width 0: confirmed by the walker's chain at once";
      EXPECT_EQ(l[above].hits, 11) << "beside the walker at its height, as many points: confirmed at once";
      EXPECT_EQ(w[first].track, 2) << "the first fragment keeps its own track";
      EXPECT_EQ(o[second].flicker, 1);
      EXPECT_EQ(w[second].hits, 0) << "beside a new fragment that its own object continues: not confirmed yet";
      EXPECT_EQ(o[second].hits, 2) << "beside_width 0: confirmed by the first fragment's chain";
      EXPECT_EQ(n[second].hits, 2) << "no flicker counted: confirmed by the first fragment's chain";
    }
    if (k == 11)
    {
      EXPECT_GE(w[above].hits, 2) << "confirmed from its own second frame";
      EXPECT_EQ(w[above].track, 2);
      EXPECT_GE(w[second].hits, 2) << "confirmed from its own second frame";
      EXPECT_EQ(w[second].track, 2);
    }
  }
}

TEST(ObjectConfirmation, AFragmentAboveAWalkerHiddenUnderTheCrownWaitsForItsOwnSecondFrame)
{
  // A walker of three columns (36 points, 0-1.65 m high, 0.4 m wide) steps 0.12 m per frame along
  // y from y = -3 m, not near a swaying surface, and is hidden from frame 10 on: no object
  // continues their track. Short tracks partly near a swaying surface show in frames 2 and 3 at the
  // place below and end there (ObjectChain::flicker 1 for what shows there later). In frames 10
  // and 11 a column partly near shows there, apart from the walker's last box by more than the
  // handovers' gap (so it starts a track of its own):
  // - 1.2 m above the walker's top (a crown's fragment over a walker hidden under the crown): with
  //   beside_width 1.5 m the hidden walker's chain does not confirm it, and nothing else in its gate
  //   does: it waits for its own second frame; with beside_width 0 the walker's chain confirms it
  //   at once;
  // - at the walker's height, 1.2 m beside them (a third of their points, so the share test judges
  //   it): the hidden walker's chain still confirms it at once (it may be a part of them).
  const RefinementConfig cfg = clusteringOnly();
  TrackMemory on, off;
  on.flicker_time = off.flicker_time = 5.0;
  on.flicker_young = off.flicker_young = 10;
  on.handover_gap = off.handover_gap = 1.f;
  on.handover_width = off.handover_width = 1.5f;
  on.handover_shrink = off.handover_shrink = 0.4f;
  on.beside_width = 1.5f;
  const float last = -3.f + 0.12f * 9;  // the walker's last place
  struct Case
  {
    const char* what;
    const TrackMemory* memory;
    float y, base;
    int first_hits;
  };
  const Case cases[] = {
      {"above the hidden walker", &on, last + 0.2f, 2.85f, 0},
      {"above the hidden walker, beside_width 0", &off, last + 0.2f, 2.85f, 11},
      {"beside the hidden walker at their height", &on, last + 1.6f, 0.f, 11},
  };
  for (const Case& c : cases)
  {
    SpatialRefinement refinement(400, 100);
    for (int k = 0; k < 13; ++k)
    {
      std::vector<float> ys, bases;
      std::vector<uint8_t> judged;
      if (k < 10)
        for (int j = 0; j < 3; ++j)
        {
          ys.push_back(-3.f + 0.12f * k + 0.2f * j);
          bases.push_back(0.f);
          judged.push_back(kNotNearSway);
        }
      if (k == 2 || k == 3 || k == 10 || k == 11)  // the short foliage tracks, then the fragment
      {
        ys.push_back(c.y);
        bases.push_back(c.base);
        judged.push_back(kPartlyNearSway);
      }
      const size_t fragment = ys.size() - 1;
      const std::vector<SpatialRefinement::ObjectChain> o =
          columnsFrame(&refinement, cfg, 0.1 * k, ys, judged, *c.memory, nullptr, &bases);
      if (k == 10)
      {
        EXPECT_EQ(o[fragment].hits, c.first_hits) << c.what << " (0: not confirmed)";
        if (c.first_hits > 0)  // (an object not confirmed has no chain to read)
        {
          EXPECT_EQ(o[fragment].track, 1) << c.what << ": a track of its own";
          EXPECT_EQ(o[fragment].flicker, 1) << c.what << ": a short foliage track ended at its place";
        }
      }
      if (k == 11)
      {
        EXPECT_GE(o[fragment].hits, 2) << c.what << ": confirmed from its own second frame";
        EXPECT_EQ(o[fragment].track, 2) << c.what;
      }
    }
  }
}

TEST(ObjectConfirmation, TheFoliageDecisionJudgesYoungTracksByThisFrameAndEstablishedOnesByTheirHistory)
{
  // isSwayingObject() with the defaults (sway_object_hits 10, sway_object_memory 20,
  // sway_object_share 0.5, sway_flicker_count 3).
  const BackgroundModelConfig model;
  auto track = [](int length, bool near, bool partly, float share, int flicker) {
    SpatialRefinement::ObjectChain h;
    h.track = length;
    h.hits = length;
    h.sway_now = near;
    h.partly_near = near || partly;
    h.sway_share = share;
    h.flicker = flicker;
    return h;
  };
  // Young (followed 1-9 frames): this frame decides.
  EXPECT_TRUE(isSwayingObject(track(1, true, false, 1.f, 0), model));
  EXPECT_TRUE(isSwayingObject(track(9, true, false, 0.f, 0), model)) << "young and near: the history does not matter";
  EXPECT_FALSE(isSwayingObject(track(9, false, true, kNotNearTrackShare, 2), model)) << "partly near with 2 endings around";
  EXPECT_TRUE(isSwayingObject(track(9, false, true, 0.f, 3), model)) << "partly near where 3 short tracks ended";
  EXPECT_FALSE(isSwayingObject(track(5, false, false, kNotNearTrackShare, 50), model)) << "not near at all";
  // ... unless its frames were near in more than kNotNearTrackShare of them (young: their mean).
  EXPECT_TRUE(isSwayingObject(track(7, false, false, 6.f / 7.f, 0), model)) << "six frames near, then not near";
  EXPECT_TRUE(isSwayingObject(track(8, false, true, 7.f / 8.f, 0), model)) << "seven frames near, then partly near";
  EXPECT_FALSE(isSwayingObject(track(5, false, false, 4.f / 5.f, 0), model)) << "four of five is not above 0.8";
  // Established (10 frames and more): the track's recent frames decide.
  EXPECT_FALSE(isSwayingObject(track(10, true, false, 0.5f, 0), model)) << "near now, half its frames near: a walker by a tree";
  EXPECT_TRUE(isSwayingObject(track(10, true, false, 0.55f, 0), model));
  EXPECT_FALSE(isSwayingObject(track(200, false, true, 0.55f, 0), model)) << "partly near: the higher bar";
  EXPECT_FALSE(isSwayingObject(track(200, false, true, kPartlyNearTrackShare, 0), model));
  EXPECT_TRUE(isSwayingObject(track(200, false, true, 0.9f, 0), model)) << "a canopy's track, near in most frames";
  EXPECT_FALSE(isSwayingObject(track(200, false, false, kNotNearTrackShare, 0), model)) << "not near in this frame";
  EXPECT_TRUE(isSwayingObject(track(200, false, false, 0.85f, 0), model))
      << "not near in this frame, but near in almost all of its recent ones: leaving the record's reach";
  EXPECT_FALSE(isSwayingObject(track(12, false, true, 0.f, 9), model)) << "endings around count for young tracks only";
  // A new track partly near, split off a track near in most of its frames (ObjectChain::split_share).
  auto split = [&](int length, bool partly, float split_share) {
    SpatialRefinement::ObjectChain h = track(length, false, partly, 0.f, 0);
    h.split_share = split_share;
    return h;
  };
  EXPECT_TRUE(isSwayingObject(split(1, true, 0.9f), model)) << "a canopy's fragment splitting off the canopy's track";
  EXPECT_FALSE(isSwayingObject(split(1, true, 0.5f), model)) << "half of its frames is not most";
  EXPECT_FALSE(isSwayingObject(split(1, false, 1.f), model)) << "not near at all: a person beside a canopy's fragment";
  EXPECT_FALSE(isSwayingObject(split(1, true, 0.f), model)) << "a person's part splitting off the person's track";
  EXPECT_FALSE(isSwayingObject(split(2, true, 1.f), model)) << "from its second frame its own track decides";
  // ... or split off one near in more than sway_split_flicker_share of its frames where a short
  // foliage track ended (ObjectChain::flicker), near or not.
  // A piece of what it split from: no more points than that object (ObjectChain::split_points).
  auto split_where_ending = [&](int length, float split_share, int flicker, uint32_t points = 5, uint32_t from = 20) {
    SpatialRefinement::ObjectChain h = split(length, false, split_share);
    h.flicker = flicker;
    h.points = points;
    h.split_points = from;
    return h;
  };
  const float bar = static_cast<float>(model.sway_split_flicker_share);
  EXPECT_TRUE(isSwayingObject(split_where_ending(1, 1.f, 1), model))
      << "a crown's fragment at the far end of its swing";
  EXPECT_FALSE(isSwayingObject(split_where_ending(1, bar, 1), model)) << "the bar itself is not above it";
  EXPECT_FALSE(isSwayingObject(split_where_ending(1, 1.f, 0), model)) << "no foliage track ended around it";
  EXPECT_FALSE(isSwayingObject(split_where_ending(1, 0.f, 4), model))
      << "a person's part splitting off the person's track";
  EXPECT_FALSE(isSwayingObject(split_where_ending(2, 1.f, 2), model)) << "from its second frame its own track decides";
  EXPECT_TRUE(isSwayingObject(split_where_ending(1, 1.f, 1, 20, 20), model)) << "as large as what it split from";
  EXPECT_FALSE(isSwayingObject(split_where_ending(1, 1.f, 2, 98, 16), model))
      << "a walker stepping out from behind the foliage, larger than the fragment they leave";
  BackgroundModelConfig no_split_where_ending;
  no_split_where_ending.sway_split_flicker_share = 1.0;  // off: no share is above 1
  EXPECT_FALSE(isSwayingObject(split_where_ending(1, 1.f, 1), no_split_where_ending));
  EXPECT_TRUE(isSwayingObject(split(1, true, 1.f), no_split_where_ending)) << "the partly-near split stays";
  // A higher sway_object_share raises the partly-near bar with it.
  BackgroundModelConfig strict;
  strict.sway_object_share = 0.95;
  EXPECT_FALSE(isSwayingObject(track(200, false, true, 0.9f, 0), strict));
  EXPECT_TRUE(isSwayingObject(track(200, false, true, 0.96f, 0), strict));
  EXPECT_FALSE(isSwayingObject(track(200, false, false, 0.9f, 0), strict)) << "and the not-near bar";
  EXPECT_TRUE(isSwayingObject(track(200, false, false, 0.96f, 0), strict));
  BackgroundModelConfig off;
  off.sway_object_share = 1.0;  // the foliage test off: no share is above 1
  EXPECT_FALSE(isSwayingObject(track(200, false, false, 1.f, 0), off));
  EXPECT_FALSE(isSwayingObject(track(7, false, true, 1.f, 0), off));
  EXPECT_FALSE(isSwayingObject(split(1, true, 1.f), off));
  // sway_object_memory 0: established tracks are never judged; sway_object_hits 0: every track is young.
  BackgroundModelConfig forgetful;
  forgetful.sway_object_memory = 0;
  EXPECT_FALSE(isSwayingObject(track(200, true, false, 1.f, 0), forgetful));
  EXPECT_TRUE(isSwayingObject(track(5, true, false, 0.f, 0), forgetful));
  BackgroundModelConfig every_frame;
  every_frame.sway_object_hits = 0;
  EXPECT_TRUE(isSwayingObject(track(500, true, false, 0.f, 0), every_frame));
  EXPECT_TRUE(isSwayingObject(track(500, false, true, 0.f, 3), every_frame));
  EXPECT_FALSE(isSwayingObject(track(500, false, false, 1.f, 0), every_frame)) << "judged by this frame alone";
  EXPECT_FALSE(isSwayingObject(track(200, false, false, 1.f, 0), forgetful)) << "established: never judged";
  // Leaving foliage (leavingFoliage(), sway_hold_growth 1): a young track never reported before,
  // near a swaying surface or dropped as foliage in an earlier frame, where a short foliage track
  // ended (flicker) or near in every earlier frame, is held for this frame while it has no more
  // points than before, give or take the scan pattern's few (kHoldSlackPoints). The segmenter
  // holds it after every foliage test, so isSwayingObject() itself does not.
  auto leaving = [&](int length, bool hidden, bool foliage, uint32_t points, uint32_t before, int flicker = 1) {
    SpatialRefinement::ObjectChain h = track(length, false, false, 0.f, flicker);
    h.hidden_before = hidden;
    h.foliage_before = foliage;
    h.points = points;
    h.points_before = before;
    return h;
  };
  EXPECT_TRUE(leavingFoliage(leaving(3, true, true, 6, 9), model)) << "a fragment shrinking as it leaves";
  EXPECT_TRUE(leavingFoliage(leaving(2, true, true, 9, 9), model)) << "the same size";
  EXPECT_FALSE(isSwayingObject(leaving(3, true, true, 6, 9), model)) << "held by the segmenter, not here";
  EXPECT_TRUE(leavingFoliage(leaving(3, true, true, 6, 4), model)) << "4 -> 6 points: the scan pattern's few more";
  EXPECT_TRUE(leavingFoliage(leaving(3, true, true, 12, 9), model)) << "9 -> 12 points";
  EXPECT_FALSE(leavingFoliage(leaving(3, true, true, 13, 9), model)) << "grown: a person stepping out";
  EXPECT_FALSE(leavingFoliage(leaving(3, true, true, 24, 12), model)) << "grown: one column to two";
  EXPECT_FALSE(leavingFoliage(leaving(4, false, true, 6, 9), model)) << "reported (or held) before";
  EXPECT_FALSE(leavingFoliage(leaving(3, true, false, 6, 9), model))
      << "never near nor dropped as foliage: a person's first frames, not confirmed yet";
  // ... unless every earlier object was unconfirmed where sway_hold_flicker_count short foliage
  // tracks ended (leaving foliage where foliage keeps ending): the bush's fragments there.
  const int ending = model.sway_hold_flicker_count;
  EXPECT_TRUE(leavingFoliage(leaving(2, true, false, 12, 92, ending), model))
      << "a bush's fragment where its fragments keep ending, unconfirmed in its first frame, shrinking";
  EXPECT_TRUE(leavingFoliage(leaving(2, true, false, 92, 92, ending), model)) << "the same size";
  EXPECT_FALSE(leavingFoliage(leaving(2, true, false, 96, 92, ending), model)) << "grown: a person stepping out";
  EXPECT_FALSE(leavingFoliage(leaving(2, true, false, 12, 92, ending - 1), model))
      << "fewer foliage tracks ended around it";
  EXPECT_FALSE(leavingFoliage(leaving(2, false, false, 12, 92, ending), model)) << "reported (or held) before";
  BackgroundModelConfig no_ending_hold;
  no_ending_hold.sway_hold_flicker_count = 0;
  EXPECT_FALSE(leavingFoliage(leaving(2, true, false, 12, 92, 7), no_ending_hold)) << "sway_hold_flicker_count 0: off";
  EXPECT_TRUE(leavingFoliage(leaving(3, true, true, 6, 9), no_ending_hold)) << "the hold itself stays";
  EXPECT_FALSE(leavingFoliage(leaving(1, false, false, 6, 0), model)) << "a new track has no earlier frame";
  EXPECT_FALSE(leavingFoliage(leaving(3, true, true, 6, 9, 0), model))
      << "no foliage track ended around it, not near in every earlier frame: a person leaving a dust cloud";
  SpatialRefinement::ObjectChain near_each = leaving(3, true, true, 6, 9, 0);
  near_each.near_before = true;
  near_each.sway_frames = 2;
  EXPECT_TRUE(leavingFoliage(near_each, model)) << "near in every earlier frame: no ending needed";
  near_each.sway_frames = 1;
  EXPECT_FALSE(leavingFoliage(near_each, model)) << "near in its previous frame only";
  EXPECT_FALSE(leavingFoliage(leaving(model.sway_object_hits, true, true, 6, 9), model)) << "established";
  BackgroundModelConfig no_hold, wider;
  no_hold.sway_hold_growth = 0.0;
  wider.sway_hold_growth = 1.5;
  EXPECT_FALSE(leavingFoliage(leaving(3, true, true, 6, 9), no_hold)) << "sway_hold_growth 0: off";
  EXPECT_TRUE(leavingFoliage(leaving(3, true, true, 16, 9), wider)) << "within 1.5 times, and the few";
  EXPECT_FALSE(leavingFoliage(leaving(3, true, true, 17, 9), wider));
}

TEST(ObjectConfirmation, ATrackCarriesWhetherItWasEverReportedOrFoliageAndItsSize)
{
  // Columns of 12 points at x = 10 m, the verdicts recorded as the segmenter records them
  // (recordVerdicts(); confirmed from the second frame):
  // - y = 0, a canopy's fragment: near a swaying surface in frames 0-3, dropped as foliage in 1-3;
  // - y = 5, a person in a bush: the same while merged with it, one column more from frame 4;
  // - y = 10, a fragment never near, dropped by another test (recurring surfaces) in frames 1-3
  //   (no foliage track ends here: it is held only as if one had, its flicker set to 1);
  // - y = 15, a fragment never near, reported in frame 1 and dropped in frames 2 and 3.
  // Frame 4 holds the first (near in every earlier frame) and the third (where a foliage track
  // ended), for that frame only (leavingFoliage()); the person,
  // grown, and the fourth, reported before, are not held. (In frames 1-3 the foliage tests drop
  // the first three before the hold is asked.)
  const RefinementConfig cfg = clusteringOnly();
  const BackgroundModelConfig model;  // sway_hold_growth 1
  BackgroundModelConfig off;
  off.sway_hold_growth = 0.0;
  SpatialRefinement refinement(400, 100);
  for (int k = 0; k < 7; ++k)
  {
    const bool out = k >= 4;
    std::vector<float> ys = {0.f, 5.f};
    if (out)
      ys.push_back(5.2f);  // the person's second column
    ys.push_back(10.f);
    ys.push_back(15.f);
    const size_t third = ys.size() - 2, fourth = ys.size() - 1;
    std::vector<uint8_t> judged(ys.size(), kNotNearSway);
    judged[0] = judged[1] = out ? kNotNearSway : kNearSway;
    const uint8_t dropped = k >= 1 && k <= 3 ? kFoliageObject : kReportedObject;  // (frames 1-3)
    std::vector<uint8_t> verdicts(ys.size(), dropped);
    verdicts[0] = verdicts[third] = k == 4 ? static_cast<uint8_t>(kHeldObject) : dropped;
    verdicts[fourth] = k == 2 || k == 3 ? kFoliageObject : kReportedObject;
    const std::vector<SpatialRefinement::ObjectChain> c =
        columnsFrame(&refinement, cfg, 0.1 * k, ys, judged, TrackMemory(), &verdicts);
    if (k == 0)
      continue;  // (confirmed from the second frame)
    EXPECT_EQ(c[0].track, k + 1) << "frame " << k;
    EXPECT_EQ(c[0].points, 12u);
    EXPECT_EQ(c[0].points_before, 12u) << "frame " << k << ": its previous object's points";
    EXPECT_EQ(c[0].hidden_before, k <= 4) << "frame " << k << ": held in frame 4";
    EXPECT_TRUE(c[0].foliage_before) << "frame " << k << ": near in frame 0";
    EXPECT_EQ(c[0].near_before, k <= 4) << "frame " << k << ": its previous object was near";
    EXPECT_FALSE(c[third].near_before) << "frame " << k;
    EXPECT_EQ(c[1].points, out ? 24u : 12u) << "frame " << k;
    EXPECT_EQ(c[1].points_before, k == 4 ? 12u : c[1].points) << "frame " << k;
    EXPECT_EQ(c[1].hidden_before, k <= 4) << "frame " << k << ": reported from frame 4";
    EXPECT_EQ(c[third].hidden_before, k <= 4) << "frame " << k;
    EXPECT_EQ(c[third].foliage_before, k >= 2) << "frame " << k << ": dropped from frame 1, never near";
    EXPECT_EQ(c[fourth].hidden_before, k <= 1) << "frame " << k << ": reported in frame 1";
    EXPECT_EQ(c[fourth].foliage_before, k >= 3) << "frame " << k << ": dropped from frame 2";
    EXPECT_FALSE(leavingFoliage(c[fourth], model)) << "frame " << k << ": reported before (or, in frame 1, never foliage)";
    if (!out)
      continue;
    EXPECT_EQ(leavingFoliage(c[0], model), k == 4) << "frame " << k << ": held for its first frame out only";
    EXPECT_FALSE(leavingFoliage(c[0], off)) << "frame " << k << ": sway_hold_growth 0";
    EXPECT_FALSE(leavingFoliage(c[1], model)) << "frame " << k << ": the person grew as they came out";
    EXPECT_FALSE(leavingFoliage(c[third], model)) << "frame " << k << ": no foliage track ended around it";
    SpatialRefinement::ObjectChain ended = c[third];
    ended.flicker = 1;
    EXPECT_EQ(leavingFoliage(ended, model), k == 4) << "frame " << k << ": what another test dropped";
  }
  // A verdict list that does not hold one verdict per reported object is ignored: both objects
  // of frame 1 stay reported.
  SpatialRefinement fresh(400, 100);
  const std::vector<float> two = {0.f, 5.f};
  const std::vector<uint8_t> near(2, kNearSway);
  columnsFrame(&fresh, cfg, 0.0, two, near, TrackMemory());
  columnsFrame(&fresh, cfg, 0.1, two, near, TrackMemory());
  fresh.recordVerdicts(std::vector<uint8_t>(1, kFoliageObject));
  fresh.recordVerdicts(std::vector<uint8_t>(3, kFoliageObject));
  const std::vector<SpatialRefinement::ObjectChain> c = columnsFrame(&fresh, cfg, 0.2, two, near, TrackMemory());
  EXPECT_FALSE(c[0].hidden_before);
  EXPECT_FALSE(c[1].hidden_before);
  EXPECT_TRUE(c[0].foliage_before) << "near in frames 0 and 1";
}

TEST(ObjectConfirmation, AStormOfRecurringClustersKeepsTheEndedTracksBounded)
{
  // 3,000 clusters (a 60 x 50 grid, 3 m apart) shown every third frame, each judged partly near a
  // swaying surface, with ended tracks remembered for 600 s: every appearance is a short track that
  // ends (0.3 s > confirm_time), 3,000 endings per appearance. After 40 appearances (120,000
  // endings) the memory holds the newest kMaxEndedTracks, and every cluster counts the ones at its
  // place among them (33 or 34 of its 39 earlier appearances: 100,000 / 3,000).
  const int clusters = 3000;
  PointBuffer f;
  std::vector<int32_t> pixel, touched;
  std::vector<float> range;
  clusterGrid(clusters, &f, &pixel, &range, &touched);
  RefinementConfig cfg = clusteringOnly();
  cfg.confirm_hits = 2;  // (the default) the first frame of each appearance is not confirmed
  TrackMemory memory;
  memory.flicker_time = 600.0;
  SpatialRefinement refinement(600, 600);
  const XyzOffsets xyz = xyzOffsets(f.layout);
  std::vector<uint8_t> near(clusters, kPartlyNearSway);
  for (int appearance = 0; appearance < 41; ++appearance)
  {
    std::vector<uint8_t> labels(pixel.size(), 1);
    RefinementReport report = refinement.apply(cfg, pixel, range, touched, f.data.data(), f.layout.point_step, xyz,
                                               &labels);
    ASSERT_EQ(report.clusters, static_cast<size_t>(clusters));
    refinement.confirm(cfg, 0.3 * appearance, range, f.data.data(), f.layout.point_step, xyz, &labels, &report,
                       &near, memory);
    EXPECT_EQ(report.clusters, 0u) << "each appearance starts a new chain: its first frame is not confirmed";
    EXPECT_LE(refinement.endedTracks(), SpatialRefinement::kMaxEndedTracks);
  }
  EXPECT_EQ(refinement.endedTracks(), SpatialRefinement::kMaxEndedTracks) << "40 x 3,000 endings, capped";
  // One more frame 0.1 s later continues every track: each object reports what its place has seen.
  std::vector<uint8_t> labels(pixel.size(), 1);
  RefinementReport report =
      refinement.apply(cfg, pixel, range, touched, f.data.data(), f.layout.point_step, xyz, &labels);
  refinement.confirm(cfg, 0.3 * 40 + 0.1, range, f.data.data(), f.layout.point_step, xyz, &labels, &report, &near,
                     memory);
  ASSERT_EQ(report.clusters, static_cast<size_t>(clusters));
  for (const SpatialRefinement::ObjectChain& c : refinement.objectChains())
  {
    EXPECT_EQ(c.track, 2);
    EXPECT_GE(c.flicker, 33);
    EXPECT_LE(c.flicker, 34);
  }
}
