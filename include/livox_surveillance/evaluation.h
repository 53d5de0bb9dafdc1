// Point-level segmentation metrics and the two baselines the MoG segmenter is compared against.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{

/// Confusion counts of foreground (positive) against ground truth.
struct Confusion
{
  uint64_t tp = 0, fp = 0, fn = 0, tn = 0;

  /// @brief Adds one point: @p predicted and @p truth are true for foreground.
  void add(bool predicted, bool truth)
  {
    if (predicted)
      truth ? ++tp : ++fp;
    else
      truth ? ++fn : ++tn;
  }
  Confusion& operator+=(const Confusion& o)
  {
    tp += o.tp, fp += o.fp, fn += o.fn, tn += o.tn;
    return *this;
  }
  /// @brief tp / (tp + fp); 1 when nothing was predicted (no false alarm was raised).
  double precision() const { return tp + fp ? static_cast<double>(tp) / (tp + fp) : 1.0; }
  /// @brief tp / (tp + fn); 1 when there was no foreground to find.
  double recall() const { return tp + fn ? static_cast<double>(tp) / (tp + fn) : 1.0; }
  /// @brief 2 tp / (2 tp + fp + fn); 1 when there is neither foreground nor prediction.
  double f1() const { return tp + fp + fn ? 2.0 * tp / (2.0 * tp + fp + fn) : 1.0; }
  /// @brief tp / (tp + fp + fn) of the foreground class; 1 when the union is empty.
  double iou() const { return tp + fp + fn ? static_cast<double>(tp) / (tp + fp + fn) : 1.0; }
};

/// Baseline (a): OpenCV's BackgroundSubtractorMOG2 on the frame's range image.
/// MOG2 needs a dense image, but a 100 ms NRCS frame hits ~6 % of the lattice. Empty pixels are
/// presented with the last range measured there (hold-last-value; 0 for never-seen pixels), which
/// is the most favourable dense image one can build without the proposed model: presenting them
/// as 0 or as a constant would make MOG2 learn "empty" as a background mode and flag every
/// return. Ranges are given as CV_32F in units of 5 cm so that MOG2's default variance bounds
/// (varMin 4, varMax 75, varInit 15) mean sigmas of 10 - 43 cm. A point is foreground when its
/// pixel is in MOG2's foreground mask (shadow detection off).
class Mog2Baseline
{
public:
  /// @param history frames of MOG2 history (its learning rate is 1 / history).
  Mog2Baseline(int width, int height, int history = 300, double var_threshold = 16.0);

  /// @brief Labels the points of one frame (1 = foreground) given each point's pixel (-1 = none)
  /// and range, then lets MOG2 learn the frame.
  std::vector<uint8_t> apply(const std::vector<int32_t>& pixel_of_point, const std::vector<float>& range);

private:
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog2_;
  cv::Mat filled_, mask_;
};

/// Baseline (b): a static background, the per-pixel median range of the first N frames; later a
/// point is foreground when it is nearer than that median by more than a margin. Points during
/// the first N frames, and points in pixels never seen then, are labelled background.
class StaticMedianBaseline
{
public:
  StaticMedianBaseline(int width, int height, int frames = 100, double margin = 0.3);

  std::vector<uint8_t> apply(const std::vector<int32_t>& pixel_of_point, const std::vector<float>& range);
  bool ready() const { return seen_ >= frames_; }

private:
  int width_, height_, frames_;
  float margin_;
  int seen_ = 0;
  std::vector<std::pair<int32_t, float>> samples_;
  std::vector<float> median_;
};

}  // namespace livox_surveillance
