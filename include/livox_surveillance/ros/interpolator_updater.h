// The background interpolator's message-level state, shared by the nodelet and process_bag: object memory, detections, one update.
#pragma once

#include <functional>
#include <string>

#include <Eigen/Geometry>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include "livox_surveillance/InterpolatorStats.h"
#include "livox_surveillance/PixelBoxArray.h"
#include "livox_surveillance/background_interpolation.h"

namespace livox_surveillance
{

/// @brief Lattice pixels (row * width + col) of the foreground points (uint8 label == 1) of a
/// labelled cloud and, when @p ranges is not null, their ranges (m). @return empty when usable, else what is wrong with the message.
std::string foregroundPixels(const sensor_msgs::PointCloud2& labeled, const SphericalProjection& proj,
                             std::vector<int32_t>* pixels, std::vector<float>* ranges = nullptr);

/// @brief A 32FC1 image of the lattice's size as a cv::Mat (copied). @return empty or the problem.
std::string rangeImageFromMsg(const sensor_msgs::Image& msg, const SphericalProjection& proj, cv::Mat* out);

/// @brief Dense cloud (float32 x y z) of every pixel with a return, along the pixel's direction.
sensor_msgs::PointCloud2Ptr rangeImageCloud(const cv::Mat& range, const SphericalProjection& proj,
                                            const std_msgs::Header& header);

/// @brief The removed polygons as LINE_STRIP markers at the object's range (10 m when unknown).
visualization_msgs::MarkerArrayPtr polygonMarkers(const std::vector<ObjectPolygon>& polygons,
                                                  const SphericalProjection& proj, const std_msgs::Header& header);

/// The interpolator's tunables besides the core's InterpolationConfig.
struct InterpolatorSettings
{
  InterpolationConfig config;
  double object_memory = 300.0;     ///< s a pixel stays an object after it was last foreground
  int min_hits = 3;                 ///< foreground frames before a pixel is an object
  double memory_behind_tolerance = 0.5;  ///< m; a model return farther than the object by more: no object
  double detection_timeout = 2.0;   ///< s external detections are kept after their last message
};

/// @brief The interpolator's keys of a pipeline parameter file (flat or nested, as process_bag's
/// --params; other nodelets' keys are ignored): the core's tunables, object_memory, min_hits,
/// detection_timeout and, into @p publish_rate when not null, publish_rate.
/// @throws std::invalid_argument naming the file and the key for a bad value.
InterpolatorSettings loadInterpolatorSettingsYaml(const std::string& path, double* publish_rate = nullptr);

/// Which outputs an update builds (the nodelet: those someone listens to; process_bag: all).
struct InterpolatorWants
{
  bool image = true, cloud = true, polygons = true, stats = true;
};

/// What one update produced.
struct InterpolatorOutputs
{
  InterpolationResult result;  ///< the core's result (image, removed mask, polygons, counts)
  double ms = 0.0;             ///< time of interpolateBackground()
  sensor_msgs::ImagePtr image;                  ///< interpolated/background_image (32FC1), null when not wanted
  sensor_msgs::PointCloud2Ptr cloud;            ///< interpolated/background_cloud
  visualization_msgs::MarkerArrayPtr polygons;  ///< interpolated/polygons
  InterpolatorStatsPtr stats;                   ///< interpolated/stats
};

/// Counts of what addMarkers() could not use.
struct DetectionRefusals
{
  size_t refused = 0;        ///< NaN/Inf, bad size, outside the lattice, behind the sensor
  size_t untransformed = 0;  ///< no transform from their frame into the sensor's
  std::string last;          ///< why the last one was refused / skipped
};

/// Object memory fed by the segmenter's labelled frames, external detections (pixel boxes, 3D cubes)
/// and the update that removes their polygons from the dense background image: the one path from
/// messages to the interpolator's outputs, for the nodelet and the offline tools alike.
class InterpolatorUpdater
{
public:
  /// sensor <- @p frame at @p stamp; false (with @p error) when there is none.
  using TransformLookup =
      std::function<bool(const std::string& frame, const ros::Time& stamp, Eigen::Isometry3d* to_sensor, std::string* error)>;

  explicit InterpolatorUpdater(const LatticeSpec& lattice);

  /// @brief New tunables. @return empty when taken, else why they were refused (nothing changed).
  std::string configure(const InterpolatorSettings& settings);
  const InterpolatorSettings& settings() const { return settings_; }
  const SphericalProjection& projection() const { return projection_; }
  /// @brief Frame of the latest labelled frame (the sensor's; "livox" before the first).
  const std::string& frameId() const { return frame_id_; }

  /// @brief Feeds the foreground of a labelled frame into the object memory.
  /// @return empty when used, else what is wrong with the message (nothing changed).
  std::string addLabeled(const sensor_msgs::PointCloud2& labeled);
  /// @brief Paints pixel boxes. @return the number refused (@p why: the last reason).
  size_t addBoxes(const PixelBoxArray& boxes, std::string* why);
  /// @brief Paints CUBE markers: those in another frame than frameId() are brought into it with
  /// @p lookup (looked up once per frame of the message); without a transform they are skipped.
  DetectionRefusals addMarkers(const visualization_msgs::MarkerArray& markers, const TransformLookup& lookup);

  /// @brief Removes the remembered objects and live detections from @p background (the segmenter's
  /// dense model, 32FC1 of the lattice's size) and builds the outputs asked for.
  /// @return empty when done, else what is wrong with the image (no outputs).
  std::string update(const sensor_msgs::Image& background, const InterpolatorWants& wants, InterpolatorOutputs* out);

private:
  void startDetections();

  SphericalProjection projection_;
  InterpolatorSettings settings_;
  ObjectMemory memory_;
  cv::Mat detections_;  // CV_8UC1, painted external detections
  double detections_time_ = -1e300;
  double last_time_ = 0.0;  // s, stamp of the latest labelled frame
  std::string frame_id_ = "livox";
};

}  // namespace livox_surveillance
