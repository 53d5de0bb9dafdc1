// rostest: kill -9 of the nodelet manager of pipeline.launch respawn:=true; the segmenter resumes
// from its last autosave (at most one autosave period of learning lost).
#include <signal.h>
#include <sys/stat.h>

#include <mutex>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include "../core/temp_dir.h"
#include "livox_surveillance/SegmenterStats.h"
#include "livox_surveillance/background_model.h"
#include "livox_surveillance/spherical_projection.h"
#include "ros_test_utils.h"

using namespace livox_surveillance;
using livox_surveillance_test::pidOf;
using livox_surveillance_test::TempDir;
using livox_surveillance_test::waitFor;

namespace
{
const std::string kNs = "/livox_surveillance/";
const std::string kManager = kNs + "livox_manager";

bool exists(const std::string& path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}
}  // namespace

TEST(PipelineRespawn, KilledManagerComesBackAndTheSegmenterResumesFromItsLastAutosave)
{
  ros::NodeHandle nh;
  std::mutex m;
  std::vector<SegmenterStatsConstPtr> stats;
  ros::Subscriber sub = nh.subscribe<SegmenterStats>(kNs + "segmenter_stats", 100,
                                                     [&](const SegmenterStatsConstPtr& s) {
                                                       std::lock_guard<std::mutex> lock(m);
                                                       stats.push_back(s);
                                                     });
  auto count = [&] {
    std::lock_guard<std::mutex> lock(m);
    return stats.size();
  };
  ASSERT_TRUE(waitFor([&] { return count() >= 5; }, 60.0)) << "the pipeline labels nothing";

  // The model file must be private to this test: a folder made now. The segmenter reads
  // ~model_path when it is loaded, so the first respawn picks it up.
  TempDir dir("livox_respawn");
  const std::string model = dir.file("model.bin");
  nh.setParam(kNs + "background_segmenter/model_path", model);
  nh.setParam(kNs + "background_segmenter/autosave_interval", 2.0);

  int pid = pidOf(kManager);
  ASSERT_GT(pid, 0);
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int respawned = 0;
  ASSERT_TRUE(waitFor([&] { return (respawned = pidOf(kManager)) > 0 && respawned != pid; }, 60.0))
      << "the manager was not respawned";
  {
    std::lock_guard<std::mutex> lock(m);
    stats.clear();
  }
  ASSERT_TRUE(waitFor([&] { return count() >= 5; }, 60.0)) << "no labelled frames after the respawn";
  // Learning with autosaves every 2 s: wait for two, so the file holds seconds of learning.
  ASSERT_TRUE(waitFor([&] { return exists(model); }, 20.0)) << "no autosave to " << model;
  waitFor([] { return false; }, 4.5);

  // kill -9 again: whatever the segmenter learnt since its last autosave is lost, nothing more.
  pid = respawned;
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  BackgroundModel saved(latticePreset("avia"), BackgroundModelConfig());
  ASSERT_EQ(saved.load(model), "") << "the autosaved model does not load";
  const double saved_coverage = 100.0 * saved.coverage();
  EXPECT_GT(saved_coverage, 30.0) << "the autosave holds almost nothing";
  {
    std::lock_guard<std::mutex> lock(m);
    stats.clear();
  }
  ASSERT_TRUE(waitFor([&] { return (respawned = pidOf(kManager)) > 0 && respawned != pid; }, 60.0));
  ASSERT_TRUE(waitFor([&] { return count() >= 1; }, 60.0)) << "no labelled frames after the second respawn";
  std::lock_guard<std::mutex> lock(m);
  // The first frame after the respawn is labelled against the loaded model: its coverage is the
  // saved one (plus what that one frame adds), where a fresh model would show one frame's ~6 %.
  EXPECT_GE(stats.front()->model_coverage, saved_coverage - 0.01);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "pipeline_respawn_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
