// Scores process_bag's interpolator outputs against the simulator's true object-free background (evaluate).
#include "livox_surveillance/ros/interpolated_bag_score.h"

#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <map>
#include <stdexcept>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>

namespace livox_surveillance
{
namespace
{
// An image message as a cv::Mat (copied); empty when its encoding or size does not hold.
cv::Mat toMat(const sensor_msgs::Image& m, const std::string& encoding, int type, size_t elem)
{
  if (m.encoding != encoding || m.width == 0 || m.height == 0 || m.width > 20000 || m.height > 20000 ||
      m.step < m.width * elem || m.data.size() < static_cast<size_t>(m.step) * m.height || m.is_bigendian)
    return cv::Mat();
  cv::Mat out(static_cast<int>(m.height), static_cast<int>(m.width), type);
  for (int y = 0; y < out.rows; ++y)
    std::memcpy(out.ptr(y), m.data.data() + static_cast<size_t>(y) * m.step, m.width * elem);
  return out;
}

// Pooled sums of FillScores.
struct Pool
{
  double abs = 0, sq = 0, within = 0, ssim = 0, agree = 0, peak = 0;
  size_t both = 0, pixels = 0;
  void add(const FillScore& s)
  {
    abs += s.mae * s.both_return, sq += s.rmse * s.rmse * s.both_return, within += s.within_5cm * s.both_return;
    ssim += s.ssim * s.pixels, agree += s.return_agreement * s.pixels;
    both += s.both_return, pixels += s.pixels, peak = std::max(peak, s.peak);
  }
  FillScore score() const
  {
    FillScore s;
    s.pixels = pixels, s.both_return = both, s.peak = peak;
    if (both)
      s.mae = abs / both, s.rmse = std::sqrt(sq / both), s.within_5cm = within / both;
    if (pixels)
      s.ssim = ssim / pixels, s.return_agreement = agree / pixels;
    s.psnr = s.rmse > 0 ? 20.0 * std::log10((peak > 0 ? peak : 1.0) / s.rmse) : std::numeric_limits<double>::infinity();
    return s;
  }
};
}  // namespace

InterpolatedBagScore scoreInterpolatedBag(const std::string& path, const std::string& truth_topic)
{
  InterpolatedBagScore out;
  const size_t slash = path.rfind('/');
  out.name = path.substr(slash == std::string::npos ? 0 : slash + 1);
  out.name = out.name.substr(0, out.name.rfind('.'));
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  cv::Mat truth;
  {
    rosbag::View v(bag, rosbag::TopicQuery(truth_topic));
    for (const rosbag::MessageInstance& m : v)
      if (const sensor_msgs::Image::ConstPtr img = m.instantiate<sensor_msgs::Image>())
      {
        truth = toMat(*img, "32FC1", CV_32FC1, 4);
        break;
      }
  }
  if (truth.empty())
  {
    out.missing = "no 32FC1 true background on " + truth_topic + " (a simulate_bag bag, processed without --no-copy)";
    return out;
  }
  // The three topics of one update share its stamp.
  std::map<ros::Time, cv::Mat> removed, model;
  std::vector<std::pair<ros::Time, cv::Mat>> filled;
  rosbag::View v(bag, rosbag::TopicQuery({"interpolated/background_image", "interpolated/removed", "background_image"}));
  for (const rosbag::MessageInstance& m : v)
  {
    const sensor_msgs::Image::ConstPtr img = m.instantiate<sensor_msgs::Image>();
    if (!img)
      continue;
    if (m.getTopic() == "interpolated/removed")
      removed[img->header.stamp] = toMat(*img, "mono8", CV_8UC1, 1);
    else if (m.getTopic() == "background_image")
      model[img->header.stamp] = toMat(*img, "32FC1", CV_32FC1, 4);
    else
      filled.emplace_back(img->header.stamp, toMat(*img, "32FC1", CV_32FC1, 4));
  }
  if (filled.empty())
  {
    out.missing = "no interpolated/background_image (run process_bag with the interpolator on)";
    return out;
  }
  Pool pi, pm;
  for (const auto& f : filled)
  {
    const auto r = removed.find(f.first), b = model.find(f.first);
    if (r == removed.end() || b == model.end() || f.second.size() != truth.size() || r->second.size() != truth.size() ||
        b->second.size() != truth.size())
    {
      ++out.skipped;
      continue;
    }
    pi.add(scoreFill(f.second, truth, r->second));
    pm.add(scoreFill(b->second, truth, r->second));
    ++out.updates;
  }
  if (out.updates == 0)
    out.missing = "no update matches the truth's lattice (" + std::to_string(truth.cols) + " x " +
                  std::to_string(truth.rows) + ") with its removed region";
  out.interpolated = pi.score();
  out.model = pm.score();
  return out;
}

std::vector<InterpolatedBagScore> scoreInterpolatedBags(const std::vector<std::string>& paths)
{
  std::vector<InterpolatedBagScore> out;
  for (const std::string& p : paths)
    out.push_back(scoreInterpolatedBag(p));
  return out;
}

void printInterpolatedScores(const std::vector<InterpolatedBagScore>& scores, std::ostream& out)
{
  out << "\nInterpolated background (process_bag's interpolator) against the simulator's true object-free\n"
         "background, on the removed regions, pooled over the updates (PSNR peak: the truth's largest range;\n"
         "MAE/RMSE/PSNR/within 5 cm where both have a return; SSIM Gaussian 11x11, no return = 0 m):\n";
  out << "| scene | image | updates | removed px | MAE m | RMSE m | PSNR dB (peak m) | SSIM | within 5 cm | return agreement |\n"
         "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const InterpolatedBagScore& s : scores)
  {
    if (!s.missing.empty())
    {
      out << "| " << s.name << " | not scored: " << s.missing << " | | | | | | | | |\n";
      continue;
    }
    auto row = [&](const char* what, const FillScore& f) {
      out << "| " << s.name << " | " << what << " | " << s.updates << " | " << f.pixels << " | " << std::fixed
          << std::setprecision(3) << f.mae << " | " << f.rmse << " | " << std::setprecision(2) << f.psnr << " ("
          << std::setprecision(1) << f.peak << ") | " << std::setprecision(3) << f.ssim << " | " << f.within_5cm
          << " | " << f.return_agreement << " |\n";
    };
    row("interpolated", s.interpolated);
    row("segmenter model, unfilled", s.model);
  }
}

}  // namespace livox_surveillance
