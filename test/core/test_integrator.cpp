// Tests of the frame integrator: windows by point time, exact splits, field preservation, drops, jumps.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "livox_surveillance/frame_integrator.h"

using namespace livox_surveillance;

namespace
{
constexpr int64_t kSec = 1000000000LL;
constexpr int64_t kBase = 1700000000LL * kSec + 50000000LL;  // 50 ms into a 100 ms window

/// A driver-like layout: x y z, a UINT32 ns offset "t", and an unknown ground-truth column.
struct Stream
{
  PointLayout layout;
  std::vector<uint8_t> data;
  Stream()
  {
    layout.append("x", kFloat32);
    layout.append("y", kFloat32);
    layout.append("z", kFloat32);
    layout.append("t", kUint32);
    layout.append("gt_label", kUint8);
  }
  size_t size() const { return data.size() / layout.point_step; }
  void add(float x, float y, float z, uint32_t t_ns, uint8_t label)
  {
    const size_t at = data.size();
    data.resize(at + layout.point_step, 0);
    uint8_t* p = data.data() + at;
    writeAt(p, 0, x);
    writeAt(p, 4, y);
    writeAt(p, 8, z);
    writeAt(p, 12, t_ns);
    p[16] = label;
  }
  PointTimeSpec time(int64_t base) const
  {
    PointTimeSpec s;
    s.kind = PointTimeSpec::kUint32Ns;
    s.offset = 12;
    s.base_ns = base;
    return s;
  }
};

IntegratorConfig config(double window = 0.1)
{
  IntegratorConfig c;
  c.window = window;
  return c;
}

float frameTime(const Frame& f, size_t i)
{
  return readAt<float>(f.cloud.point(i), f.cloud.layout.fields[f.cloud.layout.find(kFrameTimeField)].offset);
}

void expectInvariant(const FrameIntegrator& integ)
{
  const IntegratorStats& s = integ.stats();
  ASSERT_EQ(s.points_in, s.points_out + s.dropped_invalid + s.dropped_late + integ.pending());
}
}  // namespace

TEST(Integrator, ConfigValidationNamesTheBadValue)
{
  EXPECT_NE(config(0.0).validate().find("integration_time"), std::string::npos);
  EXPECT_NE(config(-1.0).validate().find("integration_time"), std::string::npos);
  EXPECT_NE(config(11.0).validate().find("integration_time"), std::string::npos);
  EXPECT_NE(config(std::numeric_limits<double>::quiet_NaN()).validate(), "");
  EXPECT_EQ(config(0.01).validate(), "");
  EXPECT_EQ(config(10.0).validate(), "");
  IntegratorConfig c = config();
  c.late_tolerance = -1;
  EXPECT_NE(c.validate().find("late_tolerance"), std::string::npos);
  c = config();
  c.reset_jump = 0.0;
  EXPECT_NE(c.validate().find("reset_jump"), std::string::npos);
  EXPECT_THROW(FrameIntegrator{config(0.0)}, std::invalid_argument);
}

TEST(Integrator, CutsByPointTimeAndStampsAtWindowStart)
{
  Stream s;
  // 1 point per ms for 350 ms starting 50 ms into a window.
  for (uint32_t i = 0; i < 350; ++i)
    s.add(1.f + i, 2.f, 3.f, i * 1000000u, static_cast<uint8_t>(i % 7));
  FrameIntegrator integ(config());
  std::vector<Frame> frames;
  integ.addPoints(s.layout, s.data.data(), s.size(), s.time(kBase), &frames);
  integ.flush(&frames);
  ASSERT_EQ(frames.size(), 4u);
  const int64_t w0 = kBase - 50000000LL;
  const size_t expected[] = {50, 100, 100, 100};
  size_t next = 0;
  for (size_t f = 0; f < frames.size(); ++f)
  {
    EXPECT_EQ(frames[f].stamp_ns, w0 + static_cast<int64_t>(f) * kSec / 10);
    EXPECT_EQ(frames[f].window_ns, kSec / 10);
    EXPECT_EQ(frames[f].sequence, f);
    ASSERT_EQ(frames[f].cloud.size(), expected[f]);
    for (size_t i = 0; i < frames[f].cloud.size(); ++i, ++next)
    {
      const uint8_t* p = frames[f].cloud.point(i);
      // Every input field survives, in input order, including the unknown one.
      EXPECT_EQ(readAt<float>(p, 0), 1.f + next);
      EXPECT_EQ(readAt<uint32_t>(p, 12), next * 1000000u);
      EXPECT_EQ(p[16], next % 7);
      // Point time = frame stamp + frame_time.
      const double t = (frames[f].stamp_ns - kBase) * 1e-9 + frameTime(frames[f], i);
      EXPECT_NEAR(t, next * 1e-3, 1e-7);
      EXPECT_GE(frameTime(frames[f], i), 0.f);
      EXPECT_LT(frameTime(frames[f], i), 0.1f);
    }
  }
  EXPECT_EQ(next, 350u);
  expectInvariant(integ);
}

// A gap in the stream: the windows it skips whole are counted, each a frame never made.
TEST(Integrator, WindowsAGapSkipsAreCountedAsEmpty)
{
  Stream s;
  for (uint32_t i = 0; i < 50; ++i)  // window 0 (the stream starts 50 ms into it)
    s.add(1.f, 2.f, 3.f, i * 1000000u, 0);
  for (uint32_t i = 400; i < 420; ++i)  // 450 ms into window 0's start: window 4
    s.add(1.f, 2.f, 3.f, i * 1000000u, 0);
  for (uint32_t i = 450; i < 470; ++i)  // window 5: the next one, nothing skipped
    s.add(1.f, 2.f, 3.f, i * 1000000u, 0);
  FrameIntegrator integ(config());
  std::vector<Frame> frames;
  integ.addPoints(s.layout, s.data.data(), s.size(), s.time(kBase), &frames);
  integ.flush(&frames);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(integ.stats().empty_windows, 3u) << "windows 1, 2 and 3";
  EXPECT_EQ(frames[1].stamp_ns - frames[0].stamp_ns, 4 * kSec / 10);
  expectInvariant(integ);
}

TEST(Integrator, APacketSpanningABorderIsSplitExactlyThere)
{
  Stream s;
  const int64_t w0 = kBase - 50000000LL;
  // Times relative to the window start: just before, exactly on, and just after the border.
  for (int64_t dt : {99999998LL, 99999999LL, 100000000LL, 100000001LL})
    s.add(1.f, 1.f, 1.f, static_cast<uint32_t>(dt), 0);
  FrameIntegrator integ(config());
  std::vector<Frame> frames;
  integ.addPoints(s.layout, s.data.data(), s.size(), s.time(w0), &frames);
  integ.flush(&frames);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].cloud.size(), 2u);
  EXPECT_EQ(frames[1].cloud.size(), 2u);
  EXPECT_EQ(frames[1].stamp_ns, w0 + kSec / 10);
  EXPECT_EQ(frameTime(frames[1], 0), 0.f);
}

TEST(Integrator, SameFramesWhateverThePacketRate)
{
  Stream s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-10.f, 10.f);
  for (uint32_t i = 0; i < 24000; ++i)
    s.add(u(rng), u(rng), u(rng), i * 12500u, static_cast<uint8_t>(rng() & 1));  // 80 kpts/s, 0.3 s
  auto run = [&](size_t packet) {
    FrameIntegrator integ(config());
    std::vector<Frame> frames;
    for (size_t at = 0; at < s.size(); at += packet)
    {
      const size_t n = std::min(packet, s.size() - at);
      // Each packet carries its own base time, as a driver's timebase.
      Stream p;
      p.data.assign(s.data.begin() + at * s.layout.point_step, s.data.begin() + (at + n) * s.layout.point_step);
      const uint32_t t0 = readAt<uint32_t>(p.data.data(), 12);
      for (size_t i = 0; i < n; ++i)
        writeAt<uint32_t>(p.data.data() + i * p.layout.point_step, 12,
                          readAt<uint32_t>(p.data.data() + i * p.layout.point_step, 12) - t0);
      integ.addPoints(p.layout, p.data.data(), n, p.time(kBase + t0), &frames);
    }
    integ.flush(&frames);
    return frames;
  };
  const auto a = run(24000), b = run(96), c = run(1);
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  for (size_t f = 0; f < a.size(); ++f)
  {
    EXPECT_EQ(a[f].stamp_ns, b[f].stamp_ns);
    EXPECT_EQ(a[f].stamp_ns, c[f].stamp_ns);
    ASSERT_EQ(a[f].cloud.size(), b[f].cloud.size());
    ASSERT_EQ(a[f].cloud.size(), c[f].cloud.size());
    // Compare x y z, gt_label and frame_time (the relative "t" differs by design: it is per packet).
    for (size_t i = 0; i < a[f].cloud.size(); ++i)
    {
      ASSERT_EQ(std::memcmp(a[f].cloud.point(i), b[f].cloud.point(i), 12), 0);
      ASSERT_EQ(std::memcmp(a[f].cloud.point(i), c[f].cloud.point(i), 12), 0);
      ASSERT_EQ(a[f].cloud.point(i)[16], c[f].cloud.point(i)[16]);
      ASSERT_EQ(frameTime(a[f], i), frameTime(c[f], i));
    }
  }
}

TEST(Integrator, NoReturnNanAndInfAreDroppedAndCounted)
{
  Stream s;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  s.add(0, 0, 0, 0, 0);
  s.add(nan, 1, 1, 1, 0);
  s.add(1, -inf, 1, 2, 0);
  s.add(1, 1, inf, 3, 0);
  s.add(1, 2, 3, 4, 9);
  FrameIntegrator integ(config());
  std::vector<Frame> frames;
  const PacketReport r = integ.addPoints(s.layout, s.data.data(), s.size(), s.time(kBase), &frames);
  EXPECT_EQ(r.invalid, 4u);
  integ.flush(&frames);
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_EQ(frames[0].cloud.size(), 1u);
  EXPECT_EQ(frames[0].cloud.point(0)[16], 9);
  EXPECT_EQ(integ.stats().dropped_invalid, 4u);
  expectInvariant(integ);
}

TEST(Integrator, LatePointsAreCountedOrMergedWithinTolerance)
{
  FrameIntegrator integ(config());
  std::vector<Frame> frames;
  const int64_t w0 = kBase - 50000000LL;
  Stream a;
  a.add(1, 1, 1, 0, 1);
  a.add(1, 1, 1, 120000000u, 2);  // opens the next window [w0+100ms, w0+200ms): frame 0 is out
  integ.addPoints(a.layout, a.data.data(), a.size(), a.time(w0), &frames);
  ASSERT_EQ(frames.size(), 1u);
  Stream late;
  late.add(1, 1, 1, 0, 3);                   // 100 ms late: beyond the 2 ms tolerance -> late
  late.add(1, 1, 1, 99000000u, 4);           // 1 ms late: merged at the window start
  const PacketReport r = integ.addPoints(late.layout, late.data.data(), late.size(), late.time(w0), &frames);
  EXPECT_EQ(r.late, 1u);
  EXPECT_EQ(r.merged_late, 1u);
  EXPECT_FALSE(r.reset);
  integ.flush(&frames);
  ASSERT_EQ(frames.size(), 2u);
  ASSERT_EQ(frames[1].cloud.size(), 2u);
  EXPECT_EQ(frames[1].cloud.point(1)[16], 4);
  EXPECT_EQ(frameTime(frames[1], 1), 0.f);
  EXPECT_EQ(integ.stats().dropped_late, 1u);
  expectInvariant(integ);
}

TEST(Integrator, BackwardJumpResetsAndTheNextFramesAreCorrect)
{
  FrameIntegrator integ(config());
  std::vector<Frame> frames;
  Stream a;
  for (uint32_t i = 0; i < 150; ++i)
    a.add(1, 1, 1, i * 1000000u, 1);
  integ.addPoints(a.layout, a.data.data(), a.size(), a.time(kBase), &frames);
  ASSERT_EQ(frames.size(), 1u);  // [w0, w0+100ms) is done; [w0+100, w0+200) is open
  // The bag loops: time goes back 60 s.
  Stream b;
  for (uint32_t i = 0; i < 250; ++i)
    b.add(2, 2, 2, i * 1000000u, 2);
  const int64_t back = kBase - 60 * kSec;
  const PacketReport r = integ.addPoints(b.layout, b.data.data(), b.size(), b.time(back), &frames);
  EXPECT_TRUE(r.reset);
  EXPECT_GT(r.jump_ns, 59 * kSec);
  EXPECT_EQ(integ.stats().resets, 1u);
  integ.flush(&frames);
  // Nothing lost: the open frame before the jump was emitted, then the new stream's frames.
  ASSERT_EQ(frames.size(), 5u);
  EXPECT_EQ(frames[1].cloud.size(), 100u);
  EXPECT_EQ(frames[2].stamp_ns, back - 50000000LL);
  EXPECT_EQ(frames[2].cloud.size(), 50u);
  EXPECT_EQ(frames[3].cloud.size(), 100u);
  EXPECT_EQ(frames[4].cloud.size(), 100u);
  expectInvariant(integ);
  EXPECT_EQ(integ.stats().points_out, 400u);
}

TEST(Integrator, InvariantHoldsOverLongRandomStreams)
{
  std::mt19937 rng(1234);
  FrameIntegrator integ(config(0.05));
  std::vector<Frame> frames;
  int64_t clock = kBase;
  uint64_t emitted_points = 0;
  for (int packet = 0; packet < 3000; ++packet)
  {
    Stream s;
    const int n = static_cast<int>(rng() % 500);
    for (int i = 0; i < n; ++i)
    {
      const unsigned kind = rng() % 100;
      const float v = (kind < 5) ? 0.f : (kind < 7 ? std::numeric_limits<float>::quiet_NaN() : 1.f + (rng() % 100));
      const uint32_t t = (kind >= 97) ? 0u : static_cast<uint32_t>(i) * 4000u + static_cast<uint32_t>(rng() % 3000);
      s.add(v, v, v, t, static_cast<uint8_t>(kind));
    }
    const unsigned jump = rng() % 200;
    if (jump == 0)
      clock -= static_cast<int64_t>(rng() % 100) * kSec;  // loop back
    else if (jump == 1)
      clock -= 30000000LL;  // late packet
    else if (jump == 2)
      clock += 5 * kSec;  // gap
    integ.addPoints(s.layout, s.data.data(), s.size(), s.time(clock), &frames);
    for (const Frame& f : frames)
    {
      emitted_points += f.cloud.size();
      for (size_t i = 0; i < f.cloud.size(); ++i)
      {
        const float ft = frameTime(f, i);
        ASSERT_GE(ft, 0.f);
        ASSERT_LT(ft, 0.05f + 1e-6f);
      }
    }
    frames.clear();
    expectInvariant(integ);
    clock += 2000000LL;
  }
  integ.flush(&frames);
  for (const Frame& f : frames)
    emitted_points += f.cloud.size();
  expectInvariant(integ);
  EXPECT_EQ(integ.pending(), 0u);
  EXPECT_EQ(emitted_points, integ.stats().points_out);
  EXPECT_GT(integ.stats().dropped_invalid, 0u);
  EXPECT_GT(integ.stats().dropped_late, 0u);
  EXPECT_GT(integ.stats().resets, 0u);
}

TEST(Integrator, ALayoutChangeClosesTheOpenFrame)
{
  FrameIntegrator integ(config());
  std::vector<Frame> frames;
  Stream a;
  a.add(1, 1, 1, 0, 1);
  integ.addPoints(a.layout, a.data.data(), a.size(), a.time(kBase), &frames);
  PointLayout other;
  other.append("x", kFloat32);
  other.append("y", kFloat32);
  other.append("z", kFloat32);
  std::vector<uint8_t> data(12);
  writeAt<float>(data.data(), 0, 5.f);
  PointTimeSpec stamp;
  stamp.base_ns = kBase + 1000;
  integ.addPoints(other, data.data(), 1, stamp, &frames);
  integ.flush(&frames);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].cloud.layout.point_step, FrameIntegrator::frameLayout(a.layout).point_step);
  EXPECT_EQ(frames[1].cloud.layout.fields.size(), 4u);
  EXPECT_EQ(integ.stats().layout_changes, 1u);
}

TEST(Integrator, AnExistingFrameTimeFieldIsRewrittenOrRefused)
{
  PointLayout l;
  l.append("x", kFloat32);
  l.append("y", kFloat32);
  l.append("z", kFloat32);
  l.append(kFrameTimeField, kFloat32);
  EXPECT_EQ(FrameIntegrator::frameLayout(l), l);
  PointLayout bad;
  bad.append("x", kFloat32);
  bad.append("y", kFloat32);
  bad.append("z", kFloat32);
  bad.append(kFrameTimeField, kUint8);
  EXPECT_THROW(FrameIntegrator::frameLayout(bad), std::invalid_argument);
}

TEST(TimeField, DetectsTheUsualDriverFields)
{
  auto layoutWith = [](const char* name, uint8_t type) {
    PointLayout l;
    l.append("x", kFloat32);
    l.append("y", kFloat32);
    l.append("z", kFloat32);
    l.append(name, type);
    return l;
  };
  std::string err;
  std::vector<uint8_t> pt(24, 0);
  EXPECT_EQ(detectTimeField(layoutWith("offset_time", kUint32), "auto", 0, pt.data(), &err).kind,
            PointTimeSpec::kUint32Ns);
  EXPECT_EQ(detectTimeField(layoutWith("time", kFloat32), "", 0, pt.data(), &err).kind, PointTimeSpec::kFloat32Sec);
  EXPECT_EQ(detectTimeField(layoutWith("t", kUint32), "auto", 0, pt.data(), &err).kind, PointTimeSpec::kUint32Ns);
  writeAt<double>(pt.data(), 12, 1.7e18);
  EXPECT_EQ(detectTimeField(layoutWith("timestamp", kFloat64), "auto", 0, pt.data(), &err).kind,
            PointTimeSpec::kFloat64AbsNs);
  writeAt<double>(pt.data(), 12, 1.7e9);
  const PointTimeSpec abs_s = detectTimeField(layoutWith("timestamp", kFloat64), "auto", 0, pt.data(), &err);
  EXPECT_EQ(abs_s.kind, PointTimeSpec::kFloat64AbsSec);
  EXPECT_EQ(abs_s.timeOf(pt.data()), 1700000000LL * kSec);
  EXPECT_EQ(detectTimeField(layoutWith("intensity", kFloat32), "auto", 5, pt.data(), &err).kind,
            PointTimeSpec::kStamp);
  err.clear();
  detectTimeField(layoutWith("time", kUint8), "time", 0, pt.data(), &err);
  EXPECT_NE(err.find("UINT8"), std::string::npos);
  err.clear();
  detectTimeField(layoutWith("time", kFloat32), "stamp_ns", 0, pt.data(), &err);
  EXPECT_NE(err.find("stamp_ns"), std::string::npos);
}

// ---- Times that cannot be represented or are absurd (issue 7): refused, counted, next one served.
namespace
{
/// Ten points 1 ms apart at base (UINT32 offsets), the next good packet of a stream.
Stream tenPoints(float x = 1)
{
  Stream s;
  for (uint32_t i = 0; i < 10; ++i)
    s.add(x, 1, 1, i * 1000000u, 1);
  return s;
}

void expectRefusalInvariant(const FrameIntegrator& integ)
{
  expectInvariant(integ);  // refused packets are not in points_in: nothing of them was used
}
}  // namespace

TEST(IntegratorTimes, UnrepresentableTimeBasesAreRefusedAndTheNextPacketIsServed)
{
  FrameIntegrator integ(config());
  std::vector<Frame> frames;
  const Stream good = tenPoints();
  ASSERT_TRUE(integ.addPoints(good.layout, good.data.data(), good.size(), good.time(kBase), &frames).error.empty());
  // What a uint64 timebase of 2^63 or 2^64-1 becomes as int64 (the overflow UBSan reported),
  // a time past 2106, and a time before 1970.
  for (const int64_t base : {std::numeric_limits<int64_t>::min(), int64_t(-1), kMaxTimeNs + 1,
                             std::numeric_limits<int64_t>::max()})
  {
    const Stream bad = tenPoints(5);
    const PacketReport r = integ.addPoints(bad.layout, bad.data.data(), bad.size(), bad.time(base), &frames);
    EXPECT_NE(r.error.find("ros::Time"), std::string::npos) << base << ": " << r.error;
    expectRefusalInvariant(integ);
  }
  // The last offset pushes a base just below the limit past it: refused as well.
  const Stream edge = tenPoints(5);
  EXPECT_FALSE(integ.addPoints(edge.layout, edge.data.data(), edge.size(), edge.time(kMaxTimeNs - 1000), &frames)
                   .error.empty());
  EXPECT_EQ(integ.stats().refused_packets, 5u);
  EXPECT_EQ(integ.stats().refused_points, 50u);
  // The stream goes on as if nothing had come: the next packet lands in the same frames.
  const Stream next = tenPoints(2);
  const PacketReport r = integ.addPoints(next.layout, next.data.data(), next.size(), next.time(kBase + 10 * 1000000),
                                         &frames);
  EXPECT_TRUE(r.error.empty()) << r.error;
  integ.flush(&frames);
  size_t out = 0;
  for (const Frame& f : frames)
  {
    out += f.cloud.size();
    EXPECT_GE(f.stamp_ns, kBase - 100000000LL);
    EXPECT_LE(f.stamp_ns, kBase + 100000000LL);
    for (size_t i = 0; i < f.cloud.size(); ++i)
      EXPECT_NE(readAt<float>(f.cloud.point(i), 0), 5.f) << "a point of a refused packet reached a frame";
  }
  EXPECT_EQ(out, 20u);
  expectInvariant(integ);
}

TEST(IntegratorTimes, FloatTimeFieldsThatAreNotNumbersOrOverflowAreRefused)
{
  PointLayout l;
  l.append("x", kFloat32);
  l.append("y", kFloat32);
  l.append("z", kFloat32);
  l.append("time", kFloat64);
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(), 1e300, -1e300, 9.3e9, -1.8e9})
  {
    FrameIntegrator integ(config());
    std::vector<Frame> frames;
    std::vector<uint8_t> data(3 * l.point_step, 0);
    for (int i = 0; i < 3; ++i)
    {
      writeAt<float>(data.data() + i * l.point_step, 0, 1.f);
      writeAt<double>(data.data() + i * l.point_step, 12, i == 1 ? bad : 0.001 * i);
    }
    PointTimeSpec spec;
    spec.kind = PointTimeSpec::kFloat64Sec;
    spec.offset = 12;
    spec.base_ns = kBase;
    const PacketReport r = integ.addPoints(l, data.data(), 3, spec, &frames);
    EXPECT_NE(r.error.find("point 1 of 3"), std::string::npos) << bad << ": " << r.error;
    EXPECT_EQ(integ.stats().points_in, 0u);
    EXPECT_EQ(integ.stats().refused_packets, 1u);
    // The same absolute-time kinds: seconds and ns since the epoch.
    for (const PointTimeSpec::Kind kind : {PointTimeSpec::kFloat64AbsSec, PointTimeSpec::kFloat64AbsNs})
    {
      spec.kind = kind;
      if (kind == PointTimeSpec::kFloat64AbsNs && std::isfinite(bad) && std::fabs(bad) < 1e10)
        continue;  // small values are valid ns after 1970
      EXPECT_FALSE(integ.addPoints(l, data.data(), 3, spec, &frames).error.empty()) << bad;
    }
  }
  // A no-return point's time is never looked at: it is dropped as invalid whatever it holds.
  FrameIntegrator integ(config());
  std::vector<Frame> frames;
  std::vector<uint8_t> data(l.point_step, 0);
  writeAt<double>(data.data(), 12, std::numeric_limits<double>::quiet_NaN());
  PointTimeSpec spec;
  spec.kind = PointTimeSpec::kFloat64Sec;
  spec.offset = 12;
  spec.base_ns = kBase;
  const PacketReport r = integ.addPoints(l, data.data(), 1, spec, &frames);
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.invalid, 1u);
}

TEST(IntegratorTimes, APacketFarFromTheStreamIsRefusedUntilTenAgreeingPacketsMoveIt)
{
  IntegratorConfig c = config();
  c.max_time_jump = 3600.0;
  FrameIntegrator integ(c);
  std::vector<Frame> frames;
  int64_t t = kBase;
  auto feed = [&](int64_t base, float x = 1) {
    const Stream s = tenPoints(x);
    return integ.addPoints(s.layout, s.data.data(), s.size(), s.time(base), &frames);
  };
  ASSERT_TRUE(feed(t).error.empty());
  // A glitch two days ahead, one far back, one representable but in 2100: each refused alone.
  for (const int64_t glitch : {t + 2 * 86400 * kSec, t - 86400 * kSec, int64_t(4102444800LL) * kSec})
  {
    const PacketReport r = feed(glitch, 7);
    EXPECT_NE(r.error.find("max_time_jump"), std::string::npos) << r.error;
    EXPECT_FALSE(r.adopted);
    t += 10 * 1000000;
    EXPECT_TRUE(feed(t).error.empty()) << "the stream goes on after the glitch";
  }
  EXPECT_EQ(integ.stats().refused_packets, 3u);
  // Within max_time_jump a jump is the integrator's business as before (a bag looping: a reset).
  t -= 600 * kSec;
  const PacketReport loop = feed(t);
  EXPECT_TRUE(loop.error.empty());
  EXPECT_TRUE(loop.reset);
  // A time source switched (sensor time since boot -> PTP): it stays there, and is followed
  // after kAdoptAfterPackets agreeing packets; the ones before are refused and counted.
  const size_t frames_before = frames.size();
  int64_t boot = 12 * kSec;
  for (uint32_t k = 1; k < FrameIntegrator::kAdoptAfterPackets; ++k, boot += 10 * 1000000)
    EXPECT_NE(feed(boot, 3).error, "") << k;
  const PacketReport adopt = feed(boot, 3);
  EXPECT_TRUE(adopt.error.empty()) << adopt.error;
  EXPECT_TRUE(adopt.adopted);
  EXPECT_LT(adopt.moved_ns, -1000 * kSec);
  EXPECT_EQ(integ.stats().time_adoptions, 1u);
  EXPECT_GT(frames.size(), frames_before) << "the open frame of the old time was emitted";
  boot += 10 * 1000000;
  EXPECT_TRUE(feed(boot, 3).error.empty());
  integ.flush(&frames);
  EXPECT_EQ(frames.back().stamp_ns / 100000000LL, (boot + 9 * 1000000) / 100000000LL) << "frames at the new time";
  expectInvariant(integ);
}

TEST(IntegratorTimes, PacketsSpanningMoreThanMaxTimeJumpAreRefused)
{
  IntegratorConfig c = config();
  c.max_time_jump = 2.0;
  FrameIntegrator integ(c);
  std::vector<Frame> frames;
  Stream s;
  s.add(1, 1, 1, 0, 1);
  s.add(1, 1, 1, 4000000000u, 1);  // 4 s later in the same packet
  const PacketReport r = integ.addPoints(s.layout, s.data.data(), s.size(), s.time(kBase), &frames);
  EXPECT_NE(r.error.find("span"), std::string::npos) << r.error;
  c.max_time_jump = 0.5;  // not larger than reset_jump
  EXPECT_NE(c.validate().find("max_time_jump"), std::string::npos);
  c.max_time_jump = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(c.validate().find("max_time_jump"), std::string::npos);
  EXPECT_EQ(formatTimeNs(1700000000LL * kSec + 5000000), "2023-11-14 22:13:20.005 UTC");
  EXPECT_EQ(formatTimeNs(kMaxTimeNs), "2106-02-07 06:28:15.999 UTC");
}
