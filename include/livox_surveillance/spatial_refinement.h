// Spatial refinement of per-point foreground labels for sparse lidar frames.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "livox_surveillance/point_buffer.h"

namespace livox_surveillance
{

struct RefinementConfig
{
  bool enabled = true;
  int vote_radius = 2;          ///< px, half size of the vote window
  double vote_depth = 0.4;      ///< m, neighbours vote only when this close in range ...
  double vote_depth_per_metre = 0.02;  ///< ... plus this per metre of range
  double vote_ratio = 0.3;      ///< foreground when more than this share of the votes is foreground
  int min_support = 1;          ///< fewer voting returns than this: the point is isolated -> background
  bool cluster = true;          ///< PCL Euclidean clustering of the voted foreground
  double cluster_tolerance = 0.5;  ///< m across the line of sight at range 0 ...
  double cluster_tolerance_per_metre = 0.02;  ///< ... plus this per metre of range
  int min_cluster_size = 3;     ///< smaller foreground clusters become background
  /// Object confirmation (issue 11), as a tracker confirms a track (M of N): an object (kept
  /// cluster) is reported only when it continues a chain of confirm_hits objects, each within the
  /// gate of one seen at most confirm_time earlier. The gate between two objects' boxes is
  /// confirm_speed x the time between them plus the clustering tolerance at their range. The
  /// points of an object not yet confirmed are labelled background for this frame only: the model
  /// learns them exactly as if they were foreground (never as background, no sway record), so
  /// confirmation changes what is reported, not what is learnt. 1: off (every object reported).
  int confirm_hits = 2;
  double confirm_time = 0.25;   ///< s: earlier objects count this long (2 frames of 100 ms, and a bit)
  double confirm_speed = 15.0;  ///< m/s: fastest object expected (traffic in a town)
  /// Share in (0, 1]: the one-to-one tracks the foliage tests read (SpatialRefinement::ObjectChain)
  /// are associated from each track's smoothed centre, which moves this far towards each new
  /// object's box centre (TrackMemory::centre_smoothing; 1: from the last object's box centre).
  double track_smoothing = 0.5;

  /// @brief Empty when usable, else a message naming the bad value.
  std::string validate() const;
};

struct RefinementReport
{
  size_t removed = 0;  ///< foreground points turned background
  size_t added = 0;    ///< background points turned foreground
  size_t clusters = 0; ///< foreground clusters kept (objects in the frame); 0 when clustering is off
  size_t volume_objects = 0;  ///< clusters dropped as the inside of a volume (dust, spray): see apply()
  size_t volume_points = 0;   ///< their points (those dropped: not those of the solid cores kept)
  /// Objects kept from inside the dropped volumes: their solid cores, a person or a car inside
  /// or touching a dust cloud (NoiseFilterConfig::volume_core_neighbours)
  size_t volume_cores = 0;
  size_t volume_core_points = 0;  ///< their points
  size_t sway_objects = 0;        ///< clusters dropped as swaying foliage (BackgroundModelConfig::sway_object_share)
  size_t sway_points = 0;         ///< their points, labelled background
  size_t unconfirmed = 0;         ///< clusters not reported yet (RefinementConfig::confirm_hits)
  size_t unconfirmed_points = 0;  ///< their points, labelled background this frame
};

/// Values of the volume mask SpatialRefinement::apply() takes (those of NoiseFilter's mask).
constexpr uint8_t kVolumeInside = 2;
constexpr uint8_t kVolumeSurface = 3;

/// Object id of the points of a cluster the refinement dropped as the inside of a volume (dust).
constexpr int32_t kVolumeObject = -2;
/// Object id of the points of a cluster not confirmed yet (RefinementConfig::confirm_hits).
constexpr int32_t kUnconfirmedObject = -3;
/// Object id of the points of a cluster dropped as swaying foliage (BackgroundModelConfig::sway_object_share).
constexpr int32_t kSwayObject = -4;

/// The segmenter's foliage judgement of one cluster of a frame (SpatialRefinement::confirm()'s near_sway).
enum NearSway : uint8_t
{
  kNotNearSway = 0,
  kNearSway = 1,         ///< more than sway_object_share of its points lie near a swaying surface
  kPartlyNearSway = 2,   ///< more than sway_flicker_share of them (a lower bar), not kNearSway
};

/// What the segmenter did with a reported object after its foliage tests (SpatialRefinement::recordVerdicts()).
enum ObjectVerdict : uint8_t
{
  kReportedObject = 0,  ///< reported
  kFoliageObject = 1,   ///< dropped as foliage (a swaying- or recurring-surface test)
  kHeldObject = 2,      ///< held as foliage for this one frame (leavingFoliage())
};

/// What SpatialRefinement::confirm() remembers of the foliage judgements along the tracks.
struct TrackMemory
{
  int sway_memory = 20;       ///< frames of ObjectChain::sway_share's exponential share
  /// s: the short tracks near sway that ended this long ago at most are counted in
  /// ObjectChain::flicker (0: not counted, flicker stays 0).
  double flicker_time = 0.0;
  int flicker_young = 10;     ///< frames: a track followed fewer frames than this is short
  /// m: how far beyond the clustering tolerance an ended track still counts in
  /// ObjectChain::flicker. A canopy swinging by this much leaves its fragments anywhere in its
  /// swing, not only where the last one ended (the segmenter passes sway_reach).
  float flicker_reach = 0.f;
  /// Share: a track followed flicker_young frames or more also counts in ObjectChain::flicker when
  /// it ends with more than this share of its frames near a swaying surface (ObjectChain::sway_share;
  /// 0: off). Such a track is foliage by its share alone (the segmenter passes kNotNearTrackShare,
  /// or sway_object_share when higher): a canopy's fragment followed for a second or more leaves
  /// the next one where it ended as a short one does (docs/strong_sway.md "Where long foliage tracks end").
  float flicker_long_share = 0.f;
  /// Clustering tolerances (at the current object's range): an object judged kNearSway continues
  /// a track whose last object was not kNearSway only when their boxes lie within this many
  /// tolerances of each other; else it is left to another earlier object in its gate, or starts a
  /// track (0: off). Two boxes farther apart than one tolerance would be two clusters in one
  /// frame: the canopy's fragment that appears in the gate of a person who has just been hidden
  /// behind it is not the person (the segmenter passes sway_handover_gap). An object judged
  /// kPartlyNearSway is held to the same gap when the track's last object was at most
  /// handover_width long (a person): the fragment at the edge of a canopy's record is judged partly
  /// near; the segments of a tram passing behind trees jump by more than a tolerance as they come
  /// and go behind the trunks and keep their track. An object near or partly near is also held to
  /// twice the gap when the track's last object was near but confirmed and not dropped as foliage
  /// (reported, or held), and at most handover_width long: a person walking through foliage's reach
  /// who is then hidden under a crown, whose fragment shows 3 m above and beside the person's last
  /// box; twice, because the foliage hides a different part of such a person from frame to frame
  /// (docs/strong_sway.md "Handovers from a person near foliage"). A track whose last object was
  /// dropped as foliage is the foliage's, and is not held to it. And a takeover seen through a
  /// person's place (an object near or partly near that continues a track whose last object was
  /// not, at most handover_width long, with no more points than it, and whose nearest return lies
  /// beyond that object's by more than this many tolerances at that object's range), once dropped
  /// as foliage (recordVerdicts()), is not continued by an object no larger than itself: the
  /// street's planter that showed behind a walker who went into its reach, then reported by the
  /// walker's history a frame later (docs/strong_sway.md "Takeovers seen through a person's place").
  float handover_gap = 0.f;
  /// Share: an object judged kNearSway does not continue a track whose last object was not
  /// kNearSway either when it has fewer than this share of that object's points (0: off). Where a
  /// person walking behind a canopy or past a planter is hidden, or splits from the planter they
  /// merged with, what is left in the person's place is the foliage's smaller fragment, in a box
  /// that touches the person's last one (which handover_gap does not tell apart); a person who
  /// walks into foliage's reach keeps most of their points (the segmenter passes
  /// sway_handover_shrink). Only for a last object at most handover_width wide.
  float handover_shrink = 0.f;
  /// m: handover_shrink (and handover_gap, for an object partly near) judges tracks whose last
  /// object's box is at most this long along the sensor's x and y (a person, or a person merged
  /// with a planter); the segments of a tram at 60 m passing behind trees vary in size from frame
  /// to frame, and they are 2.5-10 m long (the segmenter passes sway_handover_width).
  float handover_width = 1.5f;
  /// m: a new track (one that continues no track) where a short foliage track ended
  /// (ObjectChain::flicker at least 1; none is counted with flicker_time 0), whose nearest earlier
  /// object in its gate was at most this long along the sensor's x and y (a person) and had more
  /// than 1 / handover_shrink times its points, is confirmed only by an earlier object that no
  /// object of this frame continues (0: off; handover_shrink 0 switches it off too). The
  /// confirmation gate is wide (confirm_speed), and a crown's fragment of a few points that shows
  /// beside a person walking under the crown falls into the gate of the person's chain, which the
  /// person's own object continues: it is not an object seen before, and it waits for its own
  /// second frame as any new object does. A person splitting off a person or off foliage they
  /// merged with keeps a larger share. So is a new track there whose box lies a metre or more above
  /// such an object's (no part of a person: a crown's fragment over a walker of a few points at
  /// 32 m), and one whose longest chain in its gate was not confirmed itself, which another object
  /// continues (new beside a new object: a crown's fragment a frame after another showed 3 m away).
  /// Nor does the chain of a person-sized object that such a new track lies a metre above confirm
  /// it, whether or not any object continues it: a crown's fragment over a walker hidden under the
  /// crown in this frame. (The segmenter passes sway_beside_width; docs/strong_sway.md "New beside
  /// a person", "New above a person, new beside a new object", "Above a hidden person".)
  float beside_width = 0.f;
  /// Share in (0, 1]: how far a track's centre, which the one-to-one association measures from,
  /// moves towards each new object's box centre (an exponential smoothing of the track's centres;
  /// 1: the last object's box centre, the association before). A box centre jumps when an object
  /// merges with a neighbour for a frame and splits from it again: a walker who merged with
  /// street's planter pulled the merged box's centre towards the planter, and the planter's part,
  /// nearer to that centre than the walker, took the walker's track. At 0.5 the centre lags a
  /// walker at 1.5 m/s by 0.15 m (the segmenter passes RefinementConfig::track_smoothing;
  /// docs/strong_sway.md "Track centres").
  float centre_smoothing = 1.f;
};

/// @brief The refinement's clustering step on its own: Euclidean clusters of the points listed in
/// @p points (indices into @p data, float32 x y z at @p xyz, @p step bytes apart; @p range indexed
/// like @p data), with the range-adaptive tolerance and the octree leaves of
/// SpatialRefinement::apply(). Writes into @p cluster_of, per listed point, the id (0 .. kept-1) of
/// its cluster when that cluster has at least config.min_cluster_size points, else -1.
/// @return the clusters kept. Used by the refinement and by the evaluations (false objects), so
/// that both count the same objects.
size_t clusterPoints(const RefinementConfig& config, const std::vector<uint32_t>& points,
                     const std::vector<float>& range, const uint8_t* data, uint32_t step, const XyzOffsets& xyz,
                     std::vector<int32_t>* cluster_of);

/// Refines labels in two steps chosen for frames that hit only ~6 % of the lattice:
///
/// 1. A vote over *valid* pixels: each point takes the majority label of the returns in its
///    (2r+1)^2 window that lie at a similar range. Empty pixels do not vote. Binary morphology
///    (cv::erode / cv::dilate) would treat the 94 % empty pixels as background and erase every
///    object, or, run on a "valid" mask, join returns across depth edges; the range-gated vote is
///    what morphology does on a dense image, restricted to the measurements that exist. It removes
///    isolated false foreground and fills background holes inside objects.
/// 2. PCL Euclidean clustering of the remaining foreground in 3-D with a minimum cluster size and a
///    tolerance that grows with range (see apply()),
///    which removes small groups of false foreground that survived the vote because they are
///    locally dense in the image but isolated in space.
///
/// Per-pixel scratch is cleared only where the frame wrote: no pass over the whole lattice.
class SpatialRefinement
{
public:
  SpatialRefinement(int width, int height);

  /// @brief Refines @p labels (1 foreground) of the points whose lattice pixel is @p pixel_of_point
  /// (-1 = not projected: left as is) and range @p range; @p touched lists each hit pixel once.
  /// xyz are read from @p data with @p step and @p xyz for the clustering step.
  /// When @p volume is given (per point: kVolumeInside where the noise filter's volume test found
  /// the point inside a volume, kVolumeSurface where it found it on a surface, anything else: not
  /// judged), a cluster more than @p volume_share of whose judged points are inside a volume is not
  /// kept (it is a dust or spray cloud, whose thin rim alone would otherwise stay as fragments).
  /// With @p volume_cores > 0 the solid surfaces inside such a cluster are kept as objects of
  /// their own: its points with at least @p volume_cores others near their line of sight at
  /// their range, half or more of those near the line of sight at all (a person in the dust;
  /// NoiseFilterConfig::volume_core_neighbours); 0: the whole cluster is dropped.
  RefinementReport apply(const RefinementConfig& config, const std::vector<int32_t>& pixel_of_point,
                     const std::vector<float>& range, const std::vector<int32_t>& touched, const uint8_t* data,
                     uint32_t step, const XyzOffsets& xyz, std::vector<uint8_t>* labels,
                     const std::vector<uint8_t>* volume = nullptr, double volume_share = 0.5,
                     int volume_cores = 0);

  /// @brief Object confirmation, after apply() on the same frame (taken at @p stamp s): the kept
  /// clusters that do not continue a chain of config.confirm_hits objects (RefinementConfig) are
  /// not reported: their points get kUnconfirmedObject in clusterOfPoint() and label background,
  /// the confirmed ones are renumbered 0 .. report->clusters - 1. Remembers this frame's clusters
  /// (confirmed or not) for the next frames. A time going backwards forgets them (a looped bag).
  /// Nothing to do when confirm_hits is 1 or clustering is off.
  /// @p near_sway (optional, one NearSway per kept cluster of apply(), before confirmation): where
  /// the cluster lies near a swaying surface in this frame (the segmenter's foliage test); each
  /// track carries the history of these judgements (ObjectChain), as @p memory says.
  void confirm(const RefinementConfig& config, double stamp, const std::vector<float>& range, const uint8_t* data,
               uint32_t step, const XyzOffsets& xyz, std::vector<uint8_t>* labels, RefinementReport* report,
               const std::vector<uint8_t>* near_sway = nullptr, const TrackMemory& memory = TrackMemory());
  /// @brief Per object reported by the last confirm() (0 .. clusters - 1): the length of its chain,
  /// the frames it has been followed (at most kMaxHits); empty when confirmation is off.
  const std::vector<int>& objectHits() const { return hits_; }
  static constexpr int kMaxHits = 100000;
  /// At most this many ended tracks are remembered for ObjectChain::flicker (the newest; a
  /// storm of noise clusters near foliage with a long TrackMemory::flicker_time cannot grow it).
  static constexpr size_t kMaxEndedTracks = 100000;
  /// @brief The ended tracks remembered for ObjectChain::flicker (at most kMaxEndedTracks).
  size_t endedTracks() const { return ended_.size(); }
  /// What a confirmation chain and its track remember of the near_sway flags.
  struct ObjectChain
  {
    int hits = 0;           ///< the chain's length (objectHits())
    int track = 0;          ///< the track's length: the chain continued one to one (nearest first)
    int sway_frames = 0;    ///< of its track's frames, those near a swaying surface (inherited along the track)
    float sway_share = 0.f; ///< exponential share of the track's near-sway frames, over about sway_memory frames
    bool sway_now = false;  ///< near a swaying surface in this frame (kNearSway)
    bool partly_near = false;  ///< kNearSway or kPartlyNearSway in this frame
    /// Recurring foliage: the short tracks (followed fewer than TrackMemory::flicker_young frames,
    /// partly near a swaying surface in at least one of them), and the longer ones near one in
    /// more than TrackMemory::flicker_long_share of their frames, that ended within the clustering
    /// tolerance plus TrackMemory::flicker_reach of this object's box in the last
    /// TrackMemory::flicker_time s. A canopy in a strong wind leaves fragments within its swing,
    /// swing after swing, each followed for a few frames; a person is followed from frame to
    /// frame. 0 for a track that is not short.
    int flicker = 0;
    /// For a new track (track 1): the sway_share of the nearest earlier object in its gate (box
    /// centres; the object whose track it would have continued had that one been free), 0 when
    /// there is none or the track is not new. A canopy's fragment splitting off the canopy's track
    /// carries the canopy's share; a person's part splitting off the person's track, the person's.
    float split_share = 0.f;
    /// The track's previous object was near a swaying surface (kNearSway); false for a new track.
    bool near_before = false;
    /// No earlier object of the track was reported: each was unconfirmed or dropped as foliage
    /// (kFoliageObject), none held (kHeldObject), as recordVerdicts() told; false for a new track.
    bool hidden_before = false;
    /// Some earlier object of the track was judged near a swaying surface (kNearSway) or dropped
    /// as foliage; false for a new track.
    bool foliage_before = false;
    uint32_t points = 0;         ///< the object's points
    uint32_t points_before = 0;  ///< the track's previous object's points (0 for a new track)
    /// For a new track: the points of the nearest earlier object in its gate (the one split_share
    /// comes from), 0 when there is none or the track is not new.
    uint32_t split_points = 0;
  };
  /// @brief Per object reported by the last confirm() (as objectHits()); empty when confirmation is off.
  const std::vector<ObjectChain>& objectChains() const { return chains_; }
  /// @brief After confirm(), before the next frame's: one ObjectVerdict per object it reported
  /// (objectChains(), in that order), remembered on their tracks for hidden_before and
  /// foliage_before. Without this call every reported object counts as kReportedObject. Ignored
  /// (nothing recorded) when @p verdicts does not hold one per reported object.
  void recordVerdicts(const std::vector<uint8_t>& verdicts);

  /// @brief Drops the kept clusters c with @p drop[c] != 0 after apply(): their points get @p mark
  /// in clusterOfPoint() and label background, the others are renumbered 0 .. kept - 1.
  /// @return the points dropped; report->clusters becomes the clusters kept.
  size_t dropClusters(const std::vector<uint8_t>& drop, int32_t mark, std::vector<uint8_t>* labels,
                      RefinementReport* report);
  /// @brief Forgets the objects of earlier frames (a model reset).
  void forgetObjects()
  {
    memory_.clear();
    reported_.clear();
    ended_.clear();
    last_stamp_ = -std::numeric_limits<double>::infinity();
  }

  /// @brief Per point of the last apply(): the id (0 .. clusters-1) of the kept cluster holding it
  /// (the objects the refinement reports), kVolumeObject for the points of clusters dropped by the
  /// volume test, kUnconfirmedObject for those of clusters not confirmed yet (confirm()), -1 for
  /// every other point; all -1 when clustering is off, empty before the first call or when the
  /// refinement is disabled.
  const std::vector<int32_t>& clusterOfPoint() const { return cluster_of_point_; }
  /// @brief Empties clusterOfPoint() (a frame that never reached the refinement).
  void forgetClusters() { cluster_of_point_.clear(); }

private:
  /// Step 1: the range-gated vote of every point that can change; the result in voted_.
  void vote(const RefinementConfig& config, const std::vector<int32_t>& pixel_of_point,
            const std::vector<float>& range, const std::vector<int32_t>& touched, const std::vector<uint8_t>& labels);
  /// Step 2: drops the voted foreground clusters under min_cluster_size points from voted_.
  /// @return the clusters kept.
  size_t cluster(const RefinementConfig& config, const std::vector<int32_t>& pixel_of_point,
                 const std::vector<float>& range, const uint8_t* data, uint32_t step, const XyzOffsets& xyz,
                 const std::vector<uint8_t>* volume, double volume_share, int volume_cores,
                 RefinementReport* report);
  /// Step 2's volume test, after it: the solid cores of the @p clusters clusters (fg_cluster_
  /// kDroppedVolume - id for a dropped one) become clusters @p next, next + 1, ...
  /// @return the next free cluster id.
  int32_t keepSolidCores(const RefinementConfig& config, const std::vector<float>& range, const uint8_t* data,
                         uint32_t step, const XyzOffsets& xyz, int min_neighbours, size_t clusters, int32_t next,
                         RefinementReport* report);
  /// fg_cluster_ of a point of a dropped volume during step 2: kDroppedVolume - the cluster's id.
  static constexpr int32_t kDroppedVolume = -3;

  struct Seen;
  /// Sets @p s's judgements from @p near_sway's entry @p c (absent: not near).
  void judge(const std::vector<uint8_t>* near_sway, size_t c, Seen* s);
  /// Counts into each current_ object followed fewer than @p memory.flicker_young frames the ended_
  /// tracks within its clustering tolerance plus @p memory.flicker_reach (ObjectChain::flicker).
  void countFlicker(const RefinementConfig& config, const TrackMemory& memory);

  int width_, height_;
  struct Cell
  {
    float near = std::numeric_limits<float>::infinity();  // nearest return in the pixel
    uint16_t total = 0;                                    // returns in the pixel
    uint16_t fg = 0;                                       // of which foreground
    uint8_t near_fg = 0;                                   // a foreground pixel is within the vote window
  };
  std::vector<Cell> cells_;
  std::vector<uint8_t> voted_;
  std::vector<uint32_t> fg_points_;
  std::vector<int32_t> fg_cluster_;        // per foreground point: its kept cluster, -1 (clustering step)
  std::vector<int32_t> cluster_of_point_;  // per input point: its kept cluster, -1
  std::vector<uint32_t> cluster_size_, cluster_judged_, cluster_volume_;  // per cluster: points, judged, inside
  std::vector<int32_t> renumber_;                        // per cluster: its id after the volume test, -1
  // keepSolidCores(): per dropped volume its points (indices into fg_points_), one volume's points
  // (indices into the frame), its solid flags, the solid ones and their core clusters.
  std::vector<std::vector<uint32_t>> core_members_;
  std::vector<uint32_t> core_points_, core_index_, core_cloud_;
  std::vector<uint8_t> core_solid_;
  std::vector<int32_t> core_cluster_;
  // Object confirmation: the clusters of recent frames (box, nearest range, chain length, time).
  struct Seen
  {
    Eigen::AlignedBox3f box;
    uint32_t points = 0;  // the object's points (TrackMemory::handover_shrink)
    float near = 0.f;
    int hits = 0;
    double stamp = 0.0;
    int track = 0;             // one-to-one track length
    bool continued = false;    // a later object continues this one's track
    int sway_frames = 0;       // track frames near a swaying surface
    float sway_share = 0.f;    // exponential share of them
    bool sway_now = false;
    bool partly_near = false;  // this frame's judgement
    bool ever_near = false;    // partly near in some frame of the track
    int flicker = 0;
    float split_share = 0.f;   // new track: its nearest earlier object's sway_share (ObjectChain::split_share)
    uint32_t split_points = 0;  // and its points (ObjectChain::split_points)
    bool near_before = false;  // ObjectChain::near_before
    uint32_t points_before = 0;
    bool hidden = true;           // not reported: unconfirmed, or kFoliageObject (recordVerdicts())
    bool foliage = false;         // kFoliageObject
    bool hidden_before = false;   // ObjectChain::hidden_before
    bool foliage_before = false;  // ObjectChain::foliage_before
    Eigen::Vector3f centre = Eigen::Vector3f::Zero();  // the track's smoothed centre (TrackMemory::centre_smoothing)
    bool seen_through = false;          // a takeover seen through a person's place (recordVerdicts())
    bool seen_through_dropped = false;  // and dropped as foliage: what is no larger does not continue it
  };
  std::vector<Seen> memory_, current_;
  std::vector<uint32_t> reported_;  // per reported object of the last confirm(): its index into memory_
  std::vector<Seen> ended_;    // the last frames of ended tracks near sway, for ObjectChain::flicker
  std::vector<uint8_t> drop_;  // per cluster: not confirmed
  std::vector<int> hits_;      // per reported object: its chain length
  std::vector<ObjectChain> chains_;  // per reported object: its chain's memory
  struct Pair
  {
    float d2;                  // squared distance of the box centres
    float d2_track;            // squared distance of this frame's box centre from the track's centre
    uint32_t current, earlier; // this frame's object, index into memory_
  };
  std::vector<Pair> pairs_;    // candidate track continuations of this frame
  std::vector<uint8_t> taken_; // per object of this frame: continues a track
  std::vector<int32_t> nearest_;  // per object of this frame: its nearest earlier object in memory_, -1
  std::vector<int> free_hits_;    // per object of this frame: the longest chain in its gate no object continues
  double last_stamp_ = -std::numeric_limits<double>::infinity();  // s, the last confirm() call's frame
};

}  // namespace livox_surveillance
