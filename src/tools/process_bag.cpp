// process_bag: runs frame integration and MoG segmentation over a bag without a ROS master.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <set>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <topic_tools/shape_shifter.h>

#include "livox_surveillance/pipeline_params.h"
#include "livox_surveillance/cli.h"
#include "livox_surveillance/ros/frame_segmenter.h"
#include "livox_surveillance/ros/bag_input.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/frame_assembler.h"
#include "livox_surveillance/ros/interpolator_updater.h"

using namespace livox_surveillance;

namespace
{
constexpr size_t kNamedRefusals = 20;

// The removed region as a mono8 image (255 = removed), for evaluate.
sensor_msgs::ImagePtr toMono8Msg(const cv::Mat& mask, const std_msgs::Header& header)
{
  sensor_msgs::ImagePtr m(new sensor_msgs::Image);
  m->header = header;
  m->height = static_cast<uint32_t>(mask.rows);
  m->width = static_cast<uint32_t>(mask.cols);
  m->encoding = "mono8";
  m->step = m->width;
  m->data.resize(static_cast<size_t>(m->step) * m->height);
  for (int y = 0; y < mask.rows; ++y)
    std::memcpy(m->data.data() + static_cast<size_t>(y) * m->step, mask.ptr<uint8_t>(y), m->width);
  return m;
}
}  // namespace

int main(int argc, char** argv)
{
  std::vector<std::string> pos;
  std::string topic, params_path, model_path, gt_topic = "auto";
  bool no_copy = false, quiet = false;
  double interp_rate = -1.0;
  CommandLine cli("process_bag", "IN.bag OUT.bag [options]",
                  "Integrates the lidar topic of IN.bag into frames and segments them with the MoG background\n"
                  "model, as the FrameIntegrator and BackgroundSegmenter nodelets would, and writes frames,\n"
                  "labeled, foreground, background and segmenter_stats to OUT.bag. The BackgroundInterpolator's\n"
                  "code (object memory from the labelled frames, polygons, fill) runs on the segmenter's dense\n"
                  "model at its publish_rate in bag time and writes interpolated/background_image (32FC1),\n"
                  "interpolated/background_cloud, interpolated/polygons, interpolated/stats, and for evaluate\n"
                  "background_image (its input) and interpolated/removed (mono8, 255 = removed). Bad messages\n"
                  "are named, counted and skipped; the rest of the bag is processed.");
  cli.option("--topic", &topic, "TOPIC",
             "lidar topic (livox_ros_driver[2]/CustomMsg or PointCloud2; default: the CustomMsg topic, else a "
             "PointCloud2 topic named .../lidar, else the first PointCloud2 topic)");
  cli.option("--params", &params_path, "FILE.yaml", "the nodelets' parameters (a launch's rosparam file works unchanged)");
  cli.option("--model", &model_path, "FILE", "background model file to start from (kept unchanged)");
  cli.option("--gt-topic", &gt_topic, "TOPIC|none",
             "for a CustomMsg lidar topic: the PointCloud2 companion aligned point by point whose fields (the "
             "simulator's gt_label, gt_instance) are joined into the points, so that evaluate can score the output "
             "(default: /livox/ground_truth beside /livox/lidar when the bag has it; none: do not join)");
  cli.option("--interpolator-rate", &interp_rate, "HZ",
             "interpolator updates per second of bag time (default: publish_rate of --params, else 1; 0: none)", 0.0,
             30.0);
  cli.flag("--no-copy", &no_copy, "do not copy the other topics of IN.bag (ground truth companions) to OUT.bag");
  cli.flag("--quiet", &quiet, "no progress bar (it is drawn only on a terminal anyway)");
  cli.positional(&pos, "IN.bag OUT.bag", 2, 2);
  cli.parse(argc, argv);
  const bool copy = !no_copy;
  try
  {
    ros::Time::init();
    const PipelineParams params = params_path.empty() ? PipelineParams() : loadPipelineYaml(params_path);
    FrameAssembler assembler(params);  // its IntegratorParams part: the integrator's ~params
    BackgroundSegmenter segmenter(params.lattice, params.segmenter);
    if (!model_path.empty())
    {
      const std::string msg = segmenter.model().load(model_path);
      if (!msg.empty())
        std::cerr << "process_bag: " << msg << "\n";
    }
    double publish_rate = 1.0;
    const InterpolatorSettings interp_settings =
        params_path.empty() ? InterpolatorSettings() : loadInterpolatorSettingsYaml(params_path, &publish_rate);
    if (interp_rate < 0.0)
      interp_rate = publish_rate;
    InterpolatorUpdater interpolator(params.lattice);
    {
      const std::string err = interpolator.configure(interp_settings);
      if (!err.empty())
        throw std::invalid_argument("interpolator: " + err);
    }
    double next_update = -1.0;  // s of bag time, the first update comes with the first frame
    size_t updates = 0;
    double interp_ms = 0.0;
    LidarBagReader reader(pos[0], topic);
    std::unique_ptr<CompanionJoiner> joiner;
    if (reader.isCustom() && gt_topic != "none")
    {
      const std::string t = gt_topic == "auto" ? companionTopicFor(reader.topic()) : gt_topic;
      if (!reader.typeOf(t).empty() || gt_topic != "auto")
        joiner.reset(new CompanionJoiner(pos[0], t));  // throws naming the topic when it is unusable
    }
    rosbag::Bag out(pos[1], rosbag::bagmode::Write);
    std::cerr << "process_bag: " << reader.topic() << " (" << reader.datatype() << ", " << reader.size()
              << " messages) -> " << pos[1] << ", lattice '" << params.lattice.name << "' " << params.lattice.width
              << " x " << params.lattice.height << "\n";
    if (joiner)
      std::cerr << "process_bag: joining ground truth from " << joiner->topic() << " into the points\n";

    ProgressBar bar("process_bag", !quiet && ProgressBar::terminal());
    const char* nl = bar.enabled() ? "\n" : "";  // a message mid-run starts below the bar
    size_t done = 0, frames = 0, malformed = 0, skipped = 0, refused = 0;
    double seg_seconds = 0.0;
    std::set<std::string> warned;
    auto handle = [&](const std::vector<sensor_msgs::PointCloud2Ptr>& fs) {
      for (const sensor_msgs::PointCloud2Ptr& f : fs)
      {
        SegmentedFrame sf;
        std::string err;
        if (!segmentFrame(segmenter, *f, true, true, &sf, &err))
        {
          ++malformed;
          continue;
        }
        seg_seconds += sf.result.seconds;
        if (!sf.result.message.empty() && warned.insert(sf.result.message.substr(0, 40)).second)
          std::cerr << nl << "process_bag: frame " << frames << ": " << sf.result.message << "\n";
        skipped += sf.result.status == SegmentationResult::kSkipped;
        // A bag holds no time before TIME_MIN (a sensor clock that starts at 0 stamps its first
        // frame 0): such a frame is written at TIME_MIN and keeps its own stamp.
        const ros::Time t = std::max(f->header.stamp, ros::TIME_MIN);
        out.write("frames", t, *f);
        if (sf.labeled) out.write("labeled", t, *sf.labeled);
        if (sf.foreground) out.write("foreground", t, *sf.foreground);
        if (sf.background) out.write("background", t, *sf.background);
        out.write("segmenter_stats", t, *sf.stats);
        ++frames;
        // The interpolator as the nodelet runs it: every labelled frame feeds its object memory,
        // and at its rate (here in bag time) the dense model goes through the same update.
        if (interp_rate > 0.0 && sf.labeled)
        {
          const std::string err = interpolator.addLabeled(*sf.labeled);
          if (!err.empty() && warned.insert("interpolator: " + err.substr(0, 40)).second)
            std::cerr << nl << "process_bag: interpolator: labelled frame " << frames << ": " << err << "\n";
          const double now = f->header.stamp.toSec();
          if (now < next_update - 1.0 / interp_rate)  // the bag's time jumped back
            next_update = now;
          if (now >= next_update)
          {
            next_update = (next_update < 0.0 ? now : next_update) + 1.0 / interp_rate;
            if (next_update <= now)
              next_update = now + 1.0 / interp_rate;
            cv::Mat model;
            segmenter.model().backgroundImage(&model);
            const sensor_msgs::ImagePtr input = toImageMsg(model, f->header);
            InterpolatorOutputs o;
            const std::string uerr = interpolator.update(*input, InterpolatorWants(), &o);
            if (!uerr.empty() || !o.image || !o.cloud)
              std::cerr << nl << "process_bag: interpolator: " << (uerr.empty() ? "no output image" : uerr) << "\n";
            else
            {
              out.write("background_image", t, *input);
              out.write("interpolated/background_image", t, *o.image);
              out.write("interpolated/background_cloud", t, *o.cloud);
              out.write("interpolated/polygons", t, *o.polygons);
              out.write("interpolated/stats", t, *o.stats);
              const cv::Mat removed =
                  o.result.removed.empty() ? cv::Mat::zeros(model.size(), CV_8UC1) : o.result.removed;
              out.write("interpolated/removed", t, *toMono8Msg(removed, input->header));
              interp_ms += o.ms;
              ++updates;
            }
          }
        }
      }
    };
    const auto t0 = std::chrono::steady_clock::now();
    LidarBagReader::Packet pkt;
    std::string last_error, unreadable;
    // One bad message never ends the run: it is named, counted and skipped. Only a bag that
    // cannot be read on (a corrupt chunk) stops the loop; what came before is still written.
    for (;;)
    {
      try
      {
        if (!reader.next(&pkt))
          break;
      }
      catch (const std::exception& e)
      {
        unreadable = e.what();
        break;
      }
      FrameAssembler::Result r;
      try
      {
        if (pkt.custom && joiner)
          r = assembler.add(*joiner->join(*pkt.custom));
        else if (pkt.custom)
          r = assembler.add(*pkt.custom);
        else if (pkt.cloud)
          r = assembler.add(*pkt.cloud);
        else
          r.error = pkt.error;
        handle(r.frames);
      }
      catch (const std::exception& e)
      {
        r.error = std::string("processing failed: ") + e.what();
      }
      if (!r.error.empty())
      {
        ++refused;
        // Named one by one up to a point: a bag full of glitches must not bury the summary.
        if (r.error != last_error && refused <= kNamedRefusals)
          std::cerr << nl << "process_bag: skipped message " << done << " of " << reader.topic() << ": " << r.error << "\n";
        if (refused == kNamedRefusals)
          std::cerr << "process_bag: further skipped messages are counted, not named\n";
        last_error = r.error;
      }
      if (r.report.reset)
        std::cerr << nl << "process_bag: time jumped back by " << r.report.jump_ns * 1e-9 << " s: integrator reset\n";
      if (r.report.adopted)
        std::cerr << nl << "process_bag: the stream's time moved by " << r.report.moved_ns * 1e-9
                  << " s and stayed there: following it\n";
      ++done;
      bar.update(reader.size() ? static_cast<double>(done) / reader.size() : 1.0, std::to_string(frames) + " frames");
    }
    handle(assembler.flush());
    bar.finish();
    if (copy)
    {
      try
      {
        rosbag::Bag in(pos[0], rosbag::bagmode::Read);
        rosbag::View view(in);
        for (const rosbag::MessageInstance& m : view)
          if (m.getTopic() != reader.topic())
            out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
      }
      catch (const std::exception& e)
      {
        std::cerr << "process_bag: copying the other topics of " << pos[0] << " stopped: " << e.what() << "\n";
        if (unreadable.empty())
          unreadable = e.what();
      }
    }
    out.close();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (joiner && joiner->missing() > 0)
      std::cerr << "process_bag: " << joiner->missing() << " of " << joiner->missing() + joiner->matched()
                << " packets had no ground truth on " << joiner->topic() << " (stamp or point count differ):"
                << " their gt_label is 255 (unknown), which evaluate leaves out\n";
    std::cerr << "process_bag: " << frames << " frames (" << skipped << " skipped, " << malformed
              << " malformed) in " << wall << " s; segmenter " << (frames ? 1e3 * seg_seconds / frames : 0.0)
              << " ms/frame; model coverage " << 100.0 * segmenter.model().coverage() << " %\n";
    if (interp_rate > 0.0)
      std::cerr << "process_bag: interpolator (" << fillMethodName(interp_settings.config.method) << "): " << updates
                << " updates at " << interp_rate << " Hz of bag time, " << (updates ? interp_ms / updates : 0.0)
                << " ms each\n";
    std::cerr << "process_bag: " << done << " messages read, " << refused << " refused (" << assembler.rejectedForTime()
              << " for their times)\n";
    if (!unreadable.empty())
    {
      std::cerr << "process_bag: " << pos[0] << " cannot be read past message " << done << ": " << unreadable
                << "; everything before it was processed and written\n";
      return 1;
    }
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "\nprocess_bag: " << e.what() << "\n";
    return 1;
  }
}
