// Scores the interpolator's outputs that process_bag wrote against the simulator's true object-free background.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "livox_surveillance/background_interpolation.h"

namespace livox_surveillance
{

/// One bag's interpolation scores, pooled over its updates.
struct InterpolatedBagScore
{
  std::string name;         ///< the bag's name
  size_t updates = 0;       ///< updates scored (interpolated/background_image with its removed region)
  size_t skipped = 0;       ///< updates without a matching removed region or of another size than the truth
  FillScore interpolated;   ///< interpolated/background_image on the removed regions
  FillScore model;          ///< the segmenter's own model (background_image) on the same regions: no fill
  std::string missing;      ///< why the bag cannot be scored (no truth, no interpolator output), else empty
};

/// @brief Reads interpolated/background_image, interpolated/removed and background_image (as
/// process_bag writes them) and the simulator's true object-free background @p truth_topic
/// (simulate_bag's /livox/background_range_image, copied by process_bag) from @p bag_path and
/// scores every update with scoreFill() on its removed region. Pooled over the updates: MAE,
/// RMSE, within 5 cm by pixels where both have a return; SSIM and return agreement by region
/// pixels; PSNR from the pooled RMSE with peak = the truth's largest range.
/// @throws std::runtime_error when the bag cannot be read.
InterpolatedBagScore scoreInterpolatedBag(const std::string& bag_path,
                                          const std::string& truth_topic = "/livox/background_range_image");

/// @brief scoreInterpolatedBag() of every bag (one bag = one scene).
std::vector<InterpolatedBagScore> scoreInterpolatedBags(const std::vector<std::string>& bag_paths);

/// @brief Prints the per-scene table of @p scores (bags that cannot be scored say why).
void printInterpolatedScores(const std::vector<InterpolatedBagScore>& scores, std::ostream& out);

}  // namespace livox_surveillance
