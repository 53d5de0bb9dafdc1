// Job 3: objects removed from a background range image as polygons, the holes filled from the surroundings.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{

/// How the holes left by removed objects are filled.
enum class FillMethod
{
  kBorderVote,   ///< default (ours): rays from the hole border in 8 directions, vote between surfaces, planes kept
  kBinningMode,  ///< the source paper's binning-based mode interpolation, raster scan
  kBoundingBox,  ///< baseline: the objects' bounding boxes removed, filled linearly from the box border
  kBoundingBoxBinning,  ///< the paper's comparison: bounding boxes removed, filled by binning_mode
  kTelea,        ///< baseline: cv::inpaint INPAINT_TELEA on the range image
  kNs,           ///< baseline: cv::inpaint INPAINT_NS on the range image
  kNearest       ///< baseline: nearest valid (non-removed) pixel, by cv::distanceTransform labels
};

/// @brief Name of a method as the tools and parameters spell it ("border_vote", "binning_mode", ...).
std::string fillMethodName(FillMethod m);
/// @brief Parses a method name. @throws std::invalid_argument naming the known ones.
FillMethod parseFillMethod(const std::string& name);
/// @brief All methods, default first.
std::vector<FillMethod> allFillMethods();

/// Tunables of the interpolation (all run-time reconfigurable).
struct InterpolationConfig
{
  FillMethod method = FillMethod::kBorderVote;
  int min_area = 4;           ///< px: object contours enclosing fewer pixels are noise and dropped
  int margin = 2;             ///< px: kept polygons are dilated by this so the object's rim goes too
  double epsilon = 1.0;       ///< px: approxPolyDP tolerance of the polygons
  double inpaint_radius = 3;  ///< px: cv::inpaint neighbourhood (TELEA, NS)
  // border_vote only:
  double surface_tolerance = 0.05;  ///< relative inverse-range gap that separates two surfaces in the vote
  double object_tolerance = 1.0;    ///< m: a fill may not lie nearer than the removed pixel's value minus this
  bool extrapolate = true;          ///< follow each border surface's slope inwards (planes seen at an angle)
  bool behind_object = true;        ///< reject candidate surfaces nearer than the removed object

  /// @brief Empty when usable, else a message naming the bad value.
  std::string validate() const;
};

/// @brief Names of the tunables (YAML keys of --params, ~params of the nodelet).
std::vector<std::string> interpolationParamNames();
/// @brief Sets tunable @p key from text (method name, number, true/false).
/// @throws std::invalid_argument naming the key for an unknown key or a bad value.
void setInterpolationParam(InterpolationConfig* config, const std::string& key, const std::string& value);
/// @brief Reads a flat (or nested) YAML map of interpolationParamNames() and optionally `sensor`
/// (a lattice preset name, returned in @p sensor when not null). An unknown key, a bad value or an
/// invalid result throws std::invalid_argument naming the file and the key.
InterpolationConfig loadInterpolationYaml(const std::string& path, std::string* sensor = nullptr);

/// The largest range image loadRangeImage() reads: validateInterpolationInput()'s side and
/// validateLattice()'s pixel count.
constexpr uint32_t kMaxRangeImageSide = 16384;
constexpr uint64_t kMaxRangeImagePixels = 50000000;

/// @brief Reads a range image file: a single-channel 32-bit float TIFF, metres, NaN = no return
/// (what cv::imwrite writes for CV_32FC1). The header is checked (TIFF, one float sample, at most
/// kMaxRangeImageSide per side and kMaxRangeImagePixels in all) before any pixel is allocated.
/// @throws std::runtime_error naming @p path and the problem.
cv::Mat loadRangeImage(const std::string& path);

/// One removed object.
struct ObjectPolygon
{
  std::vector<cv::Point> points;  ///< approxPolyDP vertices (lattice pixels, before the margin)
  cv::Rect box;                   ///< bounding box of the removed (dilated) region
  int area = 0;                   ///< px of the object's contour (cv::contourArea, at least 1)
  float range = 0.f;              ///< m: the object's range (10th percentile of the input under it), NaN if none
};

/// What interpolateBackground() produced.
struct InterpolationResult
{
  cv::Mat image;    ///< CV_32FC1, m: the input with the removed region filled (NaN = no return)
  cv::Mat removed;  ///< CV_8UC1: 255 where a pixel was removed (inside a kept, dilated polygon or box)
  std::vector<ObjectPolygon> polygons;
  size_t removed_pixels = 0;    ///< pixels of the removed region
  size_t filled_pixels = 0;     ///< removed pixels that got a return
  size_t no_return_pixels = 0;  ///< removed pixels left as no return (the surroundings said so, or nothing to fill from)
  size_t dropped_contours = 0;  ///< contours below min_area
  std::vector<std::string> warnings;  ///< nothing to fill from, input problems that left the output unchanged
};

/// @brief Checks a range image (CV_32FC1, non-empty) and a mask (CV_8UC1 of the same size).
/// @return empty when usable, else a message naming the input and the problem.
std::string validateInterpolationInput(const cv::Mat& range, const cv::Mat& object_mask);

/// @brief Object mask -> contours (cv::findContours) -> polygons (cv::approxPolyDP), contours
/// under min_area dropped, each kept polygon filled (cv::fillPoly) and dilated by margin (cv::dilate)
/// into @p removed (CV_8UC1, 255 = removed). The object's range is read from @p range under its mask.
std::vector<ObjectPolygon> objectPolygons(const cv::Mat& range, const cv::Mat& object_mask,
                                          const InterpolationConfig& config, cv::Mat* removed,
                                          size_t* dropped = nullptr);

/// @brief Removes the objects of @p object_mask (nonzero = object) from @p range and fills the
/// holes with config.method. Every pixel outside the removed region is bit-identical to the input.
/// Bad input (see validateInterpolationInput) or a removed region covering the whole image (nothing
/// to fill from) leaves the image unchanged and adds a warning. @p proj gives the pixels' directions
/// (border_vote follows planes in 3D); its size must match the image.
/// @throws std::invalid_argument for an invalid configuration or a projection of another size.
InterpolationResult interpolateBackground(const cv::Mat& range, const cv::Mat& object_mask,
                                          const SphericalProjection& proj, const InterpolationConfig& config);
/// @brief The same into @p out, whose image and removed buffers are overwritten in place when their
/// size and type fit (no lattice-sized allocation per call: for callers that run it again and
/// again, such as the nodelet and the benchmark). Do not pass a result whose image is shared.
void interpolateBackground(const cv::Mat& range, const cv::Mat& object_mask, const SphericalProjection& proj,
                           const InterpolationConfig& config, InterpolationResult* out);

/// @brief Fills the pixels of @p removed (nonzero) in @p image in place with @p method; the other
/// pixels are read only. @p object_range is per removed pixel (CV_32FC1, the object's range, NaN
/// when unknown); may be empty. Low-level entry point for benchmarks and tests.
void fillHoles(cv::Mat* image, const cv::Mat& removed, const cv::Mat& object_range, const SphericalProjection& proj,
               const InterpolationConfig& config);

/// @brief A lattice for an image a user brings: the preset of that size if one exists (avia, ...),
/// else a lattice of the image's size at ~8.5 px/deg centred on the optical axis.
LatticeSpec latticeForImage(int width, int height);

// --- Detections -------------------------------------------------------------------------------

/// An external detection as a box in lattice pixels.
struct LatticeBox
{
  double x = 0, y = 0, width = 0, height = 0;  ///< top-left corner and size, px (may be fractional)
};

/// @brief Paints @p box into @p mask (255), clipped to the lattice.
/// @return empty when painted, else why it was refused (NaN/Inf, non-positive size, wholly outside).
std::string paintPixelBox(const LatticeBox& box, cv::Mat* mask);

/// @brief Paints a 3D box (sensor frame: centre, full size, orientation as a unit quaternion w x y z)
/// projected into the lattice: the pixel rectangle spanned by its 8 corners' directions, clipped.
/// @return empty when painted, else why it was refused (NaN/Inf, non-positive size, behind the
/// sensor or wholly outside the field of view).
std::string paintBox3d(const SphericalProjection& proj, const double center[3], const double size[3],
                       const double quaternion_wxyz[4], cv::Mat* mask);

// --- Metrics ----------------------------------------------------------------------------------

/// Fill quality on a region against a truth image.
struct FillScore
{
  size_t pixels = 0;          ///< pixels of the region
  size_t both_return = 0;     ///< pixels where fill and truth both have a return (MAE, RMSE, PSNR, within_5cm)
  double mae = 0.0;           ///< m
  double rmse = 0.0;          ///< m
  double psnr = 0.0;          ///< dB, 20 log10(peak / rmse); peak = the truth's largest finite range in the whole image
  double peak = 0.0;          ///< m
  double ssim = 0.0;          ///< mean SSIM (Gaussian 11x11, sigma 1.5, L = peak; no return as 0 m) over the region
  double within_5cm = 0.0;    ///< share of both_return pixels with |error| <= 5 cm
  double return_agreement = 0.0;  ///< share of region pixels where fill and truth agree on return / no return
};

/// @brief Scores @p filled against @p truth on the pixels of @p region (nonzero).
/// @throws std::invalid_argument when the images are not CV_32FC1 / CV_8UC1 of one size.
FillScore scoreFill(const cv::Mat& filled, const cv::Mat& truth, const cv::Mat& region);

// --- Object memory ----------------------------------------------------------------------------

/// Per-pixel memory of where objects were: fed by the foreground pixels of every frame, a pixel
/// stays an object for `memory` seconds after it was last foreground, so a car that parked and
/// was absorbed into the background model is still removed. A pixel counts its foreground hits
/// (restarted when it was not foreground for `memory` s), so that a single false-foreground point
/// can be told from an object that was there frame after frame, and keeps the range of its latest
/// foreground hit: when the background model shows a surface clearly behind that range, the model
/// has seen the background again where the object was (a walker's or a car's trail, an object
/// that left and was unlearnt), so there is nothing of the object left in the model to remove.
class ObjectMemory
{
public:
  /// @throws std::invalid_argument for a non-positive size.
  ObjectMemory(int width, int height);

  /// @brief Seconds after which a pixel's hits restart (the mask's memory; default 300 s).
  void setMemory(double seconds) { memory_ = seconds; }
  double memory() const { return memory_; }

  /// @brief Marks pixels (row * width + col) as object at time @p t (s); out-of-range indices are
  /// skipped and counted. A time before the last one (bag loop) restarts the memory.
  /// @return the number of indices skipped (all of them for a NaN/Inf time).
  size_t add(const std::vector<int32_t>& pixels, double t);
  /// @brief As add(pixels, t), with the range (m) of each foreground point (same size as
  /// @p pixels, else std::invalid_argument): the pixel keeps the nearest range of its latest frame.
  /// A NaN/Inf/non-positive range leaves the pixel's object range unknown (removed as before).
  size_t add(const std::vector<int32_t>& pixels, const std::vector<float>& ranges, double t);

  /// @brief 255 where an object was seen at least @p min_hits times and last within memory()
  /// s before @p now, else 0 (CV_8UC1).
  cv::Mat mask(double now, int min_hits = 1) const;
  /// @brief As mask(now, min_hits), but a pixel whose @p model (CV_32FC1 of the memory's size: the
  /// background model the objects are removed from; NaN or <= 0 = no return) shows a return
  /// farther than the pixel's latest object range by more than @p behind_tolerance (m) is not an
  /// object any more: the model has the background behind it. Pixels without a known object range
  /// or without a model return stay as in mask(now, min_hits).
  /// @throws std::invalid_argument for a model of another type or size, or a negative / NaN tolerance.
  cv::Mat mask(double now, int min_hits, const cv::Mat& model, double behind_tolerance) const;
  /// @brief Range (m) of the pixel's latest foreground hit; NaN when unknown.
  float objectRange(int pixel) const { return range_[pixel]; }
  /// @brief Forgets everything.
  void reset();
  int width() const { return width_; }
  int height() const { return height_; }

private:
  size_t addImpl(const std::vector<int32_t>& pixels, const float* ranges, double t);

  int width_, height_;
  double memory_ = 300.0;
  double last_t_ = -1e300;
  std::vector<double> last_seen_;  // s, -inf when never
  std::vector<uint16_t> hits_;
  std::vector<float> range_;       // m, nearest range of the latest foreground frame; NaN when unknown
};

}  // namespace livox_surveillance
