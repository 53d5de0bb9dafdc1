// Declared-length checks of serialized CustomMsg and PointCloud2 (see the header for why).
#include "livox_surveillance/ros/serialized_check.h"

#include <cstring>

namespace livox_surveillance
{
namespace
{
// A cursor over the serialized bytes: every step checks that the bytes are there.
class Cursor
{
public:
  Cursor(const uint8_t* data, size_t size) : data_(data), left_(size) {}

  bool skip(uint64_t n)
  {
    if (n > left_)
      return false;
    data_ += n;
    left_ -= n;
    return true;
  }
  bool u32(uint32_t* v)
  {
    if (left_ < 4)
      return false;
    std::memcpy(v, data_, 4);  // ROS serializes little-endian, as this machine is
    return skip(4);
  }
  /// @brief An array of @p n elements of at least @p min_bytes each: false when they cannot fit.
  bool fits(uint32_t n, uint64_t min_bytes) const { return static_cast<uint64_t>(n) * min_bytes <= left_; }
  size_t left() const { return left_; }

private:
  const uint8_t* data_;
  size_t left_;
};

std::string header(Cursor* c)
{
  uint32_t frame_id = 0;
  if (!c->skip(4 + 8) || !c->u32(&frame_id))
    return "the header is cut short";
  if (!c->skip(frame_id))
    return "the header's frame_id declares " + std::to_string(frame_id) + " bytes, " +
           std::to_string(c->left()) + " are left";
  return {};
}

std::string tooMany(uint32_t n, uint64_t each, size_t left)
{
  return "declares " + std::to_string(n) + " elements of " + std::to_string(each) + " bytes, but only " +
         std::to_string(left) + " bytes are left in the message";
}
}  // namespace

std::string checkSerializedCustomMsg(const uint8_t* data, size_t size)
{
  Cursor c(data, size);
  std::string err = header(&c);
  if (!err.empty())
    return "CustomMsg: " + err;
  uint32_t points = 0;
  if (!c.skip(8 + 4 + 1 + 3) || !c.u32(&points))
    return "CustomMsg: cut short before its points";
  constexpr uint64_t kPointBytes = 4 + 4 * 3 + 3;  // offset_time, x y z, reflectivity tag line
  if (!c.fits(points, kPointBytes))
    return "CustomMsg: points " + tooMany(points, kPointBytes, c.left());
  return {};
}

std::string checkSerializedPointCloud2(const uint8_t* data, size_t size)
{
  Cursor c(data, size);
  std::string err = header(&c);
  if (!err.empty())
    return "PointCloud2: " + err;
  uint32_t fields = 0;
  if (!c.skip(4 + 4) || !c.u32(&fields))
    return "PointCloud2: cut short before its fields";
  constexpr uint64_t kMinFieldBytes = 4 + 4 + 1 + 4;  // name length, offset, datatype, count
  if (!c.fits(fields, kMinFieldBytes))
    return "PointCloud2: fields " + tooMany(fields, kMinFieldBytes, c.left());
  for (uint32_t f = 0; f < fields; ++f)
  {
    uint32_t name = 0;
    if (!c.u32(&name) || !c.skip(name) || !c.skip(4 + 1 + 4))
      return "PointCloud2: field " + std::to_string(f) + " is cut short";
  }
  uint32_t bytes = 0;
  if (!c.skip(1 + 4 + 4) || !c.u32(&bytes))
    return "PointCloud2: cut short before its data";
  if (!c.fits(bytes, 1))
    return "PointCloud2: data " + tooMany(bytes, 1, c.left());
  return {};
}

}  // namespace livox_surveillance
