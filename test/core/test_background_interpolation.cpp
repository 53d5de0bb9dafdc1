// Unit tests of job 3: polygons, every fill method, bad input, detections, metrics and object memory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "livox_surveillance/background_interpolation.h"

using namespace livox_surveillance;

namespace
{
const float kNaN = std::numeric_limits<float>::quiet_NaN();

SphericalProjection proj(int w, int h) { return SphericalProjection(latticeForImage(w, h)); }

// A wall at 10 m (inverse range a plane in the directions), sky (no return) above row 10.
cv::Mat wallWithSky(int w, int h)
{
  const SphericalProjection pr = proj(w, h);
  cv::Mat img(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
    {
      const Eigen::Vector3d d = pr.pixelDirection(x, y);
      img.at<float>(y, x) = y < 10 ? kNaN : static_cast<float>(10.0 / d.x());  // plane x = 10
    }
  return img;
}

bool bitIdentical(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

InterpolationConfig method(FillMethod m)
{
  InterpolationConfig c;
  c.method = m;
  return c;
}
}  // namespace

TEST(BackgroundInterpolation, MethodNamesRoundTrip)
{
  for (FillMethod m : allFillMethods())
    EXPECT_EQ(parseFillMethod(fillMethodName(m)), m);
  EXPECT_EQ(allFillMethods().front(), FillMethod::kBorderVote);
  try
  {
    parseFillMethod("bilinear");
    FAIL();
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("binning_mode"), std::string::npos);
  }
}

TEST(BackgroundInterpolation, ConfigValidationNamesTheValue)
{
  InterpolationConfig c;
  EXPECT_EQ(c.validate(), "");
  c.margin = -1;
  EXPECT_NE(c.validate().find("margin"), std::string::npos);
  c = InterpolationConfig();
  c.surface_tolerance = std::nan("");
  EXPECT_NE(c.validate().find("surface_tolerance"), std::string::npos);
  EXPECT_THROW(interpolateBackground(cv::Mat(10, 10, CV_32F, 1.f), cv::Mat::zeros(10, 10, CV_8U), proj(10, 10), c),
               std::invalid_argument);
}

TEST(BackgroundInterpolation, PolygonsKeepTheShapeDropNoiseAndDilate)
{
  cv::Mat range(60, 80, CV_32F, cv::Scalar(20.f));
  cv::Mat mask = cv::Mat::zeros(60, 80, CV_8U);
  // An L-shaped object: its bounding box would remove the empty corner too.
  mask(cv::Rect(10, 10, 5, 30)).setTo(255);
  mask(cv::Rect(10, 35, 30, 5)).setTo(255);
  range.setTo(8.f, mask);
  mask.at<uint8_t>(50, 70) = 255;  // one-pixel noise
  InterpolationConfig c;
  c.min_area = 4;
  c.margin = 1;
  cv::Mat removed;
  size_t dropped = 0;
  const auto polys = objectPolygons(range, mask, c, &removed, &dropped);
  ASSERT_EQ(polys.size(), 1u);
  EXPECT_EQ(dropped, 1u);
  EXPECT_NEAR(polys[0].area, 5 * 30 + 25 * 5, 20);
  EXPECT_FLOAT_EQ(polys[0].range, 8.f);
  EXPECT_EQ(polys[0].box, cv::Rect(9, 9, 32, 32));
  // Every object pixel is removed, the rim too, but not the L's empty corner nor the noise.
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x)
      if (mask.at<uint8_t>(y, x) && !(y == 50 && x == 70))
      {
        ASSERT_TRUE(removed.at<uint8_t>(y, x)) << x << "," << y;
      }
  EXPECT_TRUE(removed.at<uint8_t>(9, 12));
  EXPECT_FALSE(removed.at<uint8_t>(20, 30));
  EXPECT_FALSE(removed.at<uint8_t>(50, 70));
  EXPECT_LT(cv::countNonZero(removed), 32 * 32 / 2);
}

TEST(BackgroundInterpolation, EveryMethodLeavesPixelsOutsideTheRegionBitIdentical)
{
  cv::Mat range = wallWithSky(80, 60);
  range.at<float>(40, 5) = std::numeric_limits<float>::infinity();  // kept as is outside the region
  range.at<float>(41, 5) = -0.f;
  cv::Mat mask = cv::Mat::zeros(60, 80, CV_8U);
  cv::circle(mask, cv::Point(40, 30), 6, cv::Scalar(255), -1);
  range.setTo(5.f, mask);
  for (FillMethod m : allFillMethods())
  {
    const InterpolationResult r = interpolateBackground(range, mask, proj(80, 60), method(m));
    ASSERT_EQ(r.image.type(), CV_32FC1);
    size_t changed_outside = 0;
    for (int y = 0; y < 60; ++y)
      for (int x = 0; x < 80; ++x)
        if (!r.removed.at<uint8_t>(y, x) && !bitIdentical(r.image.at<float>(y, x), range.at<float>(y, x)))
          ++changed_outside;
    EXPECT_EQ(changed_outside, 0u) << fillMethodName(m);
    EXPECT_GT(r.removed_pixels, 100u) << fillMethodName(m);
    EXPECT_EQ(r.filled_pixels + r.no_return_pixels, r.removed_pixels);
  }
}

TEST(BackgroundInterpolation, FillsAPlaneBehindTheObjectAndKeepsTheSky)
{
  const cv::Mat truth = wallWithSky(80, 60);
  cv::Mat range = truth.clone();
  cv::Mat mask = cv::Mat::zeros(60, 80, CV_8U);
  cv::rectangle(mask, cv::Rect(30, 4, 12, 30), cv::Scalar(255), -1);  // reaches into the sky
  range.setTo(4.f, mask);
  for (FillMethod m : allFillMethods())
  {
    const InterpolationResult r = interpolateBackground(range, mask, proj(80, 60), method(m));
    const FillScore s = scoreFill(r.image, truth, r.removed);
    SCOPED_TRACE(fillMethodName(m));
    EXPECT_GT(s.return_agreement, 0.2);  // binning_mode's raster scan carries the sky down the hole
    if (m == FillMethod::kBorderVote)
    {
      EXPECT_GT(s.return_agreement, 0.97);
      EXPECT_LT(s.mae, 0.01);  // the plane is followed, not averaged
    }
  }
  // Deep in the sky part of the hole: no return is kept, nothing invented.
  const InterpolationResult r = interpolateBackground(range, mask, proj(80, 60), InterpolationConfig());
  EXPECT_TRUE(std::isnan(r.image.at<float>(5, 36)));
  EXPECT_FALSE(std::isnan(r.image.at<float>(25, 36)));
}

TEST(BackgroundInterpolation, BorderVoteNeverFillsNearerThanTheObject)
{
  // Left of the object a near post (3 m), right and above/below the far wall (20 m); the object at 10 m.
  cv::Mat range(40, 40, CV_32F, cv::Scalar(20.f));
  range(cv::Rect(0, 0, 15, 40)).setTo(3.f);
  cv::Mat mask = cv::Mat::zeros(40, 40, CV_8U);
  mask(cv::Rect(16, 10, 8, 20)).setTo(255);
  range.setTo(10.f, mask);
  InterpolationConfig c;
  c.margin = 1;
  c.extrapolate = false;
  const InterpolationResult r = interpolateBackground(range, mask, proj(40, 40), c);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x)
      if (r.removed.at<uint8_t>(y, x))
      {
        ASSERT_GE(r.image.at<float>(y, x), 10.f - 0.05f) << x << "," << y;
      }
  c.behind_object = false;
  const InterpolationResult free = interpolateBackground(range, mask, proj(40, 40), c);
  EXPECT_LT(free.image.at<float>(20, 15), 10.f);  // without the rule the post leaks in
}

namespace
{
// border_vote written the straightforward way, for the test below: every removed pixel walks each
// of its 8 rays step by step to the hole's border (no sweeps, no sharing between pixels), then the
// vote in plain scalar code, candidate by candidate. The library's fill must match it bit for bit.
void referenceBorderVote(cv::Mat* img, const cv::Mat& removed, const cv::Mat& object_range,
                         const InterpolationConfig& c)
{
  const int W = img->cols, H = img->rows;
  const int dx[8] = {0, -1, -1, 1, 0, 1, 1, -1}, dy[8] = {-1, 0, -1, -1, 1, 0, 1, 1};
  const float tol = static_cast<float>(c.surface_tolerance), obj_tol = static_cast<float>(c.object_tolerance);
  const cv::Mat src = img->clone();  // the walks read kept pixels only; the fill goes to img
  auto finiteReturn = [](float r) { return std::isfinite(r) && r > 0.f; };
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
    {
      if (!removed.at<uint8_t>(y, x))
        continue;
      struct Cand
      {
        float q, w;
      };
      std::vector<Cand> cand, near_cand;
      float none_w = 0.f;
      const float obj = object_range.empty() ? kNaN : object_range.at<float>(y, x);
      const float q_max = (c.behind_object && std::isfinite(obj) && obj > obj_tol)
                              ? 1.f / (obj - obj_tol)
                              : std::numeric_limits<float>::max();
      for (int k = 0; k < 8; ++k)
      {
        int bx = x, by = y, steps = 0;
        do
        {
          bx += dx[k], by += dy[k], ++steps;
        } while (bx >= 0 && by >= 0 && bx < W && by < H && removed.at<uint8_t>(by, bx));
        if (bx < 0 || by < 0 || bx >= W || by >= H)
          continue;  // the walk left the image: no candidate
        steps = std::min(steps, 65535);
        const float inv = 1.f / static_cast<float>(steps);
        const float w = (k == 2 || k == 3 || k == 6 || k == 7) ? (1.f / std::sqrt(2.f)) * inv : inv;
        const float rb = src.at<float>(by, bx);
        if (!finiteReturn(rb))
        {
          none_w += w;
          continue;
        }
        float q = 1.f / rb, g = 0.f;
        // The slope on the border pixel and the 3 kept pixels beyond it, when one surface.
        const int ox = bx + 3 * dx[k], oy = by + 3 * dy[k];
        if (c.extrapolate && ox >= 0 && oy >= 0 && ox < W && oy < H)
        {
          bool one_surface = true;
          float qo = 0.f;
          for (int t = 1; t <= 3 && one_surface; ++t)
          {
            const int px = bx + t * dx[k], py = by + t * dy[k];
            const float rt = src.at<float>(py, px);
            if (removed.at<uint8_t>(py, px) || !finiteReturn(rt))
              one_surface = false;
            else
            {
              qo = 1.f / rt;
              one_surface = !(std::fabs(qo - q) > tol * q * t);
            }
          }
          if (one_surface)
            g = (q - qo) / 3.f;
        }
        if (g != 0.f)
        {
          const float qe = q + g * static_cast<float>(steps);
          if (qe > 0.5f * q && qe < 2.f * q)
            q = qe;
        }
        (q > q_max ? near_cand : cand).push_back(Cand{q, w});
      }
      if (cand.empty() && none_w == 0.f)
        cand = near_cand;
      float fill = kNaN;
      bool done = false;
      if (!cand.empty())
      {
        float qmin = cand[0].q, qmax = cand[0].q, sw = 0.f, swq = 0.f;
        for (const Cand& e : cand)
          qmin = std::min(qmin, e.q), qmax = std::max(qmax, e.q), sw += e.w, swq += e.w * e.q;
        if (qmax - qmin <= tol * qmin)
          fill = sw > none_w ? sw / swq : kNaN, done = true;
      }
      if (!done)
      {
        std::stable_sort(cand.begin(), cand.end(), [](const Cand& a, const Cand& b) { return a.q < b.q; });
        float best_w = none_w, best_q = 0.f;
        for (size_t a = 0; a < cand.size();)
        {
          size_t e = a + 1;
          float sw = cand[a].w, swq = cand[a].w * cand[a].q;
          while (e < cand.size() && cand[e].q - cand[e - 1].q <= tol * cand[e].q)
            sw += cand[e].w, swq += cand[e].w * cand[e].q, ++e;
          if (sw > best_w)
            best_w = sw, best_q = swq / sw;
          a = e;
        }
        fill = best_q > 0.f ? 1.f / best_q : kNaN;
      }
      img->at<float>(y, x) = fill;
    }
}
}  // namespace

TEST(BackgroundInterpolation, BorderVoteSweepsMatchAStraightforwardRayWalkBitForBit)
{
  // Random scenes (a tilted plane, a nearer box, sky, speckle) with random holes (ellipses,
  // rectangles, holes on the image's edges, one large hole) under varied tunables.
  cv::RNG rng(20261212);
  size_t compared = 0, filled = 0, none = 0;
  for (int trial = 0; trial < 60; ++trial)
  {
    const int w = rng.uniform(8, 140), h = rng.uniform(8, 120);
    const float base = rng.uniform(3.f, 60.f), gx = rng.uniform(-0.02f, 0.02f), gy = rng.uniform(-0.02f, 0.02f);
    const int sky = rng.uniform(0, h / 2 + 1);
    cv::Mat img(h, w, CV_32F);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
      {
        float v = 1.f / (1.f / base + gx * x / w + gy * y / h);
        if (rng.uniform(0.f, 1.f) < 0.05f)
          v *= rng.uniform(0.5f, 1.5f);
        img.at<float>(y, x) = (y < sky && rng.uniform(0, 4) != 0) || !(v > 0.f) ? kNaN : v;
      }
    if (trial % 3 == 0)
      cv::rectangle(img, cv::Rect(rng.uniform(0, w), rng.uniform(0, h), rng.uniform(3, 30), rng.uniform(3, 30)),
                    cv::Scalar(base * 0.3f), -1);
    cv::Mat removed = cv::Mat::zeros(h, w, CV_8U);
    for (int k = rng.uniform(1, 10); k > 0; --k)
    {
      const cv::Point p(rng.uniform(0, w), rng.uniform(0, h));
      if (k % 2)
        cv::ellipse(removed, p, cv::Size(rng.uniform(1, 12), rng.uniform(1, 20)), rng.uniform(0, 180), 0, 360,
                    cv::Scalar(255), -1);
      else
        cv::rectangle(removed, cv::Rect(p.x - 4, p.y - 4, rng.uniform(1, 30), rng.uniform(1, 25)), cv::Scalar(255), -1);
    }
    if (trial % 7 == 0)  // holes on the image's edges: rays that leave the image
      removed.row(0).setTo(255), removed.col(w - 1).setTo(255), removed.at<uint8_t>(h - 1, 0) = 255;
    if (trial == 5)  // nearly everything removed: long walks
      removed(cv::Rect(1, 1, w - 2, h - 2)).setTo(255);
    cv::Mat object_range(h, w, CV_32F, cv::Scalar(base * rng.uniform(0.1f, 1.2f)));
    if (trial % 4 == 1)
      object_range.at<float>(h / 2, w / 2) = kNaN;
    InterpolationConfig c;
    c.extrapolate = trial % 5 != 1;
    c.behind_object = trial % 6 != 2;
    c.surface_tolerance = trial % 4 == 3 ? rng.uniform(0.01, 0.3) : 0.05;
    c.object_tolerance = trial % 9 == 4 ? rng.uniform(0.0, 5.0) : 1.0;
    const cv::Mat ranges = trial % 8 == 3 ? cv::Mat() : object_range;
    cv::Mat fast = img.clone(), ref = img.clone();
    fillHoles(&fast, removed, ranges, proj(w, h), c);
    referenceBorderVote(&ref, removed, ranges, c);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
      {
        ASSERT_TRUE(bitIdentical(fast.at<float>(y, x), ref.at<float>(y, x)))
            << "trial " << trial << " pixel " << x << "," << y << ": " << fast.at<float>(y, x) << " vs "
            << ref.at<float>(y, x);
        if (removed.at<uint8_t>(y, x))
          ++compared, std::isnan(ref.at<float>(y, x)) ? ++none : ++filled;
      }
  }
  // The trials exercised both outcomes of the vote on many pixels.
  EXPECT_GT(compared, 20000u);
  EXPECT_GT(filled, 10000u);
  EXPECT_GT(none, 500u);
}

TEST(BackgroundInterpolation, BinningModeFollowsTheDominantSurfaceAndKeepsNoReturn)
{
  // Upper half a wall at 12 m, lower half glass (no return); the hole straddles both.
  cv::Mat range(30, 30, CV_32F, cv::Scalar(12.f));
  range(cv::Rect(0, 15, 30, 15)).setTo(kNaN);
  cv::Mat mask = cv::Mat::zeros(30, 30, CV_8U);
  mask(cv::Rect(10, 8, 10, 14)).setTo(255);
  range.setTo(5.f, mask);
  InterpolationConfig c = method(FillMethod::kBinningMode);
  c.margin = 0;
  const InterpolationResult r = interpolateBackground(range, mask, proj(30, 30), c);
  EXPECT_FLOAT_EQ(r.image.at<float>(9, 15), 12.f);
  EXPECT_TRUE(std::isnan(r.image.at<float>(20, 11)));  // left neighbours are no return
}

TEST(BackgroundInterpolation, BinningModeUsesTheMostFrequentSet)
{
  // Neighbours 1, 2, 3 at 10 m and 4, 7 at 50 m: the histogram's mode (3 of 5) decides.
  cv::Mat range(5, 5, CV_32F, cv::Scalar(50.f));
  range.row(0).setTo(10.f);
  range.at<float>(4, 4) = 100.f;  // sets the peak to 100 m: bins of 10 m
  cv::Mat removed = cv::Mat::zeros(5, 5, CV_8U);
  removed.at<uint8_t>(1, 2) = 255;
  cv::Mat img = range.clone();
  fillHoles(&img, removed, cv::Mat(), proj(5, 5), method(FillMethod::kBinningMode));
  EXPECT_FLOAT_EQ(img.at<float>(1, 2), 10.f);
}

TEST(BackgroundInterpolation, BoundingBoxBinningRemovesTheBoxAndFillsItByBinningMode)
{
  // The paper's comparison: the L-shaped object's whole bounding box goes (its empty corner too),
  // and that region is filled by exactly the binning-mode fill, not linearly.
  cv::Mat range = wallWithSky(80, 60);
  cv::Mat mask = cv::Mat::zeros(60, 80, CV_8U);
  mask(cv::Rect(20, 20, 5, 30)).setTo(255);
  mask(cv::Rect(20, 45, 30, 5)).setTo(255);
  range.setTo(4.f, mask);
  InterpolationConfig c = method(FillMethod::kBoundingBoxBinning);
  c.margin = 1;
  const InterpolationResult r = interpolateBackground(range, mask, proj(80, 60), c);
  ASSERT_EQ(r.polygons.size(), 1u);
  EXPECT_EQ(r.removed_pixels, static_cast<size_t>(r.polygons[0].box.area()));
  EXPECT_TRUE(r.removed.at<uint8_t>(25, 40));  // the L's empty corner is removed too
  InterpolationConfig lc = method(FillMethod::kBoundingBox);
  lc.margin = 1;
  const InterpolationResult lin = interpolateBackground(range, mask, proj(80, 60), lc);
  EXPECT_EQ(cv::countNonZero(lin.removed != r.removed), 0);  // the same region as the linear box fill
  // The same fill as binning_mode run by hand on that region.
  cv::Mat img = range.clone(), object_range = range.clone();
  fillHoles(&img, r.removed, object_range, proj(80, 60), method(FillMethod::kBinningMode));
  size_t differ = 0;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x)
      differ += !bitIdentical(img.at<float>(y, x), r.image.at<float>(y, x));
  EXPECT_EQ(differ, 0u);
  // And not the linear fill: binning_mode's mean of a set differs from the linear ramp somewhere.
  size_t same_as_linear = 0;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x)
      same_as_linear += r.removed.at<uint8_t>(y, x) && bitIdentical(lin.image.at<float>(y, x), r.image.at<float>(y, x));
  EXPECT_LT(same_as_linear, r.removed_pixels);
}

TEST(BackgroundInterpolation, NearestTakesTheClosestKeptPixel)
{
  cv::Mat range(20, 20, CV_32F);
  for (int p = 0; p < 400; ++p)
    range.ptr<float>()[p] = static_cast<float>(p);
  cv::Mat removed = cv::Mat::zeros(20, 20, CV_8U);
  removed(cv::Rect(5, 5, 4, 3)).setTo(255);
  cv::Mat img = range.clone();
  fillHoles(&img, removed, cv::Mat(), proj(20, 20), method(FillMethod::kNearest));
  EXPECT_FLOAT_EQ(img.at<float>(5, 5), range.at<float>(4, 5));  // above (distance 1 beats the left one's 1? tie)
  EXPECT_FLOAT_EQ(img.at<float>(6, 5), range.at<float>(6, 4));  // left, distance 1
  EXPECT_FLOAT_EQ(img.at<float>(6, 8), range.at<float>(6, 9));  // right, distance 1
}

TEST(BackgroundInterpolation, InpaintHandlesNoReturnByAValidityChannel)
{
  cv::Mat range(30, 30, CV_32F, cv::Scalar(kNaN));
  range(cv::Rect(0, 0, 30, 20)).setTo(7.f);
  cv::Mat mask = cv::Mat::zeros(30, 30, CV_8U);
  mask(cv::Rect(12, 8, 6, 6)).setTo(255);
  for (FillMethod m : {FillMethod::kTelea, FillMethod::kNs})
  {
    InterpolationConfig c = method(m);
    c.margin = 0;
    const InterpolationResult r = interpolateBackground(range, mask, proj(30, 30), c);
    EXPECT_NEAR(r.image.at<float>(10, 15), 7.f, 1e-3) << fillMethodName(m);  // no 0 m pulled in
  }
}

TEST(BackgroundInterpolationBadInput, WrongTypeSizeOrEncodingIsRefusedUnchanged)
{
  const SphericalProjection p = proj(20, 10);
  cv::Mat range(10, 20, CV_32F, cv::Scalar(5.f)), mask = cv::Mat::zeros(10, 20, CV_8U);
  mask(cv::Rect(5, 2, 4, 4)).setTo(255);
  const InterpolationConfig c;
  // A 16-bit range image: no result image, a warning naming the type.
  InterpolationResult r = interpolateBackground(cv::Mat(10, 20, CV_16U, cv::Scalar(5)), mask, p, c);
  EXPECT_TRUE(r.image.empty());
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("32FC1"), std::string::npos);
  // A 3-channel range image.
  r = interpolateBackground(cv::Mat(10, 20, CV_32FC3), mask, p, c);
  EXPECT_TRUE(r.image.empty());
  // A mask of another size or type: the image comes back unchanged.
  for (const cv::Mat& bad : {cv::Mat(cv::Mat::zeros(11, 20, CV_8U)), cv::Mat(cv::Mat::zeros(10, 20, CV_16U)),
                             cv::Mat(cv::Mat::zeros(10, 20, CV_8UC3)), cv::Mat()})
  {
    r = interpolateBackground(range, bad, p, c);
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_EQ(cv::countNonZero(r.image != range), 0);
    EXPECT_EQ(r.removed_pixels, 0u);
  }
  EXPECT_TRUE(interpolateBackground(cv::Mat(), mask, p, c).image.empty());
  EXPECT_NE(validateInterpolationInput(cv::Mat(1, 20000, CV_32F), cv::Mat(1, 20000, CV_8U)).find("larger"),
            std::string::npos);
  // A lattice of another size is a programming error.
  EXPECT_THROW(interpolateBackground(range, mask, proj(30, 10), c), std::invalid_argument);
}

TEST(BackgroundInterpolationBadInput, EmptyMaskLeavesTheImageUnchanged)
{
  cv::Mat range = wallWithSky(40, 30);
  const InterpolationResult r = interpolateBackground(range, cv::Mat::zeros(30, 40, CV_8U), proj(40, 30),
                                                      InterpolationConfig());
  EXPECT_EQ(r.removed_pixels, 0u);
  EXPECT_TRUE(r.polygons.empty());
  EXPECT_TRUE(r.warnings.empty());
  for (size_t p = 0; p < range.total(); ++p)
    ASSERT_TRUE(bitIdentical(r.image.ptr<float>()[p], range.ptr<float>()[p]));
}

TEST(BackgroundInterpolationBadInput, WholeImageMaskWarnsAndLeavesTheImageUnchanged)
{
  cv::Mat range = wallWithSky(40, 30);
  for (FillMethod m : allFillMethods())
  {
    const InterpolationResult r =
        interpolateBackground(range, cv::Mat(30, 40, CV_8U, cv::Scalar(255)), proj(40, 30), method(m));
    ASSERT_EQ(r.warnings.size(), 1u) << fillMethodName(m);
    EXPECT_NE(r.warnings[0].find("whole image"), std::string::npos);
    for (size_t p = 0; p < range.total(); ++p)
      ASSERT_TRUE(bitIdentical(r.image.ptr<float>()[p], range.ptr<float>()[p]));
  }
}

TEST(BackgroundInterpolationBadInput, AllNanImageStaysNoReturnWithAWarning)
{
  cv::Mat range(30, 40, CV_32F, cv::Scalar(kNaN));
  cv::Mat mask = cv::Mat::zeros(30, 40, CV_8U);
  mask(cv::Rect(10, 10, 8, 8)).setTo(255);
  for (FillMethod m : allFillMethods())
  {
    const InterpolationResult r = interpolateBackground(range, mask, proj(40, 30), method(m));
    EXPECT_EQ(r.filled_pixels, 0u) << fillMethodName(m);
    EXPECT_GT(r.no_return_pixels, 0u);
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_NE(r.warnings.back().find("no kept pixel has a return"), std::string::npos);
    EXPECT_EQ(cv::countNonZero(r.image == r.image), 0);  // every pixel NaN
  }
}

TEST(BackgroundInterpolationBadInput, InfAndNegativeRangesReadAsNoReturn)
{
  cv::Mat range(30, 30, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  range(cv::Rect(0, 0, 30, 5)).setTo(-1.f);
  cv::Mat mask = cv::Mat::zeros(30, 30, CV_8U);
  mask(cv::Rect(10, 10, 5, 5)).setTo(255);
  const InterpolationResult r = interpolateBackground(range, mask, proj(30, 30), InterpolationConfig());
  ASSERT_GE(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("Inf or <= 0"), std::string::npos);
  EXPECT_EQ(r.filled_pixels, 0u);
}

TEST(BackgroundInterpolationDetections, PixelBoxesAreClippedOrRefused)
{
  cv::Mat mask = cv::Mat::zeros(10, 20, CV_8U);
  EXPECT_EQ(paintPixelBox({-5, -5, 8, 7}, &mask), "");
  EXPECT_EQ(cv::countNonZero(mask), 3 * 2);
  EXPECT_NE(paintPixelBox({25, 2, 3, 3}, &mask).find("outside"), std::string::npos);
  EXPECT_NE(paintPixelBox({-9, 2, 3, 3}, &mask).find("outside"), std::string::npos);
  EXPECT_NE(paintPixelBox({std::nan(""), 2, 3, 3}, &mask).find("NaN"), std::string::npos);
  EXPECT_NE(paintPixelBox({1, 2, std::numeric_limits<double>::infinity(), 3}, &mask).find("Inf"), std::string::npos);
  EXPECT_NE(paintPixelBox({1, 2, 0, 3}, &mask).find("non-positive"), std::string::npos);
  EXPECT_NE(paintPixelBox({1e300, 1e300, 1e300, 1e300}, &mask), "");
  EXPECT_EQ(cv::countNonZero(mask), 6);
}

TEST(BackgroundInterpolationDetections, Boxes3dAreProjectedIntoTheLattice)
{
  const SphericalProjection p(latticePreset("avia"));
  cv::Mat mask = cv::Mat::zeros(p.height(), p.width(), CV_8U);
  const double id[4] = {1, 0, 0, 0};
  const double c[3] = {10, 0, 0}, s[3] = {1, 1, 2};
  EXPECT_EQ(paintBox3d(p, c, s, id, &mask), "");
  int col, row;
  ASSERT_TRUE(p.pointToPixel(10.f, 0.f, 0.f, &col, &row));
  EXPECT_TRUE(mask.at<uint8_t>(row, col));
  const int n = cv::countNonZero(mask);
  // ~0.1 rad x 0.2 rad at 8.5 px/deg: about 49 x 97 px.
  EXPECT_GT(n, 40 * 90);
  EXPECT_LT(n, 60 * 110);
  const double behind[3] = {-10, 0, 0}, outside[3] = {1, 20, 0}, nan_c[3] = {std::nan(""), 0, 0};
  const double zero_q[4] = {0, 0, 0, 0}, nan_q[4] = {1, std::nan(""), 0, 0}, bad_s[3] = {1, -1, 1};
  EXPECT_NE(paintBox3d(p, behind, s, id, &mask).find("behind"), std::string::npos);
  EXPECT_NE(paintBox3d(p, outside, s, id, &mask).find("outside"), std::string::npos);
  EXPECT_NE(paintBox3d(p, nan_c, s, id, &mask).find("NaN"), std::string::npos);
  EXPECT_NE(paintBox3d(p, c, s, zero_q, &mask).find("zero quaternion"), std::string::npos);
  EXPECT_NE(paintBox3d(p, c, s, nan_q, &mask).find("NaN"), std::string::npos);
  EXPECT_NE(paintBox3d(p, c, bad_s, id, &mask).find("non-positive"), std::string::npos);
  EXPECT_EQ(cv::countNonZero(mask), n);
}

TEST(BackgroundInterpolationMetrics, ScoresAgainstTruth)
{
  cv::Mat truth(20, 20, CV_32F, cv::Scalar(10.f));
  truth.at<float>(0, 0) = 20.f;  // peak
  truth.at<float>(5, 5) = kNaN;
  cv::Mat fill = truth.clone();
  cv::Mat region = cv::Mat::zeros(20, 20, CV_8U);
  region(cv::Rect(4, 4, 4, 1)).setTo(255);  // (4,4) (5,4) (6,4) (7,4)
  region.at<uint8_t>(5, 5) = 255;
  FillScore s = scoreFill(fill, truth, region);
  EXPECT_EQ(s.pixels, 5u);
  EXPECT_EQ(s.both_return, 4u);
  EXPECT_DOUBLE_EQ(s.mae, 0.0);
  EXPECT_TRUE(std::isinf(s.psnr));
  EXPECT_NEAR(s.ssim, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.return_agreement, 1.0);
  fill.at<float>(4, 4) = 10.04f;  // within 5 cm
  fill.at<float>(4, 5) = 10.3f;
  fill.at<float>(4, 6) = kNaN;    // a return lost
  fill.at<float>(5, 5) = 3.f;     // a return invented
  s = scoreFill(fill, truth, region);
  EXPECT_EQ(s.both_return, 3u);
  EXPECT_NEAR(s.mae, (0.04 + 0.3) / 3.0, 1e-5);
  EXPECT_NEAR(s.rmse, std::sqrt((0.04 * 0.04 + 0.09) / 3.0), 1e-5);
  EXPECT_DOUBLE_EQ(s.peak, 20.0);
  EXPECT_NEAR(s.psnr, 20 * std::log10(20.0 / s.rmse), 1e-9);
  EXPECT_DOUBLE_EQ(s.within_5cm, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.return_agreement, 3.0 / 5.0);
  EXPECT_LT(s.ssim, 1.0);
  EXPECT_THROW(scoreFill(fill, truth, cv::Mat::zeros(3, 3, CV_8U)), std::invalid_argument);
  EXPECT_THROW(scoreFill(cv::Mat(20, 20, CV_64F), truth, region), std::invalid_argument);
}

TEST(ObjectMemory, RemembersForTheMemoryTimeAndRestartsOnABackwardJump)
{
  ObjectMemory mem(10, 5);
  EXPECT_EQ(mem.add({0, 12, 49}, 100.0), 0u);
  EXPECT_EQ(mem.add({3, -1, 50, 1000}, 200.0), 3u);
  cv::Mat m = mem.mask(350.0);
  EXPECT_EQ(cv::countNonZero(m), 4);
  m = mem.mask(450.0);  // pixel 3 only (seen at 200 s)
  EXPECT_EQ(cv::countNonZero(m), 1);
  EXPECT_TRUE(m.at<uint8_t>(0, 3));
  EXPECT_EQ(mem.add({7}, 50.0), 0u);  // bag loop: forget
  EXPECT_EQ(cv::countNonZero(mem.mask(50.0)), 1);
  EXPECT_EQ(mem.add({7}, std::nan("")), 1u);
  EXPECT_THROW(ObjectMemory(0, 5), std::invalid_argument);
}

TEST(ObjectMemory, CountsHitsPerFrameAndRestartsThemAfterTheMemory)
{
  ObjectMemory mem(4, 4);
  mem.setMemory(10.0);
  mem.add({1, 1, 1, 2}, 1.0);  // three points of one frame in pixel 1: one hit
  mem.add({1}, 2.0);
  mem.add({1, 5}, 3.0);
  EXPECT_EQ(cv::countNonZero(mem.mask(3.0, 3)), 1);  // pixel 1: 3 hits
  EXPECT_EQ(cv::countNonZero(mem.mask(3.0, 1)), 3);
  mem.add({2}, 20.0);  // 19 s after its last hit: counting restarts
  mem.add({2}, 21.0);
  EXPECT_EQ(cv::countNonZero(mem.mask(21.0, 2)), 1);
  EXPECT_EQ(cv::countNonZero(mem.mask(21.0, 3)), 0);
}

namespace
{
// Pixels (row * w + col) of a rectangle and their ranges taken from @p img.
void rectPixels(const cv::Rect& r, int w, const cv::Mat& img, std::vector<int32_t>* px, std::vector<float>* rg)
{
  px->clear(), rg->clear();
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x)
      px->push_back(y * w + x), rg->push_back(img.at<float>(y, x));
}
}  // namespace

TEST(ObjectMemory, AParkedCarAbsorbedIntoTheModelIsRemovedAndFilledFromItsSurroundings)
{
  // A car 4 m in front of the wall parks at t = 0 and stays; the segmenter absorbs it after
  // 30 s, so its last foreground frame is at 30 s and the model then holds the car.
  const int w = 80, h = 60;
  const cv::Mat truth = wallWithSky(w, h);
  const cv::Rect car(30, 25, 14, 10);
  cv::Mat model = truth.clone();
  model(car) -= 4.f;
  ObjectMemory mem(w, h);
  std::vector<int32_t> px;
  std::vector<float> rg;
  rectPixels(car, w, model, &px, &rg);
  for (int f = 0; f <= 300; ++f)  // 10 Hz for 30 s
    EXPECT_EQ(mem.add(px, rg, f * 0.1), 0u);
  // 200 s later the car is still there, in the model only: still removed.
  const cv::Mat m = mem.mask(230.0, 3, model, 0.5);
  EXPECT_EQ(cv::countNonZero(m), car.area());
  EXPECT_EQ(cv::countNonZero(m(car)), car.area());
  const InterpolationResult r = interpolateBackground(model, m, proj(w, h), InterpolationConfig());
  const FillScore s = scoreFill(r.image, truth, r.removed);
  EXPECT_GE(s.pixels, static_cast<size_t>(car.area()));
  EXPECT_LT(s.mae, 0.05);  // the wall behind the car, from the car's surroundings
  const FillScore unfilled = scoreFill(model, truth, r.removed);
  EXPECT_GT(unfilled.mae, 1.0);
  // The car leaves and the model learns the wall again: nothing is removed any more; while the
  // model still shows the car (a ghost), it is removed.
  cv::Mat relearnt = model.clone();
  relearnt(cv::Rect(car.x, car.y, car.width / 2, car.height)) += 4.f;
  const cv::Mat after = mem.mask(240.0, 3, relearnt, 0.5);
  EXPECT_EQ(cv::countNonZero(after), car.area() - (car.width / 2) * car.height);
  EXPECT_EQ(cv::countNonZero(after(cv::Rect(car.x, car.y, car.width / 2, car.height))), 0);
}

TEST(ObjectMemory, ATrailWhereTheModelSeesTheBackgroundBehindIsNotAnObject)
{
  // A walker (2 m in front of the wall) crosses the image: each column is foreground for 5
  // frames. The model kept the wall all along: nothing of the walker to remove.
  const int w = 80, h = 60;
  const cv::Mat model = wallWithSky(w, h);
  ObjectMemory mem(w, h);
  std::vector<int32_t> px;
  std::vector<float> rg;
  for (int f = 0; f < 60; ++f)
  {
    rectPixels(cv::Rect(10 + f, 30, 4, 12), w, model, &px, &rg);
    for (float& r : rg)
      r -= 2.f;
    mem.add(px, rg, f * 0.1);
  }
  const int trail = cv::countNonZero(mem.mask(6.0, 3));  // without the model: the whole trail
  EXPECT_EQ(trail, 59 * 12);  // columns 12..70 were foreground in 3 frames or more
  EXPECT_EQ(cv::countNonZero(mem.mask(6.0, 3, model, 0.5)), 0);
  // Within the tolerance (a tolerance wider than the walker's gap) the trail stays an object.
  EXPECT_EQ(cv::countNonZero(mem.mask(6.0, 3, model, 2.5)), trail);
  // Where the walker now stands still in front of a model that absorbed it, it is removed.
  cv::Mat absorbed = model.clone();
  absorbed(cv::Rect(60, 30, 4, 12)) -= 2.f;
  EXPECT_EQ(cv::countNonZero(mem.mask(6.0, 3, absorbed, 0.5)), 4 * 12);
}

TEST(ObjectMemory, KeepsTheNearestRangeOfTheLatestFrameAndTreatsUnknownRangesAsBefore)
{
  ObjectMemory mem(4, 4);
  mem.add({1, 1, 2, 3}, {8.f, 5.f, kNaN, -1.f}, 1.0);
  EXPECT_FLOAT_EQ(mem.objectRange(1), 5.f);  // nearest point of the frame
  EXPECT_TRUE(std::isnan(mem.objectRange(2)));
  EXPECT_TRUE(std::isnan(mem.objectRange(3)));  // non-positive: unknown
  EXPECT_TRUE(std::isnan(mem.objectRange(0)));  // never seen
  mem.add({1, 2}, {9.f, 7.f}, 2.0);  // a later object in pixel 1 (farther): its range now
  EXPECT_FLOAT_EQ(mem.objectRange(1), 9.f);
  EXPECT_FLOAT_EQ(mem.objectRange(2), 7.f);
  mem.add({3}, 3.0);  // no ranges at all: unknown
  EXPECT_TRUE(std::isnan(mem.objectRange(3)));
  cv::Mat model(4, 4, CV_32F, cv::Scalar(20.f));
  model.at<float>(0, 3) = kNaN;  // pixel 3: no model return
  const cv::Mat m = mem.mask(3.0, 1, model, 0.5);
  EXPECT_EQ(m.at<uint8_t>(0, 1), 0);    // 20 m behind 9 m: the background is seen
  EXPECT_EQ(m.at<uint8_t>(0, 2), 0);
  EXPECT_EQ(m.at<uint8_t>(0, 3), 255);  // unknown range and no model return: removed as before
  model.at<float>(0, 1) = 9.3f;  // the model holds the object (within 0.5 m)
  EXPECT_EQ(mem.mask(3.0, 1, model, 0.5).at<uint8_t>(0, 1), 255);
  mem.add({2}, {std::numeric_limits<float>::infinity()}, 4.0);
  EXPECT_TRUE(std::isnan(mem.objectRange(2)));
  EXPECT_EQ(mem.mask(4.0, 1, model, 0.5).at<uint8_t>(0, 2), 255);
}

TEST(ObjectMemory, BadRangesModelsOrTolerancesAreRefusedByName)
{
  ObjectMemory mem(4, 4);
  EXPECT_THROW(mem.add({1, 2}, {1.f}, 1.0), std::invalid_argument);
  EXPECT_EQ(mem.add({1, 99}, {1.f, 2.f}, 1.0), 1u);  // out of range: skipped and counted
  EXPECT_EQ(mem.add({1}, {1.f}, std::nan("")), 1u);
  const cv::Mat model(4, 4, CV_32F, cv::Scalar(1.f));
  EXPECT_THROW(mem.mask(1.0, 1, cv::Mat(4, 5, CV_32F), 0.5), std::invalid_argument);
  EXPECT_THROW(mem.mask(1.0, 1, cv::Mat(4, 4, CV_64F), 0.5), std::invalid_argument);
  EXPECT_THROW(mem.mask(1.0, 1, model, -1.0), std::invalid_argument);
  EXPECT_THROW(mem.mask(1.0, 1, model, std::nan("")), std::invalid_argument);
  try
  {
    mem.mask(1.0, 1, model, std::numeric_limits<double>::infinity());
    FAIL() << "no throw";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("behind_tolerance"), std::string::npos) << e.what();
  }
  EXPECT_EQ(cv::countNonZero(mem.mask(1.0, 1, model, 0.5)), 1);
}
