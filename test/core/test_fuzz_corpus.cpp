// Replays the fuzz harnesses' seed corpora and every regression input (test/fuzz/) through the
// same entry points libFuzzer drives, in the normal build: what a fuzzer once found stays fixed.
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>

#include "livox_surveillance/background_model.h"
#include "temp_dir.h"

// The harnesses themselves (each defines fuzz_NAME(); LIVOX_LIBFUZZER is not set here).
#include "../fuzz/fuzz_cloud.cpp"
#include "../fuzz/fuzz_csv.cpp"
#include "../fuzz/fuzz_model.cpp"
#include "../fuzz/fuzz_npy.cpp"
#include "../fuzz/fuzz_pcd.cpp"
#include "../fuzz/fuzz_scene.cpp"
#include "../fuzz/fuzz_range_tiff.cpp"
#include "../fuzz/fuzz_correspondences.cpp"
#include "../fuzz/fuzz_camera_config.cpp"
#include "../fuzz/fuzz_params.cpp"

namespace
{
namespace fs = std::filesystem;

std::vector<uint8_t> bytes(const fs::path& p)
{
  std::ifstream f(p, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

/// Caps this process's address space at what it uses now plus 768 MiB, as libFuzzer's
/// -malloc_limit_mb does: an input that makes a reader allocate by an unchecked size then
/// fails here with std::bad_alloc instead of quietly succeeding on a large machine.
void capMemory()
{
  static bool done = false;
  if (done)
    return;
  done = true;
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0;
  statm >> pages;
  const rlim_t limit = static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE)) + (768ull << 20);
  const rlimit r{limit, limit};
  ::setrlimit(RLIMIT_AS, &r);
}

/// Runs every file of corpus/NAME and regressions/NAME through @p harness; returns how many.
size_t replay(const std::string& name, int (*harness)(const uint8_t*, size_t))
{
  capMemory();
  size_t n = 0;
  for (const char* kind : {"corpus", "regressions"})
  {
    const fs::path dir = fs::path(LIVOX_PACKAGE_DIR) / "test" / "fuzz" / kind / name;
    if (!fs::is_directory(dir))
      continue;
    for (const fs::directory_entry& e : fs::directory_iterator(dir))
    {
      const std::vector<uint8_t> data = bytes(e.path());
      SCOPED_TRACE(e.path().string());
      EXPECT_NO_FATAL_FAILURE(harness(data.data(), data.size()));
      ++n;
    }
  }
  return n;
}
}  // namespace

TEST(FuzzCorpus, Pcd) { EXPECT_GE(replay("pcd", fuzz_pcd), 3u); }
TEST(FuzzCorpus, Npy) { EXPECT_GE(replay("npy", fuzz_npy), 1u); }
TEST(FuzzCorpus, Csv) { EXPECT_GE(replay("csv", fuzz_csv), 1u); }
TEST(FuzzCorpus, Cloud) { EXPECT_GE(replay("cloud", fuzz_cloud), 3u); }
TEST(FuzzCorpus, Model) { EXPECT_GE(replay("model", fuzz_model), 1u); }
TEST(FuzzCorpus, RangeTiff) { EXPECT_GE(replay("range_tiff", fuzz_range_tiff), 2u); }
TEST(FuzzCorpus, Correspondences) { EXPECT_GE(replay("correspondences", fuzz_correspondences), 2u); }
TEST(FuzzCorpus, CameraConfig) { EXPECT_GE(replay("camera_config", fuzz_camera_config), 2u); }
TEST(FuzzCorpus, Params) { EXPECT_GE(replay("params", fuzz_params), 3u); }

TEST(FuzzCorpus, SceneAndTheShippedScenes)
{
  EXPECT_GE(replay("scene", fuzz_scene), 0u);
  size_t shipped = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(LIVOX_PACKAGE_DIR) / "scenes"))
  {
    const std::vector<uint8_t> data = bytes(e.path());
    fuzz_scene(data.data(), data.size());
    ++shipped;
  }
  EXPECT_GE(shipped, 3u);
}

// A model file written now (so the valid path is replayed even if the committed seed ages).
TEST(FuzzCorpus, FreshlySavedModelLoads)
{
  const livox_surveillance::LatticeSpec lattice = livox_surveillance::makeLattice("fuzz", 10.0, 8.0, 10, 8);
  const livox_surveillance::BackgroundModel model(lattice, livox_surveillance::BackgroundModelConfig());
  const std::string path = livox_surveillance_test::scratchDir() + "/seed_model.bin";
  ASSERT_EQ(model.save(path), "");
  const std::vector<uint8_t> data = bytes(path);
  fuzz_model(data.data(), data.size());
  livox_surveillance::BackgroundModel loaded(lattice, livox_surveillance::BackgroundModelConfig());
  EXPECT_EQ(loaded.load(path), "");
  if (const char* out = std::getenv("LIVOX_WRITE_MODEL_SEED"))  // test/fuzz/corpus/model/ seed
    std::filesystem::copy_file(path, out, std::filesystem::copy_options::overwrite_existing);
}
