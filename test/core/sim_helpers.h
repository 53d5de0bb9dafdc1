// Helpers shared by the simulated segmenter tests (test_segmenter_sway, test_segmenter_pores): scene-file
// snippets and simulated points as a segmenter frame.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "livox_surveillance/point_buffer.h"
#include "livox_surveillance/simulator.h"

namespace livox_surveillance_test
{
/// @brief YAML of a walking person for a scene's `objects:` list: a cylinder body of @p radius and
/// @p height with a head on top, walking at @p speed m/s from (x0, y0) to (x1, y1) and back from
/// @p start_time s of scene time on.
inline std::string walkerYaml(const std::string& name, double reflectivity, double radius, double height,
                              double head_z, double speed, double start_time, double x0, double y0, double x1,
                              double y1)
{
  char buf[1024];
  std::snprintf(buf, sizeof(buf),
                "  - name: %s\n"
                "    dynamic: true\n"
                "    reflectivity: %g\n"
                "    parts:\n"
                "      - {shape: cylinder, radius: %g, height: %g, offset: [0, 0, %g]}\n"
                "      - {shape: sphere, radius: 0.11, offset: [0, 0, %g], reflectivity: 0.15}\n"
                "    path:\n"
                "      speed: %g\n"
                "      loop: true\n"
                "      start_time: %g\n"
                "      waypoints:\n"
                "        - {position: [%g, %g, 0]}\n"
                "        - {position: [%g, %g, 0]}\n",
                name.c_str(), reflectivity, radius, height, height / 2, head_z, speed, start_time, x0, y0, x1, y1);
  return buf;
}

/// @brief The returns of @p pts (no-return rays dropped) as an x y z float frame in @p frame, and
/// the same points in @p kept, so kept[i] is the truth of the frame's point i.
inline void returnsFrame(const std::vector<livox_surveillance::SimPoint>& pts, livox_surveillance::PointBuffer* frame,
                         std::vector<livox_surveillance::SimPoint>* kept)
{
  using livox_surveillance::kFloat32;
  if (frame->layout.point_step == 0)
  {
    frame->layout.append("x", kFloat32);
    frame->layout.append("y", kFloat32);
    frame->layout.append("z", kFloat32);
  }
  kept->clear();
  frame->data.clear();
  for (const livox_surveillance::SimPoint& p : pts)
  {
    if (p.object < 0)
      continue;  // no-return
    kept->push_back(p);
    const size_t at = frame->data.size();
    frame->data.resize(at + frame->layout.point_step);
    livox_surveillance::writeAt<float>(&frame->data[at], 0, p.x);
    livox_surveillance::writeAt<float>(&frame->data[at], 4, p.y);
    livox_surveillance::writeAt<float>(&frame->data[at], 8, p.z);
  }
}
}  // namespace livox_surveillance_test
