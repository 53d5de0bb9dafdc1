// The segmenter's weather handling (issue 11): tag filter, DROR, persistence, visibility WARN,
// weather never learnt, and the bad input: reserved tag bits, no tag field, all points flagged,
// a frame of pure noise.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/simulator.h"
#include "livox_surveillance/weather_evaluation.h"

using namespace livox_surveillance;

namespace
{
const LatticeSpec kLattice = latticePreset("avia");

/// The wall 20 m ahead, with @p weather (the lines of a weather block) and @p objects (scene
/// object lines) after it.
Scene wall(const std::string& weather = "", const std::string& objects = "")
{
  return parseScene("name: wall\nsensor: {position: [0, 0, 0]}\nobjects:\n"
                    "  - {name: w, shape: plane, size: [1000, 1000], position: [20, 0, 0], rpy_deg: [0, 90, 0], "
                    "reflectivity: 0.5}\n" +
                        objects + (weather.empty() ? "" : "weather:\n" + weather),
                    "wall");
}

/// Points as the driver gives them (no-returns as zeros), with or without the tag field.
PointBuffer toBuffer(const std::vector<SimPoint>& pts, bool with_tag = true)
{
  PointBuffer b;
  b.layout.append("x", kFloat32);
  b.layout.append("y", kFloat32);
  b.layout.append("z", kFloat32);
  if (with_tag)
    b.layout.append("tag", kUint8);
  b.data.assign(pts.size() * b.layout.point_step, 0);
  for (size_t i = 0; i < pts.size(); ++i)
  {
    uint8_t* p = &b.data[i * b.layout.point_step];
    writeAt<float>(p, 0, pts[i].x);
    writeAt<float>(p, 4, pts[i].y);
    writeAt<float>(p, 8, pts[i].z);
    if (with_tag)
      p[12] = pts[i].tag;
  }
  return b;
}

/// Points as NoiseFilter::apply() takes them: an x, y, z buffer, each point's pixel of
/// @p lattice (-1 outside) and its range; every point a candidate (label 1).
struct Candidates
{
  PointBuffer buffer;
  std::vector<int32_t> pixel;
  std::vector<float> range;
  std::vector<uint8_t> labels;
};

Candidates candidates(const LatticeSpec& lattice, const std::vector<Eigen::Vector3f>& pts)
{
  const SphericalProjection proj(lattice);
  Candidates c;
  c.buffer.layout.append("x", kFloat32);
  c.buffer.layout.append("y", kFloat32);
  c.buffer.layout.append("z", kFloat32);
  c.buffer.data.assign(pts.size() * c.buffer.layout.point_step, 0);
  c.labels.assign(pts.size(), 1);
  for (size_t i = 0; i < pts.size(); ++i)
  {
    uint8_t* p = &c.buffer.data[i * c.buffer.layout.point_step];
    writeAt<float>(p, 0, pts[i].x());
    writeAt<float>(p, 4, pts[i].y());
    writeAt<float>(p, 8, pts[i].z());
    c.pixel.push_back(proj.pixelOf(pts[i].x(), pts[i].y(), pts[i].z()));
    c.range.push_back(pts[i].norm());
  }
  return c;
}

class WeatherFilters : public ::testing::Test
{
protected:
  /// Frame f (100 ms) of @p sim.
  std::vector<SimPoint> frame(const Simulator& sim, int f)
  {
    std::vector<SimPoint> pts;
    const uint64_t a = sim.firstIndexAt(f * 100000000LL), b = sim.firstIndexAt((f + 1) * 100000000LL);
    sim.simulate(a, b - a, &pts);
    return pts;
  }
  /// Learns 4 s of the dry wall; returns the next frame index.
  int learnWall(BackgroundSegmenter* seg, bool with_tag = true)
  {
    for (int f = 0; f < 40; ++f)
      seg->segment(toBuffer(frame(dry_, f), with_tag), f * 100000000LL, "livox_frame");
    return 40;
  }
  static size_t count(const std::vector<uint8_t>& l) { return std::count(l.begin(), l.end(), 1); }

  Simulator dry_{wall(), ScanSource::fromModel(RosetteModel::avia()), SimulatorOptions()};
};

/// A person-sized blob of @p n points at @p x m in front of the sensor, plus @p isolated points
/// scattered in mid-air (3-15 m), appended to @p pts.
void addBlobAndScatter(std::vector<SimPoint>* pts, double x, int n, int isolated, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < n; ++i)
  {
    SimPoint p;
    p.x = static_cast<float>(x + 0.3 * u(rng));
    p.y = static_cast<float>(-0.25 + 0.5 * u(rng));
    p.z = static_cast<float>(-0.85 + 1.7 * u(rng));
    pts->push_back(p);
  }
  for (int i = 0; i < isolated; ++i)
  {
    const double r = 3.0 + 12.0 * u(rng), az = (u(rng) - 0.5) * 1.0, el = (u(rng) - 0.5) * 1.0;
    SimPoint p;
    p.x = static_cast<float>(r * std::cos(el) * std::cos(az));
    p.y = static_cast<float>(r * std::cos(el) * std::sin(az));
    p.z = static_cast<float>(r * std::sin(el));
    pts->push_back(p);
  }
}
}  // namespace

TEST_F(WeatherFilters, TagFilterDropsTheConfiguredLevelsAndCountsThem)
{
  for (int spatial_mask : {0, 3, 7})
  {
    SegmenterConfig cfg;
    cfg.noise.tag_drop_spatial = spatial_mask;
    BackgroundSegmenter seg(kLattice, cfg);
    const int f = learnWall(&seg);
    std::vector<SimPoint> pts = frame(dry_, f);
    const uint8_t tags[5] = {0x01, 0x02, 0x03, 0x04, 0x08};  // spatial 01/10/11, intensity 01/10
    size_t expected = 0;
    for (size_t i = 0; i < pts.size(); ++i)
    {
      if (pts[i].object < 0)
        continue;
      pts[i].tag = i % 10 < 5 ? tags[i % 10] : 0;
      expected += tagDropped(cfg.noise, pts[i].tag);
    }
    const SegmentationResult r = seg.segment(toBuffer(pts), f * 100000000LL, "livox_frame");
    EXPECT_EQ(r.tag_dropped, expected) << "mask " << spatial_mask;
    const size_t returns = r.labels.size() - r.invalid;
    // 10 % each level: mask 3 drops 01 and 10 spatial plus 01 intensity = 30 %, mask 7 40 %, mask 0 10 %.
    const double share = static_cast<double>(r.tag_dropped) / returns;
    EXPECT_NEAR(share, spatial_mask == 0 ? 0.1 : (spatial_mask == 3 ? 0.3 : 0.4), 0.01);
    for (size_t i = 0; i < pts.size(); ++i)
      if (pts[i].object >= 0 && tagDropped(cfg.noise, pts[i].tag))
      {
        ASSERT_EQ(r.labels[i], kBackground);
        ASSERT_TRUE(std::isnan(r.evidence[i])) << "dropped points are not judged";
      }
    EXPECT_LT(r.foregroundRatio(), 0.01);
  }
}

namespace
{
// The tests below judge the objects of one frame: object confirmation (RefinementConfig::
// confirm_hits) would hold any new object back for that frame (test_object_confirmation tests it).
SegmenterConfig oneFrame()
{
  SegmenterConfig c;
  c.refinement.confirm_hits = 1;
  return c;
}
}  // namespace

TEST_F(WeatherFilters, CloudWithoutTagFieldIsSegmentedWithOneWarning)
{
  BackgroundSegmenter seg(kLattice, oneFrame());
  const SegmentationResult first = seg.segment(toBuffer(frame(dry_, 0), false), 0, "livox_frame");
  EXPECT_TRUE(first.tag_missing);
  EXPECT_NE(first.message.find("no 'tag' field"), std::string::npos) << first.message;
  const int f = learnWall(&seg, false);
  std::vector<SimPoint> pts = frame(dry_, f);
  const size_t blob_first = pts.size();
  addBlobAndScatter(&pts, 8.0, 300, 0, 1);
  const SegmentationResult r = seg.segment(toBuffer(pts, false), f * 100000000LL, "livox_frame");
  EXPECT_TRUE(r.tag_missing);
  EXPECT_EQ(r.message.find("tag"), std::string::npos) << "warned once only: " << r.message;
  size_t blob_fg = 0;
  for (size_t i = blob_first; i < pts.size(); ++i)
    blob_fg += r.labels[i];
  EXPECT_GT(blob_fg, 270u) << "the rest of the pipeline works without tags";
}

TEST_F(WeatherFilters, ReservedTagBitsAreIgnoredWithAMessage)
{
  BackgroundSegmenter seg(kLattice, SegmenterConfig());
  const int f = learnWall(&seg);
  std::vector<SimPoint> pts = frame(dry_, f);
  size_t reserved = 0, flagged = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    if (pts[i].object >= 0 && i % 4 == 0)
    {
      pts[i].tag = (i % 8 == 0) ? 0xC1 : 0xC0;  // reserved bits, with and without "spatial: high"
      ++reserved;
      flagged += i % 8 == 0;
    }
  const SegmentationResult r = seg.segment(toBuffer(pts), f * 100000000LL, "livox_frame");
  EXPECT_EQ(r.reserved_tags, reserved);
  EXPECT_EQ(r.tag_dropped, flagged) << "bits 0-3 decide, bits 6-7 do not";
  EXPECT_NE(r.message.find("reserved bits 6-7"), std::string::npos) << r.message;
  EXPECT_EQ(r.status, SegmentationResult::kOk);
}

TEST_F(WeatherFilters, AllPointsFlaggedGiveADefinedEmptyResult)
{
  BackgroundSegmenter seg(kLattice, SegmenterConfig());
  const int f = learnWall(&seg);
  cv::Mat before;
  seg.model().backgroundImage(&before);
  std::vector<SimPoint> pts = frame(dry_, f);
  for (SimPoint& p : pts)
    p.tag = 0x01;
  const SegmentationResult r = seg.segment(toBuffer(pts), f * 100000000LL, "livox_frame");
  EXPECT_EQ(r.status, SegmentationResult::kOk);
  EXPECT_EQ(r.foreground, 0u);
  EXPECT_EQ(r.tag_dropped, r.labels.size() - r.invalid);
  EXPECT_EQ(r.visibility, 0.0);
  EXPECT_TRUE(r.visibility_low);
  EXPECT_NE(r.message.find("flagged as noise"), std::string::npos) << r.message;
  cv::Mat after;
  seg.model().backgroundImage(&after);
  EXPECT_EQ(cv::norm(before != after, cv::NORM_L1), 0.0) << "the model is unchanged";
}

TEST_F(WeatherFilters, PureNoiseFrameWarnsAndDoesNotPoisonTheModel)
{
  BackgroundSegmenter seg(kLattice, SegmenterConfig());
  int f = learnWall(&seg);
  std::vector<SimPoint> noise;
  addBlobAndScatter(&noise, 0.0, 0, 24000, 7);
  const SegmentationResult r = seg.segment(toBuffer(noise), f++ * 100000000LL, "livox_frame");
  std::cout << "pure noise: " << r.foreground << " of " << noise.size() << " foreground, " << r.noise_removed
            << " removed as noise, visibility " << r.visibility << "; " << r.message << std::endl;
  EXPECT_EQ(r.status, SegmentationResult::kOk);
  EXPECT_TRUE(r.visibility_low) << "removed noise is not seen background";
  EXPECT_NE(r.message.find("visibility"), std::string::npos);
  // 24,000 mid-air points are dense enough beyond ~8 m to pass DROR: what matters is the warning
  // and that the noise does not stay in the model.
  EXPECT_GT(r.noise_removed, noise.size() / 3);
  const SegmentationResult next = seg.segment(toBuffer(frame(dry_, f)), f * 100000000LL, "livox_frame");
  EXPECT_LT(next.foregroundRatio(), 0.01) << "the wall is still the background";
  EXPECT_FALSE(next.visibility_low);
}

TEST_F(WeatherFilters, DrorRemovesIsolatedCandidatesAndKeepsObjects)
{
  for (bool dror : {false, true})
  {
    SegmenterConfig cfg;
    cfg.noise.dror = dror;
    cfg.refinement.enabled = false;  // the filter alone
    BackgroundSegmenter seg(kLattice, cfg);
    const int f = learnWall(&seg);
    std::vector<SimPoint> pts = frame(dry_, f);
    const size_t blob = pts.size(), scatter = blob + 300;
    addBlobAndScatter(&pts, 8.0, 300, 200, 3);
    const SegmentationResult r = seg.segment(toBuffer(pts), f * 100000000LL, "livox_frame");
    size_t blob_fg = 0, scatter_fg = 0;
    for (size_t i = blob; i < pts.size(); ++i)
      (i < scatter ? blob_fg : scatter_fg) += r.labels[i];
    std::cout << "dror " << dror << ": blob " << blob_fg << "/300 foreground, scattered " << scatter_fg
              << "/200, removed " << r.noise_removed << std::endl;
    EXPECT_GT(blob_fg, 285u);
    if (dror)
      EXPECT_LT(scatter_fg, 10u);
    else
      EXPECT_GT(scatter_fg, 190u);
  }
}

TEST_F(WeatherFilters, VolumeTestRemovesADustCloudAndKeepsASurface)
{
  for (bool volume : {false, true})
  {
    SegmenterConfig cfg = oneFrame();
    cfg.noise.volume = volume;
    BackgroundSegmenter seg(kLattice, cfg);
    const int f = learnWall(&seg);
    std::vector<SimPoint> pts = frame(dry_, f);
    const size_t blob = pts.size(), cloud = blob + 300;
    addBlobAndScatter(&pts, 8.0, 300, 0, 5);  // a person-sized, thin-enough body at 8 m
    std::mt19937 rng(6);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 1500;)  // a dust ball of radius 1.2 m at 12 m, beside the body
    {
      const Eigen::Vector3d d(u(rng), u(rng), u(rng));
      if (d.norm() > 1.0)
        continue;
      SimPoint p;
      p.x = static_cast<float>(12.0 + 1.2 * d.x());
      p.y = static_cast<float>(-3.0 + 1.2 * d.y());
      p.z = static_cast<float>(1.2 * d.z());
      pts.push_back(p);
      ++i;
    }
    const SegmentationResult r = seg.segment(toBuffer(pts), f * 100000000LL, "livox_frame");
    size_t blob_fg = 0, cloud_fg = 0;
    for (size_t i = blob; i < pts.size(); ++i)
      (i < cloud ? blob_fg : cloud_fg) += r.labels[i];
    std::cout << "volume " << volume << ": body " << blob_fg << "/300, dust " << cloud_fg << "/1500 foreground, "
              << r.refinement.volume_objects << " objects dropped as volumes, " << r.refinement.clusters << " kept"
              << std::endl;
    EXPECT_GT(blob_fg, 270u);
    if (volume)
    {
      EXPECT_EQ(cloud_fg, 0u) << "judged per object, the rim goes with the inside";
      EXPECT_GE(r.refinement.volume_objects, 1u);
      EXPECT_GE(r.noise_removed, 1500u);
    }
    else
      EXPECT_GT(cloud_fg, 1000u) << "DROR alone cannot: the cloud is dense";
  }
}

TEST_F(WeatherFilters, VolumeTestKeepsTheThickCornersOfACar)
{
  // The corner of a car at 10 m (three faces at right angles: its side 4 m x 1.4 m, its front
  // 1.8 m x 1.4 m, its roof 4 m x 1.8 m): the neighbourhoods at the corner and the edges are thick,
  // so per point the volume test cut them; per object the car is mostly surface and stays whole.
  // 450 points: as densely as a 100 ms Avia frame samples a car at about 20 m (the test takes the
  // 32 nearest candidates, so a denser car would be judged on smaller, flatter neighbourhoods).
  size_t kept[2] = {0, 0}, judged_thick = 0;
  for (int per_object = 0; per_object < 2; ++per_object)
  {
    SegmenterConfig cfg = oneFrame();
    cfg.refinement.cluster = per_object;  // without clusters the points are judged one by one
    cfg.noise.dror = false;  // the volume test alone: DROR takes a few sparse edge points of this synthetic car
    if (!per_object)
      cfg.noise.volume_stride = 1;  // judged one by one, every point (as before the per-object test)
    BackgroundSegmenter seg(kLattice, cfg);
    const int f = learnWall(&seg);
    std::vector<SimPoint> pts = frame(dry_, f);
    const size_t car = pts.size();
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 450; ++i)
    {
      SimPoint p;
      const double a = u(rng), b = u(rng);
      if (i % 3 == 0)  // side
        p.x = static_cast<float>(10.0 + 4.0 * a), p.y = -1.f, p.z = static_cast<float>(-1.4 + 1.4 * b);
      else if (i % 3 == 1)  // front
        p.x = 10.f, p.y = static_cast<float>(-1.0 + 1.8 * a), p.z = static_cast<float>(-1.4 + 1.4 * b);
      else  // roof
        p.x = static_cast<float>(10.0 + 4.0 * a), p.y = static_cast<float>(-1.0 + 1.8 * b), p.z = 0.f;
      pts.push_back(p);
    }
    const SegmentationResult r = seg.segment(toBuffer(pts), f * 100000000LL, "livox_frame");
    for (size_t i = car; i < pts.size(); ++i)
      kept[per_object] += r.labels[i];
    if (!per_object)
      judged_thick = r.noise_removed;
  }
  std::cout << "car corner: " << kept[0] << "/450 kept judged per point (" << judged_thick << " removed), "
            << kept[1] << "/450 judged per object" << std::endl;
  EXPECT_GT(judged_thick, 10u) << "the control: per point the corner is thick";
  EXPECT_GT(kept[1], 440u);
  EXPECT_GT(kept[1], kept[0]);
}

TEST_F(WeatherFilters, APersonInsideADustCloudIsKeptAndTheCloudDropped)
{
  // A person standing inside the rim of the simulator's dust burst (a ball of radius 2 m,
  // extinction 1.5 / m, at 10 m: its returns spread along each line of sight over the cloud's
  // depth) in front of the learnt wall. Clustered with the cloud, the person was dropped with it
  // (volume_core_neighbours 0); kept, the person is the cloud's solid core, returning from one
  // range along each line of sight. The cloud alone, the same frames without the person, leaves
  // no core. (A person in the middle of the cloud, on the sensor's axis, has more points than
  // the cloud's judged inside: the cluster is no volume and is kept whole, cloud and all.)
  const std::string dust = "  dust: {centre: [10, 0, 0], radius: 2, density: 1.5, drift: [0, 0, 0], start: 0}\n";
  const Simulator with_person(wall(dust, "  - {name: person, shape: cylinder, radius: 0.22, height: 1.7, "
                                         "position: [8.6, 1.2, -0.1], reflectivity: 0.3}\n"),
                              ScanSource::fromModel(RosetteModel::avia()), SimulatorOptions());
  const Simulator cloud_only(wall(dust), ScanSource::fromModel(RosetteModel::avia()), SimulatorOptions());
  for (int cores : {0, 6})
    for (bool person : {true, false})
    {
      SegmenterConfig cfg = oneFrame();
      cfg.noise.volume_core_neighbours = cores;
      BackgroundSegmenter seg(kLattice, cfg);
      int f = learnWall(&seg);
      size_t body = 0, body_fg = 0, cloud = 0, cloud_fg = 0, volumes = 0, kept = 0;
      for (int k = 0; k < 5; ++k, ++f)
      {
        const std::vector<SimPoint> pts = frame(person ? with_person : cloud_only, f);
        const SegmentationResult r = seg.segment(toBuffer(pts), f * 100000000LL, "livox_frame");
        for (size_t i = 0; i < pts.size(); ++i)
          if (pts[i].instance == kWeatherInstance)
          {
            ++cloud;
            cloud_fg += r.labels[i];
          }
          else if (pts[i].object == 1)
          {
            ++body;
            body_fg += r.labels[i];
          }
        volumes += r.refinement.volume_objects;
        kept += r.refinement.volume_cores;
      }
      std::cout << "cores " << cores << (person ? ", person: " : ", cloud alone: ") << body_fg << "/" << body
                << " of the person, " << cloud_fg << "/" << cloud << " of the cloud foreground; " << volumes
                << " volumes dropped, " << kept << " cores kept" << std::endl;
      ASSERT_GT(cloud, 2000u) << "the control: the burst must return";
      EXPECT_GE(volumes, 5u) << "the control: the cloud is dropped as a volume in every frame";
      EXPECT_LT(cloud_fg, cloud / 200 + 1) << "the cloud stays dropped";
      if (!person)
        EXPECT_EQ(kept, 0u);
      else if (cores == 0)
      {
        ASSERT_GT(body, 100u);
        EXPECT_EQ(body_fg, 0u) << "the control: without cores the person goes with the cloud";
      }
      else
      {
        EXPECT_GE(kept, 5u);
        EXPECT_GT(body_fg, body * 6 / 10);
      }
    }
}

TEST_F(WeatherFilters, ADustCloudIsNeverLearnt)
{
  // A dense dust ball hanging for 40 s in front of the wall: a stopped object would be absorbed
  // after absorb_time (30 s); points inside a volume are never learnt, so the wall stays.
  SegmenterConfig cfg;
  cfg.model.absorb_time = 2.0;  // absorb quickly, so that 40 frames would be enough to learn it
  for (bool volume : {false, true})
  {
    cfg.noise.volume = volume;
    BackgroundSegmenter seg(kLattice, cfg);
    int f = learnWall(&seg);
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < 40; ++k, ++f)
    {
      std::vector<SimPoint> pts = frame(dry_, f);
      for (int i = 0; i < 1500;)
      {
        const Eigen::Vector3d d(u(rng), u(rng), u(rng));
        if (d.norm() > 1.0)
          continue;
        SimPoint p;
        p.x = static_cast<float>(12.0 + 1.2 * d.x());
        p.y = static_cast<float>(1.2 * d.y());
        p.z = static_cast<float>(1.2 * d.z());
        pts.push_back(p);
        ++i;
      }
      seg.segment(toBuffer(pts), f * 100000000LL, "livox_frame");
    }
    cv::Mat bg;
    seg.model().backgroundImage(&bg);
    size_t near = 0;
    for (int i = 0; i < bg.rows * bg.cols; ++i)
      near += bg.at<float>(i) < 15.f;  // the ball lies at 10.8-13.2 m, the wall at 20 m
    std::cout << "volume " << volume << ": " << near << " pixels learnt the dust as background" << std::endl;
    if (volume)
      EXPECT_EQ(near, 0u);
    else
      EXPECT_GT(near, 100u) << "the control must show the learning the volume test prevents";
  }
}

TEST_F(WeatherFilters, ObjectsAreTheRefinementsClusters)
{
  // Two bodies: one a true object, one not (a false object); the segmenter's own clusters count
  // them, and re-clustering the labels as the refinement does finds the same.
  BackgroundSegmenter seg(kLattice, oneFrame());
  const int f = learnWall(&seg);
  std::vector<SimPoint> pts = frame(dry_, f);
  const size_t first = pts.size();
  addBlobAndScatter(&pts, 8.0, 300, 0, 21);
  const size_t second = pts.size();
  addBlobAndScatter(&pts, 12.0, 300, 0, 22);
  for (size_t i = second; i < pts.size(); ++i)
    pts[i].y += 4.f;  // 4 m aside
  std::vector<uint8_t> truth(pts.size(), 0);
  for (size_t i = first; i < second; ++i)
    truth[i] = 1;
  const PointBuffer buf = toBuffer(pts);
  const SegmentationResult r = seg.segment(buf, f * 100000000LL, "livox_frame");
  const std::vector<int32_t>& ids = seg.lastClusters();
  ASSERT_EQ(ids.size(), pts.size());
  EXPECT_EQ(r.refinement.clusters, 2u);
  for (size_t i = 0; i < pts.size(); ++i)
    ASSERT_EQ(ids[i] >= 0, r.labels[i] == kForeground) << "point " << i << ": every foreground point is in an object";
  EXPECT_NE(ids[first], ids[second]);
  const ObjectCount own = countObjects(ids, r.refinement.clusters, truth);
  EXPECT_EQ(own.clusters, 2u);
  EXPECT_EQ(own.false_clusters, 1u);
  const ObjectCount again = countObjects(buf.data.data(), buf.size(), buf.layout.point_step, xyzOffsets(buf.layout),
                                         r.labels, truth, seg.config().refinement);
  EXPECT_EQ(again.clusters, own.clusters);
  EXPECT_EQ(again.false_clusters, own.false_clusters);
  // Bad input: sizes that differ, an id beyond the count.
  EXPECT_THROW(countObjects(ids, r.refinement.clusters, std::vector<uint8_t>(3, 0)), std::invalid_argument);
  EXPECT_THROW(countObjects(ids, 1, truth), std::invalid_argument);
  // A frame that never reaches the refinement leaves no objects behind.
  seg.segment(toBuffer(std::vector<SimPoint>()), (f + 1) * 100000000LL, "livox_frame");
  EXPECT_TRUE(seg.lastClusters().empty());
}

TEST_F(WeatherFilters, PersistenceConfirmsObjectsInTheirSecondFrame)
{
  SegmenterConfig cfg;
  cfg.noise.dror = false;
  cfg.noise.persistence = true;
  cfg.refinement.enabled = false;
  BackgroundSegmenter seg(kLattice, cfg);
  int f = learnWall(&seg);
  size_t blob_fg[2] = {0, 0}, scatter_fg[2] = {0, 0};
  for (int k = 0; k < 2; ++k, ++f)
  {
    std::vector<SimPoint> pts = frame(dry_, f);
    const size_t blob = pts.size(), scatter = blob + 300;
    addBlobAndScatter(&pts, 8.0, 300, 200, 10 + k);  // the blob stays, the scatter is new each frame
    const SegmentationResult r = seg.segment(toBuffer(pts), f * 100000000LL, "livox_frame");
    for (size_t i = blob; i < pts.size(); ++i)
      (i < scatter ? blob_fg[k] : scatter_fg[k]) += r.labels[i];
  }
  EXPECT_EQ(blob_fg[0], 0u) << "first sighting: not yet confirmed";
  EXPECT_GT(blob_fg[1], 285u);
  EXPECT_LT(scatter_fg[1], 20u);
}

TEST_F(WeatherFilters, VisibilityWarnsWhenReturnsAreLost)
{
  BackgroundSegmenter seg(kLattice, SegmenterConfig());
  int f = learnWall(&seg);
  const SegmentationResult clear = seg.segment(toBuffer(frame(dry_, f)), f * 100000000LL, "livox_frame");
  ++f;
  EXPECT_GT(clear.visibility, 0.95);
  EXPECT_FALSE(clear.visibility_low);
  std::vector<SimPoint> pts = frame(dry_, f);
  for (size_t i = 0; i < pts.size(); ++i)
    if (i % 10 < 7)
      pts[i] = SimPoint();  // 70 % lost (no-returns)
  const SegmentationResult foggy = seg.segment(toBuffer(pts), f * 100000000LL, "livox_frame");
  EXPECT_NEAR(foggy.visibility, 0.3, 0.05);
  EXPECT_TRUE(foggy.visibility_low);
  EXPECT_NE(foggy.message.find("visibility 0.3"), std::string::npos) << foggy.message;
  SegmenterConfig never = seg.config();
  never.noise.visibility_warn = 0.0;
  seg.setConfig(never);
  const SegmentationResult again = seg.segment(toBuffer(pts), (f + 1) * 100000000LL, "livox_frame");
  EXPECT_FALSE(again.visibility_low);
}

TEST_F(WeatherFilters, WeatherIsNeverLearntIntoTheBackground)
{
  // Rain from the first frame on, every drop flagged: the warm-up learns a pixel's first frame at
  // once, so without the tag filter drops become background; with it none does.
  const Simulator rainy(wall("  rain: {share: 0.1}\n  flagged: 1.0\n"), ScanSource::fromModel(RosetteModel::avia()),
                        SimulatorOptions());
  size_t near[2] = {0, 0};
  for (int filtered = 0; filtered < 2; ++filtered)
  {
    SegmenterConfig cfg;
    cfg.noise.tag_filter = filtered;
    cfg.noise.dror = filtered;
    BackgroundSegmenter seg(kLattice, cfg);
    for (int f = 0; f < 30; ++f)
      seg.segment(toBuffer(frame(rainy, f)), f * 100000000LL, "livox_frame");
    cv::Mat bg;
    seg.model().backgroundImage(&bg);
    for (int i = 0; i < bg.rows * bg.cols; ++i)
      near[filtered] += bg.at<float>(i) < 15.5f;  // drops lie at 0.5-15 m, the wall at 20 m
  }
  std::cout << "pixels with a drop as background: unfiltered " << near[0] << ", filtered " << near[1] << std::endl;
  EXPECT_GT(near[0], 100u) << "the control must show the poisoning the filter prevents";
  EXPECT_EQ(near[1], 0u);
}

TEST(WeatherFilterParams, BadValuesAreRefusedWithTheirName)
{
  const std::vector<std::pair<std::string, double>> bad = {
      {"tag_drop_spatial", 8}, {"tag_drop_intensity", -1}, {"dror_alpha", NAN}, {"dror_beta", 0},
      {"dror_min_radius", INFINITY}, {"dror_min_neighbours", 0}, {"persistence_cell", 100},
      {"persistence_time", -1}, {"persistence_depth", NAN}, {"visibility_warn", 1.5},
      {"volume_object_share", NAN}, {"volume_object_share", 1.5}, {"volume_core_neighbours", -1},
      {"volume_core_neighbours", 1001}};
  for (const auto& b : bad)
  {
    SegmenterConfig cfg;
    ASSERT_TRUE(setSegmenterParam(&cfg, b.first, b.second)) << b.first;
    EXPECT_NE(cfg.validate().find(b.first), std::string::npos) << b.first << ": " << cfg.validate();
    EXPECT_THROW(BackgroundSegmenter(kLattice, cfg), std::invalid_argument);
  }
}

TEST_F(WeatherFilters, TheLatticeGridMarksWhatTheKdTreeMarks)
{
  // The default neighbour search (candidates bucketed in the lattice) against PCL's k-d tree
  // (kdtree_reference, the implementation before it) on the same frames: rain (unflagged drops
  // for DROR), a dust ball (the volume test) and the wall behind. Every frame must get the same
  // labels, the same objects and the same count of removed candidates.
  const Simulator weather(wall("  rain: {share: 0.05}\n  flagged: 0.5\n"
                               "  dust: {centre: [10, 0, 0], radius: 1.5, density: 2, drift: [0, 0.3, 0], start: 4}\n"),
                          ScanSource::fromModel(RosetteModel::avia()), SimulatorOptions());
  SegmenterConfig grid_cfg, tree_cfg;
  tree_cfg.noise.kdtree_reference = true;
  BackgroundSegmenter grid(kLattice, grid_cfg), tree(kLattice, tree_cfg);
  size_t removed = 0, volume_objects = 0, candidates = 0;
  for (int f = 0; f < 70; ++f)
  {
    const PointBuffer b = toBuffer(frame(f < 40 ? dry_ : weather, f));
    const SegmentationResult g = grid.segment(b, f * 100000000LL, "livox_frame");
    const SegmentationResult t = tree.segment(b, f * 100000000LL, "livox_frame");
    ASSERT_EQ(g.labels, t.labels) << "frame " << f;
    ASSERT_EQ(grid.lastClusters(), tree.lastClusters()) << "frame " << f;
    ASSERT_EQ(g.noise_removed, t.noise_removed) << "frame " << f;
    removed += g.noise_removed;
    volume_objects += g.refinement.volume_objects;
    candidates += g.foreground + g.noise_removed;
  }
  std::cout << removed << " candidates removed, " << volume_objects << " objects dropped as a volume" << std::endl;
  EXPECT_GT(removed, 1000u) << "the frames must exercise DROR";
  EXPECT_GT(volume_objects, 0u) << "the frames must exercise the volume test";
  EXPECT_GT(candidates, removed);
}

TEST(WeatherFilterGrid, MarksAsTheKdTreeAcrossTheSeamAndNearThePoleOfA360Lattice)
{
  // The grid's window must hold every candidate within the radius also where the lattice's
  // columns are not a Euclidean neighbourhood: across the +-180 deg seam of the Mid-360's lattice
  // and at its top rows (52.5 deg elevation), where a metre spans many columns. Clusters and
  // isolated points scattered there, every point a candidate; the masks of both searches agree.
  const LatticeSpec lattice = latticePreset("mid360");
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3f> pts;
  const double el_top = lattice.elevation_max - 0.01;
  for (int c = 0; c < 60; ++c)
  {
    // Cluster centres at the seam, near the top, and anywhere; ranges 0.3-25 m (also below the radii).
    const double az = c % 3 != 0 ? (u(rng) * 2.0 - 1.0) * M_PI : c % 2 ? M_PI - 0.02 * u(rng) : -M_PI + 0.02 * u(rng);
    const double el = c % 3 == 1 ? el_top - 0.05 * u(rng) : lattice.elevation_min + u(rng) * (el_top - lattice.elevation_min);
    const double r = 0.3 + 25.0 * u(rng) * u(rng);
    const Eigen::Vector3f centre(static_cast<float>(r * std::cos(el) * std::cos(az)),
                                 static_cast<float>(r * std::cos(el) * std::sin(az)), static_cast<float>(r * std::sin(el)));
    const int n = c % 4 == 0 ? 1 : static_cast<int>(3 + 40 * u(rng));  // isolated points and clusters
    const double spread = 0.05 + 0.8 * u(rng);
    for (int i = 0; i < n; ++i)
      pts.push_back(centre + spread * Eigen::Vector3f(static_cast<float>(u(rng) - 0.5), static_cast<float>(u(rng) - 0.5),
                                                      static_cast<float>(u(rng) - 0.5)));
  }
  const Candidates cand = candidates(lattice, pts);
  const PointBuffer& b = cand.buffer;
  const std::vector<int32_t>& pixel = cand.pixel;
  const std::vector<float>& range = cand.range;
  const std::vector<uint8_t>& labels = cand.labels;
  size_t seam = 0, top = 0;
  for (int32_t p : pixel)
    if (p >= 0)
    {
      const int col = p % lattice.width, row = p / lattice.width;
      seam += col < 20 || col >= lattice.width - 20;
      top += row < 20;
    }
  ASSERT_GT(seam, 50u);
  ASSERT_GT(top, 50u);
  for (int stride : {1, 4})
  {
    NoiseFilterConfig grid_cfg, tree_cfg;
    grid_cfg.volume_stride = tree_cfg.volume_stride = stride;
    tree_cfg.kdtree_reference = true;
    NoiseFilter grid(lattice), tree(lattice);
    std::vector<uint8_t> grid_mask, tree_mask;
    const size_t g = grid.apply(grid_cfg, pixel, range, b.data.data(), b.layout.point_step, xyzOffsets(b.layout),
                                labels, 1.0, &grid_mask);
    const size_t t = tree.apply(tree_cfg, pixel, range, b.data.data(), b.layout.point_step, xyzOffsets(b.layout),
                                labels, 1.0, &tree_mask);
    EXPECT_EQ(g, t);
    EXPECT_EQ(grid_mask, tree_mask);
    size_t removed = 0, thick = 0, surface = 0;
    for (uint8_t m : grid_mask)
    {
      removed += m == kNoiseRemoved;
      thick += m == kNoiseThick;
      surface += m == kNoiseSurface;
    }
    std::cout << "stride " << stride << ": " << removed << " removed, " << thick << " inside a volume, " << surface
              << " on a surface of " << pts.size() << std::endl;
    EXPECT_GT(removed, 5u);
    EXPECT_GT(thick, 5u);
    EXPECT_GT(surface, 5u);
  }
}

TEST(WeatherFilterGrid, DenseNearCandidatesAreSearchedInSpheresAndMarkedAsTheKdTreeMarks)
{
  // A bus or a person a few metres from the sensor gives thousands of candidates inside the
  // volume test's 0.6 m window, which NoiseFilter then searches in growing spheres rather than
  // whole (README "Weather"). The masks must still be the k-d tree's: a dense wall patch at 3 m
  // (a surface), a dust column at 4-10 m (a volume), a sparse ball at 12 m (the window scanned
  // whole) and isolated points (DROR), every point a candidate, every one judged (stride 1).
  const LatticeSpec lattice = latticePreset("avia");
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 4000; ++i)  // the wall patch: 1.6 x 1.6 m, 1 cm of noise across it
    pts.emplace_back(3.f + 0.01f * u(rng), 0.8f * u(rng), 0.8f * u(rng));
  const auto ball = [&](const Eigen::Vector3f& centre, float radius, int n) {
    for (int i = 0; i < n;)
    {
      const Eigen::Vector3f d(u(rng), u(rng), u(rng));
      if (d.squaredNorm() <= 1.f)
        pts.push_back(centre + radius * d), ++i;
    }
  };
  // The dust: a column along the line of sight (4-10 m, 0.6 m across), whose points all fall in
  // one another's windows, as sparse in space as a frame's dust (one point per 4.5 dm^3).
  for (int i = 0; i < 1500;)
  {
    const float y = u(rng), z = u(rng);
    if (y * y + z * z <= 1.f)
      pts.emplace_back(7.f + 3.f * u(rng), -1.5f + 0.6f * y, 0.3f + 0.6f * z), ++i;
  }
  ball(Eigen::Vector3f(12.f, 3.f, 1.f), 1.0f, 150);
  for (int i = 0; i < 40; ++i)
    pts.emplace_back(6.f + 8.f * std::fabs(u(rng)), 4.f * u(rng), 3.f * u(rng));
  const Candidates cand = candidates(lattice, pts);
  const PointBuffer& b = cand.buffer;
  const std::vector<int32_t>& pixel = cand.pixel;
  const std::vector<float>& range = cand.range;
  const std::vector<uint8_t>& labels = cand.labels;
  for (size_t i = 0; i < pts.size(); ++i)
    ASSERT_GE(pixel[i], 0) << "point " << i << " must lie in the field of view";
  NoiseFilterConfig grid_cfg, tree_cfg;
  grid_cfg.volume_stride = tree_cfg.volume_stride = 1;
  tree_cfg.kdtree_reference = true;
  NoiseFilter grid(lattice), tree(lattice);
  std::vector<uint8_t> grid_mask, tree_mask;
  const size_t g = grid.apply(grid_cfg, pixel, range, b.data.data(), b.layout.point_step, xyzOffsets(b.layout), labels,
                              1.0, &grid_mask);
  const size_t t = tree.apply(tree_cfg, pixel, range, b.data.data(), b.layout.point_step, xyzOffsets(b.layout), labels,
                              1.0, &tree_mask);
  EXPECT_EQ(g, t);
  ASSERT_EQ(grid_mask, tree_mask);
  size_t wall_surface = 0, dust_thick = 0, sparse_judged = 0, removed = 0;
  for (size_t i = 0; i < pts.size(); ++i)
  {
    wall_surface += i < 4000 && grid_mask[i] == kNoiseSurface;
    dust_thick += i >= 4000 && i < 5500 && grid_mask[i] == kNoiseThick;
    sparse_judged += i >= 5500 && i < 5650 && (grid_mask[i] == kNoiseThick || grid_mask[i] == kNoiseSurface);
    removed += grid_mask[i] == kNoiseRemoved;
  }
  std::cout << wall_surface << " of 4000 wall points on a surface, " << dust_thick << " of 1500 dust points inside a volume, "
            << sparse_judged << " of 150 sparse points judged, " << removed << " removed" << std::endl;
  EXPECT_GT(wall_surface, 3900u);
  EXPECT_GT(dust_thick, 750u);  // most: the column's rim is thinner
  EXPECT_GT(sparse_judged, 100u);
  EXPECT_GT(removed, 20u);
}
