// The per-frame segmentation pipeline and the labelled-cloud helpers.
#include "livox_surveillance/background_segmenter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <time.h>

namespace livox_surveillance
{

std::string SegmenterConfig::validate() const
{
  std::string e = model.validate();
  if (e.empty())
    e = refinement.validate();
  if (e.empty())
    e = noise.validate();
  if (e.empty() && (max_points < 1 || max_points > 100000000))
    e = "max_points must be in [1, 100000000], got " + std::to_string(max_points);
  return e;
}

BackgroundSegmenter::BackgroundSegmenter(const LatticeSpec& lattice, const SegmenterConfig& config)
  : config_(config)
  , projection_(lattice)
  , model_(lattice, config.model)
  , refinement_(lattice.width, lattice.height)
  , noise_(lattice)
  , count_(static_cast<size_t>(lattice.width) * lattice.height, 0)
  , start_(static_cast<size_t>(lattice.width) * lattice.height, 0)
  , front_seen_(static_cast<size_t>(lattice.width) * lattice.height, 0)
  , place_range_(static_cast<size_t>(lattice.width) * lattice.height, 0.f)
  , place_clock_(static_cast<size_t>(lattice.width) * lattice.height, -std::numeric_limits<double>::infinity())
{
  const std::string e = config.validate();
  if (!e.empty())
    throw std::invalid_argument(e);
}

void BackgroundSegmenter::setConfig(const SegmenterConfig& config)
{
  const std::string e = config.validate();
  if (!e.empty())
    throw std::invalid_argument(e);
  model_.setConfig(config.model);
  config_ = config;
}

void BackgroundSegmenter::reset()
{
  model_.reset();
  noise_.reset();
  refinement_.forgetObjects();
  frame_id_.clear();
  clear_share_ = -1.0;
  std::fill(place_clock_.begin(), place_clock_.end(), -std::numeric_limits<double>::infinity());
}

static_assert(kNoiseThick == kVolumeInside && kNoiseSurface == kVolumeSurface,
              "the noise filter's mask is the refinement's volume mask");

namespace
{
constexpr size_t kAhead = 8;  // points of prefetch distance: the model is far larger than the caches
// Foliage places (BackgroundModelConfig::sway_place_time), measured in docs/strong_sway.md "Foliage places":
// a place counts from this age on (s): a person dropped by mistake has walked on by then (1.2 m at
// a walk), and the test never feeds on the drops of the frames just before.
constexpr double kPlaceDelay = 1.0;
// A place is recorded only in a pixel whose own sway record shows some motion (returns there
// matched only in another pixel now and then): a waiting tram's flat side, dropped in fragments
// beside a tram stop's thin roof, shows none; a crown's edge, seen at the end of its swing, does.
constexpr float kPlaceHops = 0.02f;
// ... and only for an object farther than this many clustering tolerances (at its nearest range)
// from every object still reported: a fragment beside a reported object may be part of it.
constexpr float kPlaceClearance = 2.f;
}  // namespace

bool isSwayingObject(const SpatialRefinement::ObjectChain& h, const BackgroundModelConfig& model)
{
  // An object followed one to one for sway_object_hits frames (its track, not the shared chain: a
  // leaf beside a walker continued the walker's chain and was exempt) is not judged by this frame
  // alone: a person walking past trees is followed from frame to frame, what foliage leaves comes
  // and goes. It is still foliage when most of its track's recent frames (sway_object_memory) were
  // near a swaying surface: fragments that recur in place form tracks too. Such a track only
  // partly near in this frame is foliage at a higher bar (kPartlyNearTrackShare, above
  // sway_object_share): a canopy's track is near in most frames and partly near in some, a
  // person's walking past a tree near in few; at sway_object_share itself city_center's calm
  // recall fell by 0.008 over five minutes, at 0.6 by 0.003 (docs/strong_sway.md "Partly near, mostly near").
  // A short track partly near a swaying surface (kPartlyNearSway: a lower bar, or the wider window
  // of sway_flicker_radius) is foliage where short tracks keep ending, swing after swing
  // (ObjectChain::flicker): the fragments a canopy leaves in a strong wind where its record is
  // weak (near canopies, whose swing spans more pixels than the window; the lower edge of a
  // crown). (sway_flicker_time 0: confirm() counts nothing, every flicker stays 0.)
  // Whatever this frame says, a track near a swaying surface in more than kNotNearTrackShare of
  // its frames is foliage: a canopy's fragment at the edge of its record, judged near frame after
  // frame, is judged partly near or not near in the frame its swing leaves the record's reach (a
  // young track's share is the mean over its frames). The bars rise as this frame's evidence
  // weakens (near 0.5, partly near 0.6, not near 0.8), so weaker evidence never drops more; a
  // person walking out of a bush after lurking in it for a long time (dropped while inside) stays
  // dropped for about four frames more (docs/strong_sway.md "Leaving the reach"; the bar: mostlyNearTrackShare()).
  // A new track partly near a swaying surface whose nearest earlier object was on a track near
  // one in most of its frames (ObjectChain::split_share above sway_object_share) split off that
  // track: a canopy's fragment beside the canopy's (the courtyard's crown at 35 m leaves one each
  // few swings, on a chain alive for minutes); a person's part splitting off the person's track,
  // or a person stepping out beside a dropped fragment, is judged by their own track from the
  // next frame on (docs/strong_sway.md "Split from foliage").
  // Where short foliage tracks ended (ObjectChain::flicker), a new track split off a track near in
  // more than sway_split_flicker_share of its frames, with no more points than the object it split
  // from (ObjectChain::split_points), is foliage even when it is not near a swaying surface at all:
  // a crown's fragment splitting off at the far end of its swing, beyond the sway record's reach,
  // is a piece of what it split from. A person stepping out from behind the foliage there is
  // larger than the fragment they leave, as the hold's growth test has it (leavingFoliage()), and
  // is judged by their own track from their second frame on (docs/strong_sway.md "Split from
  // foliage where foliage keeps ending").
  // (A young track never reported before that the tests here and dropRecurringObjects() pass is
  // held for one frame while it does not grow: holdLeavingFoliage().)
  const float share = static_cast<float>(model.sway_object_share);
  const bool mostly_near_track = model.sway_object_hits > 0 && h.sway_share > mostlyNearTrackShare(model);
  const bool split_partly_near = h.partly_near && h.split_share > share;
  const bool split_where_ending = h.flicker >= 1 &&
                                  h.split_share > static_cast<float>(model.sway_split_flicker_share) &&
                                  h.points <= h.split_points;
  const bool split_from_foliage = h.track == 1 && (split_partly_near || split_where_ending);
  if (isYoungTrack(h, model))
    return h.sway_now || (h.partly_near && h.flicker >= model.sway_flicker_count) || mostly_near_track ||
           split_from_foliage;
  if (model.sway_object_memory <= 0)
    return false;
  if (h.sway_now)
    return h.sway_share > share;
  return mostly_near_track || (h.partly_near && h.sway_share > std::max(share, kPartlyNearTrackShare));
}

int BackgroundSegmenter::tagOffset(const PointLayout& layout, SegmentationResult* res)
{
  if (!config_.noise.tag_filter)
    return -1;
  const int ti = layout.find("tag");
  if (ti >= 0 && layout.fields[ti].datatype == kUint8 && layout.fields[ti].count == 1)
    return static_cast<int>(layout.fields[ti].offset);
  res->tag_missing = true;
  if (!warned_no_tag_)  // clouds of other drivers: one warning, then the rest of the pipeline as usual
  {
    warned_no_tag_ = true;
    res->message = ti < 0 ? std::string("cloud has no 'tag' field (not from a Livox driver?): tag filter skipped; "
                                        "this warning is given once")
                          : std::string("cloud's 'tag' field is ") + fieldTypeName(layout.fields[ti].datatype) +
                                ", expected UINT8: tag filter skipped; this warning is given once";
  }
  return -1;
}

void BackgroundSegmenter::project(const uint8_t* data, size_t n, uint32_t step, const XyzOffsets& xyz,
                                  int tag_offset, SegmentationResult* res)
{
  // Pixel and range per point, and the frame's hit pixels with their point counts.
  pixel_of_point_.assign(n, -1);
  range_.assign(n, 0.f);
  touched_.clear();
  for (size_t i = 0; i < n; ++i)
  {
    const uint8_t* pt = data + i * step;
    const float x = readAt<float>(pt, xyz.x), y = readAt<float>(pt, xyz.y), z = readAt<float>(pt, xyz.z);
    if (!isReturn(x, y, z))
    {
      ++res->invalid;
      continue;
    }
    if (tag_offset >= 0)
    {
      const uint8_t tag = pt[tag_offset];
      res->reserved_tags += (tag & 0xC0) != 0;
      if (tagDropped(config_.noise, tag))
      {
        ++res->tag_dropped;
        continue;
      }
    }
    const int32_t p = projection_.pixelOf(x, y, z);
    if (p < 0)
    {
      ++res->outside;
      continue;
    }
    pixel_of_point_[i] = p;
    range_[i] = std::sqrt(x * x + y * y + z * z);
    if (count_[p]++ == 0)
      touched_.push_back(p);
  }
}

void BackgroundSegmenter::label(SegmentationResult* res)
{
  // Against the model as it was before this frame.
  const float thr = static_cast<float>(config_.model.evidence_threshold);
  const size_t n = pixel_of_point_.size();
  matched_.assign(n, BackgroundModel::kNoMatch);
  const bool pores = config_.model.pore_radius >= 0;
  pore_candidates_.clear();
  for (size_t i = 0; i < n; ++i)
  {
    if (i + kAhead < n && pixel_of_point_[i + kAhead] >= 0)
      model_.prefetch(pixel_of_point_[i + kAhead], false);
    const int32_t p = pixel_of_point_[i];
    if (p < 0)
      continue;
    BackgroundModel::Match where;
    float f = model_.neighbourhoodEvidence(p, range_[i], &where);
    // Pore returns need to know which pixels saw their own top surface in this frame (read here,
    // while the pixel's model is in the cache: a separate pass over the points cost 1.3 ms a frame).
    if (pores && !front_seen_[p] && model_.onTopSurface(p, range_[i]))
      front_seen_[p] = 1;
    if (f < thr)
    {
      // Strong sway: a canopy that moved farther than the neighbourhood, matched where the model
      // has seen motion before (BackgroundModel::swayEvidence()).
      const float s = model_.swayEvidence(p, range_[i]);
      if (s >= thr)
      {
        f = s;
        where = model_.backgroundCount(p) > 0 ? BackgroundModel::kElsewhere : BackgroundModel::kUnknown;
      }
      else if (pores)
        pore_candidates_.push_back(static_cast<uint32_t>(i));  // judged once every pixel's flag is known
    }
    matched_[i] = where;
    res->evidence[i] = f;
    res->labels[i] = f < thr ? kForeground : kBackground;
  }
  if (!pores)
    return;
  for (uint32_t i : pore_candidates_)
    if (model_.poreReturn(pixel_of_point_[i], range_[i], front_seen_.data()))
    {
      // A return from behind a surface seen around it in this frame: through a gap of it, not an
      // object in front (BackgroundModel::poreReturn()). It carries the threshold as its evidence.
      matched_[i] = BackgroundModel::kOwnPixel;
      res->evidence[i] = thr;
      res->labels[i] = kBackground;
    }
  for (int32_t p : touched_)
    front_seen_[p] = 0;
}

void BackgroundSegmenter::visibility(size_t n, SegmentationResult* res)
{
  // The share of the frame's rays that came back from something real (the background or an
  // object: whatever the tag filter and the noise filters kept), against its clear-weather level:
  // fog and heavy rain turn those returns into no-returns or noise. Objects count as seen, so
  // traffic passing close to the sensor does not read as lost visibility.
  const size_t denominator = n - res->outside;
  if (denominator == 0)
    return;
  size_t matched = 0;
  const bool thick = thick_ > 0;  // points inside a volume (dust, spray) are not a real return either
  for (size_t i = 0; i < pixel_of_point_.size(); ++i)
    matched += pixel_of_point_[i] >= 0 && !(thick && noise_mask_[i] == kNoiseThick);
  const double share = static_cast<double>(matched) / denominator;
  if (clear_share_ < 0.0)
    clear_share_ = share;
  else if (share > clear_share_)
    clear_share_ += 0.2 * (share - clear_share_);  // clears quickly
  else if (share > 0.9 * clear_share_)
    clear_share_ += 0.01 * (share - clear_share_);  // drifts slowly with the scene, not with the weather
  res->visibility = clear_share_ > 0.0 ? std::min(1.0, share / clear_share_) : 1.0;
  const double warn = config_.noise.visibility_warn;
  if (res->visibility < warn)
  {
    res->visibility_low = true;
    std::ostringstream m;
    m << "visibility " << std::fixed << std::setprecision(2) << res->visibility << " below visibility_warn " << warn
      << ": the frame returned " << std::setprecision(0) << 100.0 * res->visibility
      << " % of the background returns of clear weather (fog, heavy rain, dust or a dirty window)";
    res->message += (res->message.empty() ? "" : "; ") + m.str();
  }
}

void BackgroundSegmenter::removeNoise(const uint8_t* data, uint32_t step, const XyzOffsets& xyz, int64_t stamp_ns,
                                      SegmentationResult* res)
{
  noise_mask_.clear();
  thick_ = 0;
  if (!config_.noise.dror && !config_.noise.volume && !config_.noise.persistence)
    return;
  res->noise_removed = noise_.apply(config_.noise, pixel_of_point_, range_, data, step, xyz, res->labels,
                                    stamp_ns * 1e-9, &noise_mask_);
  // Points inside a volume are judged per object by the refinement, which needs its clusters for
  // that; without them they are removed here, one by one.
  const bool per_object = config_.refinement.enabled && config_.refinement.cluster;
  for (size_t i = 0; i < noise_mask_.size(); ++i)
  {
    if (noise_mask_[i] == kNoiseNone || noise_mask_[i] == kNoiseSurface)
      continue;
    // Never learnt either way: a dust cloud must not become background.
    --count_[pixel_of_point_[i]];
    if (noise_mask_[i] == kNoiseThick && per_object)
    {
      ++thick_;
      continue;  // stays a candidate (label, vote and cluster) until its object is judged
    }
    // Noise leaves the frame: labelled background, never learnt, no vote in the refinement.
    res->noise_removed += noise_mask_[i] == kNoiseThick;
    res->labels[i] = kBackground;
    pixel_of_point_[i] = -1;
  }
}

template <typename Near>
bool BackgroundSegmenter::mostPointsNear(size_t c, double share, Near near_point) const
{
  // Object c's points (sway_points_), counted until the share is decided either way.
  const uint32_t first = sway_points_.begin[c], total = sway_points_.begin[c + 1] - first;
  const double bar = share * total;
  uint32_t near = 0;
  for (uint32_t j = 0; j < total; ++j)
  {
    near += near_point(sway_points_.points[first + j]);
    if (near > bar || near + (total - j - 1) <= bar)
      break;
  }
  return near > bar;
}

void BackgroundSegmenter::nearSwayingObjects(size_t n, const SegmentationResult& res)
{
  // Strong sway, per object: what the wide match leaves of a canopy in a strong wind are small
  // objects whose points lie where the canopy's surface reaches (a canopy seen at the far end of
  // its swing, against a wall or the sky, where its own pixels record no motion; or swinging along
  // the line of sight beyond the components' sigmas). A person in front of or beside foliage lies
  // nearer than sway_reach in front of it or beyond the window beside it, so most of its points
  // are not near a swaying surface. Judged on every kept cluster before confirmation, so that each
  // confirmation chain carries the history of the judgement.
  sway_flag_.clear();
  const size_t kept = res.refinement.clusters;
  if (kept == 0 || config_.model.sway_object_share >= 1.0 || config_.model.sway_radius <= 0)
    return;
  const std::vector<int32_t>& objects = refinement_.clusterOfPoint();
  sway_total_.assign(kept, 0);
  sway_near_.assign(kept, 0);
  sway_point_near_.assign(n, 0);
  for (size_t i = 0; i < n; ++i)
  {
    const int32_t c = objects[i];
    if (c < 0)
      continue;
    ++sway_total_[c];
    sway_point_near_[i] = atFoliagePlace(pixel_of_point_[i], range_[i]) ||
                          model_.nearSwayingSurface(pixel_of_point_[i], range_[i]);
    sway_near_[c] += sway_point_near_[i];
  }
  const double share = config_.model.sway_object_share;
  sway_flag_.assign(kept, kNotNearSway);
  for (size_t c = 0; c < kept; ++c)
    if (sway_near_[c] > share * sway_total_[c])
      sway_flag_[c] = kNearSway;
    else if (sway_near_[c] > config_.model.sway_flicker_share * sway_total_[c])
      sway_flag_[c] = kPartlyNearSway;
  // The recurring-foliage test's wider window (sway_flicker_radius), for the objects neither near
  // nor partly near in the narrow one: a canopy near the sensor swings over more pixels than
  // sway_radius spans, and what it leaves at the far end of its swing lies beyond that window
  // from any pixel whose record shows motion. More than sway_object_share of the points near in
  // it make the object partly near (the bar is a half, not sway_flicker_share: at 20 % a truck
  // passing under a tree was dropped whole, README "Strong sway"). Counted object by object, each
  // stopping once its share is decided either way (a truck under a tree would otherwise scan the
  // wide window for each of its thousands of points).
  const int wide = config_.model.sway_flicker_radius;
  if (wide <= config_.model.sway_radius || config_.model.sway_flicker_time <= 0.0)
    return;  // (the same window, or the test is off)
  sway_points_.build(objects, static_cast<int>(kept));  // the objects' points, grouped by object
  for (size_t c = 0; c < kept; ++c)
    if (sway_flag_[c] == kNotNearSway && mostPointsNear(c, share, [&](uint32_t i) {
          return sway_point_near_[i] || model_.nearSwayingSurface(pixel_of_point_[i], range_[i], wide);
        }))
      sway_flag_[c] = kPartlyNearSway;
}

bool BackgroundSegmenter::swingTip(size_t i) const
{
  // A point of a dropped foliage object, near a swaying surface, on a component of its own pixel
  // that comes and goes (BackgroundModel::onRecurringComponent()): the far end of a swing, which
  // its pixel sees as foreground only. Counted as a wander in the pixel's sway record, so that the
  // wide match covers it from then on. A waiting vehicle's component is matched hit after hit and
  // does not recur (docs/strong_sway.md "Swing tips learnt from drops").
  return i < sway_point_near_.size() && sway_point_near_[i] && model_.onRecurringComponent(pixel_of_point_[i], range_[i]);
}

bool BackgroundSegmenter::atFoliagePlace(int p, float d) const
{
  const double time = config_.model.sway_place_time;
  if (time <= 0.0 || p < 0)
    return false;
  const double now = model_.clock();
  const float reach = static_cast<float>(config_.model.sway_reach);
  const int r = config_.model.neighbourhood, w = projection_.width(), h = projection_.height();
  const int row = p / w, col = p % w;
  // by hand: a plain (2r+1)^2 window scan over two per-pixel arrays.
  for (int y = std::max(0, row - r); y <= std::min(h - 1, row + r); ++y)
    for (int x = std::max(0, col - r); x <= std::min(w - 1, col + r); ++x)
    {
      const int q = y * w + x;
      const double age = now - place_clock_[q];
      if (age >= kPlaceDelay && age <= time && std::fabs(place_range_[q] - d) <= reach)
        return true;
    }
  return false;
}

void BackgroundSegmenter::dropSwayingObjects(const uint8_t* data, uint32_t step, const XyzOffsets& xyz,
                                             SegmentationResult* res)
{
  const size_t kept = res->refinement.clusters;
  if (kept == 0 || sway_flag_.empty())
    return;
  sway_drop_.assign(kept, 0);
  bool any = false;
  const std::vector<SpatialRefinement::ObjectChain>& tracks = refinement_.objectChains();
  if (tracks.size() != kept)
  {
    // Confirmation off: every object judged by this frame alone (the flags are the reported objects').
    for (size_t c = 0; c < kept && c < sway_flag_.size(); ++c)
      any = (sway_drop_[c] = sway_flag_[c] == kNearSway) || any;
  }
  else
  {
    // The track's judgement: isSwayingObject() (measured: README "Strong sway").
    for (size_t c = 0; c < kept; ++c)
    {
      sway_drop_[c] = isSwayingObject(tracks[c], config_.model);
      any = any || sway_drop_[c];
    }
  }
  any = dropRecurringObjects(tracks, kept) || any;
  any = holdLeavingFoliage(tracks, kept) || any;
  if (!any)
    return;
  if (config_.model.sway_place_time > 0.0)
    recordFoliagePlaces(data, step, xyz, kept);
  res->refinement.sway_points = refinement_.dropClusters(sway_drop_, kSwayObject, &res->labels, &res->refinement);
  res->refinement.sway_objects = kept - res->refinement.clusters;
}

bool BackgroundSegmenter::dropRecurringObjects(const std::vector<SpatialRefinement::ObjectChain>& tracks, size_t kept)
{
  // Recurring surfaces (BackgroundModelConfig::sway_recur_weight): once the model has settled,
  // the compact surface behind a canopy is its pixels' sole background, and what the canopy covers
  // only at the ends of its swing (a planter at 6 m swinging 0.5 m, the near edge of a crown) is a
  // weaker component there that comes and goes with every swing. A waiting vehicle builds such a
  // component too, but it is matched hit after hit while it waits (BackgroundModel::recurrence());
  // a person walking past leaves none that has been matched kRecurMatches times. Judged like the
  // foliage test (more than sway_object_share of the points), each object stopping once its share
  // is decided:
  // - an object not followed long enough to be judged by its track (as isSwayingObject()'s young
  //   ones): a point near a recurring surface counts as near a swaying surface;
  // - a followed one, whatever its track says, by its points near a recurring surface alone, with
  //   the bar sway_recur_track_share. A person's track whose person has gone is often continued by
  //   such a fragment (the planter beside the walkway), which its history, a person's, would
  //   report; a person beside foliage lies near a swaying surface but hardly ever near a recurring
  //   one (docs/strong_sway.md "Recurring surfaces on followed tracks": 0.4-1.2 % of people's
  //   object-frames against 81 % of the windy street's false ones).
  // - a young one where sway_flicker_count short tracks ended (ObjectChain::flicker), its points
  //   counted the same way, also at the recurring-foliage test's lower bar (sway_recur_flicker_share):
  //   the fragments of a bush near the sensor that take in the car parked behind it lie near the
  //   bush's recurring surface in a sixth to a half of their points, near its swaying surface in
  //   few, so the recurring-foliage test (partly near) missed them (docs/strong_sway.md
  //   "Recurring surfaces where foliage keeps ending").
  if (config_.model.sway_recur_weight <= 0.0)
    return false;
  const bool confirmed = tracks.size() == kept;
  const double share = config_.model.sway_object_share, track_share = config_.model.sway_recur_track_share,
               flicker_share = config_.model.sway_recur_flicker_share;
  auto young = [&](size_t c) { return !confirmed || isYoungTrack(tracks[c], config_.model); };
  auto judged = [&](size_t c) { return !sway_drop_[c] && (track_share < 1.0 || young(c)); };
  size_t c0 = 0;
  while (c0 < kept && !judged(c0))
    ++c0;
  if (c0 == kept)
    return false;
  const std::vector<int32_t>& objects = refinement_.clusterOfPoint();  // (renumbered by confirm())
  sway_points_.build(objects, static_cast<int>(kept));
  auto recurring = [&](uint32_t i) { return model_.nearRecurringSurface(pixel_of_point_[i], range_[i]); };
  auto either = [&](uint32_t i) { return sway_point_near_[i] || recurring(i); };
  auto flickering = [&](size_t c) {
    return flicker_share < 1.0 && confirmed && tracks[c].flicker >= config_.model.sway_flicker_count;
  };
  bool any = false;
  for (size_t c = c0; c < kept; ++c)
  {
    if (!judged(c))
      continue;
    // (Above either bar for a young object: above the lower one where foliage keeps ending.)
    if (young(c) ? mostPointsNear(c, flickering(c) ? std::min(share, flicker_share) : share, either)
                 : mostPointsNear(c, track_share, recurring))
    {
      sway_drop_[c] = 1;
      any = true;
    }
  }
  return any;
}

bool BackgroundSegmenter::holdLeavingFoliage(const std::vector<SpatialRefinement::ObjectChain>& tracks, size_t kept)
{
  // Leaving foliage (leavingFoliage()): the courtyard's crowns at 26-36 m and the bush 10 m away
  // leave fragments of 3-17 points that are dropped frame after frame (near a swaying surface, or
  // by the recurring-surface tests) and are reported in the one frame their swing takes them out
  // of every test's reach, often their track's last, shrinking as they go. A person stepping out
  // of a crown or a bush they were merged with grows as they come out, and a person reported once
  // is never held. A person who steps out smaller than they were merged is reported a frame later;
  // held once, a track is not held again (its held frame is not hidden). Judged after every
  // foliage test, on what they pass, so that it holds what any of them dropped before
  // (docs/strong_sway.md "Leaving foliage", "Leaving foliage, whatever dropped it"). Only where a
  // short foliage track ended (ObjectChain::flicker) or for a track near in every earlier frame:
  // a person walking out of a drifting dust cloud, judged near its swaying surface for seven
  // frames, was held a frame too (courtyard's dust F1 of seed 7, 0.900 -> 0.899). Where foliage
  // keeps ending (sway_hold_flicker_count), the bush's fragments need not have been near or dropped
  // before: new in their first frame there, they are unconfirmed and not near a swaying surface,
  // and shrink in their second (docs/strong_sway.md "Leaving foliage where foliage keeps ending").
  if (tracks.size() != kept)
    return false;  // (confirmation off: no tracks)
  verdict_.assign(kept, kReportedObject);
  bool any = false;
  for (size_t c = 0; c < kept; ++c)
    if (sway_drop_[c])
      verdict_[c] = kFoliageObject;
    else if (leavingFoliage(tracks[c], config_.model))
    {
      verdict_[c] = kHeldObject;
      sway_drop_[c] = 1;
      any = true;
    }
  refinement_.recordVerdicts(verdict_);
  return any;
}

void BackgroundSegmenter::recordFoliagePlaces(const uint8_t* data, uint32_t step, const XyzOffsets& xyz, size_t kept)
{
  // Once the model has settled (a few times its time constant, absorb_time / ln 2), a canopy in a
  // strong wind leaves its fragments where its swing reaches but its pixels see it too seldom to
  // hold it in the background, and they keep coming back to the same places, most of them caught
  // by the foliage tests as they come. Recorded from the young objects dropped only: a person
  // dropped by mistake is soon followed long enough to stop feeding the record, so a mistake fades
  // after sway_place_time.
  const std::vector<SpatialRefinement::ObjectChain>& tracks = refinement_.objectChains();
  const std::vector<int32_t>& objects = refinement_.clusterOfPoint();
  place_box_.assign(kept, Eigen::AlignedBox3f());
  place_object_.assign(kept, 0);
  place_nearest_.assign(kept, std::numeric_limits<float>::infinity());
  for (size_t i = 0; i < objects.size(); ++i)
  {
    const int32_t c = objects[i];
    if (c < 0)
      continue;
    const uint8_t* pt = data + i * step;
    place_box_[c].extend(Eigen::Vector3f(readAt<float>(pt, xyz.x), readAt<float>(pt, xyz.y), readAt<float>(pt, xyz.z)));
    place_nearest_[c] = std::min(place_nearest_[c], range_[i]);
  }
  // Which young drops lie clear of the objects still reported. By hand: a sweep over the reported
  // boxes sorted by their lower x bound (as confirm()'s), so a frame of many objects is not n^2.
  place_reported_.clear();
  float widest = 0.f;
  for (size_t c = 0; c < kept; ++c)
    if (!sway_drop_[c])
    {
      place_reported_.push_back(static_cast<uint32_t>(c));
      widest = std::max(widest, place_box_[c].sizes().x());
    }
  std::sort(place_reported_.begin(), place_reported_.end(),
            [&](uint32_t a, uint32_t b) { return place_box_[a].min().x() < place_box_[b].min().x(); });
  const float t = static_cast<float>(config_.refinement.cluster_tolerance),
              k = static_cast<float>(config_.refinement.cluster_tolerance_per_metre);
  for (size_t c = 0; c < kept; ++c)
  {
    if (!sway_drop_[c])
      continue;
    bool clear = tracks.size() != kept || isYoungTrack(tracks[c], config_.model);
    const float clearance = kPlaceClearance * (t + k * place_nearest_[c]);
    const float lo = place_box_[c].min().x() - clearance - widest, hi = place_box_[c].max().x() + clearance;
    auto it = std::lower_bound(place_reported_.begin(), place_reported_.end(), lo,
                               [&](uint32_t r, float x) { return place_box_[r].min().x() < x; });
    for (; clear && it != place_reported_.end() && place_box_[*it].min().x() <= hi; ++it)
      clear = place_box_[c].squaredExteriorDistance(place_box_[*it]) > clearance * clearance;
    place_object_[c] = clear;
  }
  const double now = model_.clock();
  for (size_t i = 0; i < objects.size(); ++i)
  {
    const int32_t c = objects[i], p = pixel_of_point_[i];
    if (c >= 0 && place_object_[c] && p >= 0 && model_.hops(p) >= kPlaceHops)
    {
      place_range_[p] = range_[i];
      place_clock_[p] = now;
    }
  }
}

void BackgroundSegmenter::learn(int64_t stamp_ns, SegmentationResult* res)
{
  // Group the ranges by pixel (a counting sort over the hit pixels only) and update those pixels.
  res->clock = model_.advanceClock(stamp_ns * 1e-9);
  uint32_t running = 0;
  for (int32_t p : touched_)
  {
    start_[p] = running;
    running += count_[p];
  }
  grouped_.resize(running);
  grouped_match_.resize(running);
  const size_t n = pixel_of_point_.size();
  const bool skip = thick_ > 0;  // points inside a volume are left out (removeNoise())
  for (size_t i = 0; i < n; ++i)
  {
    const int32_t p = pixel_of_point_[i];
    if (p >= 0 && !(skip && noise_mask_[i] == kNoiseThick))
    {
      grouped_match_[start_[p]] = res->labels[i] == kForeground ? static_cast<uint8_t>(BackgroundModel::kNoMatch) : matched_[i];
      grouped_[start_[p]++] = range_[i];
    }
  }
  for (size_t j = 0; j < touched_.size(); ++j)
  {
    if (j + kAhead < touched_.size())
      model_.prefetch(touched_[j + kAhead]);
    const int32_t p = touched_[j];
    const uint32_t cnt = count_[p];
    model_.update(p, grouped_.data() + start_[p] - cnt, static_cast<int>(cnt), grouped_match_.data() + start_[p] - cnt);
  }
  std::string& msg = res->message;
  if (res->clock.backward)
    msg += std::string(msg.empty() ? "" : "; ") + "time jumped back by " + std::to_string(-res->clock.jump) +
           " s: model kept, its clock advanced by one frame";
  else if (res->clock.gap)
    msg += std::string(msg.empty() ? "" : "; ") + "time jumped forward by " + std::to_string(res->clock.jump) +
           " s: model clock advanced by one frame";
}

SegmentationResult BackgroundSegmenter::segment(const PointLayout& layout, const uint8_t* data, size_t n,
                                                int64_t stamp_ns, const std::string& frame_id)
{
  const auto t0 = std::chrono::steady_clock::now();
  pixel_of_point_.clear();
  refinement_.forgetClusters();
  SegmentationResult res;
  res.labels.assign(n, kBackground);
  res.evidence.assign(n, std::numeric_limits<float>::quiet_NaN());
  auto finish = [&]() {
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return std::move(res);
  };
  if (n == 0)
  {
    res.message = "empty frame: nothing to label, model unchanged";
    return finish();
  }
  if (n > config_.max_points)
  {
    res.status = SegmentationResult::kSkipped;
    res.background = n;
    res.message = "frame of " + std::to_string(n) + " points exceeds max_points (" +
                  std::to_string(config_.max_points) + "): skipped, model unchanged";
    return finish();
  }
  if (frame_id_.empty())
    frame_id_ = frame_id;
  else if (frame_id != frame_id_)
  {
    res.status = SegmentationResult::kSkipped;
    res.background = n;
    res.message = "frame id '" + frame_id + "' differs from the model's '" + frame_id_ +
                  "' (one model belongs to one sensor): skipped; reset the model to switch sensors";
    return finish();
  }

  const XyzOffsets xyz = xyzOffsets(layout);
  const int tag_offset = tagOffset(layout, &res);
  project(data, n, layout.point_step, xyz, tag_offset, &res);
  if (res.reserved_tags > 0)
    res.message += std::string(res.message.empty() ? "" : "; ") + std::to_string(res.reserved_tags) +
                   " points have the tag's reserved bits 6-7 set: those bits ignored, the tag filter reads bits 0-3";
  const size_t judged = n - res.invalid - res.outside - res.tag_dropped;
  if (judged == 0 && res.tag_dropped > 0)
  {
    for (int32_t p : touched_)
      count_[p] = 0;
    res.background = n;
    res.visibility = 0.0;
    res.visibility_low = config_.noise.visibility_warn > 0.0;
    res.message += std::string(res.message.empty() ? "" : "; ") + "all " + std::to_string(res.tag_dropped) +
                   " returns were flagged as noise by the firmware and dropped by the tag filter: labelled "
                   "background, model unchanged, visibility 0";
    return finish();
  }
  if (judged == 0)
  {
    res.background = n;
    res.message += std::string(res.message.empty() ? "" : "; ") + "no point of the frame is usable (" + std::to_string(res.invalid) + " no-return/NaN/Inf, " +
                  std::to_string(res.outside) + " outside the lattice): labelled background, model unchanged";
    return finish();
  }
  if (res.outside > judged)
  {
    std::ostringstream m;
    m << res.outside << " of " << n << " points fall outside the lattice '" << projection_.spec().name
      << "': the frame probably comes from another sensor or lattice";
    res.message += (res.message.empty() ? "" : "; ") + m.str();
  }
  else if (res.invalid > 0)
    res.message += (res.message.empty() ? "" : "; ") + std::to_string(res.invalid) +
                   " no-return/NaN/Inf points labelled background without judging";

  label(&res);
  const auto f0 = std::chrono::steady_clock::now();
  const double c0 = threadCpuSeconds();
  removeNoise(data, layout.point_step, xyz, stamp_ns, &res);
  visibility(n, &res);
  res.filter_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count();
  res.filter_cpu_seconds = threadCpuSeconds() - c0;

  // The refinement before the model learns the frame (it reads only the labels, not the model):
  // the objects it drops as the inside of a volume (dust, spray) are not learnt either, and the
  // sway record learns only from points that are background in the end (a foot the 3 x 3 match
  // called ground, voted back to foreground with its body, must not teach the ground motion).
  res.refinement = refinement_.apply(config_.refinement, pixel_of_point_, range_, touched_, data, layout.point_step, xyz,
                                     &res.labels, thick_ > 0 ? &noise_mask_ : nullptr,
                                     config_.noise.volume_object_share, config_.noise.volume_core_neighbours);
  res.noise_removed += res.refinement.volume_points;
  if (res.refinement.volume_objects > 0)
  {
    const std::vector<int32_t>& objects = refinement_.clusterOfPoint();
    for (size_t i = 0; i < n; ++i)
      if (objects[i] == kVolumeObject && noise_mask_[i] != kNoiseThick)  // (surface or not judged)
      {
        noise_mask_[i] = kNoiseThick;  // left out of learn()
        --count_[pixel_of_point_[i]];
      }
  }
  // Object confirmation (RefinementConfig::confirm_hits): a new object is reported from its
  // second frame on; its points are learnt as foreground all the same (no sway record), so the
  // model does not depend on it. Then the foliage test, for objects not followed for long.
  nearSwayingObjects(n, res);
  TrackMemory memory;
  memory.sway_memory = config_.model.sway_object_memory;
  memory.flicker_time = config_.model.sway_flicker_time;
  // (sway_object_hits 0: every object is judged as a young one, so every track counts as short)
  memory.flicker_young =
      config_.model.sway_object_hits > 0 ? config_.model.sway_object_hits : SpatialRefinement::kMaxHits + 1;
  memory.flicker_reach = static_cast<float>(config_.model.sway_reach);
  memory.flicker_long_share = mostlyNearTrackShare(config_.model);
  memory.handover_gap = static_cast<float>(config_.model.sway_handover_gap);
  memory.handover_shrink = static_cast<float>(config_.model.sway_handover_shrink);
  memory.handover_width = static_cast<float>(config_.model.sway_handover_width);
  memory.beside_width = static_cast<float>(config_.model.sway_beside_width);
  memory.centre_smoothing = static_cast<float>(config_.refinement.track_smoothing);
  refinement_.confirm(config_.refinement, stamp_ns * 1e-9, range_, data, layout.point_step, xyz, &res.labels,
                      &res.refinement, &sway_flag_, memory);
  dropSwayingObjects(data, layout.point_step, xyz, &res);
  if (res.refinement.unconfirmed > 0 || res.refinement.sway_objects > 0)
  {
    const std::vector<int32_t>& objects = refinement_.clusterOfPoint();
    for (size_t i = 0; i < n; ++i)
      if (objects[i] == kUnconfirmedObject || objects[i] == kSwayObject)
        matched_[i] = objects[i] == kSwayObject && swingTip(i) ? BackgroundModel::kElsewhere : BackgroundModel::kNoMatch;
  }
  if (config_.learn)
    learn(stamp_ns, &res);
  for (int32_t p : touched_)
    count_[p] = 0;

  for (uint8_t l : res.labels)
    res.foreground += l;
  res.background = n - res.foreground;
  return finish();
}

double threadCpuSeconds()
{
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

namespace
{
// One table of the tunables for the setter, the getter and the name list, so they cannot drift.
template <typename Config, typename F>
void forEachParam(Config& c, F f)
{
  f("background_ratio", c.model.background_ratio);
  f("absorb_time", c.model.absorb_time);
  f("match_sigmas", c.model.match_sigmas);
  f("initial_sigma", c.model.initial_sigma);
  f("min_sigma", c.model.min_sigma);
  f("min_sigma_per_metre", c.model.min_sigma_per_metre);
  f("compact_factor", c.model.compact_factor);
  f("evidence_threshold", c.model.evidence_threshold);
  f("neighbourhood", c.model.neighbourhood);
  f("sway_radius", c.model.sway_radius);
  f("sway_reach", c.model.sway_reach);
  f("sway_hops", c.model.sway_hops);
  f("sway_object_share", c.model.sway_object_share);
  f("sway_object_hops", c.model.sway_object_hops);
  f("sway_object_hits", c.model.sway_object_hits);
  f("sway_object_memory", c.model.sway_object_memory);
  f("sway_flicker_time", c.model.sway_flicker_time);
  f("sway_flicker_count", c.model.sway_flicker_count);
  f("sway_flicker_share", c.model.sway_flicker_share);
  f("sway_flicker_radius", c.model.sway_flicker_radius);
  f("sway_place_time", c.model.sway_place_time);
  f("sway_recur_weight", c.model.sway_recur_weight);
  f("sway_recur_share", c.model.sway_recur_share);
  f("sway_recur_track_share", c.model.sway_recur_track_share);
  f("sway_recur_flicker_share", c.model.sway_recur_flicker_share);
  f("sway_handover_gap", c.model.sway_handover_gap);
  f("sway_handover_shrink", c.model.sway_handover_shrink);
  f("sway_handover_width", c.model.sway_handover_width);
  f("sway_hold_growth", c.model.sway_hold_growth);
  f("sway_hold_flicker_count", c.model.sway_hold_flicker_count);
  f("sway_split_flicker_share", c.model.sway_split_flicker_share);
  f("sway_beside_width", c.model.sway_beside_width);
  f("sway_drop_recur_share", c.model.sway_drop_recur_share);
  f("recover_weight", c.model.recover_weight);
  f("pore_radius", c.model.pore_radius);
  f("pore_reach", c.model.pore_reach);
  f("max_time_step", c.model.max_time_step);
  f("warmup_time", c.model.warmup_time);
  f("refinement_enabled", c.refinement.enabled);
  f("vote_radius", c.refinement.vote_radius);
  f("vote_depth", c.refinement.vote_depth);
  f("vote_depth_per_metre", c.refinement.vote_depth_per_metre);
  f("vote_ratio", c.refinement.vote_ratio);
  f("min_support", c.refinement.min_support);
  f("cluster", c.refinement.cluster);
  f("cluster_tolerance", c.refinement.cluster_tolerance);
  f("cluster_tolerance_per_metre", c.refinement.cluster_tolerance_per_metre);
  f("min_cluster_size", c.refinement.min_cluster_size);
  f("confirm_hits", c.refinement.confirm_hits);
  f("confirm_time", c.refinement.confirm_time);
  f("confirm_speed", c.refinement.confirm_speed);
  f("track_smoothing", c.refinement.track_smoothing);
  f("tag_filter", c.noise.tag_filter);
  f("tag_drop_spatial", c.noise.tag_drop_spatial);
  f("tag_drop_intensity", c.noise.tag_drop_intensity);
  f("dror", c.noise.dror);
  f("dror_alpha", c.noise.dror_alpha);
  f("dror_beta", c.noise.dror_beta);
  f("dror_min_radius", c.noise.dror_min_radius);
  f("dror_min_neighbours", c.noise.dror_min_neighbours);
  f("volume", c.noise.volume);
  f("volume_radius", c.noise.volume_radius);
  f("volume_thickness", c.noise.volume_thickness);
  f("volume_min_neighbours", c.noise.volume_min_neighbours);
  f("volume_object_share", c.noise.volume_object_share);
  f("volume_core_neighbours", c.noise.volume_core_neighbours);
  f("volume_stride", c.noise.volume_stride);
  f("persistence", c.noise.persistence);
  f("persistence_cell", c.noise.persistence_cell);
  f("persistence_time", c.noise.persistence_time);
  f("persistence_depth", c.noise.persistence_depth);
  f("visibility_warn", c.noise.visibility_warn);
  f("learn", c.learn);
}

// Names tunables had before a rename, still accepted so that users' files keep working.
const std::string& currentName(const std::string& name)
{
  static const std::string refinement_enabled = "refinement_enabled";
  return name == "filter_enabled" ? refinement_enabled : name;
}

template <typename T>
void assign(T& dst, double v)
{
  if constexpr (std::is_same<T, bool>::value)
    dst = v != 0.0;
  else if constexpr (std::is_integral<T>::value)
  {
    // Clamped to what T holds first (found by the params fuzz harness: 3e95 for min_cluster_size
    // made llround and the conversion to int undefined); NaN takes T's lowest. validate() then
    // refuses a value outside the parameter's own range by name.
    const double lo = static_cast<double>(std::numeric_limits<T>::lowest());
    const double hi = std::min(static_cast<double>(std::numeric_limits<T>::max()), 9.0e18);  // < 2^63: llround's range
    dst = std::isnan(v) ? std::numeric_limits<T>::lowest() : static_cast<T>(std::llround(std::min(std::max(v, lo), hi)));
  }
  else
    dst = static_cast<T>(v);
}
}  // namespace

const std::vector<std::string>& segmenterParamNames()
{
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    SegmenterConfig c;
    forEachParam(c, [&](const char* name, auto&) { n.push_back(name); });
    return n;
  }();
  return names;
}

bool isSegmenterParam(const std::string& old_or_new_name)
{
  const std::string& name = currentName(old_or_new_name);
  const std::vector<std::string>& names = segmenterParamNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

bool setSegmenterParam(SegmenterConfig* config, const std::string& old_or_new_name, double value)
{
  const std::string& name = currentName(old_or_new_name);
  bool found = false;
  forEachParam(*config, [&](const char* n, auto& field) {
    if (name == n)
    {
      assign(field, value);
      found = true;
    }
  });
  return found;
}

double segmenterParam(const SegmenterConfig& config, const std::string& old_or_new_name)
{
  const std::string& name = currentName(old_or_new_name);
  double v = 0.0;
  bool found = false;
  forEachParam(config, [&](const char* n, const auto& field) {
    if (name == n)
    {
      v = static_cast<double>(field);
      found = true;
    }
  });
  if (!found)
    throw std::invalid_argument("unknown segmenter parameter '" + name + "'");
  return v;
}

PointBuffer backgroundCloud(const BackgroundModel& model, const SphericalProjection& projection)
{
  PointBuffer out;
  out.layout.append("x", kFloat32);
  out.layout.append("y", kFloat32);
  out.layout.append("z", kFloat32);
  const int w = projection.width(), h = projection.height();
  out.data.reserve(static_cast<size_t>(model.coverage() * w * h + 1) * out.layout.point_step);
  std::vector<uint8_t> pt(out.layout.point_step);
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col)
    {
      const float r = model.backgroundRange(row * w + col);
      if (!std::isfinite(r))
        continue;
      const Eigen::Vector3d d = projection.pixelDirection(col, row) * r;
      writeAt<float>(pt.data(), 0, static_cast<float>(d.x()));
      writeAt<float>(pt.data(), 4, static_cast<float>(d.y()));
      writeAt<float>(pt.data(), 8, static_cast<float>(d.z()));
      out.data.insert(out.data.end(), pt.begin(), pt.end());
    }
  return out;
}

PointBuffer makeLabeledCloud(const PointLayout& layout, const uint8_t* data, size_t n,
                             const SegmentationResult& result)
{
  PointBuffer out;
  out.layout = layout;
  int li = out.layout.find(kLabelField);
  if (li >= 0 && (out.layout.fields[li].datatype != kUint8 || out.layout.fields[li].count != 1))
    throw std::invalid_argument(std::string("input field '") + kLabelField + "' has datatype " +
                                fieldTypeName(out.layout.fields[li].datatype) + ", expected UINT8");
  if (li < 0)
    out.layout.append(kLabelField, kUint8);
  int ei = out.layout.find(kEvidenceField);
  if (ei >= 0 && (out.layout.fields[ei].datatype != kFloat32 || out.layout.fields[ei].count != 1))
    throw std::invalid_argument(std::string("input field '") + kEvidenceField + "' has datatype " +
                                fieldTypeName(out.layout.fields[ei].datatype) + ", expected FLOAT32");
  if (ei < 0)
    out.layout.append(kEvidenceField, kFloat32);
  const uint32_t lo = out.layout.fields[out.layout.find(kLabelField)].offset;
  const uint32_t eo = out.layout.fields[out.layout.find(kEvidenceField)].offset;
  const uint32_t in_step = layout.point_step, out_step = out.layout.point_step;
  out.data.assign(n * out_step, 0);
  for (size_t i = 0; i < n; ++i)
  {
    uint8_t* o = out.data.data() + i * out_step;
    std::memcpy(o, data + i * in_step, in_step);
    o[lo] = result.labels[i];
    writeAt<float>(o, eo, result.evidence[i]);
  }
  return out;
}

PointBuffer selectByLabel(const PointBuffer& labeled, uint8_t label)
{
  PointBuffer out;
  out.layout = labeled.layout;
  const int li = labeled.layout.find(kLabelField);
  if (li < 0)
    throw std::invalid_argument(std::string("cloud has no '") + kLabelField + "' field");
  const uint32_t lo = labeled.layout.fields[li].offset;
  const uint32_t step = labeled.layout.point_step;
  const size_t n = labeled.size();
  size_t count = 0;
  for (size_t i = 0; i < n; ++i)
    count += labeled.point(i)[lo] == label;
  out.data.resize(count * step);
  uint8_t* o = out.data.data();
  for (size_t i = 0; i < n; ++i)
    if (labeled.point(i)[lo] == label)
    {
      std::memcpy(o, labeled.point(i), step);
      o += step;
    }
  return out;
}

}  // namespace livox_surveillance
