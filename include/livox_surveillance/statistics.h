// Order statistics for the benchmarks and the pipeline monitor.
#pragma once

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace livox_surveillance
{

/// @brief The q-quantile (q in [0, 1]) of @p values by rank: the element at index floor(q n) of
/// the sorted values (the last one for q = 1); 0 when there are none. quantile(v, 0.5) is the
/// median (the upper one for an even count).
inline double quantile(std::vector<double> values, double q)
{
  if (values.empty())
    return 0.0;
  const size_t k = std::min(values.size() - 1, static_cast<size_t>(q * values.size()));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

/// @brief quantile(values, 0.5).
inline double median(std::vector<double> values)
{
  return quantile(std::move(values), 0.5);
}

}  // namespace livox_surveillance
