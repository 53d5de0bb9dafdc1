// Scene-file snippets shared by the simulated segmenter tests (test_segmenter_sway, test_segmenter_pores).
#pragma once

#include <cstdio>
#include <string>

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
}  // namespace livox_surveillance_test
