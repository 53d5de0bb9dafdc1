// A scratch directory for one test, removed with its contents when the test is done.
#pragma once

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace livox_surveillance_test
{

/// A fresh directory `$TMPDIR/PREFIX_XXXXXX`, removed with everything in it on destruction, so
/// that repeated test runs leave nothing behind (the tool tests write bags of 100 MB).
class TempDir
{
public:
  explicit TempDir(const std::string& prefix)
  {
    std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
    if (!::mkdtemp(&tmpl[0]))
      throw std::runtime_error("cannot create a temporary directory " + tmpl);
    path_ = tmpl;
  }
  ~TempDir()
  {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  /// @brief Path of @p name inside the directory.
  std::string file(const std::string& name) const { return path_ + "/" + name; }

private:
  std::string path_;
};

/// @brief A private scratch directory of this test binary (`$TMPDIR/livox_test_XXXXXX`), made on
/// first use and removed with its contents when the binary exits: never a fixed name in /tmp.
inline const std::string& scratchDir()
{
  static const TempDir dir("livox_test");
  return dir.path();
}

}  // namespace livox_surveillance_test
