// Shared helpers for tests that read the real Livox data beside the checkout.
#pragma once

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace livox_surveillance_test
{

/// @brief The real-data folder: $LIVOX_DATA_DIR, else ../shared/data/livox beside the checkout.
inline std::string dataDir()
{
  const char* env = std::getenv("LIVOX_DATA_DIR");
  return env && *env ? env : LIVOX_DATA_DIR_DEFAULT;
}

/// @brief Path of a data file; throws (failing the test loudly) when it is missing.
inline std::string dataFile(const std::string& relative)
{
  const std::string path = dataDir() + "/" + relative;
  std::ifstream f(path);
  if (!f)
    throw std::runtime_error("missing real-data file " + path +
                             " (tests need ../shared/data/livox beside the checkout, or LIVOX_DATA_DIR)");
  return path;
}

/// @brief x y z of an ASCII PCD with fields x y z intensity, every point kept (no-returns too).
inline std::vector<Eigen::Vector3f> readAsciiPcdXyz(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot open " + path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("DATA", 0) == 0)
    {
      if (line.find("ascii") == std::string::npos)
        throw std::runtime_error(path + ": not an ASCII PCD");
      break;
    }
  std::vector<Eigen::Vector3f> pts;
  while (std::getline(in, line))
  {
    std::istringstream s(line);
    float x, y, z;
    if (s >> x >> y >> z)
      pts.emplace_back(x, y, z);
  }
  return pts;
}

}  // namespace livox_surveillance_test
