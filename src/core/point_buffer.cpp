// Point layout helpers and the structural validation of received clouds.
#include "livox_surveillance/point_buffer.h"

#include <algorithm>
#include <sstream>

namespace livox_surveillance
{

size_t fieldTypeSize(uint8_t datatype)
{
  switch (datatype)
  {
    case kInt8:
    case kUint8:
      return 1;
    case kInt16:
    case kUint16:
      return 2;
    case kInt32:
    case kUint32:
    case kFloat32:
      return 4;
    case kFloat64:
      return 8;
    default:
      return 0;
  }
}

std::string fieldTypeName(uint8_t datatype)
{
  switch (datatype)
  {
    case kInt8: return "INT8";
    case kUint8: return "UINT8";
    case kInt16: return "INT16";
    case kUint16: return "UINT16";
    case kInt32: return "INT32";
    case kUint32: return "UINT32";
    case kFloat32: return "FLOAT32";
    case kFloat64: return "FLOAT64";
    default: return "UNKNOWN(" + std::to_string(static_cast<int>(datatype)) + ")";
  }
}

int PointLayout::find(const std::string& name) const
{
  for (size_t i = 0; i < fields.size(); ++i)
    if (fields[i].name == name)
      return static_cast<int>(i);
  return -1;
}

void PointLayout::append(const std::string& name, uint8_t datatype, uint32_t count)
{
  const uint32_t size = static_cast<uint32_t>(fieldTypeSize(datatype)) * count;
  const uint32_t align = std::min<uint32_t>(4, static_cast<uint32_t>(fieldTypeSize(datatype)));
  uint32_t offset = point_step;
  if (align > 1)
    offset = (offset + align - 1) / align * align;
  fields.push_back(PointField{name, offset, datatype, count});
  point_step = offset + size;
  // Keep the stride a multiple of 4 so float fields of the next point stay aligned.
  point_step = (point_step + 3) / 4 * 4;
}

double readAsDouble(const uint8_t* p, const PointField& f)
{
  switch (f.datatype)
  {
    case kInt8: return readAt<int8_t>(p, f.offset);
    case kUint8: return readAt<uint8_t>(p, f.offset);
    case kInt16: return readAt<int16_t>(p, f.offset);
    case kUint16: return readAt<uint16_t>(p, f.offset);
    case kInt32: return readAt<int32_t>(p, f.offset);
    case kUint32: return readAt<uint32_t>(p, f.offset);
    case kFloat32: return readAt<float>(p, f.offset);
    case kFloat64: return readAt<double>(p, f.offset);
    default: return 0.0;
  }
}

std::string validateCloud(const CloudShape& s)
{
  std::ostringstream err;
  if (s.is_bigendian)
    return "big-endian clouds are not supported (is_bigendian is true)";
  const uint64_t n_points = static_cast<uint64_t>(s.width) * s.height;
  if (s.layout.point_step == 0 && n_points > 0)
    return "point_step is 0";
  for (const PointField& f : s.layout.fields)
  {
    const size_t elem = fieldTypeSize(f.datatype);
    if (elem == 0)
    {
      err << "field '" << f.name << "' has unknown datatype " << static_cast<int>(f.datatype);
      return err.str();
    }
    const uint64_t end = static_cast<uint64_t>(f.offset) + elem * std::max<uint32_t>(f.count, 1);
    if (end > s.layout.point_step)
    {
      err << "point_step " << s.layout.point_step << " is smaller than field '" << f.name << "' (offset "
          << f.offset << " + " << elem * std::max<uint32_t>(f.count, 1) << " bytes)";
      return err.str();
    }
  }
  for (const char* name : {"x", "y", "z"})
  {
    const int i = s.layout.find(name);
    if (i < 0)
    {
      err << "missing field '" << name << "'";
      return err.str();
    }
    const PointField& f = s.layout.fields[i];
    if (f.datatype != kFloat32 || f.count != 1)
    {
      err << "field '" << name << "' must be FLOAT32 with count 1, got " << fieldTypeName(f.datatype) << " x"
          << f.count;
      return err.str();
    }
  }
  const uint64_t min_row = static_cast<uint64_t>(s.width) * s.layout.point_step;
  if (s.height > 0 && s.row_step < min_row)
  {
    err << "row_step " << s.row_step << " is smaller than width x point_step = " << s.width << " x "
        << s.layout.point_step << " = " << min_row;
    return err.str();
  }
  const uint64_t expected = static_cast<uint64_t>(s.row_step) * s.height;
  if (s.data_size != expected)
  {
    err << "data has " << s.data_size << " bytes but row_step x height = " << s.row_step << " x " << s.height
        << " = " << expected;
    return err.str();
  }
  return {};
}

XyzOffsets xyzOffsets(const PointLayout& layout)
{
  XyzOffsets o;
  o.x = layout.fields[layout.find("x")].offset;
  o.y = layout.fields[layout.find("y")].offset;
  o.z = layout.fields[layout.find("z")].offset;
  return o;
}

}  // namespace livox_surveillance
