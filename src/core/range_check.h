// Internal to the core (not installed): the closed-range check the configs' validate() share
// (background model, noise filter, simulator weather), so one definition says what "bad" means.
#pragma once

#include <cmath>

namespace livox_surveillance
{
namespace validation
{
/// @brief True when @p v is not finite or lies outside [@p lo, @p hi].
inline bool outOfRange(double v, double lo, double hi) { return !std::isfinite(v) || v < lo || v > hi; }
}  // namespace validation
}  // namespace livox_surveillance
