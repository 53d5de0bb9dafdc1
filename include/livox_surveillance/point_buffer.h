// A ROS-free packed point buffer with the same field layout model as sensor_msgs/PointCloud2.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace livox_surveillance
{

/// PointCloud2 datatype codes (sensor_msgs/PointField), repeated here so the core needs no ROS header.
enum PointFieldType : uint8_t
{
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8
};

/// @brief Size in bytes of one element of a PointCloud2 datatype; 0 for an unknown code.
size_t fieldTypeSize(uint8_t datatype);

/// @brief Printable name of a PointCloud2 datatype ("FLOAT32", ...; "UNKNOWN(n)" otherwise).
std::string fieldTypeName(uint8_t datatype);

/// One named field of a point, as in sensor_msgs/PointField.
struct PointField
{
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = kFloat32;
  uint32_t count = 1;

  bool operator==(const PointField& o) const
  {
    return name == o.name && offset == o.offset && datatype == o.datatype && count == o.count;
  }
};

/// The layout of one point: its fields and the stride between consecutive points.
struct PointLayout
{
  std::vector<PointField> fields;
  uint32_t point_step = 0;

  /// @brief Index of the field called @p name, or -1.
  int find(const std::string& name) const;
  /// @brief Appends a field at the end of the point (4-byte aligned) and grows point_step.
  void append(const std::string& name, uint8_t datatype, uint32_t count = 1);

  bool operator==(const PointLayout& o) const { return point_step == o.point_step && fields == o.fields; }
  bool operator!=(const PointLayout& o) const { return !(*this == o); }
};

/// Points packed back to back with layout.point_step bytes each, in input order.
struct PointBuffer
{
  PointLayout layout;
  std::vector<uint8_t> data;

  size_t size() const { return layout.point_step == 0 ? 0 : data.size() / layout.point_step; }
  bool empty() const { return size() == 0; }
  const uint8_t* point(size_t i) const { return data.data() + i * layout.point_step; }
  uint8_t* point(size_t i) { return data.data() + i * layout.point_step; }
};

/// @brief Reads a value of type T at byte @p offset of a point without alignment assumptions.
template <typename T>
inline T readAt(const uint8_t* point, uint32_t offset)
{
  T v;
  std::memcpy(&v, point + offset, sizeof(T));
  return v;
}

/// @brief Writes a value of type T at byte @p offset of a point without alignment assumptions.
template <typename T>
inline void writeAt(uint8_t* point, uint32_t offset, T v)
{
  std::memcpy(point + offset, &v, sizeof(T));
}

/// @brief Reads element 0 of any numeric field as a double (slow path for tools and tests).
double readAsDouble(const uint8_t* point, const PointField& field);

/// Shape of a cloud message as received: what validateCloud() checks.
struct CloudShape
{
  PointLayout layout;
  uint32_t width = 0;
  uint32_t height = 0;
  uint32_t row_step = 0;
  size_t data_size = 0;
  bool is_bigendian = false;
};

/// @brief Checks that a received cloud can be read as points with float32 x, y, z.
/// @return an empty string when the cloud is usable, else a message naming the problem.
std::string validateCloud(const CloudShape& shape);

/// @brief Offsets of x, y, z in a layout already accepted by validateCloud().
struct XyzOffsets
{
  uint32_t x = 0, y = 4, z = 8;
};
XyzOffsets xyzOffsets(const PointLayout& layout);

/// @brief True for a measured return: finite coordinates and not the driver's (0, 0, 0), which
/// Livox sends for "no return". The one test of it for the integrator, projection and segmenter.
inline bool isReturn(float x, float y, float z)
{
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && !(x == 0.f && y == 0.f && z == 0.f);
}

/// @brief The same for a pixel of a range image (metres; NaN or 0 = no return): a finite,
/// positive range. The one test of it for the interpolation and its nodelet.
inline bool isReturn(float range) { return std::isfinite(range) && range > 0.f; }

}  // namespace livox_surveillance
