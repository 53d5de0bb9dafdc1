// Shared pieces of the fuzz harnesses: one entry point per decoder, usable by libFuzzer and by
// the corpus replay gtest, and a private scratch file for readers that take a path.
#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <string>

namespace livox_surveillance_fuzz
{

/// A file in a private directory of this process (mkdtemp), rewritten for every input and removed
/// with the directory at exit.
class ScratchFile
{
public:
  explicit ScratchFile(const std::string& name)
  {
    std::string tmpl = (std::filesystem::temp_directory_path() / "livox_fuzz_XXXXXX").string();
    if (!::mkdtemp(&tmpl[0]))
      throw std::runtime_error("cannot create a scratch directory");
    dir_ = tmpl;
    path_ = dir_ + "/" + name;
  }
  ~ScratchFile()
  {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  /// @brief Writes @p size bytes to the file (replacing it) and returns its path.
  const std::string& write(const uint8_t* data, size_t size)
  {
    FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f)
      throw std::runtime_error("cannot write " + path_);
    if (size)
      std::fwrite(data, 1, size, f);
    std::fclose(f);
    return path_;
  }
  const std::string& dir() const { return dir_; }

private:
  std::string dir_, path_;
};

/// @brief Runs @p f on one input. A decoder refusing bad input with std::runtime_error or
/// std::invalid_argument (a message naming the problem) is correct behaviour. Anything else is a
/// finding and is left to escape, so that libFuzzer (or the replay test) reports it: a
/// std::bad_alloc or std::length_error means a size from the input reached an allocation
/// unchecked, std::out_of_range a number from the input was not range-checked.
template <class F>
int guardedRun(F&& f)
{
  try
  {
    f();
  }
  catch (const std::runtime_error&)
  {
  }
  catch (const std::invalid_argument&)
  {
  }
  return 0;
}

/// @brief As guardedRun(), stricter, for the readers of the files a user gives (parameter,
/// correspondence, camera and image files): a refusal must be std::runtime_error or
/// std::invalid_argument whose message names @p path. Anything else is a finding and aborts:
/// a yaml-cpp or OpenCV exception escaping the reader (a message without the file), or a message
/// that does not say which file is wrong.
template <class F>
int guardedRunNaming(const std::string& path, F&& f)
{
  auto check = [&](const std::exception& e, const char* kind) {
    const std::string what = e.what();
    if (what.find(path) == std::string::npos)
    {
      std::fprintf(stderr, "finding: %s refusal without the file's name: %s\n", kind, what.c_str());
      std::abort();
    }
  };
  try
  {
    f();
  }
  catch (const std::invalid_argument& e)
  {
    check(e, "std::invalid_argument");
  }
  catch (const std::runtime_error& e)  // YAML::Exception is one: it must not escape unnamed either
  {
    check(e, "std::runtime_error");
  }
  return 0;
}

}  // namespace livox_surveillance_fuzz

/// Declares harness NAME: `int fuzz_NAME(const uint8_t*, size_t)` for the replay test and, when
/// built for libFuzzer (LIVOX_LIBFUZZER), the LLVMFuzzerTestOneInput entry point calling it.
#ifdef LIVOX_LIBFUZZER
#define LIVOX_FUZZ_HARNESS(NAME)                                                  \
  int fuzz_##NAME(const uint8_t* data, size_t size);                              \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)         \
  {                                                                               \
    return fuzz_##NAME(data, size);                                               \
  }                                                                               \
  int fuzz_##NAME(const uint8_t* data, size_t size)
#else
#define LIVOX_FUZZ_HARNESS(NAME) int fuzz_##NAME(const uint8_t* data, size_t size)
#endif
