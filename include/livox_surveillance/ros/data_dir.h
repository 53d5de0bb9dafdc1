// Where the tools find the real Livox data when they are not told.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <ros/package.h>

namespace livox_surveillance
{

/// @brief The real-data folder: $LIVOX_DATA_DIR, else ../shared/data/livox beside the checkout the
/// package was found in (its package.xml is a link to the checkout's). Looked up at run time, so
/// no path of the build machine is compiled into a binary; "" when there is none.
inline std::string defaultDataDir()
{
  const char* env = std::getenv("LIVOX_DATA_DIR");
  if (env && *env)
    return env;
  const std::string pkg = ros::package::getPath("livox_surveillance");
  std::error_code ec;
  if (pkg.empty())
    return "";
  const std::filesystem::path xml = std::filesystem::canonical(pkg + "/package.xml", ec);
  if (ec)
    return "";
  const std::filesystem::path dir = xml.parent_path().parent_path() / "shared" / "data" / "livox";
  return std::filesystem::is_directory(dir, ec) ? dir.string() : "";
}

}  // namespace livox_surveillance
