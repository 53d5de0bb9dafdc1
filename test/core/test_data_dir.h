// Locating the real Livox data beside the checkout for tests (env LIVOX_DATA_DIR overrides).
#pragma once

#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace livox_surveillance_test
{

/// @brief Directory of the real Livox data: $LIVOX_DATA_DIR, else ../shared/data/livox.
inline std::string dataDir()
{
  const char* env = std::getenv("LIVOX_DATA_DIR");
  return env && *env ? std::string(env) : std::string(LIVOX_DATA_DIR_DEFAULT);
}

/// @brief Full path of a data file; fails the test (naming the path) when it is missing.
inline std::string requireDataFile(const std::string& relative)
{
  const std::string path = dataDir() + "/" + relative;
  std::ifstream f(path);
  EXPECT_TRUE(f.good()) << "missing real data file " << path
                        << " (set LIVOX_DATA_DIR to the folder holding scan_patterns/)";
  return path;
}

}  // namespace livox_surveillance_test
