// Weather in the simulator (issue 11): drop rates, tags, ground-truth markers, dual return, fog,
// dust, wind, determinism and the scene file's weather block.
#include <array>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "livox_surveillance/simulator.h"

using namespace livox_surveillance;

namespace
{
// A wall facing the sensor at distance d filling the whole field of view, with a weather block.
Scene wall(double d, const std::string& weather, double rho = 0.5)
{
  return parseScene("name: wall\nsensor: {position: [0, 0, 0]}\nobjects:\n"
                    "  - {name: w, shape: plane, size: [1000, 1000], position: [" +
                        std::to_string(d) + ", 0, 0], rpy_deg: [0, 90, 0], reflectivity: " + std::to_string(rho) +
                        "}\n" + (weather.empty() ? "" : "weather:\n" + weather),
                    "wall");
}

std::vector<SimPoint> run(const Scene& scene, uint64_t first = 0, size_t n = 24000)
{
  const Simulator sim(scene, ScanSource::fromModel(RosetteModel::avia()), SimulatorOptions());
  std::vector<SimPoint> pts;
  sim.simulate(first, n, &pts);
  return pts;
}

// The lateral swing (m) of object 0's centroid over 2 s, in 50 ms windows.
double centroidSwing(const Scene& scene)
{
  const Simulator sim(scene, ScanSource::fromModel(RosetteModel::avia()), SimulatorOptions());
  double lo = 1e9, hi = -1e9;
  std::vector<SimPoint> pts;
  for (int k = 0; k < 40; ++k)
  {
    sim.simulate(sim.firstIndexAt(k * 50000000LL), 12000, &pts);
    double y = 0;
    size_t n = 0;
    for (const SimPoint& p : pts)
      if (p.object == 0)
        y += p.y, ++n;
    if (n > 0)
      lo = std::min(lo, y / n), hi = std::max(hi, y / n);
  }
  return hi - lo;
}

bool isReturn(const SimPoint& p) { return !(p.x == 0.f && p.y == 0.f && p.z == 0.f); }
double range(const SimPoint& p) { return std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z); }
}  // namespace

TEST(SimWeather, RainShareTagsAndTruthMarkers)
{
  const std::vector<SimPoint> pts = run(wall(30.0, "  rain: {share: 0.05}\n  flagged: 0.7\n"));
  size_t drops = 0, flagged = 0, high = 0, false_flags = 0, wall_pts = 0;
  for (const SimPoint& p : pts)
  {
    if (p.instance == kWeatherInstance)
    {
      ++drops;
      EXPECT_EQ(p.label, 0);
      EXPECT_EQ(p.object, kWeatherObject);
      EXPECT_GE(range(p), 0.4);
      EXPECT_LE(range(p), 15.1);
      EXPECT_EQ(tagReturn(p.tag), 0) << "single return mode";
      flagged += tagSpatial(p.tag) != 0;
      high += tagSpatial(p.tag) == 1;
    }
    else if (isReturn(p))
    {
      ++wall_pts;
      EXPECT_EQ(p.object, 0);
      false_flags += tagSpatial(p.tag) != 0;
    }
  }
  const double share = static_cast<double>(drops) / pts.size();
  std::cout << "drops " << drops << " (" << share << " of rays), flagged " << flagged << ", high " << high
            << ", falsely flagged wall points " << false_flags << " of " << wall_pts << std::endl;
  EXPECT_NEAR(share, 0.05, 0.005);
  EXPECT_NEAR(static_cast<double>(flagged) / drops, 0.7, 0.05);
  EXPECT_NEAR(static_cast<double>(high) / flagged, 0.8, 0.06);
  EXPECT_NEAR(static_cast<double>(false_flags) / wall_pts, 0.002, 0.0015);
}

TEST(SimWeather, RateInMillimetresPerHourAndAttenuation)
{
  size_t drops = 0;
  for (const SimPoint& p : run(wall(30.0, "  rain: {rate_mm_h: 10}\n")))
    drops += p.instance == kWeatherInstance;
  EXPECT_NEAR(drops / 24000.0, 0.02, 0.003) << "10 mm/h is documented as 2 % of the rays";
  // A dim wall near its reach in heavy snow loses returns it gives in dry air.
  auto wall_returns = [](const std::string& weather) {
    size_t n = 0;
    for (const SimPoint& p : run(wall(80.0, weather, 0.03)))
      n += p.object == 0;
    return n;
  };
  const size_t dry = wall_returns(""), rainy = wall_returns("  rain: {rate_mm_h: 25}\n"),
               snowy = wall_returns("  snow: {rate_mm_h: 20}\n");
  std::cout << "wall returns at 80 m, 3 %: dry " << dry << ", rain 25 mm/h " << rainy << ", snow 20 mm/h " << snowy
            << std::endl;
  EXPECT_GT(dry, 15000u);
  EXPECT_LT(rainy, dry * 0.97);
  EXPECT_LT(snowy, rainy * 0.7);
}

TEST(SimWeather, FogLosesFarReturnsAndAddsNearOnes)
{
  size_t far = 0, near = 0;
  for (const SimPoint& p : run(wall(60.0, "  fog: {visibility: 100}\n")))
  {
    far += p.object == 0;
    near += p.instance == kWeatherInstance && range(p) < 15.0;
  }
  std::cout << "fog 100 m: wall returns " << far << ", fog returns " << near << std::endl;
  EXPECT_LT(far, 24000u * 0.1) << "two-way extinction over 60 m at 100 m visibility";
  EXPECT_NEAR(near / 24000.0, 0.3, 0.03);
}

TEST(SimWeather, FogSetsInAtItsStart)
{
  const Scene scene = wall(60.0, "  fog: {visibility: 100, start: 1.0}\n");
  size_t before = 0, after = 0;
  for (const SimPoint& p : run(scene, 0, 24000))  // 0 - 0.1 s: clear
    before += p.instance == kWeatherInstance;
  for (const SimPoint& p : run(scene, 480000, 24000))  // 2 s: fog
    after += p.instance == kWeatherInstance;
  EXPECT_EQ(before, 0u);
  EXPECT_GT(after, 5000u);
}

TEST(SimWeather, DustBurstIsALocalCloudThatDrifts)
{
  const Scene scene = wall(30.0, "  dust: {centre: [10, 0, 0], radius: 1.5, density: 2, drift: [0, 1, 0], start: 0}\n");
  const Simulator sim(scene, ScanSource::fromModel(RosetteModel::avia()), SimulatorOptions());
  for (double t : {0.0, 2.0})
  {
    std::vector<SimPoint> pts;
    sim.simulate(sim.firstIndexAt(static_cast<int64_t>(t * 1e9)), 24000, &pts);
    size_t dust = 0, outside = 0;
    for (const SimPoint& p : pts)
      if (p.instance == kWeatherInstance)
      {
        ++dust;
        const Eigen::Vector3d c(10.0, 1.0 * t, 0.0);
        outside += (Eigen::Vector3d(p.x, p.y, p.z) - c).norm() > 1.5 + 0.15;
      }
    EXPECT_GT(dust, 300u) << "at t = " << t;
    EXPECT_LT(outside, dust / 100 + 1) << "dust points lie in the cloud, which drifted to y = " << t;
  }
}

TEST(SimWeather, DualReturnGivesTheDropAndTheSurface)
{
  const std::vector<SimPoint> pts = run(wall(20.0, "  rain: {share: 0.1}\n  dual_return: true\n"));
  size_t pairs_with_drop = 0;
  for (size_t k = 0; k + 1 < pts.size(); k += 2)
  {
    const SimPoint &a = pts[k], &b = pts[k + 1];
    if (!isReturn(a))
      continue;  // a dropout: no return at all
    ASSERT_EQ(tagReturn(a.tag), 1) << k;
    ASSERT_EQ(tagReturn(b.tag), 2) << k;
    if (a.instance == kWeatherInstance && b.object == 0)
    {
      ++pairs_with_drop;
      EXPECT_LT(range(a), range(b));
      EXPECT_NEAR(b.x, 20.0, 0.1);  // the wall is the plane x = 20
    }
    else if (a.object == 0)
    {
      EXPECT_EQ(b.object, 0);  // one echo: both returns are the wall
      EXPECT_NEAR(a.x, b.x, 1e-6);
    }
  }
  EXPECT_NEAR(pairs_with_drop / 12000.0, 0.1, 0.015);
}

TEST(SimWeather, SameSeedSameWeatherWhateverTheChunks)
{
  const Scene scene = wall(30.0, "  rain: {share: 0.05}\n  fog: {visibility: 300}\n");
  const std::vector<SimPoint> whole = run(scene, 5000, 10000);
  std::vector<SimPoint> a = run(scene, 5000, 3333), b = run(scene, 8333, 6667);
  a.insert(a.end(), b.begin(), b.end());
  ASSERT_EQ(a.size(), whole.size());
  for (size_t i = 0; i < a.size(); ++i)
    ASSERT_TRUE(a[i].x == whole[i].x && a[i].tag == whole[i].tag && a[i].instance == whole[i].instance) << i;
}

TEST(SimWeather, WindMakesCanopiesSwayFarther)
{
  const std::string base =
      "name: tree\nsensor: {position: [0, 0, 0]}\nobjects:\n"
      "  - {name: crown, shape: sphere, radius: 1.0, position: [10, 0, 0], reflectivity: 0.3,\n"
      "     sway: {amplitude: 0.1, frequency: 0.5, porosity: 0.0, depth: 0.0}}\n";
  auto spread = [&](const std::string& extra) { return centroidSwing(parseScene(base + extra, "tree")); };
  const double calm = spread(""), windy = spread("weather:\n  wind: {amplitude: 0.5, frequency: 1.0, gust: 0.5}\n");
  std::cout << "canopy centroid swing: calm " << calm << " m, windy " << windy << " m" << std::endl;
  EXPECT_GT(windy, 2.5 * calm);
}

TEST(SimWeather, WindScaleScalesEachPartsOwnSway)
{
  // wind: {scale}: every swaying part keeps its own sway, scaled (a hedge stays stiffer than a
  // crown), where wind: {amplitude} gives every part about the same amplitude.
  const std::string base =
      "name: two\nsensor: {position: [0, 0, 0]}\nobjects:\n"
      "  - {name: crown, shape: sphere, radius: 1.0, position: [10, 0, 0], reflectivity: 0.3,\n"
      "     sway: {amplitude: 0.1, frequency: 0.5, porosity: 0.0, depth: 0.0}}\n"
      "  - {name: hedge, shape: sphere, radius: 1.0, position: [10, -4, 0], reflectivity: 0.3,\n"
      "     sway: {amplitude: 0.04, frequency: 0.8, porosity: 0.0, depth: 0.0}}\n"
      "  - {name: wall, shape: sphere, radius: 1.0, position: [10, 4, 0], reflectivity: 0.3}\n";
  auto sway = [&](const std::string& extra, size_t o) {
    const Simulator sim(parseScene(base + extra, "two"), ScanSource::fromModel(RosetteModel::avia()),
                        SimulatorOptions());
    return sim.scene().objects[o].parts[0].sway;
  };
  const std::string scaled = "weather:\n  wind: {scale: 3, frequency_scale: 2, gust: 0.5}\n";
  EXPECT_NEAR(sway(scaled, 0).amplitude, 0.1 * 3 * 1.5, 1e-12) << "the gusts' peak, as with amplitude";
  EXPECT_NEAR(sway(scaled, 1).amplitude, 0.04 * 3 * 1.5, 1e-12);
  EXPECT_NEAR(sway(scaled, 0).frequency, 0.5 * 2, 1e-12);
  EXPECT_NEAR(sway(scaled, 1).frequency, 0.8 * 2, 1e-12);
  EXPECT_EQ(sway(scaled, 2).amplitude, 0.0) << "what does not sway is left still";
  const std::string same = "weather:\n  wind: {amplitude: 0.5}\n";
  for (size_t o = 0; o < 2; ++o)
  {
    EXPECT_GE(sway(same, o).amplitude, 0.4) << o;
    EXPECT_LE(sway(same, o).amplitude, 0.6) << o;
  }
  // And the crown's points swing with it.
  auto spread = [&](const std::string& extra) { return centroidSwing(parseScene(base + extra, "two")); };
  const double calm = spread(""), windy = spread("weather:\n  wind: {scale: 5}\n");
  std::cout << "crown centroid swing: calm " << calm << " m, scale 5 " << windy << " m" << std::endl;
  EXPECT_GT(windy, 2.0 * calm);
}

TEST(SimWeather, BadWeatherBlocksAreRefusedWithTheKey)
{
  auto message = [](const std::string& weather) {
    try
    {
      wall(10.0, weather);
    }
    catch (const SceneError& e)
    {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("  rain: {share: 0.1}\n  snow: {share: 0.1}\n").find("not both"), std::string::npos);
  EXPECT_NE(message("  rain: {share: 1.5}\n").find("weather.rain.share"), std::string::npos);
  EXPECT_NE(message("  rain: {}\n").find("exactly one"), std::string::npos);
  EXPECT_NE(message("  fog: {visibility: .nan}\n").find("visibility"), std::string::npos);
  EXPECT_NE(message("  hail: {share: 0.1}\n").find("unknown key"), std::string::npos);
  EXPECT_NE(message("  flagged: -0.1\n").find("flagged"), std::string::npos);
  EXPECT_NE(message("  dust: {radius: 2}\n").find("centre"), std::string::npos);
  EXPECT_NE(message("  wind: {frequency: 1}\n").find("weather.wind.amplitude"), std::string::npos);
  EXPECT_NE(message("  wind: {scale: -1}\n").find("weather.wind.scale"), std::string::npos);
  EXPECT_NE(message("  wind: {scale: .nan}\n").find("weather.wind.scale"), std::string::npos);
  EXPECT_NE(message("  wind: {scale: 2, frequency_scale: 0}\n").find("weather.wind.frequency_scale"),
            std::string::npos);
}

TEST(SimWeather, DescribeSaysWhatIsOn)
{
  EXPECT_EQ(wall(10.0, "").weather.describe(), "none");
  const std::string rain = wall(10.0, "  rain: {share: 0.02}\n  wind: {amplitude: 0.5, frequency: 1}\n").weather.describe();
  EXPECT_NE(rain.find("rain 2 % of rays"), std::string::npos) << rain;
  EXPECT_NE(rain.find("70 % flagged"), std::string::npos) << rain;
  EXPECT_NE(rain.find("wind 0.5 m at 1 Hz"), std::string::npos) << rain;
  const std::string scaled = wall(10.0, "  wind: {scale: 3, gust: 0.5}\n  dual_return: true\n").weather.describe();
  EXPECT_NE(scaled.find("own sway x 3"), std::string::npos) << scaled;
  EXPECT_NE(scaled.find("gusts +50 %"), std::string::npos) << scaled;
  EXPECT_NE(scaled.find("dual return"), std::string::npos) << scaled;
  EXPECT_EQ(scaled.find("flagged"), std::string::npos) << "no noise, no flags: " << scaled;
}

TEST(SimWeather, WindGivenBothWaysIsRefused)
{
  // The block parses, and the simulator refuses it with the reason: one way at a time.
  auto refusal = [](const std::string& weather) {
    const Scene scene = wall(10.0, weather);
    try
    {
      Simulator sim(scene, ScanSource::fromModel(RosetteModel::avia()), SimulatorOptions());
    }
    catch (const std::invalid_argument& e)
    {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refusal("  wind: {amplitude: 0.5, scale: 2}\n").find("not both"), std::string::npos);
  EXPECT_NE(refusal("  wind: {amplitude: 0.5, frequency_scale: 2}\n").find("needs scale"), std::string::npos);
  EXPECT_EQ(refusal("  wind: {scale: 2, frequency_scale: 2}\n"), "");
  // The flags' own ranges (the command line's, and the simulator nodelet's parameters): negative
  // is "the scene's own", NaN and out of range are refused by name.
  WeatherFlags bad;
  EXPECT_EQ(bad.validate(), "");
  bad.rain_share = 5.0;
  EXPECT_NE(bad.validate().find("rain_share must be in [0, 0.9]"), std::string::npos) << bad.validate();
  bad.rain_share = -0.5;
  EXPECT_EQ(bad.validate(), "") << "negative: the scene's own";
  bad.wind_scale = NAN;
  EXPECT_NE(bad.validate().find("wind_scale"), std::string::npos) << bad.validate();
  // On the command line one way replaces the scene's other way; both at once are refused.
  Weather w = wall(10.0, "  wind: {amplitude: 0.5}\n").weather;
  WeatherFlags f;
  f.wind_scale = 2.0;
  f.apply(&w, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  EXPECT_EQ(w.wind.amplitude, 0.0);
  EXPECT_EQ(w.wind.scale, 2.0);
  EXPECT_EQ(w.validate(), "");
  f.wind_amplitude = 0.4;
  f.apply(&w, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  EXPECT_NE(w.validate().find("not both"), std::string::npos);
}
