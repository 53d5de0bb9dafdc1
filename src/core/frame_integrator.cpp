// Frame integration by per-point time: window bookkeeping, late points and time jumps.
#include "livox_surveillance/frame_integrator.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <ctime>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace livox_surveillance
{
namespace
{
int64_t floorDiv(int64_t a, int64_t b)
{
  int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0)))
    --q;
  return q;
}

// |ns offsets| below this keep base + offset inside int64 for any base in [0, kMaxTimeNs].
constexpr double kMaxOffsetNs = 4.9e18;

// Seconds as a person writes them: "259200 s", "0.5 s".
std::string seconds(double s)
{
  std::ostringstream out;
  out << s << " s";
  return out.str();
}
}  // namespace

std::string formatTimeNs(int64_t ns)
{
  const int64_t sec = floorDiv(ns, 1000000000LL);
  const std::time_t t = static_cast<std::time_t>(sec);
  std::tm tm{};
  char buf[64];
  if (!gmtime_r(&t, &tm))
    return std::to_string(ns) + " ns";
  const int ms = static_cast<int>((ns - sec * 1000000000LL) / 1000000LL);
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d %02d:%02d:%02d.%03d UTC", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
  return buf;
}

bool PointTimeSpec::checkedTimeOf(const uint8_t* p, int64_t* t) const
{
  const bool relative = kind == kStamp || kind == kUint32Ns || kind == kFloat32Sec || kind == kFloat64Sec;
  if (relative && (base_ns < 0 || base_ns > kMaxTimeNs))
    return false;
  double v = 0.0;  // ns: after base_ns for relative kinds, since the epoch for absolute ones
  switch (kind)
  {
    case kStamp: *t = base_ns; return true;
    case kUint32Ns: *t = base_ns + readAt<uint32_t>(p, offset); return *t <= kMaxTimeNs;
    case kFloat32Sec: v = static_cast<double>(readAt<float>(p, offset)) * 1e9; break;
    case kFloat64Sec: v = readAt<double>(p, offset) * 1e9; break;
    case kFloat64AbsSec: v = readAt<double>(p, offset) * 1e9; break;
    case kFloat64AbsNs: v = readAt<double>(p, offset); break;
  }
  if (!(v > -kMaxOffsetNs && v < kMaxOffsetNs))  // also false for NaN
    return false;
  *t = (relative ? base_ns : 0) + static_cast<int64_t>(v);  // the very sum timeOf() makes
  return *t >= 0 && *t <= kMaxTimeNs;
}

PointTimeSpec detectTimeField(const PointLayout& layout, const std::string& requested, int64_t stamp_ns,
                              const uint8_t* first_point, std::string* error)
{
  PointTimeSpec spec;
  spec.base_ns = stamp_ns;
  const bool automatic = requested.empty() || requested == "auto";
  const std::vector<std::string> candidates =
      automatic ? std::vector<std::string>{"offset_time", "t", "time", kFrameTimeField, "timestamp"}
                : std::vector<std::string>{requested};
  for (const std::string& name : candidates)
  {
    const int i = layout.find(name);
    if (i < 0)
      continue;
    const PointField& f = layout.fields[i];
    spec.offset = f.offset;
    if (f.datatype == kUint32)
      spec.kind = PointTimeSpec::kUint32Ns;
    else if (f.datatype == kFloat32)
      spec.kind = PointTimeSpec::kFloat32Sec;
    else if (f.datatype == kFloat64 && name == "timestamp")
    {
      const double v = first_point ? readAt<double>(first_point, f.offset) : 0.0;
      spec.kind = v > 1e12 ? PointTimeSpec::kFloat64AbsNs : PointTimeSpec::kFloat64AbsSec;
    }
    else if (f.datatype == kFloat64)
      spec.kind = PointTimeSpec::kFloat64Sec;
    else
    {
      if (error)
        *error = "time field '" + name + "' has datatype " + fieldTypeName(f.datatype) +
                 ", expected UINT32 (ns) or FLOAT32/FLOAT64 (s)";
      spec.kind = PointTimeSpec::kStamp;
      if (!automatic)
        return spec;
      continue;
    }
    return spec;
  }
  if (!automatic && error)
    *error = "requested time field '" + requested + "' is not in the cloud";
  spec.kind = PointTimeSpec::kStamp;
  return spec;
}

std::string IntegratorConfig::validate() const
{
  std::ostringstream err;
  if (!std::isfinite(window) || window < 0.01 || window > 10.0)
    err << "integration_time must be in [0.01, 10] s, got " << window;
  else if (!std::isfinite(late_tolerance) || late_tolerance < 0.0 || late_tolerance > window)
    err << "late_tolerance must be in [0, integration_time] s, got " << late_tolerance;
  else if (!std::isfinite(reset_jump) || reset_jump <= late_tolerance)
    err << "reset_jump must be larger than late_tolerance (" << late_tolerance << " s), got " << reset_jump;
  else if (!std::isfinite(max_time_jump) || max_time_jump <= reset_jump || max_time_jump > 4.2e9)
    err << "max_time_jump must be larger than reset_jump (" << reset_jump << " s) and at most 4.2e9 s, got "
        << max_time_jump;
  return err.str();
}

std::string IntegratorParams::validate() const
{
  const std::string err = integrator.validate();
  if (!err.empty())
    return err;
  if (max_points_per_message < 1 || max_points_per_message > 100000000)
    return "max_points_per_message must be in [1, 100000000], got " + std::to_string(max_points_per_message);
  return {};
}

FrameIntegrator::FrameIntegrator(const IntegratorConfig& config) : config_(config)
{
  const std::string err = config.validate();
  if (!err.empty())
    throw std::invalid_argument(err);
  window_ns_ = static_cast<int64_t>(std::llround(config.window * 1e9));
  max_jump_ns_ = static_cast<int64_t>(std::llround(config.max_time_jump * 1e9));
  setTolerances(config.late_tolerance, config.reset_jump);
}

void FrameIntegrator::setTolerances(double late_tolerance, double reset_jump)
{
  IntegratorConfig c = config_;
  c.late_tolerance = late_tolerance;
  c.reset_jump = reset_jump;
  const std::string err = c.validate();
  if (!err.empty())
    throw std::invalid_argument(err);
  config_ = c;
  tolerance_ns_ = static_cast<int64_t>(std::llround(late_tolerance * 1e9));
  reset_ns_ = static_cast<int64_t>(std::llround(reset_jump * 1e9));
}

PointLayout FrameIntegrator::frameLayout(const PointLayout& input)
{
  PointLayout out = input;
  const int i = out.find(kFrameTimeField);
  if (i < 0)
    out.append(kFrameTimeField, kFloat32);
  else if (out.fields[i].datatype != kFloat32 || out.fields[i].count != 1)
    throw std::invalid_argument(std::string("input field '") + kFrameTimeField + "' has datatype " +
                                fieldTypeName(out.fields[i].datatype) + ", expected FLOAT32");
  return out;
}

void FrameIntegrator::openWindow(int64_t t, const PointLayout& input)
{
  if (!open_ || input != input_layout_)
  {
    input_layout_ = input;
    frame_.cloud.layout = frameLayout(input);
    frame_time_offset_ = frame_.cloud.layout.fields[frame_.cloud.layout.find(kFrameTimeField)].offset;
  }
  frame_.stamp_ns = floorDiv(t, window_ns_) * window_ns_;
  frame_.window_ns = window_ns_;
  frame_.cloud.data.clear();
  open_ = true;
}

void FrameIntegrator::emit(std::vector<Frame>* out)
{
  if (!open_ || frame_.cloud.data.empty())
    return;
  frame_.sequence = next_sequence_++;
  stats_.points_out += frame_.cloud.size();
  ++stats_.frames_out;
  Frame done;
  done.stamp_ns = frame_.stamp_ns;
  done.window_ns = frame_.window_ns;
  done.sequence = frame_.sequence;
  done.cloud.layout = frame_.cloud.layout;
  const size_t reserve = frame_.cloud.data.capacity();
  done.cloud.data.swap(frame_.cloud.data);
  frame_.cloud.data.reserve(reserve);  // the next frame will be about as large
  out->push_back(std::move(done));
}

void FrameIntegrator::flush(std::vector<Frame>* out)
{
  emit(out);
  open_ = false;
}

bool FrameIntegrator::checkContinuity(const uint8_t* data, size_t n, uint32_t point_step, int64_t tmin, int64_t tmax,
                                      PacketReport* report)
{
  // By hand: no library watches a timed point stream for resent, reordered or missing packets.
  // A packet is known by its time range, its size and its first and last points' bytes (FNV-1a):
  // two different packets of a real sensor never share all four, a resent one always does.
  uint64_t h = 1469598103934665603ULL;
  for (const uint8_t* p : {data, data + (n - 1) * point_step})
    for (uint32_t i = 0; i < point_step; ++i)
      h = (h ^ p[i]) * 1099511628211ULL;
  const Fingerprint fp{tmin, tmax, n, h};
  if (std::find(recent_.begin(), recent_.end(), fp) != recent_.end())
  {
    report->duplicate = true;
    ++stats_.duplicate_packets;
    stats_.duplicate_points += n;
    return true;
  }
  if (have_latest_ && tmin < latest_ns_ - reset_ns_)
  {
    // A jump back (a bag looping, a driver restarting): the points' loop below resets the frame;
    // the packets remembered belong to the old time line.
    recent_.clear();
    recent_next_ = 0;
    gaps_.clear();
    latest_ns_ = tmax;
  }
  else if (have_latest_ && tmin < latest_ns_)
  {
    report->out_of_order = true;
    ++stats_.out_of_order_packets;
    // A packet overtaken by later ones opened a gap when they arrived: it is not missing after all.
    for (size_t g = 0; g < gaps_.size(); ++g)
    {
      Gap& gap = gaps_[g];
      if (tmin < gap.from || tmax >= gap.to || gap.packets == 0)
        continue;
      const int64_t period = period_ns_ > 0 ? period_ns_ : tmax - tmin;
      const int64_t filled = gap.packets == 1 ? gap.ns : std::min(gap.ns, period);
      --gap.packets;
      gap.ns -= filled;
      --stats_.missing_packets;
      stats_.missing_ns -= filled;
      if (gap.packets == 0)
      {
        --stats_.gaps;
        gaps_.erase(gaps_.begin() + static_cast<std::ptrdiff_t>(g));
      }
      break;
    }
  }
  else if (have_latest_ && period_ns_ > 0)
  {
    // One point spacing after the latest point is where this packet should begin; half a packet
    // later or more, at least one packet is missing (lost by the network, dropped by a full queue).
    const int64_t missing = tmin - latest_ns_ - spacing_ns_;
    if (missing > period_ns_ / 2 && missing <= max_jump_ns_)
    {
      report->gap_ns = missing;
      report->missing_packets = static_cast<uint64_t>(std::max<int64_t>(1, std::llround(double(missing) / period_ns_)));
      ++stats_.gaps;
      stats_.missing_packets += report->missing_packets;
      stats_.missing_ns += missing;
      if (gaps_.size() >= kRecentPackets)
        gaps_.erase(gaps_.begin());
      gaps_.push_back(Gap{latest_ns_ + 1, tmin, report->missing_packets, missing});
    }
  }
  if (!have_latest_ || tmax > latest_ns_)
    latest_ns_ = tmax;
  have_latest_ = true;
  if (n > 1 && tmax > tmin)
  {
    spacing_ns_ = (tmax - tmin) / static_cast<int64_t>(n - 1);
    period_ns_ = tmax - tmin + spacing_ns_;
  }
  if (recent_.size() < kRecentPackets)
    recent_.push_back(fp);
  else
    recent_[recent_next_] = fp;
  recent_next_ = (recent_next_ + 1) % kRecentPackets;
  return false;
}

std::string FrameIntegrator::checkTimes(const PointLayout& layout, const uint8_t* data, size_t n,
                                        const PointTimeSpec& time, int64_t* tmin, int64_t* tmax) const
{
  int64_t lo = std::numeric_limits<int64_t>::max(), hi = std::numeric_limits<int64_t>::min();
  if (time.kind == PointTimeSpec::kStamp || time.kind == PointTimeSpec::kUint32Ns)
  {
    // The driver's own timing (CustomMsg offset_time): every point has a representable offset,
    // so the base and the packet's span decide, whether or not a point is a return. One pass
    // over the offsets alone keeps the check cheap on the hot path.
    if (time.base_ns < 0 || time.base_ns > kMaxTimeNs)
      return "its time base " + std::to_string(time.base_ns) + " ns lies outside what ros::Time holds (1970 to 2106)";
    uint32_t off_lo = 0, off_hi = 0;
    if (time.kind == PointTimeSpec::kUint32Ns)
    {
      off_lo = UINT32_MAX;
      for (size_t i = 0; i < n; ++i)
      {
        const uint32_t o = readAt<uint32_t>(data + i * layout.point_step, time.offset);
        off_lo = std::min(off_lo, o);
        off_hi = std::max(off_hi, o);
      }
    }
    lo = time.base_ns + off_lo;
    hi = time.base_ns + off_hi;
    if (hi > kMaxTimeNs)
      return "its last point's time " + std::to_string(hi) + " ns lies past what ros::Time holds (2106-02-07)";
  }
  else
  {
    const XyzOffsets xyz = xyzOffsets(layout);
    for (size_t i = 0; i < n; ++i)
    {
      const uint8_t* p = data + i * layout.point_step;
      if (!isReturn(readAt<float>(p, xyz.x), readAt<float>(p, xyz.y), readAt<float>(p, xyz.z)))
        continue;  // dropped as invalid whatever its time
      int64_t t = 0;
      if (!time.checkedTimeOf(p, &t))
        return "point " + std::to_string(i) + " of " + std::to_string(n) +
               " has a time that is not a number or lies outside what ros::Time holds (1970 to 2106; time base " +
               std::to_string(time.base_ns) + " ns)";
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  }
  *tmin = lo;
  *tmax = hi;
  if (lo <= hi && hi - lo > max_jump_ns_)
    return "its points span " + seconds((hi - lo) * 1e-9) + " (" + formatTimeNs(lo) + " to " + formatTimeNs(hi) +
           "), more than max_time_jump (" + seconds(config_.max_time_jump) + ")";
  return {};
}

PacketReport FrameIntegrator::addPoints(const PointLayout& layout, const uint8_t* data, size_t n,
                                        const PointTimeSpec& time, std::vector<Frame>* out)
{
  PacketReport report;
  if (n == 0)
    return report;
  int64_t tmin = 0, tmax = -1;
  report.error = checkTimes(layout, data, n, time, &tmin, &tmax);
  const bool has_points = tmin <= tmax;  // some point will be kept
  if (report.error.empty() && has_points && have_recent_ &&
      (tmin < recent_ns_ - max_jump_ns_ || tmax > recent_ns_ + max_jump_ns_))
  {
    // Far from the stream: one glitching packet is refused; a run of packets that agree with
    // each other is a time source that changed (PTP locked or lost), and is followed.
    if (disagreeing_ > 0 && std::llabs(tmax - disagreeing_ns_) <= max_jump_ns_)
      ++disagreeing_;
    else
    {
      disagreeing_ = 1;
      disagreeing_ns_ = tmax;
    }
    if (disagreeing_ >= kAdoptAfterPackets)
    {
      report.adopted = true;
      report.moved_ns = tmax - recent_ns_;
      ++stats_.time_adoptions;
      flush(out);
    }
    else
      report.error = "its points (" + formatTimeNs(tmin) + " to " + formatTimeNs(tmax) + ") lie " +
                     seconds(std::max(std::llabs(tmin - recent_ns_), std::llabs(tmax - recent_ns_)) * 1e-9) +
                     " from the stream's recent time " + formatTimeNs(recent_ns_) + ", more than max_time_jump (" +
                     seconds(config_.max_time_jump) + "); " + std::to_string(kAdoptAfterPackets) +
                     " such packets in a row that agree are taken as a new time source (" +
                     std::to_string(disagreeing_) + " so far)";
  }
  if (!report.error.empty())
  {
    ++stats_.refused_packets;
    stats_.refused_points += n;
    return report;
  }
  if (has_points && checkContinuity(data, n, layout.point_step, tmin, tmax, &report))
    return report;
  if (has_points)
  {
    have_recent_ = true;
    recent_ns_ = tmax;
    disagreeing_ = 0;
  }
  if (open_ && layout != input_layout_)
  {
    // One frame has one layout: a driver that changes its fields closes the frame early.
    ++stats_.layout_changes;
    flush(out);
  }
  const PointLayout frame_layout = open_ ? frame_.cloud.layout : frameLayout(layout);  // throws on a bad field
  const XyzOffsets xyz = xyzOffsets(layout);
  const uint32_t in_step = layout.point_step;
  const uint32_t out_step = frame_layout.point_step;
  stats_.points_in += n;

  for (size_t i = 0; i < n; ++i)
  {
    const uint8_t* p = data + i * in_step;
    if (!isReturn(readAt<float>(p, xyz.x), readAt<float>(p, xyz.y), readAt<float>(p, xyz.z)))
    {
      ++report.invalid;
      continue;
    }
    int64_t t = time.timeOf(p);
    if (!open_)
      openWindow(t, layout);
    else if (t >= frame_.stamp_ns + window_ns_)
    {
      // Whole windows the stream skipped: frames never made (the exact count of frames lost to
      // a gap, which "missing packets" only estimates: packets and windows need not align).
      stats_.empty_windows += static_cast<uint64_t>(floorDiv(t, window_ns_) - floorDiv(frame_.stamp_ns, window_ns_) - 1);
      emit(out);
      openWindow(t, layout);
    }
    else if (t < frame_.stamp_ns)
    {
      const int64_t lag = frame_.stamp_ns - t;
      if (lag > reset_ns_)
      {
        // A bag looping or a driver restarting: keep what we have, start over at the new time.
        report.reset = true;
        report.jump_ns = std::max(report.jump_ns, lag);
        ++stats_.resets;
        emit(out);
        openWindow(t, layout);
      }
      else if (lag > tolerance_ns_)
      {
        ++report.late;
        continue;
      }
      else
      {
        ++report.merged_late;
        t = frame_.stamp_ns;
      }
    }
    std::vector<uint8_t>& buf = frame_.cloud.data;
    const size_t at = buf.size();
    buf.resize(at + out_step);
    std::memcpy(buf.data() + at, p, in_step);
    writeAt<float>(buf.data() + at, frame_time_offset_, static_cast<float>((t - frame_.stamp_ns) * 1e-9));
  }
  stats_.dropped_invalid += report.invalid;
  stats_.dropped_late += report.late;
  stats_.merged_late += report.merged_late;
  return report;
}

}  // namespace livox_surveillance
