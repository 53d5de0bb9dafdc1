// Livox scan-pattern tables (.npy, .csv), sensor point rates and the built-in rosette model.
#include "livox_surveillance/scan_pattern.h"
#include "livox_surveillance/param_file.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace livox_surveillance
{

namespace
{
// Far above any scan pattern (the largest official table, HAP, is 8 MB); a sane upper bound.
constexpr uint64_t kMaxNpyBytes = 1ull << 32;
}  // namespace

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
  // The header's shape is a claim: it is checked against the file's real size before anything is
  // allocated, so a corrupt or hostile header cannot ask for terabytes.
  const std::string rows_text = m[1], cols_text = m[2].length() ? std::string(m[2]) : std::string("1");
  if (rows_text.size() > 15 || cols_text.size() > 15)
    throw std::runtime_error(path + ": the header's shape (" + rows_text + ", " + cols_text + ") is implausibly large");
  a.rows = std::stoull(rows_text);
  a.cols = std::stoull(cols_text);
  const std::streamoff data_start = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff data_bytes = in.tellg() - data_start;
  in.seekg(data_start);
  if (data_start < 0 || data_bytes < 0 || !in)
    throw std::runtime_error(path + ": cannot determine the size of the data");
  if (a.cols != 0 && a.rows > static_cast<uint64_t>(data_bytes) / sizeof(float) / a.cols)
    throw std::runtime_error(path + ": truncated or corrupt: the header claims " + std::to_string(a.rows) + " x " +
                             std::to_string(a.cols) +
                             " float32 values but the file holds " + std::to_string(data_bytes) + " bytes of data");
  const uint64_t claimed = static_cast<uint64_t>(a.rows) * a.cols * sizeof(float);  // bounded by the file now
  if (claimed > kMaxNpyBytes)
    throw std::runtime_error(path + ": " + std::to_string(claimed) + " bytes of data is more than this reader takes (" +
                             std::to_string(kMaxNpyBytes) + ")");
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
      const float az = a.values[2 * r], el = a.values[2 * r + 1];
      // Directions, in radians: anything else is a table in other units or a corrupt file.
      if (!(std::fabs(az) <= M_PI) || !(std::fabs(el) <= M_PI / 2))
        throw std::runtime_error(part + ": row " + std::to_string(r) + " has azimuth " + std::to_string(az) +
                                 " rad and elevation " + std::to_string(el) +
                                 " rad; expected finite radians within [-pi, pi] and [-pi/2, pi/2]");
      pattern.azimuth.push_back(az);
      pattern.elevation.push_back(el);
    }
  }
  return pattern;
}

namespace
{
constexpr double kDeg = M_PI / 180.0;

bool endsWith(const std::string& s, const std::string& suffix)
{
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Parses one CSV cell as a finite double; false when it is not a number.
bool parseCell(const std::string& cell, double* v)
{
  const size_t end = cell.find_last_not_of(" \t\r");
  return end != std::string::npos && parseFinite(cell.substr(0, end + 1), v);
}
}  // namespace

ScanPattern loadScanPatternCsv(const std::string& path, double point_rate)
{
  if (!(point_rate > 0.0))
    throw std::runtime_error(path + ": point rate must be positive");
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open file");
  ScanPattern pattern;
  pattern.point_rate = point_rate;
  std::string line;
  size_t line_no = 0;
  double last_time = -INFINITY;
  while (std::getline(in, line))
  {
    ++line_no;
    if (line.empty() || line == "\r")
      continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ','))
      cells.push_back(cell);
    double t = 0, az = 0, zen = 0;
    const bool numeric = cells.size() == 3 && parseCell(cells[0], &t) && parseCell(cells[1], &az) &&
                         parseCell(cells[2], &zen);
    if (!numeric)
    {
      // Livox's tables start with the header "Time/s,Azimuth/deg,Zenith/deg".
      if (line_no == 1 && line.find("Time") != std::string::npos)
        continue;
      throw std::runtime_error(path + ":" + std::to_string(line_no) +
                               ": expected three numbers 'Time/s,Azimuth/deg,Zenith/deg', got '" + line + "'");
    }
    if (t < last_time)
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": time goes backwards (" +
                               std::to_string(t) + " s after " + std::to_string(last_time) + " s)");
    if (std::fabs(az) > 180.0)
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": azimuth must be in [-180, 180] deg, got " +
                               std::to_string(az));
    if (zen < 0.0 || zen > 180.0)
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": zenith must be in [0, 180] deg, got " +
                               std::to_string(zen));
    last_time = t;
    pattern.azimuth.push_back(static_cast<float>(az * kDeg));
    pattern.elevation.push_back(static_cast<float>((90.0 - zen) * kDeg));
  }
  if (pattern.azimuth.empty())
    throw std::runtime_error(path + ": no rows");
  return pattern;
}

ScanPattern loadScanPattern(const std::vector<std::string>& files, double point_rate)
{
  if (files.size() == 1 && (endsWith(files[0], ".csv") || endsWith(files[0], ".CSV")))
    return loadScanPatternCsv(files[0], point_rate);
  for (const std::string& f : files)
    if (!endsWith(f, ".npy"))
      throw std::runtime_error(f + ": scan-pattern files must be .npy parts or one .csv file");
  return loadScanPatternNpy(files, point_rate);
}

double sensorPointRate(const std::string& sensor)
{
  if (sensor == "avia" || sensor == "horizon")
    return 240000.0;
  if (sensor == "mid40" || sensor == "mid70")
    return 100000.0;
  if (sensor == "mid360")
    return 200000.0;
  if (sensor == "hap")
    return 452000.0;
  throw std::invalid_argument("unknown sensor '" + sensor + "'; known: avia horizon mid40 mid70 mid360 hap");
}

int sensorBeams(const std::string& sensor)
{
  if (sensor == "avia" || sensor == "horizon" || sensor == "hap")
    return 6;
  if (sensor == "mid360")
    return 4;
  if (sensor == "mid40" || sensor == "mid70")
    return 1;
  throw std::invalid_argument("unknown sensor '" + sensor + "'; known: avia horizon mid40 mid70 mid360 hap");
}

RosetteModel RosetteModel::avia()
{
  RosetteModel m;
  // Least-squares fit to beam 0 of the official Avia table (scan_patterns/avia_part*.npy):
  // its spectrum has two dominant lines; the rest (~1.5 deg rms) are intermodulation products
  // of the real prisms' non-linearity, which hardly change how the lattice fills.
  m.amplitude1 = 17.269 * kDeg;
  m.frequency1 = -40.80;
  m.phase1 = M_PI;
  m.amplitude2 = 16.522 * kDeg;
  m.frequency2 = 131.55;
  m.phase2 = M_PI;
  // Per-beam mean directions of the table: a vertical line of six beams 0.978 deg apart.
  for (double el : {2.4530, 1.4751, 0.4973, -0.4805, -1.4583, -2.4361})
  {
    m.beam_azimuth.push_back(-0.0213 * kDeg);
    m.beam_elevation.push_back(el * kDeg);
  }
  m.point_rate = 240000.0;
  return m;
}

ScanSource ScanSource::fromTable(ScanPattern table, int beams)
{
  if (table.azimuth.empty() || table.azimuth.size() != table.elevation.size())
    throw std::invalid_argument("scan-pattern table is empty or its columns differ in length");
  if (beams < 1)
    throw std::invalid_argument("beams must be at least 1, got " + std::to_string(beams));
  if (!(table.point_rate > 0.0))
    throw std::invalid_argument("point rate must be positive");
  ScanSource s;
  s.point_rate_ = table.point_rate;
  s.beams_ = beams;
  s.table_ = std::move(table);
  return s;
}

ScanSource ScanSource::fromModel(const RosetteModel& model)
{
  if (model.beam_azimuth.empty() || model.beam_azimuth.size() != model.beam_elevation.size() ||
      model.beam_azimuth.size() > 255)
    throw std::invalid_argument("rosette model needs 1 to 255 beams with an azimuth and an elevation each");
  if (!(model.point_rate > 0.0))
    throw std::invalid_argument("point rate must be positive");
  ScanSource s;
  s.model_ = model;
  s.beams_ = static_cast<int>(model.beam_azimuth.size());
  s.point_rate_ = model.point_rate;
  return s;
}

void ScanSource::direction(uint64_t index, float* azimuth, float* elevation, uint8_t* line) const
{
  const uint64_t beam = index % static_cast<uint64_t>(beams_);
  *line = static_cast<uint8_t>(beam);
  if (!table_.azimuth.empty())
  {
    const size_t row = static_cast<size_t>(index % table_.azimuth.size());
    *azimuth = table_.azimuth[row];
    *elevation = table_.elevation[row];
    return;
  }
  // The beams of one firing share its time. Phases are reduced in double precision from the
  // firing count so that hours into a run the pattern is as exact as at its start.
  const uint64_t firing = index / static_cast<uint64_t>(beams_);
  const double t = static_cast<double>(firing * static_cast<uint64_t>(beams_)) / point_rate_;
  const double a1 = 2.0 * M_PI * std::fmod(model_.frequency1 * t, 1.0) + model_.phase1;
  const double a2 = 2.0 * M_PI * std::fmod(model_.frequency2 * t, 1.0) + model_.phase2;
  *azimuth = static_cast<float>(model_.beam_azimuth[beam] + model_.amplitude1 * std::cos(a1) +
                                model_.amplitude2 * std::cos(a2));
  *elevation = static_cast<float>(model_.beam_elevation[beam] + model_.amplitude1 * std::sin(a1) +
                                  model_.amplitude2 * std::sin(a2));
}

}  // namespace livox_surveillance
