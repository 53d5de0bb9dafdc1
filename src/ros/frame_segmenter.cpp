// Frame message -> core segmenter -> labelled clouds and statistics.
#include "livox_surveillance/ros/frame_segmenter.h"

#include "livox_surveillance/ros/conversions.h"

namespace livox_surveillance
{

bool segmentFrame(BackgroundSegmenter& segmenter, const sensor_msgs::PointCloud2& frame, bool want_labeled,
                  bool want_split, SegmentedFrame* out, std::string* error)
{
  const CloudShape shape = shapeOf(frame);
  *error = validateCloud(shape);
  if (!error->empty())
    return false;
  std::vector<uint8_t> scratch;
  const uint8_t* data = packedPoints(frame, &scratch);
  const size_t n = static_cast<size_t>(frame.width) * frame.height;
  out->result = segmenter.segment(shape.layout, data, n, toNs(frame.header.stamp), frame.header.frame_id);
  const SegmentationResult& r = out->result;

  out->stats.reset(new SegmenterStats);
  SegmenterStats& s = *out->stats;
  s.header = frame.header;
  s.points = static_cast<uint32_t>(n);
  s.foreground = static_cast<uint32_t>(r.foreground);
  s.background = static_cast<uint32_t>(r.background);
  s.invalid = static_cast<uint32_t>(r.invalid);
  s.outside = static_cast<uint32_t>(r.outside);
  s.filter_removed = static_cast<uint32_t>(r.refinement.removed);
  s.filter_added = static_cast<uint32_t>(r.refinement.added);
  s.objects = static_cast<uint32_t>(r.refinement.clusters);
  s.tag_dropped = static_cast<uint32_t>(r.tag_dropped);
  s.noise_removed = static_cast<uint32_t>(r.noise_removed);
  s.visibility = static_cast<float>(r.visibility);
  s.foreground_ratio = static_cast<float>(r.foregroundRatio());
  s.model_coverage = static_cast<float>(100.0 * segmenter.model().coverage());
  s.processing_time_ms = static_cast<float>(r.seconds * 1e3);
  s.skipped = r.status == SegmentationResult::kSkipped;
  s.message = r.message;
  if (s.skipped || !(want_labeled || want_split))
    return true;

  PointBuffer labeled = makeLabeledCloud(shape.layout, data, n, r);
  if (want_split)
  {
    out->foreground = toCloudMsg(selectByLabel(labeled, kForeground), frame.header);
    out->background = toCloudMsg(selectByLabel(labeled, kBackground), frame.header);
  }
  if (want_labeled)
    out->labeled = toCloudMsg(std::move(labeled), frame.header);
  return true;
}

}  // namespace livox_surveillance
