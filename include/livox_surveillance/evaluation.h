// Point-level segmentation metrics and the two baselines the MoG segmenter is compared against.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

#include "livox_surveillance/point_buffer.h"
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

/// Ground-truth value of a point whose truth is not known (left out of every score).
constexpr uint8_t kTruthUnknown = 2;

/// The methods an evaluation compares, in table order.
enum EvalMethod
{
  kMethodMog = 0,     ///< this package's labels
  kMethodMog2 = 1,    ///< baseline (a), Mog2Baseline
  kMethodMedian = 2,  ///< baseline (b), StaticMedianBaseline
  kMethodCount = 3
};
/// @brief "MoG (this package)", "OpenCV MOG2", "static median".
const char* methodName(int method);

/// @brief Evidence thresholds of the precision-recall sweep: 31 log-spaced values from 1e-4 to
/// 10 /m, around the default 0.1 /m.
std::vector<double> evidenceThresholds();

/// Scores one scene (one recording) frame by frame: the package's labels against ground truth,
/// both baselines run on the same frames (they see every frame, the scores count after the
/// warm-up), and the labels the evidence alone would give at each threshold (before refinement).
class SceneScorer
{
public:
  struct Options
  {
    double warmup = 10.0;    ///< s after the first frame before frames count
    int median_frames = 100; ///< frames the static median learns from
    double median_margin = 0.3;  ///< m nearer than the median: foreground
    std::vector<double> thresholds = evidenceThresholds();
  };
  /// One frame's scores.
  struct Frame
  {
    size_t index = 0;
    double time = 0.0;  ///< s since the first frame
    size_t points = 0;
    Confusion method[kMethodCount];
    bool scored = false;  ///< after the warm-up: counted in the totals
  };

  SceneScorer(const SphericalProjection& projection, const Options& options);

  /// @brief Scores one frame of @p n points packed in @p data (float32 x, y, z at @p xyz, @p step
  /// bytes apart), stamped @p stamp (s): @p truth per point (0, 1 or kTruthUnknown), @p labels
  /// the package's per point (1 foreground), @p evidence per point (f_bg; NaN: not judged; empty:
  /// no sweep for this frame).
  Frame add(double stamp, const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz,
            const std::vector<uint8_t>& truth, const std::vector<uint8_t>& labels, const std::vector<float>& evidence);

  /// @brief Totals over the scored frames.
  const Confusion& total(int method) const { return total_[method]; }
  /// @brief Per threshold of Options::thresholds: the evidence-only labels over the scored frames.
  const std::vector<Confusion>& byThreshold() const { return by_threshold_; }
  /// @brief (time, F1) of each scored frame with foreground or predictions.
  const std::vector<std::pair<double, double>>& f1OverTime(int method) const { return f1_over_time_[method]; }
  size_t frames() const { return frames_; }
  size_t scoredFrames() const { return scored_frames_; }
  const Options& options() const { return options_; }

private:
  const SphericalProjection& projection_;
  Options options_;
  Mog2Baseline mog2_;
  StaticMedianBaseline median_;
  Confusion total_[kMethodCount];
  std::vector<Confusion> by_threshold_;
  std::vector<std::pair<double, double>> f1_over_time_[kMethodCount];
  size_t frames_ = 0, scored_frames_ = 0;
  double first_stamp_ = 0.0;
  std::vector<int32_t> pixels_;
  std::vector<float> range_;
};

}  // namespace livox_surveillance
