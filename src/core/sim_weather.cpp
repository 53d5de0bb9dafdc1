// Weather of the simulator: drops, flakes, fog and dust along a ray, the firmware's tags, wind gusts.
//
// The models are deliberately simple and documented in README "Weather":
// - precipitation: a ray meets a drop with probability share (from the rate: 0.25 % x R^0.9 for
//   rain, 1 % x R^0.9 for snow, R in mm/h water equivalent; 10 mm/h of rain -> 2 % of the rays),
//   at a range uniform in [min_range, max_range], in front of the surface only; real returns fade
//   with the two-way extinction 2e-4 x R^0.6 /m (rain) or 1e-3 x R^0.7 /m (snow), the order of the
//   905 nm figures in the literature (0.1 - 2 /km);
// - fog: extinction 3.912 / visibility (Koschmieder), near-range backscatter returns;
// - dust: a sphere of extinction `density`, returns distributed along the chord as light is.
#include "livox_surveillance/sim_weather.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Geometry>

#include "range_check.h"
#include "splitmix64.h"

namespace livox_surveillance
{
using validation::outOfRange;
namespace
{
using sim_random::mix;

struct Uniform
{
  uint64_t state;
  double operator()()  // in (0, 1)
  {
    state = mix(state);
    return sim_random::unitInterval(state);
  }
};

constexpr double kRainShare = 0.0025, kSnowShare = 0.01, kExponent = 0.9;

}  // namespace

double Precipitation::rayShare() const
{
  if (share >= 0.0)
    return share;
  if (rate_mm_h <= 0.0)
    return 0.0;
  return std::min(0.5, (snow ? kSnowShare : kRainShare) * std::pow(rate_mm_h, kExponent));
}

double Precipitation::rateMmH() const
{
  if (rate_mm_h > 0.0)
    return rate_mm_h;
  if (share <= 0.0)
    return 0.0;
  return std::pow(share / (snow ? kSnowShare : kRainShare), 1.0 / kExponent);
}

double Precipitation::extinction() const
{
  const double r = rateMmH();
  return r <= 0.0 ? 0.0 : (snow ? 1e-3 * std::pow(r, 0.7) : 2e-4 * std::pow(r, 0.6));
}

double Fog::rayShare() const
{
  if (share >= 0.0)
    return share;
  return visibility > 0.0 ? std::min(0.5, 30.0 / visibility) : 0.0;
}

std::string Weather::validate() const
{
  std::ostringstream e;
  const Precipitation& p = precipitation;
  if (outOfRange(p.rate_mm_h, 0.0, 500.0))
    e << "precipitation rate_mm_h must be in [0, 500], got " << p.rate_mm_h;
  else if (!std::isfinite(p.share) || p.share > 0.9)
    e << "precipitation share must be at most 0.9 (negative: from the rate), got " << p.share;
  else if (outOfRange(p.min_range, 0.0, 1000.0) || outOfRange(p.max_range, p.min_range, 1000.0))
    e << "precipitation ranges must satisfy 0 <= min_range <= max_range <= 1000, got " << p.min_range << " .. "
      << p.max_range;
  else if (fog.visibility != 0.0 && outOfRange(fog.visibility, 1.0, 1e6))
    e << "fog visibility must be 0 (no fog) or in [1, 1e6] m, got " << fog.visibility;
  else if (!std::isfinite(fog.share) || fog.share > 0.9)
    e << "fog share must be at most 0.9 (negative: from the visibility), got " << fog.share;
  else if (outOfRange(fog.start, 0.0, 1e9))
    e << "fog start must be in [0, 1e9] s, got " << fog.start;
  else if (outOfRange(fog.mean_range, 0.01, 100.0))
    e << "fog mean_range must be in [0.01, 100] m, got " << fog.mean_range;
  else if (outOfRange(dust.radius, 0.0, 1000.0) || outOfRange(dust.density, 0.0, 100.0) || !dust.centre.allFinite() ||
           !dust.drift.allFinite() || outOfRange(dust.start, 0.0, 1e9) || outOfRange(dust.duration, 0.0, 1e9))
    e << "dust burst needs finite centre and drift, radius in [0, 1000] m, density in [0, 100] /m, start and "
         "duration >= 0 s";
  else if (outOfRange(wind.amplitude, 0.0, 10.0) || outOfRange(wind.frequency, 0.0, 20.0) || outOfRange(wind.gust, 0.0, 10.0) ||
           outOfRange(wind.gust_period, 0.1, 3600.0))
    e << "wind needs amplitude in [0, 10] m, frequency in [0, 20] Hz, gust in [0, 10], gust_period in [0.1, 3600] s";
  else if (outOfRange(wind.scale, 0.0, 100.0) || outOfRange(wind.frequency_scale, 0.01, 100.0))
    e << "wind needs scale in [0, 100] and frequency_scale in [0.01, 100], got " << wind.scale << " and "
      << wind.frequency_scale;
  else if (wind.amplitude > 0.0 && wind.scale > 0.0)
    e << "wind: give amplitude (every part about one sway) or scale (every part's own sway scaled), not both";
  else if (wind.frequency_scale != 1.0 && !(wind.scale > 0.0))
    e << "wind: frequency_scale scales the parts' own frequencies and needs scale";
  else if (outOfRange(flagged, 0.0, 1.0))
    e << "flagged must be a share in [0, 1], got " << flagged;
  else if (outOfRange(false_flags, 0.0, 1.0))
    e << "false_flags must be a share in [0, 1], got " << false_flags;
  return e.str();
}

std::string Weather::describe() const
{
  std::ostringstream d;
  auto next = [&d] { return d.tellp() > 0 ? "; " : ""; };
  if (precipitation.active())
    d << (precipitation.snow ? "snow " : "rain ") << precipitation.rayShare() * 100.0 << " % of rays ("
      << precipitation.rateMmH() << " mm/h)";
  if (fog.active())
    d << next() << "fog, visibility " << fog.visibility << " m from " << fog.start << " s";
  if (dust.active())
    d << next() << "dust burst of " << dust.radius << " m from " << dust.start << " s for " << dust.duration << " s";
  if (noisy())
    d << ", " << flagged * 100.0 << " % flagged";
  if (wind.amplitude > 0.0)
    d << next() << "wind " << wind.amplitude << " m at " << wind.frequency << " Hz";
  else if (wind.scale > 0.0)
    d << next() << "wind, each part's own sway x " << wind.scale << " (frequency x " << wind.frequency_scale << ")";
  if (wind.active() && wind.gust > 0.0)
    d << ", gusts +" << wind.gust * 100.0 << " % every " << wind.gust_period << " s";
  if (dual_return)
    d << next() << "dual return";
  return d.tellp() > 0 ? d.str() : "none";
}

double gustFactor(const Wind& wind, double t, double phase)
{
  if (wind.gust <= 0.0)
    return 1.0;
  // One smooth gust per period; the stored amplitude is the gust peak, so the bounding spheres hold.
  const double s = std::max(0.0, std::sin(2.0 * M_PI * t / wind.gust_period + phase));
  return (1.0 + wind.gust * s * s) / (1.0 + wind.gust);
}

WeatherSample sampleWeather(const Weather& weather, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                            double t, double surface, uint64_t key)
{
  WeatherSample w;
  Uniform u{key};
  const bool fog = weather.fog.active() && t >= weather.fog.start;
  const double alpha = weather.precipitation.extinction() + (fog ? weather.fog.extinction() : 0.0);
  if (std::isfinite(surface) && alpha > 0.0)
    w.transmission = std::exp(-2.0 * alpha * surface);
  double nearest = std::numeric_limits<double>::infinity();
  const Precipitation& p = weather.precipitation;
  if (p.active() && u() < p.rayShare())
  {
    const double r = p.min_range + (p.max_range - p.min_range) * u();
    if (r < surface)
    {
      nearest = r;
      w.reflectivity = p.snow ? 0.2 + 0.4 * u() : 0.02 + 0.08 * u();  // flakes are bright, drops dim
    }
  }
  if (fog && u() < weather.fog.rayShare())
  {
    const double r = 0.3 + weather.fog.mean_range * -std::log(u());
    if (r < surface && r < nearest)
    {
      nearest = r;
      w.reflectivity = 0.01 + 0.04 * u();
    }
  }
  const DustBurst& d = weather.dust;
  if (d.activeAt(t))
  {
    const Eigen::Vector3d c = d.centre + d.drift * (t - d.start) - origin;
    const double b = c.dot(dir), disc = b * b - (c.squaredNorm() - d.radius * d.radius);
    if (disc > 0.0 && b + std::sqrt(disc) > 0.0)
    {
      const double t0 = std::max(0.0, b - std::sqrt(disc)), t1 = b + std::sqrt(disc);
      const double keep = 1.0 - std::exp(-d.density * (t1 - t0));
      const double v = u();
      if (v < keep)
      {
        // Inverse of the truncated exponential: light is stopped along the chord as exp(-density s).
        const double r = t0 - std::log(1.0 - v) / d.density;
        if (r < surface && r < nearest)
        {
          nearest = r;
          w.reflectivity = 0.1 + 0.2 * u();
        }
      }
    }
  }
  if (std::isfinite(nearest))
  {
    w.range = nearest;
    if (u() < weather.flagged)
    {
      // Firmware flags most noise with high confidence, some with moderate or low.
      const double v = u();
      const uint8_t level = v < 0.8 ? 1 : (v < 0.95 ? 2 : 3);
      w.tag = static_cast<uint8_t>(level << kTagSpatialShift);
      if (u() < 0.3)
        w.tag |= static_cast<uint8_t>(1 << kTagIntensityShift);
    }
  }
  if (weather.noisy() && u() < weather.false_flags)
    w.surface_tag = static_cast<uint8_t>((u() < 0.75 ? 3 : 2) << kTagSpatialShift);
  return w;
}

const std::vector<WeatherFlags::Number>& WeatherFlags::numbers()
{
  static const std::vector<Number> table = {
      {"rain_share", &WeatherFlags::rain_share, 0.0, 0.9, "--rain-share", "S",
       "share of rays returning from rain drops at 0.5-15 m"},
      {"rain_mm_h", &WeatherFlags::rain_mm_h, 0.0, 500.0, "--rain", "MM_H", "rain intensity (10 mm/h: 2 % of the rays)"},
      {"snow_mm_h", &WeatherFlags::snow_mm_h, 0.0, 500.0, "--snow", "MM_H", "snow intensity, water equivalent"},
      {"flagged", &WeatherFlags::flagged, 0.0, 1.0, "--flagged", "S",
       "share of weather returns the firmware flags (default 0.7)"},
      {"fog_visibility", &WeatherFlags::fog_visibility, 1.0, 1e6, "--fog", "M", "fog of this visibility (m)"},
      {"fog_start", &WeatherFlags::fog_start, 0.0, 1e9, "--fog-start", "S", "scene time the fog sets in (default 0)"},
      {"dust_range", &WeatherFlags::dust_range, 0.5, 1000.0, "--dust", "M",
       "a dust burst (radius 2 m) this far along the sensor axis from 12 to 27 s, drifting 0.3 m/s"},
      {"wind_amplitude", &WeatherFlags::wind_amplitude, 0.0, 10.0, "--wind", "M",
       "wind: canopies sway about this amplitude"},
      {"wind_frequency", &WeatherFlags::wind_frequency, 0.0, 20.0, "--wind-frequency", "HZ",
       "wind: sway frequency (default 1)"},
      {"wind_gust", &WeatherFlags::wind_gust, 0.0, 10.0, "--wind-gust", "G",
       "wind: relative amplitude increase in gusts (default 0)"},
      {"wind_scale", &WeatherFlags::wind_scale, 0.0, 100.0, "--wind-scale", "S",
       "wind: every swaying part's own amplitude times S (instead of --wind)"},
      {"wind_frequency_scale", &WeatherFlags::wind_frequency_scale, 0.01, 100.0, "--wind-frequency-scale", "F",
       "wind: with --wind-scale: every part's own frequency times F (default 1)"}};
  return table;
}

std::string WeatherFlags::validate() const
{
  std::ostringstream e;
  for (const Number& f : numbers())
  {
    const double v = this->*f.field;
    if (std::isnan(v) || (v >= 0.0 && outOfRange(v, f.lo, f.hi)))
    {
      e << f.name << " must be in [" << f.lo << ", " << f.hi << "] (negative: the scene's own), got " << v;
      break;
    }
  }
  return e.str();
}

void WeatherFlags::apply(Weather* w, const Eigen::Vector3d& origin, const Eigen::Vector3d& axis) const
{
  if (rain_share >= 0.0)
  {
    w->precipitation.snow = false;
    w->precipitation.share = rain_share;
    w->precipitation.rate_mm_h = 0.0;
  }
  if (rain_mm_h >= 0.0)
  {
    w->precipitation.snow = false;
    w->precipitation.share = -1.0;
    w->precipitation.rate_mm_h = rain_mm_h;
  }
  if (snow_mm_h >= 0.0)
  {
    w->precipitation.snow = true;
    w->precipitation.share = -1.0;
    w->precipitation.rate_mm_h = snow_mm_h;
  }
  if (flagged >= 0.0)
    w->flagged = flagged;
  if (fog_visibility >= 0.0)
    w->fog.visibility = fog_visibility;
  if (fog_start >= 0.0)
    w->fog.start = fog_start;
  if (dust_range > 0.0)
  {
    w->dust.centre = origin + axis.normalized() * dust_range;
    w->dust.radius = 2.0;
    w->dust.density = 1.5;
    Eigen::Vector3d side = axis.cross(Eigen::Vector3d::UnitZ());
    w->dust.drift = 0.3 * (side.norm() > 1e-6 ? side.normalized() : Eigen::Vector3d::UnitY());
    w->dust.start = 12.0;  // after evaluate's 10 s warm-up: the model has never seen it
    w->dust.duration = 15.0;
  }
  if (wind_amplitude >= 0.0)
    w->wind.amplitude = wind_amplitude;
  if (wind_frequency >= 0.0)
    w->wind.frequency = wind_frequency;
  if (wind_gust >= 0.0)
    w->wind.gust = wind_gust;
  // One way of setting the wind on the command line replaces the other way of the scene's file
  // (both on the command line: validate() refuses them).
  if (wind_amplitude >= 0.0 && wind_scale < 0.0)
  {
    w->wind.scale = 0.0;
    w->wind.frequency_scale = 1.0;
  }
  if (wind_scale >= 0.0 && wind_amplitude < 0.0)
    w->wind.amplitude = 0.0;
  if (wind_scale >= 0.0)
    w->wind.scale = wind_scale;
  if (wind_frequency_scale >= 0.0)
    w->wind.frequency_scale = wind_frequency_scale;
  if (dual_return)
    w->dual_return = true;
}

}  // namespace livox_surveillance
