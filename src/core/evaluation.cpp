// Baselines for the evaluation: OpenCV MOG2 on hold-last-value range images and a static median.
#include "livox_surveillance/evaluation.h"

#include <algorithm>
#include <cmath>

namespace livox_surveillance
{

Mog2Baseline::Mog2Baseline(int width, int height, int history, double var_threshold)
  : mog2_(cv::createBackgroundSubtractorMOG2(history, var_threshold, false))
  , filled_(height, width, CV_32FC1, cv::Scalar(0.f))
{
}

std::vector<uint8_t> Mog2Baseline::apply(const std::vector<int32_t>& pixel_of_point, const std::vector<float>& range)
{
  constexpr float kUnitsPerMetre = 20.f;  // 5 cm units, see the class comment
  float* img = filled_.ptr<float>();
  for (size_t i = 0; i < pixel_of_point.size(); ++i)
    if (pixel_of_point[i] >= 0)
      img[pixel_of_point[i]] = range[i] * kUnitsPerMetre;
  mog2_->apply(filled_, mask_);
  std::vector<uint8_t> labels(pixel_of_point.size(), 0);
  const uint8_t* m = mask_.ptr<uint8_t>();
  for (size_t i = 0; i < pixel_of_point.size(); ++i)
    if (pixel_of_point[i] >= 0)
      labels[i] = m[pixel_of_point[i]] > 0 ? 1 : 0;
  return labels;
}

StaticMedianBaseline::StaticMedianBaseline(int width, int height, int frames, double margin)
  : width_(width), height_(height), frames_(frames), margin_(static_cast<float>(margin))
{
}

std::vector<uint8_t> StaticMedianBaseline::apply(const std::vector<int32_t>& pixel_of_point,
                                                 const std::vector<float>& range)
{
  std::vector<uint8_t> labels(pixel_of_point.size(), 0);
  if (seen_ < frames_)
  {
    for (size_t i = 0; i < pixel_of_point.size(); ++i)
      if (pixel_of_point[i] >= 0)
        samples_.emplace_back(pixel_of_point[i], range[i]);
    if (++seen_ == frames_)
    {
      median_.assign(static_cast<size_t>(width_) * height_, std::numeric_limits<float>::quiet_NaN());
      std::sort(samples_.begin(), samples_.end());
      for (size_t b = 0; b < samples_.size();)
      {
        size_t e = b;
        while (e < samples_.size() && samples_[e].first == samples_[b].first)
          ++e;
        median_[samples_[b].first] = samples_[b + (e - b) / 2].second;
        b = e;
      }
      samples_.clear();
      samples_.shrink_to_fit();
    }
    return labels;
  }
  for (size_t i = 0; i < pixel_of_point.size(); ++i)
  {
    const int32_t p = pixel_of_point[i];
    if (p >= 0 && std::isfinite(median_[p]))
      labels[i] = range[i] < median_[p] - margin_ ? 1 : 0;
  }
  return labels;
}

}  // namespace livox_surveillance
