// evaluate: precision, recall, F1 and IoU of the MoG labels and of two baselines against ground truth.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/cli.h"
#include "livox_surveillance/evaluation.h"
#include "livox_surveillance/pipeline_params.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/interpolated_bag_score.h"
#include "livox_surveillance/sim_weather.h"
#include "livox_surveillance/weather_evaluation.h"

using namespace livox_surveillance;

namespace
{

const cv::Scalar kColours[3] = {cv::Scalar(40, 40, 220), cv::Scalar(200, 120, 30), cv::Scalar(60, 160, 60)};

struct Series
{
  std::vector<cv::Point2d> pts;
  cv::Scalar colour;
  std::string name;
};

// A line plot with axes, ticks and a legend, drawn with OpenCV.
cv::Mat plot(const std::vector<Series>& series, double x0, double x1, double y0, double y1, const std::string& title,
             const std::string& xlabel, const std::string& ylabel, bool dots = false, bool legend_left = false)
{
  const int W = 900, H = 500, L = 70, R = 20, T = 40, B = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(L + (p.x - x0) / (x1 - x0) * (W - L - R)),
                     static_cast<int>(H - B - (p.y - y0) / (y1 - y0) * (H - T - B)));
  };
  cv::rectangle(img, px({x0, y1}), px({x1, y0}), cv::Scalar(0, 0, 0), 1);
  for (int i = 0; i <= 5; ++i)
  {
    const double x = x0 + (x1 - x0) * i / 5, y = y0 + (y1 - y0) * i / 5;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", x);
    cv::putText(img, buf, px({x, y0}) + cv::Point(-12, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
    std::snprintf(buf, sizeof buf, "%.2f", y);
    cv::putText(img, buf, px({x0, y}) + cv::Point(-45, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
    cv::line(img, px({x0, y}), px({x1, y}), cv::Scalar(225, 225, 225), 1);
  }
  cv::putText(img, title, cv::Point(L, 25), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1);
  cv::putText(img, xlabel, cv::Point(W / 2 - 40, H - 15), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  cv::putText(img, ylabel, cv::Point(5, T - 8), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  // Legend on a white box so curves never hide it.
  const int legend_x = legend_left ? L + 15 : W - 330;
  int legend_y = legend_left ? H - B - 20 - 20 * static_cast<int>(series.size()) : T + 20;
  if (!dots)
    cv::rectangle(img, cv::Point(legend_x - 5, legend_y - 16),
                  cv::Point(legend_x + 310, legend_y + 20 * static_cast<int>(series.size()) - 12),
                  cv::Scalar(255, 255, 255), cv::FILLED);
  for (const Series& s : series)
  {
    for (size_t i = 0; i < s.pts.size(); ++i)
    {
      if (dots)
        cv::circle(img, px(s.pts[i]), 3, s.colour, cv::FILLED);
      else if (i > 0)
        cv::line(img, px(s.pts[i - 1]), px(s.pts[i]), s.colour, 1, cv::LINE_AA);
    }
    if (!dots)
    {
      cv::line(img, cv::Point(legend_x, legend_y - 4), cv::Point(legend_x + 25, legend_y - 4), s.colour, 2);
      cv::putText(img, s.name, cv::Point(legend_x + 30, legend_y), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  cv::Scalar(0, 0, 0));
    }
    legend_y += 20;
  }
  return img;
}

struct SceneResult
{
  std::string name;
  std::unique_ptr<SceneScorer> scorer;
  WeatherScore weather;  ///< false objects and weather points (issue 11), over the scored frames
};

// Weather scores of one scored frame: weather points are those whose gt_instance is the
// simulator's reserved kWeatherInstance (none when the cloud has no gt_instance field).
void addWeatherFrame(const PointLayout& layout, const uint8_t* data, size_t n, const std::vector<uint8_t>& truth,
                     const std::vector<uint8_t>& labels, const RefinementConfig& refinement, WeatherScore* score)
{
  const int wi = layout.find("gt_instance");
  std::vector<uint8_t> weather(n, 0);
  if (wi >= 0)
    for (size_t i = 0; i < n; ++i)
      weather[i] = readAsDouble(data + i * layout.point_step, layout.fields[wi]) == kWeatherInstance;
  // The objects: the labelled foreground clustered as the refinement clusters it (with its
  // tolerance and minimum size from --params), i.e. the objects the segmenter reported.
  score->add(data, n, layout.point_step, xyzOffsets(layout), labels, truth, weather, refinement);
}

// The weather table: point F1, false objects per frame, weather points labelled foreground.
void printWeatherTable(const std::vector<SceneResult>& scenes, int name_w)
{
  std::cout << "\nObjects and weather (MoG labels; false objects: the refinement's objects (its clustering of the\n"
               "foreground, its minimum size) holding no point of a true object;\n"
               "weather points: gt_instance " << kWeatherInstance << ")\n";
  std::cout << std::left << std::setw(name_w) << "scene" << std::right << std::setw(8) << "F1" << std::setw(15)
            << "false obj/frm" << std::setw(12) << "objects" << std::setw(13) << "weather pts" << std::setw(12)
            << "wx as fg" << "\n";
  for (const SceneResult& s : scenes)
  {
    const WeatherScore& w = s.weather;
    std::cout << std::left << std::setw(name_w) << s.name << std::right << std::fixed << std::setprecision(3)
              << std::setw(8) << w.points.f1() << std::setw(15) << w.falseObjectsPerFrame() << std::setw(12)
              << std::setprecision(2) << (w.frames ? static_cast<double>(w.clusters) / w.frames : 0.0)
              << std::setw(13) << w.weather_points << std::setw(11) << 100.0 * w.weatherForegroundShare() << "%\n";
  }
}
}  // namespace

int main(int argc, char** argv)
{
  std::vector<std::string> bags;
  SceneScorer::Options options;
  std::string params_path, csv_path, prefix, topic = "labeled";
  CommandLine cli("evaluate", "OUT.bag [OUT2.bag ...] [options]",
                  "Compares the 'label' field of the labelled clouds with the 'gt_label' field (ground truth,\n"
                  "nonzero = foreground, 255 = unknown and left out; for CustomMsg bags process_bag joins\n"
                  "the simulator's livox/ground_truth companion into that field) and runs two baselines on\n"
                  "the same frames: OpenCV MOG2 on hold-last-value range images and a static per-pixel\n"
                  "median of the first N frames (SceneScorer in evaluation.h).\n"
                  "Prints precision / recall / F1 / IoU per scene (one bag = one scene) and overall after the\n"
                  "warm-up, writes a CSV per frame (default PREFIX.csv) and PNG plots: PREFIX_f1.png (F1 over\n"
                  "time) and PREFIX_pr.png (precision-recall over the evidence threshold).");
  cli.option("--warmup", &options.warmup, "S", "seconds after the first frame before frames count (default 10)", 0.0,
             1e9);
  cli.option("--params", &params_path, "FILE.yaml", "the lattice and the refinement's clustering (false objects) from a parameter file (as process_bag's)");
  cli.option("--csv", &csv_path, "FILE", "per-frame CSV (default PREFIX.csv)");
  cli.option("--plots", &prefix, "PREFIX", "plot and CSV prefix (default: the first bag's name + _eval)");
  cli.option("--topic", &topic, "TOPIC", "labelled clouds (default labeled)");
  cli.option("--median-frames", &options.median_frames, "N", "frames of the static median (default 100)", 1, 1000000);
  cli.option("--median-margin", &options.median_margin, "M", "metres nearer than the median (default 0.3)", 0.0,
             1000.0);
  cli.positional(&bags, "OUT.bag", 1, 1000);
  cli.parse(argc, argv);
  if (prefix.empty())
    prefix = bags[0].substr(0, bags[0].rfind('.')) + "_eval";
  if (csv_path.empty())
    csv_path = prefix + ".csv";
  const std::vector<double>& thresholds = options.thresholds;
  const double warmup = options.warmup;
  const int median_frames = options.median_frames;
  const double median_margin = options.median_margin;

  try
  {
    const PipelineParams params = params_path.empty() ? PipelineParams() : loadPipelineYaml(params_path);
    const SphericalProjection proj(params.lattice);
    std::ofstream csv(csv_path);
    if (!csv)
      throw std::runtime_error("cannot write " + csv_path);
    csv << "scene,frame,time_s,points,gt_foreground,mog_precision,mog_recall,mog_f1,mog2_f1,median_f1\n";
    std::vector<SceneResult> scenes;
    for (const std::string& path : bags)
    {
      SceneResult sr;
      const size_t slash = path.rfind('/');
      sr.name = path.substr(slash == std::string::npos ? 0 : slash + 1);
      sr.name = sr.name.substr(0, sr.name.rfind('.'));
      sr.scorer.reset(new SceneScorer(proj, options));
      rosbag::Bag bag(path, rosbag::bagmode::Read);
      rosbag::View view(bag, rosbag::TopicQuery(topic));
      if (view.size() == 0)
        throw std::runtime_error(path + " has no '" + topic + "' topic (run process_bag first)");
      std::vector<uint8_t> truth, mog;
      std::vector<float> evidence;
      for (const rosbag::MessageInstance& m : view)
      {
        const sensor_msgs::PointCloud2::ConstPtr msg = m.instantiate<sensor_msgs::PointCloud2>();
        if (!msg)
          continue;
        const PointLayout layout = layoutOf(*msg);
        const int li = layout.find(kLabelField), gi = layout.find("gt_label"), ei = layout.find(kEvidenceField);
        if (li < 0 || gi < 0)
          throw std::runtime_error(path + ": clouds on '" + topic + "' need fields '" + kLabelField +
                                   "' and 'gt_label' (ground truth)");
        std::vector<uint8_t> scratch;
        const uint8_t* data = packedPoints(*msg, &scratch);
        const size_t n = static_cast<size_t>(msg->width) * msg->height;
        const PointField& gf = layout.fields[gi];
        truth.resize(n);
        mog.resize(n);
        evidence.resize(ei >= 0 ? n : 0);
        for (size_t i = 0; i < n; ++i)
        {
          const uint8_t* p = data + i * layout.point_step;
          const double g = readAsDouble(p, gf);
          truth[i] = g == 255.0 ? kTruthUnknown : g != 0.0;  // 255: process_bag found no truth for the packet
          mog[i] = p[layout.fields[li].offset];
          if (ei >= 0)
            evidence[i] = readAt<float>(p, layout.fields[ei].offset);
        }
        const SceneScorer::Frame f = sr.scorer->add(msg->header.stamp.toSec(), data, n, layout.point_step,
                                                    xyzOffsets(layout), truth, mog, evidence);
        if (f.scored)
          addWeatherFrame(layout, data, n, truth, mog, params.segmenter.refinement, &sr.weather);
        const Confusion& c = f.method[kMethodMog];
        csv << sr.name << "," << f.index << "," << f.time << "," << n << "," << c.tp + c.fn << "," << c.precision()
            << "," << c.recall() << "," << c.f1() << "," << f.method[kMethodMog2].f1() << ","
            << f.method[kMethodMedian].f1() << "\n";
      }
      if (sr.scorer->scoredFrames() == 0)
        throw std::runtime_error(path + ": no frame after the " + std::to_string(warmup) + " s warm-up");
      scenes.push_back(std::move(sr));
    }

    // The table: every method on the same frames, per scene and overall.
    std::cout << "Point-level foreground metrics after a " << warmup << " s warm-up (static median: first "
              << median_frames << " frames, margin " << median_margin << " m)\n\n";
    int name_w = 10;
    for (const SceneResult& s : scenes)
      name_w = std::max(name_w, static_cast<int>(s.name.size()) + 2);
    std::cout << std::left << std::setw(name_w) << "scene" << std::setw(22) << "method" << std::right << std::setw(10)
              << "precision" << std::setw(9) << "recall" << std::setw(8) << "F1" << std::setw(8) << "IoU"
              << std::setw(8) << "frames" << std::setw(11) << "gt fg pts" << "\n";
    Confusion overall[3];
    size_t overall_frames = 0;
    auto row = [&](const std::string& scene, int k, const Confusion& c, size_t frames) {
      std::cout << std::left << std::setw(name_w) << scene << std::setw(22) << methodName(k) << std::right << std::fixed
                << std::setprecision(3) << std::setw(10) << c.precision() << std::setw(9) << c.recall()
                << std::setw(8) << c.f1() << std::setw(8) << c.iou() << std::setw(8) << frames << std::setw(11)
                << c.tp + c.fn << "\n";
    };
    for (const SceneResult& s : scenes)
    {
      for (int k = 0; k < 3; ++k)
      {
        row(s.name, k, s.scorer->total(k), s.scorer->scoredFrames());
        overall[k] += s.scorer->total(k);
      }
      overall_frames += s.scorer->scoredFrames();
    }
    if (scenes.size() > 1)
      for (int k = 0; k < 3; ++k)
        row("overall", k, overall[k], overall_frames);
    printWeatherTable(scenes, name_w);

    // Plots.
    double t_max = 1.0;
    std::vector<Series> f1s;
    for (const SceneResult& s : scenes)
      for (int k = 0; k < 3; ++k)
      {
        Series se{{}, kColours[k], std::string(methodName(k)) + (scenes.size() > 1 ? " " + s.name : "")};
        for (const auto& p : s.scorer->f1OverTime(k))
        {
          se.pts.emplace_back(p.first, p.second);
          t_max = std::max(t_max, p.first);
        }
        f1s.push_back(se);
      }
    cv::imwrite(prefix + "_f1.png", plot(f1s, 0.0, t_max, 0.0, 1.0, "F1 per frame after warm-up", "time (s)", "F1"));
    std::vector<Series> prs;
    for (size_t k = 0; k < thresholds.size(); ++k)
    {
      Confusion c;
      for (const SceneResult& s : scenes)
        c += s.scorer->byThreshold()[k];
      if (k == 0)
        prs.push_back(Series{{}, kColours[0], "MoG, evidence threshold swept (unrefined)"});
      if (c.tp + c.fp > 0)
        prs[0].pts.emplace_back(c.recall(), c.precision());
    }
    for (int k = 0; k < 3; ++k)
      prs.push_back(Series{{cv::Point2d(overall[k].recall(), overall[k].precision())}, kColours[k],
                           std::string(methodName(k)) + (k == 0 ? " (refined labels)" : "")});
    cv::Mat pr = plot(prs, 0.0, 1.0, 0.0, 1.0, "Precision-recall over the evidence threshold", "recall", "precision",
                     false, true);
    cv::Mat pr_dots = plot(prs, 0.0, 1.0, 0.0, 1.0, "", "", "", true, true);
    cv::Mat mask;
    cv::inRange(pr_dots, cv::Scalar(255, 255, 255), cv::Scalar(255, 255, 255), mask);
    pr_dots.copyTo(pr, ~mask);  // markers on top of the curve
    cv::imwrite(prefix + "_pr.png", pr);
    std::cout << "\nper-frame CSV: " << csv_path << "\nplots: " << prefix << "_f1.png " << prefix << "_pr.png\n";
    std::cout << "evidence threshold sweep (pooled, before refinement):\n";
    for (size_t k = 0; k < thresholds.size(); k += 3)
    {
      Confusion c;
      for (const SceneResult& s : scenes)
        c += s.scorer->byThreshold()[k];
      std::cout << "  threshold " << std::setprecision(5) << thresholds[k] << " /m: precision " << std::setprecision(3)
                << c.precision() << " recall " << c.recall() << " F1 " << c.f1() << "\n";
    }
    printInterpolatedScores(scoreInterpolatedBags(bags), std::cout);
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "evaluate: " << e.what() << "\n";
    return 1;
  }
}
