// Metrics and baselines used by the evaluate tool.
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
