// The offline tools of job 3 end to end: interpolate_background on TIFF/PNG files (good and bad), the evaluation and the benchmark.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../core/temp_dir.h"
#include "tool_runner.h"
#include "livox_surveillance/background_interpolation.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/interpolated_bag_score.h"

using namespace livox_surveillance;
using livox_surveillance_test::TempDir;

using livox_surveillance_test::toolPath;

namespace
{
// Runs a command; returns its exit code and its stdout + stderr in @p out.
int run(const std::string& cmd, std::string* out)
{
  int status = 0;
  *out = livox_surveillance_test::run(cmd, &status);
  return livox_surveillance_test::exitCode(status);
}

class InterpolateTool : public testing::Test
{
protected:
  void SetUp() override
  {
    range_ = cv::Mat(60, 80, CV_32F, cv::Scalar(12.f));
    range_(cv::Rect(0, 0, 80, 10)).setTo(std::nanf(""));
    mask_ = cv::Mat::zeros(60, 80, CV_8U);
    mask_(cv::Rect(30, 20, 10, 20)).setTo(255);
    range_.setTo(4.f, mask_);
    ASSERT_TRUE(cv::imwrite(dir_.file("in.tiff"), range_));
    ASSERT_TRUE(cv::imwrite(dir_.file("objects.png"), mask_));
  }
  std::string cmd(const std::string& args) { return toolPath("interpolate_background") + " " + args; }

  TempDir dir_{"interpolate_tool"};
  cv::Mat range_, mask_;
  std::string out_;
};
}  // namespace

TEST_F(InterpolateTool, FillsAndKeepsEverythingElseBitIdentical)
{
  for (const char* method : {"border_vote", "binning_mode", "bounding_box", "bounding_box_binning", "telea", "ns", "nearest"})
  {
    ASSERT_EQ(run(cmd(dir_.file("in.tiff") + " " + dir_.file("objects.png") + " " + dir_.file("out.tiff") +
                      " --method " + method + " --polygons " + dir_.file("poly.png")),
                  &out_),
              0)
        << out_;
    const cv::Mat out = cv::imread(dir_.file("out.tiff"), cv::IMREAD_UNCHANGED);
    const cv::Mat poly = cv::imread(dir_.file("poly.png"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(out.type(), CV_32FC1);
    ASSERT_EQ(poly.type(), CV_8UC1);
    for (int y = 0; y < 60; ++y)
      for (int x = 0; x < 80; ++x)
      {
        const float a = out.at<float>(y, x), b = range_.at<float>(y, x);
        if (!poly.at<uint8_t>(y, x))
        {
          ASSERT_EQ(std::memcmp(&a, &b, 4), 0) << method << " " << x << "," << y;
        }
      }
    EXPECT_NEAR(out.at<float>(30, 35), 12.f, 0.01f) << method;
  }
}

TEST_F(InterpolateTool, ParamsFileIsReadAndCheckedByKey)
{
  std::ofstream(dir_.file("p.yaml")) << "method: nearest\nmargin: 0\nsensor: avia\n";
  // avia is 600 x 660: the sensor disagrees with the 80 x 60 image.
  EXPECT_EQ(run(cmd(dir_.file("in.tiff") + " " + dir_.file("objects.png") + " " + dir_.file("o.tiff") + " --params " +
                    dir_.file("p.yaml")),
                &out_),
            1);
  EXPECT_NE(out_.find("lattice"), std::string::npos) << out_;
  std::ofstream(dir_.file("p.yaml")) << "method: nearest\nmargin: -3\n";
  EXPECT_EQ(run(cmd(dir_.file("in.tiff") + " " + dir_.file("objects.png") + " " + dir_.file("o.tiff") + " --params " +
                    dir_.file("p.yaml")),
                &out_),
            2);
  EXPECT_NE(out_.find("margin"), std::string::npos) << out_;
  std::ofstream(dir_.file("p.yaml")) << "min_area: lots\n";
  EXPECT_EQ(run(cmd(dir_.file("in.tiff") + " " + dir_.file("objects.png") + " " + dir_.file("o.tiff") + " --params " +
                    dir_.file("p.yaml")),
                &out_),
            2);
  EXPECT_NE(out_.find("min_area"), std::string::npos) << out_;
  std::ofstream(dir_.file("p.yaml")) << "colour: blue\n";
  EXPECT_EQ(run(cmd(dir_.file("in.tiff") + " " + dir_.file("objects.png") + " " + dir_.file("o.tiff") + " --params " +
                    dir_.file("p.yaml")),
                &out_),
            2);
  EXPECT_NE(out_.find("unknown parameter 'colour'"), std::string::npos) << out_;
}

TEST_F(InterpolateTool, BadInputsAreRefusedWithAMessage)
{
  const std::string in = dir_.file("in.tiff"), obj = dir_.file("objects.png"), out = dir_.file("o.tiff");
  // Command line: --help, unknown option, missing value, wrong count, unknown method.
  EXPECT_EQ(run(cmd("--help"), &out_), 0);
  EXPECT_NE(out_.find("usage"), std::string::npos);
  EXPECT_EQ(run(cmd(in + " " + obj + " " + out + " --frobnicate"), &out_), 2);
  EXPECT_NE(out_.find("unknown option --frobnicate"), std::string::npos) << out_;
  EXPECT_EQ(run(cmd(in + " " + obj + " " + out + " --method"), &out_), 2);
  EXPECT_EQ(run(cmd(in + " " + obj), &out_), 2);
  EXPECT_EQ(run(cmd(in + " " + obj + " " + out + " --method bilinear"), &out_), 2);
  EXPECT_NE(out_.find("unknown interpolation method 'bilinear'"), std::string::npos) << out_;
  // Missing files and files that are not images.
  EXPECT_EQ(run(cmd(dir_.file("missing.tiff") + " " + obj + " " + out), &out_), 1);
  EXPECT_NE(out_.find("cannot read"), std::string::npos) << out_;
  std::ofstream(dir_.file("text.tiff")) << "not an image\n";
  EXPECT_EQ(run(cmd(dir_.file("text.tiff") + " " + obj + " " + out), &out_), 1);
  // A TIFF that is not a range image: 8-bit grey, 16-bit, 3-channel float.
  cv::imwrite(dir_.file("u8.tiff"), cv::Mat(60, 80, CV_8U, cv::Scalar(3)));
  cv::imwrite(dir_.file("u16.tiff"), cv::Mat(60, 80, CV_16U, cv::Scalar(3)));
  cv::imwrite(dir_.file("f3.tiff"), cv::Mat(60, 80, CV_32FC3, cv::Scalar(3, 3, 3)));
  for (const char* f : {"u8.tiff", "u16.tiff", "f3.tiff"})
  {
    EXPECT_EQ(run(cmd(dir_.file(f) + " " + obj + " " + out), &out_), 1) << f;
    EXPECT_NE(out_.find("not a range image"), std::string::npos) << f << ": " << out_;
  }
  // Masks of another size or type.
  cv::imwrite(dir_.file("small.png"), cv::Mat::zeros(30, 80, CV_8U));
  EXPECT_EQ(run(cmd(in + " " + dir_.file("small.png") + " " + out), &out_), 1);
  EXPECT_NE(out_.find("30"), std::string::npos) << out_;
  cv::imwrite(dir_.file("rgb.png"), cv::Mat::zeros(60, 80, CV_8UC3));
  EXPECT_EQ(run(cmd(in + " " + dir_.file("rgb.png") + " " + out), &out_), 1);
  EXPECT_NE(out_.find("8-bit single-channel"), std::string::npos) << out_;
  // An unwritable output.
  EXPECT_EQ(run(cmd(in + " " + obj + " " + dir_.file("no/such/dir/o.tiff")), &out_), 1);
  EXPECT_NE(out_.find("cannot write"), std::string::npos) << out_;
}

TEST_F(InterpolateTool, WholeImageMaskWarnsAndWritesTheInputUnchanged)
{
  cv::imwrite(dir_.file("all.png"), cv::Mat(60, 80, CV_8U, cv::Scalar(255)));
  ASSERT_EQ(run(cmd(dir_.file("in.tiff") + " " + dir_.file("all.png") + " " + dir_.file("o.tiff")), &out_), 0);
  EXPECT_NE(out_.find("warning: the removed region covers the whole image"), std::string::npos) << out_;
  const cv::Mat o = cv::imread(dir_.file("o.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(o.type(), CV_32FC1);
  EXPECT_EQ(std::memcmp(o.data, range_.data, range_.total() * 4), 0);
}

TEST(InterpolationEvaluation, RunsOnAScanAndWritesThePanels)
{
  TempDir dir("interpolation_eval");
  std::string out;
  const std::string pcd = std::string(LIVOX_DATA_DIR_DEFAULT) + "/mlcc_scene2_mid100middle_10.pcd";
  ASSERT_EQ(run(toolPath("evaluate_interpolation") + " --no-sim --pcd " + pcd + " --png " + dir.path(), &out), 0)
      << out;
  EXPECT_NE(out.find("| mlcc_scene2_mid100middle_10 | border_vote |"), std::string::npos) << out;
  EXPECT_NE(out.find("| mlcc_scene2_mid100middle_10 | telea |"), std::string::npos) << out;
  const cv::Mat png = cv::imread(dir.file("interpolation_mlcc_scene2_mid100middle_10.png"));
  EXPECT_FALSE(png.empty());
  EXPECT_EQ(run(toolPath("evaluate_interpolation") + " --pcd-width 7", &out), 2);
  EXPECT_NE(out.find("--pcd-width"), std::string::npos) << out;
  EXPECT_EQ(run(toolPath("evaluate_interpolation") + " --bogus", &out), 2);
}

TEST(InterpolationEvaluation, HeldOutScansTakeTheirOwnLatticesAndBadLatticesAreRefused)
{
  TempDir dir("interpolation_heldout");
  std::string out;
  const std::string lane = std::string(LIVOX_DATA_DIR_DEFAULT) + "/livox_lane_detection_test_data/";
  ASSERT_EQ(run(toolPath("evaluate_interpolation") + " --no-sim --pcd " + lane + "lidar1_1589168946_0.pcd --pcd " + lane +
                    "lidar6_1589168946_0.pcd --pcd-lattice horizon@126x44 --pcd-lattice cloud@4",
                &out),
            0)
      << out;
  EXPECT_NE(out.find("horizon@126x44 lattice 126 x 44"), std::string::npos) << out;
  EXPECT_NE(out.find("cloud@4 lattice"), std::string::npos) << out;
  EXPECT_NE(out.find("| lidar1_1589168946_0 | border_vote |"), std::string::npos) << out;
  EXPECT_NE(out.find("| lidar6_1589168946_0 | bounding_box_binning |"), std::string::npos) << out;
  for (const char* bad : {"nosuch", "horizon@12x44", "horizon@126", "cloud@0", "cloud@x", "mid40@20x20x"})
  {
    EXPECT_EQ(run(toolPath("evaluate_interpolation") + " --no-sim --pcd " + lane + "lidar1_1589168946_0.pcd --pcd-lattice " +
                      bad,
                  &out),
              1)
        << bad << ": " << out;
    EXPECT_NE(out.find(std::string(bad).find('@') == std::string::npos ? "unknown sensor preset" : "lattice '"),
              std::string::npos)
        << bad << ": " << out;
  }
  EXPECT_EQ(run(toolPath("evaluate_interpolation") + " --seed -1", &out), 2);
  EXPECT_NE(out.find("--seed"), std::string::npos) << out;
}

TEST(InterpolationBag, ProcessBagWritesTheInterpolatorTopicsAndEvaluateScoresThem)
{
  TempDir dir("interpolation_bag");
  std::string out;
  ASSERT_EQ(run(toolPath("simulate_bag") + " --quiet --scene street --duration 6 " + dir.file("sim.bag"), &out), 0)
      << out;
  ASSERT_EQ(run(toolPath("process_bag") + " " + dir.file("sim.bag") + " " + dir.file("out.bag") +
                    " --quiet --interpolator-rate 1",
                &out),
            0)
      << out;
  EXPECT_NE(out.find("interpolator (border_vote): "), std::string::npos) << out;
  {
    rosbag::Bag bag(dir.file("out.bag"), rosbag::bagmode::Read);
    std::map<std::string, size_t> n;
    for (const rosbag::MessageInstance& m : rosbag::View(bag))
      ++n[m.getTopic()];
    // One update per second of bag time, the first with the first frame.
    EXPECT_GE(n["interpolated/background_image"], 5u);
    EXPECT_LE(n["interpolated/background_image"], 7u);
    for (const char* t : {"interpolated/background_cloud", "interpolated/polygons", "interpolated/stats",
                          "interpolated/removed", "background_image"})
      EXPECT_EQ(n[t], n["interpolated/background_image"]) << t;
    rosbag::View images(bag, rosbag::TopicQuery("interpolated/background_image"));
    const sensor_msgs::Image::ConstPtr img = images.begin()->instantiate<sensor_msgs::Image>();
    ASSERT_TRUE(img);
    EXPECT_EQ(img->encoding, "32FC1");
    EXPECT_EQ(img->width, 600u);
    EXPECT_EQ(img->height, 660u);
  }
  ASSERT_EQ(run(toolPath("evaluate") + " " + dir.file("out.bag") + " --warmup 1 --median-frames 10 --plots " +
                    dir.file("e"),
                &out),
            0)
      << out;
  EXPECT_NE(out.find("| out | interpolated |"), std::string::npos) << out;
  EXPECT_NE(out.find("| out | segmenter model, unfilled |"), std::string::npos) << out;
  EXPECT_NE(out.find("PSNR peak"), std::string::npos) << out;

  // Without the simulator's truth (other topics not copied) or without the interpolator: said, not scored.
  ASSERT_EQ(run(toolPath("process_bag") + " " + dir.file("sim.bag") + " " + dir.file("nocopy.bag") + " --quiet --no-copy",
                &out),
            0)
      << out;
  ASSERT_EQ(run(toolPath("evaluate") + " " + dir.file("nocopy.bag") + " --warmup 1 --median-frames 10 --plots " +
                    dir.file("n"),
                &out),
            0)
      << out;
  EXPECT_NE(out.find("| nocopy | not scored: no 32FC1 true background"), std::string::npos) << out;
  ASSERT_EQ(run(toolPath("process_bag") + " " + dir.file("sim.bag") + " " + dir.file("off.bag") +
                    " --quiet --interpolator-rate 0",
                &out),
            0)
      << out;
  EXPECT_EQ(out.find("interpolator ("), std::string::npos) << out;
  ASSERT_EQ(run(toolPath("evaluate") + " " + dir.file("off.bag") + " --warmup 1 --median-frames 10 --plots " +
                    dir.file("o"),
                &out),
            0)
      << out;
  EXPECT_NE(out.find("| off | not scored: no interpolated/background_image"), std::string::npos) << out;

  // Bad interpolator options and parameters: a message naming them.
  EXPECT_EQ(run(toolPath("process_bag") + " " + dir.file("sim.bag") + " " + dir.file("x.bag") + " --interpolator-rate -1",
                &out),
            2);
  EXPECT_NE(out.find("--interpolator-rate"), std::string::npos) << out;
  std::ofstream(dir.file("bad.yaml")) << "method: bogus\n";
  EXPECT_EQ(run(toolPath("process_bag") + " " + dir.file("sim.bag") + " " + dir.file("x.bag") + " --params " +
                    dir.file("bad.yaml"),
                &out),
            1);
  EXPECT_NE(out.find("key 'method'"), std::string::npos) << out;
  std::ofstream(dir.file("bad2.yaml")) << "min_hits: 0.5\n";
  EXPECT_EQ(run(toolPath("process_bag") + " " + dir.file("sim.bag") + " " + dir.file("x.bag") + " --params " +
                    dir.file("bad2.yaml"),
                &out),
            1);
  EXPECT_NE(out.find("min_hits"), std::string::npos) << out;
  for (const char* v : {"-0.5", "nan", "1000"})
  {
    std::ofstream(dir.file("bad3.yaml")) << "memory_behind_tolerance: " << v << "\n";
    EXPECT_EQ(run(toolPath("process_bag") + " " + dir.file("sim.bag") + " " + dir.file("x.bag") + " --params " +
                      dir.file("bad3.yaml"),
                  &out),
              1)
        << v;
    EXPECT_NE(out.find("memory_behind_tolerance"), std::string::npos) << v << ": " << out;
  }
}

// The scorer behind evaluate's interpolation table, on a hand-made bag: exact figures, and updates
// whose images are of another encoding, size or truncated are skipped and counted, not scored.
TEST(InterpolationBag, ScorerPoolsUpdatesAndSkipsMalformedImages)
{
  TempDir dir("interpolation_score");
  const cv::Mat truth(10, 10, CV_32F, cv::Scalar(10.f));
  cv::Mat removed = cv::Mat::zeros(10, 10, CV_8U);
  removed(cv::Rect(2, 2, 4, 5)).setTo(255);  // 20 px
  std_msgs::Header h;
  h.frame_id = "livox";
  auto mono8 = [&](const cv::Mat& m, const std_msgs::Header& hh) {
    sensor_msgs::Image img;
    img.header = hh, img.height = m.rows, img.width = m.cols, img.encoding = "mono8", img.step = m.cols;
    img.data.assign(m.datastart, m.dataend);
    return img;
  };
  {
    rosbag::Bag bag(dir.file("hand.bag"), rosbag::bagmode::Write);
    h.stamp = ros::Time(100.0);
    bag.write("/livox/background_range_image", h.stamp, *toImageMsg(truth, h));
    for (int u = 0; u < 4; ++u)
    {
      h.stamp = ros::Time(101.0 + u);
      cv::Mat filled = truth.clone(), model = truth.clone();
      filled.setTo(10.5f, removed);  // 0.5 m off on the region
      model.setTo(12.f, removed);    // 2 m off
      sensor_msgs::Image f = *toImageMsg(filled, h);
      if (u == 2)
        f.encoding = "16UC1";  // not a range image: skipped
      if (u == 3)
        f.data.resize(17);  // truncated: skipped
      bag.write("interpolated/background_image", h.stamp, f);
      bag.write("interpolated/removed", h.stamp, mono8(removed, h));
      bag.write("background_image", h.stamp, *toImageMsg(model, h));
    }
  }
  const InterpolatedBagScore s = scoreInterpolatedBag(dir.file("hand.bag"));
  EXPECT_EQ(s.missing, "");
  EXPECT_EQ(s.updates, 2u);
  EXPECT_EQ(s.skipped, 2u);
  EXPECT_EQ(s.interpolated.pixels, 40u);
  EXPECT_NEAR(s.interpolated.mae, 0.5, 1e-6);
  EXPECT_NEAR(s.interpolated.psnr, 20.0 * std::log10(10.0 / 0.5), 1e-6);
  EXPECT_NEAR(s.model.mae, 2.0, 1e-6);
  EXPECT_DOUBLE_EQ(s.interpolated.return_agreement, 1.0);
  EXPECT_DOUBLE_EQ(s.interpolated.within_5cm, 0.0);
  // No truth in the bag: said, not scored.
  {
    rosbag::Bag bag(dir.file("notruth.bag"), rosbag::bagmode::Write);
    h.stamp = ros::Time(101.0);
    bag.write("interpolated/background_image", h.stamp, *toImageMsg(truth, h));
  }
  EXPECT_NE(scoreInterpolatedBag(dir.file("notruth.bag")).missing.find("no 32FC1 true background"), std::string::npos);
  EXPECT_THROW(scoreInterpolatedBag(dir.file("missing.bag")), std::exception);
}

TEST(InterpolationBenchmark, PrintsBothTimesAndChecksItsNumbers)
{
  std::string out;
  ASSERT_EQ(run(toolPath("benchmark_interpolation") + " --runs 2", &out), 0) << out;
  EXPECT_NE(out.find("border_vote fill"), std::string::npos) << out;
  EXPECT_NE(out.find("TELEA"), std::string::npos) << out;
  // --no-telea (for timing two builds as whole processes): border_vote only, the target still judged.
  ASSERT_EQ(run(toolPath("benchmark_interpolation") + " --runs 2 --no-telea", &out), 0) << out;
  EXPECT_NE(out.find("border_vote whole call"), std::string::npos) << out;
  EXPECT_NE(out.find("target (whole call median"), std::string::npos) << out;
  EXPECT_EQ(out.find("TELEA"), std::string::npos) << out;
  EXPECT_EQ(run(toolPath("benchmark_interpolation") + " --runs two", &out), 2);
  EXPECT_NE(out.find("--runs"), std::string::npos) << out;
  EXPECT_EQ(run(toolPath("benchmark_interpolation") + " --share 0.9", &out), 2);
}
