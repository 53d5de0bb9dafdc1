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

/// The latest time a ros::Time can hold (uint32 seconds and ns, 2106-02-07 06:28:15 UTC), in ns
/// since the epoch. Point times outside [0, kMaxTimeNs] cannot be stamped on a frame or written
/// to a bag: the integrator refuses packets that have them.
constexpr int64_t kMaxTimeNs = 4294967295LL * 1000000000LL + 999999999LL;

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

  /// @brief Absolute time of a point in ns since the epoch. Exact only for a point checked by
  /// checkedTimeOf() (the integrator checks every point of a packet before it uses any).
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

  /// @brief Absolute time of a point in ns, or false when it is not a number or lies outside
  /// [0, kMaxTimeNs] (computed in double first, so that no value can overflow the conversion).
  bool checkedTimeOf(const uint8_t* p, int64_t* t) const;
};

/// @brief A time in ns since the epoch as "YYYY-MM-DD hh:mm:ss.sss UTC" (any int64, for messages).
std::string formatTimeNs(int64_t ns);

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
  /// s, a packet whose times lie farther than this from the stream's recent time is refused (a
  /// PTP/GPS glitch); kAdoptAfterPackets consecutive packets that agree on a new time are adopted.
  double max_time_jump = 86400.0;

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
  uint64_t empty_windows = 0;    ///< windows with no point between two frames (a gap): frames never made
  uint64_t resets = 0;           ///< backward time jumps
  uint64_t layout_changes = 0;   ///< input layout changed: the open frame was closed early
  uint64_t refused_packets = 0;  ///< packets refused for their times (not in points_in)
  uint64_t refused_points = 0;   ///< the points of those packets
  uint64_t time_adoptions = 0;   ///< the stream's time moved by more than max_time_jump and was adopted
  // Continuity of the packet stream (see FrameIntegrator::addPoints()).
  uint64_t duplicate_packets = 0;  ///< a copy of one of the last kRecentPackets packets: refused (not in points_in)
  uint64_t duplicate_points = 0;   ///< the points of those packets
  uint64_t out_of_order_packets = 0;  ///< began before the latest point seen (by less than reset_jump)
  uint64_t gaps = 0;               ///< packets that began more than half a packet after the latest point seen
  uint64_t missing_packets = 0;    ///< packets the gaps would have held (gap / packet period, rounded), less
                                   ///< those that arrived later, out of order
  int64_t missing_ns = 0;          ///< stream time the gaps span (likewise)
};

/// What happened to one packet, for the caller's logging.
struct PacketReport
{
  size_t invalid = 0;
  size_t late = 0;
  size_t merged_late = 0;
  bool reset = false;
  int64_t jump_ns = 0;   ///< size of the backward jump that caused the reset
  bool adopted = false;  ///< the stream's time moved by more than max_time_jump and was adopted
  int64_t moved_ns = 0;  ///< how far it moved (signed)
  bool duplicate = false;     ///< a copy of a recent packet: refused, nothing of it used
  bool out_of_order = false;  ///< began before the latest point seen (its points: in order, merged or late)
  int64_t gap_ns = 0;         ///< stream time missing before this packet (0: none)
  uint64_t missing_packets = 0;  ///< packets that gap would have held
  std::string error;     ///< why the packet was refused; empty when its points were used
};

/// Cuts timed points into windows [k*W, (k+1)*W) of absolute time, so the same stream gives the
/// same frames whatever its packet rate; a packet that spans a border is split exactly there.
/// Frames are emitted when a later point shows the window is over (or on flush()).
class FrameIntegrator
{
public:
  /// Consecutive packets that agree on a time far from the stream's must arrive before it is
  /// adopted: a glitching time source sends one or a few, a switched one sends them all.
  static constexpr uint32_t kAdoptAfterPackets = 10;
  /// Packets remembered to recognise a duplicate (a driver or a network resending one).
  static constexpr size_t kRecentPackets = 16;

  explicit FrameIntegrator(const IntegratorConfig& config);

  /// @brief Changes the tolerances (not the window) at run time.
  void setTolerances(double late_tolerance, double reset_jump);
  const IntegratorConfig& config() const { return config_; }

  /// @brief Adds @p n points packed with @p layout (validated by validateCloud()); finished frames
  /// are appended to @p out.
  ///
  /// Every point's time is checked before any is used. The whole packet is refused (report.error
  /// says why, nothing of it is used, stats count it) when a point's time is not a number or
  /// cannot be held by a ros::Time, when its points span more than max_time_jump, or when it lies
  /// more than max_time_jump from the time of the last packet used. After kAdoptAfterPackets
  /// consecutive refused packets within max_time_jump of each other, the stream is taken to have
  /// moved for good (a time source switched on or off): the open frame is emitted and the new
  /// time adopted (report.adopted).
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

  /// @brief Duplicates, reordering and gaps of the packet stream: counts them in stats_ and
  /// @p report; true when the packet is a duplicate and must not be used.
  bool checkContinuity(const uint8_t* data, size_t n, uint32_t point_step, int64_t tmin, int64_t tmax,
                       PacketReport* report);

  /// Empty when the packet's times may be used (then *tmin/*tmax hold their range).
  std::string checkTimes(const PointLayout& layout, const uint8_t* data, size_t n, const PointTimeSpec& time,
                         int64_t* tmin, int64_t* tmax) const;

  IntegratorConfig config_;
  int64_t window_ns_;
  int64_t max_jump_ns_;
  bool have_recent_ = false;
  int64_t recent_ns_ = 0;       ///< latest point time of the last packet used
  uint32_t disagreeing_ = 0;    ///< consecutive packets refused for being far from recent_ns_
  int64_t disagreeing_ns_ = 0;  ///< latest point time of the first of those
  // Stream continuity: the latest point time of any packet used, the last packet's period, and
  // a fingerprint of each of the last kRecentPackets packets.
  struct Fingerprint
  {
    int64_t tmin, tmax;
    size_t n;
    uint64_t ends;  // hash of the first and the last point's bytes
    bool operator==(const Fingerprint& o) const { return tmin == o.tmin && tmax == o.tmax && n == o.n && ends == o.ends; }
  };
  bool have_latest_ = false;
  int64_t latest_ns_ = 0;
  int64_t period_ns_ = 0;   ///< span of the last packet plus one point spacing (0: unknown)
  int64_t spacing_ns_ = 0;  ///< its mean point spacing
  std::vector<Fingerprint> recent_;  ///< ring of kRecentPackets
  struct Gap
  {
    int64_t from, to;  // the missing stream time [from, to)
    uint64_t packets;  // packets still missing in it
    int64_t ns;        // stream time still counted missing for it
  };
  std::vector<Gap> gaps_;  ///< the last kRecentPackets gaps, so that a late packet can fill one
  size_t recent_next_ = 0;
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
