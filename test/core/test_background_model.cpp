// Unit tests of the per-pixel MoG model: updates, background set, evidence, clock, adaptivity.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "livox_surveillance/background_model.h"
#include "livox_surveillance/spherical_projection.h"

using namespace livox_surveillance;

namespace
{
LatticeSpec tiny() { return makeLattice("tiny", 10.0, 10.0, 10, 10); }

float gauss(float d, float mu, float s) { return std::exp(-0.5f * (d - mu) * (d - mu) / (s * s)) / (s * std::sqrt(2.f * M_PI)); }

// Feeds one range per frame at 10 Hz to pixel p for `seconds`, starting at model time `t`.
double feed(BackgroundModel& m, int p, float d, double t, double seconds, int per_frame = 1)
{
  std::vector<float> r(per_frame, d);
  for (int i = 0; i < static_cast<int>(std::lround(seconds * 10)); ++i)
  {
    t += 0.1;
    m.advanceClock(t);
    m.update(p, r.data(), per_frame);
  }
  return t;
}
}  // namespace

TEST(BackgroundModel, FirstHitOfAPixelIsLearnedAtOnce)
{
  BackgroundModelConfig c;
  BackgroundModel m(tiny(), c);
  EXPECT_EQ(m.evidence(5, 10.f), 0.f);
  m.advanceClock(0.0);
  const float r = 10.f;
  m.update(5, &r, 1);
  EXPECT_FLOAT_EQ(m.weight(5, 0), 1.f);
  EXPECT_FLOAT_EQ(m.mean(5, 0), 10.f);
  EXPECT_FLOAT_EQ(m.sigma(5, 0), static_cast<float>(c.initial_sigma));
  EXPECT_NEAR(m.evidence(5, 10.f), gauss(10.f, 10.f, 0.3f), 1e-5);
  EXPECT_DOUBLE_EQ(m.coverage(), 0.01);
}

TEST(BackgroundModel, FirstFrameOfAPixelIsARunningAverage)
{
  BackgroundModel m(tiny(), BackgroundModelConfig());
  m.advanceClock(0.0);
  const float r[3] = {10.f, 10.1f, 10.2f};
  m.update(0, r, 3);
  EXPECT_FLOAT_EQ(m.weight(0, 0), 1.f);
  EXPECT_NEAR(m.mean(0, 0), 10.1f, 1e-5);
}

TEST(BackgroundModel, OnlyTheHitPixelChanges)
{
  BackgroundModel a(tiny(), BackgroundModelConfig()), b(tiny(), BackgroundModelConfig());
  feed(a, 3, 10.f, 0.0, 2.0);
  feed(b, 3, 10.f, 0.0, 2.0);
  ASSERT_TRUE(a == b);
  a.advanceClock(2.1);
  b.advanceClock(2.1);
  const float r = 4.f;
  a.update(7, &r, 1);
  for (int p = 0; p < a.pixelCount(); ++p)
    for (int k = 0; k < BackgroundModel::kComponents; ++k)
      if (p != 7)
      {
        EXPECT_EQ(a.weight(p, k), b.weight(p, k));
        EXPECT_EQ(a.mean(p, k), b.mean(p, k));
      }
  EXPECT_NE(a.weight(7, 0), b.weight(7, 0));
}

TEST(BackgroundModel, ForgettingIsInTimeNotInPoints)
{
  // One point or four points in a frame: the unmatched old component keeps exactly exp(-dt/tau).
  BackgroundModelConfig c;
  for (int n : {1, 4})
  {
    BackgroundModel m(tiny(), c);
    m.advanceClock(0.0);
    const float wall = 10.f;
    m.update(0, &wall, 1);
    m.advanceClock(0.5);
    std::vector<float> obj(n, 6.f);
    m.update(0, obj.data(), n);
    const double tau = 1.0 / c.ratePerSecond();
    int wall_k = std::fabs(m.mean(0, 0) - 10.f) < 0.01f ? 0 : 1;
    EXPECT_NEAR(m.weight(0, wall_k), std::exp(-0.5 / tau), 1e-5) << n << " points";
  }
}

TEST(BackgroundModel, WeightsStaySortedAndNormalised)
{
  BackgroundModel m(tiny(), BackgroundModelConfig());
  double t = 0.0;
  const float ranges[] = {10.f, 4.f, 10.f, 7.f, 2.f, 15.f, 10.f, 4.f, 30.f, 10.f};
  for (int i = 0; i < 200; ++i)
  {
    m.advanceClock(t += 0.1);
    m.update(0, &ranges[i % 10], 1);
    float sum = 0.f;
    for (int k = 0; k < BackgroundModel::kComponents; ++k)
    {
      sum += m.weight(0, k);
      if (k > 0)
      {
        EXPECT_GE(m.weight(0, k - 1), m.weight(0, k));
      }
    }
    EXPECT_NEAR(sum, 1.f, 1e-4);
  }
}

TEST(BackgroundModel, SigmaFloorGrowsWithRange)
{
  BackgroundModelConfig c;
  BackgroundModel m(tiny(), c);
  feed(m, 0, 5.f, 0.0, 60.0);
  feed(m, 1, 50.f, 0.0, 60.0);
  // A perfectly constant range shrinks sigma down to the floor, which depends on the range.
  EXPECT_FLOAT_EQ(m.sigma(0, 0), static_cast<float>(c.min_sigma + c.min_sigma_per_metre * 5.0));
  EXPECT_FLOAT_EQ(m.sigma(1, 0), static_cast<float>(c.min_sigma + c.min_sigma_per_metre * 50.0));
}

TEST(BackgroundModel, BackgroundIsTheSmallestPrefixAboveTbgUnlessCompact)
{
  BackgroundModelConfig c;
  c.compact_factor = 0.0;  // never compact: pure T_bg rule
  BackgroundModel m(tiny(), c);
  // Alternate 10 m and 20 m, 2:1: weights approach 2/3 and 1/3; 2/3 < 0.89 so both are background.
  double t = 0.0;
  for (int i = 0; i < 3000; ++i)
  {
    m.advanceClock(t += 0.1);
    const float r = i % 3 == 2 ? 20.f : 10.f;
    m.update(0, &r, 1);
  }
  EXPECT_NEAR(m.weight(0, 0), 2.f / 3.f, 0.05);
  EXPECT_EQ(m.backgroundCount(0), 2);
  EXPECT_GT(m.evidence(0, 20.f), c.evidence_threshold);
  // With the compactness rule the top component (sigma at its floor) is alone in the background
  // (recover_weight 1 switches off the surface-behind rule, tested on its own below).
  c.compact_factor = 3.0;
  c.recover_weight = 1.0;
  m.setConfig(c);
  EXPECT_EQ(m.backgroundCount(0), 1);
  EXPECT_LT(m.evidence(0, 20.f), 1e-6);
  EXPECT_GT(m.evidence(0, 10.f), c.evidence_threshold);
}

TEST(BackgroundModel, EvidenceIsTheWeightedDensityOfTheBackgroundSet)
{
  BackgroundModelConfig c;
  c.compact_factor = 0.0;
  BackgroundModel m(tiny(), c);
  double t = 0.0;
  for (int i = 0; i < 300; ++i)
  {
    m.advanceClock(t += 0.1);
    const float r = i % 2 ? 10.f : 12.f;
    m.update(0, &r, 1);
  }
  ASSERT_EQ(m.backgroundCount(0), 2);
  float expected = 0.f;
  for (int k = 0; k < 2; ++k)
    expected += m.weight(0, k) * gauss(11.9f, m.mean(0, k), m.sigma(0, k));
  EXPECT_GT(expected, 0.1f);
  EXPECT_NEAR(m.evidence(0, 11.9f), expected, 1e-4 * expected);
}

TEST(BackgroundModel, ClosestMatchInTheNeighbourhood)
{
  BackgroundModelConfig c;
  BackgroundModel m(tiny(), c);
  double t = 0.0;
  for (int i = 0; i < 50; ++i)  // the right neighbour sees the surface behind the edge
  {
    m.advanceClock(t += 0.1);
    const float near = 10.f, far = 20.f;
    m.update(11, &near, 1);
    m.update(12, &far, 1);
  }
  EXPECT_LT(m.evidence(11, 20.f), 1e-6);
  EXPECT_GT(m.neighbourhoodEvidence(11, 20.f), c.evidence_threshold);
  c.neighbourhood = 0;
  m.setConfig(c);
  EXPECT_LT(m.neighbourhoodEvidence(11, 20.f), 1e-6);
}

TEST(BackgroundModel, StoppedObjectIsAbsorbedAfterAbsorbTimeAndTheWallComesBackAtOnce)
{
  BackgroundModelConfig c;
  c.absorb_time = 5.0;
  BackgroundModel m(tiny(), c);
  double t = feed(m, 0, 10.f, 0.0, 30.0);
  // An object stops in front of the wall; find when it turns background.
  double absorbed_after = -1.0;
  for (int i = 1; i <= 200 && absorbed_after < 0; ++i)
  {
    const bool bg = m.evidence(0, 8.f) >= c.evidence_threshold;
    if (bg)
      absorbed_after = (i - 1) * 0.1;
    t = feed(m, 0, 8.f, t, 0.1);
  }
  EXPECT_NEAR(absorbed_after, c.absorb_time, 0.35);
  t = feed(m, 0, 8.f, t, 3.0);  // it stays a while longer
  ASSERT_GT(m.mean(0, 1), 9.5f);  // the wall survives as the weaker component
  // It leaves: the very first return from the wall is background again.
  EXPECT_GE(m.evidence(0, 10.f), c.evidence_threshold);
  EXPECT_GE(m.evidence(0, 8.f), c.evidence_threshold);  // and the object's place still is, too
  EXPECT_LT(m.evidence(0, 6.f), 1e-6);                  // a new object in front is foreground
}

TEST(BackgroundModel, AfterWarmUpANeverSeenPixelMustOutlastNoReturnLikeAnyObject)
{
  BackgroundModelConfig c;
  c.absorb_time = 5.0;
  c.warmup_time = 10.0;
  BackgroundModel m(tiny(), c);
  double t = feed(m, 0, 10.f, 0.0, 12.0);  // the model is past its warm-up
  // Pixel 1 never returned anything (sky); an object appears there and stays.
  double absorbed_after = -1.0;
  for (int i = 1; i <= 200 && absorbed_after < 0; ++i)
  {
    m.advanceClock(t += 0.1);
    if (i > 1 && m.evidence(1, 8.f) >= c.evidence_threshold)
      absorbed_after = (i - 1) * 0.1;
    const float r = 8.f;
    m.update(1, &r, 1);
    m.update(0, &r, 0);
  }
  EXPECT_NEAR(absorbed_after, c.absorb_time, 0.35);
  // During the warm-up the same first frame is background at once.
  BackgroundModel fresh(tiny(), c);
  feed(fresh, 1, 8.f, 0.0, 0.1);
  EXPECT_GE(fresh.evidence(1, 8.f), c.evidence_threshold);
}

TEST(BackgroundModel, PassersByAtATypicalDistanceAreNeverLearned)
{
  BackgroundModelConfig c;
  BackgroundModel m(tiny(), c);
  double t = feed(m, 0, 10.f, 0.0, 20.0);
  // Every 2 s someone passes at 6 m for 0.3 s, for 2 minutes: a frequent, recurring component.
  for (int i = 0; i < 60; ++i)
  {
    t = feed(m, 0, 6.f, t, 0.3);
    EXPECT_LT(m.evidence(0, 6.f), c.evidence_threshold) << "pass " << i;
    t = feed(m, 0, 10.f, t, 1.7);
  }
}

TEST(BackgroundModel, ClockReplacesBackwardJumpsAndLongGapsByOneFrame)
{
  BackgroundModel m(tiny(), BackgroundModelConfig());
  EXPECT_FALSE(m.advanceClock(100.0).backward);
  m.advanceClock(100.1);
  EXPECT_NEAR(m.clock(), 0.1, 1e-9);
  ClockReport r = m.advanceClock(40.0);
  EXPECT_TRUE(r.backward);
  EXPECT_NEAR(r.jump, -60.1, 1e-9);
  EXPECT_NEAR(m.clock(), 0.2, 1e-9);
  r = m.advanceClock(4000.0);
  EXPECT_TRUE(r.gap);
  EXPECT_NEAR(m.clock(), 0.3, 1e-9);
  m.advanceClock(4000.1);
  EXPECT_NEAR(m.clock(), 0.4, 1e-9);
}

TEST(BackgroundModel, InvalidConfigurationIsRefusedWithItsName)
{
  BackgroundModelConfig c;
  c.background_ratio = 1.5;
  try
  {
    BackgroundModel m(tiny(), c);
    FAIL() << "accepted background_ratio 1.5";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("background_ratio"), std::string::npos) << e.what();
  }
  BackgroundModel m(tiny(), BackgroundModelConfig());
  c = BackgroundModelConfig();
  c.neighbourhood = -1;
  EXPECT_THROW(m.setConfig(c), std::invalid_argument);
  EXPECT_EQ(m.config().neighbourhood, 1);
}

TEST(BackgroundModel, PoreReturnOnlyBehindASurfaceSeenAroundItInTheSameFrame)
{
  // A bush at 5 m learnt by pixel 11 (row 1, col 1), its 3 x 3 neighbours, pixel 13 and pixel 45;
  // a wall at 9 m by pixel 55 (below 45). 10 s at 10 Hz, one return per pixel and frame.
  BackgroundModelConfig c;
  BackgroundModel m(tiny(), c);
  const std::vector<int> bush = {0, 1, 2, 10, 11, 12, 20, 21, 22, 13, 45};
  double t = 0.0;
  for (int i = 0; i < 100; ++i)
  {
    m.advanceClock(t += 0.1);
    const float near = 5.f, far = 9.f;
    for (int p : bush)
      m.update(p, &near, 1);
    m.update(55, &far, 1);
  }
  std::vector<uint8_t> seen(m.pixelCount(), 0);
  ASSERT_TRUE(m.onTopSurface(12, 5.02f));
  ASSERT_FALSE(m.onTopSurface(12, 7.f));
  ASSERT_FALSE(m.onTopSurface(99, 5.f)) << "an unseen pixel has no surface";
  EXPECT_LT(m.neighbourhoodEvidence(11, 7.f), c.evidence_threshold) << "the MoG alone calls the gap's return foreground";
  // Nothing seen around it this frame: the bush may have gone (as a parked car that left): no pore.
  EXPECT_FALSE(m.poreReturn(11, 7.f, seen.data()));
  // The bush seen in a neighbour this frame: a return from behind it came through a gap.
  seen[12] = 1;
  EXPECT_TRUE(m.poreReturn(11, 7.f, seen.data()));
  EXPECT_TRUE(m.poreReturn(11, 30.f, seen.data()));
  // In front of the bush or on it: never a pore return (a person in front stays foreground).
  EXPECT_FALSE(m.poreReturn(11, 4.f, seen.data()));
  EXPECT_FALSE(m.poreReturn(11, 5.05f, seen.data()));
  // Bad ranges, no flags, an unseen pixel.
  EXPECT_FALSE(m.poreReturn(11, NAN, seen.data()));
  EXPECT_FALSE(m.poreReturn(11, INFINITY, seen.data()));
  EXPECT_FALSE(m.poreReturn(11, -3.f, seen.data()));
  EXPECT_FALSE(m.poreReturn(11, 7.f, nullptr));
  EXPECT_FALSE(m.poreReturn(99, 7.f, seen.data()));
  // A surface seen farther than the return does not hide it: the wall at 9 m seen below pixel 45.
  seen.assign(seen.size(), 0);
  seen[55] = 1;
  EXPECT_FALSE(m.poreReturn(45, 7.f, seen.data()));
  EXPECT_TRUE(m.poreReturn(45, 9.5f, seen.data()));
  // Two pixels away counts with pore_radius 2, not with the default 1; -1 switches the rule off.
  seen.assign(seen.size(), 0);
  seen[13] = 1;
  EXPECT_FALSE(m.poreReturn(11, 7.f, seen.data()));
  c.pore_radius = 2;
  m.setConfig(c);
  EXPECT_TRUE(m.poreReturn(11, 7.f, seen.data()));
  c.pore_radius = -1;
  m.setConfig(c);
  seen[12] = 1;
  EXPECT_FALSE(m.poreReturn(11, 7.f, seen.data()));
  c.pore_radius = 6;
  EXPECT_THROW(m.setConfig(c), std::invalid_argument);
  EXPECT_EQ(m.config().pore_radius, -1) << "the old value stays";
}

// A level sensor over flat ground 12 m below, looking 9-21 deg down (0.5 deg pixels); a canopy at
// 20 m covers columns 50-69 of every row. Each pixel learns the range along its centre ray.
struct CanopyOverGround
{
  static constexpr int kW = 120, kH = 24, kCanopyFirst = 50, kCanopyLast = 69;
  static constexpr float kCanopy = 20.f, kHeight = 12.f;
  LatticeSpec lattice = makeLattice("canopy", 60.0, 12.0, kW, kH, 0.0, -15.0);
  // Elevation of a point in row r, @p within -0.5 .. 0.5 rows from its centre (row 0 is the top).
  double elevation(int r, double within = 0.0) const
  {
    const double pitch = (lattice.elevation_max - lattice.elevation_min) / kH;
    return lattice.elevation_max - (r + 0.5 + within) * pitch;
  }
  float ground(int r, double within = 0.0) const { return kHeight / static_cast<float>(std::sin(-elevation(r, within))); }
  void learn(BackgroundModel* m, float (*surface)(const CanopyOverGround&, int, int) = nullptr) const
  {
    double t = 0.0;
    for (int f = 0; f < 100; ++f)
    {
      m->advanceClock(t += 0.1);
      for (int r = 0; r < kH; ++r)
        for (int c = 0; c < kW; ++c)
        {
          const float d = c >= kCanopyFirst && c <= kCanopyLast ? kCanopy : surface ? surface(*this, r, c) : ground(r);
          m->update(r * kW + c, &d, 1);
        }
    }
  }
};

TEST(BackgroundModel, PoreReturnOnTheSurfaceSeenBesideTheFront)
{
  const CanopyOverGround scene;
  BackgroundModelConfig c;
  ASSERT_EQ(c.pore_reach, 128);
  BackgroundModel m(scene.lattice, c);
  scene.learn(&m);
  {
    // The pixel centres the test assumes are the projection's.
    SphericalProjection proj(scene.lattice);
    const double az = scene.lattice.azimuth_max - 60.5 * (scene.lattice.azimuth_max - scene.lattice.azimuth_min) / 120;
    ASSERT_EQ(proj.pixelOfAngles(static_cast<float>(az), static_cast<float>(scene.elevation(12))), 12 * 120 + 60);
  }
  const std::vector<uint8_t> seen(m.pixelCount(), 0);  // no return saw the canopy around it this frame
  const int row = 12, p = row * 120 + 60;
  const float ground = scene.ground(row);
  ASSERT_GT(ground, 40.f);
  EXPECT_LT(m.neighbourhoodEvidence(p, ground), c.evidence_threshold) << "the MoG alone calls the gap's return foreground";
  // The ground seen through the canopy, 10-11 px from its edges: background.
  EXPECT_TRUE(m.onSurfaceBeyond(p, ground));
  EXPECT_TRUE(m.poreReturn(p, ground, seen.data()));
  // Anywhere within the pixel: at grazing incidence its returns spread over the ground's range
  // change across one row (1.5 m here).
  EXPECT_TRUE(m.poreReturn(p, scene.ground(row, -0.45), seen.data()));
  EXPECT_TRUE(m.poreReturn(p, scene.ground(row, 0.45), seen.data()));
  EXPECT_FALSE(m.poreReturn(p, scene.ground(row, 1.5), seen.data())) << "another row's ground";
  // A vehicle behind the canopy, 2 m in front of the ground or more: foreground.
  EXPECT_FALSE(m.poreReturn(p, ground - 2.f, seen.data()));
  EXPECT_FALSE(m.poreReturn(p, 0.8f * ground, seen.data()));
  // In front of the canopy or on it: never.
  EXPECT_FALSE(m.poreReturn(p, 15.f, seen.data()));
  EXPECT_FALSE(m.poreReturn(p, 20.05f, seen.data()));
  EXPECT_FALSE(m.poreReturn(p, NAN, seen.data()));
  EXPECT_FALSE(m.poreReturn(p, INFINITY, seen.data()));
  EXPECT_FALSE(m.onSurfaceBeyond(p, 15.f)) << "in front of the canopy";
  EXPECT_FALSE(m.onSurfaceBeyond(p, NAN));
  EXPECT_FALSE(m.onSurfaceBeyond(-1, ground));
  EXPECT_FALSE(m.onSurfaceBeyond(m.pixelCount(), ground));
  // The ground beside the canopy begins 11 px to the left, 10 px to the right: one side only with
  // pore_reach 10, both with 11; 0 switches it off.
  c.pore_reach = 10;
  m.setConfig(c);
  EXPECT_FALSE(m.poreReturn(p, ground, seen.data()));
  c.pore_reach = 11;
  m.setConfig(c);
  EXPECT_TRUE(m.poreReturn(p, ground, seen.data()));
  c.pore_reach = 0;
  m.setConfig(c);
  EXPECT_FALSE(m.poreReturn(p, ground, seen.data()));
  for (int bad : {-1, 4097})
  {
    c.pore_reach = bad;
    EXPECT_THROW(m.setConfig(c), std::invalid_argument) << bad;
    EXPECT_EQ(m.config().pore_reach, 0) << "the old value stays";
  }
}

TEST(BackgroundModel, NoSurfaceBeyondWithoutBothSidesOrOnePlane)
{
  const CanopyOverGround scene;
  const int row = 12, p = row * 120 + 60;
  const std::vector<uint8_t> seen(120 * 24, 0);
  {
    // Only one side learnt (the other never returned anything, as sky): no prediction.
    BackgroundModel m(scene.lattice, BackgroundModelConfig());
    scene.learn(&m, [](const CanopyOverGround& s, int r, int col) { return col < 50 ? 0.f : s.ground(r); });
    EXPECT_FALSE(m.poreReturn(p, scene.ground(row), seen.data()));
  }
  {
    // The ground on the left, a wall at 60 m on the right: not one plane, no prediction, whichever
    // of the two the return lies on.
    BackgroundModel m(scene.lattice, BackgroundModelConfig());
    scene.learn(&m, [](const CanopyOverGround& s, int r, int col) { return col < 50 ? s.ground(r) : 60.f; });
    EXPECT_FALSE(m.poreReturn(p, scene.ground(row), seen.data()));
    EXPECT_FALSE(m.poreReturn(p, 60.f, seen.data()));
  }
  {
    // 60 m on both sides, a facade facing the sensor (constant range is a sphere, but over the few
    // degrees beside the canopy the fitted plane stays within the gate): seen through the canopy.
    BackgroundModel m(scene.lattice, BackgroundModelConfig());
    scene.learn(&m, [](const CanopyOverGround& s, int r, int col) {
      (void)s;
      (void)r;
      (void)col;
      return 60.f;
    });
    EXPECT_TRUE(m.poreReturn(p, 60.f, seen.data()));
    EXPECT_FALSE(m.poreReturn(p, 50.f, seen.data()));
  }
}

// Gaps only in the row above the return's (row 11), or in the rows above and below it (11 and 13),
// the canopy at 20 m everywhere else; the ground learnt with 3 cm of scatter from column to column.
// One row's rays tilt the plane across rows only through their curvature: fitted to row 11 alone,
// the scatter put the plane's prediction for row 12 about 2 m in front of the ground there, so a
// vehicle 2 m in front of the ground was called background (before the guard). Two rows fix it.
TEST(BackgroundModel, NoSurfaceBeyondFromOneRow)
{
  const CanopyOverGround scene;
  const int row = 12, p = row * 120 + 60;
  const float ground = scene.ground(row);
  for (const bool two_rows : {false, true})
  {
    BackgroundModel m(scene.lattice, BackgroundModelConfig());
    double t = 0.0;
    for (int f = 0; f < 100; ++f)
    {
      m.advanceClock(t += 0.1);
      for (int r = 0; r < CanopyOverGround::kH; ++r)
        for (int c = 0; c < CanopyOverGround::kW; ++c)
        {
          const bool gap = (r == 11 || (two_rows && r == 13)) && c != 60;
          const float d = gap ? scene.ground(r) + 0.03f * static_cast<float>((c * 7) % 5 - 2) : CanopyOverGround::kCanopy;
          m.update(r * CanopyOverGround::kW + c, &d, 1);
        }
    }
    EXPECT_EQ(m.onSurfaceBeyond(p, ground), two_rows) << "the ground, two rows " << two_rows;
    EXPECT_FALSE(m.onSurfaceBeyond(p, ground - 2.f)) << "a vehicle 2 m in front of it, two rows " << two_rows;
    EXPECT_FALSE(m.onSurfaceBeyond(p, ground + 5.f)) << "5 m beyond it, two rows " << two_rows;
  }
}
