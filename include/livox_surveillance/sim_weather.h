// Weather in the simulator: rain and snow drops, fog, dust bursts, wind, the firmware's noise tags
// and the Avia's dual-return mode (issue 11).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace livox_surveillance
{

/// Ground truth of weather returns: gt_label 0 (not an object) and this reserved gt_instance, so
/// that evaluations can count them. Dynamic objects are numbered 1..65534.
constexpr uint16_t kWeatherInstance = 65535;
/// SimPoint::object of a weather return (-1 stays "no return").
constexpr int16_t kWeatherObject = -2;

/// Livox tag byte (Avia / Horizon / Tele firmware): bits 0-1 noise by spatial position, bits 2-3
/// noise by intensity, each 00 normal, 01 high, 10 moderate, 11 low confidence that the point is
/// noise; bits 4-5 return number (multi-return modes: 01 first, 10 second); bits 6-7 reserved.
constexpr uint8_t kTagSpatialShift = 0, kTagIntensityShift = 2, kTagReturnShift = 4;
constexpr uint8_t kTagReservedMask = 0xC0;
inline int tagSpatial(uint8_t tag) { return tag & 3; }
inline int tagIntensity(uint8_t tag) { return (tag >> 2) & 3; }
inline int tagReturn(uint8_t tag) { return (tag >> 4) & 3; }

/// Falling drops (rain) or flakes (snow): each ray meets one at a random range with a probability
/// given by the intensity (mm/h) or directly as a share of rays.
struct Precipitation
{
  bool snow = false;
  double rate_mm_h = 0.0;  ///< intensity (water equivalent for snow); sets share and attenuation
  double share = -1.0;     ///< share of rays with a drop in [min_range, max_range]; < 0: from rate_mm_h
  double min_range = 0.5;  ///< m
  double max_range = 15.0; ///< m, drops farther away are too small to return

  /// @brief The share of rays that return from a drop (explicit, or from the rate).
  double rayShare() const;
  /// @brief Intensity in mm/h (explicit, or the one that gives share()).
  double rateMmH() const;
  /// @brief Extinction coefficient (1/m) of the returns of real surfaces.
  double extinction() const;
  bool active() const { return share > 0.0 || rate_mm_h > 0.0; }
};

/// Fog: returns of real surfaces fade with two-way extinction 3.912 / visibility, and a share of
/// the rays returns from the fog itself near the sensor.
struct Fog
{
  double visibility = 0.0;    ///< m, meteorological visibility; 0: no fog
  double share = -1.0;        ///< share of rays with a near-range fog return; < 0: min(0.5, 30 / visibility)
  double mean_range = 2.0;    ///< m, fog returns lie at min range + an exponential of this mean
  double start = 0.0;         ///< s of scene time the fog sets in

  double rayShare() const;
  double extinction() const { return visibility > 0.0 ? 3.912 / visibility : 0.0; }
  bool active() const { return visibility > 0.0; }
};

/// A dust burst: a dense sphere that appears at start, drifts with the wind and vanishes.
struct DustBurst
{
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< world, at start
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();   ///< m/s, world
  double radius = 0.0;     ///< m; 0: no burst
  double density = 1.0;    ///< 1/m: a ray returns from dust with probability 1 - exp(-density * chord)
  double start = 0.0;      ///< s of scene time
  double duration = 1e9;   ///< s

  bool active() const { return radius > 0.0; }
  bool activeAt(double t) const { return active() && t >= start && t <= start + duration; }
};

/// Wind, with gusts, set one of two ways at a time: every swaying part about one amplitude and
/// frequency (amplitude, frequency), or every part's own sway scaled (scale, frequency_scale).
/// Neither (amplitude and scale 0): the scene's own sway is kept.
struct Wind
{
  double amplitude = 0.0;        ///< m; 0: not this way. Each part: x U(0.8, 1.2)
  double frequency = 1.0;        ///< Hz, with amplitude; each part: x U(0.9, 1.3)
  double scale = 0.0;            ///< 0: not this way; else each part's own amplitude x this
  double frequency_scale = 1.0;  ///< with scale: each part's own frequency x this
  double gust = 0.0;             ///< relative amplitude increase at the peak of a gust (0: steady)
  double gust_period = 8.0;      ///< s between gusts

  bool active() const { return amplitude > 0.0 || scale > 0.0; }
};

struct Weather
{
  Precipitation precipitation;
  Fog fog;
  DustBurst dust;
  Wind wind;
  double flagged = 0.7;       ///< share of weather returns the firmware flags in bits 0-1
  double false_flags = 0.002; ///< share of real returns flagged anyway (mixed pixels), while any weather is on
  bool dual_return = false;   ///< Avia dual return: points 2k and 2k+1 are the two returns of shot k

  /// @brief Anything that adds returns or removes them (wind and dual return aside).
  bool noisy() const { return precipitation.active() || fog.active() || dust.active(); }
  /// @brief Empty when usable, else a message naming the bad value.
  std::string validate() const;
  /// @brief One line for logs: "none", or what is on (e.g. "rain 2 % of rays, 70 % flagged; wind
  /// 0.5 m at 1 Hz").
  std::string describe() const;
};

/// The weather's effect on one ray, drawn by Simulator::simulate() from the ray's own stream.
struct WeatherSample
{
  double range = 0.0;           ///< m of the nearest weather return; 0: none
  double reflectivity = 0.0;    ///< 0..1 of that return
  uint8_t tag = 0;              ///< its tag, bits 0-3
  double transmission = 1.0;    ///< two-way transmission to the surface at range @p surface
  uint8_t surface_tag = 0;      ///< bits 0-3 the firmware puts on the real return (false flags)
};

/// @brief The weather along ray @p dir (world, unit) from the sensor at @p origin (world) at
/// scene time @p t, in front of a surface at @p surface m (infinity for none), with random
/// numbers from @p key (a per-ray key: the same ray always gets the same weather).
WeatherSample sampleWeather(const Weather& weather, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                            double t, double surface, uint64_t key);

/// @brief Gust factor >= 1 of the wind at time @p t for a part with phase @p phase.
double gustFactor(const Wind& wind, double t, double phase);

/// Weather options from the command line (simulate_bag): negative / NaN values keep the scene's.
struct WeatherFlags
{
  double rain_share = -1, rain_mm_h = -1, snow_mm_h = -1, flagged = -1, fog_visibility = -1, fog_start = -1;
  double dust_range = -1;  ///< a burst of radius 2 m this far along the sensor's axis, 12-27 s, drifting 0.3 m/s sideways
  double wind_amplitude = -1, wind_frequency = -1, wind_gust = -1, wind_scale = -1, wind_frequency_scale = -1;
  bool dual_return = false;

  /// A numeric flag by its field name (also the simulator nodelet's parameter and a key of the
  /// offline pipeline YAML), with its range and its option on the tools' command lines.
  struct Number
  {
    const char* name;
    double WeatherFlags::*field;
    double lo, hi;
    const char* option;  ///< e.g. "--rain-share"
    const char* meta;    ///< the value in --help, e.g. "S"
    const char* help;
  };
  /// @brief Every numeric flag: one table for validate(), the nodelet's parameters, the offline
  /// loader's known keys and the options of simulate_bag and evaluate_weather (dual_return, the
  /// one switch, is not in it).
  static const std::vector<Number>& numbers();

  /// @brief Empty when every given flag (not negative) is in its range, else a message naming the
  /// first that is not; NaN is refused.
  std::string validate() const;

  /// @brief Applies the given flags to @p weather; @p sensor_origin and @p sensor_axis (world) place
  /// the dust burst.
  void apply(Weather* weather, const Eigen::Vector3d& sensor_origin, const Eigen::Vector3d& sensor_axis) const;
};

}  // namespace livox_surveillance
