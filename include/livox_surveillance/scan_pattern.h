// Livox scan patterns: the official per-point firing directions (.npy / .csv tables), the sensors'
// point rates and beam counts, and a built-in model of the Avia's double-prism rosette.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace livox_surveillance
{

/// A 2-D float32 array read from a NumPy .npy file, row-major.
struct NpyArray
{
  std::vector<float> values;
  size_t rows = 0;
  size_t cols = 0;
};

/// @brief Reads a little-endian float32 C-order .npy file of one or two dimensions.
/// Hand-written because none of the project's dependencies reads .npy; it accepts exactly
/// what NumPy's np.save writes for such arrays (format 1.0, 2.0 and 3.0 headers).
/// @throws std::runtime_error naming the file and the problem (missing, truncated, other dtype).
NpyArray loadNpyFloat32(const std::string& path);

/// Firing directions of a scan pattern, in firing order.
struct ScanPattern
{
  std::vector<float> azimuth;    ///< rad
  std::vector<float> elevation;  ///< rad
  double point_rate = 240000.0;  ///< points per second

  size_t size() const { return azimuth.size(); }
};

/// @brief Loads an official Livox pattern table given as one or more .npy parts (columns
/// azimuth, elevation in rad), concatenated in the given order.
ScanPattern loadScanPatternNpy(const std::vector<std::string>& parts, double point_rate);

/// @brief Loads a table in Livox's simulation CSV format: a header line, then rows
/// `Time/s,Azimuth/deg,Zenith/deg` (elevation = 90 deg - zenith). The time column is checked to
/// be non-decreasing but not used: points are timed by @p point_rate, as the sensor fires them.
/// @throws std::runtime_error naming the file, the line and the problem.
ScanPattern loadScanPatternCsv(const std::string& path, double point_rate);

/// @brief Loads a table from .npy parts or a single .csv file, chosen by file extension.
ScanPattern loadScanPattern(const std::vector<std::string>& files, double point_rate);

/// @brief Points per second of a Livox sensor: avia and horizon 240,000, mid40 and mid70 100,000,
/// mid360 200,000, hap 452,000.
/// @throws std::invalid_argument for an unknown name (the message lists the known ones).
double sensorPointRate(const std::string& sensor);

/// @brief Number of beams fired together (rows of a table come in groups of this size):
/// avia, horizon and hap 6, mid360 4, mid40 and mid70 1. Measured on the official tables as
/// the row lag with the smallest median step.
int sensorBeams(const std::string& sensor);

/// Parameters of the built-in rosette: each beam's direction is its fixed offset plus the sum
/// of two counter-rotating deflections (first-order model of a Risley double prism).
struct RosetteModel
{
  double amplitude1 = 0.0;   ///< rad, deflection of the first prism
  double frequency1 = 0.0;   ///< Hz, signed: the sense of rotation
  double phase1 = 0.0;       ///< rad at t = 0
  double amplitude2 = 0.0;
  double frequency2 = 0.0;
  double phase2 = 0.0;
  std::vector<double> beam_azimuth;    ///< rad, per beam
  std::vector<double> beam_elevation;  ///< rad, per beam
  double point_rate = 240000.0;

  /// @brief The Avia: six beams 0.98 deg apart in elevation behind prisms turning at -40.8 Hz
  /// and +131.55 Hz with deflections of 17.27 and 16.52 deg. Fitted to the official Avia table
  /// (its two strongest Fourier components and per-beam means); the fit reproduces the table's
  /// lattice occupancy at 100 ms and 1 s to within 2 %.
  static RosetteModel avia();
};

/// The firing direction of every point of an endless stream: a table looped when it ends, or
/// the rosette model. Point i is fired at i / pointRate() seconds.
class ScanSource
{
public:
  /// @brief A looping table; line = row % beams.
  /// @throws std::invalid_argument for an empty table, beams < 1 or a non-positive point rate.
  static ScanSource fromTable(ScanPattern table, int beams);
  /// @brief The built-in model.
  /// @throws std::invalid_argument for a model without beams or with a non-positive rate.
  static ScanSource fromModel(const RosetteModel& model);

  /// @brief Direction (rad) and beam of point @p index.
  void direction(uint64_t index, float* azimuth, float* elevation, uint8_t* line) const;

  double pointRate() const { return point_rate_; }
  int beams() const { return beams_; }
  bool isTable() const { return !table_.azimuth.empty(); }
  /// @brief Rows of the table (0 for the model).
  size_t tableSize() const { return table_.size(); }

private:
  ScanSource() = default;
  ScanPattern table_;
  RosetteModel model_;
  int beams_ = 1;
  double point_rate_ = 240000.0;
};

}  // namespace livox_surveillance
