// MoG background model: evidence, Stauffer-Grimson updates, model clock and atomic persistence.
#include "livox_surveillance/background_model.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "range_check.h"

namespace livox_surveillance
{
using validation::outOfRange;
namespace
{
constexpr float kInvSqrt2Pi = 0.3989422804f;
// Recurrence (BackgroundModel::recurrence()): the rate of its exponential share, over about ten matches.
constexpr float kRecurRate = 0.1f;
constexpr char kMagic[8] = {'L', 'V', 'X', 'M', 'O', 'G', '\0', '\1'};

// FNV-1a over the bytes: catches flipped and truncated bytes, fast enough for 30 MB models.
struct Checksum
{
  uint64_t h = 1469598103934665603ull;
  void add(const void* data, size_t n)
  {
    const uint8_t* b = static_cast<const uint8_t*>(data);
    for (size_t i = 0; i < n; ++i)
    {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  }
};

// Fixed-size header of a model file. Plain little-endian PODs: the file is meant for the machine
// (or its twins) that wrote it, and a byte-order mismatch shows up as a bad magic.
struct FileHeader
{
  char magic[8];
  uint32_t version;
  uint32_t components;
  int32_t width, height;
  double azimuth_min, azimuth_max, elevation_min, elevation_max;
  double clock;
  double last_time;
  double last_step;
  uint64_t seen_pixels;
  uint64_t payload_bytes;
};

// The checksum stored after the payload: header and every array, in file order.
uint64_t fileChecksum(const FileHeader& h, const std::vector<float>& weight, const std::vector<float>& mean,
                      const std::vector<float>& sigma, const std::vector<uint16_t>& matches,
                      const std::vector<double>& last_hit, bool with_sway, const std::vector<float>& hops,
                      const std::vector<uint16_t>& sway_count, bool with_recur, const std::vector<float>& recur,
                      const std::vector<float>& last_surface)
{
  Checksum sum;
  sum.add(&h, sizeof h);
  sum.add(weight.data(), weight.size() * sizeof(float));
  sum.add(mean.data(), mean.size() * sizeof(float));
  sum.add(sigma.data(), sigma.size() * sizeof(float));
  sum.add(matches.data(), matches.size() * sizeof(uint16_t));
  sum.add(last_hit.data(), last_hit.size() * sizeof(double));
  if (with_sway)  // version 2 on
  {
    sum.add(hops.data(), hops.size() * sizeof(float));
    sum.add(sway_count.data(), sway_count.size() * sizeof(uint16_t));
  }
  if (with_recur)  // version 3 on
  {
    sum.add(recur.data(), recur.size() * sizeof(float));
    sum.add(last_surface.data(), last_surface.size() * sizeof(float));
  }
  return sum.h;
}

std::string errnoText() { return std::strerror(errno); }

bool writeAll(int fd, const void* data, size_t n)
{
  const char* p = static_cast<const char*>(data);
  while (n > 0)
  {
    const ssize_t w = ::write(fd, p, std::min<size_t>(n, 1 << 20));
    if (w < 0)
    {
      if (errno == EINTR)
        continue;
      return false;
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}
}  // namespace

std::string BackgroundModelConfig::validate() const
{
  std::ostringstream e;
  if (outOfRange(background_ratio, 0.01, 0.999))
    e << "background_ratio must be in [0.01, 0.999], got " << background_ratio;
  else if (outOfRange(absorb_time, 0.1, 86400.0))
    e << "absorb_time must be in [0.1, 86400] s, got " << absorb_time;
  else if (outOfRange(match_sigmas, 0.5, 10.0))
    e << "match_sigmas must be in [0.5, 10], got " << match_sigmas;
  else if (outOfRange(min_sigma, 1e-4, 10.0))
    e << "min_sigma must be in [0.0001, 10] m, got " << min_sigma;
  else if (outOfRange(min_sigma_per_metre, 0.0, 1.0))
    e << "min_sigma_per_metre must be in [0, 1], got " << min_sigma_per_metre;
  else if (outOfRange(initial_sigma, min_sigma, 100.0))
    e << "initial_sigma must be in [min_sigma, 100] m, got " << initial_sigma;
  else if (outOfRange(compact_factor, 0.0, 100.0))
    e << "compact_factor must be in [0, 100], got " << compact_factor;
  else if (outOfRange(evidence_threshold, 0.0, 1000.0))
    e << "evidence_threshold must be in [0, 1000] 1/m, got " << evidence_threshold;
  else if (neighbourhood < 0 || neighbourhood > 5)
    e << "neighbourhood must be in [0, 5] pixels, got " << neighbourhood;
  else if (sway_radius < 0 || sway_radius > 32)
    e << "sway_radius must be in [0, 32] pixels, got " << sway_radius;
  else if (outOfRange(sway_reach, 0.0, 10.0))
    e << "sway_reach must be in [0, 10] m, got " << sway_reach;
  else if (outOfRange(sway_hops, 0.0, 1.0))
    e << "sway_hops must be in [0, 1], got " << sway_hops;
  else if (outOfRange(sway_object_share, 0.0, 1.0))
    e << "sway_object_share must be in [0, 1] (1: off), got " << sway_object_share;
  else if (sway_object_hits < 0 || sway_object_hits > 100000)
    e << "sway_object_hits must be in [0, 100000] frames (0: every object judged), got " << sway_object_hits;
  else if (outOfRange(sway_object_hops, 0.0, 1.0) || sway_object_hops <= 0.0)
    e << "sway_object_hops must be in (0, 1], got " << sway_object_hops;
  else if (sway_object_memory < 0 || sway_object_memory > 100000)
    e << "sway_object_memory must be in [0, 100000] frames (0: followed objects never judged), got "
      << sway_object_memory;
  else if (outOfRange(sway_flicker_time, 0.0, 600.0))
    e << "sway_flicker_time must be in [0, 600] s (0: off), got " << sway_flicker_time;
  else if (sway_flicker_count < 1 || sway_flicker_count > 10000)
    e << "sway_flicker_count must be in [1, 10000] tracks, got " << sway_flicker_count;
  else if (outOfRange(sway_flicker_share, 0.0, 1.0))
    e << "sway_flicker_share must be in [0, 1], got " << sway_flicker_share;
  else if (sway_flicker_radius < 0 || sway_flicker_radius > 64)
    e << "sway_flicker_radius must be in [0, 64] pixels (0: the narrow window only), got " << sway_flicker_radius;
  else if (outOfRange(sway_place_time, 0.0, 3600.0))
    e << "sway_place_time must be in [0, 3600] s (0: off), got " << sway_place_time;
  else if (outOfRange(sway_recur_weight, 0.0, 1.0))
    e << "sway_recur_weight must be in [0, 1] (0: off), got " << sway_recur_weight;
  else if (outOfRange(sway_recur_share, 0.0, 1.0))
    e << "sway_recur_share must be in [0, 1], got " << sway_recur_share;
  else if (outOfRange(sway_recur_track_share, 0.0, 1.0))
    e << "sway_recur_track_share must be in [0, 1] (1: off), got " << sway_recur_track_share;
  else if (outOfRange(sway_recur_flicker_share, 0.0, 1.0))
    e << "sway_recur_flicker_share must be in [0, 1] (1: off), got " << sway_recur_flicker_share;
  else if (outOfRange(sway_handover_gap, 0.0, 100.0))
    e << "sway_handover_gap must be in [0, 100] clustering tolerances (0: off), got " << sway_handover_gap;
  else if (outOfRange(sway_handover_shrink, 0.0, 1.0))
    e << "sway_handover_shrink must be in [0, 1] (0: off), got " << sway_handover_shrink;
  else if (outOfRange(sway_handover_width, 0.0, 100.0))
    e << "sway_handover_width must be in [0, 100] m, got " << sway_handover_width;
  else if (outOfRange(sway_hold_growth, 0.0, 100.0))
    e << "sway_hold_growth must be in [0, 100] (0: off), got " << sway_hold_growth;
  else if (sway_hold_flicker_count < 0 || sway_hold_flicker_count > 10000)
    e << "sway_hold_flicker_count must be in [0, 10000] tracks (0: off), got " << sway_hold_flicker_count;
  else if (outOfRange(sway_split_flicker_share, 0.0, 1.0))
    e << "sway_split_flicker_share must be in [0, 1] (1: off), got " << sway_split_flicker_share;
  else if (outOfRange(sway_beside_width, 0.0, 100.0))
    e << "sway_beside_width must be in [0, 100] m (0: off), got " << sway_beside_width;
  else if (outOfRange(sway_drop_recur_share, 0.0, 1.0))
    e << "sway_drop_recur_share must be in [0, 1] (1: off), got " << sway_drop_recur_share;
  else if (outOfRange(recover_weight, 0.0, 1.0))
    e << "recover_weight must be in [0, 1], got " << recover_weight;
  else if (pore_radius < -1 || pore_radius > 5)
    e << "pore_radius must be in [-1, 5] pixels (-1: off), got " << pore_radius;
  else if (pore_reach < 0 || pore_reach > 4096)
    e << "pore_reach must be in [0, 4096] pixels (0: off), got " << pore_reach;
  else if (outOfRange(max_time_step, 0.001, 3600.0))
    e << "max_time_step must be in [0.001, 3600] s, got " << max_time_step;
  else if (outOfRange(warmup_time, 0.0, 86400.0))
    e << "warmup_time must be in [0, 86400] s, got " << warmup_time;
  return e.str();
}

double BackgroundModelConfig::ratePerSecond() const
{
  // Object weight 1 - exp(-r t) overtakes the surface's exp(-r t) at r t = ln 2.
  return std::log(2.0) / absorb_time;
}

BackgroundModel::BackgroundModel(const LatticeSpec& lattice, const BackgroundModelConfig& config)
  : lattice_(lattice)
{
  const std::string err = validateLattice(lattice);
  if (!err.empty())
    throw std::invalid_argument("background model lattice '" + lattice.name + "': " + err);
  setConfig(config);
  pitch_azimuth_ = static_cast<float>((lattice.azimuth_max - lattice.azimuth_min) / lattice.width);
  pitch_elevation_ = static_cast<float>((lattice.elevation_max - lattice.elevation_min) / lattice.height);
  // The pixel centres' rays, as SphericalProjection::pixelDirection() gives them, without its
  // trigonometry per call: per column and per row.
  const SphericalProjection projection(lattice);
  for (int c = 0; c < lattice.width; ++c)
  {
    double az, el;
    projection.pixelToAngle(c, 0, &az, &el);
    cos_az_.push_back(std::cos(az));
    sin_az_.push_back(std::sin(az));
  }
  for (int r = 0; r < lattice.height; ++r)
  {
    double az, el;
    projection.pixelToAngle(0, r, &az, &el);
    cos_el_.push_back(std::cos(el));
    sin_el_.push_back(std::sin(el));
  }
  reset();
}

void BackgroundModel::setConfig(const BackgroundModelConfig& config)
{
  const std::string err = config.validate();
  if (!err.empty())
    throw std::invalid_argument(err);
  // The recurrence is learnt only while the recurring-surface test is on (update() skips its work
  // otherwise); switched on again, it starts afresh rather than from a stale record.
  if (config_.sway_recur_weight <= 0.0 && config.sway_recur_weight > 0.0)
    for (PixelState& px : px_)
    {
      std::fill(std::begin(px.recur), std::end(px.recur), 0.f);
      px.last_surface = kNaN;
    }
  config_ = config;
  tau_ = 1.0 / config_.ratePerSecond();
  refreshBackgroundCounts();  // (the background set depends on compact_factor, background_ratio, min_sigma)
}

void BackgroundModel::refreshBackgroundCounts()
{
  for (int p = 0; p < static_cast<int>(px_.size()); ++p)  // (empty in the constructor, before reset())
    px_[static_cast<size_t>(p)].background_count = static_cast<uint8_t>(countBackground(p));
}

void BackgroundModel::reset()
{
  const size_t n = static_cast<size_t>(pixelCount());
  PixelState unseen{};
  unseen.last_hit = -1.0;
  unseen.last_surface = kNaN;
  px_.assign(n, unseen);
  hops_.assign(n, 0.f);
  clock_ = 0.0;
  last_time_ = 0.0;
  last_step_ = 0.1;
  has_time_ = false;
  seen_pixels_ = 0;
}

// The file's arrays, in the structure-of-arrays layout the model files have always had.
struct BackgroundModel::Columns
{
  std::vector<float> weight, mean, sigma;
  std::vector<uint16_t> matches;
  std::vector<double> last_hit;
  std::vector<float> hops;
  std::vector<uint16_t> sway_count;
  std::vector<float> recur, last_surface;
};

BackgroundModel::Columns BackgroundModel::columns() const
{
  const size_t n = px_.size(), k = kComponents;
  Columns c;
  c.weight.resize(n * k);
  c.mean.resize(n * k);
  c.sigma.resize(n * k);
  c.matches.resize(n * k);
  c.recur.resize(n * k);
  c.last_hit.resize(n);
  c.sway_count.resize(n);
  c.last_surface.resize(n);
  c.hops = hops_;
  for (size_t p = 0; p < n; ++p)
  {
    const PixelState& s = px_[p];
    std::copy(std::begin(s.weight), std::end(s.weight), c.weight.begin() + p * k);
    std::copy(std::begin(s.mean), std::end(s.mean), c.mean.begin() + p * k);
    std::copy(std::begin(s.sigma), std::end(s.sigma), c.sigma.begin() + p * k);
    std::copy(std::begin(s.matches), std::end(s.matches), c.matches.begin() + p * k);
    std::copy(std::begin(s.recur), std::end(s.recur), c.recur.begin() + p * k);
    c.last_hit[p] = s.last_hit;
    c.sway_count[p] = s.sway_count;
    c.last_surface[p] = s.last_surface;
  }
  return c;
}

void BackgroundModel::setColumns(const Columns& c)
{
  const size_t n = px_.size(), k = kComponents;
  for (size_t p = 0; p < n; ++p)
  {
    PixelState& s = px_[p];
    std::copy(c.weight.begin() + p * k, c.weight.begin() + (p + 1) * k, s.weight);
    std::copy(c.mean.begin() + p * k, c.mean.begin() + (p + 1) * k, s.mean);
    std::copy(c.sigma.begin() + p * k, c.sigma.begin() + (p + 1) * k, s.sigma);
    std::copy(c.matches.begin() + p * k, c.matches.begin() + (p + 1) * k, s.matches);
    std::copy(c.recur.begin() + p * k, c.recur.begin() + (p + 1) * k, s.recur);
    s.last_hit = c.last_hit[p];
    s.sway_count = c.sway_count[p];
    s.last_surface = c.last_surface[p];
  }
  hops_ = c.hops;
  refreshBackgroundCounts();
}

size_t BackgroundModel::fileBytesPerPixel(bool with_sway, bool with_recur)
{
  // weight, mean, sigma and matches per component, the last hit; the sway record's share and
  // count; the recurrence per component and the last surface
  return kComponents * (3 * sizeof(float) + sizeof(uint16_t)) + sizeof(double) +
         (with_sway ? sizeof(float) + sizeof(uint16_t) : 0) + (with_recur ? (kComponents + 1) * sizeof(float) : 0);
}

size_t BackgroundModel::bytesPerPixel() { return fileBytesPerPixel(true, true); }

size_t BackgroundModel::memoryPerPixel() { return sizeof(PixelState) + sizeof(float); }

ClockReport BackgroundModel::advanceClock(double t)
{
  ClockReport r;
  if (!has_time_)
  {
    has_time_ = true;
    last_time_ = t;
    return r;
  }
  double step = t - last_time_;
  if (step < 0.0 || step > config_.max_time_step)
  {
    r.backward = step < 0.0;
    r.gap = !r.backward;
    r.jump = step;
    step = last_step_;
  }
  else if (step > 0.0)
    last_step_ = step;
  clock_ += step;
  last_time_ = t;
  return r;
}

inline float BackgroundModel::componentDensity(const PixelState& px, int k, float d) const
{
  const float s = px.sigma[k];
  const float z = (d - px.mean[k]) / s;
  if (z * z > 50.f)  // beyond 7 sigma the term is below 1e-10 of its peak
    return 0.f;
  return px.weight[k] * kInvSqrt2Pi / s * std::exp(-0.5f * z * z);
}

int BackgroundModel::countBackground(int p) const
{
  const PixelState& s = px_[static_cast<size_t>(p)];
  if (s.weight[0] <= 0.f)
    return 0;
  if (s.weight[0] <= 0.5f)  // only then can the "no return" mass 1 - sum(w) outweigh the top component
  {
    float sum = 0.f;
    for (int k = 0; k < kComponents; ++k)
      sum += s.weight[k];
    if (1.f - sum >= s.weight[0])
      return 0;  // "no return" is still the strongest: every return is foreground
  }
  if (s.sigma[0] < config_.compact_factor * sigmaFloor(s.mean[0]))
    return 1;
  float acc = 0.f;
  int k = 0;
  while (k < kComponents && s.weight[k] > 0.f && acc <= config_.background_ratio)
    acc += s.weight[k++];
  return k;
}

float BackgroundModel::evidence(int p, float d) const
{
  const PixelState& s = px_[static_cast<size_t>(p)];
  if (s.weight[0] <= 0.f)
    return 0.f;
  const int nb = s.background_count;
  float f = 0.f;
  for (int k = 0; k < nb; ++k)
    f += componentDensity(s, k, d);
  // The surface behind: a weaker component farther than the top one (see the header).
  const float behind = s.mean[0] + static_cast<float>(config_.match_sigmas) * s.sigma[0];
  for (int k = nb; k < kComponents; ++k)
  {
    if (s.weight[k] < config_.recover_weight)
      break;  // sorted by weight: the rest are weaker still
    if (s.mean[k] > behind)
      f += componentDensity(s, k, d);
  }
  return f;
}

bool BackgroundModel::onTopSurface(int p, float d) const
{
  const PixelState& s = px_[static_cast<size_t>(p)];
  return s.weight[0] > 0.f && std::fabs(d - s.mean[0]) <= static_cast<float>(config_.match_sigmas) * s.sigma[0] &&
         s.background_count > 0;
}

bool BackgroundModel::poreReturn(int p, float d, const uint8_t* front_seen) const
{
  const int r = config_.pore_radius;
  if (r < 0 || !front_seen || !(d > 0.f) || !std::isfinite(d) || backgroundCount(p) == 0)
    return false;
  const float gate = static_cast<float>(config_.match_sigmas);
  {
    const PixelState& s = px_[static_cast<size_t>(p)];
    if (d <= s.mean[0] + gate * s.sigma[0])
      return false;  // not behind the own pixel's surface: whatever it is, it is not a pore return
  }
  const int w = lattice_.width, h = lattice_.height;
  const int row = p / w, col = p % w;
  // by hand: a plain (2r+1)^2 window scan over this frame's flags.
  for (int y = std::max(0, row - r); y <= std::min(h - 1, row + r); ++y)
    for (int x = std::max(0, col - r); x <= std::min(w - 1, col + r); ++x)
    {
      const int q = y * w + x;
      if (!front_seen[q])
        continue;
      const PixelState& s = px_[static_cast<size_t>(q)];
      if (d > s.mean[0] + gate * s.sigma[0])
        return true;
    }
  return config_.pore_reach > 0 && onSurfaceBeyond(p, d);
}

Eigen::Vector3d BackgroundModel::rayOf(int p) const
{
  const int row = p / lattice_.width, col = p % lattice_.width;
  return Eigen::Vector3d(cos_el_[row] * cos_az_[col], cos_el_[row] * sin_az_[col], sin_el_[row]);
}

bool BackgroundModel::onSurfaceBeyond(int p, float d) const
{
  // A canopy at 30 m is hit in few pixels around a pore return in the same frame, so poreReturn()'s
  // window rarely finds it; and the ground 70 m behind it, seen in a third of the shots but spread
  // in range at grazing incidence, takes minutes to build a component of recover_weight in the
  // canopy's pixels. What is behind the canopy is seen beside it, though. For a plane n.x = c the
  // inverse range along a unit ray u is n.u / c: linear in u, so three coefficients fitted to the
  // surface beside the front predict it behind the front (Eigen's solve; the pixel search is by hand).
  const int w = lattice_.width, h = lattice_.height;
  const float gate = static_cast<float>(config_.match_sigmas);
  if (p < 0 || p >= w * h || backgroundCount(p) == 0 || !std::isfinite(d) ||
      !(d > px_[static_cast<size_t>(p)].mean[0] + gate * px_[static_cast<size_t>(p)].sigma[0]))
    return false;  // only a return behind the pixel's own top surface can have come through it
  const int row = p / w, col = p % w;
  // Beyond: a top surface nearer the return than the front (the canopy's leaves lie up to its
  // depth behind its top component; the ground seen through it tens of metres farther).
  const float beyond = 0.5f * (px_[static_cast<size_t>(p)].mean[0] + d);
  int used[2 * 3 * kBeyondPerSide];
  int n = 0, sides = 0;
  unsigned rows = 0;  // bit y - row + 1 of each row a pixel was found in
  for (const int step : {-1, 1})
  {
    const int before = n;
    for (int y = std::max(0, row - 1); y <= std::min(h - 1, row + 1); ++y)
    {
      int got = 0;
      for (int x = col + step; x >= 0 && x < w && std::abs(x - col) <= config_.pore_reach && got < kBeyondPerSide;
           x += step)
      {
        const PixelState& s = px_[static_cast<size_t>(y * w + x)];
        if (s.background_count == 0 || !(s.mean[0] > beyond))
          continue;  // nothing learnt, or the front (or something in front of it)
        used[n++] = y * w + x;
        ++got;
        rows |= 1u << (y - row + 1);
      }
    }
    sides += n > before;
  }
  // Pixels of one row fix the plane's tilt across rows only through the curvature of that row's
  // rays: a few centimetres of noise then move the prediction one row away by metres.
  if (n < kBeyondMin || sides < 2 || rows == 1u || rows == 2u || rows == 4u)
    return false;
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i)
  {
    const Eigen::Vector3d u = rayOf(used[i]);
    a += u * u.transpose();
    b += u / px_[static_cast<size_t>(used[i])].mean[0];
  }
  const Eigen::Vector3d coef = a.ldlt().solve(b);
  auto rangeAt = [&](int q) {
    const double inv = coef.dot(rayOf(q));
    return inv > 0.0 ? 1.0 / inv : -1.0;
  };
  double sigma = 0.0;
  for (int i = 0; i < n; ++i)
  {
    const PixelState& s = px_[static_cast<size_t>(used[i])];
    const double r = rangeAt(used[i]);
    if (!(r > 0.0) || std::fabs(r - s.mean[0]) > 2.0 * gate * s.sigma[0])
      return false;  // not one plane beside the front: no prediction
    sigma += s.sigma[0];
  }
  sigma /= n;
  const double expect = rangeAt(p);
  if (!(expect > 0.0) || !std::isfinite(expect))
    return false;
  // At grazing incidence the pixel's returns spread over the plane's range change across one row.
  const int up = std::max(0, row - 1), down = std::min(h - 1, row + 1);
  const double r_up = rangeAt(up * w + col), r_down = rangeAt(down * w + col);
  const double span = r_up > 0.0 && r_down > 0.0 && down > up ? std::fabs(r_up - r_down) / (down - up) : 0.0;
  return std::fabs(d - expect) <= gate * sigma + 0.5 * span;
}

float BackgroundModel::neighbourhoodEvidence(int p, float d, Match* where) const
{
  float best = evidence(p, d);
  const int r = config_.neighbourhood;
  const float thr = static_cast<float>(config_.evidence_threshold);
  if (where)
    *where = best >= thr ? kOwnPixel : kNoMatch;
  if (r == 0 || best >= thr)
    return best;
  const int w = lattice_.width, h = lattice_.height;
  const int row = p / w, col = p % w;
  for (int y = std::max(0, row - r); y <= std::min(h - 1, row + r); ++y)
    for (int x = std::max(0, col - r); x <= std::min(w - 1, col + r); ++x)
    {
      const int q = y * w + x;
      if (q != p)
        best = std::max(best, evidence(q, d));
    }
  if (where && best >= thr)
    *where = backgroundCount(p) > 0 ? kElsewhere : kUnknown;
  return best;
}

float BackgroundModel::swayEvidence(int p, float d) const
{
  const int cap = config_.sway_radius, inner = config_.neighbourhood;
  // Only where the point's own pixel has seen motion: open ground, walls and the paths people take
  // keep the 3 x 3 match (measured on the calm courtyard: without this test recall 0.905, with it 0.923).
  if (cap <= inner || !(d > 0.f) || !moving(p))
    return 0.f;
  // Range-aware: the canopy's lateral reach in metres is a number of pixels that shrinks with range.
  const float reach = static_cast<float>(config_.sway_reach) / d;
  const int rx = std::min(cap, static_cast<int>(std::ceil(reach / pitch_azimuth_)));
  const int ry = std::min(cap, static_cast<int>(std::ceil(reach / pitch_elevation_)));
  if (rx <= inner && ry <= inner)
    return 0.f;
  const int w = lattice_.width, h = lattice_.height;
  const int row = p / w, col = p % w;
  const float thr = static_cast<float>(config_.evidence_threshold);
  float best = 0.f;
  // by hand: a plain window scan; the moving() test (two floats) rejects most pixels before evidence().
  for (int y = std::max(0, row - ry); y <= std::min(h - 1, row + ry); ++y)
  {
    const bool inner_row = std::abs(y - row) <= inner;
    for (int x = std::max(0, col - rx); x <= std::min(w - 1, col + rx); ++x)
    {
      if (inner_row && std::abs(x - col) <= inner)
        continue;  // neighbourhoodEvidence() has looked there
      const int q = y * w + x;
      if (!moving(q))
        continue;
      best = std::max(best, evidence(q, d));
      if (best >= thr)
        return best;
    }
  }
  return best;
}

bool BackgroundModel::nearSwayingSurface(int p, float d, int radius) const
{
  return nearMovingSurface<false>(p, d, radius);
}

bool BackgroundModel::nearRecurringSurface(int p, float d) const
{
  return config_.sway_recur_weight > 0.0 && nearMovingSurface<true>(p, d, -1);
}

bool BackgroundModel::onRecurringComponent(int p, float d) const
{
  const double bar = config_.sway_drop_recur_share;
  if (bar >= 1.0 || config_.sway_recur_weight <= 0.0 || !(d > 0.f) || !std::isfinite(d))
    return false;
  const PixelState& s = px_[static_cast<size_t>(p)];
  const float gate = static_cast<float>(config_.match_sigmas);
  for (int k = s.background_count; k < kComponents && s.weight[k] > 0.f; ++k)
    if (s.recur[k] > bar && s.matches[k] >= kTipMatches && std::fabs(s.mean[k] - d) <= gate * s.sigma[k])
      return true;
  return false;
}

template <bool recurring>
bool BackgroundModel::nearMovingSurface(int p, float d, int radius) const
{
  const int cap = radius >= 0 ? radius : config_.sway_radius, inner = config_.neighbourhood;
  if (config_.sway_radius <= 0 || cap <= 0 || !(d > 0.f) || !std::isfinite(d))
    return false;
  const float reach = static_cast<float>(config_.sway_reach);
  // A lower bar than moving(): the pixels a canopy covers only at the far end of its swing (its
  // edge against a wall or the sky) record hops less often than those it always covers, and the
  // fragments it leaves there are the foliage objects (measured: README "Strong sway").
  const float hops = static_cast<float>(config_.sway_object_hops);
  const int rx = std::max(inner, std::min(cap, static_cast<int>(std::ceil(reach / d / pitch_azimuth_))));
  const int ry = std::max(inner, std::min(cap, static_cast<int>(std::ceil(reach / d / pitch_elevation_))));
  const int w = lattice_.width, h = lattice_.height;
  const int row = p / w, col = p % w;
  // by hand: a plain window scan, as swayEvidence(); moving() rejects most pixels first.
  for (int y = std::max(0, row - ry); y <= std::min(h - 1, row + ry); ++y)
    for (int x = std::max(0, col - rx); x <= std::min(w - 1, col + rx); ++x)
    {
      const int q = y * w + x;
      if (hops_[q] < hops)
        continue;
      const PixelState& s = px_[static_cast<size_t>(q)];
      const int nb = s.background_count;
      if constexpr (!recurring)
      {
        // The background components only: weaker ones may be passing traffic's.
        for (int k = 0; k < nb; ++k)
          if (std::fabs(s.mean[k] - d) <= reach)
            return true;
      }
      else
      {
        // The weaker ones that come and go (recurrence()): what the swing reaches, not a waiting vehicle.
        const float min_weight = static_cast<float>(config_.sway_recur_weight),
                    min_recur = static_cast<float>(config_.sway_recur_share);
        for (int k = nb; k < kComponents && s.weight[k] >= min_weight; ++k)
          if (s.recur[k] > min_recur && s.matches[k] >= kRecurMatches && std::fabs(s.mean[k] - d) <= reach)
            return true;
      }
    }
  return false;
}

void BackgroundModel::update(int p, const float* ranges, int n, const uint8_t* matched)
{
  if (n <= 0)
    return;
  PixelState& px = px_[static_cast<size_t>(p)];
  float* w = px.weight;
  float* mu = px.mean;
  float* sg = px.sigma;
  uint16_t* cnt = px.matches;
  float* rc = px.recur;
  const bool recur = config_.sway_recur_weight > 0.0;  // (learnt only while the test is on)
  const bool fresh = px.last_hit < 0.0;
  if (fresh)
    ++seen_pixels_;
  // A never-seen pixel learns its first frame at once while the model warms up: there is no
  // history to weigh against, and a pixel on the rosette's edge may wait seconds for its next hit.
  // After the warm-up, a pixel that never returned anything (sky, out of range, black surfaces)
  // was empty background: its first returns are a new object against that "no return" mass,
  // which is kept as 1 - sum(weights), and must outlast it like any object (absorb_time).
  const bool at_once = fresh && clock_ < config_.warmup_time;
  const double dt = fresh ? last_step_ : std::max(0.0, clock_ - px.last_hit);
  // Equal share of the elapsed time per point: n points in one frame forget as much as one would.
  const float a_step = 1.f - std::exp(static_cast<float>(-dt / (tau_ * n)));
  const float a_new = 1.f - std::exp(static_cast<float>(-std::min(dt, last_step_) / (tau_ * n)));
  const float gate = static_cast<float>(config_.match_sigmas);
  if (matched && !fresh && w[0] > 0.f)
  {
    // The sway record, from the points that are background in the end only: how often their
    // background was found only in another pixel. Same time-based rate as the components.
    for (int j = 0; j < n; ++j)
    {
      if (matched[j] == kNoMatch || matched[j] == kUnknown || !(ranges[j] > 0.f) || !std::isfinite(ranges[j]))
        continue;
      if (px.sway_count < 65535)
        ++px.sway_count;
      const float rate = std::max(a_step, 1.f / px.sway_count);
      hops_[p] += rate * ((matched[j] == kElsewhere ? 1.f : 0.f) - hops_[p]);
    }
  }
  for (int j = 0; j < n; ++j)
  {
    const float d = ranges[j];
    if (!(d > 0.f) || !std::isfinite(d))
      continue;
    const float a = at_once ? 1.f / (j + 1) : a_step;
    float sum = 0.f;
    for (int k = 0; k < kComponents; ++k)
      sum += w[k];
    const float empty = std::max(0.f, 1.f - sum) * (1.f - a);  // the "no return" mass, decayed
    int m = -1;
    for (int k = 0; k < kComponents && w[k] > 0.f; ++k)
      if (std::fabs(d - mu[k]) <= gate * sg[k])
      {
        m = k;
        break;
      }
    for (int k = 0; k < kComponents; ++k)
      w[k] *= 1.f - a;
    if (m >= 0)
    {
      // Recurrence: an arrival when the pixel's previous return was another surface (or none).
      if (recur)
      {
        const float last = px.last_surface;
        const float arrival = std::isfinite(last) && std::fabs(last - mu[m]) <= gate * sg[m] ? 0.f : 1.f;
        rc[m] += std::max(kRecurRate, 1.f / (cnt[m] + 1)) * (arrival - rc[m]);
      }
      w[m] += a;
      if (cnt[m] < 65535)
        ++cnt[m];
      // The 1/count term lets a young component converge as a running mean, later a/w takes over.
      const float rho = std::min(1.f, std::max(w[m] > 0.f ? a / w[m] : 1.f, 1.f / cnt[m]));
      const float diff = d - mu[m];
      mu[m] += rho * diff;
      const float var = (1.f - rho) * sg[m] * sg[m] + rho * diff * diff;
      sg[m] = std::max(std::sqrt(var), sigmaFloor(mu[m]));
    }
    else
    {
      // Replace the weakest component (the last: components are kept sorted by weight).
      m = kComponents - 1;
      for (int k = 0; k < kComponents; ++k)
        if (w[k] <= 0.f)
        {
          m = k;
          break;
        }
      // Credit a new component only with the last frame's time, not with all of dt: the object
      // may have arrived just now, and crediting it the whole gap since the pixel's last hit (up
      // to seconds at the rosette's edge) would absorb stopped objects early.
      w[m] = at_once ? a : std::max(std::min(a, a_new), 1e-4f);
      mu[m] = d;
      sg[m] = std::max(static_cast<float>(config_.initial_sigma), sigmaFloor(d));
      cnt[m] = 1;
      if (recur)
        rc[m] = 1.f;
      // Renormalise the returns so that they and the "no return" mass sum to 1 (the replaced
      // component's weight is shared out, as in Stauffer-Grimson).
      float real = 0.f;
      for (int k = 0; k < kComponents; ++k)
        real += w[k];
      const float scale = (1.f - empty) / real;
      for (int k = 0; k < kComponents; ++k)
        w[k] *= scale;
    }
    // Component m with its neighbour j, every per-component array.
    auto swapWith = [&](int j) {
      std::swap(w[m], w[j]);
      std::swap(mu[m], mu[j]);
      std::swap(sg[m], sg[j]);
      std::swap(cnt[m], cnt[j]);
      if (recur)
        std::swap(rc[m], rc[j]);
      m = j;
    };
    // Only component m changed relative to the others: move it up to its place.
    while (m > 0 && w[m] > w[m - 1])
      swapWith(m - 1);
    // A replaced slot may now be weaker than those after it (it was an empty slot in the middle
    // only when the later ones are empty too, so moving down is only needed after replacement).
    while (m + 1 < kComponents && w[m + 1] > w[m])
      swapWith(m + 1);
    if (recur)
      px.last_surface = mu[m];
  }
  px.background_count = static_cast<uint8_t>(countBackground(p));
  px.last_hit = clock_;
}

void BackgroundModel::backgroundImage(cv::Mat* out) const
{
  out->create(lattice_.height, lattice_.width, CV_32FC1);
  float* img = out->ptr<float>();
  for (int p = 0; p < pixelCount(); ++p)
    img[p] = backgroundRange(p);
}

bool BackgroundModel::operator==(const BackgroundModel& o) const
{
  auto same = [](const PixelState& a, const PixelState& b) {
    return std::equal(std::begin(a.weight), std::end(a.weight), std::begin(b.weight)) &&
           std::equal(std::begin(a.mean), std::end(a.mean), std::begin(b.mean)) &&
           std::equal(std::begin(a.sigma), std::end(a.sigma), std::begin(b.sigma)) &&
           std::equal(std::begin(a.matches), std::end(a.matches), std::begin(b.matches)) &&
           std::equal(std::begin(a.recur), std::end(a.recur), std::begin(b.recur)) && a.last_hit == b.last_hit &&
           a.sway_count == b.sway_count &&
           (a.last_surface == b.last_surface || (std::isnan(a.last_surface) && std::isnan(b.last_surface)));
  };
  return lattice_ == o.lattice_ && clock_ == o.clock_ && seen_pixels_ == o.seen_pixels_ && hops_ == o.hops_ &&
         std::equal(px_.begin(), px_.end(), o.px_.begin(), o.px_.end(), same);
}

uint64_t BackgroundModel::payloadBytes(bool with_sway, bool with_recur) const
{
  return static_cast<uint64_t>(px_.size()) * fileBytesPerPixel(with_sway, with_recur);
}

std::string BackgroundModel::save(const std::string& path) const
{
  FileHeader h;
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.version = kFileVersion;
  h.components = kComponents;
  h.width = lattice_.width;
  h.height = lattice_.height;
  h.azimuth_min = lattice_.azimuth_min;
  h.azimuth_max = lattice_.azimuth_max;
  h.elevation_min = lattice_.elevation_min;
  h.elevation_max = lattice_.elevation_max;
  h.clock = clock_;
  h.last_time = last_time_;
  h.last_step = last_step_;
  h.seen_pixels = seen_pixels_;
  h.payload_bytes = payloadBytes(true, true);
  const Columns c = columns();
  const uint64_t checksum = fileChecksum(h, c.weight, c.mean, c.sigma, c.matches, c.last_hit, true, c.hops,
                                         c.sway_count, true, c.recur, c.last_surface);

  // Write beside the target and rename: a crash at any point leaves either the old file or the
  // new one, never a half-written model under the real name.
  // The temporary name is made anew (O_EXCL) and never followed if it is a link (O_NOFOLLOW): a
  // link planted at that name in a shared folder cannot redirect the write to another file. A
  // leftover of a crashed save of this pid is removed first (unlink removes a link, not its target).
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  ::unlink(tmp.c_str());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW, 0644);
  if (fd < 0)
    return "cannot create " + tmp + ": " + errnoText();
  bool ok = writeAll(fd, &h, sizeof h) && writeAll(fd, c.weight.data(), c.weight.size() * sizeof(float)) &&
            writeAll(fd, c.mean.data(), c.mean.size() * sizeof(float)) &&
            writeAll(fd, c.sigma.data(), c.sigma.size() * sizeof(float)) &&
            writeAll(fd, c.matches.data(), c.matches.size() * sizeof(uint16_t)) &&
            writeAll(fd, c.last_hit.data(), c.last_hit.size() * sizeof(double)) &&
            writeAll(fd, c.hops.data(), c.hops.size() * sizeof(float)) &&
            writeAll(fd, c.sway_count.data(), c.sway_count.size() * sizeof(uint16_t)) &&
            writeAll(fd, c.recur.data(), c.recur.size() * sizeof(float)) &&
            writeAll(fd, c.last_surface.data(), c.last_surface.size() * sizeof(float)) &&
            writeAll(fd, &checksum, sizeof checksum);
  const std::string write_err = ok ? "" : errnoText();
  ok = ok && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok)
  {
    ::unlink(tmp.c_str());
    return "cannot write " + tmp + ": " + (write_err.empty() ? errnoText() : write_err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0)
  {
    const std::string e = errnoText();
    ::unlink(tmp.c_str());
    return "cannot rename " + tmp + " to " + path + ": " + e;
  }
  return {};
}

std::string BackgroundModel::load(const std::string& path)
{
  reset();
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return "no background model at " + path + " (" + errnoText() + "): starting a fresh model";

  auto reject = [&](const std::string& why) {
    in.close();
    reset();
    const std::string aside = path + ".bad-" + std::to_string(static_cast<long long>(std::time(nullptr)));
    std::string kept = "; kept aside as " + aside;
    if (std::rename(path.c_str(), aside.c_str()) != 0)
      kept = "; could not move it aside (" + errnoText() + ")";
    return "background model " + path + " " + why + kept + ": starting a fresh model";
  };

  FileHeader h;
  if (!in.read(reinterpret_cast<char*>(&h), sizeof h))
    return reject("is truncated (shorter than its header)");
  if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0)
    return reject("is not a livox_surveillance background model (bad magic)");
  // Version 1 files (before the sway record) still load, the record then starts empty; so do
  // version 2 files (before the recurrence), which then starts at 0 (no surface recurs until seen to).
  const bool with_sway = h.version >= 2, with_recur = h.version >= 3;
  if (h.version < 1 || h.version > kFileVersion)
    return reject("has format version " + std::to_string(h.version) + ", this build reads versions 1 to " +
                  std::to_string(kFileVersion));
  LatticeSpec file_lattice = lattice_;
  file_lattice.width = h.width;
  file_lattice.height = h.height;
  file_lattice.azimuth_min = h.azimuth_min;
  file_lattice.azimuth_max = h.azimuth_max;
  file_lattice.elevation_min = h.elevation_min;
  file_lattice.elevation_max = h.elevation_max;
  if (h.components != kComponents || file_lattice != lattice_)
  {
    std::ostringstream why;
    constexpr double deg = 180.0 / M_PI;
    why << "was made for another lattice (" << h.width << " x " << h.height << " px, azimuth ["
        << h.azimuth_min * deg << ", " << h.azimuth_max * deg << "] deg, elevation [" << h.elevation_min * deg
        << ", " << h.elevation_max * deg << "] deg, " << h.components << " components) than the configured one ("
        << lattice_.width << " x " << lattice_.height << " px, azimuth [" << lattice_.azimuth_min * deg << ", "
        << lattice_.azimuth_max * deg << "] deg, elevation [" << lattice_.elevation_min * deg << ", "
        << lattice_.elevation_max * deg << "] deg, " << kComponents << " components)";
    return reject(why.str());
  }
  const uint64_t expected = payloadBytes(with_sway, with_recur);
  if (h.payload_bytes != expected)
    return reject("declares " + std::to_string(h.payload_bytes) + " payload bytes, expected " +
                  std::to_string(expected));
  uint64_t stored_sum = 0;
  Columns c = columns();  // a fresh model's: what an older file does not hold stays as reset() left it
  const bool ok = in.read(reinterpret_cast<char*>(c.weight.data()), c.weight.size() * sizeof(float)) &&
                  in.read(reinterpret_cast<char*>(c.mean.data()), c.mean.size() * sizeof(float)) &&
                  in.read(reinterpret_cast<char*>(c.sigma.data()), c.sigma.size() * sizeof(float)) &&
                  in.read(reinterpret_cast<char*>(c.matches.data()), c.matches.size() * sizeof(uint16_t)) &&
                  in.read(reinterpret_cast<char*>(c.last_hit.data()), c.last_hit.size() * sizeof(double)) &&
                  (!with_sway ||
                   (in.read(reinterpret_cast<char*>(c.hops.data()), c.hops.size() * sizeof(float)) &&
                    in.read(reinterpret_cast<char*>(c.sway_count.data()), c.sway_count.size() * sizeof(uint16_t)))) &&
                  (!with_recur ||
                   (in.read(reinterpret_cast<char*>(c.recur.data()), c.recur.size() * sizeof(float)) &&
                    in.read(reinterpret_cast<char*>(c.last_surface.data()), c.last_surface.size() * sizeof(float)))) &&
                  in.read(reinterpret_cast<char*>(&stored_sum), sizeof stored_sum);
  if (!ok)
    return reject("is truncated (its data ends early)");
  if (in.peek() != std::char_traits<char>::eof())
    return reject("has trailing bytes after its checksum");
  if (fileChecksum(h, c.weight, c.mean, c.sigma, c.matches, c.last_hit, with_sway, c.hops, c.sway_count, with_recur,
                   c.recur, c.last_surface) != stored_sum)
    return reject("is corrupt (checksum mismatch)");
  setColumns(c);
  clock_ = h.clock;
  last_time_ = h.last_time;
  last_step_ = h.last_step;
  has_time_ = false;  // a loaded model continues from its own clock whatever the new stream's times are
  seen_pixels_ = h.seen_pixels;
  return {};
}

}  // namespace livox_surveillance
