// Cuts a continuous stream of timed lidar points into fixed windows by each point's own time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "livox_surveillance/point_buffer.h"

namespace livox_surveillance
{

/// Name of the field every frame carries: FLOAT32 seconds since the frame's stamp.
constexpr const char* kFrameTimeField = "frame_time";

/// How the absolute time of each input point is obtained.
struct PointTimeSpec
{
  enum Kind
  {
    kStamp,          ///< no per-point time: every point has the message stamp
    kUint32Ns,       ///< UINT32 nanoseconds after base_ns (Livox CustomPoint::offset_time, Ouster "t")
    kFloat32Sec,     ///< FLOAT32 seconds after base_ns (Velodyne/Hesai "time", our "frame_time")
    kFloat64Sec,     ///< FLOAT64 seconds after base_ns
    kFloat64AbsSec,  ///< FLOAT64 absolute seconds since the epoch
    kFloat64AbsNs    ///< FLOAT64 absolute nanoseconds since the epoch (livox_ros_driver2 "timestamp")
  };
  Kind kind = kStamp;
  uint32_t offset = 0;   ///< byte offset of the time field in the point
  int64_t base_ns = 0;   ///< message stamp (or CustomMsg timebase), ns since the epoch

  /// @brief Absolute time of a point in ns since the epoch.
  int64_t timeOf(const uint8_t* p) const
  {
    switch (kind)
    {
      case kUint32Ns: return base_ns + readAt<uint32_t>(p, offset);
      case kFloat32Sec: return base_ns + static_cast<int64_t>(static_cast<double>(readAt<float>(p, offset)) * 1e9);
      case kFloat64Sec: return base_ns + static_cast<int64_t>(readAt<double>(p, offset) * 1e9);
      case kFloat64AbsSec: return static_cast<int64_t>(readAt<double>(p, offset) * 1e9);
      case kFloat64AbsNs: return static_cast<int64_t>(readAt<double>(p, offset));
      default: return base_ns;
    }
  }
};

/// @brief Chooses the per-point time field of a cloud layout.
/// @param requested a field name, or "" / "auto" to try offset_time, t, time, frame_time, timestamp.
/// @param stamp_ns the message stamp, used as base for relative fields.
/// @param[out] error set when a requested field exists with a type that cannot be a time.
/// FLOAT64 "timestamp" values above 1e12 are taken as ns, below as seconds (livox_ros_driver2
/// writes ns, other drivers seconds).
PointTimeSpec detectTimeField(const PointLayout& layout, const std::string& requested, int64_t stamp_ns,
                              const uint8_t* first_point, std::string* error);

struct IntegratorConfig
{
  double window = 0.1;           ///< s, frame length (0.01 - 10)
  double late_tolerance = 0.002; ///< s, points this much older than the open window are merged into it
  double reset_jump = 1.0;       ///< s, a point this much older than the open window resets the integrator

  /// @brief Empty when the configuration is usable, else a message naming the bad value.
  std::string validate() const;
};

/// The integrator's static options as the nodelet and the tools read them (names in comments;
/// loadIntegratorParams() in pipeline_params.h). The FrameAssembler takes them as AssemblerOptions.
struct IntegratorParams
{
  IntegratorConfig integrator;               ///< integration_time, late_tolerance, reset_jump
  std::string time_field = "auto";           ///< time_field: PointCloud2 per-point time field ("auto": see detectTimeField)
  size_t max_points_per_message = 1000000;   ///< max_points_per_message: larger messages are refused (4 s of an Avia)
  std::string frame_id;                      ///< frame_id: overrides the input's frame_id when not empty

  /// @brief Empty when usable, else a message naming the bad value.
  std::string validate() const;
};

/// A finished frame: the window's points with every input field, plus kFrameTimeField.
struct Frame
{
  int64_t stamp_ns = 0;  ///< window start
  int64_t window_ns = 0;
  uint64_t sequence = 0;
  PointBuffer cloud;
};

/// Counters since construction (or the last clear). Invariant, at any time:
/// points_in == points_out + dropped_invalid + dropped_late + pending().
struct IntegratorStats
{
  uint64_t points_in = 0;
  uint64_t points_out = 0;
  uint64_t dropped_invalid = 0;  ///< no-return (0,0,0), NaN or Inf
  uint64_t dropped_late = 0;     ///< older than the open window by more than late_tolerance
  uint64_t merged_late = 0;      ///< older by less than late_tolerance: kept, in points_out
  uint64_t frames_out = 0;
  uint64_t resets = 0;           ///< backward time jumps
  uint64_t layout_changes = 0;   ///< input layout changed: the open frame was closed early
};

/// What happened to one packet, for the caller's logging.
struct PacketReport
{
  size_t invalid = 0;
  size_t late = 0;
  size_t merged_late = 0;
  bool reset = false;
  int64_t jump_ns = 0;  ///< size of the backward jump that caused the reset
};

/// Cuts timed points into windows [k*W, (k+1)*W) of absolute time, so the same stream gives the
/// same frames whatever its packet rate; a packet that spans a border is split exactly there.
/// Frames are emitted when a later point shows the window is over (or on flush()).
class FrameIntegrator
{
public:
  explicit FrameIntegrator(const IntegratorConfig& config);

  /// @brief Changes the tolerances (not the window) at run time.
  void setTolerances(double late_tolerance, double reset_jump);
  const IntegratorConfig& config() const { return config_; }

  /// @brief Adds @p n points packed with @p layout (validated by validateCloud()); finished frames
  /// are appended to @p out.
  /// @throws std::invalid_argument when the layout has a kFrameTimeField that is not FLOAT32.
  PacketReport addPoints(const PointLayout& layout, const uint8_t* data, size_t n, const PointTimeSpec& time,
                         std::vector<Frame>* out);

  /// @brief Emits the open frame, if it has points, and forgets the window: the next point
  /// opens a new one wherever its time is.
  void flush(std::vector<Frame>* out);

  const IntegratorStats& stats() const { return stats_; }
  uint64_t pending() const { return open_ ? frame_.cloud.size() : 0; }
  bool hasOpenWindow() const { return open_; }
  int64_t openWindowStart() const { return frame_.stamp_ns; }

  /// @brief The layout of frames made from @p input: input fields, then kFrameTimeField if absent.
  static PointLayout frameLayout(const PointLayout& input);

private:
  void openWindow(int64_t t, const PointLayout& input);
  void emit(std::vector<Frame>* out);

  IntegratorConfig config_;
  int64_t window_ns_;
  int64_t tolerance_ns_;
  int64_t reset_ns_;
  bool open_ = false;
  PointLayout input_layout_;
  uint32_t frame_time_offset_ = 0;
  Frame frame_;
  uint64_t next_sequence_ = 0;
  IntegratorStats stats_;
};

}  // namespace livox_surveillance
