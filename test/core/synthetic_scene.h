// Tiny ray-cast scene for segmenter tests: a wall, a ground plane and moving boxes, with ground truth.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "livox_surveillance/point_buffer.h"
#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance_test
{
using namespace livox_surveillance;

/// An axis-aligned box (a pedestrian, a car) with ground-truth foreground label.
struct Box
{
  Eigen::Vector3f lo, hi;
};

/// Frames of random directions over a lattice's field of view (an NRCS frame covers the field of
/// view irregularly; uniform random directions are the simplest stand-in), cast against a wall at
/// x = wall_x, the ground at z = ground_z and the boxes, with Gaussian range noise.
class SyntheticScene
{
public:
  SyntheticScene(const LatticeSpec& lattice, unsigned seed = 7) : lattice_(lattice), rng_(seed) {}

  float wall_x = 12.f;
  float ground_z = -1.5f;
  float noise = 0.02f;

  /// @brief One frame of @p n points: layout x y z intensity gt_label (uint8).
  PointBuffer frame(size_t n, const std::vector<Box>& boxes)
  {
    PointBuffer b;
    b.layout.append("x", kFloat32);
    b.layout.append("y", kFloat32);
    b.layout.append("z", kFloat32);
    b.layout.append("intensity", kFloat32);
    b.layout.append("gt_label", kUint8);
    b.data.resize(n * b.layout.point_step);
    std::uniform_real_distribution<double> az(lattice_.azimuth_min + 1e-6, lattice_.azimuth_max - 1e-6);
    std::uniform_real_distribution<double> el(lattice_.elevation_min + 1e-6, lattice_.elevation_max - 1e-6);
    std::normal_distribution<float> nz(0.f, noise);
    for (size_t i = 0; i < n; ++i)
    {
      const double a = az(rng_), e = el(rng_);
      const Eigen::Vector3f dir(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      float t = dir.x() > 1e-6f ? wall_x / dir.x() : 1e9f;
      if (dir.z() < -1e-6f)
        t = std::min(t, ground_z / dir.z());
      uint8_t label = 0;
      for (const Box& box : boxes)
      {
        const float tb = hit(box, dir);
        if (tb > 0.f && tb < t)
        {
          t = tb;
          label = 1;
        }
      }
      const float r = t + nz(rng_);
      uint8_t* p = b.point(i);
      writeAt<float>(p, 0, dir.x() * r);
      writeAt<float>(p, 4, dir.y() * r);
      writeAt<float>(p, 8, dir.z() * r);
      writeAt<float>(p, 12, 10.f);
      p[16] = label;
    }
    return b;
  }

  /// @brief A pedestrian-sized box standing on the ground at (x, y).
  Box pedestrian(float x, float y) const
  {
    return Box{Eigen::Vector3f(x - 0.25f, y - 0.25f, ground_z), Eigen::Vector3f(x + 0.25f, y + 0.25f, ground_z + 1.8f)};
  }

private:
  static float hit(const Box& b, const Eigen::Vector3f& d)
  {
    float t0 = 0.f, t1 = 1e9f;
    for (int k = 0; k < 3; ++k)
    {
      if (std::fabs(d[k]) < 1e-9f)
      {
        if (0.f < b.lo[k] || 0.f > b.hi[k])
          return -1.f;
        continue;
      }
      float a = b.lo[k] / d[k], c = b.hi[k] / d[k];
      if (a > c)
        std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
    }
    return t0 <= t1 && t0 > 0.f ? t0 : -1.f;
  }

  LatticeSpec lattice_;
  std::mt19937 rng_;
};

}  // namespace livox_surveillance_test
