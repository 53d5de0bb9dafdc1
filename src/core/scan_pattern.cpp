// Reading Livox scan-pattern tables from NumPy .npy files.
#include "livox_surveillance/scan_pattern.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <regex>
#include <stdexcept>

namespace livox_surveillance
{

NpyArray loadNpyFloat32(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error(path + ": cannot open file");
  char magic[8];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
    throw std::runtime_error(path + ": not a .npy file (bad magic)");
  const int major = static_cast<unsigned char>(magic[6]);
  uint32_t header_len = 0;
  if (major == 1)
  {
    unsigned char b[2];
    if (!in.read(reinterpret_cast<char*>(b), 2))
      throw std::runtime_error(path + ": truncated header");
    header_len = b[0] | (b[1] << 8);
  }
  else if (major == 2 || major == 3)
  {
    unsigned char b[4];
    if (!in.read(reinterpret_cast<char*>(b), 4))
      throw std::runtime_error(path + ": truncated header");
    header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<uint32_t>(b[3]) << 24);
  }
  else
    throw std::runtime_error(path + ": unsupported .npy format version " + std::to_string(major));
  if (header_len > (1u << 20))
    throw std::runtime_error(path + ": implausible header length");
  std::string header(header_len, '\0');
  if (!in.read(&header[0], header_len))
    throw std::runtime_error(path + ": truncated header");

  std::smatch m;
  if (!std::regex_search(header, m, std::regex("'descr'\\s*:\\s*'([^']*)'")) || m[1] != "<f4")
    throw std::runtime_error(path + ": dtype must be little-endian float32 ('<f4')");
  if (std::regex_search(header, m, std::regex("'fortran_order'\\s*:\\s*True")))
    throw std::runtime_error(path + ": Fortran-order arrays are not supported");
  if (!std::regex_search(header, m, std::regex("'shape'\\s*:\\s*\\(\\s*(\\d+)\\s*,\\s*(\\d*)\\s*,?\\s*\\)")))
    throw std::runtime_error(path + ": cannot read the array shape");
  NpyArray a;
  a.rows = std::stoull(m[1]);
  a.cols = m[2].length() ? std::stoull(m[2]) : 1;
  a.values.resize(a.rows * a.cols);
  const std::streamsize bytes = static_cast<std::streamsize>(a.values.size() * sizeof(float));
  if (!in.read(reinterpret_cast<char*>(a.values.data()), bytes))
    throw std::runtime_error(path + ": truncated data (expected " + std::to_string(bytes) + " bytes)");
  return a;
}

ScanPattern loadScanPatternNpy(const std::vector<std::string>& parts, double point_rate)
{
  if (parts.empty())
    throw std::runtime_error("no scan-pattern file given");
  if (!(point_rate > 0.0))
    throw std::runtime_error("point rate must be positive");
  ScanPattern pattern;
  pattern.point_rate = point_rate;
  for (const std::string& part : parts)
  {
    const NpyArray a = loadNpyFloat32(part);
    if (a.cols != 2)
      throw std::runtime_error(part + ": expected 2 columns (azimuth, elevation), got " + std::to_string(a.cols));
    for (size_t r = 0; r < a.rows; ++r)
    {
      pattern.azimuth.push_back(a.values[2 * r]);
      pattern.elevation.push_back(a.values[2 * r + 1]);
    }
  }
  return pattern;
}

}  // namespace livox_surveillance
