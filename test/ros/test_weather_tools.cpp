// The weather options of simulate_bag and evaluate_weather (issue 11): a rainy bag carries weather
// points with the reserved gt_instance and firmware tags, evaluate_weather scores the variants,
// and bad weather options are refused naming the option.
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include "../core/temp_dir.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/sim_weather.h"
#include "tool_runner.h"

using livox_surveillance_test::run;
using livox_surveillance_test::toolPath;
using namespace livox_surveillance;

TEST(WeatherTools, RainyBagCarriesTaggedWeatherPointsWithTheirMarker)
{
  livox_surveillance_test::TempDir dir("livox_weather_tools");
  int status = 0;
  const std::string out = run(toolPath("simulate_bag") + " --quiet --scene street --duration 0.5 --format pointcloud2 "
                                  "--rain-share 0.05 --flagged 0.6 --dual-return " + dir.file("rain.bag"),
                              &status);
  ASSERT_EQ(status, 0) << out;
  rosbag::Bag bag(dir.file("rain.bag"), rosbag::bagmode::Read);
  size_t points = 0, weather = 0, flagged = 0, second = 0, first_weather = 0;
  // A drop lies at a range uniform in [0.5, 15] m and is kept only in front of the shot's
  // surface: the expected number of drops is the sum over the shots of 0.05 x the share of that
  // interval in front of the surface (the second return, which is the surface when there is one).
  double expected_drops = 0.0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/livox/lidar")))
  {
    const sensor_msgs::PointCloud2::ConstPtr c = m.instantiate<sensor_msgs::PointCloud2>();
    ASSERT_TRUE(c);
    const PointLayout layout = layoutOf(*c);
    const int gi = layout.find("gt_instance"), ti = layout.find("tag"), li = layout.find("gt_label");
    const int xi = layout.find("x"), yi = layout.find("y"), zi = layout.find("z");
    ASSERT_GE(gi, 0);
    ASSERT_GE(ti, 0);
    ASSERT_EQ(c->width % 2, 0u) << "a packet holds whole shots (first and second return)";
    for (size_t i = 0; i + 1 < c->width; i += 2)
    {
      const uint8_t* a = &c->data[i * c->point_step];
      const uint8_t* b = a + c->point_step;
      first_weather += readAsDouble(a, layout.fields[gi]) == kWeatherInstance;
      const double bx = readAsDouble(b, layout.fields[xi]), by = readAsDouble(b, layout.fields[yi]),
                   bz = readAsDouble(b, layout.fields[zi]);
      const double surface = std::sqrt(bx * bx + by * by + bz * bz);
      // No surface return (sky, a lost far surface, a lone drop reported twice): the whole interval.
      const bool has_surface = surface > 0.0 && readAsDouble(b, layout.fields[gi]) != kWeatherInstance;
      expected_drops += 0.05 * (has_surface ? std::clamp((surface - 0.5) / 14.5, 0.0, 1.0) : 1.0);
    }
    for (size_t i = 0; i < c->width; ++i)
    {
      const uint8_t* p = &c->data[i * c->point_step];
      const uint8_t tag = p[layout.fields[ti].offset];
      ++points;
      second += tagReturn(tag) == 2;
      if (readAsDouble(p, layout.fields[gi]) == kWeatherInstance)
      {
        ++weather;
        flagged += tagSpatial(tag) != 0;
        EXPECT_EQ(readAsDouble(p, layout.fields[li]), 0.0) << "weather is not an object";
      }
    }
  }
  ASSERT_GT(points, 100000u);
  // 5 % of the shots, kept in front of the surface only: within 4 sigma of the binomial count.
  EXPECT_NEAR(static_cast<double>(first_weather), expected_drops, 4.0 * std::sqrt(expected_drops))
      << "first-return drops against the expectation from each shot's surface range";
  EXPECT_GE(weather, first_weather);
  EXPECT_NEAR(static_cast<double>(flagged) / weather, 0.6, 0.05);
  EXPECT_NEAR(static_cast<double>(second) / points, 0.5, 0.01) << "dual return: every other point";
}

TEST(WeatherTools, EvaluateWeatherScoresTheVariantsOnTheSameFrames)
{
  int status = 0;
  const std::string out = run(toolPath("evaluate_weather") + " --scene courtyard --duration 3 --warmup 2 "
                                  "--rain-share 0.03 --flagged 0.7 --only DROR",
                              &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("tag + DROR "), std::string::npos) << out;
  EXPECT_NE(out.find("false obj/frm"), std::string::npos) << out;
  EXPECT_EQ(out.find("no weather filters"), std::string::npos) << "--only keeps the matching variants";
}

TEST(WeatherTools, FalseObjectsAreListedOnePerRow)
{
  // --false-objects lists every false object the table counts: rows per variant = false objects
  // per frame x frames, each at least the refinement's minimum size (3 points).
  livox_surveillance_test::TempDir dir("livox_weather_tools");
  // Object confirmation off: this checks the listing, and with it on a 2 s run may hold no false
  // object at all (it removes most of them).
  std::ofstream(dir.file("params.yaml")) << "background_segmenter:\n  confirm_hits: 1\n";
  int status = 0;
  const std::string out = run(toolPath("evaluate_weather") + " --scene courtyard --duration 4 --warmup 2 "
                                  "--rain-share 0.05 --flagged 0.3 --only 'DROR + volume' --params " +
                                  dir.file("params.yaml") + " --false-objects " + dir.file("false.csv"),
                              &status);
  ASSERT_EQ(status, 0) << out;
  const size_t at = out.find("\ntag + DROR + volume ");
  ASSERT_NE(at, std::string::npos) << out;
  std::istringstream line(out.substr(at + 21));
  double precision = 0, recall = 0, f1 = 0, false_per_frame = -1;
  line >> precision >> recall >> f1 >> false_per_frame;
  std::ifstream csv(dir.file("false.csv"));
  std::string header, row;
  ASSERT_TRUE(std::getline(csv, header));
  EXPECT_EQ(header, "variant,time,points,x,y,z,range,extent,weather_points,parts");
  size_t rows = 0;
  while (std::getline(csv, row))
  {
    if (row.rfind("\"tag + DROR + volume\",", 0) != 0)
      continue;
    ++rows;
    std::vector<std::string> cols;
    std::stringstream ss(row.substr(row.find("\",") + 2));
    for (std::string c; std::getline(ss, c, ',');)
      cols.push_back(c);
    ASSERT_EQ(cols.size(), 9u) << row;
    EXPECT_GE(std::stoi(cols[1]), 3) << row;
    EXPECT_FALSE(cols[8].empty()) << "the scene parts hit: " << row;
  }
  std::cout << rows << " false objects listed, " << false_per_frame << " per frame" << std::endl;
  EXPECT_GT(rows, 0u) << "unflagged heavy rain in the warm-up leaves some: the listing is exercised";
  EXPECT_NEAR(static_cast<double>(rows), false_per_frame * 20.0, 0.5) << out;  // 20 scored frames
  // An unwritable file: a clear error, exit 1.
  const std::string bad = run(toolPath("evaluate_weather") + " --duration 1 --warmup 0 --only 'DROR + volume' "
                                  "--false-objects " + dir.file("no/such/dir/x.csv"),
                              &status);
  EXPECT_EQ(WEXITSTATUS(status), 1) << bad;
  EXPECT_NE(bad.find("cannot write"), std::string::npos) << bad;
}

TEST(WeatherTools, WindGivenBothWaysIsRefusedWithTheReason)
{
  // --wind (every part about one amplitude) and --wind-scale (every part's own sway scaled) are
  // two ways of setting one wind: both at once is an error with the reason, not a silent pick.
  int status = 0;
  const std::string out =
      run(toolPath("evaluate_weather") + " --duration 1 --warmup 0 --wind 0.5 --wind-scale 2", &status);
  EXPECT_EQ(WEXITSTATUS(status), 1) << out;
  EXPECT_NE(out.find("not both"), std::string::npos) << out;
}

TEST(WeatherTools, BadWeatherOptionsAreRefusedByName)
{
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"simulate_bag", "--rain-share 1.5 x.bag"}, {"simulate_bag", "--fog 0 x.bag"},
      {"simulate_bag", "--flagged nan x.bag"},    {"simulate_bag", "--wind -1 x.bag"},
      {"evaluate_weather", "--dust abc"},         {"evaluate_weather", "--snow -3"},
      {"simulate_bag", "--wind-scale -1 x.bag"},  {"evaluate_weather", "--wind-frequency-scale 0"}};
  for (const auto& c : cases)
  {
    int status = 0;
    const std::string out = run(toolPath(c.first) + " " + c.second, &status);
    EXPECT_EQ(WEXITSTATUS(status), 2) << c.first << " " << c.second << ": " << out;
    const std::string option = c.second.substr(0, c.second.find(' '));
    EXPECT_NE(out.find(c.first + ": " + option + ":"), std::string::npos) << out;
  }
  int status = 0;
  const std::string out = run(toolPath("evaluate_weather") + " --duration 1 --warmup 5", &status);
  EXPECT_EQ(WEXITSTATUS(status), 1) << out;
  EXPECT_NE(out.find("no frame after the warm-up"), std::string::npos) << out;
  const std::string none = run(toolPath("evaluate_weather") + " --duration 1 --only nothing", &status);
  EXPECT_EQ(WEXITSTATUS(status), 1) << none;
  EXPECT_NE(none.find("matches no variant"), std::string::npos) << none;
}

TEST(WeatherTools, EveryWeatherFlagIsAnOptionOfBothToolsWithItsRange)
{
  // simulate_bag and evaluate_weather take their weather options from WeatherFlags::numbers(),
  // the table the simulator nodelet's parameters and validate() read: each is listed in --help,
  // and a value beyond its upper bound is refused naming it (exit 2), in both tools.
  for (const std::string tool : {"simulate_bag", "evaluate_weather"})
  {
    int status = 0;
    const std::string help = run(toolPath(tool) + " --help", &status);
    ASSERT_EQ(WEXITSTATUS(status), 0) << help;
    for (const WeatherFlags::Number& f : WeatherFlags::numbers())
    {
      EXPECT_NE(help.find(std::string(f.option) + " "), std::string::npos) << tool << " lacks " << f.option;
      std::ostringstream over;
      over << " " << f.option << " " << f.hi * 2 + 1 << (tool == "simulate_bag" ? " x.bag" : "");
      const std::string out = run(toolPath(tool) + over.str(), &status);
      EXPECT_EQ(WEXITSTATUS(status), 2) << tool << over.str() << ": " << out;
      EXPECT_NE(out.find(tool + ": " + f.option + ":"), std::string::npos) << out;
    }
  }
}
