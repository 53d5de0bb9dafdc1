// Metrics and baselines used by the evaluate tool.
#include <cstring>

#include <gtest/gtest.h>

#include "livox_surveillance/evaluation.h"
#include "livox_surveillance/statistics.h"

using namespace livox_surveillance;

TEST(Evaluation, ConfusionMetricsAreExact)
{
  Confusion c;
  for (int i = 0; i < 6; ++i) c.add(true, true);    // tp 6
  for (int i = 0; i < 2; ++i) c.add(true, false);   // fp 2
  for (int i = 0; i < 4; ++i) c.add(false, true);   // fn 4
  for (int i = 0; i < 9; ++i) c.add(false, false);  // tn 9
  EXPECT_DOUBLE_EQ(c.precision(), 6.0 / 8.0);
  EXPECT_DOUBLE_EQ(c.recall(), 6.0 / 10.0);
  EXPECT_DOUBLE_EQ(c.f1(), 12.0 / 18.0);
  EXPECT_DOUBLE_EQ(c.iou(), 6.0 / 12.0);
  Confusion none;
  none.add(false, false);
  EXPECT_DOUBLE_EQ(none.f1(), 1.0);
  EXPECT_DOUBLE_EQ(none.iou(), 1.0);
}

TEST(Evaluation, StaticMedianUsesTheFirstFramesAndTheMargin)
{
  StaticMedianBaseline b(4, 1, 3, 0.5);
  const std::vector<int32_t> pix = {0, 1, 2, -1};
  EXPECT_EQ(b.apply(pix, {10.f, 5.f, 1.f, 0.f}), std::vector<uint8_t>(4, 0));
  b.apply(pix, {12.f, 5.f, 1.f, 0.f});
  EXPECT_FALSE(b.ready());
  b.apply(pix, {11.f, 5.f, 1.f, 0.f});
  EXPECT_TRUE(b.ready());  // medians 11, 5, 1
  EXPECT_EQ(b.apply({0, 0, 1, 2, 3}, {10.6f, 10.4f, 5.f, 0.4f, 1.f}), (std::vector<uint8_t>{0, 1, 0, 1, 0}));
}

TEST(Evaluation, Mog2FlagsANewNearObjectOnHeldRangeImages)
{
  Mog2Baseline b(20, 10);
  std::vector<int32_t> pix;
  std::vector<float> range;
  for (int p = 0; p < 200; ++p)
  {
    pix.push_back(p);
    range.push_back(10.f + 0.01f * (p % 3));
  }
  for (int f = 0; f < 50; ++f)
    b.apply(pix, range);
  std::vector<float> with_object = range;
  with_object[55] = 4.f;
  const std::vector<uint8_t> l = b.apply(pix, with_object);
  EXPECT_EQ(l[55], 1);
  EXPECT_EQ(l[120], 0);
}

TEST(Statistics, QuantilesByRank)
{
  EXPECT_EQ(median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(median({4.0, 1.0, 3.0, 2.0}), 3.0);  // the upper median for an even count
  std::vector<double> ten;
  for (int i = 10; i >= 1; --i)
    ten.push_back(i);
  EXPECT_EQ(quantile(ten, 0.9), 10.0);
  EXPECT_EQ(quantile(ten, 0.0), 1.0);
  EXPECT_EQ(quantile(ten, 1.0), 10.0);
  EXPECT_EQ(median({}), 0.0);
}

namespace
{
// A frame of n points along the optical axis of a mid40 lattice, at @p range, as packed xyz.
std::vector<uint8_t> axisFrame(size_t n, float range)
{
  std::vector<uint8_t> data(n * 12);
  for (size_t i = 0; i < n; ++i)
  {
    const float y = 0.01f * static_cast<float>(i % 20) - 0.1f, z = 0.01f * static_cast<float>(i / 20) - 0.1f;
    const float xyz[3] = {range, y * range / 10.f, z * range / 10.f};
    std::memcpy(&data[i * 12], xyz, 12);
  }
  return data;
}
}  // namespace

TEST(SceneScorer, CountsOnlyScoredFramesAndKnownTruth)
{
  const SphericalProjection proj(latticePreset("mid40"));
  SceneScorer::Options o;
  o.warmup = 1.0;
  o.median_frames = 5;
  SceneScorer scorer(proj, o);
  const size_t n = 100;
  const std::vector<uint8_t> data = axisFrame(n, 10.f);
  // Truth: the first 10 points foreground, the next 10 unknown; the labels: the first 15 foreground.
  std::vector<uint8_t> truth(n, 0), labels(n, 0);
  for (size_t i = 0; i < 10; ++i)
    truth[i] = 1;
  for (size_t i = 10; i < 20; ++i)
    truth[i] = kTruthUnknown;
  for (size_t i = 0; i < 15; ++i)
    labels[i] = 1;
  std::vector<float> evidence(n, 1.0f);  // background evidence everywhere but the first 10
  for (size_t i = 0; i < 10; ++i)
    evidence[i] = 0.001f;
  for (int k = 0; k < 20; ++k)  // 2 s at 10 Hz: frames 0-9 are the warm-up
  {
    const SceneScorer::Frame f = scorer.add(100.0 + 0.1 * k, data.data(), n, 12, XyzOffsets(), truth, labels, evidence);
    EXPECT_EQ(f.index, static_cast<size_t>(k));
    EXPECT_NEAR(f.time, 0.1 * k, 1e-9);
    EXPECT_EQ(f.scored, f.time >= 1.0);
    EXPECT_EQ(f.method[kMethodMog].tp, 10u);
    EXPECT_EQ(f.method[kMethodMog].fp, 0u);  // points 10-14 have unknown truth: left out
    EXPECT_EQ(f.method[kMethodMog].tn, 80u);
  }
  EXPECT_EQ(scorer.frames(), 20u);
  EXPECT_EQ(scorer.scoredFrames(), 10u);
  EXPECT_EQ(scorer.total(kMethodMog).tp, 100u);
  EXPECT_EQ(scorer.total(kMethodMog).tn, 800u);
  EXPECT_EQ(scorer.f1OverTime(kMethodMog).size(), 10u);
  EXPECT_DOUBLE_EQ(scorer.f1OverTime(kMethodMog).front().second, 1.0);
  // The sweep: below 0.001 /m nothing is foreground, from 0.0011 up to 1 the first 10 points are.
  ASSERT_EQ(scorer.byThreshold().size(), o.thresholds.size());
  for (size_t k = 0; k < o.thresholds.size(); ++k)
  {
    const Confusion& c = scorer.byThreshold()[k];
    EXPECT_EQ(c.tp + c.fp + c.fn + c.tn, 900u);
    if (o.thresholds[k] > 0.0011 && o.thresholds[k] <= 1.0)
    {
      EXPECT_EQ(c.tp, 100u) << o.thresholds[k];
    }
    if (o.thresholds[k] < 0.001)
    {
      EXPECT_EQ(c.tp, 0u) << o.thresholds[k];
    }
  }
  // A static scene: the baselines flag nothing (the median after its 5 frames, MOG2 once learned).
  EXPECT_EQ(scorer.total(kMethodMedian).tp + scorer.total(kMethodMedian).fp, 0u);
  EXPECT_STREQ(methodName(kMethodMog2), "OpenCV MOG2");
}

TEST(SceneScorer, BaselinesSeeTheFrameThroughTheOneProjection)
{
  const SphericalProjection proj(latticePreset("mid40"));
  SceneScorer::Options o;
  o.warmup = 0.0;
  o.median_frames = 3;
  SceneScorer scorer(proj, o);
  const size_t n = 100;
  std::vector<uint8_t> truth(n, 0), labels(n, 0);
  for (int k = 0; k < 3; ++k)
    scorer.add(0.1 * k, axisFrame(n, 10.f).data(), n, 12, XyzOffsets(), truth, labels, {});
  // A wall 2 m nearer than the learned one: every point is foreground for the static median.
  std::fill(truth.begin(), truth.end(), 1);
  const SceneScorer::Frame f = scorer.add(0.3, axisFrame(n, 8.f).data(), n, 12, XyzOffsets(), truth, labels, {});
  EXPECT_EQ(f.method[kMethodMedian].tp, n);
  EXPECT_EQ(f.method[kMethodMog].fn, n);
  EXPECT_THROW(scorer.add(0.4, axisFrame(n, 8.f).data(), n, 12, XyzOffsets(), truth, std::vector<uint8_t>(3), {}),
               std::invalid_argument);
}
