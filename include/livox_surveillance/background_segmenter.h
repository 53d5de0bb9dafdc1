// Per-frame foreground/background labelling: projection, MoG evidence, model update and refinement.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "livox_surveillance/background_model.h"
#include "livox_surveillance/noise_filter.h"
#include "livox_surveillance/point_buffer.h"
#include "livox_surveillance/spatial_refinement.h"
#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{

/// Name and values of the field the segmenter adds to every point.
constexpr const char* kLabelField = "label";
constexpr const char* kEvidenceField = "bg_evidence";
constexpr uint8_t kBackground = 0;
constexpr uint8_t kForeground = 1;

struct SegmenterConfig
{
  BackgroundModelConfig model;
  RefinementConfig refinement;
  NoiseFilterConfig noise;      ///< tag filter, DROR / persistence, visibility WARN (issue 11)
  size_t max_points = 1000000;  ///< larger frames are skipped (the model is not touched)
  bool learn = true;            ///< false: label only, never update the model

  /// @brief Empty when usable, else a message naming the bad value.
  std::string validate() const;
};

/// A track followed for sway_object_hits frames that is only partly near a swaying surface in
/// this frame is foliage when more than this share (or sway_object_share, when that is higher) of
/// its recent frames (ObjectChain::sway_share) were near one (docs/strong_sway.md "Partly near, mostly near").
constexpr float kPartlyNearTrackShare = 0.6f;

/// A followed object (two frames or more, with sway_object_hits > 0) not near a swaying surface in
/// this frame, or young and only partly near, is foliage when more than this share of its track's
/// frames were near one: the fragment a canopy leaves at the edge of its record in the frame its
/// track leaves the record's reach (docs/strong_sway.md "Leaving the reach").
constexpr float kNotNearTrackShare = 0.8f;

/// The leaving-foliage hold (leavingFoliage()) takes this many points more than sway_hold_growth
/// times the previous object's: a fragment of a handful of points is sampled by the scan pattern
/// with a few points more or fewer from frame to frame, so 4 -> 6 or 8 -> 11 is no growth; a
/// person stepping out gains a column or more. A slack, not a wider ratio: sway_hold_growth 1.5,
/// which lets a large object gain ten points and more, took the same fragments and cost the calm
/// city_center of seed 1 0.001 of recall, where the slack cost none (docs/strong_sway.md "Leaving
/// foliage, give or take a few points"; chosen on the three fragments there).
constexpr double kHoldSlackPoints = 3.0;

/// @brief The share of its frames near a swaying surface above which a followed track is foliage
/// whatever this frame says (isSwayingObject()), and its ending counts for the recurring-foliage
/// test (TrackMemory::flicker_long_share): kNotNearTrackShare, or sway_object_share when that is
/// higher (at 1, the foliage test off, no share is above it).
inline float mostlyNearTrackShare(const BackgroundModelConfig& model)
{
  return std::max(static_cast<float>(model.sway_object_share), kNotNearTrackShare);
}

/// @brief The per-object foliage decision on a reported object's track (confirmation on), with
/// the model's sway_object_hits, sway_object_memory, sway_object_share and sway_flicker_count:
/// a young track (followed fewer than sway_object_hits frames, or every track when that is 0) near
/// a swaying surface in this frame, or partly near where sway_flicker_count short tracks ended
/// (ObjectChain::flicker) or, in its first frame, split off a track near one in more than
/// sway_object_share of its frames (ObjectChain::split_share; or, whatever this frame says, in
/// more than sway_split_flicker_share of them where a short foliage track ended, with no more
/// points than the object it split from: ObjectChain::split_points); an established one (when
/// sway_object_memory > 0) near in this frame with more than sway_object_share of its recent
/// frames near, or partly near with more than kPartlyNearTrackShare of them near; and any followed
/// track, judged young or established, with more than mostlyNearTrackShare() of its frames near,
/// whatever this frame's judgement. Measured in README "Strong sway". (A young track is also foliage when most of its points lie near a
/// swaying or recurring surface, or more than sway_recur_flicker_share of them where
/// sway_flicker_count short tracks ended, and a followed one when more than sway_recur_track_share of them
/// lie near a recurring surface, which the model, not the track, tells: BackgroundSegmenter's
/// dropRecurringObjects(), docs/strong_sway.md "Recurring surfaces", "Recurring surfaces on followed tracks" and
/// "Recurring surfaces where foliage keeps ending"; and a young track never reported before is
/// held as foliage for one frame while it does not grow: leavingFoliage().)
bool isSwayingObject(const SpatialRefinement::ObjectChain& track, const BackgroundModelConfig& model);

/// @brief A track followed fewer than the model's sway_object_hits frames (every track when that
/// is 0): the foliage tests judge it by this frame, not by its history.
inline bool isYoungTrack(const SpatialRefinement::ObjectChain& track, const BackgroundModelConfig& model)
{
  return model.sway_object_hits <= 0 || track.track < model.sway_object_hits;
}

/// @brief A young track leaving foliage the way a canopy's fragment does, in an object the foliage
/// tests pass: followed two frames or more, never reported before (ObjectChain::hidden_before: each
/// earlier object unconfirmed or dropped as foliage, none held), near a swaying surface or dropped
/// as foliage in an earlier frame (ObjectChain::foliage_before) or, with every earlier object
/// unconfirmed, where at least the model's sway_hold_flicker_count short foliage tracks ended,
/// either near one in every earlier frame or where a short foliage track ended
/// (ObjectChain::flicker), and with at most the model's sway_hold_growth times its previous
/// object's points and kHoldSlackPoints more (sway_hold_growth 0: never). The segmenter holds
/// such an object as foliage for this one frame (kHeldObject): a held frame ends hidden_before
/// (docs/strong_sway.md "Leaving foliage", "Leaving foliage, whatever dropped it", "Leaving
/// foliage where foliage keeps ending", "Leaving foliage, give or take a few points").
inline bool leavingFoliage(const SpatialRefinement::ObjectChain& track, const BackgroundModelConfig& model)
{
  const bool near_every_frame = track.near_before && track.sway_frames >= track.track - 1;
  const bool where_ending = model.sway_hold_flicker_count > 0 && track.flicker >= model.sway_hold_flicker_count;
  return model.sway_hold_growth > 0.0 && isYoungTrack(track, model) && track.track >= 2 && track.hidden_before &&
         (track.foliage_before || where_ending) && (near_every_frame || track.flicker >= 1) &&
         static_cast<double>(track.points) <=
             model.sway_hold_growth * static_cast<double>(track.points_before) + kHoldSlackPoints;
}

struct SegmentationResult
{
  enum Status
  {
    kOk,       ///< labelled and learned
    kSkipped,  ///< not labelled (labels all background, model untouched): see message
  };
  Status status = kOk;
  std::string message;          ///< why skipped, or a warning about an accepted frame ("" when clean)
  std::vector<uint8_t> labels;  ///< per input point: kForeground / kBackground
  std::vector<float> evidence;  ///< per input point: f_bg (1/m), NaN when the point was not judged
  size_t foreground = 0;
  size_t background = 0;
  size_t invalid = 0;           ///< no-return (0,0,0), NaN or Inf: labelled background, not judged
  size_t outside = 0;           ///< outside the lattice: labelled background, not judged
  RefinementReport refinement;
  size_t tag_dropped = 0;       ///< returns dropped by the tag filter: background, not judged, not learnt
  size_t noise_removed = 0;     ///< foreground candidates the noise filters removed (DROR, persistence, and the
                                ///< points of objects the volume test dropped): not learnt
  size_t reserved_tags = 0;     ///< points with the tag's reserved bits 6-7 set (those bits are ignored)
  bool tag_missing = false;     ///< the cloud has no usable UINT8 'tag' field: tag filter skipped
  /// Share of the returns the model expects that the frame delivered: the frame's share of points
  /// kept by the tag and noise filters (background or object), over its clear-weather level (a
  /// running reference). NaN before any frame.
  double visibility = std::numeric_limits<double>::quiet_NaN();
  bool visibility_low = false;  ///< visibility below NoiseFilterConfig::visibility_warn
  double filter_seconds = 0.0;  ///< time of the visibility figure and the noise filters (the tag test is inline)
  /// The same as CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID): unlike the wall time it
  /// does not count the time the thread waited for a core on a loaded machine.
  double filter_cpu_seconds = 0.0;
  ClockReport clock;
  double seconds = 0.0;         ///< processing time of this call

  double foregroundRatio() const
  {
    const size_t judged = foreground + background - invalid - outside - tag_dropped;
    return judged ? static_cast<double>(foreground) / judged : 0.0;
  }
};

/// The whole per-frame algorithm, used by the nodelet, process_bag, evaluate and the benchmark.
/// Each frame is first labelled against the model as it was before the frame, the labels are
/// refined spatially, the objects confirmed (RefinementConfig::confirm_hits: a new object is
/// reported from its second frame) and foliage objects dropped (BackgroundModelConfig::
/// sway_object_share), then the model learns the frame (only the hit pixels; the sway record only
/// from the points that ended up background). Confirmation and the foliage test change what is
/// reported (labels, objects), never what is learnt: their points are learnt as foreground.
class BackgroundSegmenter
{
public:
  /// @throws std::invalid_argument for an invalid lattice or configuration.
  BackgroundSegmenter(const LatticeSpec& lattice, const SegmenterConfig& config);

  /// @brief Labels the @p n points packed in @p data (a layout accepted by validateCloud()).
  /// A frame of another frame id than the first one, or of more than max_points points, is
  /// skipped; an empty frame gives an empty result; a backward time jump is reported and the
  /// model clock continues (BackgroundModel::advanceClock()).
  SegmentationResult segment(const PointLayout& layout, const uint8_t* data, size_t n, int64_t stamp_ns,
                             const std::string& frame_id);
  /// @brief Convenience overload for a core buffer.
  SegmentationResult segment(const PointBuffer& frame, int64_t stamp_ns, const std::string& frame_id)
  {
    return segment(frame.layout, frame.data.data(), frame.size(), stamp_ns, frame_id);
  }

  /// @brief Changes the tunables. @throws std::invalid_argument when invalid (the old ones stay).
  void setConfig(const SegmenterConfig& config);
  const SegmenterConfig& config() const { return config_; }

  /// @brief Forgets the model and the frame id.
  void reset();
  BackgroundModel& model() { return model_; }
  const BackgroundModel& model() const { return model_; }
  const SphericalProjection& projection() const { return projection_; }
  const std::string& frameId() const { return frame_id_; }
  /// @brief Lattice pixel of each point of the last segment() call (-1: not a return, outside
  /// the lattice, dropped by the tag filter or removed as noise; empty when the frame was skipped before projection); valid until the next call.
  const std::vector<int32_t>& lastPixels() const { return pixel_of_point_; }
  /// @brief Per point of the last segment() call: the refinement's object (kept cluster, 0 ..
  /// SegmentationResult::refinement.clusters - 1) holding it, -1 for every other point; empty when
  /// the frame did not reach the refinement or the refinement is disabled; valid until the next call.
  const std::vector<int32_t>& lastClusters() const { return refinement_.clusterOfPoint(); }

private:
  // The steps of segment(), in order; refinement (SpatialRefinement) follows them.
  /// Pixel and range of every point into pixel_of_point_ / range_, hit pixels into touched_ and
  /// count_; counts invalid and outside points.
  /// Points the tag filter drops (tag_offset >= 0) are left out.
  void project(const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz, int tag_offset,
               SegmentationResult* res);
  /// The tag field's offset, -1 when the filter is off or the cloud has none (warned once).
  int tagOffset(const PointLayout& layout, SegmentationResult* res);
  /// Visibility from the labels before refinement, WARN below the threshold.
  void visibility(size_t n, SegmentationResult* res);
  /// Removes unflagged noise among the foreground candidates from labels, model update and refinement.
  void removeNoise(const uint8_t* data, uint32_t step, const XyzOffsets& xyz, int64_t stamp_ns,
                   SegmentationResult* res);
  /// Labels and evidence of the projected points against the model as it was before the frame.
  void label(SegmentationResult* res);
  /// Per kept cluster (before confirmation): more than sway_object_share of its points near a
  /// swaying surface, into sway_flag_ (empty when the foliage test is off).
  void nearSwayingObjects(size_t n, const SegmentationResult& res);
  /// Drops the reported objects judged foliage (sway_object_share and the chain's history:
  /// isSwayingObject(); young ones near a recurring surface: dropRecurringObjects()) and those
  /// the foliage tests pass but leavingFoliage() holds, tells the refinement which were which
  /// (recordVerdicts()), after recording where the young ones were (recordFoliagePlaces()).
  void dropSwayingObjects(const uint8_t* data, uint32_t step, const XyzOffsets& xyz, SegmentationResult* res);
  /// Recurring surfaces (BackgroundModelConfig::sway_recur_weight): marks in sway_drop_ the young
  /// objects (@p tracks, or every object when confirmation is off) more than sway_object_share of
  /// whose points lie near a swaying or recurring surface (more than sway_recur_flicker_share where
  /// sway_flicker_count short tracks ended), and the followed ones more than
  /// sway_recur_track_share of whose points lie near a recurring surface. @return whether it marked any.
  bool dropRecurringObjects(const std::vector<SpatialRefinement::ObjectChain>& tracks, size_t kept);
  /// Leaving foliage: marks in sway_drop_ the objects it does not mark yet that leavingFoliage()
  /// holds, and records every reported object's ObjectVerdict on its track. @return whether it held any.
  bool holdLeavingFoliage(const std::vector<SpatialRefinement::ObjectChain>& tracks, size_t kept);
  /// Whether more than @p share of object @p c's points (sway_points_, built for this frame's
  /// objects) pass @p near_point (a point index -> bool), counted until that is decided either way.
  template <typename Near>
  bool mostPointsNear(size_t c, double share, Near near_point) const;
  /// Foliage places (BackgroundModelConfig::sway_place_time): the pixels and ranges of the young
  /// objects about to be dropped as foliage (sway_drop_) that lie clear of every object still
  /// reported, in pixels whose sway record shows some motion.
  void recordFoliagePlaces(const uint8_t* data, uint32_t step, const XyzOffsets& xyz, size_t kept);
  /// True when a pixel within the neighbourhood of @p p holds a foliage place recorded between
  /// kPlaceDelay and sway_place_time s ago whose range lies within sway_reach of @p d.
  bool atFoliagePlace(int p, float d) const;
  /// Point @p i of this frame, of a dropped foliage object: the far end of a swing its pixel sees
  /// only as foreground (sway_drop_recur_share), to be counted as a wander in its sway record.
  bool swingTip(size_t i) const;
  /// Advances the model clock to @p stamp_ns and updates the hit pixels with the frame's ranges.
  void learn(int64_t stamp_ns, SegmentationResult* res);

  SegmenterConfig config_;
  SphericalProjection projection_;
  BackgroundModel model_;
  SpatialRefinement refinement_;
  NoiseFilter noise_;
  std::string frame_id_;
  bool warned_no_tag_ = false;
  double clear_share_ = -1.0;  // running clear-weather share of background matches (visibility reference)
  std::vector<uint8_t> noise_mask_;  // this frame's NoiseFilter::apply() mask (empty: filters off)
  size_t thick_ = 0;                 // candidates inside a volume left to the refinement's per-object test
  // Per-frame scratch, kept to avoid allocations; per-pixel arrays are cleared where written.
  std::vector<int32_t> pixel_of_point_;
  std::vector<float> range_;
  std::vector<uint32_t> count_;
  std::vector<uint32_t> start_;
  std::vector<int32_t> touched_;
  std::vector<float> grouped_;
  std::vector<uint8_t> front_seen_;     // per pixel, this frame: a return matched its top surface (pore returns)
  std::vector<uint32_t> pore_candidates_;  // this frame's points left foreground by the matches, judged as pore returns
  std::vector<uint8_t> matched_;        // per point: BackgroundModel::Match of its label
  std::vector<uint8_t> grouped_match_;  // the same, grouped by pixel as grouped_
  std::vector<uint32_t> sway_total_, sway_near_;  // per object: points, of which near a swaying surface
  std::vector<uint8_t> sway_point_near_;          // per point of an object: near a swaying surface
  PixelPointIndex sway_points_;  // the objects' points grouped by object id (sway_flicker_radius)
  std::vector<uint8_t> sway_drop_;                // per object: dropped as foliage
  std::vector<uint8_t> verdict_;                  // per object: its ObjectVerdict (holdLeavingFoliage())
  std::vector<uint8_t> sway_flag_;                // per kept cluster before confirmation: near a swaying surface
  std::vector<float> place_range_;   // per pixel: range of the last foliage place recorded there
  std::vector<double> place_clock_;  // per pixel: the model clock it was recorded at (-inf: none)
  std::vector<Eigen::AlignedBox3f> place_box_;  // per object of this frame: its box (recordFoliagePlaces())
  std::vector<float> place_nearest_;            // per object of this frame: its nearest range
  std::vector<uint32_t> place_reported_;        // the objects still reported, by the lower x of their box
  std::vector<uint8_t> place_object_;           // per object of this frame: a young drop clear of them (a place)
};

/// @brief CPU time of the calling thread in seconds (CLOCK_THREAD_CPUTIME_ID).
double threadCpuSeconds();

/// @brief Names of the tunables, as in cfg/BackgroundSegmenter.cfg and parameter YAML files. The
/// functions below also take `filter_enabled`, the name of `refinement_enabled` before 0.2.
const std::vector<std::string>& segmenterParamNames();
/// @brief True when @p name is one of segmenterParamNames().
bool isSegmenterParam(const std::string& name);
/// @brief Sets the tunable @p name (ints and bools from a double; bools: nonzero is true).
/// @return false for an unknown name. Call SegmenterConfig::validate() afterwards.
bool setSegmenterParam(SegmenterConfig* config, const std::string& name, double value);
/// @brief The value of the tunable @p name (bools as 0/1). @throws std::invalid_argument if unknown.
double segmenterParam(const SegmenterConfig& config, const std::string& name);

/// @brief The dense background model as a cloud (float32 x y z, one point per seen pixel along
/// the pixel's centre direction at its strongest component's range). Full pass: for display.
PointBuffer backgroundCloud(const BackgroundModel& model, const SphericalProjection& projection);

/// @brief The labelled cloud: every point of @p layout/@p data with all its fields, in order, plus
/// UINT8 kLabelField and FLOAT32 kEvidenceField (appended, or overwritten when already present).
PointBuffer makeLabeledCloud(const PointLayout& layout, const uint8_t* data, size_t n,
                             const SegmentationResult& result);

/// @brief The points of a labelled cloud whose label equals @p label, all fields kept, in order.
PointBuffer selectByLabel(const PointBuffer& labeled, uint8_t label);

}  // namespace livox_surveillance
