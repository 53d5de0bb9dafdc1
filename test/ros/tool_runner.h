// Running the package's command-line tools from a test: where they are, and their output.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>

namespace livox_surveillance_test
{

/// @brief Path of a tool of the package: the tools are built beside the test binaries
/// (devel/lib/livox_surveillance).
inline std::string toolPath(const std::string& tool)
{
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  const std::string self(buf, n > 0 ? n : 0);
  return self.substr(0, self.rfind('/') + 1) + tool;
}

/// @brief Runs @p cmd in a shell; returns its stdout and stderr, and in @p status its wait status
/// (as pclose() gives it: 0 for success; exitCode() for the exit code).
inline std::string run(const std::string& cmd, int* status)
{
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  char line[4096];
  while (p && std::fgets(line, sizeof line, p))
    out += line;
  *status = p ? ::pclose(p) : -1;
  return out;
}

/// @brief The exit code in a wait status, -1 when the command did not exit normally.
inline int exitCode(int status) { return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

}  // namespace livox_surveillance_test
