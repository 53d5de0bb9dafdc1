// Per-pixel Mixture-of-Gaussians background model over range on a spherical lattice, with persistence.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "livox_surveillance/spherical_projection.h"

namespace livox_surveillance
{

/// Tunables of the MoG model (all run-time reconfigurable; the lattice is fixed at construction).
struct BackgroundModelConfig
{
  double background_ratio = 0.89;    ///< T_bg: background = smallest weight-sorted prefix whose sum exceeds this
  double absorb_time = 30.0;         ///< s: a stopped object in front of a compact surface becomes background after this
  double match_sigmas = 2.0;         ///< a range matches a component within this many sigmas
  double initial_sigma = 0.3;        ///< m, sigma of a new component
  double min_sigma = 0.03;           ///< m, sigma floor at range 0 ...
  double min_sigma_per_metre = 0.003;///< ... growing with range (the sensor's noise grows with range)
  double compact_factor = 3.0;       ///< top sigma below compact_factor * sigma_floor(mu): compact, sole background
  double evidence_threshold = 0.1;  ///< 1/m: f_bg below this is foreground
  int neighbourhood = 1;             ///< closest-match search radius in pixels (0 = own pixel only)
  // Strong sway (issue 11): where the model has seen the surface move, a point the neighbourhood
  // does not explain is matched over a wider, range-aware region, against moving pixels only.
  int sway_radius = 6;               ///< px, largest half size of the wide match (0: off)
  double sway_reach = 0.6;           ///< m, lateral reach of the wide match: radius = reach / (range x pixel pitch), capped by sway_radius (also the recurring-foliage test's reach, TrackMemory::flicker_reach)
  double sway_hops = 0.5;            ///< a pixel is moving when this share of its background points matched only in another pixel
  /// An object (refined cluster) more than this share of whose points lie near a swaying surface
  /// (BackgroundModel::nearSwayingSurface()) is foliage and not reported (1: off). Measured in README "Strong sway".
  double sway_object_share = 0.5;
  /// ... unless the object has been followed for this many frames (its track: the confirmation
  /// chain continued one to one, SpatialRefinement::ObjectChain; 0: every object is judged) ...
  int sway_object_hits = 10;
  /// ... and fewer than sway_object_share of its track's recent frames (an exponential share over
  /// about this many frames) were near a swaying surface (0: followed objects are never judged);
  /// a followed object only partly near in this frame is foliage above kPartlyNearTrackShare, and
  /// any followed object, young or not, near or not in this frame, above kNotNearTrackShare
  /// (isSwayingObject()).
  int sway_object_memory = 20;
  /// For the per-object test a pixel is moving when this share of its background points matched
  /// only elsewhere (a lower bar than sway_hops, which the per-point wide match keeps).
  double sway_object_hops = 0.15;
  /// Recurring foliage (SpatialRefinement::ObjectChain::flicker): an object followed fewer than
  /// sway_object_hits frames more than sway_flicker_share of whose points lie near a swaying
  /// surface is foliage too when at least sway_flicker_count short tracks (followed fewer than
  /// sway_object_hits frames, partly near a swaying surface) ended within its clustering tolerance
  /// plus sway_reach (a swing leaves its fragment anywhere in its span) in the last
  /// sway_flicker_time s (0: off). Measured in README "Strong sway".
  double sway_flicker_time = 5.0;
  int sway_flicker_count = 3;
  double sway_flicker_share = 0.2;
  /// px: the largest half size of the recurring-foliage test's wider window (range-aware as
  /// sway_reach): an object more than sway_object_share of whose points lie near a swaying surface
  /// in it counts as partly near too. A canopy near the sensor swings over more pixels than
  /// sway_radius spans (0.5 m at 10 m: 25 px). At most sway_radius (0): the narrow window only.
  /// Measured in README "Strong sway".
  int sway_flicker_radius = 16;
  /// s: foliage places (BackgroundSegmenter). For the per-object foliage tests, a point within the
  /// neighbourhood of a pixel where the foliage tests dropped a young object between 1 s and this
  /// long ago, at a range within sway_reach of that object's return there, counts as near a
  /// swaying surface (0: off). Recorded only for objects clear of every object still reported, in
  /// pixels whose sway record shows some motion. Once the model has settled, a canopy in a strong
  /// wind leaves its fragments where earlier ones were dropped. Off by default: 10 s halves the
  /// settled windy false objects but cost held-out city_center recall up to 0.017, calm or not.
  /// Measured in docs/strong_sway.md "Foliage places".
  double sway_place_time = 0.0;
  /// Recurring surfaces (BackgroundModel::recurrence()): for an object followed fewer than
  /// sway_object_hits frames, a point also counts as near a swaying surface when a moving pixel of
  /// the window (as nearSwayingSurface()) holds a component outside the background with at least
  /// this weight, matched at least BackgroundModel::kRecurMatches times, more than sway_recur_share
  /// of whose matches came right after the pixel had returned another surface, within sway_reach of
  /// the point's range (0: off). Once the model has settled, the compact surface behind a canopy is
  /// its pixels' sole background, and what the canopy covers only at the ends of its swing is a
  /// weaker component there that comes and goes swing after swing; a waiting tram or van builds
  /// one too, but it is matched hit after hit while it waits. Measured in docs/strong_sway.md "Recurring surfaces".
  double sway_recur_weight = 0.25;
  double sway_recur_share = 0.5;  ///< see sway_recur_weight
  /// Recurring surfaces on followed tracks: an object followed sway_object_hits frames or more is
  /// foliage in this frame, whatever its track's history, when more than this share of its points
  /// lie near a recurring surface (sway_recur_weight, which must be on; 1: off). A person's track
  /// whose person has gone is often continued by what a canopy leaves at the end of its swing,
  /// and the person's history would report it; people's own points hardly ever lie near a
  /// recurring surface. Measured in docs/strong_sway.md "Recurring surfaces on followed tracks".
  double sway_recur_track_share = 0.5;
  /// Recurring surfaces where foliage keeps ending: an object followed fewer than sway_object_hits
  /// frames where sway_flicker_count short tracks ended (ObjectChain::flicker, the recurring-foliage
  /// test) is foliage when more than this share of its points lie near a swaying or a recurring
  /// surface (sway_recur_weight, which must be on; 1: off). A bush near the sensor leaves fragments
  /// that take in the car parked behind it; a sixth to a half of their points lie near the bush's
  /// recurring surface, few near its swaying one. Measured in docs/strong_sway.md "Recurring
  /// surfaces where foliage keeps ending".
  double sway_recur_flicker_share = 0.2;
  /// Track handovers (TrackMemory::handover_gap), in clustering tolerances at the object's range:
  /// an object more than sway_object_share of whose points lie near a swaying surface does not
  /// continue a track whose last object was not, unless their boxes lie within this many
  /// tolerances of each other; it starts a track of its own, judged as a young one (0: off). When
  /// a person walks behind a canopy and is hidden, the canopy's fragment within the gate would
  /// take over the person's track, and with it the person's history of frames not near a swaying
  /// surface. An object more than sway_flicker_share of whose points lie near one (partly near)
  /// is held to the same gap when that last object was at most sway_handover_width long. An object
  /// near or partly near continuing a track whose last object, at most sway_handover_width long,
  /// was near and still reported (a person walking through foliage's reach, then hidden under a
  /// crown) is held to twice the gap. And foliage that took over a person's track (near or partly
  /// near, no smaller than the person's last object, its nearest return beyond theirs by more than
  /// this many tolerances) and was dropped as foliage is not continued by an object no larger: the
  /// planter that showed behind a walker who went into its reach. Measured in docs/strong_sway.md
  /// "Track handovers", "Partly near handovers", "Handovers from a person near foliage" and
  /// "Takeovers seen through a person's place".
  double sway_handover_gap = 1.0;
  /// Track handovers by size (TrackMemory::handover_shrink), a share: an object more than
  /// sway_object_share of whose points lie near a swaying surface does not continue a track whose
  /// last object was not either when it has fewer than this share of that object's points (0:
  /// off). Where a person is hidden behind foliage, or splits from a planter they merged with, the
  /// foliage's fragment left in their place is smaller and its box touches theirs. Only for a last
  /// object at most sway_handover_width long along the sensor's x and y. Measured in docs/strong_sway.md
  /// "Smaller near parts".
  double sway_handover_shrink = 0.4;
  /// m, see sway_handover_shrink (and sway_handover_gap for partly-near objects): a person, or a
  /// person merged with a planter; not the segments of a tram passing behind trees at 60 m, whose
  /// sizes and places vary from frame to frame.
  double sway_handover_width = 1.5;
  /// Leaving foliage, a multiple: a track followed fewer than sway_object_hits frames and never
  /// reported before (each earlier object not confirmed yet or dropped as foliage, one of them
  /// near a swaying surface or dropped as foliage; near in every earlier frame or where a short
  /// foliage track ended) stays foliage for the first frame every foliage test passes it, when it
  /// has at most this multiple of its previous object's points (0: off).
  /// A canopy's fragment at the end of its swing shrinks or keeps its size as it leaves the tests'
  /// reach, and its track ends a frame later; a person stepping out of foliage grows. Measured in
  /// docs/strong_sway.md "Leaving foliage" and "Leaving foliage, whatever dropped it".
  double sway_hold_growth = 1.0;
  /// Leaving foliage where foliage keeps ending, a count of short foliage tracks: where at least
  /// this many ended (ObjectChain::flicker, as sway_flicker_count counts them), the hold
  /// (sway_hold_growth) also takes a track none of whose earlier objects was near a swaying
  /// surface or dropped as foliage, all of them unconfirmed (0: off). The bush 10 m from the
  /// courtyard's sensor leaves fragments there that are new in their first frame (nothing earlier
  /// in their gate, so unconfirmed) and not near a swaying surface, and that shrink in their
  /// second, the frame they would be reported in. A person stepping out there grows as they come
  /// out. Measured in docs/strong_sway.md "Leaving foliage where foliage keeps ending".
  int sway_hold_flicker_count = 3;
  /// Split from foliage where foliage keeps ending, a share: a new track (its first frame) where a
  /// short foliage track ended (ObjectChain::flicker at least 1) is foliage, whatever this frame
  /// says, when its nearest earlier object was on a track near a swaying surface in more than this
  /// share of its frames (ObjectChain::split_share; 1: off) and it has no more points than that
  /// object (ObjectChain::split_points). A crown's fragment splitting off the crown's track beside
  /// where its fragments keep ending is not near a swaying surface in its first frame when it
  /// splits off at the far end of its swing; a person stepping out from behind the crown is larger
  /// than the fragment they leave. Needs sway_flicker_time > 0 (else no flicker is counted).
  /// Measured in docs/strong_sway.md "Split from foliage where foliage keeps ending".
  double sway_split_flicker_share = 0.8;
  /// New beside a person, m (TrackMemory::beside_width): a new track where a short foliage track
  /// ended (ObjectChain::flicker; needs sway_flicker_time > 0), whose nearest earlier object was at
  /// most this long along the sensor's x and y and had more than 1 / sway_handover_shrink times its
  /// points, is confirmed only by an earlier object no object of this frame continues (0: off;
  /// sway_handover_shrink 0 too). A crown's fragment of a few points that shows beside a person
  /// walking under the crown lies in the wide confirmation gate of the person's chain; the
  /// person's own object continues that chain, so the fragment was not seen before and waits for
  /// its second frame, as any new object does. A person splitting off another person, or off the
  /// foliage they merged with, keeps a larger share of the points. The width is
  /// sway_handover_width's person: the segments of a tram passing behind trees split off a longer
  /// object and stay confirmed by its chain. So waits, where foliage ended, a new track a metre
  /// above such an object whatever its points, and one whose longest chain in its gate was not
  /// confirmed itself. Measured in docs/strong_sway.md "New beside a person" and "New above a
  /// person, new beside a new object".
  double sway_beside_width = 1.5;
  /// Swing tips learnt from drops (BackgroundSegmenter): a point of an object dropped as foliage
  /// that lies near a swaying surface (nearSwayingSurface()) and matches a component of its own
  /// pixel outside the background, matched at least BackgroundModel::kTipMatches times, whose
  /// recurrence() is above this share (it comes and goes) counts for its pixel's sway record as a
  /// background point found only in another pixel (a wander).
  /// The pixels a bush near the sensor covers only at the far end of a 0.5 m swing see its leaves
  /// as foreground, never as background, so their record never showed motion and the wide match
  /// never covered them. 1: off. Needs sway_recur_weight > 0 (else no recurrence is learnt).
  /// Measured in docs/strong_sway.md "Swing tips learnt from drops" and "Swing tips from a
  /// component's third match".
  double sway_drop_recur_share = 0.5;
  double recover_weight = 0.04;      ///< a weaker component behind the background with this weight still counts
  /// Pore returns (BackgroundModel::poreReturn()): a return farther than its pixel's top background
  /// surface is background when, in the same frame, a return within this many pixels (0: the own
  /// pixel only) matched that pixel's own top surface and that surface lies in front of the return:
  /// the ray went through a gap of a surface that is still there. -1: off.
  int pore_radius = 1;
  /// Pore returns against the surface beyond (BackgroundModel::poreReturn()): when no return
  /// around it saw the front in the same frame, a return behind its pixel's top surface is
  /// background too when it lies on the surface seen beyond the front on both sides of it: a
  /// plane fitted to the nearest pixels (within this many along the point's row and the rows
  /// above and below) whose background lies nearer the return than the front. A vehicle passing
  /// behind a canopy is nearer than that surface and stays foreground. 0: off (pore_radius -1
  /// switches both off). Measured in README "Pore returns against the surface beyond".
  int pore_reach = 128;
  double max_time_step = 1.0;        ///< s: larger forward gaps (and any backward jump) advance the clock by one frame
  double warmup_time = 3.0;          ///< s of model time during which a never-seen pixel learns its first frame at once

  /// @brief Empty when usable, else a message naming the bad value.
  std::string validate() const;
  /// @brief Learning rate per second derived from absorb_time: a compact surface seen behind a
  /// stopped object keeps exp(-rate * t) of its weight, so the object overtakes it at absorb_time.
  double ratePerSecond() const;
};

/// What BackgroundModel::advanceClock() did with a frame time.
struct ClockReport
{
  bool backward = false;   ///< the time went back (bag loop, driver restart)
  bool gap = false;        ///< the time went forward by more than max_time_step
  double jump = 0.0;       ///< s, the raw step that was replaced
};

/// Stauffer-Grimson MoG over range, 5 components per pixel. A pixel's state is one 128-byte record
/// (two cache lines: the first holds what evidence() reads, the weights, means and sigmas; the second
/// what update() adds), and the sway record's share of hops a dense array beside it (the window
/// scans read it for every pixel of their windows and reject most pixels on it). Only pixels hit by
/// a frame are touched: nothing passes over the whole lattice per frame.
///
/// Learning is in time, not in hits: each update uses rate a = 1 - exp(-dt / (tau * n)) where dt
/// is the time since the pixel was last hit and n the number of points in the pixel this frame,
/// so a pixel at the centre of the NRCS rosette (hit 17x more often than one at the edge) forgets
/// at the same speed per second, and absorb_time means seconds everywhere.
class BackgroundModel
{
public:
  static constexpr int kComponents = 5;
  static constexpr int kBeyondPerSide = 6;  ///< onSurfaceBeyond(): pixels per row and side
  static constexpr int kBeyondMin = 6;      ///< onSurfaceBeyond(): pixels needed for the plane
  static constexpr uint32_t kFileVersion = 3;  ///< 2 added the sway record, 3 the recurrence; older files still load
  /// Matches a component needs before its recurrence() counts (BackgroundModelConfig::sway_recur_weight):
  /// a new component starts as an arrival (recurrence 1), and a few matches do not tell a surface
  /// that comes and goes from one that arrived and stays (5 cost city_center's calm recall 0.005
  /// over five minutes, 10 cost 0.001; docs/strong_sway.md "Recurring surfaces").
  static constexpr int kRecurMatches = 10;
  /// Matches a component needs before onRecurringComponent() counts it: a vehicle's new component
  /// starts as an arrival (recurrence 1) and would pass after one hit. Fewer than kRecurMatches,
  /// since what the swing tips teach the sway record is wanted early (at 10 two fragments of the
  /// street's foliage came back in five minutes; docs/strong_sway.md "Swing tips from a
  /// component's third match").
  static constexpr int kTipMatches = 3;

  /// @throws std::invalid_argument for an invalid lattice or configuration.
  BackgroundModel(const LatticeSpec& lattice, const BackgroundModelConfig& config);

  /// @brief Replaces the tunables. @throws std::invalid_argument when invalid (the old ones stay).
  void setConfig(const BackgroundModelConfig& config);
  const BackgroundModelConfig& config() const { return config_; }
  const LatticeSpec& lattice() const { return lattice_; }
  int width() const { return lattice_.width; }
  int height() const { return lattice_.height; }
  int pixelCount() const { return lattice_.width * lattice_.height; }

  /// @brief Forgets everything (all pixels unseen, clock 0).
  void reset();

  /// @brief Advances the model clock to a frame at @p time_s. Forward steps above max_time_step and
  /// backward steps are replaced by the last normal step, so a looping bag or a paused driver
  /// neither freezes nor flushes the model.
  ClockReport advanceClock(double time_s);
  double clock() const { return clock_; }

  /// @brief Background evidence f_bg(d) = sum over background components of w_i N(d; mu_i, sigma_i)
  /// at pixel @p p (1/m). Components behind the background (mean farther than the top one) with
  /// at least recover_weight also count: a lidar cannot see through a solid object, so seeing the
  /// remembered surface behind means the object that covered it has gone.
  float evidence(int p, float d) const;

  /// @brief True when range @p d matches the top background component of pixel @p p (within
  /// match_sigmas x its sigma): the pixel's established surface was seen.
  bool onTopSurface(int p, float d) const;

  /// @brief Pore returns: true when @p d lies farther than the top background surface of pixel @p p
  /// (beyond match_sigmas x its sigma) and a pixel q within pore_radius of p whose @p front_seen
  /// flag is set (a return of this frame matched q's own top surface: onTopSurface()) has that
  /// surface in front of @p d too. A lidar cannot see through a solid surface: a return from behind
  /// a surface still seen around it in the same frame came through a gap of it (foliage, a hedge,
  /// the edge of a bush: the ground or the facade behind, at whatever depth the gap lets the ray
  /// go), not from an object in front of the background. An object in front is nearer and never
  /// qualifies; where the front surface has gone (a car or a person that stood there and left) no
  /// return matches it any more, so what appears behind it stays foreground.
  /// @p front_seen: one flag per pixel, for this frame.
  /// Where no flagged pixel is found, the surface beyond decides (pore_reach: onSurfaceBeyond()).
  bool poreReturn(int p, float d, const uint8_t* front_seen) const;
  /// @brief True when @p d, a return behind the top surface of pixel @p p, lies on the surface
  /// seen beyond that front on both sides of it: a plane (inverse range linear in the ray's
  /// direction, exact for any plane) fitted to the nearest kBeyondPerSide pixels on each side in
  /// the point's row and the rows above and below, within pore_reach columns, whose top background
  /// lies nearer @p d than the front. False when fewer than kBeyondMin pixels, only one side or
  /// only one row are found (one row's rays fix the plane's tilt across rows only through their
  /// curvature), or when any of them lies off the plane by more than twice its gate (more than one
  /// surface behind: no prediction). The tolerance is match_sigmas x their mean sigma plus half the
  /// plane's range span over one pixel row (at grazing incidence a pixel's returns spread in range).
  /// False too for a pixel without background or a @p d not behind its top surface.
  bool onSurfaceBeyond(int p, float d) const;

  /// Where neighbourhoodEvidence() / swayEvidence() found the background of a point.
  enum Match : uint8_t
  {
    kNoMatch = 0,    ///< foreground: not recorded in the sway record
    kOwnPixel = 1,   ///< the point's own pixel
    kElsewhere = 2,  ///< another pixel of the neighbourhood or of the wide sway match
    kUnknown = 3,    ///< background found elsewhere while the own pixel has no background yet (not recorded)
  };

  /// @brief The largest evidence() over the (2r+1)^2 neighbourhood, own pixel first (edges of
  /// swaying leaves fall into neighbouring pixels from frame to frame). @p where (optional)
  /// receives kOwnPixel when the own pixel's evidence reaches evidence_threshold, else kElsewhere
  /// when a neighbour's does (kUnknown when the own pixel has no background yet), else kNoMatch.
  float neighbourhoodEvidence(int p, float d, Match* where = nullptr) const;

  /// @brief Strong sway: when @p p is moving(), the largest evidence() at range @p d over the
  /// moving() pixels within the range-aware radius of @p p (sway_reach / (d x pixel pitch), at
  /// most sway_radius, beyond the neighbourhood); 0 otherwise. Only where the history shows motion
  /// is a point matched this way, so a person in front of a wall or on open ground is never
  /// matched far away, and one in front of a canopy only at the canopy's own ranges.
  float swayEvidence(int p, float d) const;

  /// @brief Strong sway, per object (BackgroundSegmenter): true when a pixel whose sway record
  /// reaches sway_object_hops (a lower bar than moving()'s sway_hops) within the
  /// range-aware window of @p p (the neighbourhood, widened to sway_reach / (d x pixel pitch) px,
  /// at most sway_radius) holds a background component whose mean lies within
  /// sway_reach of @p d: the point lies where a swaying surface reaches, laterally and along the
  /// line of sight. Unlike swayEvidence() it does not need the point's own pixel to be moving (a
  /// canopy seen against a wall or the sky at the far end of its swing) nor a match within the
  /// components' sigmas (a canopy swinging along the line of sight). @p radius (>= 0) replaces
  /// sway_radius as the window's largest half size (BackgroundModelConfig::sway_flicker_radius).
  bool nearSwayingSurface(int p, float d, int radius = -1) const;

  /// @brief Recurring surfaces (BackgroundModelConfig::sway_recur_weight): true when a moving pixel
  /// of nearSwayingSurface()'s window (at most sway_radius) holds a component outside its
  /// background set with at least sway_recur_weight, kRecurMatches matches and a recurrence()
  /// above sway_recur_share, whose mean lies within sway_reach of @p d. False when the test is off.
  bool nearRecurringSurface(int p, float d) const;

  /// @brief Swing tips learnt from drops (BackgroundModelConfig::sway_drop_recur_share): true when
  /// a component of pixel @p p outside its background set, with at least kTipMatches matches and a
  /// recurrence() above sway_drop_recur_share, matches @p d (within match_sigmas x its sigma): @p d
  /// is a surface that comes and goes in its own pixel. False when the rule is off (1) or no
  /// recurrence is learnt (sway_recur_weight 0).
  bool onRecurringComponent(int p, float d) const;

  /// @brief Recurrence of component @p k of pixel @p p: the share of its matches (exponential over
  /// about ten) that came right after the pixel's previous return matched another component (or
  /// none). A surface that comes and goes with the swing of a canopy arrives anew at most of its
  /// hits; a vehicle waiting in front of the background is matched hit after hit. 1 for a new component.
  float recurrence(int p, int k) const { return px_[static_cast<size_t>(p)].recur[k]; }

  /// @brief The sway record of pixel p: a pixel is moving when sway_hops of its background points
  /// matched only in another pixel (leaves hop between pixels; a wall, the ground or a car hardly
  /// ever do). Learnt from points that end up background only: people and weather never teach it.
  bool moving(int p) const { return hops_[p] >= config_.sway_hops; }
  /// @brief Share of pixel p's background points that matched only in another pixel (the sway record).
  float hops(int p) const { return hops_[p]; }
  /// @brief Number of background points in pixel p's sway record (saturates at 65535).
  int swaySamples(int p) const { return px_[static_cast<size_t>(p)].sway_count; }

  /// @brief Asks the CPU to start loading pixel @p p's model state (the model is tens of MB, far
  /// larger than the caches): call it a few pixels ahead of evidence() or update().
  /// @p sway_record false: the components only (the record's first cache line: what evidence()
  /// reads; labelling needs the sway record only for the few points their own pixel does not
  /// explain, and two more cache lines per point made the labelling half as slow again); true
  /// adds the second line and the sway record, which update() reads.
  void prefetch(int p, bool sway_record = true) const
  {
    const PixelState* s = &px_[static_cast<size_t>(p)];
    __builtin_prefetch(s);
    if (!sway_record)
      return;
    __builtin_prefetch(reinterpret_cast<const char*>(s) + 64);
    __builtin_prefetch(&hops_[static_cast<size_t>(p)]);
  }

  /// @brief Stauffer-Grimson update of pixel @p p with the @p n ranges that fell into it this frame.
  /// @p matched (optional, one per range) says how each was labelled (Match): the background ones
  /// update the sway record (hops()), at the model's learning rate.
  void update(int p, const float* ranges, int n, const uint8_t* matched = nullptr);

  /// @brief Mean of the strongest component, NaN for an unseen pixel.
  float backgroundRange(int p) const
  {
    const PixelState& s = px_[static_cast<size_t>(p)];
    return s.weight[0] > 0.f ? s.mean[0] : kNaN;
  }
  /// @brief The dense background range image (CV_32FC1, m, NaN where unseen). Full pass: for display.
  void backgroundImage(cv::Mat* out) const;

  /// @brief Fraction of the lattice that has been seen at least once (kept incrementally).
  double coverage() const { return static_cast<double>(seen_pixels_) / pixelCount(); }
  /// @brief Bytes of model state per lattice pixel in a model file (save()).
  static size_t bytesPerPixel();
  /// @brief Bytes of model state per lattice pixel in memory (the file's and the derived
  /// backgroundCount(), padded to two cache lines, and the dense sway record beside them).
  static size_t memoryPerPixel();

  /// Read access for tests and tools (component k of pixel p, sorted by weight, k = 0 strongest).
  float weight(int p, int k) const { return px_[static_cast<size_t>(p)].weight[k]; }
  float mean(int p, int k) const { return px_[static_cast<size_t>(p)].mean[k]; }
  float sigma(int p, int k) const { return px_[static_cast<size_t>(p)].sigma[k]; }
  /// @brief Number of components in the background set of pixel p (0 when unseen). Kept per pixel
  /// by update(), load() and setConfig(): the match windows read it for every pixel they scan.
  int backgroundCount(int p) const { return px_[static_cast<size_t>(p)].background_count; }
  /// @brief Sigma floor at range d.
  float sigmaFloor(float d) const
  {
    return static_cast<float>(config_.min_sigma + config_.min_sigma_per_metre * d);
  }

  /// @brief Writes the model to @p path atomically (temporary file in the same folder, fsync, rename).
  /// @return empty on success, else a message naming the path and the problem.
  std::string save(const std::string& path) const;

  /// @brief Loads a model written by save(). On any problem (missing, truncated, corrupt, other
  /// version or lattice) the model is reset and a message returned; a bad existing file is renamed
  /// to PATH.bad-<unix time> so it is kept for inspection but never loaded again.
  std::string load(const std::string& path);

  bool operator==(const BackgroundModel& o) const;

private:
  static constexpr float kNaN = __builtin_nanf("");
  // One pixel's state (the file keeps the arrays of the structure-of-arrays layout it always had:
  // save() and load() convert). Components sorted by weight, k = 0 strongest.
  struct alignas(64) PixelState
  {
    // first cache line: what evidence() and the match windows read
    float weight[kComponents];
    float mean[kComponents];
    float sigma[kComponents];
    uint8_t background_count;   // backgroundCount(): derived from the components and the config, not saved
    uint16_t sway_count;        // points in the sway record (caps its early rate, as matches does)
    // second cache line: what update() adds
    double last_hit;            // model clock of the last update, < 0 when unseen
    float last_surface;         // mean of the component the last return matched (NaN before the first)
    uint16_t matches[kComponents];  // matches per component: caps the early learning rate
    float recur[kComponents];   // recurrence() per component
  };
  static_assert(sizeof(PixelState) == 128, "a pixel's state is two cache lines");
  struct Columns;  // the file's arrays (save(), load())
  Columns columns() const;
  void setColumns(const Columns& c);
  float componentDensity(const PixelState& s, int k, float d) const;
  int countBackground(int p) const;  // what backgroundCount() keeps
  void refreshBackgroundCounts();     // every pixel's, after load() or setConfig()

  LatticeSpec lattice_;
  BackgroundModelConfig config_;
  double tau_ = 0.0;              // s, 1 / ratePerSecond()
  double clock_ = 0.0;            // s, model time (sum of accepted steps)
  double last_time_ = 0.0;        // s, the last frame time given to advanceClock()
  double last_step_ = 0.1;        // s, the last accepted step, replaces abnormal ones
  bool has_time_ = false;
  uint64_t seen_pixels_ = 0;
  std::vector<PixelState> px_;  // per pixel
  // Sway record, per pixel: share of background points matched only elsewhere (moving(), hops()).
  std::vector<float> hops_;
  /// The window scan of nearSwayingSurface() / nearRecurringSurface(): @p recurring picks which
  /// components of the moving pixels count (a template: the scan is the foliage test's hot loop).
  template <bool recurring>
  bool nearMovingSurface(int p, float d, int radius) const;
  /// Unit ray of the centre of pixel @p p: SphericalProjection::pixelDirection() from the
  /// per-column / per-row tables.
  Eigen::Vector3d rayOf(int p) const;
  /// Bytes of the arrays a model file holds: version 1 without the sway record and the
  /// recurrence, version 2 without the recurrence (save() writes both, load() checks the header).
  uint64_t payloadBytes(bool with_sway, bool with_recur) const;
  /// The same per pixel (bytesPerPixel() is a version-3 file's).
  static size_t fileBytesPerPixel(bool with_sway, bool with_recur);
  float pitch_azimuth_ = 0.f, pitch_elevation_ = 0.f;  // rad per column / row
  std::vector<double> cos_az_, sin_az_, cos_el_, sin_el_;  // per column / row, of its centre (onSurfaceBeyond())
};

}  // namespace livox_surveillance
