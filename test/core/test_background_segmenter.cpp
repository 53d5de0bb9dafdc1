// Segmenter tests: labelled output, synthetic scenes with ground truth, the real static scene, bad input.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "test_data.h"

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/evaluation.h"
#include "livox_surveillance/pcd_io.h"
#include "synthetic_scene.h"

using namespace livox_surveillance;
using livox_surveillance_test::Box;
using livox_surveillance_test::SyntheticScene;

namespace
{
constexpr int64_t kFrameNs = 100000000;

using livox_surveillance_test::dataDir;

LatticeSpec smallLattice() { return makeLattice("test", 60.0, 40.0, 240, 160); }

Confusion score(const PointBuffer& frame, const SegmentationResult& r)
{
  Confusion c;
  const uint32_t gt = frame.layout.fields[frame.layout.find("gt_label")].offset;
  for (size_t i = 0; i < frame.size(); ++i)
    c.add(r.labels[i] == kForeground, frame.point(i)[gt] != 0);
  return c;
}
}  // namespace

TEST(BackgroundSegmenter, LabeledCloudKeepsEveryFieldAndTheOrder)
{
  SyntheticScene scene(smallLattice());
  BackgroundSegmenter seg(smallLattice(), SegmenterConfig());
  const PointBuffer f = scene.frame(500, {});
  const SegmentationResult r = seg.segment(f, 0, "livox");
  const PointBuffer lab = makeLabeledCloud(f.layout, f.data.data(), f.size(), r);
  ASSERT_EQ(lab.size(), f.size());
  for (size_t k = 0; k < f.layout.fields.size(); ++k)
    EXPECT_EQ(lab.layout.fields[k], f.layout.fields[k]);
  const int li = lab.layout.find(kLabelField);
  ASSERT_GE(li, 0);
  EXPECT_EQ(lab.layout.fields[li].datatype, kUint8);
  for (size_t i = 0; i < f.size(); ++i)
  {
    EXPECT_EQ(std::memcmp(lab.point(i), f.point(i), f.layout.point_step - 3), 0) << i;  // all input bytes
    EXPECT_EQ(lab.point(i)[lab.layout.fields[li].offset], r.labels[i]);
  }
  const PointBuffer fg = selectByLabel(lab, kForeground), bg = selectByLabel(lab, kBackground);
  EXPECT_EQ(fg.size(), r.foreground);
  EXPECT_EQ(fg.size() + bg.size(), f.size());
  // A cloud that already has a label of another type is refused, not silently reinterpreted.
  PointBuffer bad = f;
  bad.layout.fields.back().name = kLabelField;
  bad.layout.fields.back().datatype = kFloat32;
  EXPECT_THROW(makeLabeledCloud(bad.layout, bad.data.data(), bad.size(), r), std::invalid_argument);
}

TEST(BackgroundSegmenter, WalkingPedestriansAreFoundOnASyntheticScene)
{
  const LatticeSpec lat = smallLattice();
  SyntheticScene scene(lat);
  BackgroundSegmenter seg(lat, SegmenterConfig());
  Confusion after_warmup, raw;
  int empty_frames_with_objects = 0, frames_with_two = 0;
  for (int i = 0; i < 300; ++i)
  {
    std::vector<Box> boxes;
    if (i >= 100)
    {
      const float s = (i - 100) * 0.1f;
      boxes.push_back(scene.pedestrian(7.f, -3.f + 1.2f * s * 0.5f));
      boxes.push_back(scene.pedestrian(9.f, 3.f - 1.0f * s * 0.5f));
    }
    const PointBuffer f = scene.frame(4000, boxes);
    const SegmentationResult r = seg.segment(f, i * kFrameNs, "livox");
    ASSERT_EQ(r.status, SegmentationResult::kOk);
    if (i >= 100)
      after_warmup += score(f, r);
    // The refinement's clusters are the objects of the frame: none in the empty scene, two while
    // both pedestrians are in view (the first leaves the field of view at ~22 s), none when both
    // have left (~27 s).
    if ((i >= 50 && i < 100) || i >= 280)
      empty_frames_with_objects += r.refinement.clusters > 0;
    if (i >= 110 && i < 220)
      frames_with_two += r.refinement.clusters == 2;
  }
  EXPECT_LE(empty_frames_with_objects, 2) << "of 70 frames without objects";
  EXPECT_GE(frames_with_two, 104) << "of 110 frames with two pedestrians";
  EXPECT_GT(after_warmup.tp, 1000u);
  EXPECT_GE(after_warmup.f1(), 0.9) << "precision " << after_warmup.precision() << " recall " << after_warmup.recall();
}

TEST(BackgroundSegmenter, StoppingPedestrianIsAbsorbedAndTheWallBehindRestoredWithinASecond)
{
  const LatticeSpec lat = smallLattice();
  SyntheticScene scene(lat, 11);
  SegmenterConfig cfg;
  cfg.model.absorb_time = 4.0;
  BackgroundSegmenter seg(lat, cfg);
  // 10 s of empty scene, walk in for 2 s, stand still for absorb_time + 3 s, walk off sideways.
  const double t_stop = 12.0, t_go = t_stop + cfg.model.absorb_time + 3.0;
  const Box standing = scene.pedestrian(8.f, 0.f);
  double fg_just_before_absorb = -1, fg_after_absorb = -1, wall_bg_1s_after = -1;
  for (int i = 0; i * 0.1 < t_go + 3.0; ++i)
  {
    const double t = i * 0.1;
    std::vector<Box> boxes;
    if (t >= 10.0 && t < t_stop)
      boxes.push_back(scene.pedestrian(8.f, static_cast<float>(-2.0 + (t - 10.0))));
    else if (t >= t_stop && t < t_go)
      boxes.push_back(standing);
    else if (t >= t_go && t < t_go + 1.5)
      boxes.push_back(scene.pedestrian(8.f, static_cast<float>(3.0 * (t - t_go) + 0.6)));
    const PointBuffer f = scene.frame(6000, boxes);
    const SegmentationResult r = seg.segment(f, static_cast<int64_t>(std::llround(t * 1e9)), "livox");
    const Confusion c = score(f, r);
    if (std::getenv("SEG_DEBUG"))
      std::cout << t << " recall " << c.recall() << " fg " << r.foreground << " removed " << r.refinement.removed << " added " << r.refinement.added << std::endl;
    if (std::fabs(t - (t_stop + cfg.model.absorb_time - 1.0)) < 0.05)
      fg_just_before_absorb = c.recall();
    if (std::fabs(t - (t_stop + cfg.model.absorb_time + 1.0)) < 0.05)
      fg_after_absorb = c.recall();
    if (std::fabs(t - (t_go + 1.0)) < 0.05)
    {
      // Points now hitting the wall where the pedestrian stood must be background.
      size_t behind = 0, behind_fg = 0;
      for (size_t k = 0; k < f.size(); ++k)
      {
        const float y = readAt<float>(f.point(k), 4), x = readAt<float>(f.point(k), 0),
                    z = readAt<float>(f.point(k), 8);
        const float sy = y * 8.f / x, sz = z * 8.f / x;  // where its ray crossed the standing box
        if (f.point(k)[16] == 0 && x > 11.f && std::fabs(sy) < 0.2f && sz > -1.4f && sz < 0.2f)
        {
          ++behind;
          behind_fg += r.labels[k];
        }
      }
      ASSERT_GT(behind, 20u);
      wall_bg_1s_after = 1.0 - static_cast<double>(behind_fg) / behind;
    }
  }
  EXPECT_GT(fg_just_before_absorb, 0.8) << "the standing pedestrian was absorbed too early";
  EXPECT_LT(fg_after_absorb, 0.1) << "the standing pedestrian was not absorbed after absorb_time";
  EXPECT_GT(wall_bg_1s_after, 0.95) << "the wall behind was not restored within 1 s";
}

TEST(BackgroundSegmenter, RealStaticSceneEndsUpBackground)
{
  // mlcc scene 2 (one Mid-40 of a Mid-100): nothing moves. 10,000-point slices = 100 ms frames,
  // looped for 30 s; after a 10 s warm-up at most 1 % of the points may be foreground.
  const std::string path = dataDir() + "/mlcc_scene2_mid100middle_10.pcd";
  ASSERT_TRUE(std::ifstream(path).good()) << "real data missing: " << path;
  const PointBuffer all = loadPcd(path);
  ASSERT_EQ(all.size(), 240887u);
  // The file's points reach 19.8 deg off axis, past the mid40 preset's nominal 19.2 deg: a
  // 40 deg lattice at the presets' 8.5 px/deg judges every point.
  BackgroundSegmenter seg(makeLattice("mid40_measured", 40.0, 40.0, 340, 340), SegmenterConfig());
  const size_t slice = 10000, slices = all.size() / slice;
  size_t fg = 0, judged = 0;
  for (int i = 0; i < 300; ++i)
  {
    const size_t s = i % slices;
    const SegmentationResult r = seg.segment(all.layout, all.point(s * slice), slice, i * kFrameNs, "mid100");
    ASSERT_EQ(r.status, SegmentationResult::kOk);
    if (i >= 100)
    {
      fg += r.foreground;
      judged += slice - r.invalid - r.outside;
    }
  }
  const double ratio = static_cast<double>(fg) / judged;
  std::cout << "real static scene: " << 100.0 * ratio << " % foreground after warm-up (" << fg << " of " << judged
            << " points), model coverage " << 100.0 * seg.model().coverage() << " %" << std::endl;
  EXPECT_LE(ratio, 0.01);
  EXPECT_EQ(judged, 200u * slice);
}

TEST(BackgroundSegmenter, BadInputGetsAMessageAndADefinedBehaviour)
{
  const LatticeSpec lat = smallLattice();
  SyntheticScene scene(lat);
  BackgroundSegmenter seg(lat, SegmenterConfig());
  for (int i = 0; i < 20; ++i)
    seg.segment(scene.frame(3000, {}), i * kFrameNs, "livox");
  const double coverage = seg.model().coverage();

  // Another sensor's frame id: skipped, model untouched.
  SegmentationResult r = seg.segment(scene.frame(3000, {}), 20 * kFrameNs, "other_lidar");
  EXPECT_EQ(r.status, SegmentationResult::kSkipped);
  EXPECT_NE(r.message.find("frame id 'other_lidar'"), std::string::npos) << r.message;
  EXPECT_EQ(seg.model().coverage(), coverage);

  // Empty frame: empty result, a message.
  PointBuffer empty = scene.frame(0, {});
  r = seg.segment(empty, 21 * kFrameNs, "livox");
  EXPECT_TRUE(r.labels.empty());
  EXPECT_NE(r.message.find("empty frame"), std::string::npos);

  // NaN and no-return points: background, not judged (NaN evidence), the rest processed.
  PointBuffer nan = scene.frame(100, {});
  writeAt<float>(nan.point(3), 0, std::numeric_limits<float>::quiet_NaN());
  writeAt<float>(nan.point(4), 0, 0.f);
  writeAt<float>(nan.point(4), 4, 0.f);
  writeAt<float>(nan.point(4), 8, 0.f);
  r = seg.segment(nan, 22 * kFrameNs, "livox");
  EXPECT_EQ(r.status, SegmentationResult::kOk);
  EXPECT_EQ(r.invalid, 2u);
  EXPECT_EQ(r.labels[3], kBackground);
  EXPECT_TRUE(std::isnan(r.evidence[3]));
  EXPECT_FALSE(std::isnan(r.evidence[5]));
  EXPECT_NE(r.message.find("NaN"), std::string::npos);

  // A frame from another lattice (points all outside this field of view): a warning naming it.
  SyntheticScene wide(makeLattice("wide", 170.0, 40.0, 100, 100));
  r = seg.segment(wide.frame(2000, {}), 23 * kFrameNs, "livox");
  EXPECT_NE(r.message.find("outside the lattice"), std::string::npos) << r.message;

  // 2 million points: skipped before any work, model untouched.
  const PointBuffer huge = scene.frame(2000000, {});
  r = seg.segment(huge, 24 * kFrameNs, "livox");
  EXPECT_EQ(r.status, SegmentationResult::kSkipped);
  EXPECT_EQ(r.labels.size(), huge.size());
  EXPECT_NE(r.message.find("max_points"), std::string::npos);

  // Time jumps back 10 s (a looping bag): reported, the model is kept and keeps learning.
  const double clock = seg.model().clock();
  r = seg.segment(scene.frame(3000, {}), 15 * kFrameNs - 10 * 1000000000LL, "livox");
  EXPECT_TRUE(r.clock.backward);
  EXPECT_NE(r.message.find("time jumped back"), std::string::npos);
  EXPECT_NEAR(seg.model().clock(), clock + 0.1, 1e-9);
  EXPECT_GE(seg.model().coverage(), coverage);
  EXPECT_LT(r.foregroundRatio(), 0.05);  // still a learned model, not a fresh one

  // Reset switches sensors.
  seg.reset();
  r = seg.segment(scene.frame(3000, {}), 0, "other_lidar");
  EXPECT_EQ(r.status, SegmentationResult::kOk);
}

TEST(BackgroundSegmenter, EveryTunableCanBeSetAndReadByName)
{
  SegmenterConfig c;
  for (const std::string& name : segmenterParamNames())
  {
    const double before = segmenterParam(c, name);
    const bool flag = name == "refinement_enabled" || name == "cluster" || name == "learn" || name == "tag_filter" ||
                      name == "dror" || name == "volume" || name == "persistence";
    ASSERT_TRUE(setSegmenterParam(&c, name, flag ? 1.0 - before : before == 0.0 ? 1.0 : before * 2.0)) << name;
    EXPECT_NE(segmenterParam(c, name), before) << name;
  }
  EXPECT_FALSE(setSegmenterParam(&c, "no_such_thing", 1.0));
  EXPECT_THROW(segmenterParam(c, "no_such_thing"), std::invalid_argument);
  EXPECT_EQ(segmenterParamNames().size(), 73u);  // 23 + the 20 weather filter tunables + 24 of strong sway + 3 of object confirmation + pore_radius and pore_reach (issue 11) + track_smoothing
}
