// Replays the seed corpus and regression inputs of the serialized-driver-message harness
// (test/fuzz/fuzz_custom.cpp) in the normal build.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>

#include "../fuzz/fuzz_custom.cpp"

TEST(FuzzCorpus, SerializedDriverMessages)
{
  namespace fs = std::filesystem;
  size_t n = 0;
  for (const char* kind : {"corpus", "regressions"})
  {
    const fs::path dir = fs::path(LIVOX_PACKAGE_DIR) / "test" / "fuzz" / kind / "custom";
    if (!fs::is_directory(dir))
      continue;
    for (const fs::directory_entry& e : fs::directory_iterator(dir))
    {
      std::ifstream f(e.path(), std::ios::binary);
      const std::vector<uint8_t> data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      SCOPED_TRACE(e.path().string());
      fuzz_custom(data.data(), data.size());
      ++n;
    }
  }
  EXPECT_GE(n, 2u);
}
