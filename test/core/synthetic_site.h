// A synthetic survey of a small site for the registration tests: floor, two walls, two boxes.
#pragma once

#include <random>

#include <Eigen/Geometry>

#include "livox_surveillance/registration.h"

namespace livox_surveillance_test
{

/// @brief @p n points sampled at random (seed @p seed) on a 20 x 20 m floor, two 4 m walls and two
/// boxes, moved by @p t: every direction is constrained, as a registration needs.
inline livox_surveillance::Cloud site(size_t n, unsigned seed, const Eigen::Isometry3d& t)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  livox_surveillance::Cloud c;
  while (c.size() < n)
  {
    Eigen::Vector3d p;
    const double s = unit(rng), q = unit(rng);
    switch (c.size() % 6)
    {
      case 0: p = {20 * s - 10, 20 * q - 10, 0}; break;
      case 1: p = {10, 20 * s - 10, 4 * q}; break;
      case 2: p = {20 * s - 10, 10, 4 * q}; break;
      case 3: p = {2 + 2 * s, -3, 2 * q}; break;
      case 4: p = {2, -3 + 2 * s, 2 * q}; break;
      default: p = {-4 + 2 * s, 3 + 2 * q, 1.5}; break;
    }
    p = t * p;
    c.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  return c;
}

}  // namespace livox_surveillance_test
