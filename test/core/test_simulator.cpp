// Tests of the simulator: determinism, ground truth consistency, noise, ranges and no-returns.
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "livox_surveillance/simulator.h"

using namespace livox_surveillance;

namespace
{
Scene courtyard()
{
  return loadScene(std::string(LIVOX_PACKAGE_DIR) + "/scenes/courtyard.yaml");
}

Simulator make(const Scene& scene, uint64_t seed = 7)
{
  SimulatorOptions o;
  o.seed = seed;
  return Simulator(scene, ScanSource::fromModel(RosetteModel::avia()), o);
}

bool isLeafy(const SceneObject& o)
{
  for (const Part& part : o.parts)
    if (part.sway.active())
      return true;
  return false;
}

bool same(const SimPoint& a, const SimPoint& b)
{
  return a.x == b.x && a.y == b.y && a.z == b.z && a.reflectivity == b.reflectivity && a.tag == b.tag &&
         a.line == b.line && a.label == b.label && a.instance == b.instance && a.object == b.object;
}

// One wall facing the sensor at distance d, reflectivity rho, filling the whole field of view.
Scene wall(double d, double rho)
{
  return parseScene("name: wall\nsensor: {position: [0, 0, 0]}\nobjects:\n"
                    "  - {name: w, shape: plane, size: [1000, 1000], position: [" +
                        std::to_string(d) + ", 0, 0], rpy_deg: [0, 90, 0], reflectivity: " + std::to_string(rho) + "}\n",
                    "wall");
}
}  // namespace

TEST(Simulator, SameSeedSamePointsWhateverTheChunks)
{
  const Scene scene = courtyard();
  const Simulator a = make(scene), b = make(scene), c = make(scene, 8);
  std::vector<SimPoint> whole, part1, part2, other;
  a.simulate(100000, 24000, &whole);
  b.simulate(100000, 10007, &part1);
  b.simulate(110007, 13993, &part2);
  c.simulate(100000, 24000, &other);
  part1.insert(part1.end(), part2.begin(), part2.end());
  ASSERT_EQ(whole.size(), part1.size());
  size_t differ_seed = 0;
  for (size_t i = 0; i < whole.size(); ++i)
  {
    ASSERT_TRUE(same(whole[i], part1[i])) << "point " << i;
    differ_seed += !same(whole[i], other[i]);
  }
  EXPECT_GT(differ_seed, whole.size() / 2) << "another seed must give other noise";
}

TEST(Simulator, PointTimesFollowThePointRate)
{
  const Simulator sim = make(courtyard());
  EXPECT_EQ(sim.pointTimeNs(0), 0);
  EXPECT_EQ(sim.pointTimeNs(240000), 1000000000);
  EXPECT_EQ(sim.pointTimeNs(24000), 100000000);
  for (int64_t t : {0LL, 1LL, 4166LL, 4167LL, 99999999LL, 100000000LL, 3600000000001LL})
  {
    const uint64_t i = sim.firstIndexAt(t);
    EXPECT_GE(sim.pointTimeNs(i), t);
    if (i > 0)
    {
      EXPECT_LT(sim.pointTimeNs(i - 1), t);
    }
  }
}

TEST(Simulator, GroundTruthIsConsistent)
{
  const Scene scene = courtyard();
  const Simulator sim = make(scene);
  std::vector<SimPoint> pts;
  const uint64_t first = sim.firstIndexAt(25000000000LL);  // 25 s in: everyone is walking or standing
  sim.simulate(first, 240000, &pts);
  const Eigen::Isometry3d sensor = scene.sensorPose();
  const double tol = 5 * sim.options().range_noise + 0.02;  // 5 sigma of range noise, plus jitter at 40 m
  std::map<int, size_t> per_instance;
  size_t background = 0, canopy = 0, no_return = 0, far_from_image = 0, image_checked = 0;
  const LatticeSpec lattice = latticePreset("avia");
  const SphericalProjection proj(lattice);
  const cv::Mat bg = sim.backgroundImage(lattice);
  for (size_t i = 0; i < pts.size(); ++i)
  {
    const SimPoint& p = pts[i];
    const Eigen::Vector3d ps(p.x, p.y, p.z);
    if (ps.isZero())
    {
      ++no_return;
      EXPECT_EQ(p.label, 0);
      EXPECT_EQ(p.object, -1);
      continue;
    }
    ASSERT_GE(p.object, 0);
    const SceneObject& o = scene.objects[p.object];
    const double t = sim.pointTimeNs(first + i) * 1e-9;
    if (p.label == 1)
    {
      ASSERT_TRUE(o.dynamic);
      ASSERT_EQ(p.instance, o.instance);
      ++per_instance[p.instance];
      // A foreground point lies on its object's surface at its own time, within the noise.
      EXPECT_LT(distanceToObject(o, objectPose(o, t), sensor * ps), tol) << o.name << " point " << i;
      continue;
    }
    ASSERT_FALSE(o.dynamic);
    ASSERT_EQ(p.instance, 0);
    int bg_object = -1;
    const double r_bg = sim.backgroundRange(ps.normalized(), &bg_object);
    // Vegetation is background that moves: its points are not on the rest pose, and points
    // seen through its gaps lie behind it.
    if (isLeafy(o) || (bg_object >= 0 && isLeafy(scene.objects[bg_object])))
    {
      ++canopy;
      continue;
    }
    ++background;
    // Along its own ray, a background point is the object-free scene's surface, within the noise.
    EXPECT_LT(std::abs(ps.norm() - r_bg), tol) << o.name << " point " << i;
    // Against the true background image at its pixel: equal within noise, except where a
    // pixel (0.12 deg) spans a depth step or grazes the ground.
    int c, r;
    if (proj.pointToPixel(p.x, p.y, p.z, &c, &r) && std::isfinite(bg.at<float>(r, c)))
    {
      ++image_checked;
      const double slack = tol + ps.norm() * ps.norm() * 0.0021 / std::max(std::abs(sensor.translation().z() - (sensor * ps).z()), 0.2);
      far_from_image += std::abs(ps.norm() - bg.at<float>(r, c)) > std::min(slack, 1.0);
    }
  }
  EXPECT_GE(per_instance.size(), 4u) << "most pedestrians should be seen in 1 s";
  EXPECT_GT(background, 100000u);
  EXPECT_GT(canopy, 1000u);
  EXPECT_GT(no_return, 1000u) << "the sky above the courtyard gives no returns";
  EXPECT_LT(static_cast<double>(far_from_image) / image_checked, 0.02)
      << far_from_image << " of " << image_checked << " background points off the background image";
}

TEST(Simulator, RangeNoiseIsTwoCentimetres)
{
  SimulatorOptions o;
  o.angular_jitter = 0.0;
  o.dropout = 0.0;
  const Simulator sim(wall(10.0, 0.5), ScanSource::fromModel(RosetteModel::avia()), o);
  std::vector<SimPoint> pts;
  sim.simulate(0, 20000, &pts);
  double sum = 0, sum2 = 0;
  size_t n = 0;
  for (const SimPoint& p : pts)
  {
    ASSERT_FALSE(p.x == 0 && p.y == 0 && p.z == 0);
    const double e = p.x - 10.0;  // the wall is the plane x = 10
    sum += e;
    sum2 += e * e;
    ++n;
    EXPECT_GT(p.reflectivity, 40);  // 50 % diffuse -> ~75 on Livox's 0..150 scale, lower at oblique angles
    EXPECT_LE(p.reflectivity, 150);
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sd, 0.02, 0.002);
}

TEST(Simulator, MaximumRangeDependsOnReflectivity)
{
  SimulatorOptions o;
  o.dropout = 0.0;
  auto returns = [&](double d, double rho) {
    const Simulator sim(wall(d, rho), ScanSource::fromModel(RosetteModel::avia()), o);
    std::vector<SimPoint> pts;
    sim.simulate(0, 6000, &pts);
    size_t n = 0;
    for (const SimPoint& p : pts)
      n += !(p.x == 0 && p.y == 0 && p.z == 0);
    return static_cast<double>(n) / pts.size();
  };
  // 190 m at 10 %: a 2 % wall vanishes at 100 m (reach 85 m), an 80 % wall does not (537 m).
  EXPECT_EQ(returns(100.0, 0.02), 0.0);
  EXPECT_GT(returns(100.0, 0.8), 0.99);
  EXPECT_GT(returns(50.0, 0.02), 0.99);
}

TEST(Simulator, BackgroundImageHasNoDynamicObjects)
{
  const Scene scene = courtyard();
  const Simulator sim = make(scene);
  const cv::Mat bg = sim.backgroundImage(latticePreset("avia"));
  ASSERT_EQ(bg.rows, 660);
  ASSERT_EQ(bg.cols, 600);
  size_t finite = 0;
  for (int r = 0; r < bg.rows; ++r)
    for (int c = 0; c < bg.cols; ++c)
      finite += std::isfinite(bg.at<float>(r, c));
  EXPECT_TRUE(std::isnan(bg.at<float>(0, 300))) << "the top centre looks at the sky";
  EXPECT_GT(finite, bg.total() / 2);
  // Straight ahead at the sensor's height is the end facade (40 m), whoever walks in front.
  EXPECT_NEAR(bg.at<float>(329, 300), 40.0, 0.1);
  EXPECT_THROW(sim.backgroundImage(LatticeSpec()), std::invalid_argument);
}

TEST(Simulator, BadOptionsAreRefused)
{
  SimulatorOptions o;
  o.range_noise = -1;
  EXPECT_THROW(Simulator(courtyard(), ScanSource::fromModel(RosetteModel::avia()), o), std::invalid_argument);
  o = SimulatorOptions();
  o.dropout = 1.5;
  EXPECT_NE(o.validate(), "");
}
