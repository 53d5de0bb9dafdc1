// Internal to the core (not installed): the simulator's counter-based random stream, shared by
// simulator.cpp and sim_weather.cpp so both draw from one definition.
#pragma once

#include <cstdint>

namespace livox_surveillance
{
namespace sim_random
{
/// SplitMix64 (by hand: four lines; no library offers the counter-based form, where point i's
/// random numbers depend only on (seed, i), which the bit-identical simulator output rests on).
inline uint64_t mix(uint64_t z)
{
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// The top 53 bits of @p state as a double in (0, 1).
inline double unitInterval(uint64_t state)
{
  return (static_cast<double>(state >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}
}  // namespace sim_random
}  // namespace livox_surveillance
