// PCD reader that trusts POINTS when WIDTH x HEIGHT is 0 (see the header for why).
#include "livox_surveillance/pcd_io.h"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace livox_surveillance
{
namespace
{
// A sane maximum: 10^9 points is over an hour of an Avia; real files are far smaller.
constexpr uint64_t kMaxPcdPoints = 1000000000ull;

uint8_t pcdType(char type, int size)
{
  if (type == 'F' && size == 4) return kFloat32;
  if (type == 'F' && size == 8) return kFloat64;
  if (type == 'U' && size == 1) return kUint8;
  if (type == 'U' && size == 2) return kUint16;
  if (type == 'U' && size == 4) return kUint32;
  if (type == 'I' && size == 1) return kInt8;
  if (type == 'I' && size == 2) return kInt16;
  if (type == 'I' && size == 4) return kInt32;
  return 0;
}

template <typename T>
void parseInto(std::istringstream& in, uint8_t* dst)
{
  double v;
  in >> v;
  writeAt<T>(dst, 0, static_cast<T>(v));
}
}  // namespace

PointBuffer loadPcd(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error("cannot open PCD file " + path);
  auto fail = [&](const std::string& why) { return std::runtime_error("PCD file " + path + ": " + why); };
  std::vector<std::string> names;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  uint64_t width = 0, height = 0, points = 0;
  bool have_points = false;
  std::string data_kind, line;
  while (std::getline(in, line))
  {
    if (line.empty() || line[0] == '#')
      continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "FIELDS")
      for (std::string s; ls >> s;) names.push_back(s);
    else if (key == "SIZE")
      for (int s; ls >> s;) sizes.push_back(s);
    else if (key == "TYPE")
      for (char s; ls >> s;) types.push_back(s);
    else if (key == "COUNT")
      for (int s; ls >> s;) counts.push_back(s);
    else if (key == "WIDTH")
      ls >> width;
    else if (key == "HEIGHT")
      ls >> height;
    else if (key == "POINTS")
      have_points = static_cast<bool>(ls >> points);
    else if (key == "DATA")
    {
      ls >> data_kind;
      break;
    }
  }
  if (data_kind.empty())
    throw fail("no DATA line in the header");
  if (data_kind != "ascii" && data_kind != "binary")  // before anything is sized by the header
    throw fail("DATA " + data_kind + " is not supported (ascii and binary are)");
  if (names.empty() || sizes.size() != names.size() || types.size() != names.size())
    throw fail("FIELDS, SIZE and TYPE lines must list the same number of fields");
  if (counts.empty())
    counts.assign(names.size(), 1);
  if (counts.size() != names.size())
    throw fail("COUNT must list as many values as FIELDS");
  // WIDTH, HEIGHT, POINTS, SIZE and COUNT are claims of the header: each is bounded, and the
  // point count is checked against the bytes the file really holds, before anything is allocated.
  if (width > kMaxPcdPoints || height > kMaxPcdPoints || points > kMaxPcdPoints)
    throw fail("WIDTH " + std::to_string(width) + ", HEIGHT " + std::to_string(height) + " or POINTS " +
               std::to_string(points) + " is more than this reader takes (" + std::to_string(kMaxPcdPoints) + ")");
  for (size_t f = 0; f < sizes.size(); ++f)
    if (counts.size() == sizes.size() && (counts[f] < 1 || counts[f] > 4096))
      throw fail("field '" + names[f] + "' has COUNT " + std::to_string(counts[f]) + "; expected 1 to 4096");
  uint64_t n = width * height;
  if (n == 0 && have_points)
    n = points;  // the malformed-but-real header case
  else if (have_points && points != n)
    throw fail("POINTS " + std::to_string(points) + " disagrees with WIDTH x HEIGHT = " + std::to_string(n));

  PointBuffer buf;
  std::vector<uint32_t> file_offsets;
  uint32_t file_step = 0;
  for (size_t f = 0; f < names.size(); ++f)
  {
    const uint8_t t = pcdType(types[f], sizes[f]);
    if (t == 0)
      throw fail("field '" + names[f] + "' has unsupported TYPE " + types[f] + " SIZE " + std::to_string(sizes[f]));
    if (names[f] == "_")
      file_offsets.push_back(UINT32_MAX);  // padding, dropped
    else
    {
      buf.layout.append(names[f], t, counts[f]);
      file_offsets.push_back(file_step);
    }
    file_step += static_cast<uint32_t>(sizes[f] * counts[f]);
  }
  const uint32_t step = buf.layout.point_step;
  const std::streamoff data_start = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff file_end = in.tellg();
  in.seekg(data_start);
  if (data_start < 0 || file_end < data_start || !in)
    throw fail("cannot determine the size of the data");
  const uint64_t data_bytes = static_cast<uint64_t>(file_end - data_start);
  // An ASCII point is at least one character and one separator per value.
  uint64_t values = 0;
  for (int c : counts)
    values += static_cast<uint64_t>(c);
  const uint64_t room = data_kind == "binary" ? (file_step ? data_bytes / file_step : 0)
                                               : data_bytes / (2 * values) + 1;  // the last line may lack its newline
  if (n > room)
    throw fail("the header claims " + std::to_string(n) + " points, but the " + data_kind + " data holds " +
               std::to_string(data_bytes) + " bytes, room for at most " + std::to_string(room));
  buf.data.assign(n * step, 0);

  if (data_kind == "binary")
  {
    std::vector<uint8_t> raw(n * file_step);
    if (!in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size())))
      throw fail("binary data holds " + std::to_string(in.gcount() / file_step) + " points, header says " +
                 std::to_string(n));
    for (uint64_t i = 0; i < n; ++i)
    {
      size_t out_field = 0;
      for (size_t f = 0; f < names.size(); ++f)
      {
        if (file_offsets[f] == UINT32_MAX)
          continue;
        const PointField& pf = buf.layout.fields[out_field++];
        std::memcpy(buf.data.data() + i * step + pf.offset, raw.data() + i * file_step + file_offsets[f],
                    static_cast<size_t>(sizes[f]) * counts[f]);
      }
    }
  }
  else  // ascii
  {
    for (uint64_t i = 0; i < n; ++i)
    {
      if (!std::getline(in, line))
        throw fail("ASCII data ends after " + std::to_string(i) + " of " + std::to_string(n) + " points");
      std::istringstream ls(line);
      size_t out_field = 0;
      for (size_t f = 0; f < names.size(); ++f)
      {
        if (file_offsets[f] == UINT32_MAX)
        {
          double skip;
          for (int c = 0; c < counts[f]; ++c) ls >> skip;
          continue;
        }
        const PointField& pf = buf.layout.fields[out_field++];
        for (uint32_t c = 0; c < pf.count; ++c)
        {
          uint8_t* dst = buf.data.data() + i * step + pf.offset + c * fieldTypeSize(pf.datatype);
          switch (pf.datatype)
          {
            case kFloat32: parseInto<float>(ls, dst); break;
            case kFloat64: parseInto<double>(ls, dst); break;
            case kUint8: parseInto<uint8_t>(ls, dst); break;
            case kUint16: parseInto<uint16_t>(ls, dst); break;
            case kUint32: parseInto<uint32_t>(ls, dst); break;
            case kInt8: parseInto<int8_t>(ls, dst); break;
            case kInt16: parseInto<int16_t>(ls, dst); break;
            default: parseInto<int32_t>(ls, dst); break;
          }
        }
      }
      if (ls.fail())
        throw fail("ASCII point " + std::to_string(i) + " is malformed: '" + line + "'");
    }
  }
  return buf;
}

}  // namespace livox_surveillance
