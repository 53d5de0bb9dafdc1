// Tests of the one parameter surface: the defaults of cfg/*.cfg, launch/*.launch and the core
// structs agree, and a nodelet's parameters load offline unchanged.
#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "livox_surveillance/background_interpolation.h"
#include "livox_surveillance/param_file.h"
#include "livox_surveillance/pipeline_params.h"
#include "livox_surveillance/sim_weather.h"
#include "temp_dir.h"

using namespace livox_surveillance;

namespace
{
std::string readFile(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot read " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string packageFile(const std::string& relative) { return std::string(LIVOX_PACKAGE_DIR) + "/" + relative; }

// name -> default (as text) of every gen.add / group.add of a dynamic_reconfigure .cfg file.
std::map<std::string, std::string> cfgDefaults(const std::string& path)
{
  const std::string text = readFile(path);
  static const std::regex add(R"re(\.add\(\s*"(\w+)"\s*,\s*\w+_t\s*,\s*\d+\s*,\s*"(?:[^"\\]|\\.)*"\s*,\s*([^,\s)]+)\s*[,)])re");
  std::map<std::string, std::string> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), add); it != std::sregex_iterator(); ++it)
    out[(*it)[1]] = (*it)[2];
  return out;
}

double number(const std::string& text)
{
  if (text == "True" || text == "true")
    return 1.0;
  if (text == "False" || text == "false")
    return 0.0;
  return std::stod(text);
}

struct LaunchFile
{
  std::map<std::string, std::string> arg_defaults;  // <arg name= default=>
  std::vector<std::pair<std::string, std::string>> params;  // <param name= value=>, $(arg X) resolved
};

LaunchFile parseLaunch(const std::string& path)
{
  const std::string text = readFile(path);
  LaunchFile f;
  static const std::regex arg(R"re(<arg\s+name="(\w+)"\s+default="([^"]*)")re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), arg); it != std::sregex_iterator(); ++it)
    f.arg_defaults[(*it)[1]] = (*it)[2];
  static const std::regex param(R"re(<param\s+name="(\w+)"\s+value="([^"]*)")re");
  static const std::regex ref(R"re(^\$\(arg (\w+)\)$)re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), param); it != std::sregex_iterator(); ++it)
  {
    std::string value = (*it)[2];
    std::smatch m;
    if (std::regex_match(value, m, ref))
    {
      const auto d = f.arg_defaults.find(m[1]);
      if (d == f.arg_defaults.end())
        continue;  // an argument without a default: the includer sets it
      value = d->second;
    }
    f.params.emplace_back((*it)[1], value);
  }
  return f;
}

std::vector<std::string> launchFiles()
{
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(packageFile("launch")))
    if (e.path().extension() == ".launch")
      files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

// The core's default of an integrator or segmenter parameter, as a number; false when the name is
// neither (or not a number, such as sensor).
bool coreDefault(const std::string& name, double* value)
{
  const IntegratorParams ip;
  if (isSegmenterParam(name))
    *value = segmenterParam(SegmenterConfig(), name);
  else if (name == "integration_time")
    *value = ip.integrator.window;
  else if (name == "late_tolerance")
    *value = ip.integrator.late_tolerance;
  else if (name == "reset_jump")
    *value = ip.integrator.reset_jump;
  else if (name == "max_points_per_message")
    *value = static_cast<double>(ip.max_points_per_message);
  else if (name == "max_points")
    *value = static_cast<double>(SegmenterConfig().max_points);
  else
    return false;
  return true;
}
}  // namespace

TEST(Defaults, SegmenterCfgAndCoreAgreeOnEveryTunable)
{
  const auto cfg = cfgDefaults(packageFile("cfg/BackgroundSegmenter.cfg"));
  ASSERT_GT(cfg.size(), 20u);
  for (const std::string& name : segmenterParamNames())
  {
    ASSERT_TRUE(cfg.count(name)) << name << " is a core tunable but not in cfg/BackgroundSegmenter.cfg";
    EXPECT_DOUBLE_EQ(number(cfg.at(name)), segmenterParam(SegmenterConfig(), name)) << name;
  }
  for (const auto& kv : cfg)
    if (kv.first != "background_cloud_rate")  // an output rate of the nodelet, not a core tunable
    {
      EXPECT_TRUE(isSegmenterParam(kv.first)) << kv.first << " is in the cfg but unknown to the core";
    }
}

TEST(Defaults, IntegratorCfgAndCoreAgree)
{
  const auto cfg = cfgDefaults(packageFile("cfg/FrameIntegrator.cfg"));
  ASSERT_EQ(cfg.size(), 2u);
  const IntegratorConfig core;
  EXPECT_DOUBLE_EQ(number(cfg.at("late_tolerance")), core.late_tolerance);
  EXPECT_DOUBLE_EQ(number(cfg.at("reset_jump")), core.reset_jump);
}

// Every launch argument or parameter named like an integrator or segmenter parameter defaults
// to the core's value, and the lattice preset to the core's (avia).
TEST(Defaults, LaunchFilesAndCoreAgree)
{
  size_t checked = 0;
  for (const std::string& path : launchFiles())
  {
    const LaunchFile f = parseLaunch(path);
    std::vector<std::pair<std::string, std::string>> named(f.arg_defaults.begin(), f.arg_defaults.end());
    named.insert(named.end(), f.params.begin(), f.params.end());
    for (const auto& kv : named)
    {
      double core = 0.0;
      if (kv.first == "sensor")
      {
        EXPECT_EQ(kv.second, PipelineParams().lattice.name) << path << ": sensor";
        ++checked;
      }
      else if (coreDefault(kv.first, &core) && !kv.second.empty())
      {
        EXPECT_DOUBLE_EQ(number(kv.second), core) << path << ": " << kv.first;
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 8u);  // absorb_time, evidence_threshold, integration_time, sensor in several files
}

// The simulator's launch file passes every weather flag the nodelet reads (WeatherFlags::numbers()
// and dual_return), each by default the scene's own (negative, or false).
TEST(Defaults, SimulatorLaunchPassesEveryWeatherFlag)
{
  std::map<std::string, std::string> params;
  for (const std::string& path : launchFiles())
    if (std::filesystem::path(path).filename() == "simulator.launch")
      for (const auto& kv : parseLaunch(path).params)
        params[kv.first] = kv.second;
  ASSERT_FALSE(params.empty()) << "simulator.launch not found";
  for (const WeatherFlags::Number& f : WeatherFlags::numbers())
  {
    ASSERT_EQ(params.count(f.name), 1u) << f.name;
    EXPECT_LT(number(params[f.name]), 0.0) << f.name;
  }
  EXPECT_EQ(params["dual_return"], "false");
}

// A rosparam file made of every <param> the launch files set, in one section per nodelet (as
// `rosparam dump` of a running pipeline gives), loads offline unchanged.
TEST(PipelineYaml, EveryLaunchParameterIsAcceptedOffline)
{
  livox_surveillance_test::TempDir dir("test_pipeline_params");
  std::ofstream yaml(dir.file("launch.yaml"));
  size_t params = 0;
  for (const std::string& path : launchFiles())
  {
    const LaunchFile f = parseLaunch(path);
    if (f.params.empty())
      continue;
    yaml << std::filesystem::path(path).stem().string() << ":\n";
    for (const auto& kv : f.params)
    {
      yaml << "  " << kv.first << ": " << (kv.second.empty() ? "\"\"" : kv.second) << "\n";
      ++params;
    }
  }
  yaml.close();
  EXPECT_GE(params, 15u);
  std::ifstream check(dir.file("launch.yaml"));
  std::string text((std::istreambuf_iterator<char>(check)), std::istreambuf_iterator<char>());
  PipelineParams p;
  ASSERT_NO_THROW(p = loadPipelineYaml(dir.file("launch.yaml"))) << text;
  EXPECT_EQ(p.lattice, latticePreset("avia"));
  EXPECT_DOUBLE_EQ(p.segmenter.model.absorb_time, 30.0);
}

TEST(PipelineYaml, NodeletOnlyKeysAreAcceptedAndReadWhereTheyMeanSomething)
{
  livox_surveillance_test::TempDir dir("test_pipeline_params");
  std::ofstream(dir.file("p.yaml")) << "frame_integrator:\n  sensor: mid40\n  max_points_per_message: 500000\n"
                                       "  input_type: pointcloud2\n  frame_id: lidar\n"
                                       "background_segmenter:\n  sensor: mid40\n  model_path: /var/lib/model.bin\n"
                                       "  background_cloud_rate: 2.0\n  autosave_interval: 10\n  filter_enabled: false\n"
                                       "  neighbourhood: 0\n  max_points: 2000\n";
  const PipelineParams p = loadPipelineYaml(dir.file("p.yaml"));
  EXPECT_EQ(p.lattice.name, "mid40");
  EXPECT_EQ(p.max_points_per_message, 500000u);
  EXPECT_EQ(p.frame_id, "lidar");
  EXPECT_EQ(p.model_path, "/var/lib/model.bin");
  EXPECT_FALSE(p.segmenter.refinement.enabled);
  EXPECT_EQ(p.segmenter.model.neighbourhood, 0);
  EXPECT_EQ(p.segmenter.max_points, 2000u);
}

TEST(PipelineYaml, UnknownKeysAndBadValuesAreNamed)
{
  livox_surveillance_test::TempDir dir("test_pipeline_params");
  auto error = [&](const std::string& text) {
    std::ofstream(dir.file("bad.yaml")) << text;
    try
    {
      loadPipelineYaml(dir.file("bad.yaml"));
    }
    catch (const std::invalid_argument& e)
    {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("absorb_tme: 3\n").find("key 'absorb_tme': unknown parameter"), std::string::npos);
  EXPECT_NE(error("absorb_time: abc\n").find("key 'absorb_time': bad value"), std::string::npos);
  EXPECT_NE(error("width: 2.5x\n").find("key 'width'"), std::string::npos);
  EXPECT_NE(error("sensor: velodyne\n").find("unknown sensor preset 'velodyne'"), std::string::npos);
  EXPECT_NE(error("integration_time: 50\n").find("integration_time must be in [0.01, 10]"), std::string::npos);
  EXPECT_NE(error("max_points_per_message: 0\n").find("key 'max_points_per_message': must be at least 1"),
            std::string::npos);
  EXPECT_NE(error("- a\n- b\n").find("expected a map"), std::string::npos);
}

// The reader every parameter file of the package goes through (pipeline, interpolator, tools).
TEST(ParamFile, FlattensNamespacesAndNamesEveryBadFile)
{
  livox_surveillance_test::TempDir dir("test_pipeline_params");
  std::ofstream(dir.file("nested.yaml")) << "background_segmenter:\n  alpha: 0.01\n  inner: {k: 3}\nwidth: 600\n";
  const auto kv = loadParamFile(dir.file("nested.yaml"));
  ASSERT_EQ(kv.size(), 3u);
  EXPECT_EQ(kv.at("alpha").as<double>(), 0.01);
  EXPECT_EQ(kv.at("k").as<int>(), 3);
  EXPECT_EQ(kv.at("width").as<int>(), 600);
  std::ofstream(dir.file("empty.yaml")) << "";
  EXPECT_TRUE(loadParamFile(dir.file("empty.yaml")).empty());
  auto error = [&](const std::string& name, const std::string& text) {
    if (!text.empty())
      std::ofstream(dir.file(name)) << text;
    try
    {
      loadParamFile(dir.file(name));
    }
    catch (const std::invalid_argument& e)
    {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("missing.yaml", "").find("parameter file " + dir.file("missing.yaml") + ": "), std::string::npos);
  EXPECT_NE(error("list.yaml", "- a\n- b\n").find("expected a map of parameter names"), std::string::npos);
  EXPECT_NE(error("scalar.yaml", "just text\n").find("expected a map of parameter names"), std::string::npos);
  EXPECT_NE(error("broken.yaml", "a: [1, 2\n").find("parameter file " + dir.file("broken.yaml")), std::string::npos);
  std::ofstream(dir.file("binary.yaml")) << std::string("\0\xff\xfe: \x01", 6);
  error("binary.yaml", "");  // any outcome but a crash or a non-invalid_argument exception
}

TEST(ParamFile, ParseFiniteTakesWholeFiniteNumbersOnly)
{
  double v = -1;
  EXPECT_TRUE(parseFinite("1e3", &v));
  EXPECT_EQ(v, 1000.0);
  EXPECT_TRUE(parseFinite("-0.5", &v));
  EXPECT_EQ(v, -0.5);
  v = 7;
  for (const char* bad : {"", " ", "1.5x", "x1", "nan", "NaN", "inf", "-inf", "1e999", "0x", "1,5"})
  {
    EXPECT_FALSE(parseFinite(bad, &v)) << bad;
    EXPECT_EQ(v, 7.0) << "untouched on failure: " << bad;
  }
}

TEST(PipelineYaml, NamesOfEveryNodeletAreKnown)
{
  const std::vector<std::string>& names = pipelineParamNames();
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  for (const std::string& n : segmenterParamNames())
    EXPECT_TRUE(std::binary_search(names.begin(), names.end(), n)) << n;
  for (const char* n : {"max_points_per_message", "model_path", "background_cloud_rate", "sensor", "scene"})
    EXPECT_TRUE(std::binary_search(names.begin(), names.end(), std::string(n))) << n;
}

// Seen while writing the params fuzz harness (test/fuzz/fuzz_params.cpp): a list or map as a key
// is valid YAML, and yaml-cpp's "bad conversion" escaped the parameter-file readers without the
// file's name (before loadParamFile) or as a bare "bad conversion". It is refused by name.
TEST(PipelineYaml, AKeyThatIsNotANameIsRefusedNamingTheFile)
{
  livox_surveillance_test::TempDir dir("test_pipeline_params");
  const std::string path = dir.file("key.yaml");
  for (const char* text : {"? [a, b]\n: 1\n", "{? {x: 1} : 2}\n", "frame_integrator:\n  ? [integration_time]\n  : 0.1\n"})
  {
    std::ofstream(path) << text;
    for (int reader = 0; reader < 2; ++reader)
    {
      std::string message;
      try
      {
        if (reader == 0)
          loadPipelineYaml(path);
        else
          loadInterpolationYaml(path);
      }
      catch (const std::invalid_argument& e)
      {
        message = e.what();
      }
      EXPECT_NE(message.find("parameter file " + path + ": a key that is not a name"), std::string::npos)
          << (reader == 0 ? "loadPipelineYaml" : "loadInterpolationYaml") << " on " << text << ": " << message;
    }
  }
}

// Found by the params fuzz harness (test/fuzz/regressions/params/): `min_cluster_size: 3e95`
// made the integer conversion of the segmenter's tunables undefined (UBSan: -9.2e18 is outside
// the range of int). A value beyond an integer's range is clamped, and refused by name.
TEST(PipelineYaml, AnIntegerTunableBeyondIntIsRefusedByNameNotConvertedUndefined)
{
  SegmenterConfig c;
  ASSERT_TRUE(setSegmenterParam(&c, "min_cluster_size", 3e95));
  EXPECT_EQ(c.refinement.min_cluster_size, std::numeric_limits<int>::max());
  ASSERT_TRUE(setSegmenterParam(&c, "min_cluster_size", -3e95));
  EXPECT_EQ(c.refinement.min_cluster_size, std::numeric_limits<int>::lowest());
  ASSERT_TRUE(setSegmenterParam(&c, "min_cluster_size", std::nan("")));
  EXPECT_EQ(c.refinement.min_cluster_size, std::numeric_limits<int>::lowest());
  livox_surveillance_test::TempDir dir("test_pipeline_params");
  for (const char* value : {"3e95", "-3e95", ".nan", "1e19"})
  {
    std::ofstream(dir.file("big.yaml")) << "min_cluster_size: " << value << "\n";
    std::string message;
    try
    {
      loadPipelineYaml(dir.file("big.yaml"));
    }
    catch (const std::invalid_argument& e)
    {
      message = e.what();
    }
    EXPECT_NE(message.find("min_cluster_size must be in [1, 100000]"), std::string::npos) << value << ": " << message;
  }
}
