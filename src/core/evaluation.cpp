// Baselines for the evaluation: OpenCV MOG2 on hold-last-value range images and a static median.
#include "livox_surveillance/evaluation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

const char* methodName(int method)
{
  static const char* names[kMethodCount] = {"MoG (this package)", "OpenCV MOG2", "static median"};
  return method >= 0 && method < kMethodCount ? names[method] : "?";
}

std::vector<double> evidenceThresholds()
{
  std::vector<double> t;
  for (int i = 0; i <= 30; ++i)
    t.push_back(1e-4 * std::pow(10.0, i * 5.0 / 30));
  return t;
}

SceneScorer::SceneScorer(const SphericalProjection& projection, const Options& options)
  : projection_(projection)
  , options_(options)
  , mog2_(projection.width(), projection.height())
  , median_(projection.width(), projection.height(), options.median_frames, options.median_margin)
  , by_threshold_(options.thresholds.size())
{
}

SceneScorer::Frame SceneScorer::add(double stamp, const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz,
                                    const std::vector<uint8_t>& truth, const std::vector<uint8_t>& labels,
                                    const std::vector<float>& evidence)
{
  if (truth.size() != n || labels.size() != n || (!evidence.empty() && evidence.size() != n))
    throw std::invalid_argument("SceneScorer::add: truth, labels and evidence must have one value per point");
  projectPixels(projection_, data, n, step, xyz, &pixels_, &range_);
  const std::vector<uint8_t> l_mog2 = mog2_.apply(pixels_, range_);
  const std::vector<uint8_t> l_median = median_.apply(pixels_, range_);
  if (frames_ == 0)
    first_stamp_ = stamp;
  Frame f;
  f.index = frames_++;
  f.time = stamp - first_stamp_;
  f.points = n;
  for (size_t i = 0; i < n; ++i)
  {
    if (truth[i] == kTruthUnknown)
      continue;
    f.method[kMethodMog].add(labels[i], truth[i]);
    f.method[kMethodMog2].add(l_mog2[i], truth[i]);
    f.method[kMethodMedian].add(l_median[i], truth[i]);
  }
  if (f.time < options_.warmup)
    return f;
  f.scored = true;
  ++scored_frames_;
  for (int k = 0; k < kMethodCount; ++k)
  {
    total_[k] += f.method[k];
    if (f.method[k].tp + f.method[k].fp + f.method[k].fn > 0)
      f1_over_time_[k].emplace_back(f.time, f.method[k].f1());
  }
  if (!evidence.empty())
    for (size_t i = 0; i < n; ++i)
    {
      if (truth[i] == kTruthUnknown)
        continue;
      const float e = evidence[i];
      for (size_t k = 0; k < options_.thresholds.size(); ++k)
        by_threshold_[k].add(std::isfinite(e) && e < options_.thresholds[k], truth[i]);
    }
  return f;
}

}  // namespace livox_surveillance
