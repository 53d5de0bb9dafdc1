// A nodelet's rosparam file works offline unchanged: process_bag and evaluate read it with --params.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>

#include "../core/temp_dir.h"
#include "tool_runner.h"

using livox_surveillance_test::run;
using livox_surveillance_test::toolPath;

TEST(ToolParams, NodeletRosparamFileIsAcceptedByProcessBagAndEvaluate)
{
  livox_surveillance_test::TempDir dir("livox_tool_params");
  int status = 0;
  std::string out = run(toolPath("simulate_bag") + " --quiet --scene courtyard --duration 3 --format pointcloud2 " +
                            dir.file("in.bag"),
                        &status);
  ASSERT_EQ(status, 0) << out;
  // What a user's launch file sets, as `rosparam dump` writes it: the nodelet keys process_bag
  // once refused ("unknown parameter") included.
  std::ofstream(dir.file("launch.yaml")) << "livox_surveillance:\n"
                                            "  frame_integrator:\n"
                                            "    input_type: pointcloud2\n    sensor: avia\n"
                                            "    integration_time: 0.1\n    max_points_per_message: 500000\n"
                                            "  background_segmenter:\n    sensor: avia\n"
                                            "    model_path: ''\n    autosave_interval: 60.0\n"
                                            "    background_cloud_rate: 1.0\n    absorb_time: 20.0\n"
                                            "    evidence_threshold: 0.1\n";
  out = run(toolPath("process_bag") + " --params " + dir.file("launch.yaml") + " " + dir.file("in.bag") + " " +
                dir.file("out.bag"),
            &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(out.find("unknown parameter"), std::string::npos) << out;
  out = run(toolPath("evaluate") + " " + dir.file("out.bag") + " --warmup 1 --params " + dir.file("launch.yaml") +
                " --plots " + dir.file("eval"),
            &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("MoG (this package)"), std::string::npos) << out;

  // A misspelt key is still refused, naming the file and the key.
  std::ofstream(dir.file("typo.yaml")) << "background_segmenter:\n  absorb_tme: 20.0\n";
  out = run(toolPath("process_bag") + " --params " + dir.file("typo.yaml") + " " + dir.file("in.bag") + " " +
                dir.file("out2.bag"),
            &status);
  EXPECT_NE(status, 0) << out;
  EXPECT_NE(out.find("key 'absorb_tme': unknown parameter"), std::string::npos) << out;
}

// The tools on the CommandLine layer: --help exits 0, usage errors exit 2 naming the option,
// and a bad number is a usage error, never an uncaught exception (evaluate --warmup abc: 134).
TEST(ToolCommandLines, HelpUnknownOptionsAndBadNumbers)
{
  struct Case
  {
    std::string tool, bad_number;
  };
  const std::vector<Case> cases = {{"evaluate", "x.bag --warmup abc"},
                                   {"evaluate", "x.bag --median-frames 1.5"},
                                   {"benchmark_segmenter", "--seconds ten"},
                                   {"benchmark_integrator", "p.npy --runs 0"},
                                   {"benchmark_simulator", "--runs 2.5"},
                                   // issue 9's and issue 10's tools
                                   {"interpolate_background", ""},  // no number option
                                   {"evaluate_interpolation", "--pcd-width abc"},
                                   {"benchmark_interpolation", "--runs abc"},
                                   {"benchmark_interpolation", "--share 0.5"},
                                   {"solve_pnp", "c.yaml --ransac-threshold abc"},
                                   {"solve_pnp", "c.yaml --ransac-threshold 0"},
                                   {"register_clouds", "a.pcd b.pcd --max-distance abc"},
                                   {"register_clouds", "a.pcd b.pcd --max-iterations 2.5"},
                                   {"register_clouds", "a.pcd b.pcd --method gicp"},
                                   {"overlay_lidar", "c.txt a.pcd i.jpg o.png --max-range abc"},
                                   {"benchmark_registration", "--runs abc"},
                                   {"benchmark_registration", "--rotation 45"},
                                   {"benchmark_registration", "--pyramid 0.4,x"},
                                   // issue 12's supervisor of the loaders (pipeline.launch respawn:=true)
                                   {"loader_watchdog", "livox_manager --grace abc"},
                                   {"loader_watchdog", "livox_manager --grace 0.5"}};
  for (const Case& c : cases)
  {
    int status = 0;
    std::string out = run(toolPath(c.tool) + " --help", &status);
    EXPECT_EQ(status, 0) << c.tool << ": " << out;
    EXPECT_EQ(out.find("usage: " + c.tool), 0u) << out;
    out = run(toolPath(c.tool) + " --no-such-option", &status);
    EXPECT_EQ(WEXITSTATUS(status), 2) << c.tool << ": " << out;
    EXPECT_NE(out.find(c.tool + ": unknown option --no-such-option"), std::string::npos) << out;
    if (c.bad_number.empty())
      continue;
    out = run(toolPath(c.tool) + " " + c.bad_number, &status);
    EXPECT_EQ(WEXITSTATUS(status), 2) << c.tool << " " << c.bad_number << ": " << out;
    const std::string option = c.bad_number.substr(c.bad_number.find("--"));
    EXPECT_NE(out.find(c.tool + ": " + option.substr(0, option.find(' ')) + ":"), std::string::npos) << out;
  }
}
