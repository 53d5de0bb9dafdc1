// evaluate: precision, recall, F1 and IoU of the MoG labels and of two baselines against ground truth.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include "livox_surveillance/background_segmenter.h"
#include "livox_surveillance/evaluation.h"
#include "livox_surveillance/pipeline_params.h"
#include "livox_surveillance/ros/conversions.h"

using namespace livox_surveillance;

namespace
{
void usage()
{
  std::cerr << "usage: evaluate OUT.bag [OUT2.bag ...] [--warmup S] [--params FILE.yaml] [--csv FILE]\n"
               "                [--plots PREFIX] [--topic labeled] [--median-frames N] [--median-margin M]\n"
               "  Compares the 'label' field of the labelled clouds with the 'gt_label' field (ground truth,\n"
               "  nonzero = foreground, 255 = unknown and left out; for CustomMsg bags process_bag joins\n"
               "  the simulator's livox/ground_truth companion into that field) and runs two baselines on\n"
               "  the same frames: OpenCV MOG2 on hold-last-value range images and a static per-pixel\n"
               "  median of the first N frames.\n"
               "  Prints precision / recall / F1 / IoU per scene (one bag = one scene) and overall after the\n"
               "  warm-up (default 10 s), writes a CSV per frame (default PREFIX.csv) and PNG plots:\n"
               "  PREFIX_f1.png (F1 over time) and PREFIX_pr.png (precision-recall over the evidence threshold).\n";
}

const uint8_t kUnknown = 2;  // truth[] value of points whose gt_label is 255

const char* kMethods[3] = {"MoG (this package)", "OpenCV MOG2", "static median"};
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
  Confusion total[3];
  std::vector<Confusion> by_threshold;
  std::vector<std::pair<double, double>> f1_over_time[3];
  size_t frames = 0, eval_frames = 0;
};
}  // namespace

int main(int argc, char** argv)
{
  std::vector<std::string> bags;
  double warmup = 10.0, median_margin = 0.3;
  int median_frames = 100;
  std::string params_path, csv_path, prefix, topic = "labeled";
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc)
      {
        std::cerr << "evaluate: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--warmup") warmup = std::stod(value());
    else if (a == "--params") params_path = value();
    else if (a == "--csv") csv_path = value();
    else if (a == "--plots") prefix = value();
    else if (a == "--topic") topic = value();
    else if (a == "--median-frames") median_frames = std::stoi(value());
    else if (a == "--median-margin") median_margin = std::stod(value());
    else if (a == "-h" || a == "--help") { usage(); return 0; }
    else if (!a.empty() && a[0] == '-') { std::cerr << "evaluate: unknown option " << a << "\n"; usage(); return 2; }
    else bags.push_back(a);
  }
  if (bags.empty())
  {
    usage();
    return 2;
  }
  if (prefix.empty())
    prefix = bags[0].substr(0, bags[0].rfind('.')) + "_eval";
  if (csv_path.empty())
    csv_path = prefix + ".csv";

  // Evidence thresholds of the precision-recall curve: log-spaced around the default 0.05 / m.
  std::vector<double> thresholds;
  for (int i = 0; i <= 30; ++i)
    thresholds.push_back(1e-4 * std::pow(10.0, i * 5.0 / 30));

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
      sr.by_threshold.resize(thresholds.size());
      Mog2Baseline mog2(proj.width(), proj.height());
      StaticMedianBaseline median(proj.width(), proj.height(), median_frames, median_margin);
      rosbag::Bag bag(path, rosbag::bagmode::Read);
      rosbag::View view(bag, rosbag::TopicQuery(topic));
      if (view.size() == 0)
        throw std::runtime_error(path + " has no '" + topic + "' topic (run process_bag first)");
      double t_first = -1.0;
      std::vector<int32_t> pix;
      std::vector<float> range;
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
        const XyzOffsets xyz = xyzOffsets(layout);
        const PointField& gf = layout.fields[gi];
        std::vector<uint8_t> truth(n), mog(n);
        for (size_t i = 0; i < n; ++i)
        {
          const uint8_t* p = data + i * layout.point_step;
          const double g = readAsDouble(p, gf);
          truth[i] = g == 255.0 ? kUnknown : g != 0.0;  // 255: process_bag found no truth for the packet
          mog[i] = p[layout.fields[li].offset];
        }
        projectPixels(proj, data, n, layout.point_step, xyz, &pix, &range);
        const std::vector<uint8_t> l_mog2 = mog2.apply(pix, range);
        const std::vector<uint8_t> l_median = median.apply(pix, range);
        const double t = msg->header.stamp.toSec();
        if (t_first < 0)
          t_first = t;
        ++sr.frames;
        Confusion c[3];
        for (size_t i = 0; i < n; ++i)
        {
          if (truth[i] == kUnknown)
            continue;
          c[0].add(mog[i], truth[i]);
          c[1].add(l_mog2[i], truth[i]);
          c[2].add(l_median[i], truth[i]);
        }
        csv << sr.name << "," << sr.frames - 1 << "," << t - t_first << "," << n << "," << c[0].tp + c[0].fn << ","
            << c[0].precision() << "," << c[0].recall() << "," << c[0].f1() << "," << c[1].f1() << "," << c[2].f1()
            << "\n";
        if (t - t_first < warmup)
          continue;
        ++sr.eval_frames;
        for (int k = 0; k < 3; ++k)
        {
          sr.total[k] += c[k];
          if (c[k].tp + c[k].fp + c[k].fn > 0)
            sr.f1_over_time[k].emplace_back(t - t_first, c[k].f1());
        }
        if (ei >= 0)
          for (size_t i = 0; i < n; ++i)
          {
            if (truth[i] == kUnknown)
              continue;
            const float e = readAt<float>(data + i * layout.point_step, layout.fields[ei].offset);
            for (size_t k = 0; k < thresholds.size(); ++k)
              sr.by_threshold[k].add(std::isfinite(e) && e < thresholds[k], truth[i]);
          }
      }
      if (sr.eval_frames == 0)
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
      std::cout << std::left << std::setw(name_w) << scene << std::setw(22) << kMethods[k] << std::right << std::fixed
                << std::setprecision(3) << std::setw(10) << c.precision() << std::setw(9) << c.recall()
                << std::setw(8) << c.f1() << std::setw(8) << c.iou() << std::setw(8) << frames << std::setw(11)
                << c.tp + c.fn << "\n";
    };
    for (const SceneResult& s : scenes)
    {
      for (int k = 0; k < 3; ++k)
      {
        row(s.name, k, s.total[k], s.eval_frames);
        overall[k] += s.total[k];
      }
      overall_frames += s.eval_frames;
    }
    if (scenes.size() > 1)
      for (int k = 0; k < 3; ++k)
        row("overall", k, overall[k], overall_frames);

    // Plots.
    double t_max = 1.0;
    std::vector<Series> f1s;
    for (const SceneResult& s : scenes)
      for (int k = 0; k < 3; ++k)
      {
        Series se{{}, kColours[k], std::string(kMethods[k]) + (scenes.size() > 1 ? " " + s.name : "")};
        for (const auto& p : s.f1_over_time[k])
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
        c += s.by_threshold[k];
      if (k == 0)
        prs.push_back(Series{{}, kColours[0], "MoG, evidence threshold swept (unrefined)"});
      if (c.tp + c.fp > 0)
        prs[0].pts.emplace_back(c.recall(), c.precision());
    }
    for (int k = 0; k < 3; ++k)
      prs.push_back(Series{{cv::Point2d(overall[k].recall(), overall[k].precision())}, kColours[k],
                           std::string(kMethods[k]) + (k == 0 ? " (refined labels)" : "")});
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
        c += s.by_threshold[k];
      std::cout << "  threshold " << std::setprecision(5) << thresholds[k] << " /m: precision " << std::setprecision(3)
                << c.precision() << " recall " << c.recall() << " F1 " << c.f1() << "\n";
    }
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "evaluate: " << e.what() << "\n";
    return 1;
  }
}
