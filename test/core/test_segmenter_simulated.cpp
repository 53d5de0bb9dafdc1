// The segmenter on the simulator's scenes: on the courtyard the stopping pedestrian is absorbed
// after absorb_time and the surface behind it is background again within 1 s of its leaving; on
// the held-out street scene the default parameters find the traffic and the pedestrians.
#include <set>

#include <gtest/gtest.h>

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/simulator.h"

using namespace livox_surveillance;

namespace
{
/// The returns of @p pts as an x y z frame, with their ground-truth label and instance.
void toFrame(const std::vector<SimPoint>& pts, PointBuffer* frame, std::vector<uint8_t>* label,
             std::vector<uint16_t>* inst)
{
  if (frame->layout.fields.empty())
  {
    frame->layout.append("x", kFloat32);
    frame->layout.append("y", kFloat32);
    frame->layout.append("z", kFloat32);
  }
  frame->data.clear();
  label->clear();
  inst->clear();
  for (const SimPoint& p : pts)
  {
    if (p.x == 0.f && p.y == 0.f && p.z == 0.f)
      continue;  // no-return
    const size_t at = frame->data.size();
    frame->data.resize(at + frame->layout.point_step);
    writeAt<float>(&frame->data[at], 0, p.x);
    writeAt<float>(&frame->data[at], 4, p.y);
    writeAt<float>(&frame->data[at], 8, p.z);
    label->push_back(p.label);
    inst->push_back(p.instance);
  }
}
}  // namespace

TEST(SegmenterOnSimulatedCourtyard, StoppingPedestrianIsAbsorbedAndTheSurfaceBehindRestored)
{
  const Scene scene = loadScene(std::string(LIVOX_PACKAGE_DIR) + "/scenes/courtyard.yaml");
  int stopper = -1;
  for (size_t k = 0; k < scene.objects.size(); ++k)
    if (scene.objects[k].name == "ped_stopper")
      stopper = static_cast<int>(k);
  ASSERT_GE(stopper, 0) << "courtyard.yaml has no ped_stopper";
  const int instance = scene.objects[stopper].instance;
  const Simulator sim(scene, ScanSource::fromModel(RosetteModel::avia()), SimulatorOptions());

  // When does it stand still (the long pause), and when does it walk on?
  double stop_begin = -1.0, stop_end = -1.0;
  for (double t = 0.0; t < 60.0 && stop_end < 0.0; t += 0.05)
  {
    const bool moving = sim.poses(t)[stopper].moving;
    if (!moving && stop_begin < 0.0 && t > 1.0)
      stop_begin = t;
    else if (moving && stop_begin > 0.0 && t - stop_begin > 5.0)
      stop_end = t;
    else if (moving && stop_begin > 0.0)
      stop_begin = -1.0;  // a short halt, not the long pause
  }
  ASSERT_GT(stop_begin, 0.0);
  ASSERT_GT(stop_end, stop_begin + 10.0) << "expected a pause of over 10 s";

  SegmenterConfig cfg;
  cfg.model.absorb_time = 8.0;
  const LatticeSpec lattice = latticePreset("avia");
  BackgroundSegmenter seg(lattice, cfg);
  const SphericalProjection proj(lattice);
  PointBuffer frame;
  std::vector<SimPoint> pts;
  std::vector<uint8_t> label;
  std::vector<uint16_t> inst;
  std::set<int> stopper_pixels;  // where the standing pedestrian was seen
  double recall_before = -1.0, recall_after = -1.0;
  size_t behind = 0, behind_bg = 0;
  const uint64_t per_frame = sim.firstIndexAt(100000000);
  for (int f = 0; f * 0.1 < stop_end + 2.0; ++f)
  {
    const double t = f * 0.1;
    sim.simulate(f * per_frame, per_frame, &pts);
    toFrame(pts, &frame, &label, &inst);
    const SegmentationResult r = seg.segment(frame, static_cast<int64_t>(f) * 100000000, "livox_frame");
    size_t mine = 0, mine_fg = 0;
    for (size_t i = 0; i < frame.size(); ++i)
    {
      int c, row;
      const uint8_t* p = frame.point(i);
      if (!proj.pointToPixel(readAt<float>(p, 0), readAt<float>(p, 4), readAt<float>(p, 8), &c, &row))
        continue;
      const int pixel = row * lattice.width + c;
      if (inst[i] == instance)
      {
        ++mine;
        mine_fg += r.labels[i];
        if (t > stop_begin + 1.0 && t < stop_end)
          stopper_pixels.insert(pixel);
      }
      else if (label[i] == 0 && t > stop_end + 1.0 && stopper_pixels.count(pixel))
      {
        ++behind;
        behind_bg += r.labels[i] == kBackground;
      }
    }
    const double recall = mine ? static_cast<double>(mine_fg) / mine : -1.0;
    if (std::fabs(t - (stop_begin + cfg.model.absorb_time - 2.0)) < 0.05)
      recall_before = recall;
    if (std::fabs(t - (stop_begin + cfg.model.absorb_time + 2.0)) < 0.05)
      recall_after = recall;
  }
  std::cout << "stop " << stop_begin << " .. " << stop_end << " s; foreground share of the stopper 2 s before "
            << "absorb_time " << recall_before << ", 2 s after " << recall_after << "; surface behind 1-2 s after "
            << "leaving: " << behind_bg << " of " << behind << " points background" << std::endl;
  EXPECT_GT(recall_before, 0.8) << "absorbed too early";
  EXPECT_LT(recall_after, 0.2) << "not absorbed after absorb_time";
  ASSERT_GT(behind, 50u);
  EXPECT_GT(static_cast<double>(behind_bg) / behind, 0.95) << "the surface behind was not restored within 1 s";
}

// street.yaml was written after the defaults were chosen and never used to choose them.
TEST(SegmenterOnSimulatedStreet, HeldOutSceneIsSegmentedWellWithTheDefaults)
{
  const Scene scene = loadScene(std::string(LIVOX_PACKAGE_DIR) + "/scenes/street.yaml");
  const Simulator sim(scene, ScanSource::fromModel(RosetteModel::avia()), SimulatorOptions());
  BackgroundSegmenter seg(latticePreset("avia"), SegmenterConfig());
  PointBuffer frame;
  std::vector<SimPoint> pts;
  std::vector<uint8_t> label;
  std::vector<uint16_t> inst;
  size_t tp = 0, fp = 0, fn = 0;
  std::set<int> seen, found;  // instances with points in view, and with points labelled foreground
  const uint64_t per_frame = sim.firstIndexAt(100000000);
  for (int f = 0; f < 300; ++f)  // 30 s; scored after the 10 s warm-up
  {
    sim.simulate(f * per_frame, per_frame, &pts);
    toFrame(pts, &frame, &label, &inst);
    const SegmentationResult r = seg.segment(frame, static_cast<int64_t>(f) * 100000000, "livox_frame");
    ASSERT_EQ(r.status, SegmentationResult::kOk) << r.message;
    if (f < 100)
      continue;
    for (size_t i = 0; i < frame.size(); ++i)
    {
      tp += r.labels[i] && label[i];
      fp += r.labels[i] && !label[i];
      fn += !r.labels[i] && label[i];
      if (label[i])
        seen.insert(inst[i]);
      if (r.labels[i] && label[i])
        found.insert(inst[i]);
    }
  }
  const double precision = tp / double(tp + fp), recall = tp / double(tp + fn);
  const double f1 = 2 * precision * recall / (precision + recall);
  EXPECT_GE(f1, 0.95) << "precision " << precision << " recall " << recall;
  EXPECT_EQ(seen.size(), static_cast<size_t>(scene.dynamicCount())) << "every object crosses the view in 10 - 30 s";
  EXPECT_EQ(found, seen) << "every object in view is found";
}
