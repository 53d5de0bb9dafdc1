// Fuzz harness: a PointCloud2 as received (arbitrary fields, offsets, types, steps, sizes and
// times), through validation, time-field detection, the integrator and the projection: the path
// every driver message takes.
#include <cstring>
#include <vector>

#include "fuzz_util.h"
#include "livox_surveillance/frame_integrator.h"
#include "livox_surveillance/spherical_projection.h"

namespace
{
// Reads the input front to back; past its end every read gives zeros.
struct Reader
{
  const uint8_t* p;
  size_t left;
  template <typename T>
  T take()
  {
    T v{};
    const size_t n = std::min(sizeof(T), left);
    std::memcpy(&v, p, n);
    p += n;
    left -= n;
    return v;
  }
};
}  // namespace

LIVOX_FUZZ_HARNESS(cloud)
{
  using namespace livox_surveillance;
  static const char* kNames[] = {"x", "y", "z", "intensity", "tag", "line", "offset_time", "t",
                                 "time", "timestamp", "frame_time", "label", "gt_label"};
  static const SphericalProjection projection(latticePreset("avia"));
  Reader in{data, size};
  CloudShape shape;
  const int fields = in.take<uint8_t>() % 10;
  for (int f = 0; f < fields; ++f)
  {
    PointField pf;
    pf.name = kNames[in.take<uint8_t>() % (sizeof(kNames) / sizeof(kNames[0]))];
    pf.offset = in.take<uint8_t>();
    pf.datatype = in.take<uint8_t>() % 10;  // 0 and 9 are not PointField types
    pf.count = in.take<uint8_t>() % 4;      // 0 is what some drivers send for 1
    shape.layout.fields.push_back(pf);
  }
  shape.layout.point_step = in.take<uint8_t>();
  shape.width = in.take<uint16_t>();
  shape.height = in.take<uint8_t>() % 4;
  shape.row_step = in.take<uint32_t>();
  shape.is_bigendian = in.take<uint8_t>() & 1;
  const int64_t stamp = in.take<int64_t>();
  const std::vector<uint8_t> body(in.p, in.p + in.left);
  shape.data_size = body.size();
  return livox_surveillance_fuzz::guardedRun([&] {
    if (!validateCloud(shape).empty())
      return;
    // Rows compacted as the ROS adapter does it (conversions.cpp packedPoints()).
    const size_t row_bytes = static_cast<size_t>(shape.width) * shape.layout.point_step;
    std::vector<uint8_t> packed;
    for (uint32_t r = 0; r < shape.height; ++r)
      packed.insert(packed.end(), body.begin() + static_cast<size_t>(r) * shape.row_step,
                    body.begin() + static_cast<size_t>(r) * shape.row_step + row_bytes);
    const size_t n = static_cast<size_t>(shape.width) * shape.height;
    std::string err;
    const PointTimeSpec time = detectTimeField(shape.layout, "auto", stamp, n ? packed.data() : nullptr, &err);
    static FrameIntegrator integrator{IntegratorConfig()};  // one stream across inputs, as live
    std::vector<Frame> frames;
    integrator.addPoints(shape.layout, packed.data(), n, time, &frames);
    if (integrator.stats().points_in % 7 == 0)
      integrator.flush(&frames);
    RangeImage image;
    for (const Frame& f : frames)
      projectCloud(projection, f.cloud, &image);
  });
}
