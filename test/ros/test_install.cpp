// The installed package works alone: install the workspace into a private folder, then check it
// from an environment made only of its local_setup.bash (test/install/check_install.py).
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "../core/temp_dir.h"
#include "tool_runner.h"

using livox_surveillance_test::run;
using livox_surveillance_test::toolPath;

TEST(Install, PipelineRunsFromTheInstallSpaceAlone)
{
  livox_surveillance_test::TempDir dir("livox_install");
  int status = 0;
  // DESTDIR, not --prefix: catkin installs its setup files to an absolute CMAKE_INSTALL_PREFIX.
  std::string out = run("DESTDIR=" + dir.file("root") + " cmake --install " LIVOX_CMAKE_BINARY_DIR, &status);
  ASSERT_EQ(status, 0) << out;
  const std::string prefix = dir.file("root") + LIVOX_INSTALL_PREFIX;
  ASSERT_TRUE(std::filesystem::exists(prefix + "/local_setup.bash")) << out;

  // No installed binary names the source tree, the build tree or the real-data folder.
  namespace fs = std::filesystem;
  const std::vector<std::string> forbidden = {LIVOX_CMAKE_BINARY_DIR, LIVOX_PACKAGE_DIR "/src",
                                              LIVOX_PACKAGE_DIR "/include", LIVOX_DATA_DIR_DEFAULT};
  size_t binaries = 0;
  for (const auto& e : fs::recursive_directory_iterator(prefix + "/lib"))
  {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || (e.path().extension() != ".so" && e.path().parent_path().filename() != "livox_surveillance"))
      continue;
    std::ifstream in(e.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const std::string& f : forbidden)
    {
#ifdef __SANITIZE_ADDRESS__
      // The sanitizer build (run_tests.sh --sanitize) keeps line tables (-g1) for its reports, and
      // they name the build folder (DW_AT_comp_dir): it is a test build, never the shipped one.
      if (f == LIVOX_CMAKE_BINARY_DIR)
        continue;
#endif
      EXPECT_EQ(bytes.find(f), std::string::npos) << e.path() << " contains " << f;
    }
    ++binaries;
  }
  EXPECT_GE(binaries, 10u);  // 3 libraries, 7 tools

  // A clean environment: only the install space's local_setup.bash (no devel space, no source).
  // A sanitizer build's plugins need its runtime preloaded into the nodelet manager: its settings
  // pass through (they are empty in a normal build).
  std::string sanitizer_env;
  for (const char* v : {"LD_PRELOAD", "ASAN_OPTIONS", "LSAN_OPTIONS", "UBSAN_OPTIONS"})
    if (const char* value = std::getenv(v))
      sanitizer_env += std::string(v) + "='" + value + "' ";
  out = run("env -i " + sanitizer_env + "HOME=" + dir.path() + " ROS_HOME=" + dir.file("ros_home") + " PATH=/usr/bin:/bin bash -c '" +
                "source " + prefix + "/local_setup.bash && /usr/bin/python3 " LIVOX_PACKAGE_DIR
                "/test/install/check_install.py " + prefix + " " + dir.path() + "'",
            &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("labelled frames"), std::string::npos) << out;
}
